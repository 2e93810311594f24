// The recogniser's ~markers where the object is (test/ros/markers.test): the box of scenario gaze is
// learned at the pixel where its ground-truth frame gt/box (on the table under the box's middle)
// appears. While it is recognised, the arrow and the label stand within 1 cm of gt/box on the table,
// at exactly ~object_pose's position and yaw and the neurodyn_box tf frame's; the outline goes round
// gt/box; all in green, in the workspace frame, and /diagnostics says so. Once the box is forgotten
// the markers are deleted.
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <cmath>
#include <map>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/PoseStamped.h>
#include <image_geometry/pinhole_camera_model.h>
#include <sensor_msgs/CameraInfo.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <visualization_msgs/MarkerArray.h>

#include "neurodyn/Forget.h"
#include "neurodyn/Learn.h"
#include "ros_test_util.h"
#include "neurodyn/Recognition.h"

using neurodyn_test::spinFor;
using neurodyn_test::waitFor;

namespace {

const visualization_msgs::Marker* byId(const visualization_msgs::MarkerArray& a, int id) {
  for (const auto& m : a.markers)
    if (m.ns == "neurodyn" && m.id == id) return &m;
  return nullptr;
}

double yawOf(const geometry_msgs::Quaternion& q) {
  return std::atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z));
}

// Whether (x, y) lies inside the closed polygon of points (even-odd rule).
bool inside(const std::vector<geometry_msgs::Point>& poly, double x, double y) {
  bool in = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++)
    if ((poly[i].y > y) != (poly[j].y > y) &&
        x < (poly[j].x - poly[i].x) * (y - poly[i].y) / (poly[j].y - poly[i].y) + poly[i].x)
      in = !in;
  return in;
}

}  // namespace

TEST(MarkersNode, MarkersStandWhereTheObjectIs) {
  ros::NodeHandle nh;
  tf2_ros::Buffer tf(ros::Duration(60));
  tf2_ros::TransformListener listener(tf);
  sensor_msgs::CameraInfoConstPtr info;
  std::vector<visualization_msgs::MarkerArray> arrays;
  std::map<ros::Time, geometry_msgs::PoseStamped> poses;  // by the image's stamp
  std::vector<neurodyn::Recognition> recs;
  std::map<std::string, std::string> diag;
  std::string diag_summary;
  auto s1 = nh.subscribe<sensor_msgs::CameraInfo>("/camera/camera_info", 5, [&](const auto& m) { info = m; });
  auto s2 = nh.subscribe<visualization_msgs::MarkerArray>("/recognizer/markers", 100,
                                                           [&](const auto& m) { arrays.push_back(*m); });
  auto s3 = nh.subscribe<geometry_msgs::PoseStamped>("/recognizer/object_pose", 100, [&](const auto& m) {
    poses[m->header.stamp] = *m;
  });
  auto s4 = nh.subscribe<neurodyn::Recognition>("/recognizer/recognition", 100,
                                                 [&](const auto& m) { recs.push_back(*m); });
  auto s5 = nh.subscribe<diagnostic_msgs::DiagnosticArray>("/diagnostics", 5, [&](const auto& m) {
    for (const auto& st : m->status)
      if (st.name.find("recognizer") != std::string::npos) {
        diag_summary = st.message;
        for (const auto& kv : st.values) diag[kv.key] = kv.value;
      }
  });
  ASSERT_TRUE(waitFor([&] { return bool(info); }, 60)) << "no camera";
  ASSERT_TRUE(ros::service::waitForService("/recognizer/learn", ros::Duration(30)));
  ASSERT_TRUE(waitFor([&] { return s2.getNumPublishers() > 0; }, 20));
  image_geometry::PinholeCameraModel cam;
  cam.fromCameraInfo(info);
  const std::string optical = info->header.frame_id;
  ASSERT_TRUE(tf.canTransform("workspace", "gt/box", ros::Time(0), ros::Duration(20)));
  ASSERT_TRUE(tf.canTransform("workspace", "gt/base_link", ros::Time(0), ros::Duration(20)));
  ASSERT_TRUE(tf.canTransform("base_link", optical, ros::Time(0), ros::Duration(20)));
  // The camera's true pose (the simulation's gt/base_link, then the robot's kinematics) and gt/box.
  const Eigen::Isometry3d w_M_c =
      tf2::transformToEigen(tf.lookupTransform("workspace", "gt/base_link", ros::Time(0))) *
      tf2::transformToEigen(tf.lookupTransform("base_link", optical, ros::Time(0)));
  const Eigen::Vector3d gt = tf2::transformToEigen(tf.lookupTransform("workspace", "gt/box", ros::Time(0))).translation();
  const Eigen::Vector3d pc = w_M_c.inverse() * gt;
  const cv::Point2d at = cam.project3dToPixel(cv::Point3d(pc.x(), pc.y(), pc.z()));

  neurodyn::Learn learn = neurodyn_test::learnAtPixel("box", at.x, at.y);
  ASSERT_TRUE(neurodyn_test::learnOnceAnImageIsThere(learn));
  ASSERT_TRUE(learn.response.success) << learn.response.message;

  // 30 marker arrays with the arrow added in green (RECOGNIZED), after the first.
  auto recognised = [&](const visualization_msgs::MarkerArray& a) {
    const auto* arrow = byId(a, 0);
    return arrow && arrow->action == visualization_msgs::Marker::ADD && arrow->color.g > 0.7 && arrow->color.r < 0.5;
  };
  std::size_t from = 0;
  ASSERT_TRUE(waitFor([&] {
    for (; from < arrays.size(); ++from)
      if (recognised(arrays[from])) return true;
    return false;
  }, 60)) << "no RECOGNIZED markers; " << recs.size() << " recognition messages";
  ASSERT_TRUE(waitFor([&] {
    int n = 0;
    for (std::size_t i = from; i < arrays.size(); ++i) n += recognised(arrays[i]);
    return n >= 30 && !diag.empty();
  }, 60));

  double worst = 0, sum = 0, worst_pose = 0, worst_yaw = 0;
  int n = 0, matched = 0, outlines = 0, around = 0;
  for (std::size_t i = from; i < arrays.size(); ++i) {
    if (!recognised(arrays[i])) continue;
    const auto& arrow = *byId(arrays[i], 0);
    const auto* text = byId(arrays[i], 1);
    const auto* outline = byId(arrays[i], 2);
    ASSERT_TRUE(text && outline);
    EXPECT_EQ(arrow.header.frame_id, "workspace");
    EXPECT_EQ(arrow.type, visualization_msgs::Marker::ARROW);
    // On the table, within 1 cm of the ground truth; the label over it, reading "box".
    const double e = std::hypot(arrow.pose.position.x - gt.x(), arrow.pose.position.y - gt.y()) * 1000;
    worst = std::max(worst, e), sum += e, ++n;
    EXPECT_LT(e, 10.0) << "arrow " << i;
    EXPECT_NEAR(arrow.pose.position.z, gt.z(), 0.01);
    EXPECT_NEAR(text->pose.position.x, arrow.pose.position.x, 1e-9);
    EXPECT_NEAR(text->pose.position.y, arrow.pose.position.y, 1e-9);
    EXPECT_GT(text->pose.position.z, arrow.pose.position.z + 0.05);
    EXPECT_EQ(text->text.rfind("box ", 0), 0u) << text->text;
    // At ~object_pose's position and yaw for the same image.
    const auto pose = poses.find(arrow.header.stamp);
    if (pose != poses.end()) {
      ++matched;
      worst_pose = std::max(worst_pose, std::hypot(arrow.pose.position.x - pose->second.pose.position.x,
                                                   arrow.pose.position.y - pose->second.pose.position.y));
      worst_yaw = std::max(worst_yaw, std::abs(std::remainder(yawOf(arrow.pose.orientation) -
                                                              yawOf(pose->second.pose.orientation), 2 * M_PI)));
    }
    // The outline (the back-projection's, on the table) goes round gt/box.
    if (outline->action == visualization_msgs::Marker::ADD) {
      ++outlines;
      EXPECT_EQ(outline->header.frame_id, "workspace");
      EXPECT_GE(outline->points.size(), 4u);
      around += inside(outline->points, gt.x(), gt.y());
      for (const auto& p : outline->points) EXPECT_NEAR(p.z, gt.z(), 0.01);
    }
  }
  std::printf("[ figures  ] markers: %d RECOGNIZED arrays, arrow on the table mean %.2f mm, worst %.2f mm from "
              "gt/box; %d matched to ~object_pose (worst %.2g m, %.2g rad apart); %d outlines, %d round gt/box\n",
              n, sum / std::max(1, n), worst, matched, worst_pose, worst_yaw, outlines, around);
  EXPECT_GT(matched, n / 2);
  EXPECT_LT(worst_pose, 1e-9);
  EXPECT_LT(worst_yaw, 1e-6);
  EXPECT_GT(outlines, n / 2);
  EXPECT_EQ(around, outlines);
  // The tf frame of the object, at the same place.
  const auto& last = *byId(arrays.back(), 0);
  ASSERT_TRUE(tf.canTransform("workspace", "neurodyn_box", last.header.stamp, ros::Duration(5)));
  const auto t = tf.lookupTransform("workspace", "neurodyn_box", last.header.stamp);
  EXPECT_NEAR(t.transform.translation.x, last.pose.position.x, 1e-9);
  EXPECT_NEAR(t.transform.translation.y, last.pose.position.y, 1e-9);
  // The diagnostics say where the markers are.
  EXPECT_EQ(diag["markers"].rfind("on the table", 0), 0u) << diag["markers"];
  std::printf("[ figures  ] markers: diagnostics '%s', markers: '%s'\n", diag_summary.c_str(), diag["markers"].c_str());

  // Forgotten: the markers are deleted.
  neurodyn::Forget forget;
  forget.request.label = "box";
  ASSERT_TRUE(ros::service::call("/recognizer/forget", forget));
  ASSERT_TRUE(forget.response.success) << forget.response.message;
  const std::size_t before = arrays.size();
  EXPECT_TRUE(waitFor([&] {
    for (std::size_t i = before; i < arrays.size(); ++i) {
      const auto* a = byId(arrays[i], 0);
      const auto* b = byId(arrays[i], 1);
      const auto* c = byId(arrays[i], 2);
      if (a && b && c && a->action == visualization_msgs::Marker::DELETE &&
          b->action == visualization_msgs::Marker::DELETE && c->action == visualization_msgs::Marker::DELETE)
        return true;
    }
    return false;
  }, 10)) << "no DELETE after forgetting the box";
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_markers_node");
  return RUN_ALL_TESTS();
}
