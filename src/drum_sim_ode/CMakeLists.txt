cmake_minimum_required(VERSION 3.10)
project(drum_sim_ode)
find_package(catkin REQUIRED COMPONENTS drum_msgs drum_description)
catkin_package(CATKIN_DEPENDS drum_msgs drum_description)
