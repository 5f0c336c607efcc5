# Benchmarks: built, never run as tests. Each prints JSON.
add_executable(bench_transport bench_transport.cpp)
target_link_libraries(bench_transport PRIVATE lunar_bench_core nlohmann_json::nlohmann_json lunar_warnings)
