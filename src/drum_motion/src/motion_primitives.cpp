#include "drum_motion/motion_primitives.h"

#include <yaml-cpp/yaml.h>
#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>

namespace drum_motion
{

namespace
{

// W of weightedTipInverse: a joint's weight is how far it can turn within a fast stroke (kStrokeTime, rest to
// rest), set by its acceleration limit or, for the very light w2, by its velocity limit (else w2 would take a
// whole stroke alone and run past its velocity limit).
Eigen::VectorXd strokeWeights(const Arm& arm, double exponent)
{
  constexpr double kStrokeTime = 0.06;
  Eigen::VectorXd w(arm.size());
  for (unsigned int i = 0; i < arm.size(); ++i)
  {
    const JointLimits& l = arm.limits()[i];
    const double reach =
        std::min(l.acceleration * kStrokeTime * kStrokeTime / 5.7735, l.velocity * kStrokeTime / 1.875);
    w(i) = std::pow(reach, exponent);
  }
  return w;
}

KDL::JntArray weightedInverse(const Eigen::Matrix3Xd& J, const Eigen::VectorXd& w, const KDL::Vector& tip_linear)
{
  const Eigen::Matrix3Xd JW = J * w.asDiagonal();
  const Eigen::Matrix3d JWJt = JW * J.transpose();
  const Eigen::Vector3d v(tip_linear.x(), tip_linear.y(), tip_linear.z());
  KDL::JntArray out(J.cols());
  out.data = JW.transpose() * JWJt.ldlt().solve(v);
  return out;
}

}  // namespace

KDL::JntArray weightedTipInverse(const Arm& arm, const KDL::JntArray& q, const KDL::Vector& tip_linear, double exponent)
{
  return weightedInverse(arm.tipJacobian(q), strokeWeights(arm, exponent), tip_linear);
}

KDL::JntArray MotionPrimitives::alongLine(const Arm& arm, const KDL::JntArray& q0, const KDL::Vector& direction,
                                          double distance)
{
  // (not KDL::Vector::Normalize, which turns vectors shorter than a micrometre into the x axis)
  const double size = length(direction);
  const KDL::Vector unit = size > 0.0 ? direction / size : KDL::Vector::Zero();
  const KDL::Vector p0 = arm.tipFrame(q0).p;
  const Eigen::VectorXd weights = strokeWeights(arm, 2.0);
  KDL::JntArray q = q0;
  const int steps = std::max(1, static_cast<int>(std::ceil(std::abs(distance) / 0.002)));
  for (int k = 1; k <= steps; ++k)
  {
    const KDL::Vector target = p0 + unit * (distance * k / steps);
    for (int it = 0; it < 30; ++it)  // Newton steps back onto the line: the path never strays from it
    {
      KDL::Frame tip;
      const Eigen::Matrix3Xd jacobian = arm.tipJacobian(q, &tip);
      const KDL::Vector error = target - tip.p;
      if (length(error) < 1e-10)
        break;
      const KDL::JntArray step = weightedInverse(jacobian, weights, error);
      for (unsigned int i = 0; i < arm.size(); ++i)
        q(i) += step(i);
    }
  }
  return q;
}

namespace
{

constexpr const char* kMarkNames[3] = { "ghost", "normal", "accent" };

std::string vectorText(const KDL::JntArray& q)
{
  std::string s = "[";
  char buf[32];
  for (unsigned int i = 0; i < q.rows(); ++i)
  {
    std::snprintf(buf, sizeof buf, "%s%.10f", i ? ", " : "", q(i));
    s += buf;
  }
  return s + "]";
}

std::string pointText(const KDL::Vector& p)
{
  char buf[96];
  std::snprintf(buf, sizeof buf, "[%.10f, %.10f, %.10f]", p.x(), p.y(), p.z());
  return buf;
}

// How hard the joints can push the tip along `normal` (m/s^2, every joint at most at 80% of its
// acceleration limit, weighted as weightedTipInverse): how quickly a stroke turns around at the surface,
// which sets its dip below the surface and the fastest stroke rate.
double strikeCapability(const Arm& arm, const KDL::JntArray& q, const KDL::Vector& normal)
{
  const KDL::JntArray u = weightedTipInverse(arm, q, normal);
  double a = std::numeric_limits<double>::infinity();
  for (unsigned int i = 0; i < arm.size(); ++i)
    if (std::abs(u(i)) > 1e-12)
      a = std::min(a, 0.8 * arm.limits()[i].acceleration / std::abs(u(i)));
  return a;
}

// The alternation interval of one joint: swinging back and forth by `d` as a sine of half-period T within its
// limits, T >= pi sqrt(d / 2a) and T >= pi d / 2v; a lower bound of any drum change that moves it by d.
// `smooth` rounds |d| near zero so that the refinement's gradient exists everywhere.
double swingInterval(const JointLimits& limits, double d, double smooth)
{
  d = std::sqrt(d * d + smooth * smooth);
  return std::max(M_PI * std::sqrt(d / (2.0 * limits.acceleration)), M_PI * d / (2.0 * limits.velocity));
}

struct Candidate
{
  MotionPrimitive primitive;
  double capability = 0.0;
};

// The shortest rest-to-rest quintic between two poses within the limits (s): the grid's primitives of one
// stick are chosen close to one another in this measure, so that the stick changes drums quickly.
double restToRestTime(const Arm& arm, const KDL::JntArray& a, const KDL::JntArray& b)
{
  double t = 0.0;
  for (unsigned int i = 0; i < arm.size(); ++i)
  {
    const double d = std::abs(a(i) - b(i));
    const auto& l = arm.limits()[i];
    t = std::max({ t, 1.875 * d / l.velocity, std::sqrt(5.7735 * d / l.acceleration) });
  }
  return t;
}

KDL::JntArray jointsFrom(const YAML::Node& node, unsigned int size, const std::string& where)
{
  if (!node || !node.IsSequence() || node.size() != size)
    throw PrimitivesError(where + ": expected a list of " + std::to_string(size) + " joint angles");
  KDL::JntArray q(size);
  for (unsigned int i = 0; i < size; ++i)
    q(i) = node[i].as<double>();
  return q;
}

KDL::Vector vectorFrom(const YAML::Node& node, const std::string& where)
{
  if (!node || !node.IsSequence() || node.size() != 3)
    throw PrimitivesError(where + ": expected [x, y, z]");
  return KDL::Vector(node[0].as<double>(), node[1].as<double>(), node[2].as<double>());
}

// The drums of a stick and the middle of their centres.
std::vector<const drum_description::Drum*> drumsOf(const DrummerModel& model, const std::string& side,
                                                   KDL::Vector& middle)
{
  std::vector<const drum_description::Drum*> drums;
  middle = KDL::Vector::Zero();
  for (const auto& drum : model.kit().drums())
    if (drum.stick == side)
    {
      drums.push_back(&drum);
      middle += model.drumFrame(drum).p;
    }
  if (!drums.empty())
    middle = middle / static_cast<double>(drums.size());
  return drums;
}

// The contact point lies from the centre toward the middle of the stick's drums, well inside the rim: a
// drummer's sensible spot, and a shorter way to the next drum.
KDL::Vector contactPoint(const DrummerModel& model, const Arm& arm, const drum_description::Drum& drum,
                         const KDL::Vector& middle, const MotionPrimitives::Options& options)
{
  const KDL::Frame frame = model.drumFrame(drum);
  const KDL::Vector normal = frame.M.UnitZ();
  const KDL::Vector centre = frame * KDL::Vector(0.0, 0.0, arm.tipRadius());
  KDL::Vector toward = middle - frame.p;
  toward = toward - normal * KDL::dot(toward, normal);
  const double offset = std::min(options.contact_offset * drum.radius, length(toward));
  if (length(toward) > 1e-9)
    toward = toward / length(toward);
  return centre + toward * offset;
}

// Calls `use(attitude, q)` for every stick attitude of the grid that points the stick down into the
// surface at `point`, with q the inverse kinematics solution keeping `joint_margin` from the limits.
// Uses nothing of the acceleration limits.
template <typename Use>
void forEachStrikeAttitude(const Arm& arm, const KDL::Vector& point, const KDL::Vector& normal,
                           const MotionPrimitives::Options& options, Use use)
{
  const double heading = std::atan2(point.y(), point.x());
  for (double tilt = options.min_tilt; tilt <= 0.85 + 1e-9; tilt += 0.15)
    for (double dh = -1.5; dh <= 1.5 + 1e-9; dh += 0.3)
      for (double roll = -1.8; roll <= 1.8 + 1e-9; roll += 0.3)
      {
        const drum_description::StickAttitude attitude{ tilt, heading + dh, roll };
        const KDL::Frame target = drum_description::stickFrame(point, attitude);
        if (KDL::dot(target.M.UnitX(), normal) > -std::sin(options.min_tilt) + 1e-9)
          continue;  // the stick must point down into the surface
        const auto q = arm.chain().inverse(target, arm.chain().midRange(), options.joint_margin, 4);
        if (q)
          use(attitude, *q);
      }
}

// How far the stick at `q` is from striking `drum` as a primitive must (0 when it does): the tip sphere on
// the playing surface at least `rim_margin` inside the rim, the stick pointing down at least `min_tilt`,
// every joint `joint_margin` inside its limits. Squared distances, weighted so that the refinement ends
// within a few micrometres and a few milliradians of them (the last bit is corrected exactly).
double strikeViolation(const Arm& arm, const KDL::Frame& drum_frame, double radius, const KDL::JntArray& q,
                       const MotionPrimitives::Options& options)
{
  // Aimed inside each bound by this much, so that the end lies inside; the joints by more, for the start
  // poses, whose lift turns them by up to a few hundredths of a radian.
  constexpr double kSlack = 0.01, kJointSlack = 0.08;
  const KDL::Frame tip = arm.tipFrame(q);
  const KDL::Vector local = drum_frame.Inverse(tip.p);
  const double height = local.z() - arm.tipRadius();
  double v = 1e4 * height * height;
  const double outside = std::hypot(local.x(), local.y()) - (radius - options.rim_margin - kSlack);
  if (outside > 0.0)
    v += 1e4 * outside * outside;
  const double up = KDL::dot(tip.M.UnitX(), drum_frame.M.UnitZ()) + std::sin(options.min_tilt) + kSlack;
  if (up > 0.0)
    v += 1e3 * up * up;
  for (unsigned int j = 0; j < arm.size(); ++j)
  {
    const JointLimits& l = arm.limits()[j];
    const double margin = options.joint_margin + kJointSlack;
    const double low = l.lower + margin - q(j), high = q(j) - (l.upper - margin);
    if (low > 0.0)
      v += 1e3 * low * low;
    if (high > 0.0)
      v += 1e3 * high * high;
  }
  return v;
}

// Moves the contact poses of one stick's drums (the grid's choice in, refined out) to minimise a soft maximum
// of the alternation intervals between every two of them, while each keeps striking its drum
// (strikeViolation) with at least options.wanted_capability: Adam on central differences, a fixed number
// of steps from a fixed start, so deterministic. The contact point is where the refined tip lands.
void refineForQuickChanges(const DrummerModel& model, const Arm& arm, std::vector<MotionPrimitive>& picked,
                           const MotionPrimitives::Options& options)
{
  const std::size_t m = picked.size();
  const unsigned int n = arm.size();
  if (m == 0 || options.refine_iterations <= 0)
    return;
  std::vector<KDL::Frame> frames;
  std::vector<double> radii;
  for (const MotionPrimitive& p : picked)
  {
    const drum_description::Drum& drum = *model.kit().find(p.drum);
    frames.push_back(model.drumFrame(drum));
    radii.push_back(drum.radius);
  }
  // A drum's neighbour is the stick's drum whose rim is nearest to its own; a change between neighbours
  // counts in full, any other change at kFarShare (it may take 1 / kFarShare as long before it binds).
  constexpr double kFarShare = 0.6;
  std::vector<std::vector<double>> share(m, std::vector<double>(m, kFarShare));
  for (std::size_t a = 0; a < m; ++a)
  {
    std::size_t nearest = a;
    double nearest_gap = std::numeric_limits<double>::infinity();
    for (std::size_t b = 0; b < m; ++b)
    {
      const double gap = length(frames[a].p - frames[b].p) - radii[a] - radii[b];
      if (b != a && gap < nearest_gap)
      {
        nearest_gap = gap;
        nearest = b;
      }
    }
    share[a][nearest] = share[nearest][a] = 1.0;
  }
  constexpr double kSharpness = 60.0;  // 1/s of the soft maximums (within ~17 ms of the true ones)
  const auto softMax = [](const std::vector<double>& x) {
    const double top = *std::max_element(x.begin(), x.end());
    double sum = 0.0;
    for (double v : x)
      sum += std::exp(kSharpness * (v - top));
    return top + std::log(sum) / kSharpness;
  };
  const auto cost = [&](const std::vector<KDL::JntArray>& q) {
    double c = 0.0;
    std::vector<double> intervals;
    for (std::size_t a = 0; a < m; ++a)
    {
      c += strikeViolation(arm, frames[a], radii[a], q[a], options);
      const double shortfall =
          std::log(options.wanted_capability / std::max(strikeCapability(arm, q[a], frames[a].M.UnitZ()), 1e-3));
      if (shortfall > 0.0)
        c += shortfall * shortfall;
      for (std::size_t b = a + 1; b < m; ++b)
      {
        std::vector<double> joints;
        for (unsigned int j = 0; j < n; ++j)
          joints.push_back(swingInterval(arm.limits()[j], q[a](j) - q[b](j), 1e-5));
        intervals.push_back(share[a][b] * softMax(joints));
      }
    }
    return intervals.empty() ? c : c + softMax(intervals);
  };

  std::vector<KDL::JntArray> q;
  for (const MotionPrimitive& p : picked)
    q.push_back(p.contact);
  const std::size_t dims = m * n;
  Eigen::VectorXd first = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(dims)), second = first;
  constexpr double kBeta1 = 0.9, kBeta2 = 0.999, kStep = 2e-3, kDelta = 1e-6;
  for (int it = 1; it <= options.refine_iterations; ++it)
  {
    Eigen::VectorXd gradient(static_cast<Eigen::Index>(dims));
    for (std::size_t k = 0; k < dims; ++k)
    {
      std::vector<KDL::JntArray> plus = q, minus = q;
      plus[k / n](k % n) += kDelta;
      minus[k / n](k % n) -= kDelta;
      gradient(static_cast<Eigen::Index>(k)) = (cost(plus) - cost(minus)) / (2.0 * kDelta);
    }
    first = kBeta1 * first + (1.0 - kBeta1) * gradient;
    second = kBeta2 * second + (1.0 - kBeta2) * gradient.cwiseProduct(gradient);
    const double step = it > options.refine_iterations * 3 / 4 ? 0.1 * kStep : kStep;
    const Eigen::VectorXd move = (first / (1.0 - std::pow(kBeta1, it))).array() /
                                 ((second / (1.0 - std::pow(kBeta2, it))).array().sqrt() + 1e-8);
    for (std::size_t k = 0; k < dims; ++k)
      q[k / n](k % n) -= step * move(static_cast<Eigen::Index>(k));
  }

  // Exactly onto the surface at the point under the refined tip; start poses from there. A drum whose
  // refined pose misses a bound keeps the grid's.
  for (std::size_t a = 0; a < m; ++a)
  {
    MotionPrimitive refined = picked[a];
    const KDL::Vector local = frames[a].Inverse(arm.tipFrame(q[a]).p);
    double x = local.x(), y = local.y();
    const double r = std::hypot(x, y), reach = radii[a] - options.rim_margin;
    if (r > reach)
      x *= reach / r, y *= reach / r;
    refined.contact_point = frames[a] * KDL::Vector(x, y, arm.tipRadius());
    const KDL::Vector miss = refined.contact_point - arm.tipFrame(q[a]).p;
    refined.contact = MotionPrimitives::alongLine(arm, q[a], miss, length(miss));
    const KDL::Vector stick = arm.tipFrame(refined.contact).M.UnitX();
    refined.attitude = { std::asin(std::clamp(-stick.z(), -1.0, 1.0)), std::atan2(stick.y(), stick.x()), 0.0 };
    bool ok = arm.chain().limitClearance(refined.contact) >= options.joint_margin &&
              KDL::dot(stick, frames[a].M.UnitZ()) <= -std::sin(options.min_tilt);
    for (drum_tabs::Mark mark : kMarks)
    {
      KDL::JntArray& start = refined.start[indexOf(mark)];
      start = MotionPrimitives::alongLine(arm, refined.contact, refined.normal, options.strike_height[indexOf(mark)]);
      ok = ok && arm.chain().limitClearance(start) >= options.joint_margin;
    }
    if (ok)
      picked[a] = std::move(refined);
  }
}

}  // namespace

std::vector<KDL::JntArray> MotionPrimitives::candidateContacts(const DrummerModel& model, const std::string& side,
                                                               const Options& options)
{
  const Arm& arm = model.arm(side);
  KDL::Vector middle;
  std::vector<KDL::JntArray> out;
  for (const auto* drum : drumsOf(model, side, middle))
    forEachStrikeAttitude(arm, contactPoint(model, arm, *drum, middle, options), model.drumFrame(*drum).M.UnitZ(),
                          options,
                          [&](const drum_description::StickAttitude&, const KDL::JntArray& q) { out.push_back(q); });
  return out;
}

MotionPrimitives MotionPrimitives::generate(const DrummerModel& model, const Options& options)
{
  MotionPrimitives result;
  for (const std::string side : { "left", "right" })
  {
    const Arm& arm = model.arm(side);
    KDL::Vector middle;
    const std::vector<const drum_description::Drum*> drums = drumsOf(model, side, middle);
    if (drums.empty())
      continue;

    // Every stick attitude of a grid that strikes the drum stick-down with margin, start poses included.
    std::vector<std::vector<Candidate>> candidates;
    for (const auto* drum : drums)
    {
      Candidate base;
      MotionPrimitive& p = base.primitive;
      p.drum = drum->code;
      p.stick = side;
      p.normal = model.drumFrame(*drum).M.UnitZ();
      p.strike_height = options.strike_height;
      p.contact_point = contactPoint(model, arm, *drum, middle, options);

      std::vector<Candidate> found;
      forEachStrikeAttitude(arm, p.contact_point, p.normal, options,
                            [&](const drum_description::StickAttitude& attitude, const KDL::JntArray& q) {
                              Candidate c = base;
                              c.primitive.attitude = attitude;
                              // The solver stops within a tenth of a millimetre; the last bit straight
                              // onto the point.
                              const KDL::Vector miss = p.contact_point - arm.tipFrame(q).p;
                              c.primitive.contact = alongLine(arm, q, miss, length(miss));
                              bool ok = arm.chain().limitClearance(c.primitive.contact) >= options.joint_margin;
                              for (drum_tabs::Mark mark : kMarks)
                              {
                                KDL::JntArray& start = c.primitive.start[indexOf(mark)];
                                start =
                                    alongLine(arm, c.primitive.contact, p.normal, options.strike_height[indexOf(mark)]);
                                ok = ok && arm.chain().limitClearance(start) >= options.joint_margin;
                              }
                              if (!ok)
                                return;
                              c.capability = strikeCapability(arm, c.primitive.contact, p.normal);
                              found.push_back(std::move(c));
                            });
      if (found.empty())
        throw PrimitivesError("drum " + drum->code + ": no stick-down strike of the " + side + " stick keeps " +
                              std::to_string(options.joint_margin) + " rad from the joint limits");
      candidates.push_back(std::move(found));
    }

    // One candidate per drum, by coordinate descent from fixed starting points: strong strokes (a high
    // capability) and quick changes between the stick's drums, whose joint accelerations bound them.
    const std::size_t n = candidates.size();
    const auto cost = [&](const std::vector<std::size_t>& pick) {
      double c = 0.0;
      for (std::size_t a = 0; a < n; ++a)
      {
        const Candidate& ca = candidates[a][pick[a]];
        c += options.strike_weight * std::sqrt(8.0 / std::max(ca.capability, 1e-3));
        for (std::size_t b = a + 1; b < n; ++b)
          c += restToRestTime(arm, ca.primitive.startPose(drum_tabs::Mark::Normal),
                              candidates[b][pick[b]].primitive.startPose(drum_tabs::Mark::Normal));
      }
      return c;
    };
    std::vector<std::size_t> best_pick;
    double best_cost = std::numeric_limits<double>::infinity();
    for (std::size_t start = 0; start < 40; ++start)
    {
      std::vector<std::size_t> pick(n);
      for (std::size_t a = 0; a < n; ++a)
        pick[a] = (start * 7919 + a * 104729) % candidates[a].size();
      double current = cost(pick);
      for (bool improved = true; improved;)
      {
        improved = false;
        for (std::size_t a = 0; a < n; ++a)
          for (std::size_t k = 0; k < candidates[a].size(); ++k)
          {
            const std::size_t keep = pick[a];
            pick[a] = k;
            const double c = cost(pick);
            if (c < current - 1e-12)
            {
              current = c;
              improved = true;
            }
            else
              pick[a] = keep;
          }
      }
      if (current < best_cost)
      {
        best_cost = current;
        best_pick = pick;
      }
    }
    std::vector<MotionPrimitive> picked;
    for (std::size_t a = 0; a < n; ++a)
      picked.push_back(candidates[a][best_pick[a]].primitive);
    refineForQuickChanges(model, arm, picked, options);
    for (MotionPrimitive& p : picked)
      result.primitives_[p.drum] = std::move(p);
  }
  return result;
}

std::map<std::string, double> MotionPrimitives::readyPose(const DrummerModel& model, double height) const
{
  std::map<std::string, double> pose;
  for (const std::string side : { "left", "right" })
  {
    const Arm& arm = model.arm(side);
    KDL::JntArray mean(arm.size());
    KDL::Vector tip = KDL::Vector::Zero();
    int count = 0;
    for (const auto& [code, p] : primitives_)
      if (p.stick == side)
      {
        mean.data += p.startPose(drum_tabs::Mark::Normal).data;
        tip += model.drumFrame(*model.kit().find(code)).p;  // the middle of the drums, not of the contact points,
                                                            // which lean toward each stick's neighbouring drums
        ++count;
      }
    if (count == 0)
    {
      for (unsigned int i = 0; i < arm.size(); ++i)
        pose[arm.limits()[i].name] = arm.ready()(i);
      continue;
    }
    mean.data /= count;
    tip = tip / static_cast<double>(count) + KDL::Vector(0.0, 0.0, height);
    // The mean pose moved, with the least weighted joint motion, until its tip is above the middle.
    const KDL::Vector from = arm.tipFrame(mean).p;
    const KDL::JntArray q = alongLine(arm, mean, tip - from, length(tip - from));
    if (arm.chain().limitClearance(q) < 0.05)
      throw PrimitivesError("no ready pose of the " + side + " arm between its primitives keeps off its joint limits");
    for (unsigned int i = 0; i < arm.size(); ++i)
      pose[arm.limits()[i].name] = q(i);
  }
  return pose;
}

std::string MotionPrimitives::toYaml() const
{
  std::ostringstream out;
  out << "# Motion primitives of the strike planner (drum_motion::MotionPrimitives): for every drum, the\n"
         "# contact pose of its stick (the tip sphere's centre on the playing surface plus the tip radius,\n"
         "# the stick pointing down) and one start (= end) pose per loudness mark, the tip lifted straight\n"
         "# up along the surface normal by the strike height. Joint angles in radians, in the order of\n"
         "# the arm's chain (s0 s1 e0 e1 w0 w1 w2); points in metres in the base frame; stick_at_contact:\n"
         "# the stick's angle below the horizontal and its heading (radians), for the record.\n"
         "# Generated from drum_description's URDF, kit, ready pose and joint limits by\n"
         "#   rosrun drum_motion make_primitives\n"
         "# Do not edit: regenerate. The planner checks these poses by forward kinematics when it loads them.\n";
  out << "drums:\n";
  for (const auto& [code, p] : primitives_)
  {
    char buf[160];
    out << "  " << code << ":\n";
    out << "    stick: " << p.stick << "\n";
    out << "    contact_point: " << pointText(p.contact_point) << "\n";
    out << "    normal: " << pointText(p.normal) << "\n";
    std::snprintf(buf, sizeof buf, "    stick_at_contact: {tilt: %.4f, heading: %.4f}\n", p.attitude.tilt,
                  p.attitude.heading);
    out << buf;
    std::snprintf(buf, sizeof buf, "    strike_height: {ghost: %.4f, normal: %.4f, accent: %.4f}\n", p.strike_height[0],
                  p.strike_height[1], p.strike_height[2]);
    out << buf;
    out << "    contact: " << vectorText(p.contact) << "\n";
    out << "    start:\n";
    for (drum_tabs::Mark mark : kMarks)
      out << "      " << kMarkNames[indexOf(mark)] << ": " << vectorText(p.startPose(mark)) << "\n";
  }
  return out.str();
}

MotionPrimitives MotionPrimitives::fromYaml(const std::string& text, const std::string& source)
{
  MotionPrimitives result;
  result.source_ = source;
  try
  {
    const YAML::Node root = YAML::Load(text);
    const YAML::Node drums = root["drums"];
    if (!drums || !drums.IsMap())
      throw PrimitivesError(source + ": expected a 'drums' map");
    for (const auto& entry : drums)
    {
      MotionPrimitive p;
      p.drum = entry.first.as<std::string>();
      const std::string where = source + ": drums/" + p.drum;
      const YAML::Node& d = entry.second;
      if (!d["stick"])
        throw PrimitivesError(where + ": no 'stick'");
      p.stick = d["stick"].as<std::string>();
      p.contact_point = vectorFrom(d["contact_point"], where + "/contact_point");
      p.normal = vectorFrom(d["normal"], where + "/normal");
      const YAML::Node a = d["stick_at_contact"];
      if (a && a["tilt"] && a["heading"])
        p.attitude = { a["tilt"].as<double>(), a["heading"].as<double>(), 0.0 };
      const YAML::Node h = d["strike_height"];
      if (!h)
        throw PrimitivesError(where + ": no 'strike_height'");
      const YAML::Node start = d["start"];
      if (!start)
        throw PrimitivesError(where + ": no 'start'");
      const YAML::Node contact = d["contact"];
      if (!contact || !contact.IsSequence())
        throw PrimitivesError(where + "/contact: expected a list of joint angles");
      const unsigned int size = contact.size();
      p.contact = jointsFrom(contact, size, where + "/contact");
      for (drum_tabs::Mark mark : kMarks)
      {
        const char* name = kMarkNames[indexOf(mark)];
        if (!h[name])
          throw PrimitivesError(where + "/strike_height: no '" + name + "'");
        p.strike_height[indexOf(mark)] = h[name].as<double>();
        p.start[indexOf(mark)] = jointsFrom(start[name], size, where + "/start/" + name);
      }
      result.primitives_[p.drum] = p;
    }
  }
  catch (const YAML::Exception& e)
  {
    throw PrimitivesError(source + ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1) +
                          ": " + e.msg);
  }
  return result;
}

MotionPrimitives MotionPrimitives::fromFile(const std::string& path)
{
  std::ifstream in(path);
  if (!in)
    throw PrimitivesError(path + ": cannot open the motion primitives");
  std::stringstream text;
  text << in.rdbuf();
  return fromYaml(text.str(), path);
}

const MotionPrimitive& MotionPrimitives::of(const std::string& drum) const
{
  const auto it = primitives_.find(drum);
  if (it == primitives_.end())
    throw PrimitivesError(source_ + ": no primitive for drum " + drum);
  return it->second;
}

void MotionPrimitives::verify(const DrummerModel& model, double tolerance) const
{
  constexpr double kMinClearance = 0.05;  // rad: a pose this close to a limit was not made by generate()
  const std::string hint = " (regenerate with `rosrun drum_motion make_primitives`)";
  char buf[256];
  for (const auto& drum : model.kit().drums())
  {
    const auto it = primitives_.find(drum.code);
    if (it == primitives_.end())
      throw PrimitivesError(source_ + ": no primitive for drum " + drum.code + " of the kit" + hint);
    const MotionPrimitive& p = it->second;
    const std::string where = source_ + ": " + drum.code + ": ";
    if (p.stick != drum.stick)
      throw PrimitivesError(where + "made for the " + p.stick + " stick, the kit plays it with the " + drum.stick +
                            hint);
    const Arm& arm = model.arm(p.stick);
    if (p.contact.rows() != arm.size())
      throw PrimitivesError(where + "poses have " + std::to_string(p.contact.rows()) + " joints, the " + p.stick +
                            " arm has " + std::to_string(arm.size()) + hint);
    const KDL::Frame frame = model.drumFrame(drum);
    const KDL::Vector normal = frame.M.UnitZ();
    const KDL::Vector local = frame.Inverse(p.contact_point);
    if (std::abs(local.z() - arm.tipRadius()) > tolerance ||
        std::hypot(local.x(), local.y()) > drum.radius - 2.0 * arm.tipRadius())
    {
      std::snprintf(buf, sizeof buf, "the contact point (%.4f, %.4f, %.4f) is not on the playing surface", local.x(),
                    local.y(), local.z());
      throw PrimitivesError(where + buf + hint);
    }
    const KDL::Frame tip = arm.tipFrame(p.contact);
    if (length(tip.p - p.contact_point) > tolerance)
    {
      std::snprintf(buf, sizeof buf, "the contact pose puts the tip %.1f mm from its contact point",
                    1000.0 * length(tip.p - p.contact_point));
      throw PrimitivesError(where + buf + hint);
    }
    if (KDL::dot(tip.M.UnitX(), normal) > -std::sin(0.1))
      throw PrimitivesError(where + "the stick does not point down at the surface in the contact pose" + hint);
    if (arm.chain().limitClearance(p.contact) < kMinClearance)
      throw PrimitivesError(where + "the contact pose is at a joint limit" + hint);
    for (drum_tabs::Mark mark : kMarks)
    {
      const KDL::JntArray& q = p.startPose(mark);
      const KDL::Vector expected = p.contact_point + normal * p.strike_height[indexOf(mark)];
      const double off = length(arm.tipFrame(q).p - expected);
      if (off > tolerance)
      {
        std::snprintf(buf, sizeof buf, "the %s start pose puts the tip %.1f mm from %.3f m above the contact point",
                      kMarkNames[indexOf(mark)], 1000.0 * off, p.strike_height[indexOf(mark)]);
        throw PrimitivesError(where + buf + hint);
      }
      if (arm.chain().limitClearance(q) < kMinClearance)
        throw PrimitivesError(where + "the " + kMarkNames[indexOf(mark)] + " start pose is at a joint limit" + hint);
    }
    const double h = p.strike_height[0];
    if (!(h > 0.0 && h < p.strike_height[1] && p.strike_height[1] < p.strike_height[2]))
      throw PrimitivesError(where + "strike heights must grow ghost < normal < accent" + hint);
  }
}

}  // namespace drum_motion
