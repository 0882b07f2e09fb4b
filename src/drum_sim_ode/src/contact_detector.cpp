#include "drum_sim_ode/contact_detector.h"

#include <cmath>
#include <stdexcept>

namespace drum_sim_ode
{

ContactDetector::ContactDetector(std::vector<Surface> surfaces, std::vector<Tip> tips, double rearm_height)
  : surfaces_(std::move(surfaces))
  , tips_(std::move(tips))
  , rearm_height_(rearm_height)
{
  if (!(rearm_height_ >= 0.0))
    throw std::invalid_argument("rearm_height must not be negative");
  previous_.assign(tips_.size(), KDL::Vector::Zero());
  armed_.assign(tips_.size() * surfaces_.size(), 0);
}

double ContactDetector::height(std::size_t tip, std::size_t surface, const KDL::Vector& position) const
{
  return surfaces_[surface].pose.Inverse(position).z() - tips_[tip].radius;
}

void ContactDetector::reset(const std::vector<KDL::Vector>& positions, int64_t t_ns)
{
  if (positions.size() != tips_.size())
    throw std::invalid_argument("ContactDetector::reset: one position per tip");
  previous_ = positions;
  previous_ns_ = t_ns;
  for (std::size_t t = 0; t < tips_.size(); ++t)
    for (std::size_t s = 0; s < surfaces_.size(); ++s)
      armed_[t * surfaces_.size() + s] = height(t, s, positions[t]) > 0.0;
}

void ContactDetector::update(const std::vector<KDL::Vector>& positions, int64_t t_ns, std::vector<DrumHit>& hits)
{
  if (positions.size() != tips_.size())
    throw std::invalid_argument("ContactDetector::update: one position per tip");
  const int64_t step_ns = t_ns - previous_ns_;
  for (std::size_t t = 0; t < tips_.size(); ++t)
    for (std::size_t s = 0; s < surfaces_.size(); ++s)
    {
      const Surface& surface = surfaces_[s];
      char& armed = armed_[t * surfaces_.size() + s];
      const KDL::Vector before = surface.pose.Inverse(previous_[t]);
      const KDL::Vector after = surface.pose.Inverse(positions[t]);
      const double h0 = before.z() - tips_[t].radius;
      const double h1 = after.z() - tips_[t].radius;
      if (h1 > rearm_height_)
      {
        armed = 1;
        continue;
      }
      if (h1 > 0.0)
        continue;
      if (armed && h0 > 0.0 && step_ns > 0)
      {
        const double fraction = h0 / (h0 - h1);  // in (0, 1]
        const KDL::Vector at = before + fraction * (after - before);
        if (at.x() * at.x() + at.y() * at.y() <= surface.radius * surface.radius)
        {
          DrumHit hit;
          hit.stamp_ns = previous_ns_ + std::llround(fraction * static_cast<double>(step_ns));
          hit.drum = surface.code;
          hit.stick = tips_[t].stick;
          hit.speed = (h0 - h1) / (step_ns * 1e-9);
          hit.position = KDL::Vector(at.x(), at.y(), 0.0);
          hits.push_back(hit);
        }
      }
      armed = 0;  // below the plane, over the surface or beside it: wait until it rises again
    }
  previous_ = positions;
  previous_ns_ = t_ns;
}

}  // namespace drum_sim_ode
