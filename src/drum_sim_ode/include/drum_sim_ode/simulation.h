// The drummer simulation without ROS: the ODE world, joint position control, the trajectory being executed
// and the contact detector, advanced one fixed physics step at a time. Time is an integer count of nanoseconds
// (a whole number of steps since 0), never accumulated floating point, so runs are reproducible bit for bit.
// The planner's tests and the benchmarks use this class directly; the node wires it to topics.
#pragma once

#include "drum_sim_ode/contact_detector.h"
#include "drum_sim_ode/joint_position_controller.h"
#include "drum_sim_ode/joint_trajectory_spline.h"
#include "drum_sim_ode/robot_world.h"

#include <drum_description/kit.h>

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace drum_sim_ode
{

struct SimulationParams
{
  int64_t step_ns = 1000000;  // physics step (1 ms)
  WorldParams world;
  ControllerParams controller;
  double rearm_height = 0.005;  // m a tip must rise above a surface before it can strike it again
  // Steps in which ODE's solver has nothing to decide are computed directly (see step()).
  bool fast_path = true;
  // The fast path is taken only while every motor needs less than this share of its torque budget.
  double fast_path_torque_share = 0.95;
};

class Simulation
{
public:
  // ready_pose maps every joint of the robot to the angle it holds when no trajectory runs (rad).
  // Throws ModelError naming what is wrong (the URDF by `source`, a ready_pose/<joint> entry, a parameter).
  Simulation(const std::string& urdf_xml, const drum_description::Kit& kit,
             const std::map<std::string, double>& ready_pose, const SimulationParams& params,
             const std::string& source = "robot_description");

  const SimulationParams& params() const { return params_; }
  const RobotWorld& world() const { return *world_; }
  const std::vector<std::string>& jointNames() const { return joint_names_; }
  const std::vector<JointBounds>& jointBounds() const { return bounds_; }
  const std::vector<double>& readyPose() const { return ready_; }

  int64_t timeNs() const { return time_ns_; }
  uint64_t stepCount() const { return steps_; }

  // Executes `trajectory` with its time_from_start 0 at sim time start_ns (>= timeNs()); joints it does not
  // name hold their reference. Until start_ns the robot holds; after the last point it holds that point.
  // Throws TrajectoryError (and keeps the current command) when the trajectory is invalid or starts in the past.
  void setTrajectory(const JointTrajectory& trajectory, int64_t start_ns);
  bool hasTrajectory() const { return spline_ != nullptr; }
  int64_t trajectoryStartNs() const { return start_ns_; }
  int64_t trajectoryEndNs() const { return start_ns_ + (spline_ ? spline_->durationNs() : 0); }

  // One physics step of params().step_ns.
  //
  // With every hinge's velocity motor engaged, each body has exactly six constraint rows (five of its hinge,
  // one of its motor), so whenever no motor is at its torque limit, no joint is at a stop and no contact is
  // made, ODE's constraint solution is fixed by the kinematics alone: every joint moves at its motor velocity,
  // and the masses only decide the torques. The fast path computes that solution directly (angles advance by
  // dt times the motor velocities, bodies are placed by forward kinematics, torques come from recursive
  // Newton-Euler on the same inertias) and hands every other step (a tip near a surface, a joint at a stop, a
  // motor needing more than fast_path_torque_share of its budget) to dWorldStep. Each arm and the head is an
  // island of its own (they meet only in the static base), so the choice is made for each: ODE solves only
  // the islands that need it. Both give the same motion (tested); the fast path costs a fraction of ODE's.
  void step();
  // Group steps (one per arm and head per step) since construction, by how they were computed.
  struct StepCounts
  {
    uint64_t fast = 0;      // by the fast path
    uint64_t contact = 0;   // by ODE: a tip near a surface
    uint64_t limit = 0;     // by ODE: a joint at a stop
    uint64_t torque = 0;    // by ODE: a motor near its torque limit
    uint64_t disabled = 0;  // by ODE: fast_path off
  };
  const StepCounts& stepCounts() const { return counts_; }
  uint64_t fastSteps() const { return counts_.fast; }
  // Back to the ready pose at rest, no trajectory, tips re-armed; time goes on from where it is.
  void reset();

  // Every strike since construction or the last reset(), in the order found.
  const std::vector<DrumHit>& hits() const { return hits_; }

  // Joint state now, one entry per jointNames().
  const std::vector<double>& positions() const { return q_; }
  const std::vector<double>& velocities() const { return qd_; }
  const std::vector<double>& efforts() const { return effort_; }
  // What the controller was asked to follow now.
  const std::vector<double>& referencePositions() const { return q_ref_; }
  // The reference at any sim time t_ns (the trajectory if any, else the held pose); q has jointNames().size().
  void reference(int64_t t_ns, double* q) const;

  KDL::Frame linkPose(const std::string& link) const;  // in the base frame; throws ModelError when unknown
  std::vector<KDL::Vector> tipPositions() const;       // centres of the tip spheres (left, right)

private:
  void readState();

  SimulationParams params_;
  std::unique_ptr<RobotWorld> world_;
  std::unique_ptr<JointPositionController> controller_;
  std::unique_ptr<ContactDetector> detector_;
  std::vector<std::string> joint_names_;
  std::vector<JointBounds> bounds_;
  std::vector<double> ready_;
  std::vector<double> hold_;  // reference when no trajectory moves a joint

  std::unique_ptr<JointTrajectorySpline> spline_;
  std::vector<int> spline_joint_;  // per spline joint: index into jointNames()
  int64_t start_ns_ = 0;

  int64_t time_ns_ = 0;
  uint64_t steps_ = 0;
  StepCounts counts_;
  std::vector<double> q_, qd_, effort_, q_ref_, q_ref_next_;
  std::vector<double> qdd_, tau_, q_next_, solved_effort_;
  std::vector<char> solve_, fast_;  // per group: ODE solves it / the fast path moves it
  mutable std::vector<double> scratch_q_, scratch_qd_, scratch_qdd_;
  std::vector<DrumHit> hits_;
};

}  // namespace drum_sim_ode
