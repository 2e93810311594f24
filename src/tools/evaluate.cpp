// evaluate: measures the recogniser on a manifest of photographs (see include/neurodyn/core/manifest.h).
//
//   rosrun neurodyn evaluate --manifest FILE.csv [--mode feedforward|dynamic|find|scene] [--config FILE]
//   (scene: the scene inventory, scene.h; the test rows of one image are the objects in it, and each
//   should be listed: recall, precision, pose_ok over rows and entries)
//   (find: the dynamic loop told which object to look for, the test's first answer: top-down; its
//   "recognised" only says a decision formed, its pose right is the figure)
//                            [--out results.csv] [--pos-tol PX] [--angle-tol DEG] [--scale-tol RATIO]
//                            [--seen MASK.png]
// (--seen: which pixels of every image hold picture, non-zero, and which lie beyond the camera's,
// as in a table-rectified view: features there and along the border are dropped, as the node does;
// render_dataset --view table writes seen.png beside its manifest)
//
// Every train row is learned first (with its row's turn symmetry), then every test image is
// recognised. The last line of stdout is one JSON object with the figures; a progress bar goes to
// stderr; --out gets a row per test image. A pose is right when the position is within --pos-tol and
// the angle within --angle-tol, the angle compared modulo 360/n for an object of symmetry order n
// (any angle for order 0), and, on a row whose expected scale is not 1, the size within --scale-tol
// (|estimated / expected - 1|).
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "neurodyn/core/error.h"
#include "neurodyn/core/feedforward.h"
#include "neurodyn/core/manifest.h"
#include "neurodyn/core/memory.h"
#include "neurodyn/core/params.h"
#include "neurodyn/core/recognizer.h"
#include "neurodyn/core/scene.h"
#include "neurodyn/core/symmetry.h"
#include "neurodyn/core/visualize.h"
#include "tool_options.h"

namespace {

using neurodyn::Error;
using Clock = std::chrono::steady_clock;

struct Options {
  std::string manifest, mode = "dynamic", config, out, trace, seen;
  cv::Mat1b seen_mask;  // read from `seen`
  int trace_count = 3;
  double pos_tol = 10.0, angle_tol = 15.0, scale_tol = 0.10;
};

const char* kUsage =
    "usage: evaluate --manifest FILE.csv [--mode feedforward|dynamic|find|scene] [--config FILE]\n"
    "                [--out results.csv] [--pos-tol PX] [--angle-tol DEG] [--scale-tol RATIO]\n"
    "                [--seen MASK.png]   (non-zero where every image holds picture: a table view's footprint)\n"
    "                [--trace DIR [--trace-count N]]   (dynamic mode: a picture per iteration of the\n"
    "                first N test images, default 3, and an animated GIF where ImageMagick is installed)\n";

double positiveNumber(const std::string& flag, const std::string& s) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || *end != '\0' || !std::isfinite(v) || v < 0)
    throw Error(flag + " needs a non-negative number, got '" + s + "'");
  return v;
}

Options parseArgs(int argc, char** argv) {
  Options o;
  neurodyn::tools::forEachOption(argc, argv, kUsage, [&](const std::string& a, const std::string& v) {
    if (a == "--manifest") o.manifest = v;
    else if (a == "--mode") o.mode = v;
    else if (a == "--config") o.config = v;
    else if (a == "--out") o.out = v;
    else if (a == "--pos-tol") o.pos_tol = positiveNumber(a, v);
    else if (a == "--angle-tol") o.angle_tol = positiveNumber(a, v);
    else if (a == "--scale-tol") o.scale_tol = positiveNumber(a, v);
    else if (a == "--trace") o.trace = v;
    else if (a == "--seen") o.seen = v;
    else if (a == "--trace-count") o.trace_count = static_cast<int>(positiveNumber(a, v));
    else throw Error("unknown option " + a);
  });
  if (o.manifest.empty()) throw Error("--manifest is required");
  if (!o.seen.empty()) {
    o.seen_mask = cv::imread(o.seen, cv::IMREAD_GRAYSCALE);
    if (o.seen_mask.empty()) throw Error("--seen: cannot read the mask '" + o.seen + "'");
  }
  if (o.mode != "feedforward" && o.mode != "dynamic" && o.mode != "find" && o.mode != "scene")
    throw Error("--mode must be feedforward, dynamic, find or scene, got '" + o.mode + "'");
  return o;
}

cv::Mat readImage(const std::string& path, int line, const std::string& manifest) {
  cv::Mat img = cv::imread(path, cv::IMREAD_COLOR);
  if (img.empty())
    throw Error(manifest + ":" + std::to_string(line) + ": cannot read image '" + path + "'");
  return img;
}

// The feature maps of an image, cut to the picture's footprint where --seen gives one.
neurodyn::FeatureMaps featuresOf(const cv::Mat& img, const Options& o, const neurodyn::FeatureParams& params,
                                 const std::string& where) {
  neurodyn::FeatureMaps maps = neurodyn::computeFeatures(img, params);
  if (o.seen_mask.empty()) return maps;
  if (o.seen_mask.size() != img.size())
    throw Error(where + ": the image is not of the --seen mask's size");
  // One mask for every image of the set: brought to the maps once.
  static cv::Mat1b keep;
  if (keep.size() != maps.size()) keep = neurodyn::seenMapMask(o.seen_mask, maps, params);
  return neurodyn::maskedMaps(maps, keep);
}

class Progress {
public:
  Progress(std::size_t total, const char* what) : total_(total), what_(what), tty_(isatty(2)) {}
  void update(std::size_t done) {
    const int pct = total_ ? static_cast<int>(100 * done / total_) : 100;
    if (tty_) {
      if (pct == last_ && done != total_) return;
      const int w = 40, fill = pct * w / 100;
      std::fprintf(stderr, "\r%-9s [%s%s] %3d%% %zu/%zu", what_, std::string(fill, '=').c_str(),
                   std::string(w - fill, ' ').c_str(), pct, done, total_);
      if (done == total_) std::fprintf(stderr, "\n");
    } else if (pct / 10 != last_ / 10 || done == total_) {
      std::fprintf(stderr, "%s: %zu/%zu (%d%%)\n", what_, done, total_, pct);
    }
    last_ = pct;
  }

private:
  std::size_t total_;
  const char* what_;
  bool tty_;
  int last_ = -1;
};

// The feed-forward matcher's size estimate where its result carries one; without one it matches at
// the learned size.
template <typename T>
auto scaleOf(const T& result, int) -> decltype(static_cast<double>(result.scale)) {
  return result.scale;
}
template <typename T>
double scaleOf(const T&, long) {
  return 1.0;
}

std::string traceFolder(const std::string& root, std::size_t index, const std::string& image) {
  std::string base = image.substr(image.find_last_of('/') + 1);
  base = base.substr(0, base.find_last_of('.'));
  char name[32];
  std::snprintf(name, sizeof name, "%03zu_", index);
  const std::string dir = root + "/" + name + base;
  std::filesystem::create_directories(dir);
  return dir;
}

void writeTraceFrame(const std::string& dir, const cv::Mat& img, const neurodyn::Recognizer& rec,
                     const neurodyn::Estimate& e, const neurodyn::Memory& memory) {
  char name[32];
  std::snprintf(name, sizeof name, "/iter_%03d.png", e.iteration);
  if (!cv::imwrite(dir + name, neurodyn::drawRecognizerState(img, rec, e, memory)))
    throw Error(dir + name + ": cannot write trace picture");
}

// The frames as an animated GIF, with ImageMagick where it is installed (a missing one is said once).
void makeGif(const std::string& dir) {
  static bool warned = false;
  if (std::system("/usr/bin/convert -version 2>/dev/null | grep -q ImageMagick") != 0) {
    if (!warned) std::cerr << "evaluate: ImageMagick's convert not found; trace frames only, no GIF\n";
    warned = true;
    return;
  }
  const std::string cmd = "/usr/bin/convert -delay 15 -loop 0 '" + dir + "'/iter_*.png '" + dir + "/dynamics.gif'";
  if (std::system(cmd.c_str()) != 0) std::cerr << "evaluate: could not make " << dir << "/dynamics.gif\n";
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::string num(double v, int precision = 4) { return neurodyn::tools::jsonNumber(v, precision); }

// --mode scene: the inventory of every test image, from an empty scene, until two search attempts in
// a row list nothing new (or the iteration budget is spent); when the searches look for one label at
// a time (scene.search_by_label_max), until every label has been looked for once with nothing new,
// the budget one more search per label. Each row (an object in the image) is
// matched to at most one entry of its label within --pos-tol, nearest pairs first; an entry matches at
// most one row.
int runScene(const Options& o, const neurodyn::Params& params, const neurodyn::Memory& memory,
             const std::vector<neurodyn::TestCase>& tests) {
  std::ofstream out;
  if (!o.out.empty()) {
    out.open(o.out);
    if (!out) throw Error(o.out + ": cannot write results");
    out << "image,expected,listed,instance,x,y,angle,pos_err_px,angle_err_deg,recalled,pose_ok,iterations\n";
  }
  neurodyn::SceneTracker tracker(params);
  const double dt = params.dynamics.dt;
  std::size_t rows = 0, recalled = 0, pose_ok = 0, entries = 0, matched_entries = 0;
  std::vector<double> per_object, pos_errs, angle_errs;
  double total_ms = 0;
  long total_iterations = 0;
  Progress bar(tests.size(), "test");
  for (std::size_t i = 0; i < tests.size(); ++i) {
    const auto& t = tests[i];
    const cv::Mat img = readImage(t.path, t.first_line, o.manifest);
    const auto t0 = Clock::now();
    const neurodyn::FeatureMaps maps = featuresOf(img, o, params.features, t.path);
    tracker.reset();
    const long labels = static_cast<long>(memory.labels().size());
    const bool by_label = tracker.searchesByLabel(memory);
    const long budget = static_cast<long>(params.scene.search_iterations) * (2 * static_cast<long>(t.answers.size()) + 4 + (by_label ? labels : 0));
    const long patience = by_label ? labels + 1 : 2;
    while (tracker.iterations() < budget && tracker.fruitlessSearches() < patience) tracker.step(maps, memory, dt);
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    total_ms += ms;
    total_iterations += tracker.iterations();
    const auto& listed = tracker.entries();
    struct Pair { double d; std::size_t row, entry; };
    std::vector<Pair> pairs;
    for (std::size_t r = 0; r < t.answers.size(); ++r)
      for (std::size_t e = 0; e < listed.size(); ++e) {
        if (listed[e].label != t.answers[r].label) continue;
        const double d = std::hypot(listed[e].position.x - t.answers[r].x, listed[e].position.y - t.answers[r].y);
        if (d <= o.pos_tol) pairs.push_back({d, r, e});
      }
    std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.d < b.d; });
    std::vector<int> row_entry(t.answers.size(), -1), entry_row(listed.size(), -1);
    for (const Pair& p : pairs)
      if (row_entry[p.row] < 0 && entry_row[p.entry] < 0) {
        row_entry[p.row] = static_cast<int>(p.entry);
        entry_row[p.entry] = static_cast<int>(p.row);
      }
    rows += t.answers.size();
    entries += listed.size();
    for (std::size_t r = 0; r < t.answers.size(); ++r) {
      const auto& a = t.answers[r];
      const int k = row_entry[r];
      double pos_err = NAN, ang_err = NAN;
      bool ok = false;
      if (k >= 0) {
        const neurodyn::SceneEntry& e = listed[k];
        pos_err = std::hypot(e.position.x - a.x, e.position.y - a.y);
        ang_err = neurodyn::symmetricAngleError(e.angle_deg, a.angle, a.symmetry);
        ok = ang_err <= o.angle_tol && (a.scale == 1.0 || std::abs(e.scale / a.scale - 1.0) <= o.scale_tol);
        ++recalled;
        ++matched_entries;
        pose_ok += ok;
        pos_errs.push_back(pos_err);
        angle_errs.push_back(ang_err);
        per_object.push_back(e.found_iterations);
      }
      if (out) {
        out << neurodyn::csvField(a.image) << ',' << neurodyn::csvField(a.label) << ','
            << (k >= 0 ? neurodyn::csvField(listed[k].label) : "") << ',' << (k >= 0 ? listed[k].instance : -1) << ','
            << (k >= 0 ? num(listed[k].position.x, 2) : "") << ',' << (k >= 0 ? num(listed[k].position.y, 2) : "")
            << ',' << (k >= 0 ? num(listed[k].angle_deg, 2) : "") << ',' << num(pos_err, 2) << ',' << num(ang_err, 2)
            << ',' << (k >= 0) << ',' << ok << ',' << (k >= 0 ? listed[k].found_iterations : 0) << '\n';
      }
    }
    if (out)  // entries that match no row: listed, but not there
      for (std::size_t e = 0; e < listed.size(); ++e)
        if (entry_row[e] < 0)
          out << neurodyn::csvField(t.answers.front().image) << ",," << neurodyn::csvField(listed[e].label) << ','
              << listed[e].instance << ',' << num(listed[e].position.x, 2) << ',' << num(listed[e].position.y, 2)
              << ',' << num(listed[e].angle_deg, 2) << ",,,0,0," << listed[e].found_iterations << '\n';
    bar.update(i + 1);
  }
  auto share = [](std::size_t a, std::size_t b) { return b ? static_cast<double>(a) / b : 0.0; };
  std::cout << "{\"tests\": " << tests.size() << ", \"objects\": " << rows
            << ", \"recall\": " << num(share(recalled, rows)) << ", \"precision\": " << num(share(matched_entries, entries))
            << ", \"pose_ok\": " << num(share(pose_ok, rows)) << ", \"entries\": " << entries
            << ", \"median_pos_err_px\": " << num(median(pos_errs), 2)
            << ", \"median_angle_err_deg\": " << num(median(angle_errs), 2)
            << ", \"median_iterations_per_object\": " << num(median(per_object), 1)
            << ", \"iterations_per_image\": " << num(tests.empty() ? 0.0 : static_cast<double>(total_iterations) / tests.size(), 1)
            << ", \"ms_per_image\": " << num(tests.empty() ? 0.0 : total_ms / tests.size(), 2)
            << ", \"ms_per_iteration\": " << num(total_iterations > 0 ? total_ms / total_iterations : 0.0, 3) << "}"
            << std::endl;
  return 0;
}

int run(const Options& o) {
  const neurodyn::Params params =
      o.config.empty() ? neurodyn::Params() : neurodyn::loadParams(o.config);
  const neurodyn::Manifest manifest = neurodyn::readManifest(o.manifest);
  const auto train = manifest.train();
  const auto tests = manifest.tests();
  if (train.empty()) throw Error(o.manifest + ": no train rows");
  // Fail before any work when an image is missing.
  for (const auto& r : manifest.rows)
    if (access(r.path.c_str(), R_OK) != 0)
      throw Error(o.manifest + ":" + std::to_string(r.line) + ": image '" + r.path +
                  "' is missing or unreadable");

  std::ofstream out;
  if (!o.out.empty() && o.mode != "scene") {  // the scene mode writes its own
    out.open(o.out);
    if (!out) throw Error(o.out + ": cannot write results");
    out << "image,expected,predicted,x,y,angle,pos_err_px,angle_err_deg,recognized,pose_ok,"
           "iterations,ms,scale,expected_scale\n";
  }

  neurodyn::Memory memory(params);
  Progress learn_bar(train.size(), "learn");
  for (std::size_t i = 0; i < train.size(); ++i) {
    const auto& r = train[i];
    const cv::Mat img = readImage(r.path, r.line, o.manifest);
    try {
      memory.learn(featuresOf(img, o, params.features, r.path), r.label, {r.x, r.y}, r.angle, r.symmetry);
    } catch (const Error& e) {
      throw Error(o.manifest + ":" + std::to_string(r.line) + ": " + e.what());
    }
    learn_bar.update(i + 1);
  }

  if (o.mode == "scene") return runScene(o, params, memory, tests);
  neurodyn::FeedForwardMatcher matcher(params);
  const neurodyn::DynamicsParams& dynamics = params.dynamics;
  neurodyn::Recognizer recognizer(params);
  const bool find = o.mode == "find";
  const bool dynamic = o.mode == "dynamic" || find;
  std::size_t recognized = 0, pose_ok = 0, undecided = 0;
  std::vector<double> pos_errs, angle_errs, scale_errs, iterations;
  double total_ms = 0;
  long total_iterations = 0;
  Progress test_bar(tests.size(), "test");
  for (std::size_t i = 0; i < tests.size(); ++i) {
    const auto& t = tests[i];
    const cv::Mat img = readImage(t.path, t.first_line, o.manifest);
    const auto t0 = Clock::now();
    const neurodyn::FeatureMaps maps = featuresOf(img, o, params.features, t.path);
    neurodyn::MatchResult m;
    double scale = 1;
    int iters = 1;  // feed-forward: one pass
    bool decided = true;
    if (dynamic) {
      // From rest, iterate on the still image until a decision or max_iterations.
      if (find) {
        try {
          recognizer.setTarget(t.answers.front().label, memory);  // also to rest
        } catch (const Error& e) {
          throw Error(o.manifest + ":" + std::to_string(t.first_line) + ": --mode find: " + e.what());
        }
      }
      else recognizer.reset();
      neurodyn::Estimate e;
      const std::string trace_dir =
          !o.trace.empty() && static_cast<int>(i) < o.trace_count ? traceFolder(o.trace, i, t.path) : "";
      for (iters = 0; iters < dynamics.max_iterations;) {
        e = recognizer.step(maps, memory, dynamics.dt);
        iters = e.iteration;
        if (!trace_dir.empty()) writeTraceFrame(trace_dir, img, recognizer, e, memory);
        if (e.decided) break;
      }
      if (!trace_dir.empty()) makeGif(trace_dir);
      decided = e.decided;
      m.view = e.view;
      m.label = e.label;
      m.position = e.position;
      m.angle_deg = e.angle_deg;
      scale = e.scale;
    } else {
      m = matcher.match(maps, memory);
      scale = scaleOf(m, 0);
    }
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    total_ms += ms;
    if (!decided) ++undecided;

    // The answer row that the prediction is judged against: the one with the predicted label,
    // else the first (for the position error of a wrong answer).
    const neurodyn::ManifestRow* row = &t.answers.front();
    bool ok_label = false;
    for (const auto& a : t.answers)
      if (decided && a.label == m.label) {
        row = &a;
        ok_label = true;
        break;
      }
    const double pos_err = std::hypot(m.position.x - row->x, m.position.y - row->y);
    const double ang_err = neurodyn::symmetricAngleError(m.angle_deg, row->angle, row->symmetry);
    const double scale_err = std::abs(scale / row->scale - 1.0);
    const bool ok_size = row->scale == 1.0 || scale_err <= o.scale_tol;
    const bool ok_pose = ok_label && pos_err <= o.pos_tol && ang_err <= o.angle_tol && ok_size;
    recognized += ok_label;
    pose_ok += ok_pose;
    if (ok_label) {
      pos_errs.push_back(pos_err);
      angle_errs.push_back(ang_err);
      scale_errs.push_back(scale_err);
    }
    total_iterations += iters;
    if (decided) iterations.push_back(iters);
    if (out) {
      std::string expected;
      for (const auto& a : t.answers) expected += (expected.empty() ? "" : "|") + a.label;
      out << neurodyn::csvField(t.answers.front().image) << ',' << neurodyn::csvField(expected)
          << ',' << neurodyn::csvField(m.label) << ',' << num(m.position.x, 2) << ','
          << num(m.position.y, 2) << ',' << num(m.angle_deg, 2) << ',' << num(pos_err, 2) << ','
          << num(ang_err, 2) << ',' << ok_label << ',' << ok_pose << ',' << iters << ','
          << num(ms, 2) << ',' << num(scale, 3) << ',' << num(row->scale, 3) << '\n';
    }
    test_bar.update(i + 1);
  }
  const double n = static_cast<double>(tests.size());
  const double ms_img = tests.empty() ? 0.0 : total_ms / n;
  const double med_iter = median(iterations);
  std::cout << "{\"tests\": " << tests.size()
            << ", \"recognized\": " << num(tests.empty() ? 0.0 : recognized / n)
            << ", \"pose_ok\": " << num(tests.empty() ? 0.0 : pose_ok / n)
            << ", \"median_pos_err_px\": " << num(median(pos_errs), 2)
            << ", \"median_angle_err_deg\": " << num(median(angle_errs), 2)
            << ", \"undecided\": " << num(tests.empty() ? 0.0 : undecided / n)
            << ", \"median_iterations\": " << num(med_iter, 1)
            << ", \"ms_per_image\": " << num(ms_img, 2)
            << ", \"ms_per_iteration\": " << num(total_iterations > 0 ? total_ms / total_iterations : 0.0, 3)
            << ", \"median_scale_err\": " << num(median(scale_errs), 4) << "}"
            << std::endl;
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(parseArgs(argc, argv));
  } catch (const std::exception& e) {
    std::cerr << "evaluate: " << e.what() << std::endl;
    return 1;
  }
}
