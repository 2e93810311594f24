// coil_manifest's parts: the COIL-100 constants, the rows a protocol writes, the image helpers
// (masks, cut-outs, pasting, procedural clutter; images.cpp) and the protocols, one file each
// (clean.cpp, scenes.cpp, pairs.cpp, scaled.cpp, inventory.cpp), found by name in the registry (main.cpp).
#pragma once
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

namespace neurodyn::coil_manifest {

namespace fs = std::filesystem;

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

// Scaled: the learned view at other sizes, moved and turned, on a black canvas large enough that the
// largest, most turned object at its farthest place is not clipped (128 px * 1.4 turned 40 deg is at
// most 252 px across, plus 24 px of move either way).
const std::array<double, 4> kScales = {0.7, 0.85, 1.2, 1.4};  // of the learned view's size
constexpr int kScaledSide = 320;
constexpr double kScaledMaxMove = 24;    // [px] from the canvas centre, uniform in the disc
constexpr double kScaledMaxAngle = 40;   // [deg] uniform, on the kPairAngleStep grid

/// A wrong command line (exit code 2); any other neurodyn::Error is a failure while running (1).
class UsageError : public Error {
public:
  explicit UsageError(const std::string& what) : Error(what) {}
};

struct ProtocolInfo;

struct Options {
  fs::path coil;
  std::vector<int> objects;  // sorted, unique
  const ProtocolInfo* protocol = nullptr;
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
  double scale = 1;  // size relative to the learned view
};

/// What a protocol produced, plus counts of the compromises it had to make.
struct Result {
  std::vector<Row> train, test;
  int distractor_overlaps = 0;  // clutter: distractor could only be placed overlapping the target
  int distractor_far = 0;       // clutter: no overlap-free placement next to the target was found
  int pairs_shifted = 0;        // pairs: scene shifted left so the right object is not clipped
  int pairs_without_contact = 0;
  int scaled_clipped = 0;       // scaled: the object ran over the canvas edge
  bool with_scale = false;      // the manifest gets the scale column
};

/// A protocol: its name on the command line, the function that writes its images (when it composes
/// scenes) and returns its rows, and the fewest objects it takes. All randomness comes from rng.
struct ProtocolInfo {
  const char* name;
  Result (*make)(const Options& opt, std::mt19937& rng);
  bool composes;    // writes scene images into DIR/images/
  int min_objects;
};

/// The protocol named `name`, or nullptr.
const ProtocolInfo* findProtocol(const std::string& name);

// The protocols (one file each).
Result clean2Protocol(const Options& opt, std::mt19937& rng);
Result clean4Protocol(const Options& opt, std::mt19937& rng);
Result placedProtocol(const Options& opt, std::mt19937& rng);
Result clutterProtocol(const Options& opt, std::mt19937& rng);
Result pairsProtocol(const Options& opt, std::mt19937& rng);
Result scaledProtocol(const Options& opt, std::mt19937& rng);
Result inventoryProtocol(const Options& opt, std::mt19937& rng);

// --- Helpers (images.cpp) -------------------------------------------------------------------------

int uniformInt(std::mt19937& rng, int lo, int hi);
double uniformReal(std::mt19937& rng, double lo, double hi);
std::string label(int object);
fs::path coilFile(const fs::path& coil, int object, int view);
cv::Mat3b loadView(const fs::path& coil, int object, int view);
void writeImage(const fs::path& out, const std::string& relative, const cv::Mat& img);
/// "31-100" or "31,35,40-45" for a sorted list.
std::string formatObjects(const std::vector<int>& objects);
/// The 72 turntable views, 0 to 355 degrees.
std::vector<int> allViews();

template <typename T, std::size_t N>
std::vector<T> capFirst(const std::array<T, N>& a, int cap) {
  const std::size_t n = cap <= 0 ? N : std::min<std::size_t>(N, cap);
  return std::vector<T>(a.begin(), a.begin() + n);
}

/// An object cut out of its image: the patch is the bounding box of the mask.
struct CutOut {
  cv::Mat3b image;
  cv::Mat1b mask;       // 255 on the object
  cv::Point2d centre;   // mask centroid, patch coordinates
};

cv::Point2d centroid(const cv::Mat1b& mask);
cv::Mat1b objectMask(const cv::Mat3b& img);
CutOut cutOut(const cv::Mat3b& img);
/// Turns the cut-out about its centroid by angle_deg (ccw as displayed) and scales it about the same
/// point by `scale`, clipping nothing.
CutOut transformCutOut(const CutOut& cut, double angle_deg, double scale);
CutOut rotateCutOut(const CutOut& cut, double angle_deg);
/// The mask the cut-out would cover at top-left tl, canvas-sized.
cv::Mat1b placedMask(cv::Size canvas, const CutOut& cut, cv::Point tl);
/// Pastes only the masked pixels of the cut-out with its top-left at tl; returns the pasted mask.
cv::Mat1b paste(cv::Mat3b& canvas, const CutOut& cut, cv::Point tl);
/// Pixels where the cut-out at tl meets a canvas-sized mask.
int overlap(const cv::Mat1b& canvas_mask, const CutOut& cut, cv::Point tl);
/// Top-left putting the centroid as close as the pixel grid allows to `centre`.
cv::Point topLeftFor(const CutOut& cut, cv::Point2d centre);
/// Uniform top-left keeping the whole mask `margin` px inside the canvas (centred where it cannot fit).
cv::Point randomTopLeft(std::mt19937& rng, const CutOut& cut, cv::Size canvas, int margin);
/// Moves tl so the mask lies `margin` px inside the canvas, where it fits.
cv::Point clampTopLeft(const CutOut& cut, cv::Point tl, cv::Size canvas, int margin);
/// A fresh textured background (colour blobs, half-transparent shapes, pixel noise).
cv::Mat3b texturedBackground(std::mt19937& rng, cv::Size size);
/// A procedural distractor no protocol can have learned (ellipse, rectangle or convex polygon).
CutOut proceduralDistractor(std::mt19937& rng);

/// The learned view of every object, centred on a black kSceneSide canvas (placed, clutter, pairs,
/// scaled); scenes.cpp.
std::vector<Row> placedTrainRows(const Options& opt);

}  // namespace neurodyn::coil_manifest
