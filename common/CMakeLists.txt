# lunar::common_core: what a flight computer may use too (units, frames, time, errors, the Moon
# model, operator command names): no scenario, no files, no logging. Board-ready.
add_library(lunar_common_core STATIC core/src/moon.cpp)
target_include_directories(lunar_common_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/core/include)
target_link_libraries(lunar_common_core PUBLIC Eigen3::Eigen PRIVATE lunar_warnings)
add_library(lunar::common_core ALIAS lunar_common_core)
if(LUNAR_BOARD)
  # Where Boost would throw, it calls boost::throw_exception: defined here, it aborts with the reason.
  target_sources(lunar_common_core PRIVATE core/src/board_support.cpp)
  find_package(Boost 1.74 REQUIRED)
  target_link_libraries(lunar_common_core PRIVATE Boost::headers)
  add_subdirectory(descent)
  return()
endif()

# lunar::logging: spdlog set-up of every process (host only).
add_library(lunar_logging STATIC logging/src/logging.cpp logging/src/applied_file.cpp)
target_include_directories(lunar_logging PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/logging/include)
target_link_libraries(lunar_logging PUBLIC lunar_common_core PRIVATE spdlog::spdlog lunar_warnings)

# lunar::common: the bench's side: scenario loading, scenario states, outcomes, digest,
# recording, logging, YAML field reading.
add_library(lunar_common STATIC
  src/scenario.cpp
  src/applied.cpp
  src/scenario_state.cpp
  src/outcome.cpp
  src/mcap_writer.cpp
  src/mcap_reader.cpp
  src/trajectory_recorder.cpp)
target_include_directories(lunar_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lunar_common PUBLIC lunar_common_core lunar_logging Eigen3::Eigen yaml-cpp
                      PRIVATE spdlog::spdlog lunar_warnings ZLIB::ZLIB PkgConfig::ZSTD)
add_library(lunar::common ALIAS lunar_common)

add_subdirectory(dds)
add_subdirectory(descent)
