// GraspApproach over many object poses (test/ros/servo_grasp_reach.test): a seeded spread over the
// table and beyond the arm's reach, plus a few placed where the arm surely reaches and surely does
// not. Each pose is fed as object_pose (with a RECOGNIZED recognition) until the approach ends; every
// wait is a condition with a deadline; simulated time is counted in camera frames (1 / rate each).
// Per pose: a reachable one must be reached (the gripper through tf within 5 mm and 2 degrees of
// ~grasp_target) in under 15 s of simulated time, ~grasp_target must be an equivalent grasp of the
// object (15 cm back from its table point along the gripper's z, tilted at most 30 degrees); an
// unreachable one must say `unreachable: ...` within 1 s and the arm must not move. Over the whole
// run no link point (the URDF's geometry at the joint_states, and every link frame through tf) is
// below the table, and no command would carry a joint past its limit within a control cycle.
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <algorithm>
#include <cmath>
#include <random>

#include <geometry_msgs/PoseStamped.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Float64MultiArray.h>
#include <std_msgs/String.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include "neurodyn/Recognition.h"
#include "neurodyn/servo/kinematics.h"
#include "ros_test_util.h"

using neurodyn_test::spinFor;
using neurodyn_test::waitFor;

namespace {
const double kRate = 30.0;  // the camera's, servo_grasp_reach.test

double deg(double r) { return r * 180 / M_PI; }

struct Seeded {
  double x, y, yaw;
  int kind;  // 0: seeded, 1: surely reachable, 2: surely beyond reach
};
}  // namespace

TEST(ServoGraspReach, ReachesWhatItCanAndRefusesTheRestAtOnce) {
  ros::NodeHandle nh;
  std::string urdf;
  ASSERT_TRUE(nh.getParam("/robot_description", urdf));
  const neurodyn::servo::ChainKinematics arm(urdf, "base_link", "gripper_frame");
  const double offset = nh.param("/grasp_approach/offset", 0.15);
  tf2_ros::Buffer tf(ros::Duration(60));
  tf2_ros::TransformListener listener(tf);
  int frames = 0;
  std::string state;
  std::vector<std::pair<ros::WallTime, std::string>> states;
  geometry_msgs::PoseStampedConstPtr target;
  std::vector<double> q(arm.joints().size(), 0.0);
  bool have_q = false;
  ros::WallTime last_motion;
  double lowest_geometry = 1e9, lowest_frame = 1e9;
  std::string lowest_link;
  int limit_commands = 0, commands = 0;
  auto s1 = nh.subscribe<sensor_msgs::CameraInfo>("/camera/camera_info", 100, [&](const auto&) { ++frames; });
  auto s2 = nh.subscribe<std_msgs::String>("/grasp_approach/state", 100, [&](const auto& m) {
    state = m->data;
    states.emplace_back(ros::WallTime::now(), m->data);
  });
  auto s3 = nh.subscribe<geometry_msgs::PoseStamped>("/grasp_approach/grasp_target", 10,
                                                      [&](const auto& m) { target = m; });
  Eigen::Isometry3d w_M_b = Eigen::Isometry3d::Identity();
  auto s4 = nh.subscribe<sensor_msgs::JointState>("/joint_states", 100, [&](const auto& m) {
    std::vector<double> next = q;
    for (std::size_t i = 0; i < m->name.size(); ++i)
      for (std::size_t k = 0; k < arm.joints().size(); ++k)
        if (m->name[i] == arm.joints()[k]) next[k] = m->position[i];
    for (std::size_t k = 0; k < q.size(); ++k)
      if (have_q && std::abs(next[k] - q[k]) > 1e-9) last_motion = ros::WallTime::now();
    q = next;
    have_q = true;
    const neurodyn::servo::Clearance c = arm.clearance(q, w_M_b, Eigen::Vector3d::UnitZ(), 0.0, true);
    if (c.height_m < lowest_geometry) lowest_geometry = c.height_m, lowest_link = c.link;
  });
  auto s5 = nh.subscribe<std_msgs::Float64MultiArray>("/arm/joint_velocity", 100, [&](const auto& m) {
    if (m->data.size() != q.size()) return;
    ++commands;
    for (std::size_t k = 0; k < q.size(); ++k) {
      const double qn = q[k] + m->data[k] / kRate;
      if ((qn > arm.upper()[k] + 1e-6 && m->data[k] > 0) || (qn < arm.lower()[k] - 1e-6 && m->data[k] < 0)) {
        ++limit_commands;
        break;
      }
    }
  });
  auto pub = nh.advertise<geometry_msgs::PoseStamped>("/test/object_pose", 10);
  auto rec_pub = nh.advertise<neurodyn::Recognition>("/test/recognition", 10);
  Eigen::Isometry3d w_M_o = Eigen::Isometry3d::Identity();
  bool feeding = false;
  ros::WallTimer feeder = nh.createWallTimer(ros::WallDuration(0.1), [&](const ros::WallTimerEvent&) {
    if (!feeding) return;
    geometry_msgs::PoseStamped p;
    p.header.frame_id = "workspace";
    p.header.stamp = ros::Time::now();
    p.pose = tf2::toMsg(w_M_o);
    pub.publish(p);
    neurodyn::Recognition r;
    r.header = p.header;
    r.state = neurodyn::Recognition::RECOGNIZED;
    r.label = "box";
    rec_pub.publish(r);
  });
  ASSERT_TRUE(waitFor([&] { return have_q && frames > 5; }, 60)) << "no joint_states / camera";
  ASSERT_TRUE(tf.canTransform("workspace", "base_link", ros::Time(0), ros::Duration(20)));
  w_M_b = tf2::transformToEigen(tf.lookupTransform("workspace", "base_link", ros::Time(0)));

  // The poses: a seeded spread over the table and past the arm's reach (the shoulder stands at about
  // (-0.40, -0.30) in the workspace), consecutive ones at least 10 cm apart; then the sure ones.
  std::vector<Seeded> poses;
  std::mt19937 rng(2026);
  std::uniform_real_distribution<double> ux(-0.35, 0.95), uy(-0.85, 0.7), uyaw(-M_PI, M_PI);
  while (poses.size() < 30) {
    const double x = ux(rng), y = uy(rng), yaw = uyaw(rng);
    if (!poses.empty() && std::hypot(x - poses.back().x, y - poses.back().y) < 0.10) continue;
    poses.push_back({x, y, yaw, 0});
  }
  for (const auto& p : std::vector<Seeded>{{0.05, -0.05, 0.3, 1}, {0.9, 0.5, 1.0, 2}, {0.2, 0.1, -0.8, 1},
                                           {0.95, -0.6, 0.2, 2}, {-0.1, 0.2, 2.0, 1}, {0.7, 0.6, -2.0, 2}})
    poses.push_back(p);

  int reached = 0, refused = 0, failed = 0, n_reachable = 0;
  double worst_mm = 0, worst_deg = 0, worst_s = 0, sum_s = 0, worst_refuse_s = 0, max_tilt = 0;
  double worst_target_mm = 0;
  int tilted = 0;
  for (std::size_t k = 0; k < poses.size(); ++k) {
    const Seeded& s = poses[k];
    w_M_o = Eigen::Isometry3d::Identity();
    w_M_o.translation() = Eigen::Vector3d(s.x, s.y, 0.0);
    w_M_o.linear() = Eigen::AngleAxisd(s.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const std::size_t i_state = states.size();
    const int f0 = frames;
    const ros::WallTime t0 = ros::WallTime::now();
    feeding = true;
    std::string outcome;
    auto ended = [&] {
      for (std::size_t i = i_state; i < states.size(); ++i) {
        const std::string& st = states[i].second;
        if (st == "reached" || st.rfind("unreachable", 0) == 0 || st.rfind("aborted", 0) == 0) {
          outcome = st;
          return true;
        }
      }
      return false;
    };
    const bool done = waitFor(ended, 90);
    const double sim_s = (frames - f0) / kRate;
    char where[120];
    std::snprintf(where, sizeof where, "pose %zu (%.3f, %.3f, yaw %.0f deg)", k, s.x, s.y, deg(s.yaw));
    if (!done) {
      ++failed;
      ADD_FAILURE() << where << ": no end of the approach; state '" << state << "'";
      continue;
    }
    if (outcome.rfind("unreachable", 0) == 0) {
      ++refused;
      double t_refused = 0;
      for (std::size_t i = i_state; i < states.size(); ++i)
        if (states[i].second == outcome) {
          t_refused = (states[i].first - t0).toSec();
          break;
        }
      // No motion: the joints stay put for a second after the refusal.
      const ros::WallTime t_check = ros::WallTime::now();
      spinFor(1.0);
      const bool moved = last_motion > t0;
      worst_refuse_s = std::max(worst_refuse_s, t_refused);
      std::printf("[ figures  ] %s: %s after %.3f s (wall)%s\n", where, outcome.c_str(), t_refused,
                  moved ? "; THE ARM MOVED" : "");
      EXPECT_LT(t_refused, 1.0) << where;
      EXPECT_FALSE(moved) << where << " moved while refused";
      EXPECT_NE(s.kind, 1) << where << " is surely reachable";
      (void)t_check;
    } else if (outcome == "reached") {
      ++n_reachable;
      spinFor(0.2);
      const Eigen::Isometry3d w_M_g = tf2::transformToEigen(tf.lookupTransform("workspace", "gripper_frame", ros::Time(0)));
      Eigen::Isometry3d w_M_t;
      tf2::fromMsg(target->pose, w_M_t);
      const double mm = (w_M_g.translation() - w_M_t.translation()).norm() * 1000;
      const double dg = deg(Eigen::AngleAxisd(w_M_g.linear().transpose() * w_M_t.linear()).angle());
      // ~grasp_target an equivalent grasp of the object: offset back along its approach, tilt <= 30 deg
      const Eigen::Vector3d along = w_M_t.translation() + offset * w_M_t.linear().col(2);
      const double target_mm = (along - w_M_o.translation()).norm() * 1000;
      const double tilt = deg(std::acos(std::clamp(-w_M_t.linear().col(2).z(), -1.0, 1.0)));
      max_tilt = std::max(max_tilt, tilt);
      tilted += tilt > 1.0;
      worst_target_mm = std::max(worst_target_mm, target_mm);
      const bool ok = mm < 5.0 && dg < 2.0 && sim_s < 15.0;
      std::printf("[ figures  ] %s: reached after %.2f s (simulated); gripper vs ~grasp_target %.2f mm, %.3f deg; "
                  "the grasp tilted %.1f deg, its object point %.2f mm from the object's\n", where, sim_s, mm, dg,
                  tilt, target_mm);
      if (ok) {
        ++reached;
        worst_mm = std::max(worst_mm, mm), worst_deg = std::max(worst_deg, dg), worst_s = std::max(worst_s, sim_s);
        sum_s += sim_s;
      } else {
        ++failed;
        ADD_FAILURE() << where << ": " << mm << " mm, " << dg << " deg after " << sim_s << " s";
      }
      EXPECT_LT(target_mm, 1.0) << where;
      EXPECT_LT(tilt, 30.0 + 0.1) << where;
      EXPECT_NE(s.kind, 2) << where << " is surely beyond reach";
    } else {
      ++failed;
      ADD_FAILURE() << where << ": " << outcome;
    }
    feeding = false;
  }
  // Every link frame through tf at the end, too.
  for (const char* l : {"arm_link_1", "arm_link_2", "arm_link_3", "arm_link_4", "arm_link_5", "arm_link_6",
                        "arm_link_7", "gripper_frame"})
    lowest_frame = std::min(lowest_frame, tf.lookupTransform("workspace", l, ros::Time(0)).transform.translation.z);
  std::printf("[ figures  ] grasp reach over %zu object poses: %d reached within 5 mm and 2 deg in under 15 s "
              "(worst %.2f mm, %.3f deg, %.2f s; mean %.2f s simulated; %d with a tilted approach, up to %.1f deg; "
              "~grasp_target's object point within %.2f mm), %d refused as unreachable (worst %.3f s after the "
              "pose came), %d failed; lowest point of a moving link over the run %.1f mm above the table (%s); %d of %d "
              "commands would carry a joint past its limit within a cycle\n",
              poses.size(), reached, worst_mm, worst_deg, worst_s, reached ? sum_s / reached : 0.0, tilted, max_tilt,
              worst_target_mm, refused, worst_refuse_s, failed, lowest_geometry * 1000, lowest_link.c_str(),
              limit_commands, commands);
  EXPECT_EQ(failed, 0);
  EXPECT_GE(reached, 10);
  EXPECT_GE(refused, 5);
  EXPECT_GE(lowest_geometry, 0.0);
  EXPECT_GE(lowest_frame, 0.0);
  EXPECT_EQ(limit_commands, 0);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_servo_grasp_reach");
  return RUN_ALL_TESTS();
}
