cmake_minimum_required(VERSION 3.10)
project(drum_motion)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(catkin REQUIRED COMPONENTS drum_msgs drum_description drum_tabs roscpp roslib std_msgs trajectory_msgs
  rosgraph_msgs nodelet pluginlib)
find_package(orocos_kdl REQUIRED)
find_package(Eigen3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(YAMLCPP REQUIRED IMPORTED_TARGET yaml-cpp)

# The Python tools (random_tab, midi_to_tab) as the importable package drum_motion (src/drum_motion/).
catkin_python_setup()

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES drum_motion drum_planner_nodelet
  CATKIN_DEPENDS drum_msgs drum_description drum_tabs roscpp roslib std_msgs trajectory_msgs rosgraph_msgs nodelet)

# ROS-free: tabs, the robot model, motion primitives, the strike planner and its forward-kinematics check.
add_library(drum_motion src/drummer_model.cpp src/motion_primitives.cpp src/planner_params.cpp
  src/strike_plan.cpp src/strike_planner.cpp src/plan_check.cpp
  src/joint_dynamics.cpp)
target_include_directories(drum_motion PUBLIC include ${drum_description_INCLUDE_DIRS} ${drum_tabs_INCLUDE_DIRS}
  ${EIGEN3_INCLUDE_DIRS})
target_link_libraries(drum_motion PUBLIC ${drum_description_LIBRARIES} ${drum_tabs_LIBRARIES} PRIVATE PkgConfig::YAMLCPP)

# Command-line tools: they find drum_description's and this package's files through roslib, else here.
set(PACKAGE_DIRS DRUM_DESCRIPTION_DIR="${drum_description_SOURCE_PREFIX}" DRUM_MOTION_DIR="${PROJECT_SOURCE_DIR}")
foreach(tool drum_tab make_primitives make_joint_limits)
  add_executable(${tool} src/${tool}.cpp)
  target_include_directories(${tool} PRIVATE ${catkin_INCLUDE_DIRS})
  target_link_libraries(${tool} drum_motion ${roslib_LIBRARIES})
  target_compile_definitions(${tool} PRIVATE ${PACKAGE_DIRS})
endforeach()

# The node: parameters, topics and the play service around the library.
# The ROS glue (PlannerNode) and the nodelet that holds it, in the plugin library that nodelet_plugins.xml names;
# the stand-alone node links the same library.
add_library(drum_planner_nodelet src/planner_node.cpp src/planner_nodelet.cpp)
target_include_directories(drum_planner_nodelet PUBLIC ${catkin_INCLUDE_DIRS})
target_link_libraries(drum_planner_nodelet PUBLIC drum_motion ${catkin_LIBRARIES})
add_dependencies(drum_planner_nodelet ${catkin_EXPORTED_TARGETS})
target_compile_options(drum_planner_nodelet PRIVATE -Wall -Wextra)

add_executable(drum_planner src/drum_planner_node.cpp)
target_link_libraries(drum_planner drum_planner_nodelet)

catkin_install_python(PROGRAMS scripts/midi_to_tab scripts/random_tab DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(TARGETS drum_motion drum_planner_nodelet drum_tab make_primitives make_joint_limits drum_planner
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION} RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(DIRECTORY config launch DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(FILES nodelet_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  foreach(unit motion_primitives strike_planner tabs_in_repository joint_limits)
    catkin_add_gtest(test_${unit} test/test_${unit}.cpp)
    target_link_libraries(test_${unit} drum_motion GTest::gtest_main)
    target_compile_definitions(test_${unit} PRIVATE FIXTURES="${PROJECT_SOURCE_DIR}/test/fixtures"
      TABS_DIR="${drum_tabs_SOURCE_PREFIX}/tabs" ${PACKAGE_DIRS})
  endforeach()
  add_rostest(test/planner_node.test DEPENDENCIES drum_planner)
endif()
