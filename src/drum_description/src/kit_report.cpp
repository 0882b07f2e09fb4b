// kit_report URDF KIT: a table of the kit and how comfortably each stick reaches its drums.
// Exits non-zero, naming the drum, when a drum cannot be struck stick-down with joint-limit margin.
#include "drum_description/kit.h"
#include "drum_description/stick_chain.h"

#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

int main(int argc, char** argv)
{
  if (argc != 3)
  {
    std::cerr << "usage: kit_report URDF KIT_YAML\n";
    return 2;
  }
  constexpr double kMargin = 0.1;
  try
  {
    std::ifstream in(argv[1]);
    if (!in)
      throw std::runtime_error(std::string(argv[1]) + ": cannot open the URDF");
    std::stringstream urdf;
    urdf << in.rdbuf();
    const auto kit = drum_description::Kit::fromFile(argv[2]);
    const std::map<std::string, drum_description::StickChain> chains{
      { "left", drum_description::StickChain(urdf.str(), "left", argv[1]) },
      { "right", drum_description::StickChain(urdf.str(), "right", argv[1]) }
    };
    std::printf("%-4s %-7s %-6s %-22s %-7s %-10s %s\n", "code", "name", "stick", "surface centre (m)", "radius",
                "voice", "stick-down strike (joint clearance, tilt)");
    int unreachable = 0;
    for (const auto& d : kit.drums())
    {
      const auto strike = drum_description::mostComfortableStrike(
          chains.at(d.stick), KDL::Vector(d.position[0], d.position[1], d.position[2]), kMargin);
      char where[64];
      std::snprintf(where, sizeof where, "(%.2f, %.2f, %.2f)", d.position[0], d.position[1], d.position[2]);
      std::printf("%-4s %-7s %-6s %-22s %-7.2f %-10s ", d.code.c_str(), d.name.c_str(), d.stick.c_str(), where,
                  d.radius, d.synth.voice.c_str());
      if (strike)
        std::printf("%.2f rad, %.0f deg\n", strike->clearance, strike->attitude.tilt * 180.0 / M_PI);
      else
      {
        std::printf("UNREACHABLE\n");
        ++unreachable;
      }
    }
    if (unreachable)
      std::cerr << argv[2] << ": " << unreachable << " drum(s) cannot be struck stick-down with " << kMargin
                << " rad of joint-limit margin\n";
    return unreachable ? 1 : 0;
  }
  catch (const std::exception& e)
  {
    std::cerr << e.what() << "\n";
    return 1;
  }
}
