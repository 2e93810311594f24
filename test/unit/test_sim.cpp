// The renderer agrees with image_geometry, is deterministic, and its masks match its colour image.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <image_geometry/pinhole_camera_model.h>
#include <sensor_msgs/CameraInfo.h>

#include "neurodyn/core/error.h"
#include "neurodyn/sim/mesh.h"
#include "neurodyn/sim/renderer.h"

using namespace neurodyn::sim;

namespace {

const std::string kCatalogue = std::string(NEURODYN_SOURCE_DIR) + "/config/objects.yaml";

// A camera whose optical frame sits at `eye` and looks at `target` (x right, y down, z forward).
Eigen::Isometry3d lookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized(), y = z.cross(x);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() << x, y, z;
  t.translation() = eye;
  return t;
}

sensor_msgs::CameraInfo cameraInfo(const CameraIntrinsics& k) {
  sensor_msgs::CameraInfo ci;
  ci.width = k.width;
  ci.height = k.height;
  ci.distortion_model = "plumb_bob";
  ci.D.assign(5, 0.0);
  ci.K = {k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1};
  ci.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  ci.P = {k.fx, 0, k.cx, 0, 0, k.fy, k.cy, 0, 0, 0, 1, 0};
  return ci;
}

constexpr double kMarkerDiameter = 0.03, kMarkerHeight = 0.001;  // [m]

// A flat square tile on the table (its top is what the camera sees).
ObjectSpec marker() {
  ObjectSpec m;
  m.name = "marker";
  m.shape = Shape::kBox;
  m.size = {kMarkerDiameter, kMarkerDiameter, kMarkerHeight};
  m.colour = {255, 0, 255};
  return m;
}

// An unusual camera, so that a swapped fx / fy or an off-by-half principal point shows.
CameraIntrinsics oddCamera() {
  CameraIntrinsics k;
  k.width = 560;
  k.height = 420;
  k.fx = 510.0;
  k.fy = 540.0;
  k.cx = 270.3;
  k.cy = 215.8;
  return k;
}

Scene fiveObjects(const Catalogue& cat) {
  Scene s;
  const char* names[] = {"cereal_box", "cola_can", "red_mug", "water_bottle", "tennis_ball"};
  for (int i = 0; i < 5; ++i)
    s.objects.push_back({names[i], cat.find(names[i]), tablePose(-0.1 + 0.06 * i, -0.25 + 0.12 * i, 0.4 * i)});
  return s;
}

}  // namespace

TEST(SimCamera, ProjectionMatchesImageGeometryWithinHalfAPixel) {
  const CameraIntrinsics k = oddCamera();
  image_geometry::PinholeCameraModel model;
  model.fromCameraInfo(cameraInfo(k));
  Renderer r(k);
  const Eigen::Isometry3d cam = lookAt({-0.5, 0.05, 0.7}, {0.05, 0.02, 0});
  double worst = 0;
  int tested = 0;
  for (double x : {-0.15, 0.0, 0.12, 0.25})
    for (double y : {-0.25, -0.05, 0.1, 0.3}) {
      Scene s;
      s.objects.push_back({"marker", marker(), tablePose(x, y, 0)});
      const Frame f = r.render(s, cam, kIds | kDepth);
      int n = 0;
      const cv::Point2d c = maskCentroid(f.ids, 0, &n);
      // What image_geometry predicts: the area centroid of the marker's top square, each corner
      // projected by project3dToPixel (under perspective this differs from the projected centre by
      // up to a few tenths of a pixel, so the centre alone would not do for a half-pixel test).
      std::vector<cv::Point2f> poly;
      for (const Part& part : buildModel(marker()))
        for (std::size_t v = 0; v < part.mesh.vertices(); ++v) {
          if (part.mesh.pos[3 * v + 2] < kMarkerHeight * 0.99 || part.mesh.normal[3 * v + 2] < 0.99) continue;
          const double px = part.mesh.pos[3 * v], py = part.mesh.pos[3 * v + 1];
          const Eigen::Vector3d q = cam.inverse() * Eigen::Vector3d(x + px, y + py, kMarkerHeight);
          const cv::Point2d pix = model.project3dToPixel(cv::Point3d(q.x(), q.y(), q.z()));
          poly.emplace_back(float(pix.x), float(pix.y));
        }
      std::vector<cv::Point2f> hull;
      cv::convexHull(poly, hull);
      const cv::Moments mo = cv::moments(hull);
      const cv::Point2d want(mo.m10 / mo.m00, mo.m01 / mo.m00);
      const Eigen::Vector3d p_opt = cam.inverse() * Eigen::Vector3d(x, y, kMarkerHeight);
      if (want.x < 10 || want.y < 10 || want.x > k.width - 10 || want.y > k.height - 10) continue;
      ASSERT_GT(n, 20) << "marker at " << x << ", " << y << " not visible";
      const double err = std::hypot(c.x - want.x, c.y - want.y);
      EXPECT_LT(err, 0.5) << "marker at " << x << ", " << y << ": rendered " << c << ", predicted " << want;
      worst = std::max(worst, err);
      ++tested;
      // The library's own projection is the same formula.
      const cv::Point2d own = r.project(cam, Eigen::Vector3d(x, y, kMarkerHeight));
      const cv::Point2d ig = model.project3dToPixel(cv::Point3d(p_opt.x(), p_opt.y(), p_opt.z()));
      EXPECT_NEAR(own.x, ig.x, 1e-9);
      EXPECT_NEAR(own.y, ig.y, 1e-9);
      // Depth at a pixel on the marker is where that pixel's ray meets the marker's top plane.
      const int pu = int(std::lround(want.x)), pv = int(std::lround(want.y));
      const Eigen::Vector3d ray = cam.linear() * Eigen::Vector3d((pu - k.cx) / k.fx, (pv - k.cy) / k.fy, 1.0);
      const double depth = (kMarkerHeight - cam.translation().z()) / ray.z();
      EXPECT_NEAR(f.depth.at<float>(pv, pu), depth, 1e-4);
    }
  EXPECT_GE(tested, 12);
  RecordProperty("worst_error_px", std::to_string(worst));
  std::printf("worst marker error: %.3f px over %d points\n", worst, tested);
}

TEST(SimRenderer, IdenticalScenesGiveIdenticalImages) {
  const Catalogue cat = loadCatalogue(kCatalogue);
  const Scene s = fiveObjects(cat);
  const Eigen::Isometry3d cam = lookAt({-0.45, 0, 0.75}, {0.05, 0, 0});
  Frame a, b, c;
  {
    Renderer r(CameraIntrinsics{});
    a = r.render(s, cam);
    b = r.render(s, cam);
  }
  Renderer r2(CameraIntrinsics{});
  c = r2.render(s, cam);
  for (const Frame* f : {&b, &c}) {
    EXPECT_EQ(cv::norm(a.bgr, f->bgr, cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(a.ids, f->ids, cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(a.depth, f->depth, cv::NORM_INF), 0.0);
  }
  // And a moved object does change the image (the comparison can fail).
  Scene moved = s;
  moved.objects[1].workspace_T_object = tablePose(0.0, 0.0, 0.1);
  const Frame m = r2.render(moved, cam);
  EXPECT_GT(cv::norm(a.bgr, m.bgr, cv::NORM_L1), 1000.0);
}

TEST(SimRenderer, MaskIsWhereTheObjectChangesTheColourImage) {
  const Catalogue cat = loadCatalogue(kCatalogue);
  const Scene s = fiveObjects(cat);
  const Eigen::Isometry3d cam = lookAt({-0.45, 0, 0.75}, {0.05, 0, 0});
  Renderer r(CameraIntrinsics{});
  const Frame full = r.render(s, cam);
  for (std::size_t i = 0; i < s.objects.size(); ++i) {
    Scene without = s;
    without.objects.erase(without.objects.begin() + long(i));
    const Frame w = r.render(without, cam, kColour);
    cv::Mat diff;
    cv::absdiff(full.bgr, w.bgr, diff);
    cv::Mat changed;
    cv::transform(diff, changed, cv::Matx13f(1, 1, 1));
    changed = changed > 0;
    const cv::Mat mask = full.ids == std::uint16_t(i + 1);
    const int in_mask = cv::countNonZero(mask);
    ASSERT_GT(in_mask, 100) << s.objects[i].name;
    // Nothing outside the mask changes (no shadows, no blending): exact.
    EXPECT_EQ(cv::countNonZero(changed & ~mask), 0) << s.objects[i].name;
    // Inside the mask almost every pixel changes (it may match the table by chance).
    EXPECT_GT(cv::countNonZero(changed & mask), 0.97 * in_mask) << s.objects[i].name;
  }
}

TEST(SimCatalogue, ThirtyDistinctObjects) {
  const Catalogue cat = loadCatalogue(kCatalogue);
  std::set<std::string> names;
  std::set<int> shapes;
  int n = 0;
  for (const auto& o : cat.objects) {
    if (o.name == "hand") continue;
    ++n;
    names.insert(o.name);
    shapes.insert(int(o.shape));
  }
  EXPECT_GE(n, 30);
  EXPECT_EQ(int(names.size()), n);
  EXPECT_GE(shapes.size(), 6u);
  // No two objects look alike: shape, colours and pattern differ somewhere.
  for (std::size_t i = 0; i < cat.objects.size(); ++i)
    for (std::size_t j = i + 1; j < cat.objects.size(); ++j) {
      const auto &a = cat.objects[i], &b = cat.objects[j];
      const bool same = a.shape == b.shape && a.pattern == b.pattern &&
                        cv::norm(cv::Vec3d(a.colour) - cv::Vec3d(b.colour)) < 40 &&
                        cv::norm(cv::Vec3d(a.colour2) - cv::Vec3d(b.colour2)) < 40;
      EXPECT_FALSE(same) << a.name << " and " << b.name;
    }
  EXPECT_THROW(parseCatalogue("objects:\n  - {name: a, shape: box, size: [0.1, 0.1, 0.1], colr: [1, 2, 3]}\n", "t"),
               neurodyn::Error);
  EXPECT_THROW(parseCatalogue("objects:\n  - {name: a, shape: torus, size: [0.1, 0.1]}\n", "t"), neurodyn::Error);
  EXPECT_THROW(cat.find("no_such_thing"), neurodyn::Error);
}

TEST(SimCatalogue, ReachIsTheSupportFunction) {
  ObjectSpec b;
  b.shape = Shape::kBox;
  b.size = {0.2, 0.1, 0.05};
  EXPECT_NEAR(reach(b, 0, {1, 0}), 0.1, 1e-6);
  EXPECT_NEAR(reach(b, 0, {0, 1}), 0.05, 1e-6);
  EXPECT_NEAR(reach(b, M_PI / 2, {0, 1}), 0.1, 1e-6);
}

TEST(SimCatalogue, MeshFilesLoadThroughAssimpWithTheirTexture) {
  // A 100 x 100 x 50 mm box as an OBJ in millimetres, its top textured half red, half green.
  const std::string dir = testing::TempDir() + "/neurodyn_mesh";
  std::filesystem::create_directories(dir);
  cv::Mat tex(64, 64, CV_8UC3, cv::Scalar(0, 0, 255));  // BGR: red
  tex(cv::Rect(32, 0, 32, 64)).setTo(cv::Scalar(0, 255, 0));
  cv::imwrite(dir + "/tex.png", tex);
  std::ofstream(dir + "/box.mtl") << "newmtl m\nKd 1 1 1\nmap_Kd tex.png\n";
  std::ofstream obj(dir + "/box.obj");
  obj << "mtllib box.mtl\nusemtl m\n";
  for (double z : {0.0, 50.0})
    for (auto xy : {std::pair{-50, -50}, {50, -50}, {50, 50}, {-50, 50}})
      obj << "v " << xy.first << ' ' << xy.second << ' ' << z << '\n';
  obj << "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n";
  obj << "f 5/1 6/2 7/3 8/4\nf 1/1 4/4 3/3 2/2\nf 1/1 2/2 6/2 5/1\nf 2/1 3/2 7/2 6/1\nf 3/1 4/2 8/2 7/1\nf 4/1 1/2 5/2 8/1\n";
  obj.close();
  std::ofstream(dir + "/cat.yaml") << "objects:\n  - {name: meshbox, shape: mesh, mesh: box.obj, scale: 0.001}\n";
  const Catalogue cat = loadCatalogue(dir + "/cat.yaml");
  const ObjectSpec& m = cat.find("meshbox");
  EXPECT_NEAR(m.size.x(), 0.1, 1e-6);
  EXPECT_NEAR(m.size.z(), 0.05, 1e-6);
  EXPECT_NE(m.texture_file.find("tex.png"), std::string::npos);
  Scene s;
  s.objects.push_back({"meshbox", m, tablePose(0, 0, 0)});
  Renderer r(CameraIntrinsics{});
  const Frame f = r.render(s, lookAt({-0.3, 0, 0.6}, {0, 0, 0}));
  const cv::Mat mask = f.ids == 1;
  ASSERT_GT(cv::countNonZero(mask), 1000);
  // Both texture colours show on the object (lit, so not pure): red-dominant and green-dominant pixels.
  int red = 0, green = 0;
  for (int y = 0; y < f.bgr.rows; ++y)
    for (int x = 0; x < f.bgr.cols; ++x) {
      if (!mask.at<unsigned char>(y, x)) continue;
      const cv::Vec3b c = f.bgr.at<cv::Vec3b>(y, x);
      red += c[2] > 2 * c[1] + 20 && c[2] > 2 * c[0] + 20;
      green += c[1] > 2 * c[2] + 20 && c[1] > 2 * c[0] + 20;
    }
  EXPECT_GT(red, 300);
  EXPECT_GT(green, 300);
  EXPECT_THROW(parseCatalogue("objects:\n  - {name: x, shape: mesh, mesh: /no/such.obj}\n", "t"), neurodyn::Error);
}

// Each catalogue object's turn symmetry as judged from its model: what a half or quarter turn, or
// any turn, leaves unchanged in the shape as it lies on the table.
TEST(SimCatalogue, EveryObjectStatesItsTurnSymmetry) {
  const Catalogue cat = loadCatalogue(kCatalogue);
  const std::map<std::string, int> judged = {
      {"cereal_box", 2},  {"tea_box", 2},     {"tissue_box", 2},   {"book_red", 2},
      {"book_blue", 2},   {"chess_box", 4},   {"soap_bar", 2},     {"juice_carton", 2},
      {"pizza_box", 4},   {"dice_block", 4},  {"cola_can", 2},     {"lemon_can", 2},
      {"tuna_can", 0},    {"soup_can", 2},    {"coffee_tin", 2},   {"chips_tube", 2},
      {"candle", 2},      {"water_bottle", 1}, {"wine_bottle", 1}, {"ketchup", 1},
      {"shampoo", 1},     {"milk_bottle", 1}, {"red_mug", 1},      {"blue_mug", 1},
      {"white_mug", 1},   {"tennis_ball", 0}, {"soccer_ball", 0},  {"orange", 0},
      {"traffic_cone", 1}, {"party_hat", 1},  {"glue_stick", 2},   {"sponge", 2},
      {"hand", 1}};
  ASSERT_EQ(cat.objects.size(), judged.size());
  for (const auto& o : cat.objects) {
    ASSERT_TRUE(judged.count(o.name)) << o.name;
    EXPECT_EQ(o.symmetry, judged.at(o.name)) << o.name;
  }
  // A half-turn symmetric box: its outline on the table turned by half a circle is the same.
  const ObjectSpec& box = cat.find("cereal_box");
  // The farthest any corner of one outline lies from the other's corners [m].
  auto apart = [](const std::vector<cv::Point2f>& a, const std::vector<cv::Point2f>& b) {
    double worst = 0;
    for (const auto& p : a) {
      double nearest = 1e9;
      for (const auto& q : b) nearest = std::min(nearest, double(cv::norm(p - q)));
      worst = std::max(worst, nearest);
    }
    return worst;
  };
  const auto f0 = footprint(box, 0.3), f180 = footprint(box, 0.3 + M_PI), f90 = footprint(box, 0.3 + M_PI / 2);
  EXPECT_LT(apart(f0, f180), 1e-5);
  EXPECT_GT(apart(f0, f90), 0.03);
  const ObjectSpec& mug = cat.find("red_mug");
  EXPECT_GT(apart(footprint(mug, 0.3), footprint(mug, 0.3 + M_PI)), 0.01);  // the handle
  // The catalogue may state it; a bad value is refused.
  const std::string ball = "objects:\n  - {name: a, shape: ball, size: [0.1]";
  EXPECT_EQ(parseCatalogue(ball + "}\n", "t").objects[0].symmetry, 0);
  EXPECT_EQ(parseCatalogue(ball + ", symmetry: 1}\n", "t").objects[0].symmetry, 1);
  EXPECT_EQ(parseCatalogue("objects:\n  - {name: a, shape: box, size: [0.1, 0.1, 0.2]}\n", "t").objects[0].symmetry, 4);
  EXPECT_EQ(parseCatalogue("objects:\n  - {name: a, shape: box, size: [0.1, 0.2, 0.1], rest: side}\n", "t")
                .objects[0].symmetry, 4);
  EXPECT_THROW(parseCatalogue(ball + ", symmetry: -1}\n", "t"), neurodyn::Error);
  EXPECT_THROW(parseCatalogue(ball + ", symmetry: 400}\n", "t"), neurodyn::Error);
  EXPECT_THROW(parseCatalogue(ball + ", symmetry: half}\n", "t"), neurodyn::Error);
}
