// neurodyn sim: the offscreen renderer (OSMesa: Mesa's software rasteriser, no display, no GPU).
//
// Fixed-function OpenGL, no multisampling, no dithering: the same scene and camera pose give the
// same pixels. The colour pass is lit and textured; the id pass draws every object flat in its index,
// so that the id image is exactly the set of pixels where that object is visible in the colour image.
#pragma once
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "neurodyn/sim/camera.h"
#include "neurodyn/sim/scene.h"

namespace neurodyn::sim {

struct Frame {
  cv::Mat bgr;    ///< CV_8UC3
  cv::Mat depth;  ///< CV_32F, metres along the optical axis; 0 where nothing was drawn
  cv::Mat ids;    ///< CV_16U, 0 for table, floor and background, i + 1 for scene.objects[i]
};

enum Output : int { kColour = 1, kDepth = 2, kIds = 4, kAll = 7 };

class Renderer {
public:
  /// Creates the OSMesa context; throws neurodyn::Error when that fails.
  explicit Renderer(const CameraIntrinsics& intrinsics);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  const CameraIntrinsics& intrinsics() const { return k_; }

  /// Renders `scene` seen from the camera whose optical frame (z forward, x right, y down) has the
  /// pose `workspace_T_optical`. `outputs` is a bitwise or of Output.
  Frame render(const Scene& scene, const Eigen::Isometry3d& workspace_T_optical, int outputs = kAll);

  /// Pixel of a workspace point in this camera (image_geometry's projection).
  cv::Point2d project(const Eigen::Isometry3d& workspace_T_optical, const Eigen::Vector3d& p_ws) const;

private:
  struct Model;
  const Model& model(const ObjectSpec& spec);
  void drawScene(const Scene& scene, bool ids);
  unsigned tableTexture(const TableParams& table);

  CameraIntrinsics k_;
  void* ctx_ = nullptr;  // OSMesaContext
  std::vector<unsigned char> buffer_;
  std::map<std::string, std::unique_ptr<Model>> models_;
  unsigned table_texture_ = 0;
};

/// Mask centroid of object `index` (0-based) in an id image; (-1, -1) when it is not visible.
cv::Point2d maskCentroid(const cv::Mat& ids, int index, int* pixels = nullptr);

}  // namespace neurodyn::sim
