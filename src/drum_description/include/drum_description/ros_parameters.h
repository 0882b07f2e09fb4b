// The ROS side of parameters.h, for the nodes: reads parameters from the parameter server into a
// drum_description::Parameters. Header-only, so that the drum_description library itself stays ROS-free;
// include it from nodes only (they link roscpp).
#pragma once

#include "drum_description/parameters.h"

#include <ros/node_handle.h>
#include <ros/param.h>

#include <map>
#include <string>
#include <vector>

namespace drum_description
{

// One value of the parameter server into `out`, a struct as one entry per member ("name/member").
inline void addParameter(const std::string& name, XmlRpc::XmlRpcValue value, std::map<std::string, ParameterValue>& out)
{
  switch (value.getType())
  {
    case XmlRpc::XmlRpcValue::TypeBoolean:
      out[name] = static_cast<bool>(value);
      break;
    case XmlRpc::XmlRpcValue::TypeInt:
      out[name] = static_cast<int>(value);
      break;
    case XmlRpc::XmlRpcValue::TypeDouble:
      out[name] = static_cast<double>(value);
      break;
    case XmlRpc::XmlRpcValue::TypeString:
      out[name] = static_cast<std::string>(value);
      break;
    case XmlRpc::XmlRpcValue::TypeArray:
    {
      std::vector<std::string> texts;
      for (int i = 0; i < value.size(); ++i)
      {
        if (value[i].getType() != XmlRpc::XmlRpcValue::TypeString)
        {
          out[name] = std::monostate();
          return;
        }
        texts.push_back(static_cast<std::string>(value[i]));
      }
      out[name] = texts;
      break;
    }
    case XmlRpc::XmlRpcValue::TypeStruct:
      for (auto& member : value)
        addParameter(name.empty() ? member.first : name + "/" + member.first, member.second, out);
      break;
    default:
      out[name] = std::monostate();
  }
}

// The parameters `names` (and what lies below them) of the namespace of `nh`; those not set are left out.
inline Parameters readParameters(const ros::NodeHandle& nh, const std::vector<std::string>& names)
{
  std::map<std::string, ParameterValue> values;
  for (const std::string& name : names)
  {
    XmlRpc::XmlRpcValue value;
    if (nh.getParam(name, value))
      addParameter(name, value, values);
  }
  return Parameters(std::move(values), nh.getNamespace());
}

// Every parameter of the namespace of `nh` (a private node handle: the node's own parameters).
inline Parameters readAllParameters(const ros::NodeHandle& nh)
{
  std::map<std::string, ParameterValue> values;
  XmlRpc::XmlRpcValue value;
  if (ros::param::get(nh.getNamespace(), value) && value.getType() == XmlRpc::XmlRpcValue::TypeStruct)
    addParameter("", value, values);
  return Parameters(std::move(values), nh.getNamespace());
}

}  // namespace drum_description
