cmake_minimum_required(VERSION 3.10)
project(drum_recording)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(catkin REQUIRED COMPONENTS roscpp rosbag topic_tools drum_msgs sensor_msgs tf2_msgs)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES ${PROJECT_NAME}
  CATKIN_DEPENDS rosbag topic_tools)

# One trial's bag (rosbag's C++ API, no master): written as messages come, latched topics re-written, coverage
# of the sim-time streams tracked.
add_library(${PROJECT_NAME} src/trial_bag.cpp)
target_include_directories(${PROJECT_NAME} PUBLIC include ${catkin_INCLUDE_DIRS})
target_link_libraries(${PROJECT_NAME} PUBLIC ${catkin_LIBRARIES})
add_dependencies(${PROJECT_NAME} ${catkin_EXPORTED_TARGETS})
target_compile_options(${PROJECT_NAME} PRIVATE -Wall -Wextra)

# The node: the start and stop services around the library.
add_executable(trial_recorder src/trial_recorder_node.cpp)
target_link_libraries(trial_recorder ${PROJECT_NAME} ${catkin_LIBRARIES})
add_dependencies(trial_recorder ${catkin_EXPORTED_TARGETS})

install(TARGETS ${PROJECT_NAME} trial_recorder
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_trial_bag test/test_trial_bag.cpp)
  target_link_libraries(test_trial_bag ${PROJECT_NAME} GTest::gtest_main)
endif()
