add_executable(lunar-traj main.cpp)
target_link_libraries(lunar-traj PRIVATE lunar::descent CLI11::CLI11 nlohmann_json::nlohmann_json lunar_warnings)
