// bench_scene: what keeping the scene inventory current costs per frame, at 1, 5 and 10 objects listed.
//
//   rosrun neurodyn bench_scene [--frames N] [--iterations K]   (figures printed, never asserted)
//
// A 640 x 480 picture of N synthetic objects (three silhouettes in ten colourings, each learned from
// one view on black) is given to the SceneTracker as a still video: K iterations per frame (3, as the
// node without the scene, and 6, the node's default with it; or K alone), the scene clock at 30 Hz.
// How long the listing took (scene clock) is printed. Once every object is listed (or 1500
// iterations have passed), N frames are timed:
// milliseconds per frame, the share of iterations spent on revisits, searches and verifications, and
// how often each entry was confirmed, by a revisit or by tracking (the mean and the longest time
// between two confirmations of one entry, in seconds at 30 Hz).
// The baseline, measured in the same run on the same frames: the single-object recogniser tracking one
// of the objects (3 iterations per frame, no scene).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "neurodyn/core/error.h"
#include "neurodyn/core/scene.h"
#include "../test/unit/test_util.h"

using Clock = std::chrono::steady_clock;
using namespace neurodyn;

namespace {

constexpr int kBaselineIterations = 3;
constexpr double kFrameRate = 30;

struct Look { cv::Scalar a, b; int variant; };

Look look(int k) {
  // Ten colourings of the three silhouettes: distinct hues, the second colour turned by 150 degrees.
  const double hue = 36.0 * k;
  auto bgr = [](double h) {
    cv::Mat3b px(1, 1, cv::Vec3b(static_cast<uchar>(std::fmod(h, 360.0) / 2), 220, 230));
    cv::cvtColor(px, px, cv::COLOR_HSV2BGR);
    return cv::Scalar(px(0, 0)[0], px(0, 0)[1], px(0, 0)[2]);
  };
  return {bgr(hue), bgr(hue + 150), k % 3};
}

double ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

}  // namespace

int main(int argc, char** argv) {
  int frames = 100;
  std::vector<int> per_frame{3, 6};
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::string(argv[i]) == "--frames") frames = std::max(1, std::atoi(argv[++i]));
    else if (std::string(argv[i]) == "--iterations") per_frame = {std::max(1, std::atoi(argv[++i]))};
  }
  try {
    const Params p;
    const double dt = p.dynamics.dt;
    std::printf("bench_scene: 640 x 480, scene clock at %.0f Hz, %d timed frames; baseline: %d iterations per frame\n",
                kFrameRate, frames, kBaselineIterations);
    std::printf("%6s %8s %8s %8s %10s %12s %9s %9s %9s %14s %14s\n", "it/fr", "objects", "listed", "list s",
                "ms/frame", "baseline ms", "revisit", "search", "verify", "mean period s", "worst period s");
    for (int kIterationsPerFrame : per_frame)
    for (int n : {1, 5, 10}) {
      const double clock_dt = 1.0 / (kFrameRate * kIterationsPerFrame);
      Memory memory(p);
      for (int k = 0; k < n; ++k) {
        const Look l = look(k);
        memory.learn(neurodyn_test::syntheticObject({128, 128}, {63.5, 63.5}, 0, l.a, l.b, l.variant),
                     "obj" + std::to_string(k), {63.5, 63.5});
      }
      // Five columns, two rows, 125 px apart.
      cv::Mat img(480, 640, CV_8UC3, cv::Scalar::all(0));
      for (int k = 0; k < n; ++k) {
        const Look l = look(k);
        const cv::Point2d at(70 + 125 * (k % 5), 130 + 220 * (k / 5));
        img = cv::max(img, neurodyn_test::syntheticObject(img.size(), at, 15.0 * k, l.a, l.b, l.variant));
      }
      // Each frame is new maps (a video), the same picture.
      SceneTracker tracker(p);
      FeatureMaps maps = computeFeatures(img, p.features);
      for (int i = 0; i < 1500 && static_cast<int>(tracker.entries().size()) < n; ++i) {
        if (i % kIterationsPerFrame == 0) maps = computeFeatures(img, p.features);
        tracker.step(maps, memory, dt, clock_dt);
      }
      const std::size_t listed = tracker.entries().size();
      double list_s = 0;  // when the last of them was first seen [s, scene clock]
      for (const SceneEntry& e : tracker.entries()) list_s = std::max(list_s, e.first_seen);
      std::map<int, double> last;  // each entry's last confirmation [s, scene clock]
      for (const SceneEntry& e : tracker.entries()) last[e.id] = e.last_confirmed;
      const double clock_start = tracker.clock();
      std::vector<double> gaps;
      int revisit = 0, search = 0, verify = 0;
      double scene_ms = 0;
      for (int f = 0; f < frames; ++f) {
        const auto t0 = Clock::now();
        maps = computeFeatures(img, p.features);
        for (int i = 0; i < kIterationsPerFrame; ++i) {
          const SceneStep s = tracker.step(maps, memory, dt, clock_dt);
          revisit += s.activity == SceneStep::Activity::kRevisit;
          search += s.activity == SceneStep::Activity::kSearch;
          verify += s.activity == SceneStep::Activity::kVerify;
          for (const SceneEntry& e : tracker.entries()) {
            auto it = last.find(e.id);
            if (it == last.end() || e.last_confirmed <= it->second) continue;
            gaps.push_back(e.last_confirmed - it->second);
            it->second = e.last_confirmed;
          }
        }
        scene_ms += ms(Clock::now() - t0);
      }
      // An entry not confirmed since the timing began: its gap so far.
      for (const auto& [id, t] : last)
        if (t < clock_start) gaps.push_back(tracker.clock() - t);
      // Baseline: the recogniser alone, tracking (the fields already settled on one object).
      Recognizer rec(p);
      maps = computeFeatures(img, p.features);
      for (int i = 0; i < 60; ++i) rec.step(maps, memory, dt);
      double base_ms = 0;
      for (int f = 0; f < frames; ++f) {
        const auto t0 = Clock::now();
        maps = computeFeatures(img, p.features);
        for (int i = 0; i < kBaselineIterations; ++i) rec.step(maps, memory, dt);
        base_ms += ms(Clock::now() - t0);
      }
      const int total = frames * kIterationsPerFrame;
      double mean = 0, worst = 0;
      for (double g : gaps) mean += g / gaps.size(), worst = std::max(worst, g);
      std::printf("%6d %8d %8zu %8.2f %10.2f %12.2f %8.0f%% %8.0f%% %8.0f%% %14.2f %14.2f\n", kIterationsPerFrame, n,
                  listed, list_s, scene_ms / frames,
                  base_ms / frames, 100.0 * revisit / total, 100.0 * search / total, 100.0 * verify / total, mean,
                  worst);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_scene: %s\n", e.what());
    return 1;
  }
  return 0;
}
