// Hermite polynomial segments: the spline maths of the strike planner (drum_motion) and of the simulator's
// trajectory interpolation (drum_sim_ode), in one place so that both use the same rule. ROS-free, header-only.
//
// A QuinticSegment joins two states (position, velocity, acceleration) of one joint over a duration T.
// Chained segments that share their boundary states give a trajectory whose position, velocity and
// acceleration are continuous; the simulator interpolates a JointTrajectory with this same segment, so a
// trajectory sampled at every segment boundary of the planner is reproduced there exactly. The cubic and
// linear segments (polynomials of lower degree in the same class) serve trajectories without accelerations
// or without velocities.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <utility>
#include <vector>

namespace drum_description
{

// Position, velocity and acceleration of one joint.
struct JointState1
{
  double q = 0.0;
  double qd = 0.0;
  double qdd = 0.0;
};

// The largest |value| of a polynomial in t on [0, T], from its end values and the real roots of its
// derivative (found by bracketing on a fine partition, then bisection: robust for degree <= 4).
template <std::size_t N>
double maxAbsOnInterval(const std::array<double, N>& c, double T);

class QuinticSegment
{
public:
  QuinticSegment() = default;

  // The unique quintic with the given states at t = 0 and t = T (T > 0).
  QuinticSegment(double T, const JointState1& from, const JointState1& to) : T_(T)
  {
    checkDuration(T);
    const double T2 = T * T, T3 = T2 * T, T4 = T3 * T, T5 = T4 * T;
    // What the quadratic part alone leaves at the end, removed by t^3..t^5 (the standard closed form).
    const double dp = to.q - (from.q + from.qd * T + 0.5 * from.qdd * T2);
    const double dv = to.qd - (from.qd + from.qdd * T);
    const double da = to.qdd - from.qdd;
    c_ = { from.q,
           from.qd,
           0.5 * from.qdd,
           (10.0 * dp - 4.0 * dv * T + 0.5 * da * T2) / T3,
           (-15.0 * dp + 7.0 * dv * T - da * T2) / T4,
           (6.0 * dp - 3.0 * dv * T + 0.5 * da * T2) / T5 };
  }

  // The cubic Hermite segment: the given positions and velocities at t = 0 and t = T (T > 0).
  static QuinticSegment cubic(double T, double p0, double v0, double p1, double v1)
  {
    checkDuration(T);
    const double T2 = T * T, T3 = T2 * T;
    return QuinticSegment(
        T, { p0, v0, (3.0 * (p1 - p0) - (2.0 * v0 + v1) * T) / T2, (2.0 * (p0 - p1) + (v0 + v1) * T) / T3, 0.0, 0.0 });
  }

  // The straight line from p0 at t = 0 to p1 at t = T (T > 0).
  static QuinticSegment linear(double T, double p0, double p1)
  {
    checkDuration(T);
    return QuinticSegment(T, { p0, (p1 - p0) / T, 0.0, 0.0, 0.0, 0.0 });
  }

  double duration() const { return T_; }

  double position(double t) const { return c_[0] + t * (c_[1] + t * (c_[2] + t * (c_[3] + t * (c_[4] + t * c_[5])))); }
  double velocity(double t) const
  {
    return c_[1] + t * (2.0 * c_[2] + t * (3.0 * c_[3] + t * (4.0 * c_[4] + t * 5.0 * c_[5])));
  }
  double acceleration(double t) const
  {
    return 2.0 * c_[2] + t * (6.0 * c_[3] + t * (12.0 * c_[4] + t * 20.0 * c_[5]));
  }
  double jerk(double t) const { return 6.0 * c_[3] + t * (24.0 * c_[4] + t * 60.0 * c_[5]); }
  JointState1 state(double t) const { return { position(t), velocity(t), acceleration(t) }; }

  // Extremes over the whole segment (exact up to the root finder's tolerance).
  double maxAbsVelocity() const
  {
    return maxAbsOnInterval<5>({ c_[1], 2.0 * c_[2], 3.0 * c_[3], 4.0 * c_[4], 5.0 * c_[5] }, T_);
  }
  double maxAbsAcceleration() const
  {
    return maxAbsOnInterval<4>({ 2.0 * c_[2], 6.0 * c_[3], 12.0 * c_[4], 20.0 * c_[5] }, T_);
  }
  // Smallest and largest position reached.
  double minPosition() const { return -maxOf({ -c_[0], -c_[1], -c_[2], -c_[3], -c_[4], -c_[5] }); }
  double maxPosition() const { return maxOf(c_); }

  struct Extremes
  {
    double min_position, max_position, max_abs_velocity, max_abs_acceleration;
  };
  // The four above in one pass over the brackets (the same values): what the planner's limit check needs.
  Extremes extremes() const;
  // Bounds on the four that cost a few multiplications: the hulls of the Bernstein coefficients of the position,
  // velocity and acceleration on [0, T], which enclose each polynomial there. So min_position <= minPosition()
  // and the others >= theirs, within rounding: a check that the enclosure passes needs no extremes().
  Extremes enclosure() const;

  const std::array<double, 6>& coefficients() const { return c_; }

private:
  QuinticSegment(double T, const std::array<double, 6>& c) : T_(T), c_(c) {}
  static void checkDuration(double T)
  {
    if (!(T > 0.0) || !std::isfinite(T))
      throw std::invalid_argument("QuinticSegment: duration must be positive and finite");
  }
  double maxOf(const std::array<double, 6>& c) const;

  double T_ = 0.0;
  std::array<double, 6> c_{};  // position = sum c_k t^k
};

// ---- implementation -------------------------------------------------------------------------------

namespace detail
{
template <std::size_t N>
double evalPoly(const std::array<double, N>& c, double t)
{
  double v = 0.0;
  for (std::size_t k = N; k-- > 0;)
    v = v * t + c[k];
  return v;
}

template <std::size_t N>
std::array<double, (N > 1 ? N - 1 : 1)> derivative(const std::array<double, N>& c)
{
  std::array<double, (N > 1 ? N - 1 : 1)> d{};
  for (std::size_t k = 1; k < N; ++k)
    d[k - 1] = static_cast<double>(k) * c[k];
  return d;
}

// The root of c in [a, b], where c(a) = fa and c(b) = fb have opposite signs: regula falsi with the
// Illinois step, which needs a handful of evaluations where bisection needs 50 (the planner calls this
// for every joint of every candidate motion).
template <std::size_t N>
double rootBetween(const std::array<double, N>& c, double a, double fa, double b, double fb)
{
  const double tolerance = 1e-13 * std::max(1.0, std::abs(b));
  double t = 0.5 * (a + b);
  int kept = 0;  // which end stayed last time: -1 a, +1 b
  for (int it = 0; it < 60 && b - a > tolerance; ++it)
  {
    t = (a * fb - b * fa) / (fb - fa);
    if (!(t > a && t < b))
      t = 0.5 * (a + b);
    const double ft = evalPoly(c, t);
    if (ft == 0.0)
      return t;
    if ((ft < 0.0) == (fb < 0.0))
    {
      b = t;
      fb = ft;
      if (kept == -1)
        fa *= 0.5;
      kept = -1;
    }
    else
    {
      a = t;
      fa = ft;
      if (kept == +1)
        fb *= 0.5;
      kept = +1;
    }
  }
  return t;
}

// Brackets of [0, T] searched for the roots of a derivative; their ends are candidates too: two roots
// inside one bracket (missed by the sign test) make a flat spot there whose value the bracket ends
// already come within rounding of.
constexpr int kBrackets = 64;

// Calls visit(t) for every point of [0, T] where the polynomial c has a local extreme or the interval ends.
template <std::size_t N, typename Visit>
void forEachCriticalPoint(const std::array<double, N>& c, double T, Visit&& visit)
{
  visit(0.0);
  if constexpr (N > 2)
  {
    const auto d = derivative(c);
    double t0 = 0.0, f0 = evalPoly(d, 0.0);
    for (int i = 1; i <= kBrackets; ++i)
    {
      const double t1 = T * i / kBrackets;
      const double f1 = evalPoly(d, t1);
      visit(t1);
      if ((f0 < 0.0) != (f1 < 0.0))
        visit(rootBetween(d, t0, f0, t1, f1));
      t0 = t1;
      f0 = f1;
    }
  }
  else
    visit(T);
}
}  // namespace detail

template <std::size_t N>
double maxAbsOnInterval(const std::array<double, N>& c, double T)
{
  double m = 0.0;
  detail::forEachCriticalPoint(c, T, [&](double t) { m = std::max(m, std::abs(detail::evalPoly(c, t))); });
  return m;
}

inline double QuinticSegment::maxOf(const std::array<double, 6>& c) const
{
  double m = -INFINITY;
  detail::forEachCriticalPoint(c, T_, [&](double t) { m = std::max(m, detail::evalPoly(c, t)); });
  return m;
}

inline QuinticSegment::Extremes QuinticSegment::extremes() const
{
  using detail::evalPoly;
  const std::array<double, 5> v{ c_[1], 2.0 * c_[2], 3.0 * c_[3], 4.0 * c_[4], 5.0 * c_[5] };
  const std::array<double, 4> a{ 2.0 * c_[2], 6.0 * c_[3], 12.0 * c_[4], 20.0 * c_[5] };
  const auto dp = detail::derivative(c_);
  const auto dv = detail::derivative(v);
  const auto da = detail::derivative(a);
  Extremes e{ INFINITY, -INFINITY, 0.0, 0.0 };
  const auto atPosition = [&](double t) {
    const double p = evalPoly(c_, t);
    e.min_position = std::min(e.min_position, p);
    e.max_position = std::max(e.max_position, p);
  };
  const auto atVelocity = [&](double t) {
    e.max_abs_velocity = std::max(e.max_abs_velocity, std::abs(evalPoly(v, t)));
  };
  const auto atAcceleration = [&](double t) {
    e.max_abs_acceleration = std::max(e.max_abs_acceleration, std::abs(evalPoly(a, t)));
  };
  const auto atAll = [&](double t) {
    atPosition(t);
    atVelocity(t);
    atAcceleration(t);
  };
  atAll(0.0);
  using detail::kBrackets;
  double t0 = 0.0, fp0 = evalPoly(dp, 0.0), fv0 = evalPoly(dv, 0.0), fa0 = evalPoly(da, 0.0);
  for (int i = 1; i <= kBrackets; ++i)
  {
    const double t1 = T_ * i / kBrackets;
    const double fp1 = evalPoly(dp, t1), fv1 = evalPoly(dv, t1), fa1 = evalPoly(da, t1);
    atAll(t1);
    if ((fp0 < 0.0) != (fp1 < 0.0))
      atPosition(detail::rootBetween(dp, t0, fp0, t1, fp1));
    if ((fv0 < 0.0) != (fv1 < 0.0))
      atVelocity(detail::rootBetween(dv, t0, fv0, t1, fv1));
    if ((fa0 < 0.0) != (fa1 < 0.0))
      atAcceleration(detail::rootBetween(da, t0, fa0, t1, fa1));
    t0 = t1;
    fp0 = fp1;
    fv0 = fv1;
    fa0 = fa1;
  }
  return e;
}

namespace detail
{
// [min, max] of the Bernstein coefficients of c(t) on [0, T], which enclose c there.
template <std::size_t N>
std::pair<double, double> bernsteinHull(const std::array<double, N>& c, double T)
{
  constexpr std::size_t n = N - 1;
  std::array<double, N> a{};  // the coefficients in u = t / T
  double Tk = 1.0;
  for (std::size_t k = 0; k < N; ++k, Tk *= T)
    a[k] = c[k] * Tk;
  // binomial[i][k] = C(i, k)
  std::array<std::array<double, N>, N> binomial{};
  for (std::size_t i = 0; i < N; ++i)
  {
    binomial[i][0] = 1.0;
    for (std::size_t k = 1; k <= i; ++k)
      binomial[i][k] = binomial[i - 1][k - 1] + (k < i ? binomial[i - 1][k] : 0.0);
  }
  double lo = INFINITY, hi = -INFINITY;
  for (std::size_t i = 0; i <= n; ++i)
  {
    double b = 0.0;
    for (std::size_t k = 0; k <= i; ++k)
      b += binomial[i][k] / binomial[n][k] * a[k];
    lo = std::min(lo, b);
    hi = std::max(hi, b);
  }
  return { lo, hi };
}
}  // namespace detail

inline QuinticSegment::Extremes QuinticSegment::enclosure() const
{
  const auto [pmin, pmax] = detail::bernsteinHull(c_, T_);
  const auto [vmin, vmax] =
      detail::bernsteinHull(std::array<double, 5>{ c_[1], 2.0 * c_[2], 3.0 * c_[3], 4.0 * c_[4], 5.0 * c_[5] }, T_);
  const auto [amin, amax] =
      detail::bernsteinHull(std::array<double, 4>{ 2.0 * c_[2], 6.0 * c_[3], 12.0 * c_[4], 20.0 * c_[5] }, T_);
  return { pmin, pmax, std::max(-vmin, vmax), std::max(-amin, amax) };
}

}  // namespace drum_description
