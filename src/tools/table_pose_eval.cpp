// table_pose_eval: the metric figures of a rendered dataset (render_dataset) recognised by evaluate:
// where on the table the recognised objects are, as the robot's arm would reach for them.
//
//   rosrun neurodyn table_pose_eval --dataset DIR --results results.csv [--catalogue FILE]
//                                   [--pos-tol-mm MM] [--angle-tol DEG] [--out rows.csv] [--config FILE]
//                                   [--foot object|view] [--turn footprint|recognised]
//                                   [--fit heights|extent] [--other-turns DEG] [--coarse-keep N]
//                                   [--far-reach-mm MM] [--height silhouette|ray]
//
// DIR holds render_dataset's manifest.csv, table.csv (each object's foot [m] and yaw [deg]),
// camera.yaml and depth/; results.csv is evaluate's --out on that manifest (camera or table view).
// Every train view gets its height above the table from its depth image (as the recogniser learns
// it); every recognised test object is then put on the table three ways:
//   table   where the viewing ray of its recognised pixel meets the table (no height, no depth);
//   height  no depth at test: the foot where the train view's heights (from its depth), turned by the
//           recognised turn, would put their silhouette's middle on the table at that ray's table
//           point, less the offset the train pixel had from it (footFromSilhouette; --height ray, or
//           where that is not known: the point of the ray at the learned height, dropped to the table);
//   depth   its foot from the test image's depth: the object pixels connected to the recognised centre
//           within 1.5 times the learned footprint's radius (+1 cm) of the ray's point at the learned height (half the
//           template's side, --config's, where none was learned), as the recogniser takes it: the
//           middle of their extent along and across the object's recognised axis, for an object alike
//           at any turn its near edge along the viewing direction plus half its width (--foot view:
//           the middle of the extent along and across the viewing direction).
// Its yaw is the recognised angle carried onto the table; with depth, where the test's footprint seen
// from above (footprintPicture) fits the train view's clearly better at another turn than at the
// recognised one, that turn (chooseTurn; --turn recognised: the recognised angle always); the learned
// heights' fit tries other turns every --other-turns degrees (FootprintPlaceParams::other_turns_deg,
// default as the recogniser's), the --coarse-keep best of them on coarser pictures fitted again at the
// full resolution (FootprintPlaceParams::coarse_keep; 0: every one at the full resolution). Where the
// fit finds nothing like the object near the estimate, it searches again out to --far-reach-mm
// (FootprintPlaceParams::far_reach_m; 0: no such search). Angles
// compare modulo the object's turn symmetry: the manifest's `symmetry` column where it has one, else
// the catalogue's `symmetry` key (n: alike modulo 360 / n, 0: any angle; default 1).
// The last line of stdout is one JSON object: per way, the share of tests whose label is right and
// whose pose is within both tolerances (default 10 mm, 15 deg), and the median errors; and the wall
// time of the pose without depth and of the depth pose per recognised test (mean_ms_height_pose,
// mean_ms_depth_pose, p95_ms_depth_pose).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <yaml-cpp/yaml.h>

#include "neurodyn/core/error.h"
#include "neurodyn/core/manifest.h"
#include "neurodyn/core/params.h"
#include "neurodyn/core/table_view.h"
#include "neurodyn/ros/package_share.h"
#include "tool_options.h"

namespace {

using neurodyn::Error;

struct Options {
  std::string dataset, results, catalogue, out;  // catalogue: default the package's config/objects.yaml
  std::string config;  // the recogniser's parameters (the template's size); default Params()
  double pos_tol_mm = 10, angle_tol = 15;
  bool foot_object = true;
  bool depth_fit = true;  // --fit heights|extent: the depth foot from the learned heights' fit, or the extent's middle
  bool turn_footprint = true;  // --turn footprint|recognised: depth's footprint corrects the recognised turn
  // --foot object|view: the depth foot's extent along the object's axis or the viewing ray (foot_object)
  bool silhouette = true;  // --height silhouette|ray: without depth, the learned heights' silhouette or the ray
  // --other-turns DEG (other_turns_deg), --coarse-keep N, --far-reach-mm MM (far_reach_m)
  neurodyn::FootprintPlaceParams footprint;
};


struct Truth {
  double x, y, yaw;
};

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double angleError(double deg, int symmetry) {
  if (symmetry == 0) return 0;
  const double period = 360.0 / std::max(1, symmetry);
  return std::abs(std::remainder(deg, period));
}

std::vector<std::vector<std::string>> readCsv(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw Error("cannot read " + path);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  while (std::getline(f, line))
    if (!line.empty()) rows.push_back(neurodyn::splitCsvLine(line));
  if (rows.empty()) throw Error(path + ": empty");
  return rows;
}

std::size_t column(const std::vector<std::string>& header, const std::string& name, const std::string& file) {
  const auto it = std::find(header.begin(), header.end(), name);
  if (it == header.end()) throw Error(file + ": no column '" + name + "'");
  return std::size_t(it - header.begin());
}

std::string depthPath(const std::string& dir, const std::string& image) {
  const std::string base = image.substr(image.find_last_of('/') + 1);
  return dir + "/depth/" + base;
}

cv::Mat readDepth(const std::string& path) {
  cv::Mat d = cv::imread(path, cv::IMREAD_UNCHANGED);
  if (d.empty() || d.type() != CV_16UC1) throw Error(path + ": not a 16-bit depth image");
  return d;
}

int run(const Options& o) {
  // The camera and the view.
  const YAML::Node cam = YAML::LoadFile(o.dataset + "/camera.yaml");
  const auto k = cam["K"].as<std::vector<double>>();
  const auto m = cam["table_T_camera"].as<std::vector<double>>();
  const auto up = cam["up"].as<std::vector<double>>();
  if (k.size() != 9 || m.size() != 16 || up.size() != 2) throw Error(o.dataset + "/camera.yaml: K, table_T_camera or up malformed");
  const cv::Matx33d K(k.data());
  Eigen::Matrix4d mm;
  for (int i = 0; i < 16; ++i) mm(i / 4, i % 4) = m[i];
  Eigen::Isometry3d table_T_camera;
  table_T_camera.matrix() = mm;
  neurodyn::TableViewParams vp;
  vp.metres_per_pixel = cam["metres_per_pixel"].as<double>();
  vp.width_m = cam["table_width"].as<double>();
  vp.height_m = cam["table_height"].as<double>();
  const bool table_view = cam["view"].as<std::string>() == "table";
  const neurodyn::TableView view = neurodyn::TableView::make(K, table_T_camera, {up[0], up[1]}, vp);
  auto viewPx = [&](cv::Point2d input) -> std::optional<cv::Point2d> {
    return table_view ? std::optional<cv::Point2d>(input) : view.toView(input);
  };
  auto cameraPx = [&](cv::Point2d input) { return table_view ? view.toCamera(input) : input; };
  // The recognised angle (the manifest's: the long axis ccw from up, as displayed) as a table yaw [deg].
  auto tableYaw = [&](cv::Point2d input, double angle_deg) {
    const double a = (angle_deg + 90.0) * M_PI / 180.0;
    if (table_view) return view.yaw(angle_deg + 90.0) * 180 / M_PI;
    const auto p = view.toView(input), q = view.toView(input + 10.0 * cv::Point2d(std::cos(a), -std::sin(a)));
    if (!p || !q) return NAN * 1.0;
    const Eigen::Vector2d d = view.toTable(*q) - view.toTable(*p);
    return std::atan2(d.y(), d.x()) * 180 / M_PI;
  };

  // Symmetry per label: the manifest's optional symmetry column, else the catalogue's `symmetry`.
  std::map<std::string, int> symmetry;
  const YAML::Node cat = YAML::LoadFile(o.catalogue);
  for (const auto& obj : cat["objects"])
    if (obj["symmetry"]) symmetry[obj["name"].as<std::string>()] = obj["symmetry"].as<int>();
  {
    const auto rows = readCsv(o.dataset + "/manifest.csv");
    const auto& hd = rows.front();
    if (std::find(hd.begin(), hd.end(), "symmetry") != hd.end()) {
      const std::size_t c_label = column(hd, "label", "manifest.csv"), c_sym = column(hd, "symmetry", "manifest.csv");
      for (std::size_t i = 1; i < rows.size(); ++i)
        if (rows[i].size() > c_sym && !rows[i][c_sym].empty()) symmetry[rows[i][c_label]] = std::stoi(rows[i][c_sym]);
    }
  }

  // Ground truth on the table, by image and label.
  const auto truth_rows = readCsv(o.dataset + "/table.csv");
  std::map<std::pair<std::string, std::string>, Truth> truth;
  for (std::size_t i = 1; i < truth_rows.size(); ++i) {
    const auto& r = truth_rows[i];
    if (r.size() != 5) throw Error(o.dataset + "/table.csv:" + std::to_string(i + 1) + ": 5 fields expected");
    truth[{r[0], r[1]}] = {std::stod(r[2]), std::stod(r[3]), std::stod(r[4])};
  }

  // The learned views' heights (from their depth) and footprints.
  const neurodyn::Manifest manifest = neurodyn::readManifest(o.dataset + "/manifest.csv");
  const neurodyn::Params params = o.config.empty() ? neurodyn::Params() : neurodyn::loadParams(o.config);
  const double template_px =
      double(params.histograms.shape_cells) * params.histograms.grid_step * params.features.downsample;
  std::map<std::string, double> height, height_err;
  std::map<std::string, neurodyn::LearnedFootprint> learned;  // as the recogniser learns it with depth
  for (const auto& r : manifest.train()) {
    const cv::Mat depth = readDepth(depthPath(o.dataset, r.image));
    const cv::Point2d c(r.x, r.y);
    const int sym = symmetry.count(r.label) ? symmetry[r.label] : 1;
    const double train_yaw = tableYaw(c, r.angle);
    const neurodyn::LearnedFootprint lf = neurodyn::learnFootprint(
        depth, K, table_T_camera, cameraPx(c), std::isfinite(train_yaw) ? train_yaw * M_PI / 180 : NAN, sym,
        !table_view);
    learned[r.label] = lf;
    const auto at = viewPx(c);
    height[r.label] = lf.valid && at ? view.heightOver(*at, lf.foot) : NAN;
    const auto t = truth.find({r.image, r.label});
    if (t != truth.end() && at) height_err[r.label] = height[r.label] - view.heightOver(*at, {t->second.x, t->second.y});
  }

  const auto res = readCsv(o.results);
  const auto& h = res.front();
  const std::size_t c_img = column(h, "image", o.results), c_pred = column(h, "predicted", o.results),
                    c_x = column(h, "x", o.results), c_y = column(h, "y", o.results),
                    c_angle = column(h, "angle", o.results), c_rec = column(h, "recognized", o.results);
  const char* kWays[3] = {"table", "height", "depth"};
  std::vector<double> pos_err[3], ang_err, ang_err_recognised, pose_ms, height_ms;
  int ok[3] = {0, 0, 0}, tests = 0, recognised = 0;
  std::ofstream out;
  if (!o.out.empty()) {
    out.open(o.out);
    out << "image,label,pos_table_mm,pos_height_mm,pos_depth_mm,angle_err_deg,fit_cost,moved_far\n";
  }
  for (std::size_t i = 1; i < res.size(); ++i) {
    const auto& r = res[i];
    ++tests;
    if (r[c_rec] != "1") continue;
    const auto t = truth.find({r[c_img], r[c_pred]});
    if (t == truth.end()) throw Error(o.results + ":" + std::to_string(i + 1) + ": no ground truth for " + r[c_img]);
    ++recognised;
    const std::string label = r[c_pred];
    const cv::Point2d p(std::stod(r[c_x]), std::stod(r[c_y]));
    const auto at = viewPx(p);
    if (!at) continue;
    const Eigen::Vector2d gt(t->second.x, t->second.y);
    const double hl = height.count(label) ? height[label] : NAN;
    const auto l = learned.find(label);
    const neurodyn::LearnedFootprint* lf = l != learned.end() && l->second.valid ? &l->second : nullptr;
    const double yaw = tableYaw(p, std::stod(r[c_angle]));
    Eigen::Vector2d est[3];
    est[0] = view.toTable(*at);
    est[2] = view.footAt(*at, hl);  // the ray at the learned height: depth's prior
    // Without depth, as the recogniser does: from the learned heights' silhouette where they were
    // learned, else the ray at the learned height.
    const int sym = symmetry.count(label) ? symmetry[label] : 1;
    est[1] = Eigen::Vector2d::Constant(NAN);
    const auto t_height = std::chrono::steady_clock::now();
    if (lf && o.silhouette && std::isfinite(yaw)) {
      const std::optional<double> turn =
          sym == 0 ? std::nullopt : std::optional<double>(yaw * M_PI / 180 - lf->yaw_rad);
      est[1] = neurodyn::footFromSilhouette(*lf, K, table_T_camera, est[0], turn);
    }
    if (!est[1].allFinite()) est[1] = est[2];
    height_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_height).count());
    // As the recogniser does (depthPose): near the estimate without depth, within the learned
    // footprint's reach (half the template's side where none was learned).
    const double mpp = table_view ? view.metresPerPixel()
                                  : (table_T_camera.inverse() * Eigen::Vector3d(est[2].x(), est[2].y(), 0)).z() / K(0, 0);
    const double within = 0.5 * template_px * mpp;  // where no footprint was learned
    neurodyn::DepthPoseOptions dpo;
    dpo.fit_heights = o.depth_fit;
    dpo.along_object = o.foot_object;
    dpo.turn_from_footprint = o.turn_footprint;
    dpo.footprint = o.footprint;
    const cv::Mat depth = readDepth(depthPath(o.dataset, r[c_img]));
    const auto t0 = std::chrono::steady_clock::now();
    const neurodyn::DepthPose dp = neurodyn::depthPose(depth, K, table_T_camera, cameraPx(p), est[2], within,
                                                       std::isfinite(yaw) ? yaw * M_PI / 180 : NAN, sym, lf, dpo);
    pose_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    if (dp.valid) est[2] = dp.foot;
    const double yaw_used = dp.turn_from_depth ? dp.yaw_rad * 180 / M_PI : yaw;
    ang_err_recognised.push_back(angleError(yaw - t->second.yaw, sym));
    const double ae = angleError(yaw_used - t->second.yaw, sym);
    ang_err.push_back(ae);
    double e_mm[3];
    for (int w = 0; w < 3; ++w) {
      e_mm[w] = 1e3 * (est[w] - gt).norm();
      pos_err[w].push_back(e_mm[w]);
      ok[w] += e_mm[w] <= o.pos_tol_mm && ae <= o.angle_tol;
    }
    if (out) {
      char buf[128];
      std::snprintf(buf, sizeof buf, "%.1f,%.1f,%.1f,%.1f,%.4f,%d", e_mm[0], e_mm[1], e_mm[2], ae, dp.fit_cost,
                    int(dp.moved_far));
      out << neurodyn::csvField(r[c_img]) << ',' << neurodyn::csvField(label) << ',' << buf << '\n';
    }
  }
  // Distinct test images (a pair's evaluate row is one per image already).
  std::vector<double> herr;
  for (const auto& [l, e] : height_err)
    if (std::isfinite(e)) herr.push_back(std::abs(e) * 1e3);
  using neurodyn::tools::jsonNumber;
  std::ostringstream json;
  json << "{\"tests\": " << tests << ", \"recognized\": " << jsonNumber(tests ? double(recognised) / tests : 0.0);
  for (int w = 0; w < 3; ++w)
    json << ", \"pose_ok_" << kWays[w] << "\": " << jsonNumber(tests ? double(ok[w]) / tests : 0.0)
         << ", \"median_pos_err_" << kWays[w] << "_mm\": " << jsonNumber(median(pos_err[w]), 1);
  json << ", \"median_angle_err_recognised_deg\": " << jsonNumber(median(ang_err_recognised), 2);
  // The time of depthPose per recognised test (wall clock, this process's threads): mean and 95th
  // percentile.
  double height_sum_ms = 0;
  for (double t : height_ms) height_sum_ms += t;
  json << ", \"mean_ms_height_pose\": " << jsonNumber(height_ms.empty() ? NAN : height_sum_ms / height_ms.size(), 2);
  std::sort(pose_ms.begin(), pose_ms.end());
  double sum_ms = 0;
  for (double t : pose_ms) sum_ms += t;
  json << ", \"mean_ms_depth_pose\": " << jsonNumber(pose_ms.empty() ? NAN : sum_ms / pose_ms.size(), 2)
       << ", \"p95_ms_depth_pose\": "
       << jsonNumber(pose_ms.empty() ? NAN : pose_ms[std::min(pose_ms.size() - 1, std::size_t(0.95 * pose_ms.size()))], 2);
  json << ", \"median_angle_err_deg\": " << jsonNumber(median(ang_err), 2)
       << ", \"median_learned_height_err_mm\": " << jsonNumber(median(herr), 1)
       << ", \"pos_tol_mm\": " << jsonNumber(o.pos_tol_mm, 1) << ", \"angle_tol_deg\": " << jsonNumber(o.angle_tol, 1)
       << "}";
  std::cout << json.str() << std::endl;
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    Options o;
    const char* usage = "usage: table_pose_eval --dataset DIR --results results.csv [--catalogue FILE]\n"
                        "                       [--pos-tol-mm MM] [--angle-tol DEG] [--out rows.csv] [--config FILE]\n"
                        "                       [--foot object|view] [--turn footprint|recognised]\n"
                        "                       [--fit heights|extent] [--other-turns DEG] [--coarse-keep N]\n"
                        "                       [--far-reach-mm MM] [--height silhouette|ray]\n";
    neurodyn::tools::forEachOption(argc, argv, usage, [&](const std::string& a, const std::string& v) {
      if (a == "--dataset") o.dataset = v;
      else if (a == "--results") o.results = v;
      else if (a == "--catalogue") o.catalogue = v;
      else if (a == "--pos-tol-mm") o.pos_tol_mm = std::stod(v);
      else if (a == "--angle-tol") o.angle_tol = std::stod(v);
      else if (a == "--out") o.out = v;
      else if (a == "--config") o.config = v;
      else if (a == "--other-turns") o.footprint.other_turns_deg = std::stod(v);
      else if (a == "--coarse-keep") o.footprint.coarse_keep = std::stoi(v);
      else if (a == "--far-reach-mm") o.footprint.far_reach_m = 1e-3 * std::stod(v);
      else if (a == "--fit") {
        if (v != "heights" && v != "extent") throw Error("--fit must be heights or extent");
        o.depth_fit = v == "heights";
      } else if (a == "--turn") {
        if (v != "footprint" && v != "recognised") throw Error("--turn must be footprint or recognised");
        o.turn_footprint = v == "footprint";
      } else if (a == "--foot") {
        if (v != "object" && v != "view") throw Error("--foot must be object or view");
        o.foot_object = v == "object";
      } else if (a == "--height") {
        if (v != "silhouette" && v != "ray") throw Error("--height must be silhouette or ray");
        o.silhouette = v == "silhouette";
      }
      else throw Error("unknown option " + a);
    });
    if (o.dataset.empty() || o.results.empty()) throw Error("--dataset and --results are required");
    neurodyn::validate(o.footprint);
    if (o.catalogue.empty()) o.catalogue = neurodyn::packageShare() + "/config/objects.yaml";
    return run(o);
  } catch (const std::exception& e) {
    std::cerr << "table_pose_eval: " << e.what() << "\n";
    return 1;
  }
}
