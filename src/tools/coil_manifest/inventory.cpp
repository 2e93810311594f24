// coil_manifest: scene, four objects apart on a texture (the scene inventory's protocol).
#include "coil_manifest.h"

namespace neurodyn::coil_manifest {

namespace {

constexpr int kInventorySide = 384;          // the scene's canvas is square
constexpr int kInventoryObjects = 4;         // objects per scene, one per quadrant
constexpr int kInventoryRounds = 2;          // scenes each object appears in (--views-per-object)
constexpr int kInventoryGap = 8;             // [px] free border inside each quadrant: objects stay apart
constexpr double kInventoryMaxAngle = 40;    // [deg] in-plane turn of each object
const std::array<int, 3> kInventoryViews = {0, 5, 355};  // the learned view and its two neighbours

}  // namespace

/// scene: the learned views as in placed; tests of four different objects, each turned by a random
/// angle and put at a random place inside its own quadrant of a textured 384 x 384 canvas, so that
/// they never touch. Every object is in `rounds` scenes (objects shuffled, then taken four at a time;
/// the last scene of a round is filled up with objects from the round's start).
Result inventoryProtocol(const Options& opt, std::mt19937& rng) {
  Result res;
  res.train = placedTrainRows(opt);
  const cv::Size canvas_size(kInventorySide, kInventorySide);
  const int half = kInventorySide / 2;
  const int rounds = opt.views_per_object > 0 ? opt.views_per_object : kInventoryRounds;
  const int n = static_cast<int>(opt.objects.size());
  int scene_index = 0;
  for (int round = 0; round < rounds; ++round) {
    std::vector<int> order(n);
    std::iota(order.begin(), order.end(), 0);
    std::shuffle(order.begin(), order.end(), rng);
    for (int first = 0; first < n; first += kInventoryObjects) {
      cv::Mat3b canvas = texturedBackground(rng, canvas_size);
      std::vector<Row> rows;
      std::string name;
      for (int k = 0; k < kInventoryObjects && k < n; ++k) {
        const int obj = opt.objects[order[(first + k) % n]];
        const int view = kInventoryViews[uniformInt(rng, 0, static_cast<int>(kInventoryViews.size()) - 1)];
        const int steps = static_cast<int>(std::lround(kInventoryMaxAngle / kPairAngleStep));
        const double angle = uniformInt(rng, -steps, steps) * kPairAngleStep;
        const CutOut cut = rotateCutOut(cutOut(loadView(opt.coil, obj, view)), angle);
        // Its quadrant, less the gap on every side; centred where the object is larger than that.
        const cv::Rect quadrant((k % 2) * half + kInventoryGap, (k / 2) * half + kInventoryGap,
                                half - 2 * kInventoryGap, half - 2 * kInventoryGap);
        const int x_hi = quadrant.x + quadrant.width - cut.mask.cols;
        const int y_hi = quadrant.y + quadrant.height - cut.mask.rows;
        const int x = x_hi >= quadrant.x ? uniformInt(rng, quadrant.x, x_hi)
                                         : quadrant.x + (quadrant.width - cut.mask.cols) / 2;
        const int y = y_hi >= quadrant.y ? uniformInt(rng, quadrant.y, y_hi)
                                         : quadrant.y + (quadrant.height - cut.mask.rows) / 2;
        const cv::Mat1b pasted = paste(canvas, cut, {x, y});
        if (cv::countNonZero(pasted) == 0) continue;
        rows.push_back({false, "", label(obj), centroid(pasted), angle});
        name += "_" + label(obj);
      }
      char prefix[32];
      std::snprintf(prefix, sizeof prefix, "images/scene_%03d", scene_index++);
      const std::string image = prefix + name + ".png";
      writeImage(opt.out, image, canvas);
      for (Row& r : rows) {
        r.image = image;
        res.test.push_back(r);
      }
    }
  }
  return res;
}

}  // namespace neurodyn::coil_manifest
