# lunar_bridge_core: the bench's side of the board protocol (pure); lunar-can-bridge: its DDS
# and SocketCAN adapter.
add_library(lunar_bridge_core STATIC core/bridge_core.cpp)
target_include_directories(lunar_bridge_core PUBLIC core/include)
target_link_libraries(lunar_bridge_core PUBLIC lunar_guidance_core lunar::can_codec PRIVATE lunar_warnings)

add_executable(lunar-can-bridge main.cpp node/bridge_node.cpp node/candump_log.cpp)
target_include_directories(lunar-can-bridge PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lunar-can-bridge PRIVATE lunar_bridge_core lunar_guidance_config lunar_guidance_msg lunar::can_bus lunar::dds
                      spdlog::spdlog CLI11::CLI11 nlohmann_json::nlohmann_json lunar_warnings)
