// neurodyn ROS edge: the recogniser's ~markers (visualization_msgs/MarkerArray) for rviz.
//
// One object, three markers in namespace "neurodyn": an arrow (id 0) at the object's pose, along its
// yaw; its label (id 1) above it; its outline (id 2, a closed line strip) where one is known. They are
// coloured by the state: RECOGNIZED green, DECIDING amber, LOST red (at the last recognised pose).
// SEARCHING, a reset or a forgotten object sends DELETE for all three, and so does a missing outline
// for id 2 alone.
//
// Where: in the workspace frame at the pose ~object_pose has (the table point of the image position,
// the outline's pixels carried onto the table along their viewing rays) whenever that can be had;
// otherwise in the image's own frame (the camera's optical frame): on the viewing ray, 1 m in front of
// the camera, when camera_info has come; 1 px = 1 mm in the image plane (z = 0) before that.
// Building the markers needs no roscore (tested in test/unit/test_markers.cpp).
#pragma once
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <image_geometry/pinhole_camera_model.h>
#include <opencv2/core.hpp>
#include <std_msgs/ColorRGBA.h>
#include <std_msgs/Header.h>
#include <visualization_msgs/MarkerArray.h>

#include "neurodyn/core/memory.h"
#include "neurodyn/core/recognizer.h"
#include "neurodyn/ros/recognition_state.h"

namespace neurodyn {
namespace ros_edge {

constexpr const char* kMarkerNamespace = "neurodyn";
enum MarkerId : int { kMarkerArrow = 0, kMarkerLabel = 1, kMarkerOutline = 2 };

/// Where the markers of one object are drawn, in one frame.
struct ObjectPlacement {
  std_msgs::Header header;              ///< the frame the points below are in, and the stamp
  bool metric = false;                  ///< on the table of a workspace frame (else the image's frame)
  Eigen::Vector3d position{0, 0, 0};    ///< the object's point [m]
  Eigen::Quaterniond orientation{1, 0, 0, 0};  ///< its x axis along the object's direction
  Eigen::Vector3d up{0, 0, 1};          ///< "above" in this frame (unit)
  std::vector<Eigen::Vector3d> outline; ///< closed polygon around the object [m]; empty: none known
};

/// The colour of a state: RECOGNIZED green, DECIDING amber, LOST red; grey for SEARCHING.
std_msgs::ColorRGBA stateColour(RecognitionState state);

/// The label's text: "cup 93%", "cup? 41%" (deciding), "cup (lost)".
std::string markerText(RecognitionState state, const std::string& label, double confidence);

/// The three markers of one object in `state` at `where` (ADD), or DELETE for each when the state is
/// SEARCHING or the label is empty. `label_height` [m]: how far above the object's point the label
/// stands.
visualization_msgs::MarkerArray objectMarkers(RecognitionState state, const std::string& label, double confidence,
                                              const ObjectPlacement& where, double label_height = 0.1);

/// DELETE for the three markers (the object is gone).
visualization_msgs::MarkerArray deleteMarkers(const std_msgs::Header& header);

/// The outline, in input-image pixels, of a view's extent (shape_cells x shape_cells weights, cells
/// `cell_px` input pixels apart, as learned) placed at `centre_px`, turned by `turn_deg` (counter-
/// clockwise as displayed, relative to the learned view) and scaled by `scale`: the boundary of the
/// cells weighing at least one half. Empty for an empty extent or one with no such cell.
std::vector<cv::Point2d> extentOutline(const cv::Mat1f& extent, cv::Point2d centre_px, double turn_deg, double scale,
                                       double cell_px);

/// The outline, in input-image pixels, of the largest region of a mask at another resolution (the
/// recogniser's back-projection mask, map pixels): `scale_x`, `scale_y` input pixels per mask pixel.
std::vector<cv::Point2d> maskOutline(const cv::Mat1b& mask, double scale_x, double scale_y);

/// An image point in the image's frame when no metric pose can be had: on its viewing ray at `depth`
/// [m] with a camera model, else (x, y) px as (x, y) mm at z = 0.
Eigen::Vector3d imageFramePoint(const image_geometry::PinholeCameraModel* camera, cv::Point2d px, double depth = 1.0);

/// What placeObject() needs of the recogniser and the camera for one estimate.
struct PlacementInput {
  std_msgs::Header image_header;        ///< the image's (its frame is the camera's optical frame)
  const View* view = nullptr;           ///< the estimate's memory entry (its extent), or none
  double cell_px = 8;                   ///< input pixels between template cells (grid_step * downsample)
  cv::Mat1b mask;                       ///< the back-projection mask of the decision, or empty
  double mask_scale_x = 1, mask_scale_y = 1;  ///< input pixels per mask pixel
  const image_geometry::PinholeCameraModel* camera = nullptr;  ///< with camera_info, else none
  /// The metric pose (~object_pose's, in the workspace frame) and the camera there; none: image frame.
  const Eigen::Isometry3d* workspace_T_object = nullptr;
  const Eigen::Isometry3d* workspace_T_camera = nullptr;
  std::string workspace_frame;
  double table_z = 0;                   ///< the table plane z = table_z of the workspace frame [m]
};

/// Where the markers of estimate `e` go: in the workspace frame at the metric pose, the outline (the
/// view's extent, else the mask) carried onto the table, when input.workspace_T_object is given; in
/// the image's frame otherwise.
ObjectPlacement placeObject(const Estimate& e, const PlacementInput& input);

/// How far above the object's point its label stands [m]: over the object's top when the view knows
/// its height, else 0.15 m.
double labelHeight(const View* view);

}  // namespace ros_edge
}  // namespace neurodyn
