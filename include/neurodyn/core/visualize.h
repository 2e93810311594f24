// neurodyn core: pictures of the recogniser's state for a person to look at (evaluate --trace, the
// nodelet's debug topics). Drawing only; nothing here changes the state.
#pragma once
#include <opencv2/core.hpp>

#include "neurodyn/core/memory.h"
#include "neurodyn/core/recognizer.h"

namespace neurodyn {

/// One panel row: the input with the back-projection mask and the estimate drawn on it, the shift
/// field's two layers as heat maps, the rotation field's two layers over 360 degrees, and the pattern
/// neurons of both layers as bars (at most `max_neurons`, strongest first). BGR, 8 bit.
cv::Mat drawRecognizerState(const cv::Mat& image_bgr, const Recognizer& recognizer, const Estimate& estimate,
                            const Memory& memory, int max_neurons = 12);

/// The input with the estimate: a cross at the position, an arrow along the angle, the label.
void drawEstimate(cv::Mat& image_bgr, const Estimate& estimate, cv::Scalar colour);

}  // namespace neurodyn
