#include "drum_description/kit.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace drum_description
{
namespace
{

class KitReader
{
public:
  explicit KitReader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const YAML::Node& at, const std::string& message) const
  {
    const YAML::Mark mark = at.Mark();
    std::ostringstream out;
    out << source_;
    if (!mark.is_null())
      out << ':' << mark.line + 1 << ':' << mark.column + 1;
    out << ": " << message;
    throw KitError(out.str());
  }

  YAML::Node require(const YAML::Node& map, const std::string& key, const std::string& what) const
  {
    const YAML::Node value = map[key];
    if (!value)
      fail(map, what + " has no '" + key + "'");
    return value;
  }

  template <typename T>
  T scalar(const YAML::Node& node, const std::string& key) const
  {
    if (!node.IsScalar())
      fail(node, "'" + key + "' must be a single value");
    try
    {
      return node.as<T>();
    }
    catch (const YAML::Exception&)
    {
      fail(node, "'" + key + "' has a value of the wrong type: '" + node.Scalar() + "'");
    }
  }

  double number(const YAML::Node& map, const std::string& key, const std::string& what) const
  {
    const YAML::Node node = require(map, key, what);
    const double value = scalar<double>(node, key);
    if (!std::isfinite(value))
      fail(node, "'" + key + "' must be finite");
    return value;
  }

  double optionalNumber(const YAML::Node& map, const std::string& key, double fallback) const
  {
    return map[key] ? number(map, key, "") : fallback;
  }

  double positive(const YAML::Node& map, const std::string& key, const std::string& what) const
  {
    const double value = number(map, key, what);
    if (value <= 0.0)
      fail(map[key], "'" + key + "' must be positive, got " + map[key].Scalar());
    return value;
  }

  std::array<double, 3> triple(const YAML::Node& map, const std::string& key, const std::string& what) const
  {
    const YAML::Node node = require(map, key, what);
    if (!node.IsSequence() || node.size() != 3)
      fail(node, "'" + key + "' must be a list of three numbers");
    std::array<double, 3> out{};
    for (std::size_t i = 0; i < 3; ++i)
    {
      out[i] = scalar<double>(node[i], key);
      if (!std::isfinite(out[i]))
        fail(node[i], "'" + key + "' must be finite");
    }
    return out;
  }

  std::string text(const YAML::Node& map, const std::string& key, const std::string& what) const
  {
    return scalar<std::string>(require(map, key, what), key);
  }

  SynthParams synth(const YAML::Node& node, const std::string& what) const
  {
    if (!node.IsMap())
      fail(node, what + ": 'synth' must be a mapping");
    static const std::set<std::string> voices = { "membrane", "snare", "hihat", "crash", "ride" };
    SynthParams s;
    s.voice = text(node, "voice", what + " synth");
    if (!voices.count(s.voice))
      fail(node["voice"], "unknown voice '" + s.voice + "' (membrane snare hihat crash ride)");
    s.pitch_hz = positive(node, "pitch_hz", what + " synth");
    s.decay_s = positive(node, "decay_s", what + " synth");
    s.noise_level = optionalNumber(node, "noise_level", 0.0);
    s.noise_decay_s = optionalNumber(node, "noise_decay_s", s.decay_s);
    s.brightness = optionalNumber(node, "brightness", 0.5);
    s.gain = optionalNumber(node, "gain", 1.0);
    if (node["sample"])
      s.sample = scalar<std::string>(node["sample"], "sample");
    return s;
  }

  Drum drum(const YAML::Node& node) const
  {
    if (!node.IsMap())
      fail(node, "each drum must be a mapping");
    Drum d;
    d.code = text(node, "code", "a drum");
    const std::string what = "drum " + d.code;
    d.name = text(node, "name", what);
    d.stick = text(node, "stick", what);
    if (d.stick != "left" && d.stick != "right")
      fail(node["stick"], what + ": stick must be 'left' or 'right', got '" + d.stick + "'");
    d.position = triple(node, "position", what);
    d.rpy = node["rpy"] ? triple(node, "rpy", what) : std::array<double, 3>{ 0, 0, 0 };
    d.radius = positive(node, "radius", what);
    d.shell_depth = positive(node, "shell_depth", what);
    d.colour = triple(node, "colour", what);
    for (double c : d.colour)
      if (c < 0.0 || c > 1.0)
        fail(node["colour"], what + ": colour components must lie in 0..1");
    d.restitution = number(node, "restitution", what);
    if (d.restitution < 0.0 || d.restitution > 1.0)
      fail(node["restitution"], what + ": restitution must lie in 0..1");
    d.synth = synth(require(node, "synth", what), what);
    return d;
  }

private:
  std::string source_;
};

}  // namespace

Kit Kit::fromString(const std::string& yaml_text, const std::string& source)
{
  YAML::Node root;
  try
  {
    root = YAML::Load(yaml_text);
  }
  catch (const YAML::ParserException& e)
  {
    throw KitError(source + ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1) + ": " +
                   e.msg);
  }
  const KitReader reader(source);
  if (!root.IsMap())
    reader.fail(root, "a kit must be a mapping with 'frame' and 'drums'");
  Kit kit;
  kit.frame_ = reader.text(root, "frame", "the kit");
  const YAML::Node drums = reader.require(root, "drums", "the kit");
  if (!drums.IsSequence() || drums.size() == 0)
    reader.fail(drums, "'drums' must be a non-empty list");
  for (const YAML::Node& node : drums)
  {
    Drum d = reader.drum(node);
    if (kit.find(d.code))
      reader.fail(node["code"], "drum code '" + d.code + "' appears twice");
    kit.drums_.push_back(std::move(d));
  }
  return kit;
}

Kit Kit::fromFile(const std::string& path)
{
  std::ifstream in(path);
  if (!in)
    throw KitError(path + ": cannot open the kit file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return fromString(buffer.str(), path);
}

const Drum* Kit::find(const std::string& code) const
{
  for (const Drum& d : drums_)
    if (d.code == code)
      return &d;
  return nullptr;
}

std::string Kit::codeList() const
{
  std::string out;
  for (const Drum& d : drums_)
    out += (out.empty() ? "" : " ") + d.code;
  return out;
}

}  // namespace drum_description
