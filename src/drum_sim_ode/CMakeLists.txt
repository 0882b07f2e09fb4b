cmake_minimum_required(VERSION 3.10)
project(drum_sim_ode)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

# The simulator library is ROS-free: of the workspace it needs only the description (kit, stick kinematics),
# whose include paths and libraries are taken before ROS joins the component list.
find_package(catkin REQUIRED COMPONENTS drum_description)
set(DESCRIPTION_INCLUDE_DIRS ${catkin_INCLUDE_DIRS})
set(DESCRIPTION_LIBRARIES ${catkin_LIBRARIES})
find_package(catkin REQUIRED COMPONENTS roscpp rosgraph_msgs std_msgs geometry_msgs sensor_msgs trajectory_msgs
  tf2_msgs drum_msgs drum_description nodelet pluginlib)
find_package(orocos_kdl REQUIRED)
find_package(urdfdom REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES drum_sim_ode drum_sim_nodelet
  CATKIN_DEPENDS drum_msgs drum_description nodelet
  DEPENDS orocos_kdl urdfdom)

# The ROS-free simulator: world, controller, trajectories, contacts, camera, trial protocol, the node's parameters.
add_library(drum_sim_ode
  src/body_tree.cpp
  src/robot_world.cpp
  src/joint_position_controller.cpp
  src/contact_detector.cpp
  src/simulation.cpp
  src/head_camera_renderer.cpp
  src/trial_runner.cpp
  src/sim_node_params.cpp)
target_include_directories(drum_sim_ode PUBLIC include ${DESCRIPTION_INCLUDE_DIRS} ${orocos_kdl_INCLUDE_DIRS}
  ${urdfdom_INCLUDE_DIRS})
target_link_libraries(drum_sim_ode PUBLIC ${DESCRIPTION_LIBRARIES} ${orocos_kdl_LIBRARIES} ${urdfdom_LIBRARIES}
  PkgConfig::ODE PRIVATE PkgConfig::OSMESA)
target_compile_options(drum_sim_ode PRIVATE -Wall -Wextra)

# The demo strokes (a toy planner of its own) that the tests, bench/sim and save_head_camera play: a support
# library of the build tree, never installed.
add_library(drum_sim_ode_demo STATIC src/demo_trajectory.cpp)
target_link_libraries(drum_sim_ode_demo PUBLIC drum_sim_ode)
target_compile_options(drum_sim_ode_demo PRIVATE -Wall -Wextra)

# The ROS glue (SimNode: parameters and topics only) and the nodelet that holds it, in the plugin library that
# nodelet_plugins.xml names; the stand-alone node links the same library.
add_library(drum_sim_nodelet src/sim_node.cpp src/sim_nodelet.cpp)
target_include_directories(drum_sim_nodelet PUBLIC ${catkin_INCLUDE_DIRS})
target_link_libraries(drum_sim_nodelet PUBLIC drum_sim_ode ${catkin_LIBRARIES})
add_dependencies(drum_sim_nodelet ${catkin_EXPORTED_TARGETS})
target_compile_options(drum_sim_nodelet PRIVATE -Wall -Wextra)

add_executable(drum_sim src/drum_sim_node.cpp)
target_link_libraries(drum_sim drum_sim_nodelet)

# Benchmark driver (bench/sim runs it): physics, physics + camera, and the node seen by a subscriber.
# Its replay of a recorded node (bag and ShapeShifter) is the only use of rosbag here, so only it links them.
find_package(rosbag REQUIRED)
find_package(topic_tools REQUIRED)
add_executable(sim_bench src/sim_bench.cpp)
target_include_directories(sim_bench PRIVATE ${catkin_INCLUDE_DIRS} ${rosbag_INCLUDE_DIRS} ${topic_tools_INCLUDE_DIRS})
target_link_libraries(sim_bench drum_sim_ode_demo ${catkin_LIBRARIES} ${rosbag_LIBRARIES} ${topic_tools_LIBRARIES})
add_dependencies(sim_bench ${catkin_EXPORTED_TARGETS})

# Saves one head-camera frame as a PNG (docs/head_camera_64.png).
add_executable(save_head_camera src/save_head_camera.cpp)
target_include_directories(save_head_camera PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(save_head_camera drum_sim_ode_demo ${OpenCV_LIBS})

# sim_bench and save_head_camera are developer tools of the build tree (bench/sim, the docs' pictures).
install(TARGETS drum_sim_ode drum_sim_nodelet drum_sim
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION}
  PATTERN demo_trajectory.h EXCLUDE)
install(DIRECTORY config launch DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(FILES nodelet_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  foreach(unit joint_trajectory_spline body_tree robot_world joint_position_controller contact_detector simulation demo_trajectory
          head_camera_renderer trial_runner sim_node_params)
    catkin_add_gtest(test_${unit} test/test_${unit}.cpp)
    target_link_libraries(test_${unit} drum_sim_ode_demo GTest::gtest_main)
    target_compile_definitions(test_${unit} PRIVATE
      DRUM_DESCRIPTION_DIR="${drum_description_SOURCE_PREFIX}" DRUM_SIM_ODE_DIR="${PROJECT_SOURCE_DIR}")
  endforeach()
  add_rostest(test/sim.test DEPENDENCIES drum_sim sim_bench)
endif()
