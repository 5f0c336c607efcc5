add_library(lunar_monitor_core STATIC core/monitor_core.cpp core/omgidl.cpp core/reference.cpp)
target_include_directories(lunar_monitor_core PUBLIC core/include)
target_link_libraries(lunar_monitor_core PUBLIC lunar::common PRIVATE lunar::descent nlohmann_json::nlohmann_json lunar_warnings)

# The live stream: the Foxglove WebSocket protocol, pure (lunar_live_core), and its server over
# Boost.Beast (lunar_live, header-only Boost.Asio on a thread of its own).
find_package(Boost 1.74 REQUIRED)
add_library(lunar_live_core STATIC live/foxglove.cpp)
target_include_directories(lunar_live_core PUBLIC live/include)
target_link_libraries(lunar_live_core PRIVATE nlohmann_json::nlohmann_json lunar_warnings)
add_library(lunar_live STATIC live/live_server.cpp)
target_link_libraries(lunar_live PUBLIC lunar_live_core PRIVATE Boost::headers Threads::Threads spdlog::spdlog
                                                                lunar_warnings)
# PUBLIC: every file that includes Beast beside the server must see the same definitions (with
# BOOST_BEAST_USE_STD_STRING_VIEW in one file only, http::fields differ between files: an ODR
# violation that crashed in ~basic_fields).
target_compile_definitions(lunar_live PUBLIC BOOST_ASIO_NO_DEPRECATED BOOST_BEAST_USE_STD_STRING_VIEW)
# GCC 12 at -O3 warns of a null dereference inside Boost.Asio's scheduler once inlined into our
# file (boost/asio/detail/impl/scheduler.ipp: this_thread is never null there); not our code.
set_source_files_properties(live/live_server.cpp PROPERTIES COMPILE_OPTIONS -Wno-null-dereference)

add_executable(lunar-monitor main.cpp node/monitor_node.cpp tools/mcap_tools.cpp)
target_include_directories(lunar-monitor PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lunar-monitor PRIVATE lunar_monitor_core lunar_live lunar::dds spdlog::spdlog
                                            nlohmann_json::nlohmann_json lunar_warnings)
target_compile_definitions(lunar-monitor PRIVATE LUNAR_VERSION="${PROJECT_VERSION}")

# The live console (console/): uPlot, three.js and Foxglove's client from npm, bundled with
# esbuild at build time into <build>/console, which lunar-monitor finds next to its bin/ and
# serves on the live port.
option(LUNAR_CONSOLE "build the live console (npm ci + esbuild at build time)" ON)
if(LUNAR_CONSOLE)
  find_program(NPM_EXECUTABLE npm)
  if(NOT NPM_EXECUTABLE)
    message(FATAL_ERROR "LUNAR_CONSOLE: npm not found (deploy/setup.sh installs it); -DLUNAR_CONSOLE=OFF builds without")
  endif()
  file(GLOB_RECURSE console_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/console/src/*)
  add_custom_command(
    OUTPUT ${CMAKE_BINARY_DIR}/console/console.js
    COMMAND ${LUNAR_SOURCE_DIR}/cmake/build_console.sh ${CMAKE_CURRENT_SOURCE_DIR}/console
            ${CMAKE_BINARY_DIR}/console-npm ${CMAKE_BINARY_DIR}/console
    DEPENDS ${LUNAR_SOURCE_DIR}/cmake/build_console.sh ${CMAKE_CURRENT_SOURCE_DIR}/console/package.json
            ${CMAKE_CURRENT_SOURCE_DIR}/console/package-lock.json ${CMAKE_CURRENT_SOURCE_DIR}/console/index.html
            ${console_sources}
    COMMENT "console: npm ci + esbuild into ${CMAKE_BINARY_DIR}/console"
    VERBATIM)
  add_custom_target(lunar-console ALL DEPENDS ${CMAKE_BINARY_DIR}/console/console.js)
endif()
