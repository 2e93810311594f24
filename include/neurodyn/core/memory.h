// neurodyn core: the one-shot memory (paper II-B). Learning one view stores the receptive-field
// histograms of the four histogram channels at the object's centre and its shape template. Each
// view is its own memory entry carrying its object's label; an object may hold several views.
#pragma once
#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "neurodyn/core/features.h"
#include "neurodyn/core/params.h"

namespace neurodyn {

struct View {
  std::string label;
  cv::Point2d centre;     ///< where the object's centre was in the learning image [px]
  double angle_deg = 0;   ///< the object's in-plane angle in the learning image [deg, ccw as displayed]
  std::array<std::vector<float>, kHistogramChannels> hist;  ///< equation (1) at the centre
  cv::Mat1f shape;        ///< shape_cells x shape_cells template, centred on the object
  /// Turn symmetry of the object about its centre: order n makes angles equal modulo 360 / n
  /// (1: none, 2: alike turned by half a circle); 0: alike at every angle (a ball, an upright can).
  int symmetry = 1;
  /// Height of the learned centre above the supporting plane [m]; NaN while unknown.
  double height_m = std::numeric_limits<double>::quiet_NaN();
  /// Which template cells lie on the object: shape_cells x shape_cells weights in [0, 1]. Empty: all.
  cv::Mat1f extent;
  /// The colour layout (shape.h colourLayout): Y, Cr and Cb per template cell, shape_cells x
  /// shape_cells each, in [0, 1]. Empty: unknown (a memory saved before it was kept).
  std::array<cv::Mat1f, 3> layout;
  bool hasLayout() const { return !layout[0].empty(); }
};

/// The parameters whose change makes stored views incomparable; saved with the file and checked on load.
struct MemoryLayout {
  int hue_bins = 0, orientation_bins = 0, shape_cells = 0, grid_step = 0, downsample = 0;
  std::vector<double> rf_sigmas;
  static MemoryLayout of(const Params& params);
  bool operator==(const MemoryLayout& o) const;
  /// The first difference in words, or "" when equal.
  std::string difference(const MemoryLayout& other) const;
};

/// Extracts one view from precomputed feature maps; centre in input pixels.
View extractView(const FeatureMaps& maps, const std::string& label, cv::Point2d centre_px,
                 double angle_deg, const HistogramParams& params);

class Memory {
public:
  /// Version 2 adds symmetry, height and extent per view, version 3 the colour layout; older files
  /// are still read (defaults; no layout).
  static constexpr std::uint32_t kFileVersion = 3;

  explicit Memory(const Params& params = Params());

  /// Learns one view of `label` from an 8-bit BGR or mono image, the object centred at centre_px,
  /// with the object's turn symmetry order (View::symmetry) and the height of its centre above the
  /// table (View::height_m, NaN: unknown). Throws neurodyn::Error for a bad image, an empty label, a
  /// centre outside the image, a symmetry order out of range or an infinite height; then nothing is
  /// learned.
  const View& learn(const cv::Mat& image, const std::string& label, cv::Point2d centre_px,
                    double angle_deg = 0.0, int symmetry = 1,
                    double height_m = std::numeric_limits<double>::quiet_NaN());
  /// The same from the image's feature maps (computeFeatures, perhaps cut by maskedMaps); the
  /// centre in the image's pixels.
  const View& learn(const FeatureMaps& maps, const std::string& label, cv::Point2d centre_px,
                    double angle_deg = 0.0, int symmetry = 1,
                    double height_m = std::numeric_limits<double>::quiet_NaN());
  /// Adds a view computed elsewhere; checks its sizes against this memory's layout.
  const View& add(View view);
  /// Sets the height above the table of view `index` (NaN: unknown); throws neurodyn::Error for an
  /// index out of range or an infinite height.
  void setHeight(std::size_t index, double height_m);
  /// Removes every view of `label`; returns how many were removed.
  std::size_t forget(const std::string& label);
  void clear();

  const std::vector<View>& views() const { return views_; }
  std::size_t size() const { return views_.size(); }
  bool empty() const { return views_.empty(); }
  /// Distinct labels, sorted.
  std::vector<std::string> labels() const;
  /// Changes whenever the content changes (matchers cache what they derive from the views).
  std::uint64_t revision() const { return revision_; }
  const Params& params() const { return params_; }
  const MemoryLayout& layout() const { return layout_; }

  /// Saves atomically: writes a temporary file beside `path`, syncs it, then renames it over `path`.
  /// An interrupted or failed save leaves the previous file as it was. Throws neurodyn::Error.
  void save(const std::string& path) const;
  /// Replaces the content with the file's, or throws neurodyn::Error naming the file and what is
  /// wrong (missing, foreign, truncated, corrupt, another version or layout) and keeps the content.
  void load(const std::string& path);
  /// load() on the bytes of a file already read; `origin` names it in errors (test/fuzz/memory).
  void loadBytes(const std::vector<char>& bytes, const std::string& origin);

private:
  Params params_;
  MemoryLayout layout_;
  std::vector<View> views_;
  std::uint64_t revision_ = 0;
};

}  // namespace neurodyn
