cmake_minimum_required(VERSION 3.10)
project(drum_msgs)

set(CMAKE_CXX_STANDARD 17)
find_package(catkin REQUIRED COMPONENTS message_generation std_msgs geometry_msgs)

add_message_files(FILES Beat.msg Score.msg DrumHit.msg DrumHits.msg AudioChunk.msg TrialDone.msg)
add_service_files(FILES PlayTab.srv StartRecording.srv StopRecording.srv)
generate_messages(DEPENDENCIES std_msgs geometry_msgs)

catkin_package(CATKIN_DEPENDS message_runtime std_msgs geometry_msgs)

if(CATKIN_ENABLE_TESTING)
  find_package(rosbag REQUIRED)
  catkin_add_gtest(test_bag_roundtrip test/test_bag_roundtrip.cpp)
  target_include_directories(test_bag_roundtrip PRIVATE ${catkin_INCLUDE_DIRS} ${rosbag_INCLUDE_DIRS})
  target_link_libraries(test_bag_roundtrip ${catkin_LIBRARIES} ${rosbag_LIBRARIES} GTest::gtest_main)
  add_dependencies(test_bag_roundtrip ${PROJECT_NAME}_generate_messages_cpp)
endif()
