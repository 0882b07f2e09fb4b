cmake_minimum_required(VERSION 3.10)
project(drum_sim_ode)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(catkin REQUIRED COMPONENTS roscpp rosbag topic_tools drum_msgs drum_description)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES drum_trial_bag
  CATKIN_DEPENDS drum_msgs drum_description)

# Long-lived per-trial recorder for the dataset generator.
add_library(drum_trial_bag src/trial_bag.cpp)
target_include_directories(drum_trial_bag PUBLIC include ${catkin_INCLUDE_DIRS})
target_link_libraries(drum_trial_bag PUBLIC ${catkin_LIBRARIES})
add_dependencies(drum_trial_bag ${catkin_EXPORTED_TARGETS})
add_executable(trial_recorder src/trial_recorder_node.cpp)
target_link_libraries(trial_recorder drum_trial_bag ${catkin_LIBRARIES})

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_trial_bag test/test_trial_bag.cpp)
  target_link_libraries(test_trial_bag drum_trial_bag GTest::gtest_main)
endif()
