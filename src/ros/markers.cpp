#include "neurodyn/ros/markers.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

#include "neurodyn/ros/table_geometry.h"

namespace neurodyn {
namespace ros_edge {

namespace {

geometry_msgs::Point toPoint(const Eigen::Vector3d& p) {
  geometry_msgs::Point q;
  q.x = p.x();
  q.y = p.y();
  q.z = p.z();
  return q;
}

visualization_msgs::Marker base(const std_msgs::Header& header, int id) {
  visualization_msgs::Marker m;
  m.header = header;
  m.ns = kMarkerNamespace;
  m.id = id;
  m.pose.orientation.w = 1.0;
  return m;
}

visualization_msgs::Marker deleted(const std_msgs::Header& header, int id) {
  visualization_msgs::Marker m = base(header, id);
  m.action = visualization_msgs::Marker::DELETE;
  return m;
}

// The largest outer contour of a binary image, simplified to within `epsilon` pixels.
std::vector<cv::Point> largestContour(const cv::Mat1b& binary, double epsilon) {
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(binary.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  if (contours.empty()) return {};
  const auto largest = std::max_element(contours.begin(), contours.end(), [](const auto& a, const auto& b) {
    return cv::contourArea(a) < cv::contourArea(b);
  });
  std::vector<cv::Point> simple;
  cv::approxPolyDP(*largest, simple, epsilon, true);
  return simple.size() >= 3 ? simple : *largest;
}

}  // namespace

std_msgs::ColorRGBA stateColour(RecognitionState state) {
  std_msgs::ColorRGBA c;
  c.a = 1.0;
  switch (state) {
    case RecognitionState::kRecognized: c.r = 0.15, c.g = 0.85, c.b = 0.25; break;
    case RecognitionState::kDeciding: c.r = 1.0, c.g = 0.7, c.b = 0.0; break;
    case RecognitionState::kLost: c.r = 0.9, c.g = 0.15, c.b = 0.15, c.a = 0.8; break;
    case RecognitionState::kSearching: c.r = c.g = c.b = 0.6, c.a = 0.5; break;
  }
  return c;
}

std::string markerText(RecognitionState state, const std::string& label, double confidence) {
  if (state == RecognitionState::kLost) return label + " (lost)";
  char percent[16];
  std::snprintf(percent, sizeof percent, " %.0f%%", 100.0 * std::clamp(confidence, 0.0, 1.0));
  return label + (state == RecognitionState::kDeciding ? "?" : "") + percent;
}

visualization_msgs::MarkerArray deleteMarkers(const std_msgs::Header& header) {
  visualization_msgs::MarkerArray a;
  for (int id : {kMarkerArrow, kMarkerLabel, kMarkerOutline}) a.markers.push_back(deleted(header, id));
  return a;
}

visualization_msgs::MarkerArray objectMarkers(RecognitionState state, const std::string& label, double confidence,
                                              const ObjectPlacement& where, double label_height) {
  if (state == RecognitionState::kSearching || label.empty()) return deleteMarkers(where.header);
  const std_msgs::ColorRGBA colour = stateColour(state);
  visualization_msgs::MarkerArray a;

  visualization_msgs::Marker arrow = base(where.header, kMarkerArrow);
  arrow.type = visualization_msgs::Marker::ARROW;
  arrow.action = visualization_msgs::Marker::ADD;
  arrow.pose.position = toPoint(where.position);
  const Eigen::Quaterniond q = where.orientation.normalized();
  arrow.pose.orientation.x = q.x();
  arrow.pose.orientation.y = q.y();
  arrow.pose.orientation.z = q.z();
  arrow.pose.orientation.w = q.w();
  arrow.scale.x = 0.08;   // length [m]
  arrow.scale.y = 0.012;  // shaft diameter
  arrow.scale.z = 0.02;   // head diameter
  arrow.color = colour;
  a.markers.push_back(arrow);

  visualization_msgs::Marker text = base(where.header, kMarkerLabel);
  text.type = visualization_msgs::Marker::TEXT_VIEW_FACING;
  text.action = visualization_msgs::Marker::ADD;
  text.pose.position = toPoint(where.position + label_height * where.up.normalized());
  text.scale.z = 0.035;  // letter height [m]
  text.color = colour;
  text.text = markerText(state, label, confidence);
  a.markers.push_back(text);

  if (where.outline.size() >= 3) {
    visualization_msgs::Marker line = base(where.header, kMarkerOutline);
    line.type = visualization_msgs::Marker::LINE_STRIP;
    line.action = visualization_msgs::Marker::ADD;
    line.scale.x = 0.004;  // line width [m]
    line.color = colour;
    for (const Eigen::Vector3d& p : where.outline) line.points.push_back(toPoint(p));
    line.points.push_back(line.points.front());  // closed
    a.markers.push_back(line);
  } else {
    a.markers.push_back(deleted(where.header, kMarkerOutline));
  }
  return a;
}

std::vector<cv::Point2d> extentOutline(const cv::Mat1f& extent, cv::Point2d centre_px, double turn_deg, double scale,
                                       double cell_px) {
  if (extent.empty() || !(cell_px > 0) || !(scale > 0) || !std::isfinite(turn_deg)) return {};
  // Each cell an 8 x 8 block, so that the boundary runs along the cells' edges to within 1/8 cell.
  constexpr int kUp = 8;
  const cv::Mat1b cells = extent >= 0.5f;
  cv::Mat1b padded, fine;
  cv::copyMakeBorder(cells, padded, 1, 1, 1, 1, cv::BORDER_CONSTANT, 0);  // a contour needs a margin
  cv::resize(padded, fine, cv::Size(), kUp, kUp, cv::INTER_NEAREST);
  const std::vector<cv::Point> contour = largestContour(fine, 0.5 * kUp / 4);
  if (contour.size() < 3) return {};
  const double half_x = (extent.cols - 1) / 2.0, half_y = (extent.rows - 1) / 2.0;
  const double a = turn_deg * CV_PI / 180.0, ca = std::cos(a), sa = std::sin(a);
  std::vector<cv::Point2d> out;
  out.reserve(contour.size());
  for (const cv::Point& p : contour) {
    // Fine pixel -> cell coordinates (the border cell removed) -> offset from the centre cell [px].
    const double dx = ((p.x + 0.5) / kUp - 0.5 - 1 - half_x) * cell_px * scale;
    const double dy = ((p.y + 0.5) / kUp - 0.5 - 1 - half_y) * cell_px * scale;
    // Turned counter-clockwise as displayed (image rows grow downwards).
    out.emplace_back(centre_px.x + ca * dx + sa * dy, centre_px.y - sa * dx + ca * dy);
  }
  return out;
}

std::vector<cv::Point2d> maskOutline(const cv::Mat1b& mask, double scale_x, double scale_y) {
  if (mask.empty() || !(scale_x > 0) || !(scale_y > 0)) return {};
  cv::Mat1b padded;
  cv::copyMakeBorder(mask != 0, padded, 1, 1, 1, 1, cv::BORDER_CONSTANT, 0);
  const std::vector<cv::Point> contour = largestContour(padded, 0.5);
  if (contour.size() < 3) return {};
  std::vector<cv::Point2d> out;
  out.reserve(contour.size());
  for (const cv::Point& p : contour)
    out.emplace_back((p.x - 1 + 0.5) * scale_x - 0.5, (p.y - 1 + 0.5) * scale_y - 0.5);
  return out;
}

Eigen::Vector3d imageFramePoint(const image_geometry::PinholeCameraModel* camera, cv::Point2d px, double depth) {
  if (camera && camera->initialized() && camera->fx() > 0) {
    const cv::Point3d ray = camera->projectPixelTo3dRay(camera->rectifyPoint(px));
    return Eigen::Vector3d(ray.x, ray.y, ray.z) * (depth / ray.z);
  }
  return Eigen::Vector3d(px.x * 1e-3, px.y * 1e-3, 0.0);
}

ObjectPlacement placeObject(const Estimate& e, const PlacementInput& in) {
  std::vector<cv::Point2d> outline_px;
  if (in.view && !in.view->extent.empty())
    outline_px = extentOutline(in.view->extent, e.position, e.angle_deg - in.view->angle_deg, e.scale, in.cell_px);
  if (outline_px.empty()) outline_px = maskOutline(in.mask, in.mask_scale_x, in.mask_scale_y);

  ObjectPlacement where;
  where.header.stamp = in.image_header.stamp;
  if (in.workspace_T_object && in.workspace_T_camera && in.camera) {
    // The arrow lies on the table (lifted by its shaft's radius), the outline just above it.
    constexpr double kArrowLift = 0.006, kOutlineLift = 0.002;  // [m]
    where.header.frame_id = in.workspace_frame;
    where.metric = true;
    where.position = in.workspace_T_object->translation() + Eigen::Vector3d(0, 0, kArrowLift);
    where.orientation = Eigen::Quaterniond(in.workspace_T_object->linear());
    where.up = Eigen::Vector3d::UnitZ();
    for (const cv::Point2d& px : outline_px) {
      const auto p = pixelToTable(*in.camera, *in.workspace_T_camera, px, in.table_z);
      if (!p) {  // a part of the outline is not on the table in front of the camera: none at all
        where.outline.clear();
        break;
      }
      where.outline.push_back(*p + Eigen::Vector3d(0, 0, kOutlineLift));
    }
    return where;
  }
  // The image's frame: the camera's optical frame (x right, y down, z along the optical axis).
  where.header.frame_id = in.image_header.frame_id;
  if (where.header.frame_id.empty() && in.camera) where.header.frame_id = in.camera->tfFrame();
  where.metric = false;
  where.position = imageFramePoint(in.camera, e.position);
  // The image's direction at the estimated angle (counter-clockwise as displayed) is clockwise about z.
  where.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(-e.angle_deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()));
  where.up = -Eigen::Vector3d::UnitY();
  for (const cv::Point2d& px : outline_px) where.outline.push_back(imageFramePoint(in.camera, px));
  return where;
}

double labelHeight(const View* view) {
  if (view && std::isfinite(view->height_m) && view->height_m >= 0) return 2 * view->height_m + 0.05;
  return 0.15;
}

}  // namespace ros_edge
}  // namespace neurodyn
