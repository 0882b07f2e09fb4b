cmake_minimum_required(VERSION 3.10)
project(drum_description)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

# The library is ROS-free (KDL, the kit parser, the description loader, the spline maths); the kit_markers node
# adds roscpp and the messages, and ros_parameters.h (header-only) is the nodes' way from the parameter server.
find_package(catkin REQUIRED COMPONENTS kdl_parser)
set(LIB_INCLUDE_DIRS ${catkin_INCLUDE_DIRS})
set(LIB_LIBRARIES ${catkin_LIBRARIES})
find_package(catkin REQUIRED COMPONENTS kdl_parser roscpp visualization_msgs drum_msgs)
find_package(orocos_kdl REQUIRED)
find_package(urdfdom REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(YAMLCPP REQUIRED IMPORTED_TARGET yaml-cpp)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES drum_description
  CATKIN_DEPENDS kdl_parser
  DEPENDS orocos_kdl urdfdom)

add_library(drum_description src/kit.cpp src/stick_chain.cpp src/kit_markers.cpp src/parameters.cpp
  src/description.cpp)
target_include_directories(drum_description PUBLIC include ${LIB_INCLUDE_DIRS} ${orocos_kdl_INCLUDE_DIRS}
  ${urdfdom_INCLUDE_DIRS})
target_link_libraries(drum_description PUBLIC ${LIB_LIBRARIES} ${orocos_kdl_LIBRARIES} ${urdfdom_LIBRARIES}
  PRIVATE PkgConfig::YAMLCPP)

add_executable(kit_report src/kit_report.cpp)
target_link_libraries(kit_report drum_description)

add_executable(kit_markers src/kit_markers_node.cpp)
target_include_directories(kit_markers PRIVATE ${catkin_INCLUDE_DIRS})
target_link_libraries(kit_markers drum_description ${catkin_LIBRARIES})
add_dependencies(kit_markers ${catkin_EXPORTED_TARGETS})

install(TARGETS drum_description kit_report kit_markers LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(DIRECTORY urdf config launch rviz DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
catkin_install_python(PROGRAMS scripts/generate_urdf.py DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  foreach(unit kit reachability kit_markers quintic parameters description)
    catkin_add_gtest(test_${unit} test/test_${unit}.cpp)
    target_link_libraries(test_${unit} drum_description GTest::gtest_main)
    target_compile_definitions(test_${unit} PRIVATE DRUM_DESCRIPTION_DIR="${PROJECT_SOURCE_DIR}")
  endforeach()
  add_rostest(test/description.test)
  add_rostest(test/kit_markers.test DEPENDENCIES kit_markers)
endif()
