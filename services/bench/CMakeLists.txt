# lunar_bench_core: launching, supervising, judging (no DDS); lunar-bench: its DDS adapter and CLI.
add_library(lunar_bench_core STATIC core/launcher.cpp core/summary.cpp core/inprocess.cpp core/trajectory_check.cpp
                                    core/run.cpp core/flight.cpp core/campaign.cpp core/slurm.cpp
                                    core/hosts.cpp)
target_include_directories(lunar_bench_core PUBLIC core/include)
target_link_libraries(lunar_bench_core PUBLIC lunar::common lunar_plant_core lunar_imu_core lunar_guidance_core
                      lunar_guidance_config nlohmann_json::nlohmann_json PRIVATE spdlog::spdlog yaml-cpp lunar_warnings)

add_executable(lunar-bench main.cpp node/bench_node.cpp node/campaign_runner.cpp)
target_include_directories(lunar-bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lunar-bench PRIVATE lunar_bench_core lunar::dds spdlog::spdlog CLI11::CLI11 lunar_warnings)
