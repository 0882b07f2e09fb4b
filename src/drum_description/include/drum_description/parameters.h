// Parameters as the nodes read them, without ROS: a plain map from names to values, each name relative to
// the namespace the map was read in. The nodes fill it from the parameter server (ros_parameters.h); tests
// fill it by hand. Every accessor checks the type and the range, and its error names the parameter with its
// resolved name ("parameter /drum_sim/physics_step = 0.500000 must lie in [0.000010, 0.010000]").
#pragma once

#include "drum_description/error.h"

#include <map>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

namespace drum_description
{

// A parameter problem; what() names the parameter.
using ParameterError = drum_description::Error<struct ParameterErrorTag>;

// One value of the parameter server. A struct is not a value: its members are entries of their own,
// "camera/rate" for the member rate of camera. std::monostate stands for any other type (a list of numbers,
// a date), which no accessor accepts.
using ParameterValue = std::variant<std::monostate, bool, int, double, std::string, std::vector<std::string>>;

class Parameters
{
public:
  // `values` by name relative to `ns`, the resolved namespace they were read in ("/" or "/drum_sim").
  explicit Parameters(std::map<std::string, ParameterValue> values = {}, std::string ns = "/");

  bool has(const std::string& name) const { return values_.count(name) > 0; }

  // The value of `name`, or `fallback` where it is not set; throws ParameterError where it has another type
  // or lies outside [lo, hi] (an integer is a number too).
  double number(const std::string& name, double fallback, double lo, double hi) const;
  int integer(const std::string& name, int fallback, int lo, int hi) const;
  bool flag(const std::string& name, bool fallback) const;
  std::string text(const std::string& name, const std::string& fallback) const;
  std::vector<std::string> texts(const std::string& name) const;  // empty where not set

  // A string that must be set; `hint` says where it normally comes from.
  std::string requiredText(const std::string& name, const std::string& hint) const;

  // The names directly below `name` ("ready_pose" -> the joints of ready_pose/<joint>[/...]), sorted.
  std::vector<std::string> children(const std::string& name) const;

  // "/ns/name", and "parameter /ns/name" for messages.
  std::string resolve(const std::string& name) const;
  std::string where(const std::string& name) const { return "parameter " + resolve(name); }

private:
  const ParameterValue* find(const std::string& name) const;
  // The value of `name` as a T; nullptr where it is not set; throws "... must be <expected>" where it is not a T.
  template <typename T>
  const T* typed(const std::string& name, const char* expected) const
  {
    const ParameterValue* v = find(name);
    if (!v)
      return nullptr;
    const T* x = std::get_if<T>(v);
    if (!x)
      throw ParameterError(where(name) + " must be " + expected);
    return x;
  }

  std::map<std::string, ParameterValue> values_;
  std::string ns_;
};

}  // namespace drum_description
