// A message as a recorder subscribed to any type receives it: a topic_tools::ShapeShifter of its bytes.
#pragma once

#include <ros/serialization.h>
#include <topic_tools/shape_shifter.h>

#include <cstdint>
#include <vector>

template <typename M>
topic_tools::ShapeShifter shapeShift(const M& message)
{
  const std::uint32_t size = ros::serialization::serializationLength(message);
  std::vector<std::uint8_t> buffer(size);
  ros::serialization::OStream out(buffer.data(), size);
  ros::serialization::serialize(out, message);
  topic_tools::ShapeShifter shifter;
  shifter.morph(ros::message_traits::md5sum<M>(), ros::message_traits::datatype<M>(),
                ros::message_traits::definition<M>(), "");
  ros::serialization::IStream in(buffer.data(), size);
  shifter.read(in);
  return shifter;
}
