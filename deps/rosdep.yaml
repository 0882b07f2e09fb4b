# Where every dependency of the workspace comes from on Debian 12 (bookworm): one line a key, in rosdep's
# own source format, so that `rosdep` can read this file too (a yaml line in /etc/ros/rosdep/sources.list.d).
# scripts/setup.sh installs exactly what this file names for the keys that the package.xml files use
# (scripts/deps.sh resolves them); a key that a package.xml uses and this file lacks stops the set-up, and
# test/test_deps.py fails. Debian splits one ROS package into several: the C++ headers (lib*-dev), the Python
# module (python3-*) and the message definitions (ros-*-msgs), which generate_messages needs at build time.
#
# The workspace itself: the compilers and tools that set-up and the scripts use, whatever the packages say.
drumsim-workspace: {debian: [build-essential, cmake, pkg-config, python3-venv, python3-pip, procps, clang-format, catkin-lint]}
# ... and the workspace's pip-only tools: ruff, the Python linter and formatter of scripts/lint.sh
drumsim-workspace-pip: {debian: {pip: {packages: [ruff==0.17.7]}}}
catkin: {debian: [catkin, ros-cmake-modules]}
# ROS core
roscpp: {debian: [libroscpp-dev, librosconsole-dev]}
xmlrpcpp: {debian: [libxmlrpcpp-dev]}
roslib: {debian: [libroslib-dev, python3-rospkg]}
rospy: {debian: [python3-rospy]}
rosbag: {debian: [librosbag-dev, python3-rosbag]}
roslaunch: {debian: [python3-roslaunch, python3-rosmaster, rosout]}
rosbash: {debian: [rosbash]}
rostopic: {debian: [python3-rostopic]}
rosnode: {debian: [python3-rosnode]}
rosparam: {debian: [python3-rosparam]}
rosgraph: {debian: [python3-rosgraph]}
topic_tools: {debian: [libtopic-tools-dev]}
nodelet: {debian: [libnodeletlib-dev, libnodeletlib-tools, python3-nodelet]}
pluginlib: {debian: [pluginlib-dev]}
message_generation: {debian: [ros-message-generation, python3-genmsg, python3-gencpp, python3-genpy]}
message_runtime: {debian: [ros-message-runtime]}
robot_state_publisher: {debian: [ros-robot-state-publisher]}
tf2_ros: {debian: [libtf2-ros-dev, python3-tf2-ros]}
rostest: {debian: [librostest-dev, python3-rostest]}
# viewing: rviz, and ffmpeg (H.264/AAC encoding, ffprobe, the X11 screenshots of the rviz test) on an Xvfb display
rviz: {debian: [rviz]}
ffmpeg: {debian: [ffmpeg]}
xvfb: {debian: [xvfb]}
# messages
std_msgs: {debian: [libstd-msgs-dev, python3-std-msgs, ros-std-msgs]}
geometry_msgs: {debian: [libgeometry-msgs-dev, python3-geometry-msgs, ros-geometry-msgs]}
sensor_msgs: {debian: [libsensor-msgs-dev, python3-sensor-msgs, ros-sensor-msgs]}
trajectory_msgs: {debian: [libtrajectory-msgs-dev, python3-trajectory-msgs, ros-trajectory-msgs]}
rosgraph_msgs: {debian: [libros-rosgraph-msgs-dev, python3-rosgraph-msgs, ros-rosgraph-msgs]}
tf2_msgs: {debian: [libtf2-msgs-dev, python3-tf2-msgs, ros-tf2-msgs]}
visualization_msgs: {debian: [libvisualization-msgs-dev, python3-visualization-msgs, ros-visualization-msgs]}
# C++ libraries
orocos_kdl: {debian: [liborocos-kdl-dev]}
kdl_parser: {debian: [libkdl-parser-dev]}
urdfdom: {debian: [liburdfdom-dev]}
liburdfdom-tools: {debian: [liburdfdom-tools]}
eigen: {debian: [libeigen3-dev]}
yaml-cpp: {debian: [libyaml-cpp-dev]}
gtest: {debian: [libgtest-dev]}
libode-dev: {debian: [libode-dev]}
libosmesa6-dev: {debian: [libosmesa6-dev]}
libopencv-dev: {debian: [libopencv-dev]}
libsndfile1-dev: {debian: [libsndfile1-dev]}
# Python
python3-numpy: {debian: [python3-numpy]}
python3-yaml: {debian: [python3-yaml]}
python3-torch: {debian: [python3-torch]}
python3-scipy: {debian: [python3-scipy]}
python3-matplotlib: {debian: [python3-matplotlib]}
python3-tqdm: {debian: [python3-tqdm]}
python3-mir-eval: {debian: [python3-mir-eval]}
python3-soundfile: {debian: [python3-soundfile]}
python3-mido: {debian: [python3-mido]}
python3-pytest: {debian: [python3-pytest]}
python3-catkin-pkg: {debian: [python3-catkin-pkg]}
python3-rospkg: {debian: [python3-rospkg]}
# not in Debian: pip installs it into the workspace's venv (made with Debian's python3 and its site packages)
python3-rosbags-pip: {debian: {pip: {packages: [rosbags==0.11.9]}}}
