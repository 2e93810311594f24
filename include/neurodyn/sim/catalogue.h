// neurodyn sim: the object catalogue (config/objects.yaml) and the procedural surface textures.
//
// An object is a primitive shape with sizes in metres, two colours and a surface pattern generated in
// code (no image files): printed labels, stripes, checks, dots, text. Everything is a pure function
// of the catalogue entry, so that the same catalogue renders the same pixels.
#pragma once
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

namespace neurodyn::sim {

enum class Shape { kBox, kCylinder, kBottle, kMug, kBall, kCone, kHand, kMesh };
enum class Pattern { kPlain, kLabel, kStripes, kChecks, kDots, kText };
/// How an object lies on the table. kUpright: its own z axis up. kSide: lying, its own z axis along
/// the pose frame's x (the "long axis"), its own y axis up (a box lies on its largest face).
enum class Rest { kUpright, kSide };

struct ObjectSpec {
  std::string name;
  Shape shape = Shape::kBox;
  /// Box: x, y, z extents; round shapes: diameter, diameter, height; ball: diameter thrice [m];
  /// mesh: its bounding box after scaling.
  Eigen::Vector3d size{0.1, 0.1, 0.1};
  /// shape mesh: a file assimp reads (OBJ, PLY, STL, DAE, glTF...), absolute or relative to the
  /// catalogue, scaled by mesh_scale [m per file unit] and moved so that its bounding box stands on
  /// the origin. Its first diffuse texture is used when it has one, else the procedural pattern.
  std::string mesh;
  double mesh_scale = 1.0;
  std::string texture_file;  ///< filled from the mesh's material
  cv::Vec3b colour{200, 200, 200};   ///< base colour, RGB
  cv::Vec3b colour2{40, 40, 40};     ///< pattern colour, RGB
  Pattern pattern = Pattern::kPlain;
  std::string text;                  ///< printed on the surface (default: the name)
  Rest rest = Rest::kUpright;
  /// Turn symmetry about the table's normal as the object rests (include/neurodyn/core/symmetry.h):
  /// n: its shape looks the same turned by 360 / n degrees; 0: by any angle; 1: none. The catalogue's
  /// `symmetry` key, else shapeSymmetry(). Printed patterns do not count: it is the shape's, which a
  /// grasp and a pose on the table go by.
  int symmetry = 1;
};

struct Catalogue {
  std::vector<ObjectSpec> objects;
  /// Throws neurodyn::Error when `name` is not in the catalogue.
  const ObjectSpec& find(const std::string& name) const;
};

/// Reads config/objects.yaml; throws neurodyn::Error "FILE: object N: what is wrong". Names must be
/// unique; the name "hand" is reserved for the distractor, which every catalogue holds.
Catalogue loadCatalogue(const std::string& path);
/// `base_dir` resolves relative mesh paths.
Catalogue parseCatalogue(const std::string& yaml_text, const std::string& origin,
                         const std::string& base_dir = "");

/// The turn symmetry of the object's shape as it rests on the table: a ball, and an upright can,
/// bottle or cone: 0 (any angle); a box: 4 where its two horizontal sides are equal, else 2; a lying
/// can: 2 (its ends alike); a lying bottle or cone, a mug (its handle), the hand and a mesh: 1.
int shapeSymmetry(const ObjectSpec& spec);

/// The hand-like distractor: a skin-coloured palm with four fingers and a thumb, pointing along +x.
ObjectSpec handSpec();

/// The surface texture of an object, RGB, row 0 at the top of the object as it stands.
cv::Mat makeTexture(const ObjectSpec& spec);

/// Maps the object's own frame (its base centre at the origin, z up as modelled) into its pose frame
/// on the table (origin on the table surface under the object, z up), according to its rest.
Eigen::Isometry3d restTransform(const ObjectSpec& spec);

/// How far the object reaches from its pose frame's origin along the unit table direction `dir`
/// (pose-frame x, y), turned by yaw [rad]: its support function, for placing objects in contact.
double reach(const ObjectSpec& spec, double yaw, const Eigen::Vector2d& dir);

/// The object's outline on the table (convex hull of its model seen from above), in its pose frame
/// turned by yaw [rad], metres.
std::vector<cv::Point2f> footprint(const ObjectSpec& spec, double yaw);

/// The distance along the unit table direction `dir` from a's pose origin to b's at which their
/// footprints touch (without overlapping), a turned by yaw_a and b by yaw_b [rad].
double touchingDistance(const ObjectSpec& a, double yaw_a, const ObjectSpec& b, double yaw_b,
                        const Eigen::Vector2d& dir);

}  // namespace neurodyn::sim
