#include "drum_audio/synth_config.h"

#include "drum_audio/voice.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace drum_audio
{

const std::vector<std::string>& SynthConfig::keys()
{
  static const std::vector<std::string> k = { "sample_rate",       "noise_level",   "seed",        "reference_speed",
                                              "loudness_exponent", "max_level",     "master_gain", "limiter_threshold",
                                              "limiter_release_s", "strike_radius", "silence_db",  "sample_dir" };
  return k;
}

namespace
{

template <typename T>
T get(const YAML::Node& node, const std::string& key, const std::string& source)
{
  try
  {
    return node.as<T>();
  }
  catch (const YAML::Exception&)
  {
    throw SynthError(source + ":" + std::to_string(node.Mark().line + 1) + ": '" + key + "' has the wrong type");
  }
}

}  // namespace

SynthConfig SynthConfig::fromYaml(const std::string& text, const std::string& source)
{
  YAML::Node root;
  try
  {
    root = YAML::Load(text);
  }
  catch (const YAML::Exception& e)
  {
    throw SynthError(source + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  SynthConfig c;
  if (root.IsNull())
    return c;
  if (!root.IsMap())
    throw SynthError(source + ": expected a mapping of synth parameters");
  const std::set<std::string> known(keys().begin(), keys().end());
  for (const auto& item : root)
  {
    const std::string key = item.first.as<std::string>();
    if (!known.count(key))
      throw SynthError(source + ":" + std::to_string(item.first.Mark().line + 1) + ": unknown parameter '" + key + "'");
    const YAML::Node& v = item.second;
    if (key == "sample_rate")
    {
      const long long rate = get<long long>(v, key, source);
      if (rate <= 0 || rate > 1000000)
        throw SynthError(source + ": sample_rate must lie in 1..1000000");
      c.sample_rate = static_cast<std::uint32_t>(rate);
    }
    else if (key == "seed")
    {
      const long long seed = get<long long>(v, key, source);
      if (seed < 0)
        throw SynthError(source + ": seed must not be negative");
      c.seed = static_cast<std::uint64_t>(seed);
    }
    else if (key == "sample_dir")
      c.sample_dir = v.IsNull() ? std::string() : get<std::string>(v, key, source);
    else
    {
      const double x = get<double>(v, key, source);
      if (key == "noise_level")
        c.noise_level = x;
      else if (key == "reference_speed")
        c.reference_speed = x;
      else if (key == "loudness_exponent")
        c.loudness_exponent = x;
      else if (key == "max_level")
        c.max_level = x;
      else if (key == "master_gain")
        c.master_gain = x;
      else if (key == "limiter_threshold")
        c.limiter_threshold = x;
      else if (key == "limiter_release_s")
        c.limiter_release_s = x;
      else if (key == "strike_radius")
        c.strike_radius = x;
      else if (key == "silence_db")
        c.silence_db = x;
    }
  }
  c.validate(source);
  return c;
}

SynthConfig SynthConfig::fromFile(const std::string& path)
{
  std::ifstream in(path);
  if (!in)
    throw SynthError(path + ": cannot open the synth configuration");
  std::stringstream text;
  text << in.rdbuf();
  return fromYaml(text.str(), path);
}

void SynthConfig::validate(const std::string& source) const
{
  auto check = [&](bool ok, const std::string& what) {
    if (!ok)
      throw SynthError(source + ": " + what);
  };
  check(sample_rate >= 8000 && sample_rate <= 384000, "sample_rate must lie in 8000..384000 Hz");
  check(std::isfinite(noise_level) && noise_level >= 0.0 && noise_level <= 1.0, "noise_level must lie in 0..1");
  check(std::isfinite(reference_speed) && reference_speed > 0.0, "reference_speed must be positive");
  check(std::isfinite(loudness_exponent) && loudness_exponent > 0.0 && loudness_exponent <= 4.0,
        "loudness_exponent must lie in (0, 4]");
  check(std::isfinite(max_level) && max_level > 0.0, "max_level must be positive");
  check(std::isfinite(master_gain) && master_gain > 0.0 && master_gain <= 4.0, "master_gain must lie in (0, 4]");
  check(std::isfinite(limiter_threshold) && limiter_threshold > 0.0 && limiter_threshold <= 1.0,
        "limiter_threshold must lie in (0, 1]");
  check(std::isfinite(limiter_release_s) && limiter_release_s > 0.0, "limiter_release_s must be positive");
  check(std::isfinite(strike_radius) && strike_radius >= 0.0 && strike_radius <= 1.0, "strike_radius must lie in 0..1");
  check(std::isfinite(silence_db) && silence_db < -40.0 && silence_db >= -200.0, "silence_db must lie in [-200, -40)");
}

}  // namespace drum_audio
