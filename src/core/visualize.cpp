#include "neurodyn/core/visualize.h"

#include <algorithm>
#include <cstdio>
#include <numeric>

#include <opencv2/imgproc.hpp>

namespace neurodyn {

namespace {

constexpr int kPanel = 192;  // [px] side of one panel

// Activation u as a heat map: below threshold in blue shades, above in red-yellow.
cv::Mat heat(const cv::Mat1f& u, cv::Size size) {
  cv::Mat1f scaled;
  cv::normalize(u, scaled, 0, 255, cv::NORM_MINMAX);
  cv::Mat1b grey;
  scaled.convertTo(grey, CV_8U);
  cv::Mat colour;
  cv::applyColorMap(grey, colour, cv::COLORMAP_JET);
  colour.setTo(cv::Scalar(255, 255, 255), u > 0);  // supra-threshold cells in white
  cv::Mat out;
  cv::resize(colour, out, size, 0, 0, cv::INTER_NEAREST);
  return out;
}

void title(cv::Mat& panel, const std::string& text) {
  cv::putText(panel, text, {4, 14}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
}

cv::Mat rotationPanel(const TwoLayerField& f) {
  cv::Mat panel(kPanel, kPanel, CV_8UC3, cv::Scalar(30, 30, 30));
  const int n = f.size().width;
  const cv::Mat1f& u1 = f.layer1().activation();
  const cv::Mat1f& u2 = f.layer2().activation();
  double lo1, hi1, lo2, hi2;
  cv::minMaxLoc(u1, &lo1, &hi1);
  cv::minMaxLoc(u2, &lo2, &hi2);
  const double lo = std::min({lo1, lo2, -1.0}), hi = std::max({hi1, hi2, 1.0});
  auto y = [&](double v) { return cvRound(kPanel - 20 - (v - lo) / (hi - lo) * (kPanel - 40)); };
  cv::line(panel, {0, y(0)}, {kPanel, y(0)}, cv::Scalar(90, 90, 90));
  for (int i = 0; i + 1 < n; ++i) {
    const int x0 = i * kPanel / n, x1 = (i + 1) * kPanel / n;
    cv::line(panel, {x0, y(u1(i))}, {x1, y(u1(i + 1))}, cv::Scalar(255, 160, 60), 1, cv::LINE_AA);
    cv::line(panel, {x0, y(u2(i))}, {x1, y(u2(i + 1))}, cv::Scalar(60, 220, 255), 2, cv::LINE_AA);
  }
  char text[64];
  std::snprintf(text, sizeof text, "rotation 0..360%s", f.hasPeak() ? "  PEAK" : "");
  title(panel, text);
  return panel;
}

cv::Mat neuronPanel(const NeuronAssembly& n, const Memory& memory, int max_neurons) {
  cv::Mat panel(kPanel, kPanel, CV_8UC3, cv::Scalar(30, 30, 30));
  const auto& u1 = n.layer1();
  const auto& u2 = n.layer2();
  std::vector<int> order(u1.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return u2[a] + u1[a] > u2[b] + u1[b]; });
  const int k = std::min<int>(max_neurons, static_cast<int>(order.size()));
  const int row = (kPanel - 20) / std::max(1, k);
  for (int i = 0; i < k; ++i) {
    const int l = order[i];
    const int y0 = 20 + i * row;
    auto bar = [&](double u, int dy, cv::Scalar c) {
      const int x = cvRound(std::clamp((u + 8.0) / 16.0, 0.0, 1.0) * (kPanel - 70));
      cv::rectangle(panel, cv::Rect(66, y0 + dy, std::max(1, x), std::max(1, row / 2 - 1)), c, cv::FILLED);
    };
    bar(u1[l], 0, cv::Scalar(255, 160, 60));
    bar(u2[l], row / 2, u2[l] > 0 ? cv::Scalar(60, 220, 255) : cv::Scalar(60, 120, 160));
    cv::putText(panel, memory.views()[l].label.substr(0, 9), {2, y0 + row - 3}, cv::FONT_HERSHEY_SIMPLEX, 0.33,
                cv::Scalar(220, 220, 220), 1, cv::LINE_AA);
  }
  cv::line(panel, {66 + (kPanel - 70) / 2, 18}, {66 + (kPanel - 70) / 2, kPanel}, cv::Scalar(120, 120, 120));
  title(panel, "neurons (layer 1, 2)");
  return panel;
}

}  // namespace

void drawEstimate(cv::Mat& img, const Estimate& e, cv::Scalar colour) {
  const cv::Point2d p = e.position;
  const double a = e.angle_deg * CV_PI / 180.0;
  // The learned view's up axis, turned by the angle (ccw as displayed; image rows grow downwards).
  const cv::Point2d up(-std::sin(a), -std::cos(a));
  cv::drawMarker(img, p, colour, cv::MARKER_CROSS, 14, 2);
  cv::arrowedLine(img, p, p + 30.0 * up, colour, 2, cv::LINE_AA, 0, 0.25);
  char text[96];
  std::snprintf(text, sizeof text, "%s%s %.0f%%", e.label.c_str(), e.decided ? "" : "?", 100 * e.confidence);
  cv::putText(img, text, p + cv::Point2d(8, -8), cv::FONT_HERSHEY_SIMPLEX, 0.45, colour, 1, cv::LINE_AA);
}

cv::Mat drawRecognizerState(const cv::Mat& image_bgr, const Recognizer& rec, const Estimate& e,
                            const Memory& memory, int max_neurons) {
  cv::Mat input;
  cv::resize(image_bgr, input, {kPanel, kPanel});
  if (!rec.mask().empty()) {
    cv::Mat mask;
    cv::resize(rec.mask(), mask, input.size(), 0, 0, cv::INTER_NEAREST);
    cv::Mat dim = input * 0.35;
    dim.copyTo(input, mask == 0);
  }
  Estimate scaled = e;
  scaled.position.x *= kPanel / static_cast<double>(image_bgr.cols);
  scaled.position.y *= kPanel / static_cast<double>(image_bgr.rows);
  drawEstimate(input, scaled, e.decided ? cv::Scalar(0, 255, 0) : cv::Scalar(0, 200, 255));
  char text[64];
  std::snprintf(text, sizeof text, "iteration %d%s", e.iteration, e.decided ? "  DECIDED" : "");
  title(input, text);
  std::vector<cv::Mat> panels{input};
  if (const TwoLayerField* s = rec.shiftField()) {
    cv::Mat a = heat(s->layer1().activation(), {kPanel, kPanel});
    title(a, "shift layer 1");
    cv::Mat b = heat(s->layer2().activation(), {kPanel, kPanel});
    title(b, s->hasPeak() ? "shift layer 2  PEAK" : "shift layer 2");
    panels.push_back(a);
    panels.push_back(b);
  }
  panels.push_back(rotationPanel(rec.rotationField()));
  panels.push_back(neuronPanel(rec.neurons(), memory, max_neurons));
  cv::Mat out;
  cv::hconcat(panels, out);
  return out;
}

}  // namespace neurodyn
