#include "neurodyn/sim/mesh.h"

#include <cmath>

namespace neurodyn::sim {
namespace {

constexpr int kRoundSegments = 48;     // around a can, a bottle, a mug
constexpr int kSphereRings = 24;       // along a ball's profile
constexpr double kCreaseCos = 0.7;     // profile normals are averaged below ~45 degrees of bend
const cv::Vec3f kMetal{0.78f, 0.78f, 0.80f};

void addVertex(Mesh& m, const cv::Vec3d& p, const cv::Vec3d& n, double u, double v) {
  m.pos.insert(m.pos.end(), {float(p[0]), float(p[1]), float(p[2])});
  const cv::Vec3d nn = n * (1.0 / std::max(1e-12, cv::norm(n)));
  m.normal.insert(m.normal.end(), {float(nn[0]), float(nn[1]), float(nn[2])});
  m.uv.insert(m.uv.end(), {float(u), float(v)});
}

// A quad p0 p1 p2 p3, counter-clockwise seen from outside, p0 at texture (0, 0).
void addQuad(Mesh& m, const cv::Vec3d& p0, const cv::Vec3d& p1, const cv::Vec3d& p2,
             const cv::Vec3d& p3) {
  const cv::Vec3d n = (p1 - p0).cross(p3 - p0);
  const auto b = static_cast<std::uint32_t>(m.vertices());
  addVertex(m, p0, n, 0, 0);
  addVertex(m, p1, n, 1, 0);
  addVertex(m, p2, n, 1, 1);
  addVertex(m, p3, n, 0, 1);
  m.index.insert(m.index.end(), {b, b + 1, b + 2, b, b + 2, b + 3});
}

Part part(Mesh mesh, bool textured, cv::Vec3f colour = {1, 1, 1}) {
  Part p;
  p.mesh = std::move(mesh);
  p.textured = textured;
  p.colour = colour;
  return p;
}

cv::Vec3f rgb(const cv::Vec3b& c) { return {c[0] / 255.f, c[1] / 255.f, c[2] / 255.f}; }

void append(Mesh& into, const Mesh& m) {
  const auto b = static_cast<std::uint32_t>(into.vertices());
  into.pos.insert(into.pos.end(), m.pos.begin(), m.pos.end());
  into.normal.insert(into.normal.end(), m.normal.begin(), m.normal.end());
  into.uv.insert(into.uv.end(), m.uv.begin(), m.uv.end());
  for (auto i : m.index) into.index.push_back(b + i);
}

// A tube of radius r along the arc of radius R about (cx, cz) in the x-z plane, angles a0..a1.
Mesh arcTube(double cx, double cz, double R, double r, double a0, double a1, int n_arc, int n_tube) {
  Mesh m;
  for (int i = 0; i <= n_arc; ++i) {
    const double a = a0 + (a1 - a0) * i / n_arc;
    const cv::Vec3d c(cx + R * std::cos(a), 0, cz + R * std::sin(a));
    const cv::Vec3d radial(std::cos(a), 0, std::sin(a)), side(0, 1, 0);
    for (int j = 0; j <= n_tube; ++j) {
      const double b = 2 * M_PI * j / n_tube;
      const cv::Vec3d n = radial * std::cos(b) + side * std::sin(b);
      addVertex(m, c + n * r, n, double(i) / n_arc, double(j) / n_tube);
    }
  }
  const std::uint32_t w = n_tube + 1;
  for (int i = 0; i < n_arc; ++i)
    for (int j = 0; j < n_tube; ++j) {
      const std::uint32_t a = i * w + j, b = (i + 1) * w + j;
      m.index.insert(m.index.end(), {a, a + 1, b + 1, a, b + 1, b});
    }
  return m;
}

}  // namespace

Mesh lathe(const std::vector<cv::Point2d>& profile, int segments) {
  Mesh m;
  const std::size_t n = profile.size();
  std::vector<cv::Point2d> seg_normal(n - 1);
  std::vector<double> arc(n, 0.0);
  for (std::size_t j = 0; j + 1 < n; ++j) {
    const cv::Point2d t = profile[j + 1] - profile[j];
    const double len = std::max(1e-12, std::hypot(t.x, t.y));
    seg_normal[j] = {t.y / len, -t.x / len};  // outward for a profile running up the outside
    arc[j + 1] = arc[j] + len;
  }
  for (std::size_t j = 0; j + 1 < n; ++j) {
    // The normals at both ends of segment j: averaged with the neighbour unless there is a crease.
    cv::Point2d ends[2];
    for (int e = 0; e < 2; ++e) {
      const std::size_t k = e == 0 ? j - 1 : j + 1;  // neighbouring segment
      cv::Point2d nrm = seg_normal[j];
      const bool has = e == 0 ? j > 0 : j + 2 < n;
      if (has && seg_normal[j].dot(seg_normal[k]) > kCreaseCos) nrm += seg_normal[k];
      ends[e] = nrm;
    }
    const auto base = static_cast<std::uint32_t>(m.vertices());
    for (int e = 0; e < 2; ++e) {
      const cv::Point2d& p = profile[j + e];
      for (int s = 0; s <= segments; ++s) {
        const double phi = 2 * M_PI * s / segments, c = std::cos(phi), sn = std::sin(phi);
        addVertex(m, {p.x * c, p.x * sn, p.y}, {ends[e].x * c, ends[e].x * sn, ends[e].y},
                  double(s) / segments, arc[j + e] / arc[n - 1]);
      }
    }
    const std::uint32_t w = segments + 1;
    for (int s = 0; s < segments; ++s) {
      const std::uint32_t a = base + s, b = base + s + 1, c = base + w + s + 1, d = base + w + s;
      m.index.insert(m.index.end(), {a, b, c, a, c, d});
    }
  }
  return m;
}

Mesh box(double x0, double y0, double z0, double x1, double y1, double z1) {
  Mesh m;
  using V = cv::Vec3d;
  addQuad(m, V(x1, y0, z0), V(x1, y1, z0), V(x1, y1, z1), V(x1, y0, z1));  // +x
  addQuad(m, V(x0, y1, z0), V(x0, y0, z0), V(x0, y0, z1), V(x0, y1, z1));  // -x
  addQuad(m, V(x1, y1, z0), V(x0, y1, z0), V(x0, y1, z1), V(x1, y1, z1));  // +y
  addQuad(m, V(x0, y0, z0), V(x1, y0, z0), V(x1, y0, z1), V(x0, y0, z1));  // -y
  addQuad(m, V(x0, y0, z1), V(x1, y0, z1), V(x1, y1, z1), V(x0, y1, z1));  // top
  addQuad(m, V(x0, y1, z0), V(x1, y1, z0), V(x1, y0, z0), V(x0, y0, z0));  // bottom
  return m;
}

std::vector<Part> buildModel(const ObjectSpec& s) {
  const double R = s.size[0] / 2, h = s.size[2];
  const cv::Vec3f c1 = rgb(s.colour), c2 = rgb(s.colour2);
  const int N = kRoundSegments;
  std::vector<Part> parts;
  switch (s.shape) {
    case Shape::kBox:
      parts.push_back(part(box(-s.size[0] / 2, -s.size[1] / 2, 0, s.size[0] / 2, s.size[1] / 2, h), true));
      break;
    case Shape::kCylinder:
      parts.push_back(part(lathe({{R, 0}, {R, h}}, N), true));
      parts.push_back(part(lathe({{R, h}, {0.88 * R, h}, {0.86 * R, h - 0.004}, {0, h - 0.004}}, N), false, kMetal));
      parts.push_back(part(lathe({{0, 0}, {R, 0}}, N), false, kMetal));
      break;
    case Shape::kBottle:
      parts.push_back(part(lathe({{R, 0}, {R, 0.62 * h}}, N), true));
      parts.push_back(part(lathe({{R, 0.62 * h}, {0.95 * R, 0.70 * h}, {0.72 * R, 0.78 * h},
                                  {0.42 * R, 0.84 * h}, {0.38 * R, 0.90 * h}}, N), false, c1));
      parts.push_back(part(lathe({{0.44 * R, 0.90 * h}, {0.44 * R, h}, {0, h}}, N), false, c2));
      parts.push_back(part(lathe({{0, 0}, {R, 0}}, N), false, c1));
      break;
    case Shape::kMug: {
      parts.push_back(part(lathe({{R, 0}, {R, h}}, N), true));
      parts.push_back(part(lathe({{R, h}, {0.9 * R, h}, {0.9 * R, 0.08 * h}, {0, 0.08 * h}}, N), false, c1 * 0.9f));
      parts.push_back(part(lathe({{0, 0}, {R, 0}}, N), false, c1));
      const double hr = 0.32 * h, tube = std::max(0.006, 0.05 * h);
      parts.push_back(part(arcTube(R - 0.3 * hr, 0.5 * h, hr, tube, -M_PI / 2, M_PI / 2, 16, 10), false, c1));
      break;
    }
    case Shape::kBall: {
      std::vector<cv::Point2d> prof;
      for (int i = 0; i <= kSphereRings; ++i) {
        const double t = M_PI * i / kSphereRings;
        prof.emplace_back(R * std::sin(t), R - R * std::cos(t));
      }
      parts.push_back(part(lathe(prof, N), true));
      break;
    }
    case Shape::kCone:
      parts.push_back(part(lathe({{R, 0}, {0.5 * R, 0.5 * h}, {0.04 * R, h}, {0, h}}, N), true));
      parts.push_back(part(lathe({{0, 0}, {R, 0}}, N), false, c2));
      break;
    case Shape::kMesh:
      return loadMeshFile(s.mesh, s.mesh_scale, c1);
    case Shape::kHand: {
      // Forearm, palm, four fingers and a thumb, pointing along +x; the fingertips at x = 0.11.
      Mesh m = box(-0.30, -0.032, 0.0, -0.05, 0.032, 0.035);
      append(m, box(-0.05, -0.042, 0.0, 0.04, 0.042, 0.026));
      for (int f = 0; f < 4; ++f) {
        const double y0 = -0.042 + f * 0.0215, len = f == 0 || f == 3 ? 0.055 : 0.07;
        append(m, box(0.04, y0, 0.004, 0.04 + len, y0 + 0.0175, 0.022));
      }
      append(m, box(-0.01, 0.042, 0.004, 0.035, 0.062, 0.02));
      parts.push_back(part(std::move(m), false, c1));
      break;
    }
  }
  return parts;
}

}  // namespace neurodyn::sim
