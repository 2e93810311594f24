// coil_manifest: the image helpers: random draws, COIL files, object masks and cut-outs, pasting,
// procedural backgrounds and distractors.
#include "coil_manifest.h"

namespace neurodyn::coil_manifest {

// -------------------------------------------------------------------------------------------------
// Small helpers
// -------------------------------------------------------------------------------------------------

int uniformInt(std::mt19937& rng, int lo, int hi) {
  return std::uniform_int_distribution<int>(lo, hi)(rng);
}

double uniformReal(std::mt19937& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

std::string label(int object) { return "obj" + std::to_string(object); }

fs::path coilFile(const fs::path& coil, int object, int view) {
  return coil / ("obj" + std::to_string(object) + "__" + std::to_string(view) + ".png");
}

cv::Mat3b loadView(const fs::path& coil, int object, int view) {
  const fs::path file = coilFile(coil, object, view);
  cv::Mat3b img = cv::imread(file.string(), cv::IMREAD_COLOR);
  if (img.empty()) throw Error("cannot read " + file.string());
  return img;
}

void writeImage(const fs::path& out, const std::string& relative, const cv::Mat& img) {
  const fs::path file = out / relative;
  if (!cv::imwrite(file.string(), img)) throw Error("cannot write " + file.string());
}

/// "31-100" or "31,35,40-45" for a sorted list.
std::string formatObjects(const std::vector<int>& objects) {
  std::string s;
  for (std::size_t i = 0; i < objects.size();) {
    std::size_t j = i;
    while (j + 1 < objects.size() && objects[j + 1] == objects[j] + 1) ++j;
    if (!s.empty()) s += ",";
    s += std::to_string(objects[i]);
    if (j > i) s += "-" + std::to_string(objects[j]);
    i = j + 1;
  }
  return s;
}

/// HSV (hue in degrees, s and v in [0,1]) to a BGR colour in [0,255].
cv::Vec3f bgrFromHsv(double h, double s, double v) {
  h = std::fmod(std::fmod(h, 360.0) + 360.0, 360.0);
  const double c = v * s, x = c * (1 - std::abs(std::fmod(h / 60.0, 2.0) - 1)), m = v - c;
  double r = 0, g = 0, b = 0;
  switch (static_cast<int>(h / 60.0)) {
    case 0: r = c; g = x; break;
    case 1: r = x; g = c; break;
    case 2: g = c; b = x; break;
    case 3: g = x; b = c; break;
    case 4: r = x; b = c; break;
    default: r = c; b = x; break;
  }
  return cv::Vec3f(static_cast<float>((b + m) * 255), static_cast<float>((g + m) * 255),
                   static_cast<float>((r + m) * 255));
}

cv::Scalar scalar(const cv::Vec3f& c) { return cv::Scalar(c[0], c[1], c[2]); }

// Function arguments are evaluated in an unspecified order, so draws that feed one call are made in
// separate statements: the same seed then writes the same files whatever the compiler.

/// A colour of the given hue with saturation and value drawn from [s_lo, s_hi], [v_lo, v_hi].
cv::Vec3f randomColour(std::mt19937& rng, double hue, double s_lo, double s_hi, double v_lo,
                       double v_hi) {
  const double s = uniformReal(rng, s_lo, s_hi);
  const double v = uniformReal(rng, v_lo, v_hi);
  return bgrFromHsv(hue, s, v);
}

cv::Point2d randomPoint(std::mt19937& rng, double x_lo, double x_hi, double y_lo, double y_hi) {
  const double x = uniformReal(rng, x_lo, x_hi);
  const double y = uniformReal(rng, y_lo, y_hi);
  return {x, y};
}

// -------------------------------------------------------------------------------------------------
// Object mask, cut-out, rotation, pasting
// -------------------------------------------------------------------------------------------------

cv::Point2d centroid(const cv::Mat1b& mask) {
  const cv::Moments m = cv::moments(mask, true);
  if (m.m00 <= 0) throw Error("centroid of an empty mask");
  return {m.m10 / m.m00, m.m01 / m.m00};
}

cv::Mat1b objectMask(const cv::Mat3b& img) {
  std::vector<cv::Mat1b> ch;
  cv::split(img, ch);
  cv::Mat1b brightest = cv::max(cv::max(ch[0], ch[1]), ch[2]);
  cv::Mat1b mask = brightest > kObjectThreshold;
  cv::morphologyEx(mask, mask, cv::MORPH_OPEN,
                   cv::getStructuringElement(cv::MORPH_RECT, {kOpenKernel, kOpenKernel}));
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  int largest = 0;
  for (int k = 1; k < n; ++k) largest = std::max(largest, stats.at<int>(k, cv::CC_STAT_AREA));
  std::vector<std::uint8_t> keep(n, 0);
  for (int k = 1; k < n; ++k) {
    const int area = stats.at<int>(k, cv::CC_STAT_AREA);
    keep[k] = (area == largest || area > kKeepComponentFraction * largest) ? 255 : 0;
  }
  cv::Mat1b out(mask.size());
  for (int r = 0; r < out.rows; ++r)
    for (int c = 0; c < out.cols; ++c) out(r, c) = keep[labels.at<int>(r, c)];
  return out;
}

CutOut cropToMask(const cv::Mat3b& img, const cv::Mat1b& mask) {
  const cv::Rect box = cv::boundingRect(mask);
  if (box.empty()) throw Error("no object found in the image");
  CutOut cut{img(box).clone(), mask(box).clone(), {}};
  cut.centre = centroid(cut.mask);
  return cut;
}

CutOut cutOut(const cv::Mat3b& img) { return cropToMask(img, objectMask(img)); }

/// Turns the cut-out about its centroid by angle_deg (ccw as displayed) and scales it about the same
/// point by `scale`. The working patch is a square whose half-side is the centroid's distance to the
/// farthest patch corner (times the scale when it enlarges), so nothing is clipped.
/// Image bilinear (the border replicated so edges do not darken; smoothed first when it shrinks, so
/// that fine texture does not alias), mask nearest.
CutOut transformCutOut(const CutOut& cut, double angle_deg, double scale) {
  if (angle_deg == 0 && scale == 1) return cut;
  double reach = 0;
  for (const cv::Point2d corner : {cv::Point2d(0, 0), cv::Point2d(cut.mask.cols, 0),
                                   cv::Point2d(0, cut.mask.rows),
                                   cv::Point2d(cut.mask.cols, cut.mask.rows)})
    reach = std::max(reach, cv::norm(corner - cut.centre));
  const int half = static_cast<int>(std::ceil(reach * std::max(1.0, scale))) + 2;
  const int side = 2 * half + 1;
  const int left = half - static_cast<int>(std::floor(cut.centre.x));
  const int top = half - static_cast<int>(std::floor(cut.centre.y));
  const int right = side - left - cut.mask.cols, bottom = side - top - cut.mask.rows;
  cv::Mat3b img;
  cv::Mat1b mask;
  cv::copyMakeBorder(cut.image, img, top, bottom, left, right, cv::BORDER_REPLICATE);
  if (scale < 1) {
    // The Gaussian that takes the sampling to the new pixel size: sigma^2 = (1/s^2 - 1) / 4 [px^2].
    const double sigma = 0.5 * std::sqrt(1.0 / (scale * scale) - 1.0);
    cv::GaussianBlur(img, img, cv::Size(0, 0), sigma, sigma, cv::BORDER_REPLICATE);
  }
  cv::copyMakeBorder(cut.mask, mask, top, bottom, left, right, cv::BORDER_CONSTANT, 0);
  const cv::Point2f pivot(static_cast<float>(cut.centre.x + left),
                          static_cast<float>(cut.centre.y + top));
  const cv::Mat turn = cv::getRotationMatrix2D(pivot, angle_deg, scale);
  cv::Mat3b img_r;
  cv::Mat1b mask_r;
  cv::warpAffine(img, img_r, turn, img.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  cv::warpAffine(mask, mask_r, turn, mask.size(), cv::INTER_NEAREST, cv::BORDER_CONSTANT, 0);
  return cropToMask(img_r, mask_r);
}

CutOut rotateCutOut(const CutOut& cut, double angle_deg) { return transformCutOut(cut, angle_deg, 1.0); }

/// The mask the cut-out would cover at top-left tl, canvas-sized.
cv::Mat1b placedMask(cv::Size canvas, const CutOut& cut, cv::Point tl) {
  cv::Mat1b out = cv::Mat1b::zeros(canvas);
  const cv::Rect dst = cv::Rect(tl, cut.mask.size()) & cv::Rect({0, 0}, canvas);
  if (!dst.empty()) cut.mask(dst - tl).copyTo(out(dst));
  return out;
}

/// Pastes only the masked pixels of the cut-out with its top-left at tl; returns the pasted mask.
cv::Mat1b paste(cv::Mat3b& canvas, const CutOut& cut, cv::Point tl) {
  const cv::Rect dst = cv::Rect(tl, cut.mask.size()) & cv::Rect({0, 0}, canvas.size());
  if (!dst.empty()) cut.image(dst - tl).copyTo(canvas(dst), cut.mask(dst - tl));
  return placedMask(canvas.size(), cut, tl);
}

/// Pixels where the cut-out at tl meets a canvas-sized mask.
int overlap(const cv::Mat1b& canvas_mask, const CutOut& cut, cv::Point tl) {
  const cv::Rect dst = cv::Rect(tl, cut.mask.size()) & cv::Rect({0, 0}, canvas_mask.size());
  if (dst.empty()) return 0;
  cv::Mat1b both;
  cv::bitwise_and(canvas_mask(dst), cut.mask(dst - tl), both);
  return cv::countNonZero(both);
}

/// Top-left putting the centroid as close as the pixel grid allows to `centre`.
cv::Point topLeftFor(const CutOut& cut, cv::Point2d centre) {
  return {static_cast<int>(std::lround(centre.x - cut.centre.x)),
          static_cast<int>(std::lround(centre.y - cut.centre.y))};
}

/// Uniform top-left keeping the whole mask `margin` px inside the canvas; along an axis where the
/// object cannot fit, it is centred instead.
cv::Point randomTopLeft(std::mt19937& rng, const CutOut& cut, cv::Size canvas, int margin) {
  const cv::Point centred = topLeftFor(cut, {(canvas.width - 1) / 2.0, (canvas.height - 1) / 2.0});
  const int x_hi = canvas.width - margin - cut.mask.cols;
  const int y_hi = canvas.height - margin - cut.mask.rows;
  const int x = x_hi >= margin ? uniformInt(rng, margin, x_hi) : centred.x;
  const int y = y_hi >= margin ? uniformInt(rng, margin, y_hi) : centred.y;
  return {x, y};
}

/// Moves tl so the mask lies `margin` px inside the canvas, where it fits.
cv::Point clampTopLeft(const CutOut& cut, cv::Point tl, cv::Size canvas, int margin) {
  const int x_hi = canvas.width - margin - cut.mask.cols;
  const int y_hi = canvas.height - margin - cut.mask.rows;
  if (x_hi >= margin) tl.x = std::clamp(tl.x, margin, x_hi);
  if (y_hi >= margin) tl.y = std::clamp(tl.y, margin, y_hi);
  return tl;
}

// -------------------------------------------------------------------------------------------------
// Procedural clutter
// -------------------------------------------------------------------------------------------------

/// Zero-mean, unit-variance gaussian-blurred noise with blur `sigma` [px]. The noise is drawn on a
/// grid of about sigma/4 px cells and blurred there: the same low-frequency field as blurring
/// full-resolution noise, for a fraction of the random draws.
cv::Mat1f blurredNoise(std::mt19937& rng, cv::Size size, double sigma) {
  const double cell = std::max(1.0, sigma / 4.0);
  const cv::Size coarse(std::max(2, static_cast<int>(std::ceil(size.width / cell))),
                        std::max(2, static_cast<int>(std::ceil(size.height / cell))));
  std::normal_distribution<float> normal(0.0f, 1.0f);
  cv::Mat1f noise(coarse);
  for (float& v : noise) v = normal(rng);
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), sigma / cell, sigma / cell, cv::BORDER_REFLECT);
  cv::Mat1f field;
  cv::resize(noise, field, size, 0, 0, cv::INTER_LINEAR);
  cv::Scalar mean, stddev;
  cv::meanStdDev(field, mean, stddev);
  field = (field - mean[0]) / std::max(stddev[0], 1e-6);
  return field;
}

/// A colour of moderate saturation and mid brightness, for background blobs and shapes.
cv::Vec3f backgroundColour(std::mt19937& rng) {
  const double hue = uniformReal(rng, 0, 360);
  return randomColour(rng, hue, 0.3, 0.7, 0.25, 0.6);
}

/// Half-transparent random lines, rotated rectangles and stripe bands over the blobs.
void drawBackgroundShapes(std::mt19937& rng, cv::Mat3f& bg) {
  cv::Mat3f overlay = bg.clone();
  const int n = uniformInt(rng, 3, 6);
  const int w = bg.cols, h = bg.rows;
  for (int k = 0; k < n; ++k) {
    const cv::Scalar colour = scalar(backgroundColour(rng));
    switch (uniformInt(rng, 0, 2)) {
      case 0: {  // a line crossing the scene
        const cv::Point2d a = randomPoint(rng, -20, w + 20, -20, h + 20);
        const cv::Point2d b = randomPoint(rng, -20, w + 20, -20, h + 20);
        cv::line(overlay, a, b, colour, uniformInt(rng, 1, 4), cv::LINE_AA);
        break;
      }
      case 1: {  // a filled rotated rectangle
        const cv::Point2d centre = randomPoint(rng, 0, w, 0, h);
        const cv::Point2d sides = randomPoint(rng, 20, 120, 10, 60);
        const double tilt = uniformReal(rng, 0, 180);
        const cv::RotatedRect box(cv::Point2f(centre), cv::Size2f(sides), static_cast<float>(tilt));
        cv::Point2f corners[4];
        box.points(corners);
        std::vector<cv::Point> poly;
        for (const auto& p : corners) poly.emplace_back(cvRound(p.x), cvRound(p.y));
        cv::fillConvexPoly(overlay, poly, colour, cv::LINE_AA);
        break;
      }
      default: {  // a band of parallel stripes
        const double theta = uniformReal(rng, 0, CV_PI);
        const cv::Point2d dir(std::cos(theta), std::sin(theta)), normal(-dir.y, dir.x);
        const cv::Point2d start = randomPoint(rng, 0, w, 0, h);
        const double spacing = uniformReal(rng, 6, 14);
        const int count = uniformInt(rng, 4, 10), thickness = uniformInt(rng, 1, 3);
        const double reach = w + h;  // lines long enough to cross the scene
        for (int s = 0; s < count; ++s) {
          const cv::Point2d c = start + normal * (s * spacing);
          cv::line(overlay, c - dir * reach, c + dir * reach, colour, thickness, cv::LINE_AA);
        }
        break;
      }
    }
  }
  cv::addWeighted(bg, 1.0 - kBgShapeAlpha, overlay, kBgShapeAlpha, 0.0, bg);
}

/// A fresh textured background: soft colour blobs (three palette colours mixed by blurred noise at
/// a coarse and a fine scale), a few half-transparent shapes, mild pixel noise; brightness kept in
/// [kBgMeanMin, kBgMeanMax] so the pasted objects stay visible.
cv::Mat3b texturedBackground(std::mt19937& rng, cv::Size size) {
  constexpr int kPalette = 3;
  std::array<cv::Vec3f, kPalette> palette;
  std::array<cv::Mat1f, kPalette> weight;
  for (int k = 0; k < kPalette; ++k) {
    palette[k] = backgroundColour(rng);
    const cv::Mat1f coarse = blurredNoise(rng, size, uniformReal(rng, 20, 36));
    const cv::Mat1f fine = blurredNoise(rng, size, uniformReal(rng, 5, 9));
    const cv::Mat1f field = coarse + 0.5 * fine;
    cv::exp(kBgBlobContrast * field, weight[k]);
  }
  cv::Mat3f bg(size);
  for (int r = 0; r < size.height; ++r)
    for (int c = 0; c < size.width; ++c) {
      cv::Vec3f sum(0, 0, 0);
      float total = 0;
      for (int k = 0; k < kPalette; ++k) {
        sum += weight[k](r, c) * palette[k];
        total += weight[k](r, c);
      }
      bg(r, c) = sum / total;
    }
  drawBackgroundShapes(rng, bg);
  std::normal_distribution<float> noise(0.0f, static_cast<float>(kBgPixelNoise));
  for (cv::Vec3f& p : bg)
    for (int c = 0; c < 3; ++c) p[c] += noise(rng);
  const cv::Scalar m = cv::mean(bg);
  const double brightness = (m[0] + m[1] + m[2]) / 3.0;
  if (brightness > 0) bg *= std::clamp(brightness, kBgMeanMin, kBgMeanMax) / brightness;
  cv::Mat3b out;
  bg.convertTo(out, CV_8U);  // saturates
  return out;
}

/// Fills the patch with stripes, checks or dots of `second` over `base`.
void drawDistractorTexture(std::mt19937& rng, cv::Mat3b& patch, const cv::Vec3f& base,
                           const cv::Vec3f& second) {
  patch.setTo(scalar(base));
  const int kind = uniformInt(rng, 0, 2);
  if (kind == 2) {  // dots on a grid with a random phase
    const int spacing = uniformInt(rng, 8, 14);
    const int radius = uniformInt(rng, 2, spacing / 3);
    const int ox = uniformInt(rng, 0, spacing - 1), oy = uniformInt(rng, 0, spacing - 1);
    for (int y = oy; y < patch.rows + spacing; y += spacing)
      for (int x = ox; x < patch.cols + spacing; x += spacing)
        cv::circle(patch, {x, y}, radius, scalar(second), cv::FILLED, cv::LINE_AA);
    return;
  }
  // Stripes or checks in coordinates turned by a random angle.
  const double theta = uniformReal(rng, 0, CV_PI);
  const double cs = std::cos(theta), sn = std::sin(theta);
  const double period = uniformReal(rng, 6, 16);
  const cv::Vec3b colour(cv::saturate_cast<uchar>(second[0]), cv::saturate_cast<uchar>(second[1]),
                         cv::saturate_cast<uchar>(second[2]));
  for (int y = 0; y < patch.rows; ++y)
    for (int x = 0; x < patch.cols; ++x) {
      const double u = (x * cs + y * sn) / period, v = (-x * sn + y * cs) / period;
      const long cell = static_cast<long>(std::floor(u)) + static_cast<long>(std::floor(v));
      const bool on = kind == 0 ? (u - std::floor(u)) < 0.5 : (cell & 1) != 0;
      if (on) patch(y, x) = colour;
    }
}

/// A procedural distractor: ellipse, rotated rectangle or random convex polygon whose longest
/// extent is 50-110 px, a textured fill and a dark 2 px outline.
CutOut proceduralDistractor(std::mt19937& rng) {
  const int size = uniformInt(rng, kDistractorMinSize, kDistractorMaxSize);
  // Room for a rectangle's diagonal (at most sqrt(2) * its long side) and the outline.
  const int side = static_cast<int>(std::ceil(size * std::sqrt(2.0))) + 2 * kDistractorOutline + 4;
  const cv::Point2f mid((side - 1) / 2.0f, (side - 1) / 2.0f);
  const double radius = size / 2.0;

  // The outline of the shape as a polygon, so fill, mask and outline share one geometry.
  std::vector<cv::Point> poly;
  switch (uniformInt(rng, 0, 2)) {
    case 0: {  // ellipse, major axis = size
      const int minor = static_cast<int>(std::lround(radius * uniformReal(rng, 0.45, 1.0)));
      cv::ellipse2Poly(mid, {static_cast<int>(std::lround(radius)), minor},
                       uniformInt(rng, 0, 179), 0, 360, 4, poly);
      break;
    }
    case 1: {  // rotated rectangle, long side = size
      const float width = static_cast<float>(size * uniformReal(rng, 0.35, 0.9));
      const cv::RotatedRect box(mid, cv::Size2f(static_cast<float>(size), width),
                                static_cast<float>(uniformReal(rng, 0, 180)));
      cv::Point2f corners[4];
      box.points(corners);
      for (const auto& p : corners) poly.emplace_back(cvRound(p.x), cvRound(p.y));
      break;
    }
    default: {  // convex hull of random points in a circle of diameter size
      std::vector<cv::Point> points;
      const int n = uniformInt(rng, 5, 10);
      for (int k = 0; k < n; ++k) {
        const double a = uniformReal(rng, 0, 2 * CV_PI), r = radius * uniformReal(rng, 0.7, 1.0);
        points.emplace_back(cvRound(mid.x + r * std::cos(a)), cvRound(mid.y + r * std::sin(a)));
      }
      cv::convexHull(points, poly);
      break;
    }
  }

  const double hue = uniformReal(rng, 0, 360);
  const cv::Vec3f base = randomColour(rng, hue, 0.5, 0.9, 0.55, 0.95);
  const double contrast_hue = hue + uniformReal(rng, 90, 270);  // the pattern stands out
  const cv::Vec3f second = randomColour(rng, contrast_hue, 0.4, 0.9, 0.3, 0.95);
  const cv::Vec3f dark = bgrFromHsv(hue, 0.3, uniformReal(rng, 0.04, 0.15));

  cv::Mat3b img(side, side);
  drawDistractorTexture(rng, img, base, second);
  cv::Mat1b mask = cv::Mat1b::zeros(side, side);
  cv::fillConvexPoly(mask, poly, 255);
  cv::polylines(mask, poly, true, 255, kDistractorOutline);  // the outline belongs to the object
  cv::polylines(img, poly, true, scalar(dark), kDistractorOutline, cv::LINE_AA);
  return cropToMask(img, mask);
}

std::vector<int> allViews() {
  std::vector<int> v(kViewCount);
  for (int k = 0; k < kViewCount; ++k) v[k] = k * kViewStep;
  return v;
}

}  // namespace neurodyn::coil_manifest
