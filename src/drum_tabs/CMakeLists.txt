cmake_minimum_required(VERSION 3.10)
project(drum_tabs)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

# ROS-free: the tab format and the loudness -> impact speed rule, over drum_description's kit.
find_package(catkin REQUIRED COMPONENTS drum_description)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES ${PROJECT_NAME}
  CATKIN_DEPENDS drum_description)

add_library(${PROJECT_NAME} src/tab.cpp)
target_include_directories(${PROJECT_NAME} PUBLIC include ${catkin_INCLUDE_DIRS})
target_link_libraries(${PROJECT_NAME} PUBLIC ${catkin_LIBRARIES})
target_compile_options(${PROJECT_NAME} PRIVATE -Wall -Wextra)

install(TARGETS ${PROJECT_NAME} LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(DIRECTORY tabs DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_tab test/test_tab.cpp)
  target_link_libraries(test_tab ${PROJECT_NAME} GTest::gtest_main)
  target_compile_definitions(test_tab PRIVATE FIXTURES="${PROJECT_SOURCE_DIR}/test/fixtures"
    DRUM_DESCRIPTION_DIR="${drum_description_SOURCE_PREFIX}")
endif()
