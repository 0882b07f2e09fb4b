// The planner's parameters: their ranges, and reading them from config/planner.yaml or the node's parameters.
#include "drum_motion/strike_planner.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace drum_motion
{

namespace
{
struct ParamSpec
{
  const char* name;
  double PlannerParams::*field;
  double min, max;
  bool min_open;  // the minimum itself is not allowed
};

const std::vector<ParamSpec>& paramSpecs()
{
  static const std::vector<ParamSpec> specs{
    { "sample_period", &PlannerParams::sample_period, 0.0, 0.05, true },
    { "time_advance", &PlannerParams::time_advance, -0.05, 0.1, false },
    { "extra_depth", &PlannerParams::extra_depth, 0.0, 0.02, false },
    { "contact_deceleration", &PlannerParams::contact_deceleration, 0.0, 100.0, false },
    { "velocity_scale", &PlannerParams::velocity_scale, 0.0, 1.0, true },
    { "acceleration_scale", &PlannerParams::acceleration_scale, 0.0, 1.0, true },
    { "position_margin", &PlannerParams::position_margin, 0.0, 0.3, false },
    { "transition_time", &PlannerParams::transition_time, 0.05, 5.0, false },
    { "touch_margin", &PlannerParams::touch_margin, 0.0, 0.01, false },
    { "touch_check_period", &PlannerParams::touch_check_period, 1e-4, 0.05, false },
  };
  return specs;
}

const ParamSpec& specOf(const std::string& name)
{
  for (const ParamSpec& s : paramSpecs())
    if (name == s.name)
      return s;
  std::string known;
  for (const ParamSpec& s : paramSpecs())
    known += std::string(known.empty() ? "" : " ") + s.name;
  throw std::invalid_argument("unknown planner parameter '" + name + "' (" + known + ")");
}
}  // namespace

const std::vector<std::string>& PlannerParams::names()
{
  static const std::vector<std::string> n = [] {
    std::vector<std::string> v;
    for (const ParamSpec& s : paramSpecs())
      v.push_back(s.name);
    return v;
  }();
  return n;
}

const std::vector<std::string>& PlannerParams::nodeKeys()
{
  static const std::vector<std::string> keys{ "tab", "primitives", "wait_timeout" };
  return keys;
}

double PlannerParams::get(const std::string& name) const
{
  return this->*specOf(name).field;
}

void PlannerParams::set(const std::string& name, double value)
{
  const ParamSpec& s = specOf(name);
  if (!std::isfinite(value) || value < s.min || (s.min_open && value == s.min) || value > s.max)
  {
    char buf[160];
    std::snprintf(buf, sizeof buf, "planner parameter %s = %g is out of range %s%g .. %g]", s.name, value,
                  s.min_open ? "(" : "[", s.min, s.max);
    throw std::invalid_argument(buf);
  }
  this->*s.field = value;
}

PlannerParams PlannerParams::fromYaml(const std::string& text, const std::string& source)
{
  PlannerParams params;
  YAML::Mark mark;
  try
  {
    const YAML::Node root = YAML::Load(text);
    if (root.IsNull())
      return params;
    if (!root.IsMap())
      throw std::invalid_argument("expected a map of planner parameters");
    for (const auto& entry : root)
    {
      mark = entry.first.Mark();
      const std::string key = entry.first.as<std::string>();
      const auto& node_keys = nodeKeys();
      if (std::find(node_keys.begin(), node_keys.end(), key) == node_keys.end())
        params.set(key, entry.second.as<double>());
    }
  }
  catch (const YAML::Exception& e)
  {
    throw std::invalid_argument(source + ":" + std::to_string(e.mark.line + 1) + ":" +
                                std::to_string(e.mark.column + 1) + ": " + e.msg);
  }
  catch (const std::invalid_argument& e)
  {
    throw std::invalid_argument(source + ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1) +
                                ": " + e.what());
  }
  return params;
}

PlannerParams PlannerParams::fromFile(const std::string& path)
{
  std::ifstream in(path);
  if (!in)
    throw std::invalid_argument(path + ": cannot open the planner parameters");
  std::stringstream text;
  text << in.rdbuf();
  return fromYaml(text.str(), path);
}

}  // namespace drum_motion
