// The table-rectified view's cost per 640 x 480 frame, printed (never asserted): building the view
// (homography) and warping a colour frame into it, against a plain copy and a resize of the same
// frame measured in the same run. Run on one core: taskset -c 0 bench_table_view [frames]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "neurodyn/core/features.h"
#include "neurodyn/core/table_view.h"

namespace {

template <class F> double medianMs(int n, F&& f) {
  std::vector<double> t;
  t.reserve(n);
  for (int i = 0; i < n; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    f(i);
    t.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

Eigen::Isometry3d head(double pan) {
  // The robot's head camera 0.9 m above the table, looking 0.55 m ahead, turned by `pan`.
  const Eigen::Vector3d eye(-0.45, 0.0, 0.9), at(0.10 * std::cos(pan), 0.55 * std::sin(pan), 0.0);
  const Eigen::Vector3d z = (at - eye).normalized(), x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear().col(0) = x;
  t.linear().col(1) = z.cross(x);
  t.linear().col(2) = z;
  t.translation() = eye;
  return t;
}

}  // namespace

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::max(10, std::atoi(argv[1])) : 500;
  const cv::Matx33d K(525, 0, 319.5, 0, 525, 239.5, 0, 0, 1);
  cv::Mat3b frame(480, 640);
  cv::randu(frame, cv::Scalar::all(0), cv::Scalar::all(255));
  cv::GaussianBlur(frame, frame, {5, 5}, 1.5);
  cv::Mat out, copy, small;
  neurodyn::TableViewParams p;  // 2 mm a pixel, 0.96 x 0.72 m: 480 x 360 px
  const double ms_copy = medianMs(n, [&](int) { frame.copyTo(copy); });
  const double ms_resize = medianMs(n, [&](int) { cv::resize(frame, small, {480, 360}, 0, 0, cv::INTER_LINEAR); });
  const double ms_make = medianMs(n, [&](int i) {
    volatile double s = neurodyn::TableView::make(K, head(0.001 * i), {1, 0}, p).viewToCamera()(0, 0);
    (void)s;
  });
  // A new homography every frame, as while the head moves.
  const double ms_warp = medianMs(n, [&](int i) { neurodyn::TableView::make(K, head(0.001 * i), {1, 0}, p).warp(frame, out); });
  // The same through TableWarper: a new homography every frame (the head moving), and one
  // homography (the head still).
  neurodyn::TableWarper warper;
  cv::Mat wout;
  const double ms_warper_moving =
      medianMs(n, [&](int i) { warper.warp(neurodyn::TableView::make(K, head(0.001 * i), {1, 0}, p), frame, wout); });
  const neurodyn::TableView still = neurodyn::TableView::make(K, head(0.0), {1, 0}, p);
  const double ms_warper_still = medianMs(n, [&](int) { warper.warp(still, frame, wout); });
  // The footprint's cut of the view's feature maps (the node's, each time the maps change: the
  // footprint brought to the maps and eroded, then every map cut), against the features themselves.
  const neurodyn::FeatureParams fp;
  warper.warp(neurodyn::TableView::make(K, head(0.3), {1, 0}, p), frame, wout);  // a view reaching past the picture
  const double ms_features = medianMs(n / 5 + 1, [&](int) { (void)neurodyn::computeFeatures(wout, fp); });
  const neurodyn::FeatureMaps maps = neurodyn::computeFeatures(wout, fp);
  const double ms_cut = medianMs(n, [&](int) {
    (void)neurodyn::maskedMaps(maps, neurodyn::seenMapMask(warper.seen(), maps, fp));
  });
  p.metres_per_pixel = 0.0015;
  const double ms_warp_fine = medianMs(n, [&](int i) { neurodyn::TableView::make(K, head(0.001 * i), {1, 0}, p).warp(frame, out); });
  std::printf("table view of a 640 x 480 bgr8 frame, median of %d frames [ms]:\n", n);
  std::printf("  baseline: copy %.3f, resize to 480 x 360 %.3f\n", ms_copy, ms_resize);
  std::printf("  homography from K and the camera pose: %.4f\n", ms_make);
  std::printf("  rectification (homography + warpPerspective) to 480 x 360 (2 mm/px): %.3f\n", ms_warp);
  std::printf("  rectification to 640 x 480 (1.5 mm/px): %.3f\n", ms_warp_fine);
  std::printf("  TableWarper (the node's), 480 x 360: head moving (new maps each frame) %.3f, head still %.3f\n",
              ms_warper_moving, ms_warper_still);
  std::printf("  features of the 480 x 360 view %.3f; their cut to the camera's footprint %.3f\n", ms_features, ms_cut);
  std::printf("  target: rectification within 1 ms per frame (the node's, head moving): %s\n",
              ms_warper_moving <= 1.0 ? "met" : "NOT met");
  return 0;
}
