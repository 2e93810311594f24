// The SyntheticCamera nodelet's outputs agree with each other: every ground-truth frame gt/<name>,
// looked up in tf at the image's stamp and projected with the published camera_info, lands on that
// object's pixels in camera/object_ids; image and camera_info share stamp, frame and size.
// ScenarioClockHoldsAtHoldAt: scenario/hold_at stops scenario/time at the last frame not after it while
// frames go on coming, and NaN lets it run again (the demo's cues, scripts/demo.py).
#include <algorithm>
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <image_geometry/pinhole_camera_model.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <std_msgs/Float64.h>

#include <cmath>
#include <cstring>
#include <limits>

namespace {
// The pairs scenario's objects in their order (object_ids i + 1 is the i-th).
const char* kNames[] = {"cola_can", "book_red", "soccer_ball", "blue_mug"};
}

TEST(SimCamera, GroundTruthFramesProjectOntoTheirMasks) {
  ros::NodeHandle nh;
  tf2_ros::Buffer tf(ros::Duration(30));
  tf2_ros::TransformListener listener(tf);
  sensor_msgs::ImageConstPtr image, ids;
  sensor_msgs::CameraInfoConstPtr info;
  auto s1 = nh.subscribe<sensor_msgs::Image>("camera/image_raw", 5, [&](const auto& m) { image = m; });
  auto s2 = nh.subscribe<sensor_msgs::Image>("camera/object_ids", 5, [&](const auto& m) { ids = m; });
  auto s3 = nh.subscribe<sensor_msgs::CameraInfo>("camera/camera_info", 5, [&](const auto& m) { info = m; });
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(40);
  while ((!image || !ids || !info) && ros::WallTime::now() < deadline) {
    ros::spinOnce();
    ros::WallDuration(0.02).sleep();
  }
  ASSERT_TRUE(image && ids && info) << "no image, object_ids or camera_info within 40 s";
  EXPECT_EQ(image->encoding, "bgr8");
  EXPECT_EQ(image->header.frame_id, "camera_optical_frame");
  EXPECT_EQ(info->header.frame_id, image->header.frame_id);
  EXPECT_EQ(info->width, image->width);
  EXPECT_EQ(info->height, image->height);
  ASSERT_EQ(ids->encoding, "mono16");
  // tf's buffer holds data only from when its listener started: take a frame stamped after now, so
  // that the frame's stamp is never older than the buffer's first transform (it was, once, under ASan).
  // The listener's first data can come later than now (its connection takes a while): wait for it and
  // take frames stamped after the newest transform it holds as well.
  const std::string first_gt = std::string("gt/") + kNames[0];
  std::string wait_err;
  ASSERT_TRUE(tf.canTransform("camera_optical_frame", first_gt, ros::Time(0), ros::Duration(20), &wait_err)) << wait_err;
  const ros::Time tf_ready =
      std::max(ros::Time::now(), tf.lookupTransform("camera_optical_frame", first_gt, ros::Time(0)).header.stamp);
  while (ids->header.stamp <= tf_ready && ros::WallTime::now() < deadline) {
    ros::spinOnce();
    ros::WallDuration(0.02).sleep();
  }
  ASSERT_GT(ids->header.stamp, tf_ready) << "no object_ids frame after the tf listener started";
  const sensor_msgs::ImageConstPtr frame = ids;  // hold one frame
  image_geometry::PinholeCameraModel model;
  model.fromCameraInfo(info);
  for (int i = 0; i < 4; ++i) {
    const std::string gt = std::string("gt/") + kNames[i];
    std::string err;
    ASSERT_TRUE(tf.canTransform("camera_optical_frame", gt, frame->header.stamp, ros::Duration(10), &err))
        << gt << ": " << err;
    const auto t = tf.lookupTransform("camera_optical_frame", gt, frame->header.stamp);
    // The frame's origin is on the table under the object; 1 cm up is inside it.
    const tf2::Quaternion q(t.transform.rotation.x, t.transform.rotation.y, t.transform.rotation.z,
                            t.transform.rotation.w);
    const tf2::Vector3 up = tf2::quatRotate(q, tf2::Vector3(0, 0, 0.01));
    const cv::Point3d p(t.transform.translation.x + up.x(), t.transform.translation.y + up.y(),
                        t.transform.translation.z + up.z());
    const cv::Point2d uv = model.project3dToPixel(p);
    const int u = int(std::lround(uv.x)), v = int(std::lround(uv.y));
    ASSERT_TRUE(u >= 0 && v >= 0 && u < int(frame->width) && v < int(frame->height)) << gt << " at " << uv;
    std::uint16_t id = 0;
    std::memcpy(&id, &frame->data[v * frame->step + 2 * u], 2);
    EXPECT_EQ(int(id), i + 1) << gt << " projects to " << uv << ", which shows object id " << id;
  }
}

TEST(SimCamera, ScenarioClockHoldsAtHoldAt) {
  ros::NodeHandle nh;
  double scen = -1;
  int frames = 0;
  auto s1 = nh.subscribe<std_msgs::Float64>("scenario/time", 50, [&](const auto& m) { scen = m->data; });
  auto s2 = nh.subscribe<sensor_msgs::CameraInfo>("camera/camera_info", 50, [&](const auto&) { ++frames; });
  ros::Publisher hold = nh.advertise<std_msgs::Float64>("scenario/hold_at", 1, true);
  auto spinFor = [&](auto pred, double wall_s) {
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(wall_s);
    while (ros::ok() && ros::WallTime::now() < end && !pred()) {
      ros::spinOnce();
      ros::WallDuration(0.002).sleep();
    }
    return pred();
  };
  ASSERT_TRUE(spinFor([&] { return scen > 0 && frames > 3; }, 60)) << "no scenario/time";
  const double rate = 15.0;  // sim_camera.test
  // A hold 1 s ahead, between two frames: the clock stops at the last frame before it.
  const double at = std::floor(scen * rate) / rate + 1.0 + 0.5 / rate;
  std_msgs::Float64 m;
  m.data = at;
  hold.publish(m);
  ASSERT_TRUE(spinFor([&] { return scen >= at - 1.0 / rate; }, 30)) << "the clock never reached the hold";
  const int f0 = frames;
  ASSERT_TRUE(spinFor([&] { return frames >= f0 + int(rate); }, 30)) << "frames stopped while held";
  EXPECT_NEAR(scen, at - 0.5 / rate, 1e-6) << "held at the wrong time";
  EXPECT_LE(scen, at);
  m.data = std::numeric_limits<double>::quiet_NaN();  // NaN: no hold
  hold.publish(m);
  EXPECT_TRUE(spinFor([&] { return scen > at + 0.5; }, 30)) << "the clock did not run again";
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_sim_camera");
  return RUN_ALL_TESTS();
}
