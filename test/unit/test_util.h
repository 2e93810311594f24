// Shared helpers of the unit tests: synthetic objects with a known pose.
#pragma once
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "neurodyn/core/memory.h"

namespace neurodyn_test {

/// Draws the silhouette of object `variant` (0: an L of two bars, 1: a disc with a handle,
/// 2: a triangle with a bar) into `img` in `colour_a`/`colour_b`, centred in a 160 px patch.
inline void drawSilhouette(cv::Mat& img, int variant, cv::Scalar a, cv::Scalar b) {
  const int c = img.cols / 2;
  if (variant == 0) {
    cv::rectangle(img, cv::Rect(c - 30, c - 45, 22, 90), a, cv::FILLED);
    cv::rectangle(img, cv::Rect(c - 30, c + 20, 60, 25), b, cv::FILLED);
  } else if (variant == 1) {
    cv::circle(img, cv::Point(c, c), 38, a, cv::FILLED);
    cv::rectangle(img, cv::Rect(c - 8, c - 55, 16, 40), b, cv::FILLED);
  } else {
    const std::vector<cv::Point> tri = {{c - 40, c + 35}, {c + 40, c + 35}, {c + 10, c - 45}};
    cv::fillConvexPoly(img, tri, a);
    cv::rectangle(img, cv::Rect(c - 20, c + 5, 30, 12), b, cv::FILLED);
  }
}

/// An asymmetric, striped, coloured object on a black canvas, its centre at `centre`, turned by
/// angle_deg (ccw as displayed, as cv::getRotationMatrix2D) and drawn `scale` times its size.
inline cv::Mat syntheticObject(cv::Size canvas, cv::Point2d centre, double angle_deg,
                               cv::Scalar colour_a, cv::Scalar colour_b, int variant = 0, double scale = 1.0) {
  const int s = 160;
  const int c = s / 2;
  cv::Mat patch(s, s, CV_8UC3, cv::Scalar::all(0));
  drawSilhouette(patch, variant, colour_a, colour_b);
  for (int y = c - 50; y < c + 50; y += 8)  // stripes give the orientation channels texture
    cv::line(patch, {c - 50, y}, {c + 50, y + 6}, cv::Scalar::all(255), 1);
  cv::Mat mask(s, s, CV_8U, cv::Scalar(0));
  drawSilhouette(mask, variant, cv::Scalar(255), cv::Scalar(255));
  cv::Mat object(s, s, CV_8UC3, cv::Scalar::all(0));
  patch.copyTo(object, mask);

  // Turn and scale about the patch centre and translate it onto `centre` in one affine warp.
  cv::Mat m = cv::getRotationMatrix2D(cv::Point2f((s - 1) / 2.0f, (s - 1) / 2.0f), angle_deg, scale);
  m.at<double>(0, 2) += centre.x - (s - 1) / 2.0;
  m.at<double>(1, 2) += centre.y - (s - 1) / 2.0;
  cv::Mat out;
  cv::warpAffine(object, out, m, canvas, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  return out;
}

/// Three distinct synthetic objects (colours, silhouette variant, label).
struct Obj { cv::Scalar a, b; int variant; const char* label; };
inline const Obj kObjects[] = {{{40, 60, 220}, {200, 160, 30}, 0, "red-L"},
                               {{200, 60, 20}, {20, 200, 30}, 1, "blue-disc"},
                               {{30, 200, 200}, {150, 30, 150}, 2, "yellow-triangle"}};

/// A memory of kObjects, each learned once, unturned, at the centre of a 128 x 128 image.
inline neurodyn::Memory learnAll(const neurodyn::Params& p) {
  neurodyn::Memory m(p);
  for (const auto& o : kObjects)
    m.learn(syntheticObject({128, 128}, {63.5, 63.5}, 0, o.a, o.b, o.variant), o.label, {63.5, 63.5});
  return m;
}

}  // namespace neurodyn_test
