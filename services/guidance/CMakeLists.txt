# The guidance core links lunar::common_core and lunar::descent only, never lunar::common: the
# scenario header is not on its include path, so the build itself proves that the flight
# software cannot see the world's configuration.
# One file per part (README "Module layout"): the mode machine in guidance_core.cpp, each phase a
# set of free functions on its own state.
add_library(lunar_guidance_core STATIC
  core/guidance_core.cpp core/config.cpp core/operator_commands.cpp core/frame.cpp core/command.cpp core/ignition_wait.cpp
  core/pitched_braking.cpp core/braking.cpp core/terminal.cpp core/abort.cpp core/open_loop.cpp
  core/navigation.cpp core/predictor.cpp)
target_include_directories(lunar_guidance_core PUBLIC core/include)
target_link_libraries(lunar_guidance_core PUBLIC lunar::common_core lunar::descent Eigen3::Eigen PRIVATE lunar_warnings)
if(LUNAR_BOARD)
  return()  # the board build: the core only
endif()

# Host-side loading of deploy/flight/*.yaml into the core's Config (yaml-cpp).
add_library(lunar_guidance_config STATIC config/flight_config.cpp)
target_include_directories(lunar_guidance_config PUBLIC config/include PRIVATE ${PROJECT_SOURCE_DIR}/common/include)
target_link_libraries(lunar_guidance_config PUBLIC lunar_guidance_core PRIVATE yaml-cpp lunar_warnings)

# The flight computer's DDS messages to and from the core's types (lunar-guidance, lunar-can-bridge).
add_library(lunar_guidance_msg STATIC msg/msg_conversions.cpp)
target_include_directories(lunar_guidance_msg PUBLIC msg/include)
target_link_libraries(lunar_guidance_msg PUBLIC lunar_guidance_core lunar_msgs PRIVATE lunar_warnings)

add_executable(lunar-guidance main.cpp node/guidance_node.cpp)
target_include_directories(lunar-guidance PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lunar-guidance PRIVATE lunar_guidance_config lunar_guidance_core lunar_guidance_msg lunar::dds
                      spdlog::spdlog lunar_warnings)
