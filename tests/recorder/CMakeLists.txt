# The trajectory recorder (lunar::common): analytic profiles, the descent library, no allocation in add().
lunar_add_test(NAME trajectory_recorder_test LABEL unit SOURCES trajectory_recorder_test.cpp no_alloc_test.cpp
  LIBS lunar::common lunar::descent)
