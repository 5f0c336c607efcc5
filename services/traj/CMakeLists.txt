add_executable(lunar-traj main.cpp figures.cpp)
target_include_directories(lunar-traj PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lunar-traj PRIVATE lunar::descent CLI11::CLI11 nlohmann_json::nlohmann_json lunar_warnings)
