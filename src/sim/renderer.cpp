#include "neurodyn/sim/renderer.h"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/osmesa.h>
#include <GL/gl.h>
#include <GL/glext.h>

#include <cmath>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "neurodyn/core/error.h"
#include "neurodyn/sim/mesh.h"

namespace neurodyn::sim {
namespace {

constexpr int kTableTexture = 512;  // [texels] square, tiles seamlessly
const cv::Vec3f kTableSide{0.45f, 0.36f, 0.27f};
const cv::Vec3f kFloor{0.32f, 0.32f, 0.34f};
constexpr double kFloorHalf = 4.0;  // [m]

std::string modelKey(const ObjectSpec& s) {
  std::ostringstream k;
  k.precision(9);
  k << s.name << '|' << int(s.shape) << '|' << s.size.transpose() << '|' << int(s.pattern) << '|' << s.text
    << '|' << int(s.rest) << '|' << int(s.colour[0]) << ',' << int(s.colour[1]) << ',' << int(s.colour[2])
    << '|' << int(s.colour2[0]) << ',' << int(s.colour2[1]) << ',' << int(s.colour2[2]) << '|' << s.mesh
    << '|' << s.mesh_scale << '|' << s.texture_file;
  return k.str();
}

GLuint uploadTexture(const cv::Mat& rgb_top_down, bool repeat) {
  cv::Mat up;
  cv::flip(rgb_top_down, up, 0);  // GL's t = 0 is the first row: the bottom of the picture
  GLuint tex = 0;
  glGenTextures(1, &tex);
  glBindTexture(GL_TEXTURE_2D, tex);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, up.cols, up.rows, 0, GL_RGB, GL_UNSIGNED_BYTE, up.data);
  glGenerateMipmap(GL_TEXTURE_2D);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  const GLint wrap = repeat ? GL_REPEAT : GL_CLAMP_TO_EDGE;
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, wrap);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, wrap);
  return tex;
}

GLuint compile(const Mesh& m) {
  const GLuint list = glGenLists(1);
  glNewList(list, GL_COMPILE);
  glBegin(GL_TRIANGLES);
  for (auto i : m.index) {
    glTexCoord2fv(&m.uv[2 * i]);
    glNormal3fv(&m.normal[3 * i]);
    glVertex3fv(&m.pos[3 * i]);
  }
  glEnd();
  glEndList();
  return list;
}

void quad(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
          const Eigen::Vector3d& d, const Eigen::Vector3d& n) {
  glNormal3dv(n.data());
  glVertex3dv(a.data());
  glVertex3dv(b.data());
  glVertex3dv(c.data());
  glVertex3dv(d.data());
}

void idColour(int id) { glColor3ub(GLubyte(id & 255), GLubyte(id >> 8), 0); }

}  // namespace

struct Renderer::Model {
  struct P {
    GLuint list;
    bool textured;
    cv::Vec3f colour;
  };
  std::vector<P> parts;
  GLuint texture = 0;
  Eigen::Isometry3d rest = Eigen::Isometry3d::Identity();
};

Eigen::Isometry3d tablePose(double x, double y, double yaw, double z) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(x, y, z);
  t.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return t;
}

Renderer::Renderer(const CameraIntrinsics& k) : k_(k) {
  validate(k_);
  OSMesaContext ctx = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, nullptr);
  if (!ctx) throw Error("OSMesa: cannot create a context");
  ctx_ = ctx;
  buffer_.assign(std::size_t(k_.width) * k_.height * 4, 0);
  if (!OSMesaMakeCurrent(ctx, buffer_.data(), GL_UNSIGNED_BYTE, k_.width, k_.height)) {
    OSMesaDestroyContext(ctx);
    throw Error("OSMesa: cannot make the context current");
  }
  OSMesaPixelStore(OSMESA_Y_UP, 0);  // row 0 of buffer_ is the top of the image
}

Renderer::~Renderer() {
  if (ctx_) OSMesaDestroyContext(static_cast<OSMesaContext>(ctx_));
}

const Renderer::Model& Renderer::model(const ObjectSpec& spec) {
  const std::string key = modelKey(spec);
  auto it = models_.find(key);
  if (it != models_.end()) return *it->second;
  auto m = std::make_unique<Model>();
  for (const Part& p : buildModel(spec)) m->parts.push_back({compile(p.mesh), p.textured, p.colour});
  m->texture = uploadTexture(makeTexture(spec), false);
  m->rest = restTransform(spec);
  return *(models_[key] = std::move(m));
}

unsigned Renderer::tableTexture(const TableParams& table) {
  if (table_texture_) return table_texture_;
  // Wood-like grain: periodic in both directions (integer frequencies), so that it tiles.
  const int N = kTableTexture;
  cv::Mat t(N, N, CV_8UC3);
  for (int y = 0; y < N; ++y)
    for (int x = 0; x < N; ++x) {
      const double u = double(x) / N, v = double(y) / N;
      const double grain = std::sin(2 * M_PI * (22 * v + 0.15 * std::sin(2 * M_PI * (2 * u + v)) +
                                                0.12 * std::sin(2 * M_PI * 7 * u)));
      double f = 1.0 + 0.04 * grain + 0.03 * std::sin(2 * M_PI * 3 * u);
      if (y % (N / 4) < 2) f = 0.8;  // a seam between planks
      for (int c = 0; c < 3; ++c)
        t.at<cv::Vec3b>(y, x)[c] = cv::saturate_cast<unsigned char>(table.colour[c] * f);
    }
  return table_texture_ = uploadTexture(t, true);
}

void Renderer::drawScene(const Scene& scene, bool ids) {
  const TableParams& tb = scene.table;
  const double L = tb.length_x / 2, W = tb.width_y / 2;
  using V = Eigen::Vector3d;
  // Table top (textured), its sides, the floor.
  if (!ids) {
    glEnable(GL_TEXTURE_2D);
    glBindTexture(GL_TEXTURE_2D, tableTexture(tb));
    glColor3f(1, 1, 1);
  } else {
    idColour(0);
  }
  const double p = tb.texture_period;
  glBegin(GL_QUADS);
  glNormal3d(0, 0, 1);
  glTexCoord2d(-L / p, -W / p); glVertex3d(-L, -W, 0);
  glTexCoord2d(L / p, -W / p); glVertex3d(L, -W, 0);
  glTexCoord2d(L / p, W / p); glVertex3d(L, W, 0);
  glTexCoord2d(-L / p, W / p); glVertex3d(-L, W, 0);
  glEnd();
  glDisable(GL_TEXTURE_2D);
  const double t = -tb.thickness;
  if (!ids) glColor3fv(&kTableSide[0]);
  glBegin(GL_QUADS);
  quad(V(L, -W, t), V(L, W, t), V(L, W, 0), V(L, -W, 0), V(1, 0, 0));
  quad(V(-L, W, t), V(-L, -W, t), V(-L, -W, 0), V(-L, W, 0), V(-1, 0, 0));
  quad(V(L, W, t), V(-L, W, t), V(-L, W, 0), V(L, W, 0), V(0, 1, 0));
  quad(V(-L, -W, t), V(L, -W, t), V(L, -W, 0), V(-L, -W, 0), V(0, -1, 0));
  if (!ids) glColor3fv(&kFloor[0]);
  const double F = kFloorHalf, z = tb.floor_z;
  quad(V(-F, -F, z), V(F, -F, z), V(F, F, z), V(-F, F, z), V(0, 0, 1));
  glEnd();

  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const Placement& o = scene.objects[i];
    const Model& m = model(o.spec);
    glPushMatrix();
    const Eigen::Matrix4d mt = (o.workspace_T_object * m.rest).matrix();
    glMultMatrixd(mt.data());
    if (ids) idColour(int(i) + 1);
    for (const auto& part : m.parts) {
      if (!ids) {
        if (part.textured) {
          glEnable(GL_TEXTURE_2D);
          glBindTexture(GL_TEXTURE_2D, m.texture);
          glColor3f(1, 1, 1);
        } else {
          glDisable(GL_TEXTURE_2D);
          glColor3fv(&part.colour[0]);
        }
      }
      glCallList(part.list);
    }
    glDisable(GL_TEXTURE_2D);
    glPopMatrix();
  }
}

Frame Renderer::render(const Scene& scene, const Eigen::Isometry3d& workspace_T_optical, int outputs) {
  if (scene.objects.size() > 65534) throw Error("renderer: at most 65534 objects");
  auto* ctx = static_cast<OSMesaContext>(ctx_);
  if (!OSMesaMakeCurrent(ctx, buffer_.data(), GL_UNSIGNED_BYTE, k_.width, k_.height))
    throw Error("OSMesa: cannot make the context current");
  const int W = k_.width, H = k_.height;
  glViewport(0, 0, W, H);
  glDisable(GL_DITHER);
  glDisable(GL_BLEND);
  glDisable(GL_CULL_FACE);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glEnable(GL_NORMALIZE);
  glMatrixMode(GL_PROJECTION);
  const auto P = glProjection(k_);
  glLoadMatrixf(P.data());
  glMatrixMode(GL_MODELVIEW);
  const Eigen::Isometry3d view = opticalToGlEye() * workspace_T_optical.inverse();
  const Eigen::Matrix4d vm = view.matrix();
  glLoadMatrixd(vm.data());

  Frame f;
  const auto& bg = scene.light.background;
  if (outputs & (kColour | kDepth)) {
    glClearColor(bg[0] / 255.f, bg[1] / 255.f, bg[2] / 255.f, 1.f);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glEnable(GL_LIGHTING);
    glEnable(GL_LIGHT0);
    glEnable(GL_COLOR_MATERIAL);
    glColorMaterial(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE);
    glLightModeli(GL_LIGHT_MODEL_TWO_SIDE, GL_TRUE);
    const float zero[4] = {0, 0, 0, 1};
    glLightModelfv(GL_LIGHT_MODEL_AMBIENT, zero);
    const Eigen::Vector3d d = scene.light.direction.normalized();
    const float pos[4] = {float(d.x()), float(d.y()), float(d.z()), 0.f};  // directional
    const float a = float(scene.light.ambient), df = float(scene.light.diffuse);
    const float amb[4] = {a, a, a, 1}, dif[4] = {df, df, df, 1};
    glLightfv(GL_LIGHT0, GL_POSITION, pos);
    glLightfv(GL_LIGHT0, GL_AMBIENT, amb);
    glLightfv(GL_LIGHT0, GL_DIFFUSE, dif);
    glLightfv(GL_LIGHT0, GL_SPECULAR, zero);
    glShadeModel(GL_SMOOTH);
    glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_MODULATE);
    drawScene(scene, false);
    glFinish();
    if (outputs & kColour) {
      cv::Mat rgba(H, W, CV_8UC4, buffer_.data());
      cv::cvtColor(rgba, f.bgr, cv::COLOR_RGBA2BGR);
    }
    if (outputs & kDepth) {
      cv::Mat d_up(H, W, CV_32F);
      glPixelStorei(GL_PACK_ALIGNMENT, 1);
      glReadPixels(0, 0, W, H, GL_DEPTH_COMPONENT, GL_FLOAT, d_up.data);
      cv::Mat d_down;
      cv::flip(d_up, d_down, 0);  // glReadPixels' first row is the bottom of the image
      f.depth.create(H, W, CV_32F);
      for (int y = 0; y < H; ++y) {
        const float* s = d_down.ptr<float>(y);
        float* o = f.depth.ptr<float>(y);
        for (int x = 0; x < W; ++x) o[x] = s[x] >= 1.0f ? 0.f : float(depthFromBuffer(k_, s[x]));
      }
    }
  }
  if (outputs & kIds) {
    glClearColor(0, 0, 0, 1);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glDisable(GL_LIGHTING);
    glDisable(GL_TEXTURE_2D);
    glShadeModel(GL_FLAT);
    drawScene(scene, true);
    glFinish();
    f.ids.create(H, W, CV_16U);
    for (int y = 0; y < H; ++y) {
      const unsigned char* s = buffer_.data() + std::size_t(y) * W * 4;
      auto* o = f.ids.ptr<std::uint16_t>(y);
      for (int x = 0; x < W; ++x) o[x] = std::uint16_t(s[4 * x] | (s[4 * x + 1] << 8));
    }
  }
  return f;
}

cv::Point2d Renderer::project(const Eigen::Isometry3d& workspace_T_optical, const Eigen::Vector3d& p) const {
  return sim::project(k_, workspace_T_optical.inverse() * p);
}

cv::Point2d maskCentroid(const cv::Mat& ids, int index, int* pixels) {
  double sx = 0, sy = 0;
  long n = 0;
  const auto id = std::uint16_t(index + 1);
  for (int y = 0; y < ids.rows; ++y) {
    const auto* r = ids.ptr<std::uint16_t>(y);
    for (int x = 0; x < ids.cols; ++x)
      if (r[x] == id) {
        sx += x;
        sy += y;
        ++n;
      }
  }
  if (pixels) *pixels = int(n);
  return n ? cv::Point2d(sx / n, sy / n) : cv::Point2d(-1, -1);
}

}  // namespace neurodyn::sim
