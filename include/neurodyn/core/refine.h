// neurodyn core: a precise position read-out once the object is recognised.
//
// The shift field lives on the receptive-field grid (grid_step map px, 8 image px at the defaults) and
// its read-out is the maximum of layer 2 with a parabolic sub-cell offset: that offset follows the
// field's blob, not the object, so the estimate jitters by a few pixels on a still image and lags a
// moving one by the field's time constants. Once the loop has decided, the winner's shape template
// (its grid cells, turned by the rotation estimate) is correlated with the input's shape map at full
// map resolution in a small window around the field's peak (OpenCV matchTemplate, normalised
// correlation coefficient), and the correlation's maximum with a parabolic sub-pixel offset is the
// position read out. The field stays the decision-maker: it chooses the object, where to look and
// the rotation; the refinement only reads out where, near there, the template fits best, and it
// falls back to the field's position when the fit is poor.
#pragma once
#include <opencv2/core.hpp>

#include "neurodyn/core/params.h"

namespace neurodyn {

struct Refinement {
  bool valid = false;      ///< the correlation's peak was inside the window and scored >= min_score
  cv::Point2d map_px;      ///< the refined centre [map px] (the given centre when not valid)
  double score = 0;        ///< the normalised correlation coefficient at the peak, -1..1
};

/// The centre of `templ` (cells x cells, odd, cells `step` map px apart, already turned) in
/// `shape_map`, searched within params.search_cells grid cells of `centre` [map px]. Throws
/// neurodyn::Error for an empty or even-sided template or a step < 1.
Refinement refinePosition(const cv::Mat1f& shape_map, const cv::Mat1f& templ, int step, cv::Point2d centre,
                          const RefineParams& params);

}  // namespace neurodyn
