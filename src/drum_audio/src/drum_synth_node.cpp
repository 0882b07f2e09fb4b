// drum_synth: the synth as a stand-alone node (the nodelet drum_audio/SynthNodelet is the same SynthNode).
#include "drum_audio/synth_node.h"

#include <ros/ros.h>

int main(int argc, char** argv)
{
  ros::init(argc, argv, "drum_synth");
  try
  {
    drum_audio::SynthNode node(ros::NodeHandle(), ros::NodeHandle("~"));
    ros::spin();
  }
  catch (const std::exception& e)
  {
    ROS_FATAL("drum_synth: %s", e.what());
    return 1;
  }
  return 0;
}
