# The MuJoCo twin of the whole robot (issue 24): plantar::twin (host build only).
find_package(mujoco REQUIRED)
# Debian's libmujoco-dev 2.2.2 lists /usr/include/libqhull_r/ (not shipped, not needed by the
# public headers) in the target's include path, which CMake refuses: drop it.
get_target_property(_mujoco_inc mujoco::mujoco INTERFACE_INCLUDE_DIRECTORIES)
list(FILTER _mujoco_inc EXCLUDE REGEX "libqhull_r")
set_target_properties(mujoco::mujoco PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_mujoco_inc}")
find_package(urdfdom REQUIRED)
find_package(tomlplusplus REQUIRED)

add_library(plantar_twin STATIC src/twin_config.cpp src/mjcf_scene.cpp src/twin_plant.cpp
                         src/drive_board.cpp src/twin_robot.cpp)
add_library(plantar::twin ALIAS plantar_twin)
target_include_directories(plantar_twin PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(plantar_twin SYSTEM PRIVATE ${urdfdom_INCLUDE_DIRS})
target_link_libraries(plantar_twin PUBLIC plantar::common plantar::sim plantar::hw_sim
                             plantar::motor_driver mujoco::mujoco
                      PRIVATE ${urdfdom_LIBRARIES} tomlplusplus::tomlplusplus)
target_compile_definitions(plantar_twin PRIVATE PLANTAR_CONFIG_DIR="${PLANTAR_SOURCE_DIR}/config")
plantar_host_warnings(plantar_twin)
