# lunar::dds: participants from the XML profiles, typed endpoints, shutdown, heartbeats.
add_library(lunar_dds STATIC src/participant.cpp src/shutdown.cpp src/heartbeat.cpp src/lockstep.cpp)
target_include_directories(lunar_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_definitions(lunar_dds PRIVATE LUNAR_SOURCE_DIR="${LUNAR_SOURCE_DIR}")
target_link_libraries(lunar_dds PUBLIC lunar_msgs lunar_common_core lunar_logging fastrtps fastcdr Threads::Threads spdlog::spdlog CLI11::CLI11
                      PRIVATE lunar_warnings)
add_library(lunar::dds ALIAS lunar_dds)
