add_library(lunar_plant_core STATIC core/plant_core.cpp)
target_include_directories(lunar_plant_core PUBLIC core/include)
target_link_libraries(lunar_plant_core PUBLIC lunar::common Eigen3::Eigen PRIVATE lunar_warnings)

add_executable(lunar-plant main.cpp node/plant_node.cpp)
target_include_directories(lunar-plant PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lunar-plant PRIVATE lunar_plant_core lunar::dds spdlog::spdlog nlohmann_json::nlohmann_json lunar_warnings)
