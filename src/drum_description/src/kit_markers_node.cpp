// kit_markers: the kit of `kit_description` as a latched visualization_msgs/MarkerArray on /drum_kit/markers (in
// the kit's frame, `base`), and each hit of /drum/hits as a short flash on its drum on /drum_kit/hit_markers.
// The markers themselves come from drum_description::kitMarkers / hitFlash (ROS-free, unit-tested).
#include "drum_description/kit.h"
#include "drum_description/kit_markers.h"

#include <drum_msgs/DrumHits.h>
#include <ros/ros.h>
#include <visualization_msgs/MarkerArray.h>

#include <exception>
#include <string>

namespace
{

visualization_msgs::Marker toMsg(const drum_description::MarkerSpec& s, const std::string& frame)
{
  visualization_msgs::Marker m;
  m.header.frame_id = frame;  // stamp 0: the latest transform, so a latched kit shows at any time of a replay
  m.ns = s.ns;
  m.id = s.id;
  m.type = s.shape == drum_description::MarkerSpec::Shape::Cylinder ? visualization_msgs::Marker::CYLINDER
                                                                    : visualization_msgs::Marker::TEXT_VIEW_FACING;
  m.action = visualization_msgs::Marker::ADD;
  m.pose.position.x = s.position[0];
  m.pose.position.y = s.position[1];
  m.pose.position.z = s.position[2];
  m.pose.orientation.x = s.orientation[0];
  m.pose.orientation.y = s.orientation[1];
  m.pose.orientation.z = s.orientation[2];
  m.pose.orientation.w = s.orientation[3];
  m.scale.x = s.scale[0];
  m.scale.y = s.scale[1];
  m.scale.z = s.scale[2];
  m.color.r = static_cast<float>(s.rgba[0]);
  m.color.g = static_cast<float>(s.rgba[1]);
  m.color.b = static_cast<float>(s.rgba[2]);
  m.color.a = static_cast<float>(s.rgba[3]);
  m.text = s.text;
  m.lifetime = ros::Duration(s.lifetime_s);
  m.frame_locked = false;
  return m;
}

}  // namespace

int main(int argc, char** argv)
{
  ros::init(argc, argv, "kit_markers");
  ros::NodeHandle nh, pnh("~");
  try
  {
    std::string key, text;
    if (!nh.searchParam("kit_description", key) || !nh.getParam(key, text))
      throw std::runtime_error(
          "the parameter kit_description is not set (drum_description/launch/description.launch "
          "loads it)");
    const drum_description::Kit kit = drum_description::Kit::fromString(text, "kit_description");

    visualization_msgs::MarkerArray array;
    for (const auto& s : drum_description::kitMarkers(kit))
      array.markers.push_back(toMsg(s, kit.frame()));
    ros::Publisher kit_pub = nh.advertise<visualization_msgs::MarkerArray>("drum_kit/markers", 1, true);
    kit_pub.publish(array);
    // rviz clears every display when sim time jumps back (a looped `rosbag play`), and a latched message is not sent
    // again to a subscriber that has it: so the kit is sent again every wall second.
    ros::WallTimer republish =
        nh.createWallTimer(ros::WallDuration(1.0), [&](const ros::WallTimerEvent&) { kit_pub.publish(array); });

    ros::Publisher hit_pub = nh.advertise<visualization_msgs::MarkerArray>("drum_kit/hit_markers", 10);
    int unknown = 0;
    ros::Subscriber sub =
        nh.subscribe<drum_msgs::DrumHits>("drum/hits", 100, [&](const drum_msgs::DrumHits::ConstPtr& msg) {
          if (msg->hits.empty())
            return;
          visualization_msgs::MarkerArray flashes;
          for (const auto& h : msg->hits)
          {
            if (!kit.find(h.drum))
            {
              if (unknown++ < 5)
                ROS_WARN("kit_markers: a hit on drum '%s', which the kit does not have (%s)", h.drum.c_str(),
                         kit.codeList().c_str());
              continue;
            }
            auto m = toMsg(drum_description::hitFlash(kit, h.drum), kit.frame());
            m.header.stamp = h.stamp;
            flashes.markers.push_back(m);
          }
          if (!flashes.markers.empty())
            hit_pub.publish(flashes);
        });
    ROS_INFO("kit_markers: %zu drums of the kit in frame %s on %s", kit.drums().size(), kit.frame().c_str(),
             kit_pub.getTopic().c_str());
    ros::spin();
  }
  catch (const std::exception& e)
  {
    ROS_FATAL("kit_markers: %s", e.what());
    return 2;
  }
  return 0;
}
