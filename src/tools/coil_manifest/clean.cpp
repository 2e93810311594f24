// coil_manifest: clean2 and clean4, the original files.
#include "coil_manifest.h"

namespace neurodyn::coil_manifest {

/// At most `cap` elements spread evenly over `v` (all when cap is 0 or large enough).
std::vector<int> capEvenly(const std::vector<int>& v, int cap) {
  if (cap <= 0 || cap >= static_cast<int>(v.size())) return v;
  std::vector<int> out;
  for (int k = 0; k < cap; ++k) out.push_back(v[k * v.size() / cap]);
  return out;
}

/// clean2 / clean4: the original files; learned views as train rows, every other view as a test.
namespace {

Result cleanProtocol(const Options& opt, const std::vector<int>& train_views) {
  Result res;
  const fs::path coil = fs::absolute(opt.coil).lexically_normal();
  std::vector<int> test_views;
  for (int v : allViews())
    if (std::find(train_views.begin(), train_views.end(), v) == train_views.end())
      test_views.push_back(v);
  test_views = capEvenly(test_views, opt.views_per_object);
  for (int obj : opt.objects) {
    auto row = [&](bool train, int view) {
      const cv::Point2d c = centroid(objectMask(loadView(coil, obj, view)));
      return Row{train, coilFile(coil, obj, view).string(), label(obj), c, 0.0};
    };
    for (int v : train_views) res.train.push_back(row(true, v));
    for (int v : test_views) res.test.push_back(row(false, v));
  }
  return res;
}

}  // namespace

Result clean2Protocol(const Options& opt, std::mt19937&) { return cleanProtocol(opt, {0, 180}); }
Result clean4Protocol(const Options& opt, std::mt19937&) { return cleanProtocol(opt, {0, 90, 180, 270}); }

}  // namespace neurodyn::coil_manifest
