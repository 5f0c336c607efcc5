add_library(lunar_guidance_core STATIC core/guidance_core.cpp core/navigation.cpp core/predictor.cpp)
target_include_directories(lunar_guidance_core PUBLIC core/include)
target_link_libraries(lunar_guidance_core PUBLIC lunar::common lunar::descent Eigen3::Eigen PRIVATE lunar_warnings)

add_executable(lunar-guidance main.cpp node/guidance_node.cpp)
target_include_directories(lunar-guidance PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lunar-guidance PRIVATE lunar_guidance_core lunar::dds spdlog::spdlog lunar_warnings)
