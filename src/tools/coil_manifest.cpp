// coil_manifest: writes an evaluation manifest (split,image,label,x,y,angle) from COIL-100 views
// and, for the protocols that compose scenes, the scene images it names.
//
//   coil_manifest --coil DIR --objects 31-100 --protocol P --out DIR [--seed N]
//                 [--views-per-object K]
//
// Protocols (see usage()): clean2, clean4 (original files); placed, clutter, pairs, scene (composed
// scenes). All randomness comes from one std::mt19937 seeded with --seed and passed by reference,
// so the same command writes the same files.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "neurodyn/core/error.h"
#include "neurodyn/core/manifest.h"

namespace fs = std::filesystem;

namespace neurodyn::coil_manifest {

// -------------------------------------------------------------------------------------------------
// Constants
// -------------------------------------------------------------------------------------------------

// COIL-100: 72 views per object, 5 degrees apart on the turntable.
constexpr int kViewStep = 5;
constexpr int kViewCount = 72;
constexpr int kCoilObjects = 100;  // objects are numbered 1..100

// Object mask. The COIL background is a flat grey of about 26; 50 clears it and its sensor noise
// while keeping the dark parts of most objects.
constexpr int kObjectThreshold = 50;
constexpr int kOpenKernel = 3;  // removes isolated bright background pixels
// Objects in several pieces (a cup and its handle seen apart): keep every component above this
// fraction of the largest one, drop specks.
constexpr double kKeepComponentFraction = 0.05;

// Composed scenes.
constexpr int kSceneSide = 256;         // placed and clutter canvases are square
constexpr int kSceneMargin = 4;         // [px] free border around a randomly placed object
const std::array<int, 3> kPlacedViews = {0, 5, 355};        // learned view and its two neighbours
const std::array<double, 3> kPlacedAngles = {-40, 0, 40};   // in-plane turns [deg]
constexpr int kLearnedView = 0;

// Clutter distractor: a procedural object that no protocol can have learned.
constexpr int kDistractorMinSize = 50;   // [px] longest extent of the shape
constexpr int kDistractorMaxSize = 110;
constexpr int kDistractorOutline = 2;    // [px] dark outline
constexpr int kDistractorTries = 200;    // random placements before settling for the least overlap
constexpr int kNearGap = 16;             // [px] "next to the target": this close to its mask

// Clutter background.
constexpr double kBgMeanMin = 60, kBgMeanMax = 140;  // mean brightness: objects stay visible
constexpr double kBgBlobContrast = 1.6;              // how sharply the colour blobs separate
constexpr double kBgShapeAlpha = 0.5;                // lines and rectangles are half transparent
constexpr double kBgPixelNoise = 5;                  // [grey levels] standard deviation

// Pairs.
constexpr int kPairWidth = 384, kPairHeight = 256;
constexpr double kPairLeftX = 128, kPairY = 128;  // where the left object's centroid goes
constexpr int kPairJitter = 6;                    // [px] random shift of the left object in x
constexpr double kPairMaxAngle = 20;              // [deg] in-plane turn of each object
constexpr int kPairMaxDy = 20;                    // [px] vertical offset of the right object
// Pair angles are drawn on this grid [deg], so the angle written equals the angle applied.
constexpr double kPairAngleStep = 0.1;

// -------------------------------------------------------------------------------------------------
// Errors, options, rows
// -------------------------------------------------------------------------------------------------

/// A wrong command line (exit code 2); any other neurodyn::Error is a failure while running (1).
class UsageError : public Error {
public:
  explicit UsageError(const std::string& what) : Error(what) {}
};

enum class Protocol { kClean2, kClean4, kPlaced, kClutter, kPairs, kScene };

struct Options {
  fs::path coil;
  std::vector<int> objects;  // sorted, unique
  Protocol protocol = Protocol::kClean2;
  std::string protocol_name;
  fs::path out;
  std::uint32_t seed = 1;
  int views_per_object = 0;  // at most this many test views per object; 0 = all
};

struct Row {
  bool train = true;
  std::string image;
  std::string label;
  cv::Point2d centre;
  double angle = 0;
};

/// What a protocol produced, plus counts of the compromises it had to make.
struct Result {
  std::vector<Row> train, test;
  int distractor_overlaps = 0;  // clutter: distractor could only be placed overlapping the target
  int distractor_far = 0;       // clutter: no overlap-free placement next to the target was found
  int pairs_shifted = 0;        // pairs: scene shifted left so the right object is not clipped
  int pairs_without_contact = 0;
};

const char* usage() {
  return "usage: coil_manifest --coil DIR --objects LIST --protocol P --out DIR [--seed N]\n"
         "                     [--views-per-object K]\n"
         "  --coil DIR    COIL-100 folder with objN__A.png, A = 0,5,...,355\n"
         "  --objects     range and list of objects, e.g. 31-100 or 31,35,40-45\n"
         "  --protocol    clean2   learn views 0,180; test the 70 other original views\n"
         "                clean4   learn views 0,90,180,270; test the 68 other views\n"
         "                placed   learn view 0 centred on 256x256 black; test views 0,5,355\n"
         "                         turned -40,0,+40 deg at random places\n"
         "                clutter  as placed, on textured backgrounds beside a procedural\n"
         "                         distractor\n"
         "                pairs    as placed's learning; test two touching objects on 384x256\n"
         "                scene    as placed's learning; test four objects apart, moved and turned,\n"
         "                         on a 384x384 texture (each object in K scenes, default 2)\n"
         "  --out DIR     writes DIR/manifest.csv (and DIR/images/ for composed scenes)\n"
         "  --seed N      seed of the one random generator (default 1)\n"
         "  --views-per-object K  at most K test views per object: evenly spread for\n"
         "                clean2/4, the first K of views 0,5,355 for placed/clutter, the first K\n"
         "                of the 2 arrangements for pairs; default all\n";
}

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

/// An object cut out of its image: the patch is the bounding box of the mask.
struct CutOut {
  cv::Mat3b image;
  cv::Mat1b mask;       // 255 on the object
  cv::Point2d centre;   // mask centroid, patch coordinates
};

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

/// Turns the cut-out about its centroid by angle_deg (ccw as displayed). The working patch is a
/// square whose half-side is the centroid's distance to the farthest patch corner, so nothing is
/// clipped.
/// Image bilinear (the border replicated so edges do not darken), mask nearest.
CutOut rotateCutOut(const CutOut& cut, double angle_deg) {
  if (angle_deg == 0) return cut;
  double reach = 0;
  for (const cv::Point2d corner : {cv::Point2d(0, 0), cv::Point2d(cut.mask.cols, 0),
                                   cv::Point2d(0, cut.mask.rows),
                                   cv::Point2d(cut.mask.cols, cut.mask.rows)})
    reach = std::max(reach, cv::norm(corner - cut.centre));
  const int half = static_cast<int>(std::ceil(reach)) + 2;
  const int side = 2 * half + 1;
  const int left = half - static_cast<int>(std::floor(cut.centre.x));
  const int top = half - static_cast<int>(std::floor(cut.centre.y));
  const int right = side - left - cut.mask.cols, bottom = side - top - cut.mask.rows;
  cv::Mat3b img;
  cv::Mat1b mask;
  cv::copyMakeBorder(cut.image, img, top, bottom, left, right, cv::BORDER_REPLICATE);
  cv::copyMakeBorder(cut.mask, mask, top, bottom, left, right, cv::BORDER_CONSTANT, 0);
  const cv::Point2f pivot(static_cast<float>(cut.centre.x + left),
                          static_cast<float>(cut.centre.y + top));
  const cv::Mat turn = cv::getRotationMatrix2D(pivot, angle_deg, 1.0);
  cv::Mat3b img_r;
  cv::Mat1b mask_r;
  cv::warpAffine(img, img_r, turn, img.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  cv::warpAffine(mask, mask_r, turn, mask.size(), cv::INTER_NEAREST, cv::BORDER_CONSTANT, 0);
  return cropToMask(img_r, mask_r);
}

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

// -------------------------------------------------------------------------------------------------
// Protocols
// -------------------------------------------------------------------------------------------------

std::vector<int> allViews() {
  std::vector<int> v(kViewCount);
  for (int k = 0; k < kViewCount; ++k) v[k] = k * kViewStep;
  return v;
}

/// At most `cap` elements spread evenly over `v` (all when cap is 0 or large enough).
std::vector<int> capEvenly(const std::vector<int>& v, int cap) {
  if (cap <= 0 || cap >= static_cast<int>(v.size())) return v;
  std::vector<int> out;
  for (int k = 0; k < cap; ++k) out.push_back(v[k * v.size() / cap]);
  return out;
}

template <typename T, std::size_t N>
std::vector<T> capFirst(const std::array<T, N>& a, int cap) {
  const std::size_t n = cap <= 0 ? N : std::min<std::size_t>(N, cap);
  return std::vector<T>(a.begin(), a.begin() + n);
}

/// clean2 / clean4: the original files; learned views as train rows, every other view as a test.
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

// -------------------------------------------------------------------------------------------------
// The scene protocol: four objects apart on a texture
// -------------------------------------------------------------------------------------------------

constexpr int kInventorySide = 384;          // the scene's canvas is square
constexpr int kInventoryObjects = 4;         // objects per scene, one per quadrant
constexpr int kInventoryRounds = 2;          // scenes each object appears in (--views-per-object)
constexpr int kInventoryGap = 8;             // [px] free border inside each quadrant: objects stay apart
constexpr double kInventoryMaxAngle = 40;    // [deg] in-plane turn of each object
const std::array<int, 3> kInventoryViews = {0, 5, 355};  // the learned view and its two neighbours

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

// -------------------------------------------------------------------------------------------------
// Command line and output
// -------------------------------------------------------------------------------------------------

int parseInt(const std::string& s, const std::string& what) {
  std::size_t used = 0;
  long v = 0;
  try {
    v = std::stol(s, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (s.empty() || used != s.size() || v < 0 || v > 0x7fffffffL)
    throw UsageError("bad " + what + " '" + s + "' (a non-negative integer)");
  return static_cast<int>(v);
}

/// "31-100", "31,35,40-45": sorted, duplicates merged.
std::vector<int> parseObjects(const std::string& spec) {
  std::vector<int> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = spec.find(',', start);
    const std::string item = spec.substr(start, comma == std::string::npos ? std::string::npos
                                                                            : comma - start);
    const std::string bad = "bad --objects '" + spec + "' at '" + item + "' ";
    const std::size_t dash = item.find('-');
    int a = 0, b = 0;
    try {
      a = parseInt(item.substr(0, dash), "object");
      b = dash == std::string::npos ? a : parseInt(item.substr(dash + 1), "object");
    } catch (const UsageError&) {
      throw UsageError(bad + "(a number N or a range A-B, comma-separated)");
    }
    if (b < a) throw UsageError(bad + "(a range A-B needs A <= B)");
    if (a < 1 || b > kCoilObjects)
      throw UsageError(bad + "(COIL-100 objects are 1-" + std::to_string(kCoilObjects) + ")");
    for (int n = a; n <= b; ++n) out.push_back(n);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

Protocol parseProtocol(const std::string& name) {
  if (name == "clean2") return Protocol::kClean2;
  if (name == "clean4") return Protocol::kClean4;
  if (name == "placed") return Protocol::kPlaced;
  if (name == "clutter") return Protocol::kClutter;
  if (name == "pairs") return Protocol::kPairs;
  if (name == "scene") return Protocol::kScene;
  throw UsageError("unknown protocol '" + name + "' (clean2, clean4, placed, clutter, pairs, scene)");
}

/// Every view of every requested object must be in the folder; names the objects that are not.
void checkObjectsPresent(const Options& opt) {
  std::vector<int> missing;
  std::string first_missing;
  for (int obj : opt.objects)
    for (int v : allViews())
      if (!fs::is_regular_file(coilFile(opt.coil, obj, v))) {
        if (first_missing.empty()) first_missing = coilFile(opt.coil, obj, v).string();
        missing.push_back(obj);
        break;
      }
  if (!missing.empty())
    throw UsageError("objects " + formatObjects(missing) + " missing in " + opt.coil.string() +
                     " (no " + first_missing + ")");
}

/// Returns false after printing the usage for --help.
bool parseArgs(int argc, char** argv, Options& opt) {
  std::string objects, protocol;
  bool have_coil = false, have_out = false;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (flag == "--help" || flag == "-h") {
      std::cout << usage();
      return false;
    }
    if (flag != "--coil" && flag != "--objects" && flag != "--protocol" && flag != "--out" &&
        flag != "--seed" && flag != "--views-per-object")
      throw UsageError("unknown argument '" + flag + "' (see --help)");
    if (i + 1 >= argc) throw UsageError(flag + " needs a value");
    const std::string value = argv[++i];
    if (flag == "--coil") { opt.coil = value; have_coil = true; }
    else if (flag == "--objects") objects = value;
    else if (flag == "--protocol") protocol = value;
    else if (flag == "--out") { opt.out = value; have_out = true; }
    else if (flag == "--seed") {
      std::size_t used = 0;
      unsigned long long s = 0;
      try { s = std::stoull(value, &used); } catch (const std::exception&) { used = 0; }
      if (value.empty() || value[0] == '-' || used != value.size() || s > 0xffffffffULL)
        throw UsageError("bad --seed '" + value + "' (an integer 0..4294967295)");
      opt.seed = static_cast<std::uint32_t>(s);
    } else {
      opt.views_per_object = parseInt(value, "--views-per-object");
      if (opt.views_per_object < 1) throw UsageError("--views-per-object must be at least 1");
    }
  }
  if (!have_coil) throw UsageError("missing --coil (see --help)");
  if (objects.empty()) throw UsageError("missing --objects (see --help)");
  if (protocol.empty()) throw UsageError("missing --protocol (see --help)");
  if (!have_out) throw UsageError("missing --out (see --help)");
  opt.protocol = parseProtocol(protocol);
  opt.protocol_name = protocol;
  opt.objects = parseObjects(objects);
  if (opt.protocol == Protocol::kPairs && opt.objects.size() < 2)
    throw UsageError("protocol pairs needs at least two objects");
  if (opt.protocol == Protocol::kScene && static_cast<int>(opt.objects.size()) < kInventoryObjects)
    throw UsageError("protocol scene needs at least " + std::to_string(kInventoryObjects) + " objects");
  if (!fs::is_directory(opt.coil)) throw UsageError("no COIL folder " + opt.coil.string());
  checkObjectsPresent(opt);
  return true;
}

std::string number(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.2f", v + 0.0);  // + 0.0 turns -0 into 0
  std::string s = buf;
  return s == "-0.00" ? "0.00" : s;
}

void writeManifest(const fs::path& file, const Result& res) {
  std::ofstream out(file);
  if (!out) throw Error("cannot write " + file.string());
  out << "split,image,label,x,y,angle\n";
  for (const auto* rows : {&res.train, &res.test})
    for (const Row& r : *rows)
      out << (r.train ? "train" : "test") << ',' << csvField(r.image) << ',' << csvField(r.label)
          << ',' << number(r.centre.x) << ',' << number(r.centre.y) << ',' << number(r.angle)
          << '\n';
  out.close();
  if (!out) throw Error("cannot write " + file.string());
}

int run(int argc, char** argv) {
  Options opt;
  if (!parseArgs(argc, argv, opt)) return 0;
  const bool composes = opt.protocol != Protocol::kClean2 && opt.protocol != Protocol::kClean4;
  try {
    fs::create_directories(composes ? opt.out / "images" : opt.out);
  } catch (const fs::filesystem_error& e) {
    throw UsageError("cannot create " + opt.out.string() + ": " + e.code().message());
  }
  std::mt19937 rng(opt.seed);
  Result res;
  switch (opt.protocol) {
    case Protocol::kClean2: res = cleanProtocol(opt, {0, 180}); break;
    case Protocol::kClean4: res = cleanProtocol(opt, {0, 90, 180, 270}); break;
    case Protocol::kPlaced: res = sceneProtocol(opt, rng, false); break;
    case Protocol::kClutter: res = sceneProtocol(opt, rng, true); break;
    case Protocol::kPairs: res = pairsProtocol(opt, rng); break;
    case Protocol::kScene: res = inventoryProtocol(opt, rng); break;
  }
  const fs::path manifest = opt.out / "manifest.csv";
  writeManifest(manifest, res);
  if (res.distractor_far + res.distractor_overlaps > 0)
    std::cerr << "coil_manifest: note: distractor not next to the target in " << res.distractor_far
              << " tests, overlapping it (under the target) in " << res.distractor_overlaps << "\n";
  if (res.pairs_shifted + res.pairs_without_contact > 0)
    std::cerr << "coil_manifest: note: " << res.pairs_shifted
              << " pair scenes shifted left to fit, " << res.pairs_without_contact
              << " without contact\n";
  std::cout << opt.protocol_name << ": objects " << formatObjects(opt.objects) << " ("
            << opt.objects.size() << "), " << res.train.size() << " train rows, " << res.test.size()
            << " test rows, " << manifest.string() << "\n";
  return 0;
}

}  // namespace neurodyn::coil_manifest

int main(int argc, char** argv) {
  try {
    return neurodyn::coil_manifest::run(argc, argv);
  } catch (const neurodyn::coil_manifest::UsageError& e) {
    std::cerr << "coil_manifest: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "coil_manifest: " << e.what() << "\n";
    return 1;
  }
}
