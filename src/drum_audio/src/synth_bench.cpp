// synth_bench: how many times faster than real time the synth renders, the way drum_synth drives it (one
// render per 10 ms DrumHits window, hits added as their window arrives). Prints a table; --json writes it.
#include "drum_audio/drum_synth.h"
#include "drum_audio/timebase.h"
#include "drum_tabs/tab.h"

#include <ros/package.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

namespace
{

const char* kUsage = R"(usage: synth_bench [options]

options:
  --tab FILE      the groove, repeated to fill the time (default: drum_audio's bench/dense_groove.tab)
  --seconds S     seconds of audio per run (default 120)
  --runs N        runs per case; the fastest counts (default 5)
  --json FILE     also write the results as JSON
  -h, --help      this text
)";

struct Case
{
  std::string name;
  double audio_s = 0.0;
  double best_s = 0.0;      // wall time of the fastest run
  double best_cpu_s = 0.0;  // CPU time of the thread in its cheapest run
  double rtf = 0.0;         // by CPU time: other processes share these cores, and wall time counts them
  double rtf_wall = 0.0;
  double ns_per_sample = 0.0;
  double hits_per_s = 0.0;
  float peak = 0.0f;
  double limited_fraction = 0.0;
};

double threadSeconds()
{
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

std::vector<drum_audio::Hit> groove(const drum_tabs::Tab& tab, const drum_audio::DrumSynth& synth, double seconds)
{
  std::vector<drum_audio::Hit> hits;
  const double period = tab.duration();
  for (int rep = 0; rep * period < seconds; ++rep)
    for (const auto& beat : tab.beats)
    {
      const double t = rep * period + beat.time;
      if (t >= seconds)
        continue;
      drum_audio::Hit h;
      h.sample = drum_audio::sampleAtNanos(static_cast<std::uint64_t>(std::llround(t * 1e9)), synth.sampleRate());
      h.drum = synth.drumIndex(beat.drum);
      h.speed = drum_tabs::impactSpeedOf(beat.velocity);
      // Contact points spread over the head, as a robot's would be.
      h.radius = 0.05 + 0.3 * std::fabs(std::sin(0.7 * static_cast<double>(hits.size())));
      hits.push_back(h);
    }
  std::stable_sort(hits.begin(), hits.end(), [](const auto& a, const auto& b) { return a.sample < b.sample; });
  return hits;
}

Case run(const std::string& name, const drum_description::Kit& kit, const drum_audio::SynthConfig& config,
         const std::vector<drum_audio::Hit>& hits, double seconds, std::size_t window, int runs)
{
  Case c;
  c.name = name;
  c.audio_s = seconds;
  c.hits_per_s = hits.size() / seconds;
  c.best_s = c.best_cpu_s = 1e30;
  std::vector<float> out;
  for (int r = 0; r < runs; ++r)
  {
    drum_audio::DrumSynth synth(kit, config);
    const std::uint64_t total =
        drum_audio::sampleAtNanos(static_cast<std::uint64_t>(std::llround(seconds * 1e9)), synth.sampleRate());
    out.assign(std::min<std::uint64_t>(total, window), 0.0f);
    std::size_t next = 0;
    const auto t0 = std::chrono::steady_clock::now();
    const double cpu0 = threadSeconds();
    for (std::uint64_t pos = 0; pos < total;)
    {
      const std::size_t n = static_cast<std::size_t>(std::min<std::uint64_t>(window, total - pos));
      while (next < hits.size() && hits[next].sample < pos + n)
        synth.addHit(hits[next++]);
      synth.render(out.data(), n);
      pos += n;
    }
    const double cpu = threadSeconds() - cpu0;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    c.best_s = std::min(c.best_s, elapsed);
    c.best_cpu_s = std::min(c.best_cpu_s, cpu);
    c.peak = synth.limiterStats().peak_in;
    c.limited_fraction = static_cast<double>(synth.limiterStats().limited) / static_cast<double>(total);
  }
  c.rtf = seconds / c.best_cpu_s;
  c.rtf_wall = seconds / c.best_s;
  c.ns_per_sample = c.best_cpu_s * 1e9 / (seconds * config.sample_rate);
  return c;
}

}  // namespace

int main(int argc, char** argv)
{
  std::string tab_path, json_path;
  double seconds = 120.0;
  int runs = 5;
  for (int i = 1; i < argc; ++i)
  {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc)
      {
        std::cerr << "synth_bench: " << a << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "-h" || a == "--help")
    {
      std::cout << kUsage;
      return 0;
    }
    else if (a == "--tab")
      tab_path = value();
    else if (a == "--seconds")
      seconds = std::atof(value().c_str());
    else if (a == "--runs")
      runs = std::atoi(value().c_str());
    else if (a == "--json")
      json_path = value();
    else
    {
      std::cerr << "synth_bench: unknown argument " << a << "\n";
      return 2;
    }
  }
  if (!(seconds > 0) || runs < 1)
  {
    std::cerr << "synth_bench: --seconds and --runs must be positive\n";
    return 2;
  }
  try
  {
    const std::string audio = ros::package::getPath("drum_audio");
    const std::string description = ros::package::getPath("drum_description");
    if (audio.empty() || description.empty())
      throw std::runtime_error("cannot find the drum_audio and drum_description packages (source the workspace)");
    if (tab_path.empty())
      tab_path = audio + "/bench/dense_groove.tab";
    const auto kit = drum_description::Kit::fromFile(description + "/config/kit.yaml");
    const auto config = drum_audio::SynthConfig::fromFile(audio + "/config/synth.yaml");
    auto quiet = config;
    quiet.noise_level = 0.0;
    const auto tab = drum_tabs::parseTabFile(tab_path, kit);
    const drum_audio::DrumSynth probe(kit, config);
    const auto hits = groove(tab, probe, seconds);
    const std::size_t window = config.sample_rate / 100;

    std::vector<Case> cases;
    // Untimed, so that the first timed case does not pay for warming caches and clocks.
    run("warm-up", kit, config, hits, std::min(seconds, 20.0), window, 1);
    cases.push_back(run("dense groove, 10 ms windows (as the node)", kit, config, hits, seconds, window, runs));
    cases.push_back(run("dense groove, one call", kit, config, hits, seconds, 1u << 30, runs));
    cases.push_back(run("dense groove, noise floor off", kit, quiet, hits, seconds, window, runs));
    cases.push_back(run("noise floor only (no hits)", kit, config, {}, seconds, window, runs));

    std::printf("\nsynth benchmark: %s, %.0f s of audio at %u Hz, fastest of %d runs\n", tab_path.c_str(), seconds,
                config.sample_rate, runs);
    std::printf("%-44s %7s %8s %8s %8s %8s %7s %7s %8s\n", "case", "hits/s", "cpu ms", "wall ms", "x rt cpu",
                "x rt wall", "ns/smp", "peak", "limited");
    for (const auto& c : cases)
      std::printf("%-44s %7.1f %8.2f %8.2f %8.0f %8.0f %7.2f %7.3f %7.3f%%\n", c.name.c_str(), c.hits_per_s,
                  c.best_cpu_s * 1e3, c.best_s * 1e3, c.rtf, c.rtf_wall, c.ns_per_sample, static_cast<double>(c.peak),
                  100.0 * c.limited_fraction);
    std::printf("rtf_synth = %.0f (seconds of audio per CPU second, fastest run; target >= 1000)\n", cases[0].rtf);

    if (!json_path.empty())
    {
      const std::string partial = json_path + ".partial";
      {
        std::ofstream j(partial);
        j << "{\n  \"rtf_synth\": " << cases[0].rtf
          << ",\n  \"target_rtf\": 1000,\n  \"sample_rate\": " << config.sample_rate << ",\n  \"seconds\": " << seconds
          << ",\n  \"runs\": " << runs << ",\n  \"tab\": \"" << tab_path << "\",\n  \"cases\": [\n";
        for (std::size_t i = 0; i < cases.size(); ++i)
        {
          const auto& c = cases[i];
          j << "    {\"name\": \"" << c.name << "\", \"hits_per_s\": " << c.hits_per_s
            << ", \"cpu_s\": " << c.best_cpu_s << ", \"wall_s\": " << c.best_s << ", \"rtf\": " << c.rtf
            << ", \"rtf_wall\": " << c.rtf_wall << ", \"ns_per_sample\": " << c.ns_per_sample
            << ", \"peak\": " << c.peak << ", \"limited_fraction\": " << c.limited_fraction << "}"
            << (i + 1 < cases.size() ? "," : "") << "\n";
        }
        j << "  ]\n}\n";
        if (!j)
          throw std::runtime_error(partial + ": cannot write");
      }
      if (std::rename(partial.c_str(), json_path.c_str()) != 0)
        throw std::runtime_error(json_path + ": cannot rename the partial file to it");
      std::printf("written: %s\n", json_path.c_str());
    }
    return 0;
  }
  catch (const std::exception& e)
  {
    std::cerr << "synth_bench: " << e.what() << "\n";
    return 1;
  }
}
