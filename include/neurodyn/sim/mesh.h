// neurodyn sim: triangle meshes of the catalogue's primitive shapes, built in code.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include <opencv2/core.hpp>

#include "neurodyn/sim/catalogue.h"

namespace neurodyn::sim {

struct Mesh {
  std::vector<float> pos, normal, uv;  ///< 3, 3 and 2 floats per vertex
  std::vector<std::uint32_t> index;    ///< 3 per triangle
  std::size_t vertices() const { return pos.size() / 3; }
};

/// A part of a model: textured with the object's texture, or plain in `colour` (RGB, 0..1).
struct Part {
  Mesh mesh;
  bool textured = false;
  cv::Vec3f colour{1, 1, 1};
};

/// The model of an object in its own frame: base centre at the origin, z up.
std::vector<Part> buildModel(const ObjectSpec& spec);

/// Loads a mesh file through assimp, scaled and placed on the origin (see ObjectSpec::mesh), as one
/// part (textured when the file has a diffuse texture, else in its diffuse colour or `colour`).
/// Throws neurodyn::Error when the file does not load or holds no triangles.
std::vector<Part> loadMeshFile(const std::string& path, double scale, const cv::Vec3f& colour,
                               Eigen::Vector3d* size = nullptr, std::string* texture = nullptr);

/// A surface of revolution about z through the profile points (radius, height), `segments` around;
/// u runs once around, v along the profile (0 at the first point, 1 at the last).
Mesh lathe(const std::vector<cv::Point2d>& profile, int segments);
/// An axis-aligned box from (x0, y0, z0) to (x1, y1, z1), each face with the full texture.
Mesh box(double x0, double y0, double z0, double x1, double y1, double z1);

}  // namespace neurodyn::sim
