// coil_manifest: scaled, the learned view at other sizes.
#include "coil_manifest.h"

namespace neurodyn::coil_manifest {

/// scaled: the learned views centred as in placed; each test is view 0 again at one of kScales times
/// its size, its centroid moved up to kScaledMaxMove px from the canvas centre and turned up to
/// kScaledMaxAngle degrees, on black.
Result scaledProtocol(const Options& opt, std::mt19937& rng) {
  Result res;
  res.train = placedTrainRows(opt);
  res.with_scale = true;
  const cv::Size canvas_size(kScaledSide, kScaledSide);
  const int angle_steps = static_cast<int>(std::lround(kScaledMaxAngle / kPairAngleStep));
  for (int obj : opt.objects) {
    const CutOut cut = cutOut(loadView(opt.coil, obj, kLearnedView));
    for (double scale : capFirst(kScales, opt.views_per_object)) {
      const double angle = uniformInt(rng, -angle_steps, angle_steps) * kPairAngleStep;
      const double r = kScaledMaxMove * std::sqrt(uniformReal(rng, 0, 1));
      const double phi = uniformReal(rng, 0, 2 * CV_PI);
      const cv::Point2d centre((kScaledSide - 1) / 2.0 + r * std::cos(phi),
                               (kScaledSide - 1) / 2.0 + r * std::sin(phi));
      const CutOut shaped = transformCutOut(cut, angle, scale);
      const cv::Point tl = topLeftFor(shaped, centre);
      if (!cv::Rect({0, 0}, canvas_size).contains(tl) ||
          !cv::Rect({0, 0}, canvas_size).contains(tl + cv::Point(shaped.mask.cols - 1, shaped.mask.rows - 1)))
        ++res.scaled_clipped;
      cv::Mat3b canvas = cv::Mat3b::zeros(canvas_size);
      const cv::Mat1b pasted = paste(canvas, shaped, tl);
      const std::string image = "images/scaled_" + label(obj) + "_s" +
                                std::to_string(std::lround(scale * 100)) + ".png";
      writeImage(opt.out, image, canvas);
      Row row{false, image, label(obj), centroid(pasted), angle};
      row.scale = scale;
      res.test.push_back(row);
    }
  }
  return res;
}

}  // namespace neurodyn::coil_manifest
