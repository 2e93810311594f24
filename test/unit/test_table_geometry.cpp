// The ROS edge's geometry without a master: pixels to the table plane and back.
#include <gtest/gtest.h>

#include <sensor_msgs/CameraInfo.h>

#include "neurodyn/ros/table_geometry.h"
#include "camera_test_util.h"

using namespace neurodyn::ros_edge;

namespace {

using neurodyn_test::lookingDown;

image_geometry::PinholeCameraModel camera(double k1 = 0.0) { return neurodyn_test::pinholeCamera(k1); }

}  // namespace

TEST(TableGeometry, StraightDownCentreAndScale) {
  const auto cam = camera();
  const TablePose c = imageToTable(cam, lookingDown(), {320, 240}, 0.0, 0.0);
  ASSERT_TRUE(c.valid) << c.error;
  EXPECT_NEAR(c.position.x(), 0.3, 1e-9);
  EXPECT_NEAR(c.position.y(), 0.1, 1e-9);
  EXPECT_NEAR(c.position.z(), 0.0, 1e-9);
  EXPECT_NEAR(c.yaw, 0.0, 1e-9);
  // 100 px right at 1 m with f = 500 px: 0.2 m along x; 50 px up: 0.1 m along y.
  const TablePose r = imageToTable(cam, lookingDown(), {420, 190}, 0.0, 0.0);
  ASSERT_TRUE(r.valid);
  EXPECT_NEAR(r.position.x(), 0.5, 1e-9);
  EXPECT_NEAR(r.position.y(), 0.2, 1e-9);
  // Counter-clockwise as displayed is counter-clockwise seen from above the table.
  EXPECT_NEAR(imageToTable(cam, lookingDown(), {320, 240}, M_PI / 2, 0.0).yaw, M_PI / 2, 1e-9);
  EXPECT_NEAR(imageToTable(cam, lookingDown(), {320, 240}, -M_PI / 4, 0.0).yaw, -M_PI / 4, 1e-9);
}

TEST(TableGeometry, TiltedDistortedCameraRoundTrips) {
  const auto cam = camera(-0.2);
  Eigen::Isometry3d t = lookingDown(0.8);
  t.linear() = t.linear() * Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitX()).toRotationMatrix();  // tilt
  for (const Eigen::Vector3d p : {Eigen::Vector3d(0.3, 0.5, 0.0), Eigen::Vector3d(0.1, 0.6, 0.0),
                                  Eigen::Vector3d(0.45, 0.35, 0.0)}) {
    const auto px = cameraPointToImage(cam, t.inverse() * p);
    ASSERT_TRUE(px.has_value()) << p.transpose();
    const TablePose back = imageToTable(cam, t, *px, 0.3, 0.0);
    ASSERT_TRUE(back.valid) << back.error;
    EXPECT_LT((back.position - p).norm(), 1e-6) << p.transpose() << " came back as " << back.position.transpose();
  }
}

TEST(TableGeometry, RaysThatMissTheTableAndBadNumbersAreRefused) {
  const auto cam = camera();
  Eigen::Isometry3d up = lookingDown();
  up.linear() = Eigen::Matrix3d::Identity();  // optical axis along +z: away from the table below
  EXPECT_FALSE(imageToTable(cam, up, {320, 240}, 0.0, 0.0).valid);
  EXPECT_FALSE(imageToTable(cam, lookingDown(), {NAN, 240}, 0.0, 0.0).valid);
  EXPECT_FALSE(imageToTable(cam, lookingDown(), {320, 240}, INFINITY, 0.0).valid);
  EXPECT_FALSE(imageToTable(image_geometry::PinholeCameraModel(), lookingDown(), {320, 240}, 0.0, 0.0).valid);
  EXPECT_FALSE(intersectTable({0, 0, 1}, {1, 0, 0}, 0.0).has_value());  // parallel
  EXPECT_FALSE(cameraPointToImage(cam, {0, 0, -1}).has_value());        // behind
  EXPECT_FALSE(cameraPointToImage(cam, {10, 0, 1}).has_value());        // outside the image
}
