// rosrun neurodyn calibrate _output:=config/calibration.yaml
//
// Where the robot stands in the workspace, from a chessboard lying on the table with its
// centre at the workspace's origin and its axes along the workspace's (scenario calibration in the
// simulation). The head is driven to each of ~poses ([pan, tilt] pairs, rad) through
// head/joint_velocity; at each, the board's inner corners (OpenCV findChessboardCornersSB) and
// solvePnP give the camera in the board (the workspace), and tf2 gives the camera in ~robot_frame
// (base_link) through the head's kinematics at the image's stamp; each view yields workspace_M_robot,
// and their mean is written to ~output as YAML. Only the head's kinematics (tf's base_link ->
// camera_optical_frame, from joint_states through robot_state_publisher) and the board are used, never
// tf's workspace -> base_link: that is the calibration being estimated (launch/calibration.launch
// publishes the previous one), and test/ros/calibration.test publishes one deliberately off. Of the square board's 8 corner orders, the mirrored
// ones put the camera under the table and are refused; of the 4 turns the one nearest ~prior_yaw
// (rad, the robot's rough yaw in the workspace) wins. Exit status 0 on success.
//
// Parameters (private): output, poses ([-0.12, 1.25, 0.12, 1.25, 0.0, 1.4, -0.12, 1.45, 0.12, 1.45]),
// squares (8), square (0.03 m), board_z (0.006 m: its top above the table), robot_frame (base_link),
// workspace_frame (workspace), prior_yaw (0), settle (0.5 s).
#include <cmath>
#include <fstream>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Float64MultiArray.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <Eigen/Geometry>

namespace {

Eigen::Isometry3d fromRvecTvec(const cv::Mat& rvec, const cv::Mat& tvec) {
  cv::Mat R;
  cv::Rodrigues(rvec, R);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) t.linear()(r, c) = R.at<double>(r, c);
    t.translation()(r) = tvec.at<double>(r);
  }
  return t;
}

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "calibrate");
  ros::NodeHandle nh, pnh("~");
  const std::string output = pnh.param<std::string>("output", "calibration.yaml");
  const std::vector<double> poses =
      pnh.param("poses", std::vector<double>{-0.12, 1.25, 0.12, 1.25, 0.0, 1.4, -0.12, 1.45, 0.12, 1.45});
  const int squares = pnh.param("squares", 8);
  const double square = pnh.param("square", 0.03), board_z = pnh.param("board_z", 0.006);
  const std::string robot_frame = pnh.param<std::string>("robot_frame", "base_link");
  const std::string workspace_frame = pnh.param<std::string>("workspace_frame", "workspace");
  const double prior_yaw = pnh.param("prior_yaw", 0.0), settle = pnh.param("settle", 0.5);

  tf2_ros::Buffer tf(ros::Duration(30));
  tf2_ros::TransformListener listener(tf);
  sensor_msgs::ImageConstPtr image;
  sensor_msgs::CameraInfoConstPtr info;
  std::vector<double> q;
  auto s1 = nh.subscribe<sensor_msgs::Image>("camera/image_raw", 1, [&](const auto& m) { image = m; });
  auto s2 = nh.subscribe<sensor_msgs::CameraInfo>("camera/camera_info", 1, [&](const auto& m) { info = m; });
  auto s3 = nh.subscribe<sensor_msgs::JointState>("joint_states", 1, [&](const auto& m) {
    q.clear();
    for (const char* n : {"head_pan_joint", "head_tilt_joint"})
      for (std::size_t i = 0; i < m->name.size(); ++i)
        if (m->name[i] == n) q.push_back(m->position[i]);
  });
  auto head = nh.advertise<std_msgs::Float64MultiArray>("head/joint_velocity", 1);
  auto send = [&](double a, double b) {
    std_msgs::Float64MultiArray c;
    c.data = {a, b};
    head.publish(c);
  };

  const int n = squares - 1;
  std::vector<Eigen::Isometry3d> estimates;
  double rms_sum = 0;
  for (std::size_t p = 0; p + 1 < poses.size() && ros::ok(); p += 2) {
    // Drive the head to the pose (proportional on the joint error), then hold still.
    const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(20);
    while (ros::ok() && ros::WallTime::now() < deadline) {
      ros::spinOnce();
      if (q.size() == 2) {
        const double e0 = poses[p] - q[0], e1 = poses[p + 1] - q[1];
        if (std::abs(e0) < 2e-4 && std::abs(e1) < 2e-4) break;
        send(std::clamp(3.0 * e0, -0.8, 0.8), std::clamp(3.0 * e1, -0.8, 0.8));
      }
      ros::WallDuration(0.01).sleep();
    }
    send(0, 0);
    ros::WallDuration(settle).sleep();
    image.reset();
    const ros::WallTime d2 = ros::WallTime::now() + ros::WallDuration(10);
    while (ros::ok() && (!image || !info) && ros::WallTime::now() < d2) {
      ros::spinOnce();
      ros::WallDuration(0.01).sleep();
    }
    if (!image || !info || image->encoding != "bgr8") {
      ROS_ERROR("calibrate: no bgr8 image at pose %zu", p / 2);
      continue;
    }
    const cv::Mat bgr(image->height, image->width, CV_8UC3, const_cast<std::uint8_t*>(image->data.data()), image->step);
    cv::Mat grey;
    cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
    std::vector<cv::Point2f> corners;
    if (!cv::findChessboardCornersSB(grey, {n, n}, corners, cv::CALIB_CB_ACCURACY)) {
      ROS_WARN("calibrate: no chessboard at pose %zu", p / 2);
      continue;
    }
    cv::Mat K(3, 3, CV_64F), D(1, int(info->D.size()), CV_64F);
    for (int i = 0; i < 9; ++i) K.at<double>(i / 3, i % 3) = info->K[i];
    for (std::size_t i = 0; i < info->D.size(); ++i) D.at<double>(int(i)) = info->D[i];
    // The corners' order is one of the board's 8 symmetries: each is tried, the mirror images fail
    // (large reprojection error), and of the four turns the one whose robot yaw is nearest prior_yaw wins.
    geometry_msgs::TransformStamped t_rc;
    try {
      t_rc = tf.lookupTransform(robot_frame, image->header.frame_id, image->header.stamp, ros::Duration(2));
    } catch (const std::exception& e) {
      ROS_ERROR("calibrate: %s", e.what());
      continue;
    }
    const Eigen::Isometry3d r_M_c = tf2::transformToEigen(t_rc);
    double best_cost = 1e9, best_rms = 0;
    Eigen::Isometry3d best;
    for (int flip = 0; flip < 2; ++flip)
      for (int rot = 0; rot < 4; ++rot) {
        std::vector<cv::Point3f> obj;
        for (int i = 0; i < n; ++i)
          for (int j = 0; j < n; ++j) {
            int a = flip ? j : i, b = flip ? i : j;
            for (int k = 0; k < rot; ++k) std::tie(a, b) = std::make_tuple(b, n - 1 - a);
            obj.emplace_back(float((b - (n - 1) / 2.0) * square), float((a - (n - 1) / 2.0) * square), float(board_z));
          }
        cv::Mat rvec, tvec;
        if (!cv::solvePnP(obj, corners, K, D, rvec, tvec, false, cv::SOLVEPNP_ITERATIVE)) continue;
        std::vector<cv::Point2f> re;
        cv::projectPoints(obj, rvec, tvec, K, D, re);
        double se = 0;
        for (std::size_t i = 0; i < re.size(); ++i) se += std::pow(cv::norm(re[i] - corners[i]), 2);
        const double rms = std::sqrt(se / re.size());
        if (rms > 1.0) continue;
        const Eigen::Isometry3d w_M_c = fromRvecTvec(rvec, tvec).inverse();  // board frame = workspace
        // A mirrored order fits too, as the board seen from below the table: the camera must be above.
        if (w_M_c.translation().z() <= board_z || w_M_c.linear().col(2).z() >= 0) continue;
        const Eigen::Isometry3d w_M_r = w_M_c * r_M_c.inverse();
        const double yaw = std::atan2(w_M_r.linear()(1, 0), w_M_r.linear()(0, 0));
        const double cost = std::abs(std::remainder(yaw - prior_yaw, 2 * M_PI));
        if (cost < best_cost) best_cost = cost, best = w_M_r, best_rms = rms;
      }
    if (best_cost > M_PI / 4) {
      ROS_WARN("calibrate: no consistent pose at view %zu", p / 2);
      continue;
    }
    estimates.push_back(best);
    rms_sum += best_rms;
    ROS_INFO("calibrate: view %zu: robot at %.4f %.4f %.4f m, reprojection %.3f px", p / 2, best.translation().x(),
             best.translation().y(), best.translation().z(), best_rms);
  }
  send(0, 0);
  if (estimates.size() < 2) {
    ROS_ERROR("calibrate: %zu usable views, need 2", estimates.size());
    return 1;
  }
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  Eigen::Vector4d qsum = Eigen::Vector4d::Zero();
  const Eigen::Quaterniond q0(estimates[0].linear());
  for (const auto& e : estimates) {
    t += e.translation();
    Eigen::Quaterniond qe(e.linear());
    if (qe.dot(q0) < 0) qe.coeffs() *= -1;
    qsum += qe.coeffs();
  }
  t /= double(estimates.size());
  Eigen::Quaterniond qm;
  qm.coeffs() = qsum.normalized();
  std::ofstream f(output);
  f.precision(9);
  f << "# Written by `rosrun neurodyn calibrate`: the robot in the workspace, from a chessboard\n"
    << "# at the workspace's origin seen from " << estimates.size() << " head poses.\n"
    << "parent_frame: " << workspace_frame << "\nchild_frame: " << robot_frame << "\n"
    << "translation: [" << t.x() << ", " << t.y() << ", " << t.z() << "]   # [m]\n"
    << "rotation_xyzw: [" << qm.x() << ", " << qm.y() << ", " << qm.z() << ", " << qm.w() << "]\n"
    << "views: " << estimates.size() << "\nreprojection_rms_px: " << rms_sum / estimates.size() << "\n";
  if (!f) {
    ROS_ERROR("calibrate: cannot write %s", output.c_str());
    return 1;
  }
  ROS_INFO("calibrate: %s written, robot at %.4f %.4f %.4f m", output.c_str(), t.x(), t.y(), t.z());
  return 0;
}
