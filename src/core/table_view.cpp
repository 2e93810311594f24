#include "neurodyn/core/table_view.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "neurodyn/core/bank.h"  // parabolicOffset
#include "neurodyn/core/error.h"

namespace neurodyn {

void validate(const TableViewParams& p) {
  if (!(p.metres_per_pixel > 0) || !std::isfinite(p.metres_per_pixel))
    throw Error("table view: metres_per_pixel must be a positive number");
  if (!(p.width_m > 0) || !std::isfinite(p.width_m) || !(p.height_m > 0) || !std::isfinite(p.height_m))
    throw Error("table view: width_m and height_m must be positive numbers");
  const double w = p.width_m / p.metres_per_pixel, h = p.height_m / p.metres_per_pixel;
  if (w < 16 || h < 16) throw Error("table view: the view must be at least 16 x 16 px");
  if (w > 8192 || h > 8192) throw Error("table view: the view may be at most 8192 px on a side");
}

TableView TableView::make(const cv::Matx33d& K, const Eigen::Isometry3d& table_T_camera, Eigen::Vector2d up,
                          const TableViewParams& params) {
  return make(K, table_T_camera, up, params, Eigen::Vector2d(std::nan(""), std::nan("")));
}

TableView TableView::make(const cv::Matx33d& K, const Eigen::Isometry3d& table_T_camera, Eigen::Vector2d up,
                          const TableViewParams& params, const Eigen::Vector2d& centre) {
  validate(params);
  for (int i = 0; i < 9; ++i)
    if (!std::isfinite(K.val[i])) throw Error("table view: the camera matrix K is not finite");
  if (!(K(0, 0) > 0) || !(K(1, 1) > 0) || K(2, 2) != 1.0 || K(2, 0) != 0 || K(2, 1) != 0)
    throw Error("table view: the camera matrix K is not a pinhole's (fx, fy > 0, last row 0 0 1)");
  if (!table_T_camera.matrix().allFinite()) throw Error("table view: the camera pose is not finite");
  const Eigen::Vector3d c = table_T_camera.translation();
  if (!(c.z() > 1e-6)) throw Error("table view: the camera is not above the table");
  if (!up.allFinite() || up.norm() < 1e-9) throw Error("table view: the view's up direction is zero");
  const Eigen::Matrix3d R = table_T_camera.linear();
  // The optical axis through the principal point.
  const Eigen::Vector3d axis = R.col(2);
  const bool meets = axis.z() < -1e-6;
  if (!meets && !centre.allFinite())
    throw Error("table view: the camera's optical axis does not meet the table ahead");

  TableView v;
  v.mpp_ = params.metres_per_pixel;
  v.size_ = cv::Size(int(std::lround(params.width_m / v.mpp_)), int(std::lround(params.height_m / v.mpp_)));
  v.table_T_camera_ = table_T_camera;
  v.gaze_ = meets ? Eigen::Vector2d((c + axis * (-c.z() / axis.z())).head<2>())
                 : Eigen::Vector2d(std::nan(""), std::nan(""));
  v.centre_ = centre.allFinite() ? centre : v.gaze_;
  v.up_ = up.normalized();
  v.right_ = Eigen::Vector2d(v.up_.y(), -v.up_.x());  // clockwise from up, seen from above
  // View pixel -> table point (homogeneous in the plane): A.
  const double u0 = (v.size_.width - 1) / 2.0, v0 = (v.size_.height - 1) / 2.0, s = v.mpp_;
  const cv::Matx33d A(s * v.right_.x(), -s * v.up_.x(), v.centre_.x() - u0 * s * v.right_.x() + v0 * s * v.up_.x(),
                      s * v.right_.y(), -s * v.up_.y(), v.centre_.y() - u0 * s * v.right_.y() + v0 * s * v.up_.y(),
                      0, 0, 1);
  // Table plane point -> camera pixel: K [r1 r2 t] of camera_T_table.
  const Eigen::Isometry3d camera_T_table = table_T_camera.inverse();
  const Eigen::Matrix3d Rc = camera_T_table.linear();
  const Eigen::Vector3d tc = camera_T_table.translation();
  const cv::Matx33d P(Rc(0, 0), Rc(0, 1), tc.x(), Rc(1, 0), Rc(1, 1), tc.y(), Rc(2, 0), Rc(2, 1), tc.z());
  // Not normalised: its last row gives a table point's depth in the camera, positive ahead of it.
  const cv::Matx33d G = K * P * A;
  v.view_to_camera_ = G;
  v.camera_to_view_ = G.inv();
  return v;
}

void TableView::warp(const cv::Mat& camera_image, cv::Mat& out, int interpolation) const {
  if (camera_image.empty()) throw Error("table view: the camera image is empty");
  cv::warpPerspective(camera_image, out, cv::Mat(view_to_camera_), size_, interpolation | cv::WARP_INVERSE_MAP,
                      cv::BORDER_CONSTANT, cv::Scalar::all(0));
}

cv::Mat TableView::warp(const cv::Mat& camera_image, int interpolation) const {
  cv::Mat out;
  warp(camera_image, out, interpolation);
  return out;
}

void TableWarper::warp(const TableView& view, const cv::Mat& camera_image, cv::Mat& out) {
  if (camera_image.empty()) throw Error("table view: the camera image is empty");
  const cv::Matx33d& G = view.viewToCamera();
  if (maps_made_ == 0 || G != H_ || view.size() != size_ || camera_image.size() != source_) {
    // Per view pixel its camera pixel in 1/32 px (OpenCV's INTER_TAB_SIZE), split as remap's fixed
    // point maps take it: the whole pixel (CV_16SC2) and the fraction's table index (CV_16UC1). The
    // projection is exact every kSpan pixels along a row and linear between (the homography's
    // curvature over kSpan view pixels stays far below the map's 1/32 px; a test measures it).
    constexpr int kBits = cv::INTER_BITS, kTab = 1 << kBits, kSpan = 16;
    const cv::Size sz = view.size();
    map1_.create(sz, CV_16SC2);
    map2_.create(sz, CV_16UC1);
    seen_.create(sz);
    const int max_x = camera_image.cols - 1, max_y = camera_image.rows - 1;
    const double lim = 30000.0;  // whole pixels a short holds, far outside any camera image
    auto project = [&](double u, double v, double& x, double& y) {
      const double w = G(2, 0) * u + G(2, 1) * v + G(2, 2);
      if (w > 1e-12) {
        x = std::clamp((G(0, 0) * u + G(0, 1) * v + G(0, 2)) / w, -lim, lim);
        y = std::clamp((G(1, 0) * u + G(1, 1) * v + G(1, 2)) / w, -lim, lim);
      } else {
        x = y = -lim;  // behind the camera: outside its picture
      }
    };
    std::vector<int> xr(sz.width), yr(sz.width);  // a row's camera pixels in 1/32 px
    for (int v = 0; v < sz.height; ++v) {
      double xa, ya;
      project(0, v, xa, ya);
      for (int u0 = 0; u0 < sz.width; u0 += kSpan) {
        const int u1 = std::min(u0 + kSpan, sz.width - 1);
        double xb = xa, yb = ya;
        if (u1 > u0) project(u1, v, xb, yb);
        const int n = std::max(1, u1 - u0);
        // In 1/1024 of the map's unit (|30000 px| * 32 * 1024 fits an int).
        const int xs = int(std::lround(xa * kTab * 1024)), ys = int(std::lround(ya * kTab * 1024));
        const int sx = int(std::lround((xb - xa) * kTab * 1024 / n)), sy = int(std::lround((yb - ya) * kTab * 1024 / n));
        const int end = u1 == sz.width - 1 ? u1 + 1 : u1;
        for (int k = 0; k < end - u0; ++k) {
          xr[u0 + k] = (xs + k * sx + 512) >> 10;
          yr[u0 + k] = (ys + k * sy + 512) >> 10;
        }
        xa = xb, ya = yb;
      }
      short* m1 = map1_.ptr<short>(v);
      ushort* m2 = map2_.ptr<ushort>(v);
      uchar* seen = seen_[v];
      for (int u = 0; u < sz.width; ++u) {
        const int x = xr[u] >> kBits, y = yr[u] >> kBits;
        m1[2 * u] = short(x);
        m1[2 * u + 1] = short(y);
        m2[u] = ushort((yr[u] & (kTab - 1)) * kTab + (xr[u] & (kTab - 1)));
        seen[u] = x >= 0 && y >= 0 && x < max_x && y < max_y ? 255 : 0;
      }
    }
    H_ = G;
    size_ = sz;
    source_ = camera_image.size();
    ++maps_made_;
  }
  cv::remap(camera_image, out, map1_, map2_, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar::all(0));
}

cv::Mat1b TableView::coverage(cv::Size camera_size) const {
  // The warper's footprint, so that the set written with it and the node agree pixel for pixel.
  TableWarper w;
  cv::Mat out;
  w.warp(*this, cv::Mat1b(camera_size, uchar(255)), out);
  return w.seen().clone();
}

namespace {
cv::Point2d apply(const cv::Matx33d& H, cv::Point2d p) {
  const cv::Vec3d q = H * cv::Vec3d(p.x, p.y, 1.0);
  return {q[0] / q[2], q[1] / q[2]};
}
}  // namespace

cv::Point2d TableView::toCamera(cv::Point2d view_px) const { return apply(view_to_camera_, view_px); }

std::optional<cv::Point2d> TableView::toView(cv::Point2d camera_px) const {
  if (!std::isfinite(camera_px.x) || !std::isfinite(camera_px.y)) return std::nullopt;
  // The ray must meet the table ahead of the camera: the homogeneous scale of its table point is
  // positive exactly then (G maps the view plane onto the image with a positive depth).
  const cv::Vec3d q = camera_to_view_ * cv::Vec3d(camera_px.x, camera_px.y, 1.0);
  if (!(q[2] > 0) || !std::isfinite(q[0] / q[2]) || !std::isfinite(q[1] / q[2])) return std::nullopt;
  return cv::Point2d(q[0] / q[2], q[1] / q[2]);
}

Eigen::Vector2d TableView::toTable(cv::Point2d p) const {
  const double u0 = (size_.width - 1) / 2.0, v0 = (size_.height - 1) / 2.0;
  return centre_ + (p.x - u0) * mpp_ * right_ + (v0 - p.y) * mpp_ * up_;
}

cv::Point2d TableView::fromTable(const Eigen::Vector2d& t) const {
  const double u0 = (size_.width - 1) / 2.0, v0 = (size_.height - 1) / 2.0;
  const Eigen::Vector2d d = t - centre_;
  return {u0 + d.dot(right_) / mpp_, v0 - d.dot(up_) / mpp_};
}

double TableView::yaw(double angle_deg) const {
  const double a = angle_deg * M_PI / 180.0;
  const Eigen::Vector2d d = std::cos(a) * right_ + std::sin(a) * up_;
  return std::atan2(d.y(), d.x());
}

Eigen::Vector2d TableView::footAt(cv::Point2d view_px, double height_m) const {
  const Eigen::Vector2d t = toTable(view_px);
  if (!std::isfinite(height_m)) return t;
  const Eigen::Vector3d c = table_T_camera_.translation();
  // The ray from the camera centre to the table point; at height h it has come (c.z - h) / c.z of the way.
  return c.head<2>() + (t - c.head<2>()) * ((c.z() - height_m) / c.z());
}

double TableView::heightOver(cv::Point2d view_px, const Eigen::Vector2d& foot) const {
  const Eigen::Vector3d c = table_T_camera_.translation();
  const Eigen::Vector2d d = toTable(view_px) - c.head<2>();
  const double n2 = d.squaredNorm();
  if (!(n2 > 1e-12) || !foot.allFinite()) return std::numeric_limits<double>::quiet_NaN();
  const double s = (foot - c.head<2>()).dot(d) / n2;
  return c.z() * (1.0 - s);
}

cv::Mat1f depthMetres(const cv::Mat& depth) {
  if (depth.empty()) throw Error("depth: the image is empty");
  if (depth.channels() != 1) throw Error("depth: the image must have one channel");
  cv::Mat1f out;
  if (depth.depth() == CV_32F) out = depth;
  else if (depth.depth() == CV_16U) depth.convertTo(out, CV_32F, 1e-3);
  else throw Error("depth: the image must be 32-bit float (m) or 16-bit unsigned (mm)");
  return out;
}

namespace {
double quantile(std::vector<double>& v, double q) {
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(std::floor(q * (v.size() - 1) + 0.5)));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}
}  // namespace

namespace {
// The camera pixels that can see a table square of side `side_m` around `centre` up to height
// `up_to_m` above it: the bounding box of its corners' projections, clipped to the image (the whole
// image when a corner lies behind the camera).
cv::Rect pixelsOver(const cv::Matx33d& K, const Eigen::Isometry3d& table_T_camera, const Eigen::Vector2d& centre,
                    double side_m, double up_to_m, cv::Size image) {
  const Eigen::Isometry3d camera_T_table = table_T_camera.inverse();
  double u0 = 1e300, v0 = 1e300, u1 = -1e300, v1 = -1e300;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d p(centre.x() + ((i & 1) ? 0.5 : -0.5) * side_m, centre.y() + ((i & 2) ? 0.5 : -0.5) * side_m,
                            (i & 4) ? up_to_m : 0.0);
    const Eigen::Vector3d c = camera_T_table * p;
    if (!(c.z() > 1e-3)) return cv::Rect(cv::Point(0, 0), image);
    const double u = K(0, 0) * c.x() / c.z() + K(0, 2), v = K(1, 1) * c.y() / c.z() + K(1, 2);
    u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v);
  }
  const cv::Rect box(cv::Point(int(std::floor(std::max(u0, -1.0))), int(std::floor(std::max(v0, -1.0)))),
                     cv::Point(int(std::ceil(std::min(u1, double(image.width)))) + 1,
                               int(std::ceil(std::min(v1, double(image.height)))) + 1));
  return box & cv::Rect(cv::Point(0, 0), image);
}
constexpr double kTallestObject = 0.6;  // [m] above the table: what the depth fit looks for
}  // namespace

DepthPoint depthPoint(const cv::Mat& depth_in, const cv::Matx33d& K, const Eigen::Isometry3d& table_T_camera,
                      cv::Point2d seed, const cv::Mat& region, int search_px, const DepthPointParams& params) {
  DepthPoint result;
  const cv::Mat1f depth = depthMetres(depth_in);
  if (!region.empty() && (region.size() != depth.size() || region.type() != CV_8UC1))
    throw Error("depth: the region must be an 8-bit mask of the depth image's size");
  if (!std::isfinite(seed.x) || !std::isfinite(seed.y)) return result;
  const double fx = K(0, 0), fy = K(1, 1), cx = K(0, 2), cy = K(1, 2);
  if (!(fx > 0) || !(fy > 0)) throw Error("depth: the camera matrix K is not a pinhole's");
  const Eigen::Matrix3d R = table_T_camera.linear();
  const Eigen::Vector3d t = table_T_camera.translation();
  const bool near_only = std::isfinite(params.within_m);
  const double within2 = params.within_m * params.within_m;
  // Height above the table of every pixel with depth (of those that can see the disc around `near`).
  const cv::Rect roi = near_only ? pixelsOver(K, table_T_camera, params.near, 2 * params.within_m, kTallestObject, depth.size())
                                 : cv::Rect(cv::Point(0, 0), depth.size());
  cv::Mat1b above(depth.size(), uchar(0));
  for (int v = roi.y; v < roi.y + roi.height; ++v) {
    const float* z = depth[v];
    const uchar* allowed = region.empty() ? nullptr : region.ptr<uchar>(v);
    uchar* a = above[v];
    const double yn = (v - cy) / fy;
    for (int u = roi.x; u < roi.x + roi.width; ++u) {
      const double zz = z[u];
      if (!(zz > 0) || !std::isfinite(zz) || (allowed && !allowed[u])) continue;
      const Eigen::Vector3d p = R * Eigen::Vector3d((u - cx) / fx * zz, yn * zz, zz) + t;
      if (p.z() < params.min_height_m) continue;
      if (near_only && (p.head<2>() - params.near).squaredNorm() > within2) continue;
      a[u] = 255;
    }
  }
  // The seed, or the object pixel nearest it.
  const int su = int(std::lround(seed.x)), sv = int(std::lround(seed.y));
  cv::Point best(-1, -1);
  double best_d2 = 1e300;
  for (int dv = -search_px; dv <= search_px; ++dv)
    for (int du = -search_px; du <= search_px; ++du) {
      const int u = su + du, v = sv + dv;
      if (u < 0 || v < 0 || u >= depth.cols || v >= depth.rows || !above(v, u)) continue;
      const double d2 = double(du) * du + double(dv) * dv;
      if (d2 < best_d2) best_d2 = d2, best = {u, v};
    }
  if (best.x < 0) return result;
  if (!roi.contains(best)) return result;
  cv::Mat1i labels;
  cv::connectedComponents(above(roi), labels, 8, CV_32S);
  const int id = labels(best - roi.tl());
  std::vector<double> xs, ys, hs;
  for (int v = roi.y; v < roi.y + roi.height; ++v)
    for (int u = roi.x; u < roi.x + roi.width; ++u) {
      if (labels(v - roi.y, u - roi.x) != id) continue;
      const double zz = depth(v, u);
      const Eigen::Vector3d p = R * Eigen::Vector3d((u - cx) / fx * zz, (v - cy) / fy * zz, zz) + t;
      xs.push_back(p.x());
      ys.push_back(p.y());
      hs.push_back(p.z());
    }
  result.points = int(xs.size());
  if (params.keep_points) {
    result.table_points.reserve(xs.size());
    for (std::size_t i = 0; i < xs.size(); ++i) result.table_points.emplace_back(xs[i], ys[i]);
    result.table_heights = hs;
  }
  if (result.points < params.min_points) return result;
  // Along and across the object's own axis when it is known, else the horizontal viewing direction
  // from the camera's foot to the object.
  std::vector<double> mx = xs, my = ys;
  const Eigen::Vector2d mid(quantile(mx, 0.5), quantile(my, 0.5));
  Eigen::Vector2d view_dir = mid - t.head<2>();
  if (view_dir.norm() < 1e-9) view_dir = Eigen::Vector2d(1, 0);
  view_dir.normalize();
  const bool own_axis = !params.round && params.axis.allFinite() && params.axis.norm() > 1e-9;
  const Eigen::Vector2d along = own_axis ? Eigen::Vector2d(params.axis.normalized()) : view_dir;
  const Eigen::Vector2d across(-along.y(), along.x());
  std::vector<double> a(xs.size()), c(xs.size());
  for (std::size_t i = 0; i < xs.size(); ++i) {
    const Eigen::Vector2d d(xs[i] - t.x(), ys[i] - t.y());
    a[i] = d.dot(along);
    c[i] = d.dot(across);
  }
  const double q = std::clamp(params.quantile, 0.0, 0.49);
  const double qa = own_axis || params.round ? std::clamp(params.axis_quantile, 0.0, 0.49) : q;
  const double qc = params.round ? qa : q;  // a disc's width: its rim has few pixels too
  const double a_lo = quantile(a, qa), a_hi = quantile(a, 1 - qa);
  const double c_lo = quantile(c, qc), c_hi = quantile(c, 1 - qc);
  const double c_mid = 0.5 * (c_lo + c_hi);
  // A disc's near edge is in sight, its far edge under its top: the middle is half its width beyond.
  const double a_mid = params.round ? a_lo + 0.5 * (c_hi - c_lo) : 0.5 * (a_lo + a_hi);
  result.foot = t.head<2>() + a_mid * along + c_mid * across;
  result.radius_m = 0.5 * std::max(a_hi - a_lo, c_hi - c_lo);
  {
    double sxx = 0, syy = 0, sxy = 0;
    for (std::size_t i = 0; i < xs.size(); ++i) {
      const double dx = xs[i] - mid.x(), dy = ys[i] - mid.y();
      sxx += dx * dx, syy += dy * dy, sxy += dx * dy;
    }
    result.axis_rad = 0.5 * std::atan2(2 * sxy, sxx - syy);
  }
  result.top_m = quantile(hs, 1 - q);
  result.valid = true;
  return result;
}

cv::Mat1f footprintPicture(const std::vector<Eigen::Vector2d>& table_points, const Eigen::Vector2d& centre,
                           double metres_per_cell, int side) {
  if (!(metres_per_cell > 0) || side < 3) throw Error("footprint: metres_per_cell must be positive, side >= 3");
  cv::Mat1b seen(side, side, uchar(0));
  const double half = (side - 1) / 2.0;
  for (const Eigen::Vector2d& p : table_points) {
    const int u = cvRound(half + (p.x() - centre.x()) / metres_per_cell);
    const int v = cvRound(half - (p.y() - centre.y()) / metres_per_cell);
    if (u >= 0 && v >= 0 && u < side && v < side) seen(v, u) = 255;
  }
  // Close the gaps between the depth pixels' cells, then fill the outline's inside (a mug's hidden
  // bottom, a bowl's).
  cv::morphologyEx(seen, seen, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_ELLIPSE, {3, 3}));
  std::vector<std::vector<cv::Point>> outlines;
  cv::findContours(seen.clone(), outlines, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  cv::drawContours(seen, outlines, -1, cv::Scalar(255), cv::FILLED);
  cv::Mat1f out;
  seen.convertTo(out, CV_32F, 1.0 / 255);
  return out;
}

cv::Mat1f heightPicture(const std::vector<Eigen::Vector2d>& table_points, const std::vector<double>& heights,
                        const Eigen::Vector2d& centre, double metres_per_cell, int side) {
  if (table_points.size() != heights.size()) throw Error("height picture: one height per table point");
  const cv::Mat1f outline = footprintPicture(table_points, centre, metres_per_cell, side);
  cv::Mat1f top(side, side, 0.0f);
  const double half = (side - 1) / 2.0;
  for (std::size_t i = 0; i < table_points.size(); ++i) {
    const Eigen::Vector2d& p = table_points[i];
    const int u = cvRound(half + (p.x() - centre.x()) / metres_per_cell);
    const int v = cvRound(half - (p.y() - centre.y()) / metres_per_cell);
    if (u >= 0 && v >= 0 && u < side && v < side) top(v, u) = std::max(top(v, u), float(heights[i]));
  }
  // The cells inside the outline that no point fell into take their neighbours' height (a grey
  // closing), the rest of the picture is table.
  cv::Mat1f closed;
  const int gap = std::max(1, int(std::lround(0.006 / metres_per_cell)));  // cells: 6 mm either way
  cv::morphologyEx(top, closed, cv::MORPH_CLOSE,
                   cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * gap + 1, 2 * gap + 1}));
  for (int v = 0; v < side; ++v)
    for (int u = 0; u < side; ++u) top(v, u) = outline(v, u) > 0.5f ? std::max(top(v, u), closed(v, u)) : 0.0f;
  return top;
}


cv::Mat1f seenHeights(const cv::Mat& depth_in, const cv::Matx33d& K, const Eigen::Isometry3d& table_T_camera,
                      const Eigen::Vector2d& centre, double metres_per_cell, int side, double min_height_m,
                      double max_height_m) {
  if (!(metres_per_cell > 0) || side < 3) throw Error("seen heights: metres_per_cell must be positive, side >= 3");
  const cv::Mat1f depth = depthMetres(depth_in);
  const double fx = K(0, 0), fy = K(1, 1), cx = K(0, 2), cy = K(1, 2);
  if (!(fx > 0) || !(fy > 0)) throw Error("depth: the camera matrix K is not a pinhole's");
  const Eigen::Matrix3d R = table_T_camera.linear();
  const Eigen::Vector3d t = table_T_camera.translation();
  cv::Mat1f out(side, side, -1.0f);
  const double half = (side - 1) / 2.0;
  const cv::Rect roi = pixelsOver(K, table_T_camera, centre, side * metres_per_cell, max_height_m, depth.size());
  for (int v = roi.y; v < roi.y + roi.height; ++v) {
    const float* z = depth[v];
    const double yn = (v - cy) / fy;
    for (int u = roi.x; u < roi.x + roi.width; ++u) {
      const double zz = z[u];
      if (!(zz > 0) || !std::isfinite(zz)) continue;
      const Eigen::Vector3d p = R * Eigen::Vector3d((u - cx) / fx * zz, yn * zz, zz) + t;
      const int cu = cvRound(half + (p.x() - centre.x()) / metres_per_cell);
      const int cv_ = cvRound(half - (p.y() - centre.y()) / metres_per_cell);
      if (cu < 0 || cv_ < 0 || cu >= side || cv_ >= side) continue;
      const float h = p.z() < min_height_m ? 0.0f : float(p.z());
      out(cv_, cu) = std::max(out(cv_, cu), h);
    }
  }
  return out;
}

namespace {
constexpr double kRingWeight = 0.3;  // of a cell of the table ring around the object, against one on it
constexpr double kRingWidth = 0.009;  // [m] of that ring
constexpr double kTallest = 1.25;    // seen heights count up to this times the object's top

// How many cells can go from every side of a square picture turned about its centre: all but a
// centred square holding every cell that is not 0, at any turn, and `margin` cells more each way. A
// picture cut by that much keeps its centre on the same cell.
int turnFreeBorder(const cv::Mat1f& picture, int margin) {
  const double c = (picture.cols - 1) / 2.0;
  double r = -1;
  for (int v = 0; v < picture.rows; ++v)
    for (int u = 0; u < picture.cols; ++u)
      if (picture(v, u) != 0.0f) r = std::max(r, std::hypot(u - c, v - c));
  if (r < 0) return 0;
  return std::max(0, int(std::floor(c - std::ceil(r) - margin - 1)));
}

cv::Mat1f cutBorder(const cv::Mat1f& picture, int border) {
  if (border <= 0) return picture;
  return picture(cv::Rect(border, border, picture.cols - 2 * border, picture.rows - 2 * border)).clone();
}
}  // namespace

std::vector<FootprintFit> fitFootprint(const cv::Mat1f& learned, const cv::Mat1f& seen,
                                       const std::vector<double>& turns_rad, double metres_per_cell) {
  if (learned.empty() || learned.rows != learned.cols || seen.rows != seen.cols || seen.rows < learned.rows)
    throw Error("footprint fit: square pictures expected, the seen one at least as large as the learned one");
  if (!(metres_per_cell > 0)) throw Error("footprint fit: metres_per_cell must be positive");
  double top = 0;
  cv::minMaxLoc(learned, nullptr, &top);
  std::vector<FootprintFit> fits(turns_rad.size());
  if (!(top > 0)) return fits;
  // Per placement, over the cells the learned object covers and a ring of table around it (weight w,
  // learned height l; seen height s where seen, k = 1 there):
  //   sum w k (l - s)^2 = corr(k, w l^2) - 2 corr(s k, w l) + corr(s^2 k, w),
  // and the cells not seen, sum w - corr(k, w), at a quarter of the top squared.
  cv::Mat1f known, s, s2;
  cv::threshold(seen, known, -0.5, 1.0, cv::THRESH_BINARY);
  // A neighbour much taller than the object costs no more than one a little taller: the fit is not
  // pushed away from it.
  s = cv::min(seen, kTallest * top).mul(known);
  s2 = s.mul(s);
  const double unseen_cost = 0.25 * top * top;
  const cv::Point2f c((learned.cols - 1) / 2.0f, (learned.rows - 1) / 2.0f);
  const int reach = (seen.rows - learned.rows) / 2;
  const int ring_cells = std::max(1, int(std::lround(kRingWidth / metres_per_cell)));
  const cv::Mat ring = cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * ring_cells + 1, 2 * ring_cells + 1});
  // The correlations through one discrete Fourier transform of each picture: of the seen ones once,
  // of the turned learned ones per turn, and one inverse per turn of their spectra summed. The
  // transform's side holds the seen picture, so that the placements wanted do not wrap around.
  const int side = cv::getOptimalDFTSize(seen.rows);
  auto spectrum = [&](const cv::Mat1f& m) {
    cv::Mat1f padded = cv::Mat1f::zeros(side, side);
    m.copyTo(padded(cv::Rect(0, 0, m.cols, m.rows)));
    cv::Mat f;
    cv::dft(padded, f, 0, m.rows);
    return f;
  };
  const cv::Mat f_known = spectrum(known), f_s = spectrum(s), f_s2 = spectrum(s2);
  const int places = 2 * reach + 1;
  cv::Mat1f l, body, w, wl, wl2, cost, r;
  cv::Mat sum, term;
  for (std::size_t i = 0; i < turns_rad.size(); ++i) {
    const double deg = turns_rad[i] * 180 / M_PI;
    cv::warpAffine(learned, l, cv::getRotationMatrix2D(c, deg, 1.0), learned.size(), cv::INTER_LINEAR,
                   cv::BORDER_CONSTANT, cv::Scalar(0));
    cv::threshold(l, body, 1e-4, 1.0, cv::THRESH_BINARY);
    cv::dilate(body, w, ring);
    w = body + kRingWeight * (w - body);
    wl = w.mul(l);
    wl2 = wl.mul(l);
    const double sum_w = cv::sum(w)[0];
    // corr(k, w l^2 - u w) - 2 corr(s, w l) + corr(s^2, w), u the cost of a cell not seen.
    const cv::Mat f_w = spectrum(w);
    cv::mulSpectrums(f_known, spectrum(cv::Mat1f(wl2 - unseen_cost * w)), sum, 0, true);
    cv::mulSpectrums(f_s, spectrum(wl), term, 0, true);
    cv::scaleAdd(term, -2.0, sum, sum);
    cv::mulSpectrums(f_s2, f_w, term, 0, true);
    sum += term;
    cv::idft(sum, r, cv::DFT_SCALE | cv::DFT_REAL_OUTPUT, places);
    cost = (r(cv::Rect(0, 0, places, places)) + unseen_cost * sum_w) / sum_w;
    cv::Point best;
    double lo = 0;
    cv::minMaxLoc(cost, &lo, nullptr, &best, nullptr);
    double du = best.x, dv = best.y;
    if (best.x > 0 && best.x < cost.cols - 1)
      du += parabolicOffset(-cost(best.y, best.x - 1), -cost(best), -cost(best.y, best.x + 1));
    if (best.y > 0 && best.y < cost.rows - 1)
      dv += parabolicOffset(-cost(best.y - 1, best.x), -cost(best), -cost(best.y + 1, best.x));
    fits[i].turn_rad = turns_rad[i];
    fits[i].offset = Eigen::Vector2d((du - reach) * metres_per_cell, -(dv - reach) * metres_per_cell);
    fits[i].cost = std::max(0.0, lo);
  }
  return fits;
}

namespace {
// The p.coarse_keep of `turns` at which the learned heights fit the seen ones best on pictures
// p.coarse_factor times coarser: the learned heights averaged over each coarse cell, the seen ones
// sampled (a cell not seen stays not seen). The coarse fit only ranks the turns; its places are not
// used.
std::vector<double> coarseBest(const cv::Mat1f& learned, const cv::Mat1f& seen, const std::vector<double>& turns,
                               const FootprintPlaceParams& p) {
  const int f = p.coarse_factor;
  const int side = std::max(1, (learned.rows + f - 1) / f);
  // The seen picture keeps the learned one's margin, in coarse cells, on every side.
  const int seen_side = side + 2 * std::max(1, (seen.rows - learned.rows) / (2 * f));
  cv::Mat1f coarse_learned, coarse_seen;
  cv::resize(learned, coarse_learned, cv::Size(side, side), 0, 0, cv::INTER_AREA);
  cv::resize(seen, coarse_seen, cv::Size(seen_side, seen_side), 0, 0, cv::INTER_NEAREST);
  const std::vector<FootprintFit> fits =
      fitFootprint(coarse_learned, coarse_seen, turns, p.metres_per_cell * learned.rows / side);
  std::vector<int> order(turns.size());
  std::iota(order.begin(), order.end(), 0);
  const int keep = std::min(p.coarse_keep, int(order.size()));
  std::partial_sort(order.begin(), order.begin() + keep, order.end(),
                    [&](int a, int b) { return fits[a].cost < fits[b].cost; });
  std::vector<double> out;
  for (int k = 0; k < keep; ++k) out.push_back(turns[order[k]]);
  return out;
}
}  // namespace

void validate(const FootprintPlaceParams& p) {
  if (!(p.step_deg > 0) || !(p.window_deg >= 0) || !(p.reach_m >= 0))
    throw Error("footprint place: step_deg must be positive, window_deg and reach_m not negative");
  if (!(p.other_turns_deg >= 1 && p.other_turns_deg <= 360))
    throw Error("footprint place: other_turns_deg must be within [1, 360] degrees");
  if (p.coarse_factor < 1 || p.coarse_keep < 0)
    throw Error("footprint place: coarse_factor must be at least 1, coarse_keep not negative");
  if (!(p.far_reach_m >= 0) || !(p.far_cost >= 0))
    throw Error("footprint place: far_reach_m and far_cost must not be negative");
}

namespace {
// placeByFootprint's search within reach_m of the prior, on the depth in metres.
FootprintPlace placeWithin(const cv::Mat1f& learned, const cv::Mat1f& d, const cv::Matx33d& K,
                           const Eigen::Isometry3d& table_T_camera, const Eigen::Vector2d& prior, double recognised,
                           int symmetry, const FootprintPlaceParams& p, double reach_m) {
  FootprintPlace out;
  const int reach = int(std::lround(reach_m / p.metres_per_cell));
  // Heights above twice the object's top (and a few centimetres) count no more than a little above it
  // in the fit: the pixels that see only such heights over the picture's edge need not be read.
  double top = 0;
  cv::minMaxLoc(learned, nullptr, &top);
  out.top_m = top;
  const double reach_up = std::min(kTallestObject, 2 * top + 0.03);
  const cv::Mat1f seen =
      seenHeights(d, K, table_T_camera, prior, p.metres_per_cell, learned.rows + 2 * reach, 0.005, reach_up);
  // The other turns, every other_turns_deg around the circle, that the symmetry does not make alike
  // (none for a body alike at any turn): the quarter turns among them (a box's long side for its short
  // one, the confusion seen most) and the finer turns between.
  const int n_turns = int(std::lround(360.0 / p.other_turns_deg));
  const double other_deg = 360.0 / n_turns;
  const int per = 2 * int(std::floor(p.window_deg / p.step_deg)) + 1;
  auto around = [&](double deg) {
    std::vector<double> t;
    for (int j = 0; j < per; ++j) t.push_back(recognised + (deg + (j - per / 2) * p.step_deg) * M_PI / 180);
    return t;
  };
  // Any turn alike (symmetry 0): only the place is sought, at the recognised turn.
  std::vector<double> turns = symmetry == 0 ? std::vector<double>{recognised} : around(0.0);
  std::vector<double> quarter_turns, finer_turns;
  if (symmetry != 0)
    for (int q = 1; q < n_turns; ++q) {
      const double deg = q * other_deg;
      if (std::abs(std::remainder(deg, 360.0 / std::max(1, symmetry))) < 1e-6) continue;
      const std::vector<double> t = around(deg);
      std::vector<double>& to = std::abs(std::remainder(deg, 90.0)) < 1e-6 ? quarter_turns : finer_turns;
      to.insert(to.end(), t.begin(), t.end());
    }
  if (p.coarse_factor > 1 && p.coarse_keep > 0 && int(finer_turns.size()) > p.coarse_keep)
    finer_turns = coarseBest(learned, seen, finer_turns, p);
  const int n_near = int(turns.size()), n_quarter = int(quarter_turns.size());
  turns.insert(turns.end(), quarter_turns.begin(), quarter_turns.end());
  turns.insert(turns.end(), finer_turns.begin(), finer_turns.end());
  const std::vector<FootprintFit> fits = fitFootprint(learned, seen, turns, p.metres_per_cell);
  // The best fit near the recognised turn, at a quarter turn, and at a finer turn.
  auto best = [&](int from, int to) {
    int b = -1;
    for (int i = from; i < to; ++i)
      if (b < 0 || fits[i].cost < fits[b].cost) b = i;
    return b;
  };
  const int near = best(0, n_near);
  const int quarter = best(n_near, n_near + n_quarter);
  const int finer = best(n_near + n_quarter, int(fits.size()));
  if (!std::isfinite(fits[near].cost)) return out;
  // A quarter turn is taken when it fits clearly better than the recognised one; a finer turn when it
  // fits clearly better than both: beside a taller neighbour hiding part of the object, a turn a step
  // from the right one can fit a little better than it.
  int chosen = near;
  if (quarter >= 0 && fits[quarter].cost < (1.0 - p.margin) * fits[near].cost) chosen = quarter;
  const double plain = quarter >= 0 ? std::min(fits[near].cost, fits[quarter].cost) : fits[near].cost;
  if (finer >= 0 && fits[finer].cost < (1.0 - p.margin) * plain) chosen = finer;
  const bool turn = chosen != near;
  const FootprintFit& f = fits[chosen];
  out.valid = true;
  out.turned = turn;
  out.turn_rad = turn ? std::remainder(f.turn_rad, 2 * M_PI) : recognised;
  if (p.fine_deg > 0 && symmetry != 0) {
    // The turn refined on the footprint's outline: the fits a step or two either side, and a
    // parabola through the best and its neighbours.
    const double st = p.fine_deg * M_PI / 180;
    std::vector<double> around{f.turn_rad - 2 * st, f.turn_rad - st, f.turn_rad + st, f.turn_rad + 2 * st};
    const std::vector<FootprintFit> fine = fitFootprint(learned, seen, around, p.metres_per_cell);
    const FootprintFit* row[5] = {&fine[0], &fine[1], &f, &fine[2], &fine[3]};
    int b = 2;
    for (int k = 0; k < 5; ++k)
      if (row[k]->cost < row[b]->cost) b = k;
    if (b > 0 && b < 4) {
      const double off = parabolicOffset(-row[b - 1]->cost, -row[b]->cost, -row[b + 1]->cost);
      out.turn_rad = std::remainder(f.turn_rad + ((b - 2) + off) * st, 2 * M_PI);
      out.refined = true;
    }
  }
  out.foot = prior + f.offset;
  out.cost = f.cost;
  // The pixels on the placed object: the learned body at the fit's turn, a ring of cells wider, moved
  // by its offset into the seen picture's cells.
  cv::Mat1f turned, body;
  const cv::Point2f c((learned.cols - 1) / 2.0f, (learned.rows - 1) / 2.0f);
  cv::warpAffine(learned, turned, cv::getRotationMatrix2D(c, f.turn_rad * 180 / M_PI, 1.0), learned.size(),
                 cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
  cv::threshold(turned, body, 1e-4, 1.0, cv::THRESH_BINARY);
  const int margin = 2 * int(std::lround(p.region_margin_m / p.metres_per_cell)) + 1;
  cv::dilate(body, body, cv::getStructuringElement(cv::MORPH_ELLIPSE, {margin, margin}));
  const cv::Mat1f seen_body =
      [&] {
        cv::Mat1f m(seen.size(), 0.0f);
        const cv::Matx23d shift(1, 0, reach + f.offset.x() / p.metres_per_cell, 0, 1, reach - f.offset.y() / p.metres_per_cell);
        cv::warpAffine(body, m, cv::Mat(shift), seen.size(), cv::INTER_NEAREST, cv::BORDER_CONSTANT, cv::Scalar(0));
        return m;
      }();
  out.region = cv::Mat1b(d.size(), uchar(0));
  const double fx = K(0, 0), fy = K(1, 1), cx = K(0, 2), cy = K(1, 2);
  const Eigen::Matrix3d R = table_T_camera.linear();
  const Eigen::Vector3d t = table_T_camera.translation();
  const double half = (seen.rows - 1) / 2.0;
  const cv::Rect roi = pixelsOver(K, table_T_camera, prior, seen.rows * p.metres_per_cell, reach_up, d.size());
  for (int v = roi.y; v < roi.y + roi.height; ++v)
    for (int u = roi.x; u < roi.x + roi.width; ++u) {
      const double zz = d(v, u);
      if (!(zz > 0) || !std::isfinite(zz)) continue;
      const Eigen::Vector3d q = R * Eigen::Vector3d((u - cx) / fx * zz, (v - cy) / fy * zz, zz) + t;
      const int cu = cvRound(half + (q.x() - prior.x()) / p.metres_per_cell);
      const int cv_ = cvRound(half - (q.y() - prior.y()) / p.metres_per_cell);
      if (cu >= 0 && cv_ >= 0 && cu < seen.cols && cv_ < seen.rows && seen_body(cv_, cu) > 0.5f) out.region(v, u) = 255;
    }
  return out;
}
}  // namespace

FootprintPlace placeByFootprint(const cv::Mat1f& learned, const cv::Mat& depth, const cv::Matx33d& K,
                                const Eigen::Isometry3d& table_T_camera, const Eigen::Vector2d& prior,
                                double recognised, int symmetry, const FootprintPlaceParams& p) {
  if (learned.empty() || !prior.allFinite() || !std::isfinite(recognised)) return FootprintPlace();
  validate(p);
  const cv::Mat1f d = depthMetres(depth);  // once: a 16-bit image is converted, a 32-bit one shared
  // The fit weighs only the learned body, its ring of table and (for the region) a margin around it,
  // at every turn: the learned picture's cells beyond go, and with them as many of the seen picture's
  // and of its transforms. Cut by whole coarse cells, so that the coarse pictures' cells stay where
  // they were on the object.
  const int ring_cells = std::max(1, int(std::lround(kRingWidth / p.metres_per_cell)));
  const int margin_cells = int(std::lround(p.region_margin_m / p.metres_per_cell));
  int border = learned.rows == learned.cols ? turnFreeBorder(learned, ring_cells + margin_cells + 1) : 0;
  border -= border % std::max(1, p.coarse_factor);
  const cv::Mat1f body = cutBorder(learned, border);
  const FootprintPlace near = placeWithin(body, d, K, table_T_camera, prior, recognised, symmetry, p, p.reach_m);
  if (!near.valid || !(p.far_reach_m > p.reach_m) || !(near.cost > p.far_cost * near.top_m * near.top_m))
    return near;
  // Nothing near fits: the object may lie beside where it was put.
  FootprintPlace far = placeWithin(body, d, K, table_T_camera, prior, recognised, symmetry, p, p.far_reach_m);
  if (!far.valid || !(far.cost < (1.0 - p.margin) * near.cost)) return near;
  far.far = true;
  return far;
}

namespace {
// The part of a footprint picture that is not alike at every turn about its centre: the picture less
// its mean over each ring (a disc's body leaves nothing, a mug's handle stays), lightly blurred so that
// the fit varies smoothly with the turn.
cv::Mat1f unevenPart(const cv::Mat1f& picture) {
  const double cx = (picture.cols - 1) / 2.0, cy = (picture.rows - 1) / 2.0;
  const int rings = int(std::ceil(std::hypot(cx, cy))) + 1;
  std::vector<double> sum(rings, 0.0), count(rings, 0.0);
  for (int v = 0; v < picture.rows; ++v)
    for (int u = 0; u < picture.cols; ++u) {
      const int k = cvRound(std::hypot(u - cx, v - cy));
      sum[k] += picture(v, u), count[k] += 1;
    }
  cv::Mat1f out(picture.size());
  for (int v = 0; v < picture.rows; ++v)
    for (int u = 0; u < picture.cols; ++u) {
      const int k = cvRound(std::hypot(u - cx, v - cy));
      out(v, u) = float(picture(v, u) - sum[k] / count[k]);
    }
  cv::GaussianBlur(out, out, cv::Size(5, 5), 1.0);
  return out;
}
}  // namespace

std::vector<double> footprintTurnScores(const cv::Mat1f& learned, const cv::Mat1f& seen, double step_deg) {
  if (learned.empty() || learned.size() != seen.size()) throw Error("footprint: the pictures must be of one size");
  if (!(step_deg > 0) || step_deg > 180) throw Error("footprint: step_deg must be in (0, 180]");
  const int n = std::max(1, int(std::lround(360.0 / step_deg)));
  std::vector<double> scores(n, 0.0);
  cv::Mat1f a = unevenPart(learned), b = unevenPart(seen);
  const double nb = cv::norm(b);
  // The products need only the cells that the learned part reaches at some turn (and one more for the
  // turn's interpolation): the rest of both pictures goes before the turns.
  const int border = learned.rows == learned.cols ? turnFreeBorder(a, 1) : 0;
  a = cutBorder(a, border);
  b = cutBorder(b, border);
  const cv::Point2f c((a.cols - 1) / 2.0f, (a.rows - 1) / 2.0f);
  cv::Mat turned;
  for (int k = 0; k < n; ++k) {
    // Counter-clockwise on the table is counter-clockwise as displayed (y up): OpenCV's positive angle.
    cv::warpAffine(cv::Mat(a), turned, cv::getRotationMatrix2D(c, k * step_deg, 1.0), a.size(), cv::INTER_LINEAR,
                   cv::BORDER_CONSTANT, cv::Scalar(0));
    const double na = cv::norm(turned);
    scores[k] = na > 1e-9 && nb > 1e-9 ? turned.dot(cv::Mat(b)) / (na * nb) : 0.0;
  }
  return scores;
}

namespace {
constexpr double kFootprintAreaTolerance = 0.25;  // share of the learned footprint's area
}  // namespace

double chooseTurn(const cv::Mat1f& learned, const cv::Mat1f& seen, double recognised_rad, double margin,
                  double window_deg, double step_deg) {
  // A footprint of another size than the learned one (a neighbour touching it, part of it hidden)
  // says nothing about the object's turn.
  const double a_learned = cv::sum(learned)[0], a_seen = cv::sum(seen)[0];
  if (!(a_learned > 0) || std::abs(a_seen - a_learned) > kFootprintAreaTolerance * a_learned) return recognised_rad;
  const std::vector<double> scores = footprintTurnScores(learned, seen, step_deg);
  const int n = int(scores.size());
  const double rec_deg = recognised_rad * 180 / M_PI;
  // A footprint alike at half a turn (a box's) cannot tell the recogniser's twins apart: for it the
  // turns near the recognised one's twin are no candidates.
  const std::vector<double> self = footprintTurnScores(learned, learned, 180.0);
  const bool twin = self.size() > 1 && self[1] > 0.5;
  int best = -1, best_near = -1;
  for (int k = 0; k < n; ++k) {
    const bool at_twin = twin && std::abs(std::remainder(k * step_deg - rec_deg - 180.0, 360.0)) <= window_deg;
    if (!at_twin && (best < 0 || scores[k] > scores[best])) best = k;
    if (std::abs(std::remainder(k * step_deg - rec_deg, 360.0)) <= window_deg &&
        (best_near < 0 || scores[k] > scores[best_near]))
      best_near = k;
  }
  const double near_score = best_near >= 0 ? scores[best_near] : 0.0;
  if (best < 0 || !(scores[best] > near_score + margin)) return recognised_rad;
  // The best turn, refined by a parabola through its neighbours.
  const double off = parabolicOffset(scores[(best + n - 1) % n], scores[best], scores[(best + 1) % n]);
  return std::remainder((best + off) * step_deg, 360.0) * M_PI / 180;
}

namespace {
// Where camera pixel px's ray meets the table (z = 0) [m, table frame]; NaN where it does not ahead.
Eigen::Vector2d rayOnTable(const cv::Matx33d& K, const Eigen::Isometry3d& table_T_camera, cv::Point2d px) {
  const Eigen::Vector3d ray =
      table_T_camera.linear() * Eigen::Vector3d((px.x - K(0, 2)) / K(0, 0), (px.y - K(1, 2)) / K(1, 1), 1);
  const Eigen::Vector3d c = table_T_camera.translation();
  if (!(ray.z() < 0) || !(c.z() > 0)) return Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
  return (c - (c.z() / ray.z()) * ray).head<2>();
}
}  // namespace

LearnedFootprint learnFootprint(const cv::Mat& depth, const cv::Matx33d& K, const Eigen::Isometry3d& table_T_camera,
                                cv::Point2d camera_px, double learned_yaw_rad, int symmetry, bool middle_in_camera) {
  LearnedFootprint out;
  const DepthPoint first = depthPoint(depth, K, table_T_camera, camera_px);
  if (!first.valid) return out;
  // The foot as depthPose takes it: along and across the object's long axis, here the principal axis
  // of its points on the table.
  DepthPointParams dpp;
  dpp.round = symmetry == 0;
  dpp.axis = Eigen::Vector2d(std::cos(first.axis_rad), std::sin(first.axis_rad));
  dpp.keep_points = true;
  const DepthPoint dp = depthPoint(depth, K, table_T_camera, camera_px, cv::Mat(), 8, dpp);
  if (!dp.valid) return out;
  out.valid = true;
  out.foot = dp.foot;
  out.radius_m = dp.radius_m;
  out.top_m = dp.top_m;
  out.points = dp.points;
  if (std::isfinite(learned_yaw_rad)) {
    out.yaw_rad = learned_yaw_rad;
    out.axis_offset_rad = first.axis_rad - learned_yaw_rad;
    out.picture = footprintPicture(dp.table_points, dp.foot, out.metres_per_cell);
    out.heights = heightPicture(dp.table_points, dp.table_heights, dp.foot, out.metres_per_cell);
    // The solid: the heights at every turn alike.
    out.solid = out.heights.clone();
    const int turns = symmetry == 0 ? 36 : 1;
    const cv::Point2f centre((out.heights.cols - 1) / 2.0f, (out.heights.rows - 1) / 2.0f);
    cv::Mat1f turned;
    for (int k = 1; k < turns; ++k) {
      cv::warpAffine(out.heights, turned, cv::getRotationMatrix2D(centre, k * 360.0 / turns, 1.0), out.heights.size(),
                     cv::INTER_NEAREST, cv::BORDER_CONSTANT, cv::Scalar(0));
      out.solid = cv::max(out.solid, turned);
    }
    // Where the learned pixel's ray meets the table, against the solid's silhouette's middle.
    const Eigen::Vector3d c = table_T_camera.translation();
    const Eigen::Vector2d seen = rayOnTable(K, table_T_camera, camera_px);
    const Eigen::Vector2d middle =
        silhouetteMiddle(out.solid, out.metres_per_cell, out.foot, 0.0, K, table_T_camera, middle_in_camera);
    if (seen.allFinite() && middle.allFinite()) {
      out.view_azimuth_rad = std::atan2(out.foot.y() - c.y(), out.foot.x() - c.x());
      out.middle_offset = Eigen::Rotation2Dd(-out.view_azimuth_rad) * (seen - middle);
      out.middle_in_camera = middle_in_camera;
    }
  }
  return out;
}

Eigen::Vector2d silhouetteMiddle(const cv::Mat1f& heights, double metres_per_cell, const Eigen::Vector2d& foot,
                                 double turn_rad, const cv::Matx33d& K, const Eigen::Isometry3d& table_T_camera,
                                 bool in_camera) {
  const Eigen::Vector2d none = Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
  const Eigen::Vector3d camera = table_T_camera.translation();
  if (heights.empty() || !(metres_per_cell > 0) || !foot.allFinite() || !std::isfinite(turn_rad) ||
      !camera.allFinite())
    return none;
  // Each column: its cell's square on the table and where the rays through its top's corners meet
  // the table (the square grown away from below the camera).
  const double half_u = (heights.cols - 1) / 2.0, half_v = (heights.rows - 1) / 2.0;
  const Eigen::Rotation2Dd turn(turn_rad);
  const Eigen::Vector2d cxy = camera.head<2>();
  const Eigen::Vector2d corner[4] = {turn * Eigen::Vector2d(-0.5, -0.5) * metres_per_cell,
                                     turn * Eigen::Vector2d(0.5, -0.5) * metres_per_cell,
                                     turn * Eigen::Vector2d(0.5, 0.5) * metres_per_cell,
                                     turn * Eigen::Vector2d(-0.5, 0.5) * metres_per_cell};
  std::vector<std::array<Eigen::Vector2d, 8>> columns;
  Eigen::AlignedBox2d box;
  for (int v = 0; v < heights.rows; ++v)
    for (int u = 0; u < heights.cols; ++u) {
      const double h = heights(v, u);
      if (!(h > 0)) continue;
      if (!(camera.z() - h > 1e-3)) return none;
      const double grow = camera.z() / (camera.z() - h);
      const Eigen::Vector2d p =
          foot + turn * Eigen::Vector2d((u - half_u) * metres_per_cell, -(v - half_v) * metres_per_cell);
      std::array<Eigen::Vector2d, 8> c;
      for (int k = 0; k < 4; ++k) {
        c[k] = p + corner[k];
        c[4 + k] = cxy + (c[k] - cxy) * grow;
        box.extend(c[k]);
        box.extend(c[4 + k]);
      }
      columns.push_back(c);
    }
  if (columns.empty()) return none;
  // Drawn on the table at half the picture's cells (coarser where the silhouette is very long).
  const double cell = std::max(metres_per_cell / 2, box.sizes().maxCoeff() / 1000.0);
  const cv::Size size(int(std::ceil(box.sizes().x() / cell)) + 3, int(std::ceil(box.sizes().y() / cell)) + 3);
  cv::Mat1b sil(size, uchar(0));
  constexpr int kShift = 4;  // fractional bits of the corners
  std::vector<cv::Point> pts(8), hull;
  for (const auto& c : columns) {
    for (int k = 0; k < 8; ++k)
      pts[k] = cv::Point(int(std::lround((1 + (c[k].x() - box.min().x()) / cell) * (1 << kShift))),
                         int(std::lround((1 + (c[k].y() - box.min().y()) / cell) * (1 << kShift))));
    cv::convexHull(pts, hull);
    cv::fillConvexPoly(sil, hull, cv::Scalar(255), cv::LINE_8, kShift);
  }
  auto tablePoint = [&](double x, double y) {
    return Eigen::Vector2d(box.min() + cell * (Eigen::Vector2d(x, y) - Eigen::Vector2d::Ones()));
  };
  if (!in_camera) {
    const cv::Moments mo = cv::moments(sil, true);
    if (!(mo.m00 > 0)) return none;
    return tablePoint(mo.m10 / mo.m00, mo.m01 / mo.m00);
  }
  // In the camera image: every cell at its pixel, weighted by the pixels it covers there. A patch of
  // the table at depth Z along the optical axis covers fx fy h / Z^3 pixels per square metre, h the
  // camera's height above the table: the weight is 1 / Z^3.
  const Eigen::Isometry3d camera_T_table = table_T_camera.inverse();
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  double weight = 0;
  for (int y = 0; y < sil.rows; ++y)
    for (int x = 0; x < sil.cols; ++x) {
      if (!sil(y, x)) continue;
      const Eigen::Vector2d t = tablePoint(x, y);
      const Eigen::Vector3d q = camera_T_table * Eigen::Vector3d(t.x(), t.y(), 0);
      if (!(q.z() > 0)) return none;
      const double w = 1.0 / (q.z() * q.z() * q.z());
      sum += w * Eigen::Vector2d(K(0, 0) * q.x() / q.z() + K(0, 2), K(1, 1) * q.y() / q.z() + K(1, 2));
      weight += w;
    }
  if (!(weight > 0)) return none;
  return rayOnTable(K, table_T_camera, cv::Point2d(sum.x() / weight, sum.y() / weight));
}

Eigen::Vector2d footFromSilhouette(const LearnedFootprint& learned, const cv::Matx33d& K,
                                   const Eigen::Isometry3d& table_T_camera, const Eigen::Vector2d& seen_xy,
                                   std::optional<double> turn_rad, const std::optional<Eigen::Vector2d>& start) {
  const Eigen::Vector2d none = Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
  const Eigen::Vector3d camera = table_T_camera.translation();
  if (!learned.valid || learned.solid.empty() || !learned.middle_offset.allFinite() ||
      !std::isfinite(learned.view_azimuth_rad) || !seen_xy.allFinite() || !camera.allFinite() ||
      (turn_rad && !std::isfinite(*turn_rad)))
    return none;
  // The view's direction from below the camera, the object's turn: the recognised one, or for an
  // object alike at any turn the view's since learning.
  auto azimuth = [&](const Eigen::Vector2d& foot) { return std::atan2(foot.y() - camera.y(), foot.x() - camera.x()); };
  auto turnAt = [&](const Eigen::Vector2d& foot) {
    return turn_rad ? *turn_rad : azimuth(foot) - learned.view_azimuth_rad;
  };
  auto offsetAt = [&](const Eigen::Vector2d& foot) {
    return Eigen::Vector2d(Eigen::Rotation2Dd(azimuth(foot)) * learned.middle_offset);
  };
  // The foot moved by what its silhouette's middle misses the seen point by, until it meets it. The
  // middle moves with the foot by a little more than the foot (the lean grows with the distance from
  // below the camera): each step is the miss divided by that gain, as the last step measured it.
  auto missAt = [&](const Eigen::Vector2d& foot) -> Eigen::Vector2d {
    const Eigen::Vector2d m = silhouetteMiddle(learned.solid, learned.metres_per_cell, foot, turnAt(foot), K,
                                               table_T_camera, learned.middle_in_camera);
    return m.allFinite() ? Eigen::Vector2d(seen_xy - (m + offsetAt(foot))) : none;
  };
  Eigen::Vector2d foot = start && start->allFinite() ? *start : Eigen::Vector2d(seen_xy - offsetAt(seen_xy));
  Eigen::Vector2d miss = missAt(foot);
  double gain = 1.0;
  for (int k = 0; k < 12 && miss.allFinite() && miss.norm() >= 2e-4; ++k) {
    const Eigen::Vector2d step = miss / gain;
    const Eigen::Vector2d next_miss = missAt(foot + step);
    if (!next_miss.allFinite()) return none;
    if (next_miss.norm() < miss.norm()) {
      // The middle moved by (miss - next_miss) for the foot's step.
      const double g = (miss - next_miss).dot(step) / step.squaredNorm();
      foot += step;
      miss = next_miss;
      if (g > 0.5 && g < 3.0) gain = g;
    } else {
      gain *= 2;  // overshot: shorter steps
    }
  }
  return miss.allFinite() && miss.norm() < 2e-3 ? foot : none;
}

DepthPose depthPose(const cv::Mat& depth_in, const cv::Matx33d& K, const Eigen::Isometry3d& table_T_camera,
                    cv::Point2d camera_px, const Eigen::Vector2d& near, double within_m, double yaw_rad,
                    int symmetry, const LearnedFootprint* learned, const DepthPoseOptions& o) {
  DepthPose out;
  out.yaw_rad = yaw_rad;
  const cv::Mat1f depth = depthMetres(depth_in);  // once: a 16-bit image is converted, a 32-bit one shared
  const bool known = learned && learned->valid && std::isfinite(learned->yaw_rad) && std::isfinite(yaw_rad);
  DepthPointParams dpp;
  dpp.near = near;
  dpp.within_m = learned ? learned->reach(within_m) : within_m;
  // The extent along the object's own axis (its yaw on the table), or a disc's for any turn alike.
  const double axis_off = known ? learned->axis_offset_rad : 0.0;
  auto alongYaw = [&](double yaw) {
    if (o.along_object && std::isfinite(yaw)) dpp.axis = Eigen::Vector2d(std::cos(yaw + axis_off), std::sin(yaw + axis_off));
  };
  dpp.round = o.along_object && symmetry == 0;
  alongYaw(yaw_rad);
  // The learned heights fitted to what is seen near the foot without depth say which depth pixels are
  // the object's, and may turn the recognised turn to another that fits clearly better (a box's long
  // side for its short one).
  cv::Mat region;
  double placed_top_m = 0;               // the placed object's top [m]
  std::optional<cv::Point2d> placed_px;  // the placed object's middle, camera pixels
  auto middlePx = [&](const Eigen::Vector2d& foot, double top_m) -> std::optional<cv::Point2d> {
    const Eigen::Vector3d c = table_T_camera.inverse() * Eigen::Vector3d(foot.x(), foot.y(), 0.5 * top_m);
    if (!(c.z() > 0)) return std::nullopt;
    return cv::Point2d(K(0, 0) * c.x() / c.z() + K(0, 2), K(1, 1) * c.y() / c.z() + K(1, 2));
  };
  if (o.fit_heights && known && !learned->heights.empty()) {
    const FootprintPlace placed = placeByFootprint(learned->heights, depth, K, table_T_camera, near,
                                                   std::remainder(yaw_rad - learned->yaw_rad, 2 * M_PI), symmetry,
                                                   o.footprint);
    if (placed.valid) {
      region = placed.region;
      out.fit_cost = placed.top_m > 0 ? placed.cost / (placed.top_m * placed.top_m) : out.fit_cost;
      placed_top_m = placed.top_m;
      placed_px = middlePx(placed.foot, placed.top_m);
      if (placed.far && placed_px) {
        // The object lies beside where it was put: its pixels are sought from its placed foot, at
        // half its height, on.
        camera_px = *placed_px;
        dpp.near = placed.foot;
        out.moved_far = true;
      }
      if (placed.turned || placed.refined) {
        out.yaw_rad = learned->yaw_rad + placed.turn_rad;
        out.turn_from_depth = true;
        alongYaw(out.yaw_rad);
      }
    }
  }
  out.camera_px = camera_px;
  const bool turn_by_picture = o.turn_from_footprint && symmetry != 0 && known && !learned->picture.empty();
  dpp.keep_points = turn_by_picture;
  DepthPoint all = depthPoint(depth, K, table_T_camera, camera_px, cv::Mat(), 8, dpp);
  if (!all.valid && placed_px && !out.moved_far) {
    // The estimate's pixel sees no object (bare table between two): the object's pixels are sought
    // from where the learned heights placed it.
    camera_px = *placed_px;
    all = depthPoint(depth, K, table_T_camera, camera_px, cv::Mat(), 8, dpp);
  }
  if (all.valid && turn_by_picture) {
    // The turn from the footprint seen from above where it fits the learned one clearly better than
    // at the recognised turn (a mug's handle): from all the points near the estimate, since the fit's
    // region lies at the turn not yet corrected. The foot stays the one taken along the recognised
    // axis: along the handle's own direction the handle pulls the middle of a mug's extent off its
    // body by half its length.
    const double recognised = std::remainder(out.yaw_rad - learned->yaw_rad, 2 * M_PI);
    const double turn = chooseTurn(learned->picture, footprintPicture(all.table_points, all.foot), recognised);
    if (turn != recognised) {
      out.yaw_rad = learned->yaw_rad + turn;
      out.turn_from_depth = true;
    }
  }
  // The foot from the fit's region; from all the points near the estimate where the region has too few.
  DepthPoint dp = all;
  if (!region.empty()) {
    DepthPointParams on_params = dpp;
    on_params.keep_points = false;
    const DepthPoint on = depthPoint(depth, K, table_T_camera, camera_px, region, 8, on_params);
    if (on.valid) dp = on;
  }
  if (dp.valid) {
    out.valid = true;
    out.foot = dp.foot;
    if (out.moved_far) {  // the object's middle over the foot taken
      if (const auto px = middlePx(out.foot, placed_top_m)) out.camera_px = *px;
    }
  }
  return out;
}

}  // namespace neurodyn
