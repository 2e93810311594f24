// The servo layer without ROS: the gating decisions, the velocity limit, the chain Jacobian against a
// numerical derivative, and both ViSP control laws closed round the simulated robot (sim/robot.h) at
// the camera's 30 Hz: the gaze law centres a table point, the grasp law brings the gripper to a
// pre-grasp pose.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>

#include "neurodyn/core/error.h"
#include "neurodyn/servo/approach.h"
#include "neurodyn/servo/gating.h"
#include "neurodyn/servo/grasp_planner.h"
#include "neurodyn/servo/gaze_law.h"
#include "neurodyn/servo/grasp_law.h"
#include "neurodyn/servo/kinematics.h"
#include "neurodyn/servo/target_filter.h"
#include "neurodyn/sim/robot.h"
#include "neurodyn/sim/scenario.h"

using namespace neurodyn;
using namespace neurodyn::servo;

namespace {
const std::string kUrdfPath = std::string(NEURODYN_SOURCE_DIR) + "/urdf/neurodyn_robot.urdf";
std::string urdf() {
  std::ifstream f(kUrdfPath);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}
std::vector<double> group(const sim::Robot& r, const std::vector<std::string>& names) {
  std::vector<double> q;
  for (const auto& n : names) q.push_back(r.position(n));
  return q;
}
}  // namespace

TEST(ServoGating, StalenessAndItsSwitch) {
  EXPECT_FALSE(isStale(10.0, 9.8, 0.5));
  EXPECT_TRUE(isStale(10.0, 9.4, 0.5));
  EXPECT_FALSE(isStale(10.0, 1.0, 0.0));   // 0: off
  EXPECT_FALSE(isStale(10.0, 11.0, 0.5));  // from the future
}

TEST(ServoGating, FirstReasonToHoldWins) {
  GateInput in;
  EXPECT_EQ(gate(in), Hold::NoEstimate);
  in.have_estimate = true;
  EXPECT_EQ(gate(in), Hold::NotRecognized);
  in.recognized = true;
  in.stale = true;
  EXPECT_EQ(gate(in), Hold::Stale);
  in.stale = false;
  EXPECT_EQ(gate(in), Hold::NoJointStates);
  in.have_joint_states = true;
  EXPECT_EQ(gate(in), Hold::NoTransform);
  in.have_transform = true;
  EXPECT_EQ(gate(in), Hold::None);
  in.have_camera_info = false;
  EXPECT_EQ(gate(in), Hold::NoCameraInfo);
  in.enabled = false;
  EXPECT_EQ(gate(in), Hold::Disabled);
  EXPECT_STRNE(holdName(Hold::Stale), "?");
}

TEST(ServoGating, LimitKeepsDirectionAndRefusesNonFinite) {
  auto v = limitVelocity({2.0, -1.0}, {1.0, 1.0});
  EXPECT_DOUBLE_EQ(v[0], 1.0);
  EXPECT_DOUBLE_EQ(v[1], -0.5);
  v = limitVelocity({0.2, -0.1}, {1.0, 1.0});
  EXPECT_DOUBLE_EQ(v[0], 0.2);
  v = limitVelocity({5.0, 0.1}, {0.0, 1.0});  // 0: no limit on that joint
  EXPECT_DOUBLE_EQ(v[0], 5.0);
  v = limitVelocity({NAN, 0.1}, {1.0, 1.0});
  EXPECT_EQ(v, std::vector<double>({0.0, 0.0}));
  v = limitVelocity({1.0}, {1.0, 1.0});
  EXPECT_EQ(v, std::vector<double>({0.0}));
}

// The constant-velocity filter: on a point sliding at 5 cm/s measured with 2 mm of noise at 30 Hz,
// the velocity within 10 mm/s after 2 s and the position within 2 mm; a still point's velocity under
// 10 mm/s (the raw difference of two measurements would be some 85 mm/s); a jump beyond reset_distance restarts at the new point; a stamp from the past is ignored.
TEST(ServoTargetFilter, FollowsASlidingPointAndRestartsOnAJump) {
  TargetFilter f;
  EXPECT_FALSE(f.initialised());
  EXPECT_EQ(f.velocity(), Eigen::Vector2d::Zero());
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.002);
  const Eigen::Vector2d v(0.0, 0.05), p0(0.06, -0.12);
  double t = 0;
  for (int k = 0; k < 60; ++k) {
    t = k / 30.0;
    f.update(t, p0 + v * t + Eigen::Vector2d(noise(rng), noise(rng)));
  }
  EXPECT_NEAR(f.velocity().x(), 0.0, 0.01);
  EXPECT_NEAR(f.velocity().y(), 0.05, 0.01);
  EXPECT_LT((f.position(t) - (p0 + v * t)).norm(), 0.002);
  EXPECT_LT((f.position(t + 0.1) - (p0 + v * (t + 0.1))).norm(), 0.003);  // carried forward
  EXPECT_FALSE(f.update(t - 0.5, p0));  // from the past
  // a jump of 20 cm: restarted there, at rest
  EXPECT_TRUE(f.update(t + 1.0 / 30, Eigen::Vector2d(0.3, 0.3)));
  EXPECT_LT((f.position(t + 1.0 / 30) - Eigen::Vector2d(0.3, 0.3)).norm(), 1e-12);
  EXPECT_EQ(f.velocity(), Eigen::Vector2d::Zero());
  // a still point: no velocity to speak of
  TargetFilter still;
  for (int k = 0; k < 90; ++k) still.update(k / 30.0, p0 + Eigen::Vector2d(noise(rng), noise(rng)));
  EXPECT_LT(still.velocity().norm(), 0.01);
  EXPECT_THROW(TargetFilter(TargetFilterParams{0.0, 0.1, 0.08, 0.5}), Error);
}

TEST(ServoKinematics, ChainMatchesTheSimulatedRobotAndItsJacobianTheDerivative) {
  const ChainKinematics arm(urdf(), "base_link", "gripper_frame");
  ASSERT_EQ(arm.joints(), sim::armJoints());
  sim::Robot r = sim::Robot::fromFile(kUrdfPath);
  const std::vector<double> q = {0.3, 0.5, -0.2, 1.1, 0.4, 0.7, -0.3};
  for (std::size_t i = 0; i < q.size(); ++i) r.setPosition(arm.joints()[i], q[i]);
  EXPECT_LT((arm.pose(q).matrix() - r.pose("gripper_frame").matrix()).norm(), 1e-9);
  // eJe against finite differences of the tip pose, expressed in the tip frame
  const Eigen::MatrixXd J = arm.jacobianInTip(q);
  const Eigen::Isometry3d T = arm.pose(q);
  const double h = 1e-6;
  for (std::size_t i = 0; i < q.size(); ++i) {
    std::vector<double> qh = q;
    qh[i] += h;
    const Eigen::Isometry3d d = T.inverse() * arm.pose(qh);
    const Eigen::AngleAxisd aa(d.linear());
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(J(k, i), d.translation()(k) / h, 1e-4);
      EXPECT_NEAR(J(3 + k, i), aa.axis()(k) * aa.angle() / h, 1e-4);
    }
  }
  EXPECT_THROW(arm.jacobianInTip({0.0}), Error);
  EXPECT_THROW(ChainKinematics(urdf(), "base_link", "no_such_link"), Error);
}

// The gaze law round the simulated head: a table point 17 cm off the line of sight is brought to the
// image centre (f = 525 px) within 2 px in under 2 s at 30 Hz.
TEST(ServoGazeLaw, CentresATablePointOnTheSimulatedHead) {
  sim::Robot r = sim::Robot::fromFile(kUrdfPath);
  r.setBasePose(sim::Scenario::defaultRobotBase());  // workspace coordinates below
  const ChainKinematics head(urdf(), "base_link", "head_tilt_link");
  r.lookAt({0.0, 0.0, 0.0});
  const Eigen::Vector3d target(0.12, 0.12, 0.0);
  GazeLaw law;
  const double f = 525.0, dt = 1.0 / 30;
  double t_centred = -1;
  double err_px = 1e9;
  for (int k = 0; k < 150; ++k) {
    const Eigen::Isometry3d w_M_c = r.cameraPose();
    const Eigen::Vector3d p = w_M_c.inverse() * target;
    err_px = f * std::hypot(p.x() / p.z(), p.y() / p.z());
    if (k == 0) {
      EXPECT_GT(err_px, 100.0);
    }
    if (err_px < 2.0 && t_centred < 0) t_centred = k * dt;
    const Eigen::Isometry3d c_M_e = w_M_c.inverse() * r.pose("head_tilt_link");
    const auto qdot = law.compute(p.x() / p.z(), p.y() / p.z(), p.z(), 0, 0, c_M_e,
                                  head.jacobianInTip(group(r, head.joints())));
    r.command(sim::headJoints(), limitVelocity(qdot, {1.5, 1.5}));
    r.step(dt);
  }
  EXPECT_GE(t_centred, 0.0) << "not centred, " << err_px << " px off";
  EXPECT_LT(t_centred, 2.0);
  EXPECT_LT(err_px, 0.5);
  std::cout << "[ figures  ] gaze law: centred within 2 px after " << t_centred << " s, final " << err_px
            << " px\n";
  EXPECT_THROW(law.compute(0, 0, 0.0, 0, 0, Eigen::Isometry3d::Identity(), Eigen::MatrixXd::Zero(6, 2)), Error);
}

// A point sliding at 5 cm/s: with its velocity fed forward the lag stays well under a pixel; without,
// a proportional law lags by v / lambda.
TEST(ServoGazeLaw, FollowsASlidingPointWithTheFeedForward) {
  for (bool ff : {true, false}) {
    sim::Robot r = sim::Robot::fromFile(kUrdfPath);
    r.setBasePose(sim::Scenario::defaultRobotBase());
    const ChainKinematics head(urdf(), "base_link", "head_tilt_link");
    r.lookAt({0.0, -0.1, 0.0});
    GazeLaw law;
    const double f = 525.0, dt = 1.0 / 30;
    const Eigen::Vector3d v(0.0, 0.05, 0.0);
    double worst = 0;
    for (int k = 0; k < 150; ++k) {
      const Eigen::Vector3d target = Eigen::Vector3d(0.0, -0.1, 0.0) + v * (k * dt);
      const Eigen::Isometry3d w_M_c = r.cameraPose();
      const Eigen::Vector3d p = w_M_c.inverse() * target;
      if (k > 60) worst = std::max(worst, f * std::hypot(p.x() / p.z(), p.y() / p.z()));
      const Eigen::Vector2d sdot = ff ? GazeLaw::pointMotion(p, w_M_c.linear().transpose() * v) : Eigen::Vector2d::Zero();
      const auto qdot = law.compute(p.x() / p.z(), p.y() / p.z(), p.z(), 0, 0, w_M_c.inverse() * r.pose("head_tilt_link"),
                                    head.jacobianInTip(group(r, head.joints())), sdot);
      r.command(sim::headJoints(), limitVelocity(qdot, {1.5, 1.5}));
      r.step(dt);
    }
    std::cout << "[ figures  ] gaze law, point sliding at 5 cm/s, feed-forward " << (ff ? "on" : "off") << ": worst lag "
              << worst << " px\n";
    if (ff) {
      EXPECT_LT(worst, 1.0);
    } else {
      EXPECT_GT(worst, 3.0);
    }
  }
}

TEST(ServoGraspLaw, PreGraspPoseIsAboveTheObjectPointingDown) {
  Eigen::Isometry3d o = Eigen::Isometry3d::Identity();
  o.translation() = Eigen::Vector3d(0.1, -0.1, 0.0);
  o.linear() = Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  PreGraspParams p;
  p.offset_m = 0.2;
  const Eigen::Isometry3d g = preGraspPose(o, p, 0.4);
  EXPECT_NEAR((g.translation() - Eigen::Vector3d(0.1, -0.1, 0.2)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((g.linear().col(2) - Eigen::Vector3d(0, 0, -1)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(yawOf(g.linear()), 0.5, 1e-12);
  EXPECT_NEAR(std::abs(std::remainder(yawOf(preGraspPose(o, p, 0.5 + M_PI).linear()) - 0.5 - M_PI, 2 * M_PI)),
              0.0, 1e-12);  // symmetric gripper: the nearer of yaw and yaw + pi
  p.symmetric_gripper = false;
  EXPECT_NEAR(yawOf(preGraspPose(o, p, 0.5 + M_PI).linear()), 0.5, 1e-12);
}

// The grasp law round the simulated arm from its start (straight up, the simulation's; singular): the
// gripper reaches a pre-grasp pose 15 cm above a point on the table within 5 mm and 2 degrees, and keeps within them.
TEST(ServoGraspLaw, ReachesThePreGraspPoseOnTheSimulatedArm) {
  sim::Robot r = sim::Robot::fromFile(kUrdfPath);
  r.setBasePose(sim::Scenario::defaultRobotBase());
  const ChainKinematics arm(urdf(), "base_link", "gripper_frame");  // poses in base_link
  const std::vector<double> q0 = {0, 0, 0, 0, 0, 0, 0};
  for (std::size_t i = 0; i < q0.size(); ++i) r.setPosition(arm.joints()[i], q0[i]);
  Eigen::Isometry3d o = Eigen::Isometry3d::Identity();
  o.translation() = Eigen::Vector3d(0.05, -0.10, 0.0);
  o.linear() = Eigen::AngleAxisd(-0.5, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Isometry3d gd =  // the object is in the workspace; the chain's poses are in base_link
      r.basePose().inverse() * preGraspPose(o, PreGraspParams{}, yawOf(r.pose("gripper_frame").linear()));
  GraspLaw law;
  const double dt = 1.0 / 30;
  double t_reached = -1;
  PoseError e;
  std::vector<double> limits;
  for (const auto& j : r.joints())
    if (j.name.rfind("arm_", 0) == 0) limits.push_back(j.max_velocity);
  for (int k = 0; k < 600; ++k) {
    const std::vector<double> q = group(r, arm.joints());
    e = poseError(arm.pose(q), gd);
    if (e.translation_m < 0.005 && e.rotation_rad < 2 * M_PI / 180 && t_reached < 0) t_reached = k * dt;
    r.command(sim::armJoints(), limitVelocity(law.compute(arm.pose(q), gd, arm.jacobianInTip(q)), limits));
    r.step(dt);
  }
  EXPECT_GE(t_reached, 0.0) << e.translation_m << " m, " << e.rotation_rad * 180 / M_PI << " deg off";
  EXPECT_LT(e.translation_m, 0.005);
  EXPECT_LT(e.rotation_rad, 2 * M_PI / 180);
  std::cout << "[ figures  ] grasp law: within 5 mm / 2 deg after " << t_reached << " s; final "
            << e.translation_m * 1000 << " mm, " << e.rotation_rad * 180 / M_PI << " deg\n";
}

namespace {
Eigen::Isometry3d objectAt(double x, double y, double yaw) {
  Eigen::Isometry3d o = Eigen::Isometry3d::Identity();
  o.translation() = Eigen::Vector3d(x, y, 0.0);
  o.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return o;
}
}  // namespace

TEST(ServoKinematics, LimitsInverseAndClearanceFromTheUrdf) {
  const sim::Robot r = sim::Robot::fromFile(kUrdfPath);
  const ChainKinematics arm(urdf(), "base_link", "gripper_frame");
  ASSERT_EQ(arm.joints().size(), 7u);
  for (std::size_t i = 0; i < arm.joints().size(); ++i)
    for (const auto& j : r.joints())
      if (j.name == arm.joints()[i]) {
        EXPECT_EQ(arm.lower()[i], j.lower);
        EXPECT_EQ(arm.upper()[i], j.upper);
        EXPECT_EQ(arm.maxVelocity()[i], j.max_velocity);
      }
  std::mt19937 rng(7);
  int solved = 0;
  for (int k = 0; k < 20; ++k) {
    std::vector<double> q(7), seed(7);
    for (std::size_t i = 0; i < 7; ++i) {
      std::uniform_real_distribution<double> u(0.8 * arm.lower()[i], 0.8 * arm.upper()[i]);
      q[i] = u(rng);
      seed[i] = q[i] + std::uniform_real_distribution<double>(-0.2, 0.2)(rng);
    }
    const Eigen::Isometry3d t = arm.pose(q);
    EXPECT_LE((t.translation() - arm.shoulder()).norm(), arm.reach() + 1e-9);
    if (const auto s = arm.inverse(t, seed)) {
      ++solved;
      const PoseError e = poseError(arm.pose(*s), t);
      EXPECT_LT(e.translation_m, 1e-4);
      for (std::size_t i = 0; i < 7; ++i) EXPECT_TRUE((*s)[i] >= arm.lower()[i] && (*s)[i] <= arm.upper()[i]);
    }
  }
  EXPECT_GE(solved, 18) << "the joint-limited solver from a nearby seed";
  // Far beyond the chain: no solution.
  Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
  far.translation() = arm.shoulder() + Eigen::Vector3d(arm.reach() + 0.1, 0, 0);
  EXPECT_FALSE(arm.inverse(far, std::vector<double>(7, 0.1)));
  // Upright (all zero) every link is above the table; the arm's base cylinder is the lowest, 10 cm up.
  const Clearance c = arm.clearance(std::vector<double>(7, 0.0), sim::Scenario::defaultRobotBase(),
                                    Eigen::Vector3d::UnitZ(), 0.0);
  EXPECT_NEAR(c.height_m, 0.10, 1e-9);
  EXPECT_EQ(c.link, "arm_base");
}

TEST(ServoGraspPlanner, EquivalentGraspsAndTheirSymmetry) {
  const Eigen::Isometry3d o = objectAt(0.2, 0.1, 0.3);
  GraspParams p;
  p.symmetry = 2;
  auto tiers = equivalentGrasps(o, p, Eigen::Vector2d(1, 0));
  ASSERT_EQ(tiers.size(), 4u);
  EXPECT_EQ(tiers[0].size(), 2u);  // a box turned by half a circle, a two-finger gripper: yaw, yaw + pi
  EXPECT_EQ(tiers[1].size(), 8u);  // four lean directions
  const Eigen::Isometry3d vertical = preGraspPose(o, PreGraspParams{}, 0.3);
  EXPECT_LT(poseError(tiers[0][0].pre_grasp, vertical).translation_m, 1e-12);
  EXPECT_LT(poseError(tiers[0][0].pre_grasp, vertical).rotation_rad, 1e-12);
  for (const Grasp& g : tiers[3]) {  // 30 degrees from vertical, the object 15 cm along the approach
    EXPECT_NEAR(std::acos(-g.pre_grasp.linear().col(2).z()), M_PI / 6, 1e-9);
    const Eigen::Vector3d to = o.translation() - g.pre_grasp.translation();
    EXPECT_NEAR(to.norm(), 0.15, 1e-12);
    EXPECT_NEAR(to.normalized().dot(g.pre_grasp.linear().col(2)), 1.0, 1e-12);
  }
  p.symmetry = 4;
  EXPECT_EQ(equivalentGrasps(o, p, Eigen::Vector2d(1, 0))[0].size(), 4u);
  p.symmetry = 0;  // any angle, every 30 degrees
  EXPECT_EQ(equivalentGrasps(o, p, Eigen::Vector2d(1, 0))[0].size(), 12u);
  p.symmetry = 1, p.two_finger = false;
  EXPECT_EQ(equivalentGrasps(o, p, Eigen::Vector2d(1, 0))[0].size(), 1u);
  EXPECT_NEAR(yawDifference(0.1, 0.1 + M_PI, 1, true), 0.0, 1e-12);
  EXPECT_NEAR(yawDifference(0.1, 0.1 + M_PI, 1, false), M_PI, 1e-12);
  EXPECT_NEAR(yawDifference(0.0, M_PI / 2 + 0.05, 4, false), 0.05, 1e-12);
  EXPECT_NEAR(yawDifference(0.0, 1.0, 0, true), 0.0, 1e-12);
  EXPECT_NEAR(yawDifference(0.0, M_PI / 3 + 0.02, 3, true), 0.02, 1e-12);  // lcm(3, 2): every 60 degrees
}

TEST(ServoGraspLaw, LimitScaleKeepsEveryJointInside) {
  const std::vector<double> lo{-1, -1}, hi{1, 1};
  EXPECT_DOUBLE_EQ(limitScale({0, 0}, {1, 1}, lo, hi, 0.1), 1.0);
  EXPECT_DOUBLE_EQ(limitScale({0.95, 0}, {1, 0}, lo, hi, 0.1), 0.5);
  EXPECT_DOUBLE_EQ(limitScale({1.0, 0}, {1, 0}, lo, hi, 0.1), 0.0);
  EXPECT_DOUBLE_EQ(limitScale({1.0, 0}, {-1, 0}, lo, hi, 0.1), 1.0);  // back inside is free
  EXPECT_THROW(limitScale({0}, {1, 1}, lo, hi, 0.1), Error);
}

namespace {
struct ApproachRun {
  bool planned = false, reached = false;
  double t_reach = -1, err_mm = 1e9, err_deg = 1e9, min_clearance = 1e9;
  int limit_violations = 0;
  std::string state;
};
// One approach on the simulated arm at 30 Hz from its present joints, the object seen where it is.
ApproachRun approachOnce(sim::Robot& r, const ChainKinematics& arm, Approach& a, const Eigen::Isometry3d& o, double max_s,
                 const std::function<Eigen::Isometry3d(double)>& seen = {}) {
  ApproachRun run;
  const double dt = 1.0 / 30;
  const Eigen::Isometry3d w_M_b = r.basePose();
  const Eigen::Vector3d cam = r.cameraPose().translation();
  run.planned = a.start(0.0, o, group(r, arm.joints()), w_M_b, cam);
  run.state = a.state();
  if (!run.planned) return run;
  for (int k = 0; k * dt < max_s && a.approaching(); ++k) {
    const double t = k * dt;
    a.observe(t, seen ? seen(t) : o);
    const std::vector<double> q = group(r, arm.joints());
    const std::vector<double> v = a.step(t, q, w_M_b);
    for (std::size_t i = 0; i < q.size(); ++i) {
      const double qn = q[i] + v[i] * dt;
      if (qn < arm.lower()[i] - 1e-9 || qn > arm.upper()[i] + 1e-9) ++run.limit_violations;
    }
    r.command(sim::armJoints(), v);
    r.step(dt);
    run.min_clearance = std::min(run.min_clearance,
                                 arm.clearance(group(r, arm.joints()), w_M_b, Eigen::Vector3d::UnitZ(), 0.0, true).height_m);
    if (a.phase() == Approach::Phase::Reached) run.t_reach = t + dt;
  }
  run.state = a.state();
  const PoseError e = poseError(r.pose("gripper_frame"), a.plan().grasp.pre_grasp);
  run.err_mm = e.translation_m * 1000, run.err_deg = e.rotation_rad * 180 / M_PI;
  run.reached = a.phase() == Approach::Phase::Reached;
  return run;
}
}  // namespace

TEST(ServoApproach, ReachesWhatItCanAndRefusesTheRestOnTheSimulatedArm) {
  sim::Robot r = sim::Robot::fromFile(kUrdfPath);
  r.setBasePose(sim::Scenario::defaultRobotBase());
  const ChainKinematics arm(urdf(), "base_link", "gripper_frame");
  ApproachParams p;
  p.grasp.symmetry = 2;
  Approach a(arm, p);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> ux(-0.3, 0.9), uy(-0.8, 0.6), uyaw(-M_PI, M_PI);
  int reached = 0, refused = 0, failed = 0;
  double worst_mm = 0, worst_deg = 0, worst_t = 0, min_clear = 1e9;
  for (int k = 0; k < 16; ++k) {
    const Eigen::Isometry3d o = objectAt(ux(rng), uy(rng), uyaw(rng));
    const ApproachRun run = approachOnce(r, arm, a, o, 20.0);
    if (!run.planned) {
      ++refused;
      EXPECT_EQ(run.state.rfind("unreachable: ", 0), 0u) << run.state;
      continue;
    }
    EXPECT_EQ(run.limit_violations, 0);
    min_clear = std::min(min_clear, run.min_clearance);
    if (run.reached && run.t_reach < 15.0 && run.err_mm < 5 && run.err_deg < 2) {
      ++reached;
      worst_mm = std::max(worst_mm, run.err_mm), worst_deg = std::max(worst_deg, run.err_deg);
      worst_t = std::max(worst_t, run.t_reach);
    } else {
      ++failed;
      ADD_FAILURE() << "(" << o.translation().x() << ", " << o.translation().y() << "): " << run.state << ", "
                    << run.err_mm << " mm, " << run.err_deg << " deg after " << run.t_reach << " s";
    }
  }
  std::printf("[ figures  ] approach (unit, the simulated arm): %d reached (worst %.2f mm, %.3f deg, %.2f s), "
              "%d refused as unreachable, %d failed; lowest point of a moving link %.1f mm above the table\n", reached, worst_mm,
              worst_deg, worst_t, refused, failed, min_clear * 1000);
  EXPECT_GT(reached, 4);
  EXPECT_GT(refused, 2);
  EXPECT_GE(min_clear, p.grasp.table_margin_m - 1e-3);
}

TEST(ServoApproach, RefusesATargetThatMovedBeforeTheSecondLook) {
  sim::Robot r = sim::Robot::fromFile(kUrdfPath);
  r.setBasePose(sim::Scenario::defaultRobotBase());
  const ChainKinematics arm(urdf(), "base_link", "gripper_frame");
  Approach a(arm, ApproachParams{});
  const Eigen::Isometry3d o = objectAt(0.06, -0.12, 0.35);
  // Seen 5 cm farther from 1 s on, while the arm is on its way to the look pose.
  const ApproachRun run = approachOnce(r, arm, a, o, 20.0, [&](double t) {
    return t < 1.0 ? o : Eigen::Isometry3d(Eigen::Translation3d(0.05, 0, 0) * o);
  });
  EXPECT_EQ(run.state.rfind("aborted: target moved 50 mm", 0), 0u) << run.state;
  // Seen where it was: reached.
  const ApproachRun still = approachOnce(r, arm, a, o, 20.0);
  EXPECT_TRUE(still.reached) << still.state;
}

TEST(ServoApproach, KeepsEveryLinkAboveTheTable) {
  const ChainKinematics arm(urdf(), "base_link", "gripper_frame");
  const Eigen::Isometry3d w_M_b = sim::Scenario::defaultRobotBase();
  // The gripper pointing down, its lowest point 5 cm above the table.
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(0.1, -0.1, 0.05);
  t.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const auto q = arm.inverse(w_M_b.inverse() * t, {0.0, 0.8, 0.0, 1.2, 0.0, 1.0, 0.0});
  ASSERT_TRUE(q);
  const Clearance c0 = arm.clearance(*q, w_M_b, Eigen::Vector3d::UnitZ(), 0.0, true);
  EXPECT_NEAR(c0.height_m, 0.05, 1e-3);
  EXPECT_EQ(c0.link, "gripper_frame");
  // Joint velocities that move the gripper straight down at `speed` (its z points down).
  auto down = [&](const std::vector<double>& qq, double speed) {
    const Eigen::MatrixXd J = arm.jacobianInTip(qq);
    Eigen::VectorXd twist = Eigen::VectorXd::Zero(6);
    twist(2) = speed;
    const Eigen::VectorXd v = J.completeOrthogonalDecomposition().solve(twist);
    return std::vector<double>(v.data(), v.data() + v.size());
  };
  // 0.1 s ahead: 1 cm down keeps the 2 cm margin; 5 cm down is scaled to about 3 cm.
  EXPECT_DOUBLE_EQ(tableScale(arm, *q, down(*q, 0.1), w_M_b, 0.0, 0.02, 0.1), 1.0);
  const double s = tableScale(arm, *q, down(*q, 0.5), w_M_b, 0.0, 0.02, 0.1);
  EXPECT_NEAR(s, 0.6, 0.02);
  EXPECT_DOUBLE_EQ(tableScale(arm, *q, down(*q, -0.5), w_M_b, 0.0, 0.02, 0.1), 1.0);  // up is free
  // At the margin, any way down is refused.
  t.translation().z() = 0.02;
  const auto q2 = arm.inverse(w_M_b.inverse() * t, *q);
  ASSERT_TRUE(q2);
  EXPECT_EQ(tableScale(arm, *q2, down(*q2, 0.1), w_M_b, 0.0, 0.02, 0.1), 0.0);
  // A plan whose every grasp would put a link inside the margin is refused and says so.
  GraspParams p;
  p.table_margin_m = 0.2;  // above the 15 cm pre-grasp
  const GraspPlan plan = planGrasp(arm, w_M_b, objectAt(0.1, -0.1, 0.0), std::vector<double>(7, 0.0), p);
  EXPECT_FALSE(plan.reachable);
  EXPECT_NE(plan.why.find("from the table (margin 200 mm)"), std::string::npos) << plan.why;
}
