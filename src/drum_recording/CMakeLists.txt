cmake_minimum_required(VERSION 3.10)
project(drum_recording)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(catkin REQUIRED COMPONENTS roscpp rosbag topic_tools drum_msgs rosgraph_msgs sensor_msgs tf2_msgs nodelet
  pluginlib xmlrpcpp)

# Of drum_description, the recorder and the pipeline take only headers (ros_batched_queue.h, batch_scheduling.h).
find_package(drum_description REQUIRED)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES ${PROJECT_NAME} trial_recorder_nodelet drum_ros_master
  CATKIN_DEPENDS rosbag topic_tools nodelet)

# One trial's bag (no master): written as messages come (BagWriter: rosbag's bytes, a chunk at a time), latched
# topics re-written, coverage of the sim-time streams tracked.
add_library(${PROJECT_NAME} src/bag_writer.cpp src/trial_bag.cpp)
target_include_directories(${PROJECT_NAME} PUBLIC include ${catkin_INCLUDE_DIRS})
target_link_libraries(${PROJECT_NAME} PUBLIC ${catkin_LIBRARIES})
add_dependencies(${PROJECT_NAME} ${catkin_EXPORTED_TARGETS})
target_compile_options(${PROJECT_NAME} PRIVATE -Wall -Wextra)

# A ROS master inside the process that needs one (the Master API over XML-RPC), which trial_pipeline --master
# serves.
add_library(drum_ros_master src/ros_master.cpp)
target_include_directories(drum_ros_master PUBLIC include PRIVATE ${catkin_INCLUDE_DIRS})
target_link_libraries(drum_ros_master PUBLIC ${catkin_LIBRARIES})
target_compile_options(drum_ros_master PRIVATE -Wall -Wextra)

# The ROS glue (TrialRecorder: the start and stop services around the library) and the nodelet that holds it, in
# the plugin library that nodelet_plugins.xml names; the stand-alone node links the same library.
add_library(trial_recorder_nodelet src/trial_recorder.cpp src/trial_recorder_nodelet.cpp)
target_include_directories(trial_recorder_nodelet PRIVATE ${drum_description_INCLUDE_DIRS})
target_link_libraries(trial_recorder_nodelet PUBLIC ${PROJECT_NAME} ${catkin_LIBRARIES})
add_dependencies(trial_recorder_nodelet ${catkin_EXPORTED_TARGETS})
target_compile_options(trial_recorder_nodelet PRIVATE -Wall -Wextra)

add_executable(trial_recorder src/trial_recorder_node.cpp)
target_link_libraries(trial_recorder trial_recorder_nodelet)

# The whole pipeline in one process: the four nodelets of one manager, linked and made by it, and the trial protocol
# around them.
find_package(drum_audio REQUIRED)
find_package(drum_motion REQUIRED)
find_package(drum_sim_ode REQUIRED)
add_executable(trial_pipeline src/trial_pipeline.cpp)
target_include_directories(trial_pipeline PRIVATE ${catkin_INCLUDE_DIRS} ${drum_description_INCLUDE_DIRS}
  ${drum_audio_INCLUDE_DIRS} ${drum_motion_INCLUDE_DIRS} ${drum_sim_ode_INCLUDE_DIRS})
target_link_libraries(trial_pipeline trial_recorder_nodelet drum_ros_master ${drum_audio_LIBRARIES} ${drum_motion_LIBRARIES}
  ${drum_sim_ode_LIBRARIES} ${catkin_LIBRARIES})
add_dependencies(trial_pipeline ${catkin_EXPORTED_TARGETS})
target_compile_options(trial_pipeline PRIVATE -Wall -Wextra)

install(TARGETS ${PROJECT_NAME} trial_recorder_nodelet drum_ros_master trial_recorder trial_pipeline
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(FILES nodelet_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(DIRECTORY config DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_trial_bag test/test_trial_bag.cpp)
  target_link_libraries(test_trial_bag ${PROJECT_NAME} GTest::gtest_main)
  catkin_add_gtest(test_bag_writer test/test_bag_writer.cpp)
  target_link_libraries(test_bag_writer ${PROJECT_NAME} GTest::gtest_main)
  catkin_add_gtest(test_ros_master test/test_ros_master.cpp)
  target_include_directories(test_ros_master PRIVATE ${catkin_INCLUDE_DIRS})
  target_link_libraries(test_ros_master drum_ros_master GTest::gtest_main)
  catkin_add_gtest(test_nodelet_plugins test/test_nodelet_plugins.cpp)
  target_include_directories(test_nodelet_plugins PRIVATE ${catkin_INCLUDE_DIRS})
  target_link_libraries(test_nodelet_plugins ${catkin_LIBRARIES} GTest::gtest_main)
endif()
