# lunar_warnings: the warning set every target of ours compiles with.
add_library(lunar_warnings INTERFACE)
target_compile_options(lunar_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
  -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Wunused -Woverloaded-virtual
  -Wnull-dereference -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough)
if(LUNAR_WERROR)
  target_compile_options(lunar_warnings INTERFACE -Werror)
endif()
