// coil_manifest: pairs, two touching objects.
#include "coil_manifest.h"

namespace neurodyn::coil_manifest {

namespace {

/// A random derangement: partner[i] != i for every i, each object once on either side.
std::vector<int> derangement(std::mt19937& rng, int n) {
  std::vector<int> p(n);
  std::iota(p.begin(), p.end(), 0);
  auto fixed_point = [&p] {
    for (std::size_t i = 0; i < p.size(); ++i)
      if (p[i] == static_cast<int>(i)) return true;
    return false;
  };
  do std::shuffle(p.begin(), p.end(), rng);
  while (fixed_point());  // about e draws on average
  return p;
}

double pairAngle(std::mt19937& rng) {
  const int steps = static_cast<int>(std::lround(kPairMaxAngle / kPairAngleStep));
  return uniformInt(rng, -steps, steps) * kPairAngleStep;
}

}  // namespace

/// pairs: the learned views as in placed; tests of two touching objects, i on the left and j slid
/// in from the right until its mask meets i's dilated mask.
Result pairsProtocol(const Options& opt, std::mt19937& rng) {
  Result res;
  res.train = placedTrainRows(opt);
  struct Arrangement { int view_i, view_j; };
  const std::array<Arrangement, 2> arrangements = {{{0, 0}, {5, 355}}};
  const cv::Size canvas_size(kPairWidth, kPairHeight);
  const cv::Mat touch = cv::getStructuringElement(cv::MORPH_RECT, {3, 3});
  const std::vector<int> partner = derangement(rng, static_cast<int>(opt.objects.size()));
  for (std::size_t a = 0; a < opt.objects.size(); ++a) {
    const int obj_i = opt.objects[a], obj_j = opt.objects[partner[a]];
    const auto chosen = capFirst(arrangements, opt.views_per_object);
    for (std::size_t k = 0; k < chosen.size(); ++k) {
      const double angle_i = pairAngle(rng), angle_j = pairAngle(rng);
      const CutOut ci = rotateCutOut(cutOut(loadView(opt.coil, obj_i, chosen[k].view_i)), angle_i);
      const CutOut cj = rotateCutOut(cutOut(loadView(opt.coil, obj_j, chosen[k].view_j)), angle_j);

      const double left_x = kPairLeftX + uniformInt(rng, -kPairJitter, kPairJitter);
      cv::Point tl_i =
          clampTopLeft(ci, topLeftFor(ci, {left_x, kPairY}), canvas_size, kSceneMargin);
      cv::Mat1b reach_i;
      cv::dilate(placedMask(canvas_size, ci, tl_i), reach_i, touch);

      // Slide j in from the right. Every position right of i's dilated box is contact-free, so the
      // slide starts just there; it stops at first contact, or when j's centroid reaches i's.
      const double dy = uniformInt(rng, -kPairMaxDy, kPairMaxDy);
      cv::Point tl_j =
          clampTopLeft(cj, topLeftFor(cj, {0.0, kPairY + dy}), canvas_size, kSceneMargin);
      tl_j.x = tl_i.x + ci.mask.cols + 1;
      const double stop_x = tl_i.x + ci.centre.x;
      while (overlap(reach_i, cj, tl_j) == 0 && tl_j.x + cj.centre.x > stop_x) --tl_j.x;
      if (overlap(reach_i, cj, tl_j) == 0) ++res.pairs_without_contact;

      // Two wide objects may run off the right edge: shift the pair left as far as i allows.
      const int excess = tl_j.x + cj.mask.cols - (kPairWidth - kSceneMargin);
      const int shift = std::min(excess, tl_i.x - kSceneMargin);
      if (shift > 0) {
        tl_i.x -= shift;
        tl_j.x -= shift;
        ++res.pairs_shifted;
      }

      cv::Mat3b canvas = cv::Mat3b::zeros(canvas_size);
      const cv::Mat1b mask_i = paste(canvas, ci, tl_i);
      const cv::Mat1b mask_j = paste(canvas, cj, tl_j);
      const std::string image = "images/pair_" + label(obj_i) + "_" + label(obj_j) + "_" +
                                std::to_string(k) + ".png";
      writeImage(opt.out, image, canvas);
      res.test.push_back({false, image, label(obj_i), centroid(mask_i), angle_i});
      res.test.push_back({false, image, label(obj_j), centroid(mask_j), angle_j});
    }
  }
  return res;
}

}  // namespace neurodyn::coil_manifest
