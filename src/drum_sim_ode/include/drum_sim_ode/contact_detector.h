// Finds the strikes of stick tips on drum playing surfaces, geometrically, from the tip positions at the ends
// of each physics step. ROS-free and ODE-free.
//
// A tip's height over a drum is the height of the lowest point of its sphere above the surface plane. A strike
// is the step in which that height goes from above zero to zero or below while the tip is over the surface
// (inside the radius). The onset is interpolated linearly inside the step (exact for the constant velocity a
// semi-implicit Euler step has) and so is the contact point. Hysteresis: after a strike (or after the tip
// was below the plane anywhere) a tip can strike that drum again only once it has risen `rearm_height` above
// it, so that the tip resting on, pressing into or rattling on a surface gives one hit, not a stream.
#pragma once

#include <kdl/frames.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace drum_sim_ode
{

struct DrumHit
{
  int64_t stamp_ns = 0;  // onset, sim time
  std::string drum;      // kit code
  std::string stick;     // left | right
  double speed = 0.0;    // approach speed along the surface normal (m/s, positive)
  KDL::Vector position;  // contact point in the drum frame (z = 0)
};

class ContactDetector
{
public:
  struct Surface
  {
    std::string code;
    KDL::Frame pose;  // drum frame in the world: origin at the surface centre, z along the normal
    double radius = 0.0;
  };
  struct Tip
  {
    std::string stick;
    double radius = 0.0;
  };

  ContactDetector(std::vector<Surface> surfaces, std::vector<Tip> tips, double rearm_height);

  // Starts over from tips at rest at `positions` (one per tip) at time t_ns: a tip above a surface is armed.
  void reset(const std::vector<KDL::Vector>& positions, int64_t t_ns);
  // The tips moved to `positions` at t_ns since the last call; appends the strikes of that step to `hits`.
  void update(const std::vector<KDL::Vector>& positions, int64_t t_ns, std::vector<DrumHit>& hits);

  double rearmHeight() const { return rearm_height_; }
  // Height of the lowest point of tip `tip` at `position` above surface `surface` (m).
  double height(std::size_t tip, std::size_t surface, const KDL::Vector& position) const;

private:
  std::vector<Surface> surfaces_;
  std::vector<Tip> tips_;
  double rearm_height_;
  std::vector<KDL::Vector> previous_;  // per tip, in the world
  std::vector<char> armed_;            // per tip and surface: tip * surfaces + surface
  int64_t previous_ns_ = 0;
};

}  // namespace drum_sim_ode
