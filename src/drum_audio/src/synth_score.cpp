// synth_score TAB OUT.wav: a tab's ideal audio, rendered straight from its score with the impact speeds
// the planner aims for. This is the desired audio of a tab the robot never played, so it goes through
// the very synth (and chunk-invariant rendering) that drum_synth runs on a recorded trial.
#include "drum_audio/drum_synth.h"
#include "drum_audio/timebase.h"
#include "drum_audio/wav_io.h"
#include "drum_tabs/tab.h"

#include <ros/package.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

namespace
{

const char* kUsage = R"(usage: synth_score TAB OUT.wav [options]

Renders the tab's ideal audio (every beat at its time, at the impact speed the planner aims for) to a
mono WAV file. OUT.wav is written as OUT.wav.partial and renamed when complete.

options:
  --noise LEVEL   RMS of the background noise floor (0 turns it off; default: the config's noise_level)
  --seed N        seed of the noise (default: the config's seed)
  --kit FILE      kit description (default: drum_description's config/kit.yaml)
  --config FILE   synth parameters (default: drum_audio's config/synth.yaml)
  --tail S        seconds after the tab's last cell (default 1.0)
  --duration S    total length in seconds from sim time 0 (instead of the tab's length plus --tail)
  --radius F      where the sticks strike, as a fraction of each drum's radius (default: the config's
                  strike_radius)
  --pcm16         16-bit PCM instead of 32-bit float samples
  --hits          print the hits it renders to stdout as CSV: time_ns,drum,stick,speed,sample
  -h, --help      this text
)";

[[noreturn]] void usageError(const std::string& message)
{
  std::cerr << "synth_score: " << message << "\n(synth_score --help for usage)\n";
  std::exit(2);
}

double number(const std::string& option, const char* text)
{
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  if (end == text || *end != '\0' || !std::isfinite(v))
    usageError(option + " needs a number, got '" + text + "'");
  return v;
}

std::string packageFile(const std::string& package, const std::string& relative, const std::string& option)
{
  const std::string dir = ros::package::getPath(package);
  if (dir.empty())
    usageError("cannot find the ROS package " + package + " (source the workspace, or give " + option + ")");
  return dir + "/" + relative;
}

std::string directoryOf(const std::string& path)
{
  const auto slash = path.rfind('/');
  return slash == std::string::npos ? "." : path.substr(0, slash);
}

}  // namespace

int main(int argc, char** argv)
{
  std::vector<std::string> positional;
  std::optional<double> noise, tail, duration, radius;
  std::optional<long long> seed;
  std::string kit_path, config_path;
  bool pcm16 = false, print_hits = false;
  for (int i = 1; i < argc; ++i)
  {
    const std::string a = argv[i];
    auto value = [&]() -> const char* {
      if (i + 1 >= argc)
        usageError(a + " needs a value");
      return argv[++i];
    };
    if (a == "-h" || a == "--help")
    {
      std::cout << kUsage;
      return 0;
    }
    else if (a == "--noise")
      noise = number(a, value());
    else if (a == "--seed")
    {
      // The node's ~seed is a ROS int parameter: the same range here, so that any seed can be replayed there.
      const std::string s = value();
      if (s.empty() || s.size() > 10 || s.find_first_not_of("0123456789") != std::string::npos ||
          std::stoll(s) > 2147483647LL)
        usageError("--seed needs an integer from 0 to 2147483647, got '" + s + "'");
      seed = std::stoll(s);
    }
    else if (a == "--kit")
      kit_path = value();
    else if (a == "--config")
      config_path = value();
    else if (a == "--tail")
      tail = number(a, value());
    else if (a == "--duration")
      duration = number(a, value());
    else if (a == "--radius")
      radius = number(a, value());
    else if (a == "--pcm16")
      pcm16 = true;
    else if (a == "--hits")
      print_hits = true;
    else if (a.size() > 1 && a[0] == '-')
      usageError("unknown option " + a);
    else
      positional.push_back(a);
  }
  if (positional.size() != 2)
    usageError("expected TAB and OUT.wav");
  const std::string& tab_path = positional[0];
  const std::string& out_path = positional[1];
  if (tail && *tail < 0)
    usageError("--tail must not be negative");
  if (duration && *duration <= 0)
    usageError("--duration must be positive");
  if (radius && (*radius < 0 || *radius > 1))
    usageError("--radius must lie in 0..1");

  try
  {
    if (kit_path.empty())
      kit_path = packageFile("drum_description", "config/kit.yaml", "--kit");
    if (config_path.empty())
      config_path = packageFile("drum_audio", "config/synth.yaml", "--config");
    const auto kit = drum_description::Kit::fromFile(kit_path);
    auto config = drum_audio::SynthConfig::fromFile(config_path);
    if (noise)
      config.noise_level = *noise;
    if (seed)
      config.seed = static_cast<std::uint64_t>(*seed);
    if (radius)
      config.strike_radius = *radius;
    if (config.sample_dir.empty())
      config.sample_dir = directoryOf(kit_path);
    config.validate("synth_score options");
    const auto tab = drum_tabs::parseTabFile(tab_path, kit);

    drum_audio::DrumSynth synth(kit, config);
    const std::uint32_t rate = synth.sampleRate();
    const double seconds = duration ? *duration : tab.duration() + (tail ? *tail : 1.0);
    const std::uint64_t total =
        drum_audio::sampleAtNanos(static_cast<std::uint64_t>(std::llround(seconds * 1e9)), rate);
    for (const auto& beat : tab.beats)
    {
      // Through integer nanoseconds, as a DrumHit stamp would be.
      const auto ns = static_cast<std::uint64_t>(std::llround(beat.time * 1e9));
      drum_audio::Hit hit;
      hit.sample = drum_audio::sampleAtNanos(ns, rate);
      hit.drum = synth.drumIndex(beat.drum);
      hit.speed = drum_tabs::impactSpeedOf(beat.velocity);
      hit.radius = config.strike_radius;
      if (hit.sample >= total)
        continue;
      synth.addHit(hit);
      if (print_hits)
        std::printf("%llu,%s,%s,%.17g,%llu\n", static_cast<unsigned long long>(ns), beat.drum.c_str(),
                    beat.stick.c_str(), hit.speed, static_cast<unsigned long long>(hit.sample));
    }

    drum_audio::WavWriter wav(out_path, rate,
                              pcm16 ? drum_audio::WavWriter::Format::Pcm16 : drum_audio::WavWriter::Format::Float32);
    std::vector<float> block(1 << 14);
    for (std::uint64_t done = 0; done < total;)
    {
      const std::size_t n = static_cast<std::size_t>(std::min<std::uint64_t>(block.size(), total - done));
      synth.render(block.data(), n);
      wav.write(block.data(), n);
      done += n;
    }
    wav.commit();
    const auto& stats = synth.limiterStats();
    std::fprintf(stderr, "synth_score: %s: %zu beats, %.3f s at %u Hz, peak %.3f%s\n", out_path.c_str(),
                 tab.beats.size(), static_cast<double>(total) / rate, rate, static_cast<double>(stats.peak_in),
                 stats.limited ? " (limited)" : "");
    return 0;
  }
  catch (const std::exception& e)
  {
    std::cerr << "synth_score: " << e.what() << "\n";
    return 1;
  }
}
