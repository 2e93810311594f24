// test/ros/calibration_tf.test: the launch files publish the calibration file as tf's
// workspace -> base_link, and the simulation keeps its own truth of where the robot stands. With a
// calibration deliberately off (test/ros/calibration_offset.yaml) and the robot moved in the scenario
// (test/ros/calibration_moved.yaml, the chessboard at the workspace origin):
// - tf's workspace -> base_link is the file's, to 1e-6 m and 1e-4 degrees;
// - tf's workspace -> gt/base_link is the scenario's `robot:` (the simulation's ground truth);
// - the chessboard's 49 inner corners, at their known workspace points, projected through the truth
//   (workspace -> gt/base_link, then tf's base_link -> camera_optical_frame at the image's stamp) land
//   on the corners found in the image (OpenCV), and through tf's calibrated workspace ->
//   camera_optical_frame they do not: the camera renders from the truth, tf carries the file.
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <cmath>

#include <image_geometry/pinhole_camera_model.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>

namespace {

double angleDeg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle() * 180 / M_PI;
}

// RMS over the board's points of the distance from each projection to the nearest corner found.
double nearestRms(const image_geometry::PinholeCameraModel& cam, const Eigen::Isometry3d& w_M_c,
                  const std::vector<Eigen::Vector3d>& board_w, const std::vector<cv::Point2f>& found) {
  double se = 0;
  for (const auto& pw : board_w) {
    const Eigen::Vector3d pc = w_M_c.inverse() * pw;
    const cv::Point2d uv = cam.project3dToPixel(cv::Point3d(pc.x(), pc.y(), pc.z()));
    double best = 1e18;
    for (const auto& f : found) best = std::min(best, std::pow(uv.x - f.x, 2) + std::pow(uv.y - f.y, 2));
    se += best;
  }
  return std::sqrt(se / board_w.size());
}

}  // namespace

TEST(CalibrationTf, PublishesTheFileAndTheSimulationKeepsItsOwnTruth) {
  ros::NodeHandle nh, pnh("~");
  const std::string calib_file = pnh.param<std::string>("calibration_file", "");
  const std::string scenario_file = pnh.param<std::string>("scenario_file", "");
  ASSERT_FALSE(calib_file.empty());
  ASSERT_FALSE(scenario_file.empty());
  // What the file says, read here independently of the publisher.
  const YAML::Node c = YAML::LoadFile(calib_file);
  const auto t = c["translation"].as<std::vector<double>>();
  const auto q = c["rotation_xyzw"].as<std::vector<double>>();
  ASSERT_EQ(t.size(), 3u);
  ASSERT_EQ(q.size(), 4u);
  Eigen::Isometry3d file = Eigen::Isometry3d::Identity();
  file.translation() = Eigen::Vector3d(t[0], t[1], t[2]);
  file.linear() = Eigen::Quaterniond(q[3], q[0], q[1], q[2]).normalized().toRotationMatrix();
  // The scenario's truth (robot: x, y, z [m], yaw_deg; the file sets no roll or pitch).
  const YAML::Node r = YAML::LoadFile(scenario_file)["robot"];
  ASSERT_TRUE(r) << scenario_file << " has no robot:";
  ASSERT_FALSE(r["roll_deg"] || r["pitch_deg"]);
  const Eigen::Isometry3d truth = Eigen::Translation3d(r["x"].as<double>(), r["y"].as<double>(), r["z"].as<double>()) *
                                  Eigen::AngleAxisd(r["yaw_deg"].as<double>() * M_PI / 180, Eigen::Vector3d::UnitZ());

  tf2_ros::Buffer tf(ros::Duration(30));
  tf2_ros::TransformListener listener(tf);
  std::string err;
  ASSERT_TRUE(tf.canTransform("workspace", "base_link", ros::Time(0), ros::Duration(30), &err)) << err;
  ASSERT_TRUE(tf.canTransform("workspace", "gt/base_link", ros::Time(0), ros::Duration(30), &err)) << err;
  const Eigen::Isometry3d published = tf2::transformToEigen(tf.lookupTransform("workspace", "base_link", ros::Time(0)));
  const Eigen::Isometry3d gt = tf2::transformToEigen(tf.lookupTransform("workspace", "gt/base_link", ros::Time(0)));
  std::printf("[ figures  ] calibration tf: published workspace -> base_link %.2e m, %.2e deg from the file; "
              "gt/base_link %.2e m, %.2e deg from the scenario; file vs truth %.1f mm, %.2f deg\n",
              (published.translation() - file.translation()).norm(), angleDeg(published, file),
              (gt.translation() - truth.translation()).norm(), angleDeg(gt, truth),
              (file.translation() - truth.translation()).norm() * 1000, angleDeg(file, truth));
  EXPECT_LT((published.translation() - file.translation()).norm(), 1e-6);
  EXPECT_LT(angleDeg(published, file), 1e-4);
  EXPECT_LT((gt.translation() - truth.translation()).norm(), 1e-6);
  EXPECT_LT(angleDeg(gt, truth), 1e-4);
  ASSERT_GT((file.translation() - truth.translation()).norm(), 0.01) << "the test needs a calibration that is off";

  // One frame stamped after the listener started, and its camera_info.
  sensor_msgs::ImageConstPtr image;
  sensor_msgs::CameraInfoConstPtr info;
  auto s1 = nh.subscribe<sensor_msgs::Image>("camera/image_raw", 2, [&](const auto& m) { image = m; });
  auto s2 = nh.subscribe<sensor_msgs::CameraInfo>("camera/camera_info", 2, [&](const auto& m) { info = m; });
  const ros::Time ready = ros::Time::now();
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(30);
  while (ros::ok() && ros::WallTime::now() < deadline && !(image && info && image->header.stamp > ready)) {
    ros::spinOnce();
    ros::WallDuration(0.01).sleep();
  }
  ASSERT_TRUE(image && info && image->header.stamp > ready) << "no image after the tf listener started";
  const sensor_msgs::ImageConstPtr frame = image;
  ASSERT_EQ(frame->encoding, "bgr8");
  const cv::Mat bgr(frame->height, frame->width, CV_8UC3, const_cast<std::uint8_t*>(frame->data.data()), frame->step);
  cv::Mat grey;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  std::vector<cv::Point2f> found;
  ASSERT_TRUE(cv::findChessboardCornersSB(grey, {7, 7}, found, cv::CALIB_CB_ACCURACY)) << "no chessboard in view";
  image_geometry::PinholeCameraModel cam;
  cam.fromCameraInfo(info);
  // calibration_catalogue.yaml's board: 8 x 8 squares of 3 cm, centred on the origin, its top 6 mm up.
  std::vector<Eigen::Vector3d> board;
  for (int i = 0; i < 7; ++i)
    for (int j = 0; j < 7; ++j) board.emplace_back((j - 3) * 0.03, (i - 3) * 0.03, 0.006);
  ASSERT_TRUE(tf.canTransform("base_link", frame->header.frame_id, frame->header.stamp, ros::Duration(5), &err)) << err;
  const Eigen::Isometry3d b_M_c =
      tf2::transformToEigen(tf.lookupTransform("base_link", frame->header.frame_id, frame->header.stamp));
  const Eigen::Isometry3d w_M_c_tf =
      tf2::transformToEigen(tf.lookupTransform("workspace", frame->header.frame_id, frame->header.stamp));
  const double rms_truth = nearestRms(cam, gt * b_M_c, board, found);
  const double rms_tf = nearestRms(cam, w_M_c_tf, board, found);
  std::printf("[ figures  ] calibration tf: board corners through the simulation's truth %.3f px RMS from those "
              "found, through tf's (the calibration file's) %.2f px\n", rms_truth, rms_tf);
  EXPECT_LT(rms_truth, 0.5);
  EXPECT_GT(rms_tf, 3.0);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_calibration_tf");
  return RUN_ALL_TESTS();
}
