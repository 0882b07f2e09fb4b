cmake_minimum_required(VERSION 3.10)
project(drum_audio)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

# The synthesis library is ROS-free: it needs only the kit parser. Its include paths and libraries are
# taken before ROS joins the component list.
find_package(catkin REQUIRED COMPONENTS drum_description)
set(KIT_INCLUDE_DIRS ${catkin_INCLUDE_DIRS})
set(KIT_LIBRARIES ${catkin_LIBRARIES})
find_package(catkin REQUIRED COMPONENTS roscpp roslib rosbag sensor_msgs drum_msgs drum_description drum_tabs nodelet
  pluginlib)
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SNDFILE REQUIRED IMPORTED_TARGET sndfile)
pkg_check_modules(YAMLCPP REQUIRED IMPORTED_TARGET yaml-cpp)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES drum_audio drum_synth_nodelet
  CATKIN_DEPENDS drum_msgs drum_description nodelet)

add_library(drum_audio
  src/mode_bank.cpp src/noise_bank.cpp src/modal_voice.cpp src/metal_voice.cpp src/sample_voice.cpp
  src/wav_io.cpp src/synth_config.cpp src/drum_synth.cpp)
target_include_directories(drum_audio PUBLIC include ${KIT_INCLUDE_DIRS})
target_link_libraries(drum_audio PUBLIC ${KIT_LIBRARIES} PRIVATE PkgConfig::SNDFILE PkgConfig::YAMLCPP)
# Determinism: no fused multiply-adds anywhere (the AVX2 and SSE2 paths must round alike) and no
# fast-math reassociation.
target_compile_options(drum_audio PRIVATE -ffp-contract=off -fno-fast-math -Wall -Wextra -Wno-psabi)

# The video: frame timeline, audio window, upscaling, hit labels and the ffmpeg pipe (ROS-free, OpenCV).
add_library(drum_audio_video src/video.cpp)
target_include_directories(drum_audio_video PUBLIC include ${KIT_INCLUDE_DIRS} PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(drum_audio_video PRIVATE ${OpenCV_LIBS})
target_compile_options(drum_audio_video PRIVATE -Wall -Wextra)

# Bags read with rosbag's C++ API, for the tools.
add_library(drum_audio_bag src/bag_audio.cpp)
target_include_directories(drum_audio_bag PUBLIC include ${catkin_INCLUDE_DIRS})
target_link_libraries(drum_audio_bag PUBLIC ${catkin_LIBRARIES})
add_dependencies(drum_audio_bag ${catkin_EXPORTED_TARGETS})

# The ROS glue (SynthNode) and the nodelet that holds it, in the plugin library that nodelet_plugins.xml names;
# the stand-alone node links the same library.
add_library(drum_synth_nodelet src/synth_node.cpp src/synth_nodelet.cpp)
target_include_directories(drum_synth_nodelet PUBLIC ${catkin_INCLUDE_DIRS})
target_link_libraries(drum_synth_nodelet PUBLIC drum_audio ${catkin_LIBRARIES})
add_dependencies(drum_synth_nodelet ${catkin_EXPORTED_TARGETS})
target_compile_options(drum_synth_nodelet PRIVATE -Wall -Wextra)

add_executable(drum_synth src/drum_synth_node.cpp)
target_link_libraries(drum_synth drum_synth_nodelet)

add_executable(synth_score src/synth_score.cpp)
target_include_directories(synth_score PRIVATE ${catkin_INCLUDE_DIRS})
target_link_libraries(synth_score drum_audio ${catkin_LIBRARIES})

add_executable(bag_to_wav src/bag_to_wav.cpp)
target_include_directories(bag_to_wav PRIVATE ${catkin_INCLUDE_DIRS})
target_link_libraries(bag_to_wav drum_audio drum_audio_bag ${catkin_LIBRARIES})
add_dependencies(bag_to_wav ${catkin_EXPORTED_TARGETS})

add_executable(bag_to_video src/bag_to_video.cpp)
target_include_directories(bag_to_video PRIVATE ${catkin_INCLUDE_DIRS})
target_link_libraries(bag_to_video drum_audio drum_audio_video drum_audio_bag ${catkin_LIBRARIES})
add_dependencies(bag_to_video ${catkin_EXPORTED_TARGETS})

add_executable(synth_bench src/synth_bench.cpp)
target_include_directories(synth_bench PRIVATE ${catkin_INCLUDE_DIRS})
target_link_libraries(synth_bench drum_audio ${catkin_LIBRARIES})

install(TARGETS drum_audio drum_audio_video drum_audio_bag drum_synth_nodelet drum_synth synth_score bag_to_wav bag_to_video synth_bench
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(FILES nodelet_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(DIRECTORY config launch bench DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  foreach(unit timebase mode_bank noise_bank modal_voice metal_voice sample_voice limiter wav_io synth_config
               drum_synth)
    catkin_add_gtest(test_${unit} test/test_${unit}.cpp)
    target_link_libraries(test_${unit} drum_audio PkgConfig::SNDFILE PkgConfig::YAMLCPP GTest::gtest_main)
    target_compile_options(test_${unit} PRIVATE -Wno-psabi)
    target_include_directories(test_${unit} PRIVATE ${catkin_INCLUDE_DIRS})
    target_compile_definitions(test_${unit} PRIVATE DRUM_AUDIO_DIR="${PROJECT_SOURCE_DIR}"
      DRUM_DESCRIPTION_DIR="${drum_description_SOURCE_PREFIX}")
  endforeach()
  catkin_add_gtest(test_video test/test_video.cpp)
  target_link_libraries(test_video drum_audio_video drum_audio GTest::gtest_main)
  add_rostest(test/synth_node.test DEPENDENCIES drum_synth synth_score)
endif()
