# Benchmarks: built, never run as tests. Each prints JSON.
add_executable(bench_transport bench_transport.cpp)
target_link_libraries(bench_transport PRIVATE lunar_bench_core nlohmann_json::nlohmann_json lunar_warnings)
add_executable(bench_descent bench_descent.cpp)
target_link_libraries(bench_descent PRIVATE lunar::descent nlohmann_json::nlohmann_json lunar_warnings)
add_executable(bench_models bench_models.cpp)
target_link_libraries(bench_models PRIVATE lunar_plant_core lunar_imu_core nlohmann_json::nlohmann_json lunar_warnings)
add_executable(bench_guidance bench_guidance.cpp)
target_link_libraries(bench_guidance PRIVATE lunar_bench_core nlohmann_json::nlohmann_json lunar_warnings)
