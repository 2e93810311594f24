#include "neurodyn/sim/catalogue.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <yaml-cpp/yaml.h>

#include "neurodyn/core/error.h"
#include "neurodyn/core/symmetry.h"
#include "neurodyn/sim/mesh.h"

namespace neurodyn::sim {
namespace {

constexpr int kTextureSize = 256;  // [texels] square

cv::Vec3b readColour(const YAML::Node& n, const std::string& where) {
  if (!n.IsSequence() || n.size() != 3) throw Error(where + ": a colour is [r, g, b] in 0..255");
  cv::Vec3b c;
  for (int i = 0; i < 3; ++i) {
    const int v = n[i].as<int>();
    if (v < 0 || v > 255) throw Error(where + ": colour component outside 0..255");
    c[i] = static_cast<unsigned char>(v);
  }
  return c;
}

Shape parseShape(const std::string& s, const std::string& where) {
  if (s == "box") return Shape::kBox;
  if (s == "cylinder" || s == "can") return Shape::kCylinder;
  if (s == "bottle") return Shape::kBottle;
  if (s == "mug") return Shape::kMug;
  if (s == "ball") return Shape::kBall;
  if (s == "cone") return Shape::kCone;
  if (s == "mesh") return Shape::kMesh;
  throw Error(where + ": unknown shape '" + s + "' (box, cylinder, bottle, mug, ball, cone, mesh)");
}

Pattern parsePattern(const std::string& s, const std::string& where) {
  if (s == "plain") return Pattern::kPlain;
  if (s == "label") return Pattern::kLabel;
  if (s == "stripes") return Pattern::kStripes;
  if (s == "checks") return Pattern::kChecks;
  if (s == "dots") return Pattern::kDots;
  if (s == "text") return Pattern::kText;
  throw Error(where + ": unknown pattern '" + s + "' (plain, label, stripes, checks, dots, text)");
}

cv::Scalar bgrOf(const cv::Vec3b& rgb) { return cv::Scalar(rgb[0], rgb[1], rgb[2]); }  // texture is RGB

// Dark or light ink, whichever shows on `bg`.
cv::Scalar ink(const cv::Vec3b& bg) {
  const double luma = 0.299 * bg[0] + 0.587 * bg[1] + 0.114 * bg[2];
  return luma > 110 ? cv::Scalar(25, 25, 25) : cv::Scalar(245, 245, 245);
}

void putCentred(cv::Mat& img, const std::string& text, cv::Point centre, double scale, cv::Scalar c,
                int thick) {
  int base = 0;
  const cv::Size sz = cv::getTextSize(text, cv::FONT_HERSHEY_DUPLEX, scale, thick, &base);
  cv::putText(img, text, {centre.x - sz.width / 2, centre.y + sz.height / 2}, cv::FONT_HERSHEY_DUPLEX,
              scale, c, thick, cv::LINE_AA);
}

// Fits the text into `width` texels.
double fitScale(const std::string& text, int width, int thick) {
  int base = 0;
  const cv::Size sz = cv::getTextSize(text, cv::FONT_HERSHEY_DUPLEX, 1.0, thick, &base);
  return std::min(1.6, width / std::max(1.0, double(sz.width)));
}

}  // namespace

const ObjectSpec& Catalogue::find(const std::string& name) const {
  for (const auto& o : objects)
    if (o.name == name) return o;
  throw Error("object '" + name + "' is not in the catalogue");
}

int shapeSymmetry(const ObjectSpec& s) {
  constexpr double kSameSide = 1e-6;  // [m]
  switch (s.shape) {
    case Shape::kBall:
      return 0;
    case Shape::kBox: {
      // Upright, the horizontal sides are x and y; lying (restTransform), own x and own z.
      const double a = s.size[0], b = s.rest == Rest::kUpright ? s.size[1] : s.size[2];
      return std::abs(a - b) < kSameSide ? 4 : 2;
    }
    case Shape::kCylinder:
      return s.rest == Rest::kUpright ? 0 : 2;
    case Shape::kBottle:
    case Shape::kCone:
      return s.rest == Rest::kUpright ? 0 : 1;
    case Shape::kMug:
    case Shape::kHand:
    case Shape::kMesh:
      return 1;
  }
  return 1;
}

ObjectSpec handSpec() {
  ObjectSpec h;
  h.name = "hand";
  h.shape = Shape::kHand;
  h.size = {0.41, 0.104, 0.035};
  h.colour = {222, 171, 140};
  h.colour2 = {190, 140, 115};
  return h;
}

Catalogue parseCatalogue(const std::string& text, const std::string& origin, const std::string& base_dir) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw Error(origin + ": " + e.what());
  }
  if (!root["objects"] || !root["objects"].IsSequence()) throw Error(origin + ": needs a list 'objects'");
  Catalogue cat;
  std::set<std::string> names;
  int i = 0;
  for (const auto& n : root["objects"]) {
    const std::string where = origin + ": object " + std::to_string(++i);
    try {
      ObjectSpec s;
      for (const auto& kv : n) {
        const auto k = kv.first.as<std::string>();
        static const std::set<std::string> known{"name", "shape", "size", "colour", "colour2", "pattern",
                                                 "text", "rest", "mesh", "scale", "symmetry"};
        if (!known.count(k)) throw Error(where + ": unknown key '" + k + "'");
      }
      if (!n["name"] || !n["shape"]) throw Error(where + ": needs name and shape");
      s.name = n["name"].as<std::string>();
      if (s.name.empty() || s.name == "hand") throw Error(where + ": name empty or reserved ('hand')");
      if (!names.insert(s.name).second) throw Error(where + ": name '" + s.name + "' twice");
      s.shape = parseShape(n["shape"].as<std::string>(), where);
      if (s.shape != Shape::kMesh && !n["size"]) throw Error(where + ": needs a size");
      const auto sz = s.shape == Shape::kMesh ? std::vector<double>{} : n["size"].as<std::vector<double>>();
      if (s.shape == Shape::kMesh) {
        if (!n["mesh"]) throw Error(where + ": shape mesh needs 'mesh' (a file)");
        std::filesystem::path f(n["mesh"].as<std::string>());
        if (f.is_relative() && !base_dir.empty()) f = std::filesystem::path(base_dir) / f;
        s.mesh = f.string();
        s.mesh_scale = n["scale"] ? n["scale"].as<double>() : 1.0;
        if (!(s.mesh_scale > 0)) throw Error(where + ": scale must be positive");
        loadMeshFile(s.mesh, s.mesh_scale, {1, 1, 1}, &s.size, &s.texture_file);
      } else if (s.shape == Shape::kBox) {
        if (sz.size() != 3) throw Error(where + ": a box's size is [x, y, z]");
        s.size = {sz[0], sz[1], sz[2]};
      } else if (s.shape == Shape::kBall) {
        if (sz.size() != 1) throw Error(where + ": a ball's size is [diameter]");
        s.size = {sz[0], sz[0], sz[0]};
      } else {
        if (sz.size() != 2) throw Error(where + ": a round shape's size is [diameter, height]");
        s.size = {sz[0], sz[0], sz[1]};
      }
      for (int a = 0; a < 3; ++a)
        if (!(s.size[a] > 0.005 && s.size[a] < 2.0)) throw Error(where + ": sizes must be in 0.005..2 m");
      if (n["colour"]) s.colour = readColour(n["colour"], where);
      if (n["colour2"]) s.colour2 = readColour(n["colour2"], where);
      if (n["pattern"]) s.pattern = parsePattern(n["pattern"].as<std::string>(), where);
      s.text = n["text"] ? n["text"].as<std::string>() : s.name;
      if (n["rest"]) {
        const auto r = n["rest"].as<std::string>();
        if (r == "upright") s.rest = Rest::kUpright;
        else if (r == "side") s.rest = Rest::kSide;
        else throw Error(where + ": rest is upright or side, not '" + r + "'");
      }
      s.symmetry = shapeSymmetry(s);
      if (n["symmetry"]) {
        s.symmetry = n["symmetry"].as<int>();
        if (s.symmetry < 0 || s.symmetry > neurodyn::kMaxSymmetryOrder)
          throw Error(where + ": symmetry is a whole number in 0.." +
                      std::to_string(neurodyn::kMaxSymmetryOrder) +
                      " (0: any angle, 1: none, n: alike every 360/n deg)");
      }
      cat.objects.push_back(s);
    } catch (const YAML::Exception& e) {
      throw Error(where + ": " + e.what());
    }
  }
  cat.objects.push_back(handSpec());
  return cat;
}

Catalogue loadCatalogue(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot read the object catalogue");
  std::stringstream ss;
  ss << in.rdbuf();
  return parseCatalogue(ss.str(), path, std::filesystem::path(path).parent_path().string());
}

cv::Mat makeTexture(const ObjectSpec& s) {
  if (!s.texture_file.empty()) {
    cv::Mat bgr = cv::imread(s.texture_file, cv::IMREAD_COLOR), rgb;
    if (bgr.empty()) throw Error(s.name + ": cannot read its texture " + s.texture_file);
    cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
    return rgb;
  }
  const int N = kTextureSize;
  cv::Mat t(N, N, CV_8UC3, bgrOf(s.colour));
  const cv::Scalar c2 = bgrOf(s.colour2);
  // A seed from the name, so that marks differ between objects and never between runs.
  unsigned seed = 2166136261u;
  for (char ch : s.name) seed = (seed ^ static_cast<unsigned char>(ch)) * 16777619u;
  cv::RNG rng(seed);
  switch (s.pattern) {
    case Pattern::kPlain:
      break;
    case Pattern::kLabel: {
      cv::rectangle(t, cv::Rect(0, N * 3 / 10, N, N * 4 / 10), c2, cv::FILLED);
      cv::rectangle(t, cv::Rect(0, N * 3 / 10, N, 6), ink(s.colour2), cv::FILLED);
      cv::rectangle(t, cv::Rect(0, N * 7 / 10 - 6, N, 6), ink(s.colour2), cv::FILLED);
      putCentred(t, s.text, {N / 2, N / 2}, fitScale(s.text, N * 4 / 5, 2), ink(s.colour2), 2);
      break;
    }
    case Pattern::kStripes: {
      const int n = 4 + static_cast<int>(seed % 4);
      for (int i = 0; i < n; ++i)
        if (i % 2) cv::rectangle(t, cv::Rect(0, i * N / n, N, N / n), c2, cv::FILLED);
      putCentred(t, s.text, {N / 2, N / n / 2}, fitScale(s.text, N / 2, 1) * 0.6, ink(s.colour), 1);
      break;
    }
    case Pattern::kChecks: {
      const int n = 8;
      for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x)
          if ((x + y) % 2) cv::rectangle(t, cv::Rect(x * N / n, y * N / n, N / n, N / n), c2, cv::FILLED);
      break;
    }
    case Pattern::kDots: {
      for (int y = 0; y < 5; ++y)
        for (int x = 0; x < 5; ++x)
          cv::circle(t, {x * N / 5 + N / 10 + (y % 2) * N / 20, y * N / 5 + N / 10}, N / 18, c2,
                     cv::FILLED, cv::LINE_AA);
      break;
    }
    case Pattern::kText: {
      for (int line = 0; line < 6; ++line) {
        const int y = N / 12 + line * N / 6;
        if (line == 2) {
          putCentred(t, s.text, {N / 2, y}, fitScale(s.text, N * 4 / 5, 2), c2, 2);
          continue;
        }
        // Lines of "small print": word-like dashes of random lengths.
        for (int x = 8; x < N - 8;) {
          const int w = 6 + rng.uniform(0, 22);
          cv::rectangle(t, cv::Rect(x, y - 4, std::min(w, N - 8 - x), 8), c2, cv::FILLED);
          x += w + 6;
        }
      }
      break;
    }
  }
  return t;
}

Eigen::Isometry3d restTransform(const ObjectSpec& s) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  if (s.rest == Rest::kUpright || s.shape == Shape::kBall || s.shape == Shape::kHand) return t;
  // Own z -> pose x (the long axis), own y -> pose z (up), own x -> pose y; centred on the origin.
  Eigen::Matrix3d r;
  r.col(0) = Eigen::Vector3d::UnitY();
  r.col(1) = Eigen::Vector3d::UnitZ();
  r.col(2) = Eigen::Vector3d::UnitX();
  t.linear() = r;
  t.translation() = Eigen::Vector3d(-s.size[2] / 2, 0, s.size[1] / 2);
  return t;
}

double reach(const ObjectSpec& spec, double yaw, const Eigen::Vector2d& dir) {
  const Eigen::Isometry3d t = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * restTransform(spec);
  double best = 0;
  for (const Part& p : buildModel(spec))
    for (std::size_t v = 0; v < p.mesh.vertices(); ++v) {
      const Eigen::Vector3d q = t * Eigen::Vector3d(p.mesh.pos[3 * v], p.mesh.pos[3 * v + 1], p.mesh.pos[3 * v + 2]);
      best = std::max(best, q.x() * dir.x() + q.y() * dir.y());
    }
  return best;
}

std::vector<cv::Point2f> footprint(const ObjectSpec& spec, double yaw) {
  const Eigen::Isometry3d t = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * restTransform(spec);
  std::vector<cv::Point2f> pts, hull;
  for (const Part& p : buildModel(spec))
    for (std::size_t v = 0; v < p.mesh.vertices(); ++v) {
      const Eigen::Vector3d q = t * Eigen::Vector3d(p.mesh.pos[3 * v], p.mesh.pos[3 * v + 1], p.mesh.pos[3 * v + 2]);
      pts.emplace_back(float(q.x()), float(q.y()));
    }
  cv::convexHull(pts, hull);
  return hull;
}

namespace {
// Separating-axis test for two convex polygons: they overlap unless an edge normal of either
// separates their projections (touching within 1e-4 mm counts as not overlapping).
bool convexOverlap(const std::vector<cv::Point2f>& a, const std::vector<cv::Point2f>& b) {
  for (const auto* poly : {&a, &b})
    for (std::size_t i = 0; i < poly->size(); ++i) {
      const cv::Point2f e = (*poly)[(i + 1) % poly->size()] - (*poly)[i];
      const cv::Point2f n(-e.y, e.x);
      float amin = 1e30f, amax = -1e30f, bmin = 1e30f, bmax = -1e30f;
      for (const auto& p : a) amin = std::min(amin, n.dot(p)), amax = std::max(amax, n.dot(p));
      for (const auto& p : b) bmin = std::min(bmin, n.dot(p)), bmax = std::max(bmax, n.dot(p));
      const float tol = 1e-4f * std::sqrt(n.dot(n));
      if (amax <= bmin + tol || bmax <= amin + tol) return false;
    }
  return true;
}
}  // namespace

double touchingDistance(const ObjectSpec& a, double yaw_a, const ObjectSpec& b, double yaw_b,
                        const Eigen::Vector2d& dir) {
  // Bisection between overlap (distance 0) and certain separation (the sum of the support
  // functions) on whether the two convex outlines intersect.
  std::vector<cv::Point2f> fa = footprint(a, yaw_a), fb0 = footprint(b, yaw_b);
  // Millimetres, so that float precision is ample.
  for (auto* f : {&fa, &fb0})
    for (auto& p : *f) p *= 1000.f;
  auto overlaps = [&](double d) {
    std::vector<cv::Point2f> fb = fb0;
    for (auto& p : fb) p += cv::Point2f(float(1000 * d * dir.x()), float(1000 * d * dir.y()));
    return convexOverlap(fa, fb);
  };
  double lo = 0, hi = reach(a, yaw_a, dir) + reach(b, yaw_b, -dir) + 1e-3;
  if (!overlaps(lo)) return 0;
  for (int i = 0; i < 40; ++i) {
    const double mid = 0.5 * (lo + hi);
    (overlaps(mid) ? lo : hi) = mid;
  }
  return hi;
}

}  // namespace neurodyn::sim
