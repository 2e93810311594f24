// neurodyn core: the feed-forward matcher, the baseline the neuro-dynamic loop must beat.
//
// One pass, no dynamics: the paper's cascade with hard decisions in place of fields. For every memory
// view, its correlation with the grid histograms (equation 5) at every grid position and every rotation
// (orientation histograms cyclically shifted, shape template turned) is fused with the shift weights
// of equation (6); its best shift and rotation are where that peaks. There, each channel's pattern
// similarity is the negative distance of equation (4); these are made mean-free over the memory views
// and fused with the pattern weights of equation (12), and the best view wins.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "neurodyn/core/bank.h"
#include "neurodyn/core/features.h"
#include "neurodyn/core/memory.h"
#include "neurodyn/core/params.h"
#include "neurodyn/core/receptive_field.h"

namespace neurodyn {

struct MatchResult {
  int view = -1;               ///< index of the winning memory view
  std::string label;           ///< its label
  cv::Point2d position;        ///< the object's centre in the input image [px], sub-grid
  double angle_deg = 0;        ///< in-plane angle relative to the canonical view [deg, ccw], (-180, 180]
  double score = 0;            ///< fused, mean-free pattern similarity of the winner (eq. 12)
  std::vector<double> view_scores;  ///< the same for every view, at its own best shift and rotation
};

class FeedForwardMatcher {
public:
  explicit FeedForwardMatcher(const Params& params);
  /// Throws neurodyn::Error when the memory is empty or was made with another layout.
  MatchResult match(const FeatureMaps& maps, const Memory& memory);
  MatchResult match(const GridFeatures& grid, const FeatureMaps& maps, const Memory& memory);

private:
  Params params_;
  MemoryBank bank_;
};

}  // namespace neurodyn
