// coil_manifest: placed and clutter, the learned view and its neighbours turned at random places, on
// black or on a textured background beside a distractor.
#include "coil_manifest.h"

namespace neurodyn::coil_manifest {

/// The learned view of every object, centred on a black kSceneSide canvas (placed, clutter, pairs).
std::vector<Row> placedTrainRows(const Options& opt) {
  std::vector<Row> rows;
  const cv::Size canvas_size(kSceneSide, kSceneSide);
  for (int obj : opt.objects) {
    const CutOut cut = cutOut(loadView(opt.coil, obj, kLearnedView));
    cv::Mat3b canvas = cv::Mat3b::zeros(canvas_size);
    const cv::Point tl = topLeftFor(cut, {(kSceneSide - 1) / 2.0, (kSceneSide - 1) / 2.0});
    const cv::Mat1b pasted = paste(canvas, cut, tl);
    const std::string image = "images/train_" + label(obj) + ".png";
    writeImage(opt.out, image, canvas);
    rows.push_back({true, image, label(obj), centroid(pasted), 0.0});
  }
  return rows;
}

namespace {

std::string poseName(int obj, int view, double angle) {
  return label(obj) + "_v" + std::to_string(view) + "_r" + std::to_string(std::lround(angle));
}

/// Puts the distractor next to the target without touching its mask: random placements inside the
/// canvas; the first one within kNearGap of the target and free of it wins. Failing that, the first
/// free one anywhere; failing that, the one overlapping least (the target is pasted on top anyway).
cv::Point placeDistractor(std::mt19937& rng, const CutOut& distractor, const cv::Mat1b& target,
                          Result& res) {
  cv::Mat1b near;
  cv::dilate(target, near, cv::getStructuringElement(cv::MORPH_ELLIPSE,
                                                     {2 * kNearGap + 1, 2 * kNearGap + 1}));
  bool have_free = false;
  cv::Point free_tl, best_tl;
  int best_overlap = -1;
  for (int t = 0; t < kDistractorTries; ++t) {
    const cv::Point tl = randomTopLeft(rng, distractor, target.size(), 0);
    const int o = overlap(target, distractor, tl);
    if (o == 0 && overlap(near, distractor, tl) > 0) return tl;
    if (o == 0 && !have_free) { have_free = true; free_tl = tl; }
    if (best_overlap < 0 || o < best_overlap) { best_overlap = o; best_tl = tl; }
  }
  if (have_free) { ++res.distractor_far; return free_tl; }
  ++res.distractor_overlaps;
  return best_tl;
}

/// placed / clutter: the learned views centred; tests of views 0, 5, 355 at -40, 0, +40 degrees at
/// random places, on black (placed) or on a textured background beside a distractor (clutter).
Result sceneProtocol(const Options& opt, std::mt19937& rng, bool clutter) {
  Result res;
  res.train = placedTrainRows(opt);
  const cv::Size canvas_size(kSceneSide, kSceneSide);
  const std::string prefix = clutter ? "images/clutter_" : "images/test_";
  for (int obj : opt.objects)
    for (int view : capFirst(kPlacedViews, opt.views_per_object)) {
      const CutOut cut = cutOut(loadView(opt.coil, obj, view));
      for (double angle : kPlacedAngles) {
        const CutOut turned = rotateCutOut(cut, angle);
        cv::Mat3b canvas =
            clutter ? texturedBackground(rng, canvas_size) : cv::Mat3b::zeros(canvas_size);
        const cv::Point tl = randomTopLeft(rng, turned, canvas_size, kSceneMargin);
        if (clutter) {
          const CutOut distractor = proceduralDistractor(rng);
          const cv::Mat1b target = placedMask(canvas_size, turned, tl);
          paste(canvas, distractor, placeDistractor(rng, distractor, target, res));
        }
        const cv::Mat1b pasted = paste(canvas, turned, tl);  // the target last, on top
        const std::string image = prefix + poseName(obj, view, angle) + ".png";
        writeImage(opt.out, image, canvas);
        res.test.push_back({false, image, label(obj), centroid(pasted), angle});
      }
    }
  return res;
}

}  // namespace

Result placedProtocol(const Options& opt, std::mt19937& rng) { return sceneProtocol(opt, rng, false); }
Result clutterProtocol(const Options& opt, std::mt19937& rng) { return sceneProtocol(opt, rng, true); }

}  // namespace neurodyn::coil_manifest
