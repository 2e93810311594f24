// The recogniser's rviz markers without a master: where they are, what they show, when they go.
#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/imgproc.hpp>
#include <sensor_msgs/CameraInfo.h>

#include "neurodyn/ros/markers.h"
#include "neurodyn/ros/table_geometry.h"
#include "camera_test_util.h"

using namespace neurodyn;
using namespace neurodyn::ros_edge;

namespace {

using neurodyn_test::lookingDown;

image_geometry::PinholeCameraModel camera() { return neurodyn_test::pinholeCamera(0.0, "camera_optical"); }

const visualization_msgs::Marker* byId(const visualization_msgs::MarkerArray& a, int id) {
  for (const auto& m : a.markers)
    if (m.ns == kMarkerNamespace && m.id == id) return &m;
  return nullptr;
}

double yawOf(const geometry_msgs::Quaternion& q) {
  return std::atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z));
}

// A recognised estimate at pixel (420, 190), turned 30 degrees, and its metric pose as the node makes
// it (table_geometry's imageToTable).
struct Scene {
  image_geometry::PinholeCameraModel cam = camera();
  Eigen::Isometry3d w_M_c = lookingDown();
  Estimate e;
  Eigen::Isometry3d w_M_o = Eigen::Isometry3d::Identity();
  Scene() {
    e.label = "cup";
    e.confidence = 0.9;
    e.decided = true;
    e.view = 0;
    e.position = {420, 190};
    e.angle_deg = 30;
    const TablePose p = imageToTable(cam, w_M_c, e.position, e.angle_deg * M_PI / 180, 0.0);
    w_M_o.translation() = p.position;
    w_M_o.linear() = Eigen::AngleAxisd(p.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  }
  PlacementInput metric(const View* view) const {
    PlacementInput in;
    in.image_header.frame_id = "camera_optical";
    in.image_header.stamp = ros::Time(12, 5);
    in.view = view;
    in.cell_px = 8;
    in.camera = &cam;
    in.workspace_T_object = &w_M_o;
    in.workspace_T_camera = &w_M_c;
    in.workspace_frame = "workspace";
    return in;
  }
};

}  // namespace

TEST(Markers, RecognisedObjectOnTheTableAtItsPose) {
  Scene s;
  const ObjectPlacement where = placeObject(s.e, s.metric(nullptr));
  ASSERT_TRUE(where.metric);
  const auto a = objectMarkers(RecognitionState::kRecognized, "cup", 0.9, where, 0.12);
  const auto* arrow = byId(a, kMarkerArrow);
  const auto* text = byId(a, kMarkerLabel);
  const auto* outline = byId(a, kMarkerOutline);
  ASSERT_TRUE(arrow && text && outline);
  EXPECT_EQ(arrow->header.frame_id, "workspace");
  EXPECT_EQ(arrow->header.stamp, ros::Time(12, 5));
  EXPECT_EQ(arrow->action, visualization_msgs::Marker::ADD);
  EXPECT_EQ(arrow->type, visualization_msgs::Marker::ARROW);
  // 100 px right, 50 px up at 1 m, f = 500 px: 0.2 m along x, 0.1 m along y; on the table (lifted by
  // the shaft's radius), along the yaw (counter-clockwise as displayed is counter-clockwise from above).
  EXPECT_NEAR(arrow->pose.position.x, 0.5, 1e-9);
  EXPECT_NEAR(arrow->pose.position.y, 0.2, 1e-9);
  EXPECT_GT(arrow->pose.position.z, 0.0);
  EXPECT_LT(arrow->pose.position.z, 0.01);
  EXPECT_NEAR(yawOf(arrow->pose.orientation), 30 * M_PI / 180, 1e-6);
  // The label above it.
  EXPECT_EQ(text->type, visualization_msgs::Marker::TEXT_VIEW_FACING);
  EXPECT_NEAR(text->pose.position.x, 0.5, 1e-9);
  EXPECT_NEAR(text->pose.position.y, 0.2, 1e-9);
  EXPECT_NEAR(text->pose.position.z - arrow->pose.position.z, 0.12, 1e-9);
  EXPECT_EQ(text->text, "cup 90%");
  // Green, no outline known (no extent, no mask): that one is deleted.
  EXPECT_GT(arrow->color.g, 0.7);
  EXPECT_LT(arrow->color.r, 0.3);
  EXPECT_EQ(outline->action, visualization_msgs::Marker::DELETE);
}

TEST(Markers, ExtentOutlineTurnsAndScalesWithTheEstimateAndLiesOnTheTable) {
  Scene s;
  View view;
  view.label = "cup";
  view.extent = cv::Mat1f::zeros(15, 15);
  view.extent(cv::Rect(5, 6, 5, 3)) = 1.0f;  // 5 x 3 cells about the centre cell (7, 7)
  view.height_m = 0.08;
  // In the image: unturned, a 40 x 24 px rectangle about the centre.
  const auto flat = extentOutline(view.extent, {100, 100}, 0.0, 1.0, 8.0);
  ASSERT_GE(flat.size(), 4u);
  cv::Rect2d box = cv::boundingRect(std::vector<cv::Point2f>(flat.begin(), flat.end()));
  EXPECT_NEAR(box.x, 80, 1.0);
  EXPECT_NEAR(box.x + box.width, 120, 1.0);
  EXPECT_NEAR(box.y, 88, 1.0);
  EXPECT_NEAR(box.y + box.height, 112, 1.0);
  // Turned a quarter counter-clockwise and twice the size: 48 px wide, 80 px high.
  const auto turned = extentOutline(view.extent, {100, 100}, 90.0, 2.0, 8.0);
  box = cv::boundingRect(std::vector<cv::Point2f>(turned.begin(), turned.end()));
  EXPECT_NEAR(box.width, 48, 2.0);
  EXPECT_NEAR(box.height, 80, 2.0);
  EXPECT_TRUE(extentOutline(cv::Mat1f(), {100, 100}, 0, 1, 8).empty());
  EXPECT_TRUE(extentOutline(cv::Mat1f::zeros(15, 15), {100, 100}, 0, 1, 8).empty());

  // On the table: the estimate turned 30 degrees from the view as learned (angle 0), the outline
  // about the arrow, its long side along the arrow (40 px at 1 m = 8 cm, 24 px = 4.8 cm).
  const ObjectPlacement where = placeObject(s.e, s.metric(&view));
  ASSERT_EQ(where.outline.size(), 4u);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : where.outline) mean += p / 4.0;
  EXPECT_NEAR(mean.x(), 0.5, 2e-3);
  EXPECT_NEAR(mean.y(), 0.2, 2e-3);
  EXPECT_NEAR(mean.z(), 0.002, 1e-9);
  double longest = 0, longest_dir = 0;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d d = where.outline[(i + 1) % 4] - where.outline[i];
    if (d.norm() > longest) longest = d.norm(), longest_dir = std::atan2(d.y(), d.x());
  }
  EXPECT_NEAR(longest, 0.08, 2e-3);
  EXPECT_NEAR(std::abs(std::remainder(longest_dir - 30 * M_PI / 180, M_PI)), 0.0, 0.02);
  // The label over the object's top: twice the centre's height and a margin.
  EXPECT_NEAR(labelHeight(&view), 0.21, 1e-9);
  EXPECT_NEAR(labelHeight(nullptr), 0.15, 1e-9);
  const auto a = objectMarkers(RecognitionState::kRecognized, "cup", 0.9, where, labelHeight(&view));
  const auto* outline = byId(a, kMarkerOutline);
  ASSERT_TRUE(outline);
  EXPECT_EQ(outline->type, visualization_msgs::Marker::LINE_STRIP);
  ASSERT_EQ(outline->points.size(), 5u);  // closed
  EXPECT_EQ(outline->points.front(), outline->points.back());
}

TEST(Markers, MaskOutlineWhenTheViewHasNoExtent) {
  Scene s;
  View view;  // no extent
  PlacementInput in = s.metric(&view);
  in.mask = cv::Mat1b::zeros(240, 320);
  cv::circle(in.mask, cv::Point(210, 95), 20, cv::Scalar(255), cv::FILLED);  // about (420, 190) px
  in.mask_scale_x = in.mask_scale_y = 2.0;
  const auto px = maskOutline(in.mask, 2.0, 2.0);
  ASSERT_GE(px.size(), 8u);
  for (const auto& p : px) EXPECT_NEAR(std::hypot(p.x - 420.5, p.y - 190.5), 40, 2.5);
  const ObjectPlacement where = placeObject(s.e, in);
  ASSERT_EQ(where.outline.size(), px.size());
  for (const auto& p : where.outline) EXPECT_NEAR(std::hypot(p.x() - 0.5, p.y() - 0.2), 0.08, 0.006);
}

TEST(Markers, ColouredByStateAndDeletedWhenGone) {
  Scene s;
  const ObjectPlacement where = placeObject(s.e, s.metric(nullptr));
  const auto green = stateColour(RecognitionState::kRecognized), amber = stateColour(RecognitionState::kDeciding),
             red = stateColour(RecognitionState::kLost);
  EXPECT_GT(green.g, green.r);
  EXPECT_GT(amber.r, 0.9);
  EXPECT_GT(amber.g, 0.5);
  EXPECT_GT(red.r, 0.8);
  EXPECT_LT(red.g, 0.3);
  const auto deciding = objectMarkers(RecognitionState::kDeciding, "cup", 0.41, where);
  EXPECT_EQ(byId(deciding, kMarkerLabel)->text, "cup? 41%");
  EXPECT_EQ(byId(deciding, kMarkerArrow)->color.r, amber.r);
  const auto lost = objectMarkers(RecognitionState::kLost, "cup", 0.0, where);
  EXPECT_EQ(byId(lost, kMarkerLabel)->text, "cup (lost)");
  EXPECT_EQ(byId(lost, kMarkerArrow)->action, visualization_msgs::Marker::ADD);
  EXPECT_EQ(byId(lost, kMarkerArrow)->color.g, red.g);
  for (const auto& gone : {objectMarkers(RecognitionState::kSearching, "cup", 0.0, where),
                           objectMarkers(RecognitionState::kRecognized, "", 0.0, where), deleteMarkers(where.header)}) {
    ASSERT_EQ(gone.markers.size(), 3u);
    for (int id : {kMarkerArrow, kMarkerLabel, kMarkerOutline}) {
      ASSERT_TRUE(byId(gone, id));
      EXPECT_EQ(byId(gone, id)->action, visualization_msgs::Marker::DELETE);
    }
  }
}

TEST(Markers, ImageFrameWhenNoMetricPoseCanBeHad) {
  Scene s;
  PlacementInput in = s.metric(nullptr);
  in.workspace_T_object = nullptr;  // no tf, no workspace frame
  const ObjectPlacement ray = placeObject(s.e, in);
  EXPECT_FALSE(ray.metric);
  EXPECT_EQ(ray.header.frame_id, "camera_optical");
  // On the viewing ray, 1 m ahead: 100 px right, 50 px up at f = 500 px.
  EXPECT_NEAR(ray.position.x(), 0.2, 1e-9);
  EXPECT_NEAR(ray.position.y(), -0.1, 1e-9);
  EXPECT_NEAR(ray.position.z(), 1.0, 1e-9);
  EXPECT_NEAR(ray.up.y(), -1.0, 1e-12);  // up in the image
  // The arrow along the image direction at 30 degrees counter-clockwise as displayed: (cos, -sin, 0).
  const Eigen::Vector3d x = ray.orientation * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(x.x(), std::cos(M_PI / 6), 1e-9);
  EXPECT_NEAR(x.y(), -std::sin(M_PI / 6), 1e-9);
  // Before camera_info: 1 px = 1 mm in the image plane.
  in.camera = nullptr;
  const ObjectPlacement flat = placeObject(s.e, in);
  EXPECT_FALSE(flat.metric);
  EXPECT_EQ(flat.header.frame_id, "camera_optical");
  EXPECT_NEAR(flat.position.x(), 0.42, 1e-12);
  EXPECT_NEAR(flat.position.y(), 0.19, 1e-12);
}
