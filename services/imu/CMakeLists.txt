add_library(lunar_imu_core STATIC core/imu_core.cpp core/error_model.cpp core/resume.cpp)
target_include_directories(lunar_imu_core PUBLIC core/include)
target_link_libraries(lunar_imu_core PUBLIC lunar::common Eigen3::Eigen PRIVATE lunar_warnings)

add_executable(lunar-imu main.cpp node/imu_node.cpp)
target_include_directories(lunar-imu PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lunar-imu PRIVATE lunar_imu_core lunar::dds spdlog::spdlog lunar_warnings)
