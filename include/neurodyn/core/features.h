// neurodyn core: the feature maps of paper sections II-B and II-C.
//
// Angles follow the display convention throughout: measured counter-clockwise as the image is shown
// (x right, y up on the screen), so that turning an image with OpenCV's getRotationMatrix2D by +a
// degrees adds a to every orientation.
#pragma once
#include <array>
#include <cstdint>

#include <opencv2/core.hpp>

#include "neurodyn/core/params.h"

namespace neurodyn {

/// Value of a feature-map pixel that carries no feature ("no hue", "no edge").
constexpr float kNoFeature = -1.0f;
/// Range of the feature values [degrees]: hue is 360-periodic, edge orientation 180-periodic.
constexpr double kHueRange = 360.0;
constexpr double kOrientationRange = 180.0;

/// Wraps an angle to (-180, 180] degrees.
double wrapDegrees(double a);

/// First-derivative-of-Gaussian steerable basis (Freeman and Adelson): the response to an edge
/// detector turned to direction theta is cos(theta) * dx + sin(theta) * dy.
struct SteerableBasis {
  cv::Mat1f dx;  ///< derivative towards +x (right) [intensity per map px]
  cv::Mat1f dy;  ///< derivative towards +y as displayed (up) [intensity per map px]
  cv::Mat1f steer(double theta_deg) const;
  cv::Mat1f magnitude() const;
  /// Edge orientation [0, 180) degrees, kNoFeature where the magnitude is below threshold.
  cv::Mat1f orientation(double threshold) const;
};
SteerableBasis steerableBasis(const cv::Mat1f& channel, double sigma);

struct FeatureMaps {
  cv::Mat1f hue;                              ///< [0, 360) degrees or kNoFeature
  std::array<cv::Mat1f, 3> orientation;       ///< Y, Cr, Cb: [0, 180) degrees or kNoFeature
  std::array<cv::Mat1f, 3> magnitude;         ///< Y, Cr, Cb edge magnitude [intensity per map px]
  cv::Mat1f shape;                            ///< Y edge magnitude, max-pooled
  /// Y, Cr and Cb themselves [0, 1] (Cr and Cb 0.5 for grey): what the colour layout samples. A mono
  /// input has Y only (Cr and Cb empty).
  std::array<cv::Mat1f, 3> intensity;
  cv::Size input_size;                        ///< the image these maps came from [px]
  double scale_x = 1, scale_y = 1;            ///< input px per map px
  bool colour = true;                         ///< false for a mono8 input: Cr, Cb and hue are empty
  /// Unique per computeFeatures() call (copies share it), so that a consumer can tell a new frame
  /// from the same maps passed again.
  std::uint64_t id = 0;

  cv::Size size() const { return hue.size(); }
  /// Input pixel coordinates to map coordinates (pixel centres map onto pixel centres).
  cv::Point2d toMap(cv::Point2d image_px) const;
  cv::Point2d toImage(cv::Point2d map_px) const;
  /// Histogram channel c (kHue, kY, kCr, kCb) and its value range.
  const cv::Mat1f& channel(int c) const { return c == kHue ? hue : orientation[c - 1]; }
  static double range(int c) { return c == kHue ? kHueRange : kOrientationRange; }
};

/// Computes every feature map of an 8-bit BGR (CV_8UC3) or mono (CV_8UC1) image: hue, and the
/// steerable basis of Y, Cr and Cb with its magnitude and orientation (the same values as
/// steerableBasis(), magnitude() and orientation() per channel, in fewer passes), and the shape map.
/// Hue and the three channels run as parallel tasks over cv::parallel_for_ (cv::setNumThreads).
/// Throws neurodyn::Error for an empty image, another type, or an image too small for the maps.
FeatureMaps computeFeatures(const cv::Mat& image, const FeatureParams& params);

/// The maps with no feature outside `keep` (CV_8U of the maps' size, non-zero = kept): hue and
/// orientation kNoFeature there, shape 0; one pass per map, copying and filling the mask's runs, into
/// mapAllocator()'s blocks. Empty maps
/// (a mono input's hue, Cr and Cb) stay empty; the magnitudes are shared, not cut (nothing after the
/// feature maps reads them), and so are the intensities (the colour layout is read while searching,
/// before any mask). Throws neurodyn::Error for a mask of another size.
FeatureMaps maskedMaps(const FeatureMaps& maps, const cv::Mat1b& keep);

/// The map pixels whose features come from seen input alone: `seen` (CV_8U of the input image's
/// size, non-zero where the input holds picture, e.g. a table-rectified view's camera footprint,
/// TableWarper::seen) at the maps' size, eroded by the filters' reach (3 filter sigmas and half the
/// shape pool [map px], and one pixel for the resampling), so that the border between the picture
/// and the black beyond it, a strong edge of no object, gives no feature. For maskedMaps. Throws
/// neurodyn::Error for a mask of another size than the maps' input.
cv::Mat1b seenMapMask(const cv::Mat1b& seen, const FeatureMaps& maps, const FeatureParams& params);

/// The allocator of the maps computeFeatures and sampleGrid make (set a cv::Mat's `allocator` before
/// create()): OpenCV's own allocation, except that a freed block (up to 64 MB of them) is handed to
/// the next map of the same size, so that a stream of frames does not fault in fresh pages for every
/// map. Thread-safe; lives as long as the process.
cv::MatAllocator* mapAllocator();

}  // namespace neurodyn
