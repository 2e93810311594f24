// The simulated robot: joints stop at their URDF limits, the camera frame follows the head, and a
// commanded pan moves a rendered object the expected way in the image.
#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "neurodyn/core/error.h"
#include "neurodyn/sim/renderer.h"
#include "neurodyn/sim/robot.h"
#include "neurodyn/sim/scenario.h"

using namespace neurodyn::sim;

namespace {
const std::string kShare = NEURODYN_SOURCE_DIR;
Robot robot() {
  Robot r = Robot::fromFile(kShare + "/urdf/neurodyn_robot.urdf");
  r.setBasePose(Scenario::defaultRobotBase());  // where the scenarios' robot stands
  return r;
}
}  // namespace

// The URDF is rooted at base_link; where it stands in the workspace is the simulation's own truth
// (the scenario's `robot:`), applied to every pose the robot gives.
TEST(SimRobot, BasePoseCarriesEveryFrameIntoTheWorkspace) {
  Robot r = Robot::fromFile(kShare + "/urdf/neurodyn_robot.urdf");
  EXPECT_EQ(r.rootFrame(), "base_link");
  EXPECT_TRUE(r.basePose().isApprox(Eigen::Isometry3d::Identity()));
  r.setPosition("head_tilt_joint", 0.8);
  const Eigen::Isometry3d b_M_c = r.cameraPose(), b_M_g = r.pose("gripper_frame");
  const Catalogue cat = loadCatalogue(kShare + "/config/objects.yaml");
  const Scenario moved = parseScenario(
      "robot: {x: -0.47, y: 0.02, z: 0.003, yaw_deg: 2.0}\nobjects: [{object: tuna_can}]", "moved", cat);
  EXPECT_NEAR(moved.workspace_T_base.translation().x(), -0.47, 1e-12);
  EXPECT_NEAR(std::atan2(moved.workspace_T_base.linear()(1, 0), moved.workspace_T_base.linear()(0, 0)),
              2.0 * M_PI / 180, 1e-12);
  r.setBasePose(moved.workspace_T_base);
  EXPECT_TRUE(r.cameraPose().isApprox(moved.workspace_T_base * b_M_c, 1e-12));
  EXPECT_TRUE(r.pose("gripper_frame").isApprox(moved.workspace_T_base * b_M_g, 1e-12));
  // Unset, the scenario's robot stands where it always has; an unknown key is refused.
  const Scenario plain = parseScenario("objects: [{object: tuna_can}]", "plain", cat);
  EXPECT_TRUE(plain.workspace_T_base.isApprox(Eigen::Isometry3d(Eigen::Translation3d(-0.45, 0, 0))));
  EXPECT_THROW(parseScenario("robot: {yaw: 1}\nobjects: [{object: tuna_can}]", "bad", cat), neurodyn::Error);
}

TEST(SimRobot, JointsStopAtTheirLimitsAndVelocitiesAreClamped) {
  Robot r = robot();
  EXPECT_EQ(r.joints().size(), 9u);
  r.command(headJoints(), {10.0, -10.0});  // far beyond the 1.5 rad/s limit
  std::vector<double> first = r.step(0.1);
  EXPECT_NEAR(r.position("head_pan_joint"), 0.15, 1e-12);  // clamped to 1.5 rad/s
  EXPECT_NEAR(r.position("head_tilt_joint"), -0.15, 1e-12);
  for (int i = 0; i < 100; ++i) r.step(0.1);
  EXPECT_DOUBLE_EQ(r.position("head_pan_joint"), 1.6);
  EXPECT_DOUBLE_EQ(r.position("head_tilt_joint"), -0.4);
  const std::vector<double> at_limit = r.step(0.1);
  for (double v : at_limit) EXPECT_EQ(v, 0.0);  // stopped, not pushing on
  // Back off the limit: it moves again.
  r.command(headJoints(), {-1.0, 0.0});
  r.step(0.1);
  EXPECT_NEAR(r.position("head_pan_joint"), 1.5, 1e-12);

  r.command(armJoints(), {0, 0, 0, 5.0, 0, 0, -5.0});
  for (int i = 0; i < 100; ++i) r.step(0.05);
  EXPECT_DOUBLE_EQ(r.position("arm_joint_4"), 2.0);
  EXPECT_DOUBLE_EQ(r.position("arm_joint_7"), -2.9);
  EXPECT_DOUBLE_EQ(r.position("arm_joint_1"), 0.0);
  EXPECT_THROW(r.command(armJoints(), {1.0, 2.0}), neurodyn::Error);
  EXPECT_THROW(r.command(headJoints(), {NAN, 0.0}), neurodyn::Error);
  r.setPosition("head_tilt_joint", 9.0);
  EXPECT_DOUBLE_EQ(r.position("head_tilt_joint"), 1.5);
}

TEST(SimRobot, CameraFrameFollowsTheHead) {
  Robot r = robot();
  // Head straight: the optical axis looks along workspace +x, image right is -y, image down is -z.
  const Eigen::Isometry3d c = r.cameraPose();
  EXPECT_TRUE(c.linear().col(2).isApprox(Eigen::Vector3d::UnitX(), 1e-9));
  EXPECT_TRUE(c.linear().col(0).isApprox(-Eigen::Vector3d::UnitY(), 1e-9));
  EXPECT_TRUE(c.linear().col(1).isApprox(-Eigen::Vector3d::UnitZ(), 1e-9));
  // Tilted down by 0.5 rad, the optical axis points down.
  r.setPosition("head_tilt_joint", 0.5);
  EXPECT_NEAR(r.cameraPose().linear().col(2).z(), -std::sin(0.5), 1e-9);
  // lookAt centres a table point.
  const Eigen::Vector3d target(0.1, 0.05, 0.0);
  EXPECT_LT(r.lookAt(target), 1e-6);
  const Eigen::Vector3d p = r.cameraPose().inverse() * target;
  EXPECT_NEAR(p.x() / p.z(), 0.0, 1e-6);
  EXPECT_NEAR(p.y() / p.z(), 0.0, 1e-6);
  EXPECT_GT(r.position("head_pan_joint"), 0.0);  // the target is to the left (+y)
  // The gripper frame exists and moves with the arm.
  const Eigen::Vector3d g0 = r.pose("gripper_frame").translation();
  r.setPosition("arm_joint_2", 0.5);
  EXPECT_GT((r.pose("gripper_frame").translation() - g0).norm(), 0.1);
}

TEST(SimRobot, CommandedPanMovesTheRenderedObjectTheExpectedWay) {
  const Catalogue cat = loadCatalogue(kShare + "/config/objects.yaml");
  Scene s;
  s.objects.push_back({"can", cat.find("tuna_can"), tablePose(0.1, 0.0, 0.0)});
  Robot r = robot();
  r.lookAt({0.1, 0.0, 0.02});
  Renderer ren(CameraIntrinsics{});
  const cv::Point2d c0 = maskCentroid(ren.render(s, r.cameraPose(), kIds).ids, 0);
  ASSERT_GT(c0.x, 0);
  EXPECT_NEAR(c0.x, 319.5, 3.0);
  // A positive pan velocity turns the head left (about +z): the object moves right in the image.
  r.command(headJoints(), {0.2, 0.0});
  r.step(0.5);  // 0.1 rad
  r.stop();
  const cv::Point2d c1 = maskCentroid(ren.render(s, r.cameraPose(), kIds).ids, 0);
  EXPECT_GT(c1.x - c0.x, 20.0);
  EXPECT_LT(std::abs(c1.y - c0.y), 0.5 * (c1.x - c0.x));
  // By as much as the pinhole model predicts for the object's centre (within 2 px: the mask
  // centroid is not exactly the centre's projection).
  Robot r0 = robot();
  r0.lookAt({0.1, 0.0, 0.02});
  const Eigen::Vector3d centre(0.1, 0.0, 0.0225);
  const double predicted = ren.project(r.cameraPose(), centre).x - ren.project(r0.cameraPose(), centre).x;
  EXPECT_NEAR(c1.x - c0.x, predicted, 2.0);
  // And a positive tilt velocity (down) moves it up.
  r.command(headJoints(), {0.0, 0.2});
  r.step(0.5);
  const cv::Point2d c2 = maskCentroid(ren.render(s, r.cameraPose(), kIds).ids, 0);
  EXPECT_LT(c2.y - c1.y, -20.0);
}

TEST(SimScenario, PathsPushesAndTouchingPairs) {
  const Catalogue cat = loadCatalogue(kShare + "/config/objects.yaml");
  const Scenario d = loadScenario(kShare + "/config/scenarios/default.yaml", cat);
  ASSERT_EQ(d.objects.size(), 6u);
  auto pos = [&](const Scenario& sc, double t, const std::string& name) {
    for (const auto& o : sc.sceneAt(t).objects)
      if (o.name == name) return Eigen::Vector3d(o.workspace_T_object.translation());
    throw neurodyn::Error("no " + name);
  };
  // The ball goes round its square at 5 cm/s and comes back (period 0.4 m / 0.05 m/s = 8 s).
  EXPECT_TRUE(pos(d, 0, "ball").isApprox(pos(d, 8.0, "ball"), 1e-9));
  EXPECT_NEAR((pos(d, 1.0, "ball") - pos(d, 0, "ball")).norm(), 0.05, 1e-9);
  // The hand hovers over the mug while it waits, then the can moves with it.
  EXPECT_NEAR((pos(d, 5.0, "hand") - Eigen::Vector3d(0.05, -0.10, 0.12)).norm(), 0.0, 1e-9);
  EXPECT_TRUE(pos(d, 8.0, "tuna_can").isApprox(Eigen::Vector3d(0.2, -0.1, 0), 1e-9));
  EXPECT_NEAR(pos(d, 9.5, "tuna_can").y() - pos(d, 9.0, "tuna_can").y(),
              pos(d, 9.5, "hand").y() - pos(d, 9.0, "hand").y(), 1e-3);
  // The pairs touch: rendered, their masks are adjacent.
  const Scenario p = loadScenario(kShare + "/config/scenarios/pairs.yaml", cat);
  Robot r = robot();
  r.lookAt(p.look_at);
  Renderer ren(CameraIntrinsics{});
  const Frame f = ren.render(p.sceneAt(0), r.cameraPose(), kIds);
  for (int pair = 0; pair < 2; ++pair) {
    cv::Mat a = f.ids == std::uint16_t(2 * pair + 1), b = f.ids == std::uint16_t(2 * pair + 2), grown;
    ASSERT_GT(cv::countNonZero(a), 100);
    ASSERT_GT(cv::countNonZero(b), 100);
    cv::dilate(a, grown, cv::Mat(), cv::Point(-1, -1), 2);
    EXPECT_GT(cv::countNonZero(grown & b), 0) << "pair " << pair << " does not touch";
  }
  EXPECT_THROW(parseScenario("objects:\n  - {object: cola_can, speed: 3}\n", "t", cat), neurodyn::Error);
  EXPECT_THROW(parseScenario("objects:\n  - {object: no_such}\n", "t", cat), neurodyn::Error);
}

TEST(SimRobot, TheArmEntersTheViewWhenItReachesOverTheTable) {
  Robot r = robot();
  r.lookAt({0.05, 0.0, 0.0});
  Renderer ren(CameraIntrinsics{});
  const std::vector<std::string> arm{"arm_", "gripper"};
  Scene s;
  s.objects = r.visuals(arm);
  ASSERT_EQ(s.objects.size(), 9u);  // arm_base, seven links, the gripper
  cv::Mat ids = ren.render(s, r.cameraPose(), kIds).ids;
  const int upright = cv::countNonZero(ids > 0);
  // Turned towards the table's middle, shoulder forward (joint 2 about y, positive: towards +x), elbow
  // and wrist bent: the arm reaches over the table, in front of the camera.
  r.setPosition("arm_joint_1", 0.6);
  r.setPosition("arm_joint_2", 1.0);
  r.setPosition("arm_joint_4", 1.2);
  r.setPosition("arm_joint_6", 0.6);
  s.objects = r.visuals(arm);
  ids = ren.render(s, r.cameraPose(), kIds).ids;
  const int reaching = cv::countNonZero(ids > 0);
  EXPECT_GT(reaching, upright + 2000);
  // The gripper's visual is where its frame is: its box centre 2 cm behind the frame.
  for (const auto& p : s.objects)
    if (p.name == "robot/gripper_frame") {
      const Eigen::Vector3d centre = p.workspace_T_object * Eigen::Vector3d(0, 0, 0.02);
      EXPECT_LT((centre - r.pose("gripper_frame") * Eigen::Vector3d(0, 0, -0.02)).norm(), 1e-9);
    }
}
