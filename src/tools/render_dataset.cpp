// render_dataset: renders a test set of the simulated workspace and writes a manifest in the evaluate
// tool's format (split,image,label,x,y,angle,scale,symmetry; see include/neurodyn/core/manifest.h).
//
//   rosrun neurodyn render_dataset --protocol robot9|pairs|clutter9 --out DIR [--objects N] [--seed S]
//                  [--pairs N] [--f PX] [--width W] [--height H] [--catalogue FILE] [--urdf FILE]
//                  [--view camera|table] [--mm-per-px MM] [--table-width M] [--table-height M]
//
// --view table writes the table-rectified views (neurodyn/core/table_view.h: a top-down picture of the
//   table at --mm-per-px, default 2, of --table-width x --table-height m, default 0.96 x 0.72, centred
//   on the table point on the optical axis, up along the robot's forward direction) instead of the
//   camera's images; positions and angles are then those in that view.
// Beside the manifest, for the metric figures (table_pose_eval): table.csv (per row of the manifest:
//   the object's foot on the table [m] and its yaw [deg]), camera.yaml (K, the camera's pose over the
//   table, the view) and depth/<image>.png (the camera's registered depth, 16-bit mm); with --view
//   table also seen.png (255 where the camera sees the view, for evaluate --seen).
//
// The camera is the robot's head camera (URDF), turned by lookAt onto the table point kCentre.
// robot9 (paper III-A): every object is learned from one view, alone, at kCentre in its canonical
//   orientation (long axis pointing up in the image); it is tested at 3 other places x 3 in-plane
//   turns (kTestPlaces x kTestYawsDeg): 9 tests per object, 270 for 30 objects.
// pairs (paper III-C): the same training views; each test shows two objects touching (the second
//   placed by touchingDistance on the left or right of the first), both labels are right answers.
// clutter9: robot9's places and turns of the target, with 4 to 6 other catalogue objects around it on
//   the table (turned at random, their outlines kClutterGap apart or more, wholly in view). The target
//   is the first answer (what --mode find looks for); every other learned object that is at least
//   kMinVisibleShare visible is an alternative right answer. The target itself is as visible as that.
// Every row carries its object's turn symmetry from the catalogue (scale is 1 throughout).
// Ground truth in image pixels: (x, y) is the centroid of the object's visible mask, the angle is that
// of its long axis (pose x) projected into the image, counter-clockwise from "up" as displayed.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <numeric>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "neurodyn/core/error.h"
#include "neurodyn/core/manifest.h"
#include "neurodyn/core/table_view.h"
#include "neurodyn/ros/package_share.h"
#include "neurodyn/sim/mesh.h"
#include "neurodyn/sim/renderer.h"
#include "neurodyn/sim/robot.h"
#include "neurodyn/sim/scenario.h"
#include "tool_options.h"

namespace fs = std::filesystem;
using namespace neurodyn::sim;
using neurodyn::Error;

namespace {

const Eigen::Vector3d kCentre(0.05, 0.0, 0.0);  // the table point the head looks at [m]
// Test places relative to kCentre [m] (x away from the robot, y to its left) and turns [deg].
const std::vector<Eigen::Vector2d> kTestPlaces{{0.10, 0.14}, {-0.08, -0.15}, {0.12, -0.12}};
const std::vector<double> kTestYawsDeg{-45.0, 45.0, 120.0};
constexpr double kPairMaxYawDeg = 20.0;     // each object of a pair turns by up to this
constexpr double kPairJitter = 0.03;        // [m] the first object's place around kCentre
constexpr double kAxisProbe = 0.05;         // [m] along the long axis, for its image angle
constexpr int kMinVisiblePixels = 30;
// clutter9.
constexpr int kClutterMin = 4, kClutterMax = 6;   // other objects around the target
constexpr double kClutterGap = 0.01;              // [m] at least this between any two outlines
constexpr double kClutterMaxGap = 0.12;           // [m] at most this from the target's outline
constexpr double kMinVisibleShare = 0.9;          // of an object's pixels when alone in the scene
constexpr int kViewMargin = 2;                    // [px] every object wholly inside the image
constexpr int kClutterSceneTries = 40;            // scene arrangements before taking the best
constexpr int kClutterPlaceTries = 60;            // spots tried for one object

struct Options {
  std::string protocol, out, catalogue, urdf;
  int objects = 30, pairs = 90;
  unsigned seed = 1;
  CameraIntrinsics k;
  bool table_view = false;
  neurodyn::TableViewParams view;
};

struct Row {
  bool train;
  std::string image, label;
  double x, y, angle;
  int symmetry;
  double foot_x, foot_y, yaw_deg;  // on the table [m], [deg]
};

double wrap(double deg) {
  while (deg > 180) deg -= 360;
  while (deg <= -180) deg += 360;
  return deg;
}

class Stage {
public:
  Stage(const Options& o) : robot_(Robot::fromFile(o.urdf)), renderer_(o.k), renderer_intrinsics_(o.k) {
    robot_.setBasePose(Scenario::defaultRobotBase());  // where the scenarios' robot stands
    if (robot_.lookAt(kCentre) > 1e-3) throw Error("the head cannot look at the table centre");
    cam_ = robot_.cameraPose();
    K_ = cv::Matx33d(o.k.fx, 0, o.k.cx, 0, o.k.fy, o.k.cy, 0, 0, 1);
    const Eigen::Vector2d up = Scenario::defaultRobotBase().linear().col(0).head<2>();  // the robot's forward
    view_ = neurodyn::TableView::make(K_, cam_, up, o.view);
    table_view_ = o.table_view;
  }
  // camera.yaml: what table_pose_eval needs to carry the recognised pixels onto the table.
  void writeCamera(const fs::path& dir, const Options& o) const {
    std::ofstream y(dir / "camera.yaml");
    const Eigen::Matrix4d m = cam_.matrix();
    y.precision(10);
    y << "# the camera of every image: K [px] and its optical frame in the table frame (z = 0 the table)\n"
      << "view: " << (table_view_ ? "table" : "camera") << "\n"
      << "K: [" << K_(0, 0) << ", 0, " << K_(0, 2) << ", 0, " << K_(1, 1) << ", " << K_(1, 2) << ", 0, 0, 1]\n"
      << "width: " << o.k.width << "\nheight: " << o.k.height << "\n"
      << "table_T_camera: [";
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) y << m(r, c) << (r == 3 && c == 3 ? "]\n" : ", ");
    y << "up: [1, 0]\nmetres_per_pixel: " << o.view.metres_per_pixel << "\ntable_width: " << o.view.width_m
      << "\ntable_height: " << o.view.height_m << "\n";
    if (!y) throw Error("cannot write " + (dir / "camera.yaml").string());
    // seen.png: which view pixels the camera sees (for evaluate --seen).
    if (table_view_ && !cv::imwrite((dir / "seen.png").string(), view_.coverage({o.k.width, o.k.height})))
      throw Error("cannot write " + (dir / "seen.png").string());
  }
  // Renders `scene`, writes it; fills a row per object with its ground truth.
  std::vector<Row> shoot(const Scene& scene, const fs::path& dir, const std::string& name, bool train) {
    const Frame f = render(scene, kColour | kIds | kDepth);
    const std::string rel = write(f, dir, name);
    std::vector<Row> rows;
    for (std::size_t i = 0; i < scene.objects.size(); ++i) rows.push_back(truth(scene, f, i, rel, train));
    return rows;
  }
  Frame render(const Scene& scene, int outputs) { return renderer_.render(scene, cam_, outputs); }
  std::string write(const Frame& f, const fs::path& dir, const std::string& name) {
    const std::string rel = "images/" + name + ".png";
    const cv::Mat image = table_view_ ? view_.warp(f.bgr) : f.bgr;
    if (!cv::imwrite((dir / rel).string(), image)) throw Error("cannot write " + (dir / rel).string());
    if (!f.depth.empty()) {  // the camera's registered depth, 16-bit mm (in the camera's view)
      cv::Mat mm;
      f.depth.convertTo(mm, CV_16U, 1000.0);
      const std::string depth_rel = "depth/" + name + ".png";
      if (!cv::imwrite((dir / depth_rel).string(), mm)) throw Error("cannot write " + (dir / depth_rel).string());
    }
    return rel;
  }
  // Object i's ground truth in frame f: its visible mask's centroid, its long axis's image angle.
  Row truth(const Scene& scene, const Frame& f, std::size_t i, const std::string& rel, bool train) {
    const Placement& p = scene.objects[i];
    int n = 0;
    const cv::Mat ids = table_view_ ? view_.warp(f.ids, cv::INTER_NEAREST) : f.ids;
    const cv::Point2d c = maskCentroid(ids, int(i), &n);
    if (n < kMinVisiblePixels) throw Error(rel + ": " + p.name + " is not visible");
    const Eigen::Vector3d o = p.workspace_T_object.translation();
    const Eigen::Vector3d a = p.workspace_T_object * Eigen::Vector3d(kAxisProbe, 0, 0);
    const cv::Point2d po = table_view_ ? view_.fromTable(o.head<2>()) : renderer_.project(cam_, o);
    const cv::Point2d pa = table_view_ ? view_.fromTable(a.head<2>()) : renderer_.project(cam_, a);
    const double angle = wrap(std::atan2(-(pa.y - po.y), pa.x - po.x) * 180 / M_PI - 90.0);
    const double yaw = std::atan2(a.y() - o.y(), a.x() - o.x()) * 180 / M_PI;
    return {train, rel, p.spec.name, c.x, c.y, angle, p.spec.symmetry, o.x(), o.y(), yaw};
  }
  // Whether every vertex of the object's model at `pose` projects kViewMargin px inside the image.
  bool inView(const ObjectSpec& spec, const Eigen::Isometry3d& pose) {
    auto it = vertices_.find(spec.name);
    if (it == vertices_.end()) {
      std::vector<Eigen::Vector3d> v;
      const Eigen::Isometry3d rest = restTransform(spec);
      for (const Part& part : buildModel(spec))
        for (std::size_t k = 0; k < part.mesh.vertices(); ++k)
          v.push_back(rest * Eigen::Vector3d(part.mesh.pos[3 * k], part.mesh.pos[3 * k + 1], part.mesh.pos[3 * k + 2]));
      it = vertices_.emplace(spec.name, std::move(v)).first;
    }
    const CameraIntrinsics& k = renderer_intrinsics_;
    for (const auto& v : it->second) {
      const Eigen::Vector3d p = cam_.inverse() * (pose * v);
      if (p.z() <= 0) return false;
      const cv::Point2d px = renderer_.project(cam_, pose * v);
      if (px.x < kViewMargin || px.y < kViewMargin || px.x > k.width - 1 - kViewMargin ||
          px.y > k.height - 1 - kViewMargin)
        return false;
    }
    return true;
  }

private:
  Robot robot_;
  Renderer renderer_;
  CameraIntrinsics renderer_intrinsics_;
  Eigen::Isometry3d cam_;
  std::map<std::string, std::vector<Eigen::Vector3d>> vertices_;  // model vertices in the pose frame
  cv::Matx33d K_;
  neurodyn::TableView view_;
  bool table_view_ = false;
};

const char* kUsage =
    "usage: render_dataset --protocol robot9|pairs|clutter9 --out DIR [--objects N] [--pairs N] [--seed S]\n"
    "                      [--f PX] [--width W] [--height H] [--catalogue FILE] [--urdf FILE]\n"
    "                      [--view camera|table] [--mm-per-px MM] [--table-width M] [--table-height M]\n";

Options parse(int argc, char** argv) {
  Options o;
  o.k.fx = o.k.fy = 700.0;  // a narrower view than the nodelet's 525 px: objects of 5 to 30 cm fill 40 to 250 px
  neurodyn::tools::forEachOption(argc, argv, kUsage, [&](const std::string& a, const std::string& v) {
    if (a == "--protocol") o.protocol = v;
    else if (a == "--out") o.out = v;
    else if (a == "--objects") o.objects = std::stoi(v);
    else if (a == "--pairs") o.pairs = std::stoi(v);
    else if (a == "--seed") o.seed = unsigned(std::stoul(v));
    else if (a == "--f") o.k.fx = o.k.fy = std::stod(v);
    else if (a == "--width") o.k.width = std::stoi(v);
    else if (a == "--height") o.k.height = std::stoi(v);
    else if (a == "--catalogue") o.catalogue = v;
    else if (a == "--urdf") o.urdf = v;
    else if (a == "--view") {
      if (v != "camera" && v != "table") throw Error("--view must be camera or table");
      o.table_view = v == "table";
    } else if (a == "--mm-per-px") o.view.metres_per_pixel = std::stod(v) / 1000.0;
    else if (a == "--table-width") o.view.width_m = std::stod(v);
    else if (a == "--table-height") o.view.height_m = std::stod(v);
    else throw Error("unknown option " + a);
  });
  if (o.catalogue.empty()) o.catalogue = neurodyn::packageShare() + "/config/objects.yaml";
  if (o.urdf.empty()) o.urdf = neurodyn::packageShare() + "/urdf/neurodyn_robot.urdf";
  o.k.cx = (o.k.width - 1) / 2.0;
  o.k.cy = (o.k.height - 1) / 2.0;
  if (o.protocol != "robot9" && o.protocol != "pairs" && o.protocol != "clutter9")
    throw Error("--protocol must be robot9, pairs or clutter9\n" + std::string(kUsage));
  if (o.out.empty()) throw Error("--out is required\n" + std::string(kUsage));
  if (o.objects < 2) throw Error("--objects must be at least 2");
  return o;
}

Placement place(const ObjectSpec& s, double x, double y, double yaw_deg) {
  return {s.name, s, tablePose(x, y, yaw_deg * M_PI / 180)};
}

double yawOf(const Placement& p) {
  const Eigen::Matrix3d r = p.workspace_T_object.linear();
  return std::atan2(r(1, 0), r(0, 0));
}

// Whether b's outline keeps at least `gap` from a's on the table. Along the line between their pose
// origins the outlines overlap up to touchingDistance (both are convex), so b's origin must lie
// beyond that by `gap`.
bool apart(const Placement& a, const Placement& b, double gap) {
  const Eigen::Vector2d d = (b.workspace_T_object.translation() - a.workspace_T_object.translation()).head<2>();
  const double dist = d.norm();
  if (dist < 1e-9) return false;
  return dist >= touchingDistance(a.spec, yawOf(a), b.spec, yawOf(b), d / dist) + gap;
}

struct ClutterScene {
  Scene scene;
  Frame frame;
  std::vector<bool> answer;  // per object: a right answer of the test
  int hidden = 0;            // learned objects around the target less than kMinVisibleShare visible
};

// clutter9: `target` at (x, y, yaw) among 4 to 6 other objects of `others` (the catalogue without the
// target and the hand), each turned at random and put beside the target, its outline kClutterGap to
// kClutterMaxGap from the target's and at least kClutterGap from every other, wholly in view. An
// arrangement is kept when the target and every object around it are at least kMinVisibleShare as
// visible as when alone (else the best of kClutterSceneTries arrangements, the target's visibility
// first). `learned` says which names are right answers.
ClutterScene clutterScene(Stage& stage, std::mt19937& rng, const ObjectSpec& target, double x, double y,
                          double yaw_deg, const std::vector<ObjectSpec>& others,
                          const std::set<std::string>& learned) {
  std::uniform_int_distribution<int> count(kClutterMin, kClutterMax);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  ClutterScene best;
  int best_score = -1;
  for (int attempt = 0; attempt < kClutterSceneTries; ++attempt) {
    const int want = count(rng);
    std::vector<int> order(others.size());
    std::iota(order.begin(), order.end(), 0);
    std::shuffle(order.begin(), order.end(), rng);
    Scene sc;
    sc.objects.push_back(place(target, x, y, yaw_deg));
    for (int idx : order) {
      if (int(sc.objects.size()) > want) break;
      const ObjectSpec& o = others[idx];
      for (int k = 0; k < kClutterPlaceTries; ++k) {
        const double phi = 2 * M_PI * unit(rng);
        const double yaw = std::round((360 * unit(rng) - 180) * 10) / 10;  // on a 0.1-degree grid
        const double gap = kClutterGap + (kClutterMaxGap - kClutterGap) * unit(rng);
        const Eigen::Vector2d dir(std::cos(phi), std::sin(phi));
        const double d = touchingDistance(target, yaw_deg * M_PI / 180, o, yaw * M_PI / 180, dir) + gap;
        const Placement c = place(o, x + d * dir.x(), y + d * dir.y(), yaw);
        bool ok = stage.inView(o, c.workspace_T_object);
        for (std::size_t j = 1; ok && j < sc.objects.size(); ++j) ok = apart(sc.objects[j], c, kClutterGap);
        if (!ok) continue;
        sc.objects.push_back(c);
        break;
      }
    }
    if (int(sc.objects.size()) < kClutterMin + 1) continue;  // no room for enough objects
    Frame f = stage.render(sc, kColour | kIds | kDepth);
    std::vector<bool> visible(sc.objects.size());
    for (std::size_t i = 0; i < sc.objects.size(); ++i) {
      Scene alone;
      alone.objects.push_back(sc.objects[i]);
      int n_alone = 0, n = 0;
      maskCentroid(stage.render(alone, kIds).ids, 0, &n_alone);
      maskCentroid(f.ids, int(i), &n);
      visible[i] = n >= kMinVisiblePixels && n >= kMinVisibleShare * n_alone;
    }
    int score = visible[0] ? 1 : 0, hidden = 0;
    for (std::size_t i = 1; i < sc.objects.size(); ++i) {
      score += visible[i] ? 1 : 0;
      hidden += !visible[i] && learned.count(sc.objects[i].name);
    }
    const bool all = std::all_of(visible.begin(), visible.end(), [](bool v) { return v; });
    if (visible[0] && score * 1000 - attempt > best_score) {  // the target visible first, then the most
      best_score = score * 1000 - attempt;
      best.scene = sc;
      best.frame = f;
      best.answer.assign(sc.objects.size(), false);
      for (std::size_t i = 0; i < sc.objects.size(); ++i)
        best.answer[i] = visible[i] && learned.count(sc.objects[i].name);
      best.hidden = hidden;
    }
    if (all) break;
  }
  if (best_score < 0)
    throw Error("clutter9: no arrangement of " + std::to_string(kClutterMin) + " or more objects around " +
                target.name + " leaves it visible");
  return best;
}

int run(const Options& o) {
  const Catalogue cat = loadCatalogue(o.catalogue);
  std::vector<ObjectSpec> objects;
  for (const auto& s : cat.objects)
    if (s.shape != Shape::kHand && int(objects.size()) < o.objects) objects.push_back(s);
  if (int(objects.size()) < o.objects)
    throw Error("the catalogue has " + std::to_string(objects.size()) + " objects, fewer than --objects");
  const fs::path dir(o.out);
  fs::create_directories(dir / "images");
  fs::create_directories(dir / "depth");
  Stage stage(o);
  stage.writeCamera(dir, o);
  std::vector<Row> train, test;
  for (const auto& s : objects) {
    Scene sc;
    sc.objects.push_back(place(s, kCentre.x(), kCentre.y(), 0.0));
    for (auto& r : stage.shoot(sc, dir, "train_" + s.name, true)) train.push_back(r);
  }
  std::mt19937 rng(o.seed);
  int clutter_hidden = 0;
  if (o.protocol == "clutter9") {
    std::set<std::string> learned;
    for (const auto& s : objects) learned.insert(s.name);
    for (const auto& s : objects) {
      std::vector<ObjectSpec> others;
      for (const auto& c : cat.objects)
        if (c.shape != Shape::kHand && c.name != s.name) others.push_back(c);
      for (std::size_t p = 0; p < kTestPlaces.size(); ++p)
        for (double yaw : kTestYawsDeg) {
          const ClutterScene c = clutterScene(stage, rng, s, kCentre.x() + kTestPlaces[p].x(),
                                              kCentre.y() + kTestPlaces[p].y(), yaw, others, learned);
          char name[160];
          std::snprintf(name, sizeof name, "clutter_%s_p%zu_%+04d", s.name.c_str(), p, int(yaw));
          const std::string rel = stage.write(c.frame, dir, name);
          for (std::size_t i = 0; i < c.scene.objects.size(); ++i)
            if (c.answer[i]) test.push_back(stage.truth(c.scene, c.frame, i, rel, false));
          clutter_hidden += c.hidden;
        }
    }
  } else if (o.protocol == "robot9") {
    for (const auto& s : objects)
      for (std::size_t p = 0; p < kTestPlaces.size(); ++p)
        for (double yaw : kTestYawsDeg) {
          Scene sc;
          sc.objects.push_back(place(s, kCentre.x() + kTestPlaces[p].x(), kCentre.y() + kTestPlaces[p].y(), yaw));
          char name[160];
          std::snprintf(name, sizeof name, "test_%s_p%zu_%+04d", s.name.c_str(), p, int(yaw));
          for (auto& r : stage.shoot(sc, dir, name, false)) test.push_back(r);
        }
  } else {
    std::uniform_real_distribution<double> yaw(-kPairMaxYawDeg, kPairMaxYawDeg), jit(-kPairJitter, kPairJitter);
    std::uniform_int_distribution<int> pick(0, int(objects.size()) - 1), side(0, 1);
    for (int n = 0; n < o.pairs; ++n) {
      const ObjectSpec& a = objects[n % objects.size()];
      int j = pick(rng);
      while (objects[j].name == a.name) j = pick(rng);
      const ObjectSpec& b = objects[j];
      // Angles on a 0.1-degree grid, so that the written value is the applied one.
      const double ya = std::round(yaw(rng) * 10) / 10, yb = std::round(yaw(rng) * 10) / 10;
      const double ax = kCentre.x() + jit(rng), ay = kCentre.y() + jit(rng);
      const Eigen::Vector2d dir2(0.0, side(rng) ? 1.0 : -1.0);  // left or right in the image
      const double d = touchingDistance(a, ya * M_PI / 180, b, yb * M_PI / 180, dir2);
      Scene sc;
      sc.objects.push_back(place(a, ax, ay, ya));
      sc.objects.push_back(place(b, ax + d * dir2.x(), ay + d * dir2.y(), yb));
      char name[64];
      std::snprintf(name, sizeof name, "pair_%03d", n);
      for (auto& r : stage.shoot(sc, dir, name, false)) test.push_back(r);
    }
  }
  std::ofstream m(dir / "manifest.csv");
  m << "split,image,label,x,y,angle,scale,symmetry\n";
  char buf[96];
  for (const auto* rows : {&train, &test})
    for (const Row& r : *rows) {
      std::snprintf(buf, sizeof buf, "%.2f,%.2f,%.2f,1,%d", r.x, r.y, r.angle + 0.0, r.symmetry);
      m << (r.train ? "train" : "test") << ',' << neurodyn::csvField(r.image) << ','
        << neurodyn::csvField(r.label) << ',' << buf << '\n';
    }
  m.close();
  if (!m) throw Error("cannot write " + (dir / "manifest.csv").string());
  std::ofstream t(dir / "table.csv");
  t << "image,label,foot_x,foot_y,yaw\n";
  for (const auto* rows : {&train, &test})
    for (const Row& r : *rows) {
      std::snprintf(buf, sizeof buf, "%.5f,%.5f,%.2f", r.foot_x, r.foot_y, r.yaw_deg + 0.0);
      t << neurodyn::csvField(r.image) << ',' << neurodyn::csvField(r.label) << ',' << buf << '\n';
    }
  t.close();
  if (!t) throw Error("cannot write " + (dir / "table.csv").string());
  std::cout << o.protocol << ": " << objects.size() << " objects, " << train.size() << " train rows, "
            << test.size() << " test rows, " << (dir / "manifest.csv").string() << "\n";
  if (clutter_hidden > 0)
    std::cerr << "render_dataset: note: " << clutter_hidden << " learned objects around targets are less than "
              << int(100 * kMinVisibleShare) << " % visible (in the scene, not answers)\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(parse(argc, argv));
  } catch (const std::exception& e) {
    std::cerr << "render_dataset: " << e.what() << "\n";
    return 1;
  }
}
