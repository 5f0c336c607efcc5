cmake_minimum_required(VERSION 3.25)
project(lunar_hil_bench VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

option(LUNAR_WERROR "Treat warnings as errors" OFF)
option(LUNAR_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(LUNAR_BUILD_TESTS "Build the tests" ON)
option(LUNAR_BUILD_BENCH "Build the benchmarks in tests/bench" ON)
option(LUNAR_BOARD "Build only the flight software as board firmware: the guidance core and what it needs, with -fno-exceptions -fno-rtti, no DDS, no logging, no scenario" OFF)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_SOURCE_DIR}/cmake)
include(Warnings)
include(Sanitizers)

# The board build (preset `board`): the guidance core and its dependencies as firmware, and the
# check that flies it (tests/board). Nothing of the host bench.
if(LUNAR_BOARD)
  find_package(Eigen3 3.4 REQUIRED NO_MODULE)
  add_compile_options(-fno-exceptions -fno-rtti)
  add_subdirectory(common)
  add_subdirectory(services/guidance)
  add_subdirectory(hil/can)  # the CAN codec only (hil/can/CMakeLists.txt returns after it)
  add_subdirectory(hil/board)  # the board firmware (hil/board/CMakeLists.txt returns after it)
  enable_testing()
  add_subdirectory(tests/board)
  return()
endif()

include(FastDdsGen)

find_package(fastcdr REQUIRED)
find_package(fastrtps 2.9 REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(spdlog REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
# The recording's chunks: zstd (libzstd-dev); its CRCs: zlib's crc32 (zlib1g-dev).
find_package(ZLIB REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET GLOBAL libzstd)

# Where the installed profiles and scenarios are found by default (overridable at run time).
set(LUNAR_SOURCE_DIR ${CMAKE_SOURCE_DIR})

add_subdirectory(idl)
add_subdirectory(common)
add_subdirectory(services)
add_subdirectory(hil)

if(LUNAR_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

# The ci preset (the sanitizers at -O1): the sources whose speed no test depends on are compiled at
# -O0, still under ASan + UBSan: the live server (bound by its sockets; Boost.Beast's templates
# optimised under ASan took 156 s of a fresh-clone build, -O0 half) and test bodies of parsing,
# protocol and planning, whose work is in the libraries they call. They lose the warnings that need
# optimisation (-Wmaybe-uninitialized, -Wnull-dereference) here; the flight build keeps them for the
# live server and bench_core_test, the release preset (deploy/bench.sh) for all.
if(LUNAR_SANITIZE AND CMAKE_BUILD_TYPE STREQUAL "RelWithDebInfo")
  set_property(SOURCE services/monitor/live/live_server.cpp TARGET_DIRECTORY lunar_live APPEND PROPERTY COMPILE_OPTIONS -O0)
  if(LUNAR_BUILD_TESTS)
    foreach(pair live_server_test:services/monitor/live_server_test.cpp bench_run_test:services/bench/bench_run_test.cpp
                 bench_core_test:services/bench/bench_core_test.cpp campaign_test:services/bench/campaign_test.cpp
                 can_codec_test:hil/can_codec_test.cpp can_codec_test:hil/can_e2e_test.cpp
                 omgidl_test:services/monitor/omgidl_test.cpp lunar-dds-probe:probe/dds_discovery_probe.cpp
                 can_dbc_tool:hil/dbc/can_dbc_tool.cpp)
      string(REPLACE ":" ";" pair "${pair}")
      list(GET pair 0 target)
      list(GET pair 1 source)
      set_property(SOURCE tests/${source} TARGET_DIRECTORY ${target} APPEND PROPERTY COMPILE_OPTIONS -O0)
    endforeach()
  endif()
endif()
