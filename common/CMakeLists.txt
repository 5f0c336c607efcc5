# lunar::common: units, frames, time, scenario loading, outcomes, digest, recording, logging.
add_library(lunar_common STATIC
  src/scenario.cpp
  src/moon.cpp
  src/outcome.cpp
  src/mcap_writer.cpp
  src/logging.cpp
  src/trajectory_recorder.cpp)
target_include_directories(lunar_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lunar_common PUBLIC Eigen3::Eigen PRIVATE yaml-cpp spdlog::spdlog lunar_warnings)
add_library(lunar::common ALIAS lunar_common)

add_subdirectory(dds)
add_subdirectory(descent)
