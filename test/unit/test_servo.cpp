// The servo layer without ROS: the gating decisions, the velocity limit, the chain Jacobian against a
// numerical derivative, and both ViSP control laws closed round the simulated robot (sim/robot.h) at
// the camera's 30 Hz: the gaze law centres a table point, the grasp law brings the gripper to a
// pre-grasp pose.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <sstream>

#include "neurodyn/core/error.h"
#include "neurodyn/servo/gating.h"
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
