add_library(lunar_monitor_core STATIC core/monitor_core.cpp)
target_include_directories(lunar_monitor_core PUBLIC core/include)
target_link_libraries(lunar_monitor_core PUBLIC lunar::common PRIVATE lunar_warnings)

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

add_executable(lunar-monitor main.cpp node/monitor_node.cpp)
target_include_directories(lunar-monitor PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lunar-monitor PRIVATE lunar_monitor_core lunar_live lunar::dds spdlog::spdlog
                                            nlohmann_json::nlohmann_json lunar_warnings)
target_compile_definitions(lunar-monitor PRIVATE LUNAR_VERSION="${PROJECT_VERSION}")
