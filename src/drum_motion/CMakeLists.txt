cmake_minimum_required(VERSION 3.10)
project(drum_motion)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(catkin REQUIRED COMPONENTS drum_msgs drum_description)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES drum_motion
  CATKIN_DEPENDS drum_msgs drum_description)

# ROS-free: tabs, primitives and the strike planner.
add_library(drum_motion src/tab.cpp)
target_include_directories(drum_motion PUBLIC include ${catkin_INCLUDE_DIRS})
target_link_libraries(drum_motion PUBLIC ${catkin_LIBRARIES})

install(TARGETS drum_motion LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  foreach(unit tab)
    catkin_add_gtest(test_${unit} test/test_${unit}.cpp)
    target_link_libraries(test_${unit} drum_motion GTest::gtest_main)
    target_compile_definitions(test_${unit} PRIVATE FIXTURES="${PROJECT_SOURCE_DIR}/test/fixtures"
      DRUM_DESCRIPTION_DIR="${drum_description_SOURCE_PREFIX}")
  endforeach()
endif()
