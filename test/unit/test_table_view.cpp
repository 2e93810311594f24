// The table-rectified view and the object's place from depth: geometry against direct projection,
// the warp against a known table picture, heights, and bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "neurodyn/core/error.h"
#include "neurodyn/core/table_view.h"

using namespace neurodyn;

namespace {

const cv::Matx33d kK(525, 0, 319.5, 0, 525, 239.5, 0, 0, 1);

// The optical frame at `eye`, looking at table point `at` (z forward, x right, y down).
Eigen::Isometry3d lookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& at) {
  const Eigen::Vector3d z = (at - eye).normalized();
  Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ());
  if (x.norm() < 1e-6) x = Eigen::Vector3d::UnitY().cross(z);  // straight down: image right along -y x z
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear().col(0) = x;
  t.linear().col(1) = y;
  t.linear().col(2) = z;
  t.translation() = eye;
  return t;
}

// The robot's head camera: 0.9 m up, 0.55 m behind the point it looks at.
Eigen::Isometry3d oblique() { return lookAt({-0.45, 0.02, 0.9}, {0.10, 0.0, 0.0}); }

cv::Point2d project(const Eigen::Isometry3d& table_T_camera, const Eigen::Vector3d& p) {
  const Eigen::Vector3d c = table_T_camera.inverse() * p;
  return {kK(0, 0) * c.x() / c.z() + kK(0, 2), kK(1, 1) * c.y() / c.z() + kK(1, 2)};
}

}  // namespace

TEST(TableView, SizeCentreAndAxes) {
  const Eigen::Isometry3d cam = oblique();
  TableViewParams p;
  p.metres_per_pixel = 0.002;
  p.width_m = 0.8;
  p.height_m = 0.6;
  const TableView v = TableView::make(kK, cam, {1, 0}, p);
  EXPECT_EQ(v.size(), cv::Size(400, 300));
  // The view's centre is the table point on the optical axis, which the image centre shows.
  const Eigen::Vector2d c = v.toTable({199.5, 149.5});
  EXPECT_NEAR(c.x(), 0.10, 1e-9);
  EXPECT_NEAR(c.y(), 0.0, 1e-9);
  const cv::Point2d img = v.toCamera({199.5, 149.5});
  EXPECT_NEAR(img.x, 319.5, 1e-6);
  EXPECT_NEAR(img.y, 239.5, 1e-6);
  // Up is +x, right is -y; 2 mm a pixel.
  const Eigen::Vector2d up = v.toTable({199.5, 149.5 - 50});
  const Eigen::Vector2d right = v.toTable({199.5 + 50, 149.5});
  EXPECT_NEAR(up.x() - c.x(), 0.1, 1e-9);
  EXPECT_NEAR(right.y() - c.y(), -0.1, 1e-9);
  // Angles counter-clockwise as displayed are counter-clockwise about z.
  EXPECT_NEAR(v.yaw(0), -M_PI / 2, 1e-12);
  EXPECT_NEAR(v.yaw(90), 0, 1e-12);
  EXPECT_NEAR(std::remainder(v.yaw(180) - M_PI / 2, 2 * M_PI), 0, 1e-12);
}

TEST(TableView, CentredOnAGivenTablePoint) {
  const Eigen::Isometry3d cam = oblique();
  const TableView v = TableView::make(kK, cam, {1, 0}, TableViewParams(), Eigen::Vector2d(0.2, -0.05));
  const Eigen::Vector2d c = v.toTable({(v.size().width - 1) / 2.0, (v.size().height - 1) / 2.0});
  EXPECT_NEAR(c.x(), 0.2, 1e-12);
  EXPECT_NEAR(c.y(), -0.05, 1e-12);
  EXPECT_NEAR(v.gaze().x(), 0.10, 1e-9);  // still where the optical axis meets the table
  const cv::Point2d direct = project(cam, {0.25, 0.1, 0.0});
  const cv::Point2d via = v.toCamera(v.fromTable({0.25, 0.1}));
  EXPECT_NEAR(via.x, direct.x, 1e-6);
  EXPECT_NEAR(via.y, direct.y, 1e-6);
}

TEST(TableView, HomographyAgreesWithProjection) {
  const Eigen::Isometry3d cam = oblique();
  const TableView v = TableView::make(kK, cam, {1, 0.3});
  for (double x : {-0.2, 0.0, 0.1, 0.35})
    for (double y : {-0.25, 0.0, 0.2}) {
      const Eigen::Vector2d t(x, y);
      const cv::Point2d direct = project(cam, {x, y, 0.0});
      const cv::Point2d via = v.toCamera(v.fromTable(t));
      EXPECT_NEAR(via.x, direct.x, 1e-6) << x << " " << y;
      EXPECT_NEAR(via.y, direct.y, 1e-6) << x << " " << y;
      const auto back = v.toView(direct);
      ASSERT_TRUE(back.has_value());
      const Eigen::Vector2d again = v.toTable(*back);
      EXPECT_NEAR(again.x(), x, 1e-9);
      EXPECT_NEAR(again.y(), y, 1e-9);
    }
  // A pixel above the horizon sees no table.
  const Eigen::Isometry3d level = lookAt({0, 0, 0.5}, {2.0, 0, 0.3});
  const TableView w = TableView::make(kK, level, {1, 0});
  EXPECT_FALSE(w.toView({319.5, 0.0}).has_value());
  EXPECT_TRUE(w.toView({319.5, 479.0}).has_value());
}

TEST(TableView, WarpShowsTheTableFromAbove) {
  // A picture of the table at 1 mm a pixel around (0.1, 0): a bar turned by 30 degrees and a dot.
  const Eigen::Isometry3d cam = oblique();
  const int n = 600;
  cv::Mat3b table(n, n, cv::Vec3b(60, 60, 60));
  auto tablePx = [&](double x, double y) { return cv::Point2f(float(n / 2 - (y - 0.0) * 1000), float(n / 2 - (x - 0.1) * 1000)); };
  const double a = 30 * M_PI / 180;  // from the table's x axis, about z
  const Eigen::Vector2d mid(0.15, 0.05), dir(std::cos(a), std::sin(a));
  cv::line(table, tablePx(mid.x() - 0.08 * dir.x(), mid.y() - 0.08 * dir.y()),
           tablePx(mid.x() + 0.08 * dir.x(), mid.y() + 0.08 * dir.y()), cv::Scalar(255, 255, 255), 12);
  cv::circle(table, tablePx(0.0, -0.1), 8, cv::Scalar(0, 0, 255), -1);
  // The camera's image of it: table picture pixel -> table point -> camera pixel.
  const cv::Point2f src[4] = {tablePx(-0.1, -0.2), tablePx(-0.1, 0.2), tablePx(0.3, 0.2), tablePx(0.3, -0.2)};
  cv::Point2f dst[4];
  const double corners[4][2] = {{-0.1, -0.2}, {-0.1, 0.2}, {0.3, 0.2}, {0.3, -0.2}};
  for (int i = 0; i < 4; ++i) {
    const cv::Point2d p = project(cam, {corners[i][0], corners[i][1], 0});
    dst[i] = cv::Point2f(float(p.x), float(p.y));
  }
  cv::Mat image;
  cv::warpPerspective(table, image, cv::getPerspectiveTransform(src, dst), {640, 480});
  const TableView v = TableView::make(kK, cam, {1, 0});
  const cv::Mat view = v.warp(image);
  ASSERT_EQ(view.size(), v.size());
  ASSERT_EQ(view.type(), CV_8UC3);
  // The dot is where its table point is.
  cv::Mat1b red;
  cv::inRange(view, cv::Scalar(0, 0, 150), cv::Scalar(90, 90, 255), red);
  const cv::Moments m = cv::moments(red, true);
  ASSERT_GT(m.m00, 20);
  const cv::Point2d dot = v.fromTable({0.0, -0.1});
  EXPECT_NEAR(m.m10 / m.m00, dot.x, 1.0);
  EXPECT_NEAR(m.m01 / m.m00, dot.y, 1.0);
  // The bar's turn in the view is its turn on the table, and its length its length (2 mm a pixel).
  cv::Mat1b white;
  cv::inRange(view, cv::Scalar(200, 200, 200), cv::Scalar(255, 255, 255), white);
  const cv::Moments b = cv::moments(white, true);
  ASSERT_GT(b.m00, 100);
  const double angle_img = 0.5 * std::atan2(2 * b.mu11, b.mu20 - b.mu02);  // image axes, y down
  const double yaw = v.yaw(-angle_img * 180 / M_PI);  // ccw as displayed
  EXPECT_NEAR(std::remainder(yaw - a, M_PI), 0, 0.02);
  const double len_px = std::sqrt(12.0 * (b.mu20 + b.mu02) / b.m00);  // a thin bar's length from its spread
  EXPECT_NEAR(len_px * v.metresPerPixel(), 0.16, 0.015);
  // Outside the camera's picture the view is black, and coverage says so.
  const cv::Mat1b seen = v.coverage({640, 480});
  EXPECT_EQ(seen(v.size().height / 2, v.size().width / 2), 255);
}

TEST(TableView, FootAndHeightOfARaisedPoint) {
  const Eigen::Isometry3d cam = oblique();
  const TableView v = TableView::make(kK, cam, {1, 0});
  for (double h : {0.0, 0.05, 0.2}) {
    const Eigen::Vector2d foot(0.2, -0.1);
    const auto px = v.toView(project(cam, {foot.x(), foot.y(), h}));
    ASSERT_TRUE(px.has_value());
    const Eigen::Vector2d f = v.footAt(*px, h);
    EXPECT_NEAR(f.x(), foot.x(), 1e-9);
    EXPECT_NEAR(f.y(), foot.y(), 1e-9);
    EXPECT_NEAR(v.heightOver(*px, foot), h, 1e-9);
    // A raised point seen in the view lies beyond its foot, seen from the camera.
    if (h > 0) {
      EXPECT_GT(v.toTable(*px).x(), foot.x());
    }
  }
  const Eigen::Vector2d t = v.footAt({10, 20}, std::numeric_limits<double>::quiet_NaN());
  EXPECT_NEAR((t - v.toTable({10, 20})).norm(), 0, 1e-12);
}

TEST(TableView, BadInputIsRefused) {
  TableViewParams bad;
  bad.metres_per_pixel = 0;
  EXPECT_THROW(TableView::make(kK, oblique(), {1, 0}, bad), Error);
  bad = TableViewParams();
  bad.width_m = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(TableView::make(kK, oblique(), {1, 0}, bad), Error);
  EXPECT_THROW(TableView::make(kK, oblique(), {0, 0}, TableViewParams()), Error);
  EXPECT_THROW(TableView::make(kK, lookAt({0, 0, -0.2}, {0.5, 0, -0.5}), {1, 0}), Error);  // under the table
  EXPECT_THROW(TableView::make(kK, lookAt({0, 0, 0.5}, {1, 0, 0.8}), {1, 0}), Error);      // looking up
  // Given a centre, the optical axis need not meet the table (the geometry still holds).
  const TableView up = TableView::make(kK, lookAt({0, 0, 0.5}, {1, 0, 0.8}), {1, 0}, TableViewParams(), {1.0, 0.0});
  EXPECT_FALSE(std::isfinite(up.gaze().x()));
  cv::Matx33d k = kK;
  k(0, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(TableView::make(k, oblique(), {1, 0}), Error);
  const TableView v = TableView::make(kK, oblique(), {1, 0});
  EXPECT_THROW(v.warp(cv::Mat()), Error);
  EXPECT_FALSE(v.toView({std::nan(""), 3}).has_value());
}

namespace {

// The table-frame direction of pixel (u, v)'s ray (unit depth along the optical axis).
Eigen::Vector3d rayDirection(const Eigen::Isometry3d& cam, int u, int v) {
  return cam.linear() * Eigen::Vector3d((u - kK(0, 2)) / kK(0, 0), (v - kK(1, 2)) / kK(1, 1), 1.0);
}

// A depth image (metres along the optical axis) of the table with an upright cylinder on it.
cv::Mat1f renderCylinder(const Eigen::Isometry3d& cam, const Eigen::Vector2d& axis, double r, double height) {
  cv::Mat1f depth(480, 640, 0.f);
  const Eigen::Vector3d o = cam.translation();
  for (int v = 0; v < 480; ++v)
    for (int u = 0; u < 640; ++u) {
      const Eigen::Vector3d d = rayDirection(cam, u, v);
      double best = std::numeric_limits<double>::infinity();
      if (d.z() < 0) best = -o.z() / d.z();  // the table
      // The side: |(o + s d - axis)_xy| = r.
      const Eigen::Vector2d q = o.head<2>() - axis, e = d.head<2>();
      const double A = e.squaredNorm(), B = 2 * q.dot(e), C = q.squaredNorm() - r * r, D = B * B - 4 * A * C;
      if (D >= 0) {
        const double s = (-B - std::sqrt(D)) / (2 * A);
        const double z = o.z() + s * d.z();
        if (s > 0 && z >= 0 && z <= height) best = std::min(best, s);
      }
      if (d.z() < 0) {  // the top disc
        const double s = (height - o.z()) / d.z();
        if ((o + s * d).head<2>().operator-(axis).norm() <= r) best = std::min(best, s);
      }
      if (std::isfinite(best)) depth(v, u) = float(best);  // the ray has unit depth along the optical axis
    }
  return depth;
}

}  // namespace

TEST(DepthPoint, FootOfACylinderFromItsVisibleHalf) {
  const Eigen::Isometry3d cam = oblique();
  const Eigen::Vector2d axis(0.15, 0.08);
  const double r = 0.04, h = 0.10;
  const cv::Mat1f depth = renderCylinder(cam, axis, r, h);
  const cv::Point2d seed = project(cam, {axis.x(), axis.y(), h / 2});
  const DepthPoint p = depthPoint(depth, kK, cam, seed);
  ASSERT_TRUE(p.valid);
  EXPECT_GT(p.points, 500);
  EXPECT_LT((p.foot - axis).norm(), 0.006) << p.foot.transpose();
  EXPECT_NEAR(p.top_m, h, 0.005);
  // The median of the visible points would be drawn towards the camera by about a radius' half.
  // In millimetres (16UC1) the same.
  cv::Mat depth_mm;
  depth.convertTo(depth_mm, CV_16U, 1000.0);
  const DepthPoint q = depthPoint(depth_mm, kK, cam, seed);
  ASSERT_TRUE(q.valid);
  EXPECT_LT((q.foot - p.foot).norm(), 0.003);
  // A region that leaves the object out, and a seed on the bare table, give nothing.
  cv::Mat1b none(depth.size(), uchar(0));
  EXPECT_FALSE(depthPoint(depth, kK, cam, seed, none).valid);
  EXPECT_FALSE(depthPoint(depth, kK, cam, project(cam, {-0.1, -0.2, 0})).valid);
  // Missing depth (NaN, 0) is skipped, not read.
  cv::Mat1f holes = depth.clone();
  for (int v = 0; v < holes.rows; v += 3)
    for (int u = v % 2; u < holes.cols; u += 3) holes(v, u) = (u % 2) ? 0.f : std::numeric_limits<float>::quiet_NaN();
  const DepthPoint w = depthPoint(holes, kK, cam, seed, cv::Mat(), 8);
  ASSERT_TRUE(w.valid);
  EXPECT_LT((w.foot - axis).norm(), 0.006);
  EXPECT_THROW(depthPoint(cv::Mat(480, 640, CV_8UC1, cv::Scalar(1)), kK, cam, seed), Error);
  EXPECT_THROW(depthPoint(depth, kK, cam, seed, cv::Mat1b(10, 10)), Error);
}

namespace {

// A depth image of the table with a solid given by `inside` (table frame) within the box lo..hi,
// ray-marched in steps of 0.5 mm (then refined to 0.05 mm).
template <class Inside>
cv::Mat1f renderSolid(const Eigen::Isometry3d& cam, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, Inside inside) {
  cv::Mat1f depth(480, 640, 0.f);
  const Eigen::Vector3d o = cam.translation();
  for (int v = 0; v < 480; ++v)
    for (int u = 0; u < 640; ++u) {
      const Eigen::Vector3d d = rayDirection(cam, u, v);
      double s_table = d.z() < 0 ? -o.z() / d.z() : std::numeric_limits<double>::infinity();
      // The ray's span within the box (slabs).
      double s0 = 0, s1 = s_table;
      for (int k = 0; k < 3; ++k) {
        if (std::abs(d[k]) < 1e-12) {
          if (o[k] < lo[k] || o[k] > hi[k]) s1 = -1;
          continue;
        }
        double a = (lo[k] - o[k]) / d[k], b = (hi[k] - o[k]) / d[k];
        if (a > b) std::swap(a, b);
        s0 = std::max(s0, a), s1 = std::min(s1, b);
      }
      double best = s_table;
      for (double s = s0; s <= s1; s += 0.0005)
        if (inside(o + s * d)) {
          double a = s - 0.0005, b = s;
          for (int i = 0; i < 4; ++i) {
            const double m = 0.5 * (a + b);
            (inside(o + m * d) ? b : a) = m;
          }
          best = b;
          break;
        }
      if (std::isfinite(best)) depth(v, u) = float(best);  // the ray has unit depth along the optical axis
    }
  return depth;
}

}  // namespace

TEST(DepthPoint, FootOfABallIsItsNearEdgePlusHalfItsWidth) {
  // A ball's far half is hidden under its top: the middle of the visible extent along the view lies
  // towards the camera; a disc's footprint is its near edge plus half its width across.
  const Eigen::Isometry3d cam = oblique();
  const Eigen::Vector2d c(0.12, -0.06);
  const double r = 0.07;
  const Eigen::Vector3d centre(c.x(), c.y(), r);
  const cv::Mat1f depth = renderSolid(cam, centre - Eigen::Vector3d::Constant(r), centre + Eigen::Vector3d::Constant(r),
                                      [&](const Eigen::Vector3d& p) { return (p - centre).norm() <= r; });
  const cv::Point2d seed = project(cam, centre);
  const DepthPoint along_view = depthPoint(depth, kK, cam, seed);
  ASSERT_TRUE(along_view.valid);
  DepthPointParams disc;
  disc.round = true;
  const DepthPoint p = depthPoint(depth, kK, cam, seed, cv::Mat(), 8, disc);
  ASSERT_TRUE(p.valid);
  EXPECT_LT((p.foot - c).norm(), 0.004) << p.foot.transpose();
  EXPECT_GT((along_view.foot - c).norm(), 0.008) << along_view.foot.transpose();
}

TEST(DepthPoint, FootOfALyingConeAlongItsOwnAxis) {
  // A cone lying with its axis 40 degrees from the viewing direction: its base disc widens one end
  // of its extent along the viewing direction, its thin tip has few pixels. Along and across its own
  // axis the extent is its length and its base's width, centred on its middle.
  const Eigen::Isometry3d cam = oblique();
  const Eigen::Vector2d c(0.14, 0.05);
  const double len = 0.18, r = 0.05, yaw = 40 * M_PI / 180;
  const Eigen::Vector2d ax(std::cos(yaw), std::sin(yaw));
  auto inside = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector2d d = p.head<2>() - c;
    const double s = d.dot(ax);  // -len/2 (base) .. len/2 (tip)
    if (s < -len / 2 || s > len / 2) return false;
    const double radius = r * (0.5 - s / len);
    const double across = d.dot(Eigen::Vector2d(-ax.y(), ax.x())), up = p.z() - r;
    return across * across + up * up <= radius * radius;
  };
  const cv::Mat1f depth = renderSolid(cam, {c.x() - 0.1, c.y() - 0.1, 0}, {c.x() + 0.1, c.y() + 0.1, 2 * r}, inside);
  const cv::Point2d seed = project(cam, {c.x(), c.y(), r});
  DepthPointParams own;
  own.axis = ax;
  const DepthPoint p = depthPoint(depth, kK, cam, seed, cv::Mat(), 8, own);
  ASSERT_TRUE(p.valid);
  EXPECT_LT((p.foot - c).norm(), 0.008) << p.foot.transpose();
  const DepthPoint along_view = depthPoint(depth, kK, cam, seed);
  ASSERT_TRUE(along_view.valid);
  EXPECT_GT((along_view.foot - c).norm(), (p.foot - c).norm() + 0.005) << along_view.foot.transpose();
  // Its principal axis is its long axis (modulo half a turn).
  EXPECT_LT(std::abs(std::remainder(p.axis_rad - yaw, M_PI)), 5 * M_PI / 180);
}

TEST(Footprint, TheTurnOfAMugComesFromItsHandle) {
  // A mug from above: a disc and a handle off it. Learned with the handle along +x, seen turned by
  // 70 degrees: the recogniser's turn (here 5 degrees, as a turn-symmetric body's would be) is
  // replaced by the footprint's; a box, alike at half a turn, keeps the recognised one of its twins.
  auto mug = [](double turn_deg, const Eigen::Vector2d& c) {
    std::vector<Eigen::Vector2d> pts;
    const double t = turn_deg * M_PI / 180;
    const Eigen::Rotation2Dd r(t);
    for (double x = -0.06; x <= 0.06; x += 0.001)
      for (double y = -0.06; y <= 0.06; y += 0.001) {
        const Eigen::Vector2d p(x, y);
        const bool body = p.norm() <= 0.04;
        const bool handle = x > 0.038 && x < 0.058 && std::abs(y) < 0.006;
        if (body || handle) pts.push_back(c + r * p);
      }
    return pts;
  };
  const cv::Mat1f learned = footprintPicture(mug(0, {0.1, 0.2}), {0.1, 0.2});
  const cv::Mat1f seen = footprintPicture(mug(70, {-0.3, 0.05}), {-0.3, 0.05});
  EXPECT_NEAR(cv::sum(learned)[0], cv::sum(seen)[0], 0.05 * cv::sum(learned)[0]);
  const double turn = chooseTurn(learned, seen, 5 * M_PI / 180);
  EXPECT_NEAR(turn * 180 / M_PI, 70.0, 3.0);
  // The same turn from pictures with more bare table around them (the products need only what the
  // learned part reaches at some turn).
  cv::Mat1f learned_wider, seen_wider;
  cv::copyMakeBorder(learned, learned_wider, 20, 20, 20, 20, cv::BORDER_CONSTANT, cv::Scalar(0));
  cv::copyMakeBorder(seen, seen_wider, 20, 20, 20, 20, cv::BORDER_CONSTANT, cv::Scalar(0));
  EXPECT_NEAR(chooseTurn(learned_wider, seen_wider, 5 * M_PI / 180), turn, 1e-3);
  // Near the right turn already: kept as recognised (its texture is the finer read-out).
  EXPECT_DOUBLE_EQ(chooseTurn(learned, seen, 68 * M_PI / 180), 68 * M_PI / 180);
  auto box = [](double turn_deg) {
    std::vector<Eigen::Vector2d> pts;
    const Eigen::Rotation2Dd r(turn_deg * M_PI / 180);
    for (double x = -0.08; x <= 0.08; x += 0.001)
      for (double y = -0.03; y <= 0.03; y += 0.001) pts.push_back(r * Eigen::Vector2d(x, y));
    return pts;
  };
  const cv::Mat1f b0 = footprintPicture(box(0), {0, 0}), b40 = footprintPicture(box(40), {0, 0});
  EXPECT_DOUBLE_EQ(chooseTurn(b0, b40, 220 * M_PI / 180), 220 * M_PI / 180);
  EXPECT_NEAR(std::remainder(chooseTurn(b0, b40, 100 * M_PI / 180) * 180 / M_PI - 40.0, 180.0), 0.0, 3.0);
  EXPECT_THROW(footprintTurnScores(b0, cv::Mat1f(10, 10)), Error);
}

namespace {

// Whether table point p lies in a box standing on the table: centre c, yaw [rad], sides and height.
bool inBox(const Eigen::Vector3d& p, const Eigen::Vector2d& c, double yaw, double length, double width, double height) {
  const Eigen::Vector2d d = p.head<2>() - c;
  const double a = d.x() * std::cos(yaw) + d.y() * std::sin(yaw), b = -d.x() * std::sin(yaw) + d.y() * std::cos(yaw);
  return p.z() >= 0 && p.z() <= height && std::abs(a) <= length / 2 && std::abs(b) <= width / 2;
}

// The two scenes of the footprint tests: a flat box (L x W x H, m) alone at c0, learned; and turned by
// yaw at c1 with a taller box touching its long side.
const double kBoxL = 0.16, kBoxW = 0.08, kBoxH = 0.05;
cv::Mat1f boxAlone(const Eigen::Isometry3d& cam, const Eigen::Vector2d& c0) {
  return renderSolid(cam, {c0.x() - 0.1, c0.y() - 0.1, 0}, {c0.x() + 0.1, c0.y() + 0.1, kBoxH},
                     [&](const Eigen::Vector3d& p) { return inBox(p, c0, 0.0, kBoxL, kBoxW, kBoxH); });
}
cv::Mat1f boxBesideNeighbour(const Eigen::Isometry3d& cam, const Eigen::Vector2d& c1, double yaw) {
  const Eigen::Vector2d n1 = c1 + 0.5 * (kBoxW + 0.10) * Eigen::Vector2d(-std::sin(yaw), std::cos(yaw));
  return renderSolid(cam, {0.0, -0.1, 0}, {0.3, 0.25, 0.12}, [&](const Eigen::Vector3d& p) {
    return inBox(p, c1, yaw, kBoxL, kBoxW, kBoxH) || inBox(p, n1, yaw, 0.10, 0.10, 0.12);
  });
}

// The flat box learned alone at (0.10, 0), unturned, with depth (a box: alike at half a turn).
LearnedFootprint learnedBoxAlone(const Eigen::Isometry3d& cam) {
  const Eigen::Vector2d c0(0.10, 0.0);
  return learnFootprint(boxAlone(cam, c0), kK, cam, project(cam, {c0.x(), c0.y(), kBoxH / 2}), 0.0, 2);
}

}  // namespace

TEST(FootprintPlace, LearnedHeightsKeepATouchingNeighbourOutAndCorrectAQuarterTurn) {
  // A flat box learned alone; then turned and moved with a taller box touching its long side. The
  // points near the estimate reach into the neighbour; the learned heights fitted to what is seen
  // say which are the box's, and that a turn recognised a quarter off fits worse than the right one.
  const Eigen::Isometry3d cam = oblique();
  const double L = kBoxL, W = kBoxW, H = kBoxH;
  const Eigen::Vector2d c0(0.10, 0.0);
  const cv::Mat1f learned_depth = boxAlone(cam, c0);
  DepthPointParams keep;
  keep.keep_points = true;
  keep.axis = {1, 0};
  const DepthPoint learned = depthPoint(learned_depth, kK, cam, project(cam, {c0.x(), c0.y(), H / 2}), cv::Mat(), 8, keep);
  ASSERT_TRUE(learned.valid);
  ASSERT_EQ(learned.table_heights.size(), learned.table_points.size());
  const cv::Mat1f heights = heightPicture(learned.table_points, learned.table_heights, learned.foot);
  double top = 0;
  cv::minMaxLoc(heights, nullptr, &top);
  EXPECT_NEAR(top, H, 0.004);
  EXPECT_LT((learned.foot - c0).norm(), 0.003) << learned.foot.transpose();
  const Eigen::Vector2d c1(0.14, 0.05);
  const double yaw = 0.5;  // [rad]
  const cv::Mat1f depth = boxBesideNeighbour(cam, c1, yaw);
  const cv::Point2d seed = project(cam, {c1.x(), c1.y(), H / 2});
  {  // Alone, the fit alone puts it within a few millimetres.
    const cv::Mat1f alone = renderSolid(cam, {0.0, -0.1, 0}, {0.3, 0.25, 0.12},
                                        [&](const Eigen::Vector3d& p) { return inBox(p, c1, yaw, L, W, H); });
    const FootprintPlace a = placeByFootprint(heights, alone, kK, cam, c1 + Eigen::Vector2d(0.010, -0.012), yaw, 2);
    ASSERT_TRUE(a.valid);
    EXPECT_LT((a.foot - c1).norm(), 0.003) << a.foot.transpose();
    // A turn recognised a few degrees off is refined on the outline; without the fine search it stays.
    const FootprintPlace off = placeByFootprint(heights, alone, kK, cam, c1, yaw + 2.4 * M_PI / 180, 2);
    ASSERT_TRUE(off.valid);
    EXPECT_TRUE(off.refined);
    EXPECT_LT(std::abs(off.turn_rad - yaw), 0.7 * M_PI / 180) << (off.turn_rad - yaw) * 180 / M_PI;
    FootprintPlaceParams coarse;
    coarse.fine_deg = 0;
    const FootprintPlace kept = placeByFootprint(heights, alone, kK, cam, c1, yaw + 2.4 * M_PI / 180, 2, coarse);
    EXPECT_FALSE(kept.refined);
    EXPECT_DOUBLE_EQ(kept.turn_rad, yaw + 2.4 * M_PI / 180);
    // A turn recognised 40 degrees off, not a quarter turn: the quarter turns do not reach the right
    // one; tried every 10 degrees (the default), it fits clearly better and is taken.
    const double far_off = yaw + 40 * M_PI / 180;
    const FootprintPlaceParams every10;
    ASSERT_DOUBLE_EQ(every10.other_turns_deg, 10.0);
    const FootprintPlace found = placeByFootprint(heights, alone, kK, cam, c1, far_off, 2);
    ASSERT_TRUE(found.valid);
    EXPECT_TRUE(found.turned);
    EXPECT_LT(std::abs(std::remainder(found.turn_rad - yaw, M_PI)), 3 * M_PI / 180) << found.turn_rad - yaw;
    // The same turn when every one of them is fitted at the full resolution, not only the two that
    // fit best on the coarse pictures.
    FootprintPlaceParams every10_full = every10;
    every10_full.coarse_keep = 0;
    const FootprintPlace full = placeByFootprint(heights, alone, kK, cam, c1, far_off, 2, every10_full);
    ASSERT_TRUE(full.valid);
    EXPECT_TRUE(full.turned);
    EXPECT_NEAR(std::remainder(full.turn_rad - found.turn_rad, M_PI), 0.0, 1e-9);
    EXPECT_NEAR((full.foot - found.foot).norm(), 0.0, 1e-9);
    FootprintPlaceParams quarter_turns;
    quarter_turns.other_turns_deg = 90;
    const FootprintPlace quarters = placeByFootprint(heights, alone, kK, cam, c1, far_off, 2, quarter_turns);
    ASSERT_TRUE(quarters.valid);
    EXPECT_GT(std::abs(std::remainder(quarters.turn_rad - yaw, M_PI)), 20 * M_PI / 180) << quarters.turn_rad - yaw;
  }
  DepthPointParams near;
  near.near = c1 + Eigen::Vector2d(0.010, -0.012);  // the foot without depth, a little off
  near.within_m = 1.5 * learned.radius_m + 0.01;
  near.axis = {std::cos(yaw), std::sin(yaw)};
  const DepthPoint all = depthPoint(depth, kK, cam, seed, cv::Mat(), 8, near);
  ASSERT_TRUE(all.valid);
  EXPECT_GT((all.foot - c1).norm(), 0.010) << "the neighbour should pull the foot of all points near the estimate";

  // A quarter turn off: the quarter turn is taken, not the turn 10 degrees beside it that fits a
  // little better where the neighbour hides part of the box.
  const double recognised = yaw + 0.5 * M_PI + 0.03;
  const FootprintPlace placed = placeByFootprint(heights, depth, kK, cam, near.near, recognised, 2);
  ASSERT_TRUE(placed.valid);
  EXPECT_TRUE(placed.turned);
  EXPECT_LT(std::abs(std::remainder(placed.turn_rad - yaw, M_PI)), 3 * M_PI / 180) << placed.turn_rad;
  // Beside the taller neighbour, which hides part of it, the fit is drawn a little off; it only
  // places the region: the foot comes from the points in it.
  EXPECT_LT((placed.foot - c1).norm(), 0.015) << placed.foot.transpose();
  ASSERT_EQ(placed.region.size(), depth.size());
  const DepthPoint own = depthPoint(depth, kK, cam, seed, placed.region, 8, near);
  ASSERT_TRUE(own.valid);
  EXPECT_LT((own.foot - c1).norm(), 0.005) << own.foot.transpose();
  // Near the right turn it is not turned by a quarter (a box alike at half a turn not by half a
  // turn either); beside the neighbour that hides part of it the outline's best turn lies beyond the
  // fine search, and the recognised turn stays.
  const FootprintPlace kept = placeByFootprint(heights, depth, kK, cam, near.near, yaw + 0.02, 2);
  ASSERT_TRUE(kept.valid);
  EXPECT_FALSE(kept.turned);
  EXPECT_LT(std::abs(kept.turn_rad - yaw), 0.03);
  // More bare table around the learned heights changes nothing: the fit weighs the body and a ring
  // of table around it (a border of 25 cells, not a whole coarse cell, each side).
  cv::Mat1f wider;
  cv::copyMakeBorder(heights, wider, 25, 25, 25, 25, cv::BORDER_CONSTANT, cv::Scalar(0));
  const FootprintPlace placed_wider = placeByFootprint(wider, depth, kK, cam, near.near, recognised, 2);
  ASSERT_TRUE(placed_wider.valid);
  EXPECT_EQ(placed_wider.turned, placed.turned);
  EXPECT_NEAR(std::remainder(placed_wider.turn_rad - placed.turn_rad, 2 * M_PI), 0.0, 0.2 * M_PI / 180);
  EXPECT_LT((placed_wider.foot - placed.foot).norm(), 0.0005);
  EXPECT_NEAR(placed_wider.cost, placed.cost, 0.01 * placed.cost);
  EXPECT_EQ(cv::countNonZero(placed_wider.region != placed.region), 0);
  // Nothing learned: nothing placed; bad parameters throw.
  EXPECT_FALSE(placeByFootprint(cv::Mat1f(), depth, kK, cam, near.near, yaw, 2).valid);
  FootprintPlaceParams bad;
  bad.step_deg = 0;
  EXPECT_THROW(placeByFootprint(heights, depth, kK, cam, near.near, yaw, 2, bad), Error);
  FootprintPlaceParams no_turns;
  no_turns.other_turns_deg = 0;
  EXPECT_THROW(placeByFootprint(heights, depth, kK, cam, near.near, yaw, 2, no_turns), Error);
  FootprintPlaceParams no_coarse;
  no_coarse.coarse_factor = 0;
  EXPECT_THROW(placeByFootprint(heights, depth, kK, cam, near.near, yaw, 2, no_coarse), Error);
  // The node checks its parameters with the same validate before any frame.
  EXPECT_NO_THROW(validate(FootprintPlaceParams()));
  EXPECT_THROW(validate(no_turns), Error);
  EXPECT_THROW(validate(no_coarse), Error);
  FootprintPlaceParams keep_none;
  keep_none.coarse_keep = -1;
  EXPECT_THROW(validate(keep_none), Error);
  keep_none.coarse_keep = 0;
  EXPECT_NO_THROW(validate(keep_none));
  EXPECT_THROW(fitFootprint(heights, cv::Mat1f(10, 10, 0.f), {0.0}, 0.003), Error);
}

TEST(DepthPose, LearnedWithDepthThenFoundBesideATallerNeighbourTurnedAQuarterOff) {
  // What the recogniser's edge does with depth: a flat box learned alone (learnFootprint), then
  // found with a taller box touching its long side and recognised a quarter turn off (depthPose): the
  // foot and the turn come right; without the learned heights the neighbour pulls the foot off.
  const Eigen::Isometry3d cam = oblique();
  const double H = kBoxH;
  const Eigen::Vector2d c0(0.10, 0.0);
  const cv::Mat1f learned_depth = boxAlone(cam, c0);
  const LearnedFootprint learned = learnFootprint(learned_depth, kK, cam, project(cam, {c0.x(), c0.y(), H / 2}), 0.0, 2);
  ASSERT_TRUE(learned.valid);
  EXPECT_LT((learned.foot - c0).norm(), 0.003) << learned.foot.transpose();
  EXPECT_NEAR(learned.top_m, H, 0.004);
  EXPECT_LT(std::abs(std::remainder(learned.axis_offset_rad, M_PI)), 2 * M_PI / 180) << "its long axis along x";
  ASSERT_FALSE(learned.heights.empty());
  ASSERT_FALSE(learned.picture.empty());
  // Without a yaw for the learned view: the reach only, no pictures.
  const LearnedFootprint no_yaw = learnFootprint(learned_depth, kK, cam, project(cam, {c0.x(), c0.y(), H / 2}), NAN, 2);
  EXPECT_TRUE(no_yaw.valid);
  EXPECT_TRUE(no_yaw.heights.empty());

  const Eigen::Vector2d c1(0.14, 0.05);
  const double yaw = 0.5;  // [rad]
  const cv::Mat1f depth = boxBesideNeighbour(cam, c1, yaw);
  const cv::Point2d seed = project(cam, {c1.x(), c1.y(), H / 2});
  const Eigen::Vector2d near = c1 + Eigen::Vector2d(0.010, -0.012);
  const double within = 1.5 * learned.radius_m + 0.01;
  const double recognised = yaw + 0.5 * M_PI + 0.03;  // a quarter turn off
  const DepthPose dp = depthPose(depth, kK, cam, seed, near, within, recognised, 2, &learned);
  ASSERT_TRUE(dp.valid);
  EXPECT_LT((dp.foot - c1).norm(), 0.005) << dp.foot.transpose();
  EXPECT_TRUE(dp.turn_from_depth);
  EXPECT_LT(std::abs(std::remainder(dp.yaw_rad - yaw, M_PI)), 3 * M_PI / 180) << dp.yaw_rad;
  DepthPoseOptions extent;
  extent.fit_heights = false;
  const DepthPose all = depthPose(depth, kK, cam, seed, near, within, yaw, 2, &learned, extent);
  ASSERT_TRUE(all.valid);
  EXPECT_GT((all.foot - c1).norm(), 0.010) << "the neighbour should pull the foot of all points near the estimate";
  // Nothing learned: the points near the estimate, the recognised turn kept.
  const DepthPose blind = depthPose(depth, kK, cam, seed, near, within, recognised, 2, nullptr);
  ASSERT_TRUE(blind.valid);
  EXPECT_FALSE(blind.turn_from_depth);
  EXPECT_DOUBLE_EQ(blind.yaw_rad, recognised);
  // No object in the depth image there.
  const cv::Mat1f empty(depth.size(), 0.0f);
  EXPECT_FALSE(depthPose(empty, kK, cam, seed, near, within, yaw, 2, &learned).valid);
}

namespace {
// The middle of the object's pixels in a depth image of it on the table (those nearer than the
// table by more than 5 mm), and the table point of that pixel's ray.
cv::Point2d objectMiddle(const cv::Mat1f& depth, const Eigen::Isometry3d& cam) {
  const Eigen::Vector3d o = cam.translation();
  double su = 0, sv = 0;
  int n = 0;
  for (int v = 0; v < depth.rows; ++v)
    for (int u = 0; u < depth.cols; ++u) {
      const Eigen::Vector3d d = rayDirection(cam, u, v);
      if (!(d.z() < 0) || !(depth(v, u) > 0)) continue;
      if (-o.z() / d.z() - depth(v, u) > 0.005) su += u, sv += v, ++n;
    }
  return n ? cv::Point2d(su / n, sv / n) : cv::Point2d(NAN, NAN);
}
Eigen::Vector2d tablePointOf(const Eigen::Isometry3d& cam, cv::Point2d px) {
  const Eigen::Vector3d d = cam.linear() * Eigen::Vector3d((px.x - kK(0, 2)) / kK(0, 0), (px.y - kK(1, 2)) / kK(1, 1), 1);
  return (cam.translation() - (cam.translation().z() / d.z()) * d).head<2>();
}
}  // namespace

TEST(FootFromSilhouette, ATallBoxFartherFromTheCameraIsPutAtItsFootWithoutDepth) {
  // A tall narrow box learned with depth near the view's middle, then seen (camera image only) 25 cm
  // farther from below the camera, where it leans more: its picture's middle, put back through the
  // learned solid's silhouette, gives its foot; the ray at the height learned for the middle does not.
  const Eigen::Isometry3d cam = oblique();
  auto tall = [&](const Eigen::Vector2d& c) {
    return renderSolid(cam, {c.x() - 0.03, c.y() - 0.03, 0}, {c.x() + 0.03, c.y() + 0.03, 0.22},
                       [&](const Eigen::Vector3d& p) { return inBox(p, c, 0.0, 0.04, 0.04, 0.20); });
  };
  const Eigen::Vector2d c0(0.10, 0.0), c1(0.32, 0.12);
  const cv::Mat1f d0 = tall(c0), d1 = tall(c1);
  const cv::Point2d m0 = objectMiddle(d0, cam), m1 = objectMiddle(d1, cam);
  ASSERT_TRUE(std::isfinite(m0.x) && std::isfinite(m1.x));
  const LearnedFootprint lf = learnFootprint(d0, kK, cam, m0, 0.0, 4, true);
  ASSERT_TRUE(lf.valid);
  ASSERT_FALSE(lf.solid.empty());
  EXPECT_LT(lf.middle_offset.norm(), 0.004) << lf.middle_offset.transpose();
  const Eigen::Vector2d foot = footFromSilhouette(lf, kK, cam, tablePointOf(cam, m1), 0.0);
  ASSERT_TRUE(foot.allFinite());
  EXPECT_LT((foot - c1).norm(), 0.004) << foot.transpose();
  // Begun elsewhere (the last frame's foot, a few centimetres off), the same foot.
  const Eigen::Vector2d from_elsewhere =
      footFromSilhouette(lf, kK, cam, tablePointOf(cam, m1), 0.0, Eigen::Vector2d(c1 + Eigen::Vector2d(0.03, -0.02)));
  EXPECT_LT((from_elsewhere - foot).norm(), 0.001) << from_elsewhere.transpose();
  // The ray of the middle at the height at which the learned middle's ray passed over the foot.
  const TableView view = TableView::make(kK, cam, {1, 0});
  const auto at0 = view.toView(m0), at1 = view.toView(m1);
  ASSERT_TRUE(at0 && at1);
  const Eigen::Vector2d by_height = view.footAt(*at1, view.heightOver(*at0, lf.foot));
  EXPECT_GT((by_height - c1).norm(), 0.008) << by_height.transpose();
  // Learned in the table view instead (the middle of the silhouette on the table).
  EXPECT_TRUE(silhouetteMiddle(lf.solid, lf.metres_per_cell, c1, 0.0, kK, cam, false).allFinite());
  // Nothing learned, a turn or a point that is not a number: nothing.
  EXPECT_FALSE(footFromSilhouette(LearnedFootprint(), kK, cam, tablePointOf(cam, m1), 0.0).allFinite());
  EXPECT_FALSE(footFromSilhouette(lf, kK, cam, tablePointOf(cam, m1), NAN).allFinite());
  EXPECT_FALSE(footFromSilhouette(lf, kK, cam, Eigen::Vector2d(NAN, 0), 0.0).allFinite());
  EXPECT_FALSE(silhouetteMiddle(cv::Mat1f(), 0.003, c1, 0.0, kK, cam, true).allFinite());
}

// The flat box learned alone (learnedBoxAlone), then seen at c1 turned by yaw.
class DepthPoseOfTheLearnedBox : public ::testing::Test {
protected:
  void SetUp() override { ASSERT_TRUE(learned.valid); }
  const Eigen::Isometry3d cam = oblique();
  const double H = kBoxH;
  const LearnedFootprint learned = learnedBoxAlone(cam);
  const Eigen::Vector2d c1{0.14, 0.05};
  const double yaw = 0.5;  // [rad]
};

TEST_F(DepthPoseOfTheLearnedBox, AnEstimateOnTheBareTableBesideTheObjectFindsItByItsLearnedHeights) {
  // The estimate's pixel sees the table 30 mm beside the box's long side (the side the camera sees),
  // its foot without depth 30 mm off the box's: no object pixel near its pixel. The learned heights
  // fitted near that foot place the box, and its pixels are sought from there; without them there is
  // no depth pose.
  const cv::Mat1f depth = renderSolid(cam, {0.0, -0.1, 0}, {0.3, 0.25, 0.12},
                                      [&](const Eigen::Vector3d& p) { return inBox(p, c1, yaw, kBoxL, kBoxW, H); });
  const Eigen::Vector2d side(-std::sin(yaw), std::cos(yaw));  // the long side's normal, towards the camera
  const Eigen::Vector2d beside = c1 + (0.5 * kBoxW + 0.030) * side;
  const cv::Point2d on_table = project(cam, {beside.x(), beside.y(), 0.0});
  const Eigen::Vector2d off = c1 + 0.030 * side;
  const double within = 1.5 * learned.radius_m + 0.01;
  DepthPointParams nothing_there;
  EXPECT_FALSE(depthPoint(depth, kK, cam, on_table, cv::Mat(), 8, nothing_there).valid)
      << "the test's premise: no object pixel within 8 px of the estimate";
  const DepthPose found = depthPose(depth, kK, cam, on_table, off, within, yaw, 2, &learned);
  ASSERT_TRUE(found.valid);
  EXPECT_FALSE(found.moved_far);
  EXPECT_LT((found.foot - c1).norm(), 0.005) << found.foot.transpose();
  EXPECT_EQ(found.camera_px, on_table) << "near the estimate, the estimate's pixel is kept";
  EXPECT_FALSE(depthPose(depth, kK, cam, on_table, off, within, yaw, 2, nullptr).valid);
}

TEST_F(DepthPoseOfTheLearnedBox, NamedButPutOnTheTouchingNeighbourItIsFoundBesideIt) {
  // Of two touching objects one is named and the other's place taken (the estimate 90 mm off, on the
  // taller neighbour's middle): nothing there fits the learned heights, the wider search finds the
  // object beside it. Without that search the foot stays on the neighbour.
  const cv::Mat1f depth = boxBesideNeighbour(cam, c1, yaw);
  const Eigen::Vector2d n1 = c1 + 0.5 * (kBoxW + 0.10) * Eigen::Vector2d(-std::sin(yaw), std::cos(yaw));
  const cv::Point2d on_neighbour = project(cam, {n1.x(), n1.y(), 0.06});
  const double within = 1.5 * learned.radius_m + 0.01;
  const DepthPose found = depthPose(depth, kK, cam, on_neighbour, n1, within, yaw, 2, &learned);
  ASSERT_TRUE(found.valid);
  EXPECT_TRUE(found.moved_far);
  EXPECT_LT((found.foot - c1).norm(), 0.005) << found.foot.transpose();
  EXPECT_LT(std::abs(std::remainder(found.yaw_rad - yaw, M_PI)), 3 * M_PI / 180) << found.yaw_rad;
  // Its pixel is the box's own middle, not the neighbour's where it was named.
  const cv::Point2d box_middle = project(cam, {c1.x(), c1.y(), H / 2});
  EXPECT_LT(cv::norm(found.camera_px - box_middle), 3.0) << found.camera_px << " vs " << box_middle;
  EXPECT_GT(cv::norm(on_neighbour - box_middle), 20.0) << "the test's premise: the neighbour's pixel lies off the box";
  DepthPoseOptions near_only;
  near_only.footprint.far_reach_m = 0;
  const DepthPose stayed = depthPose(depth, kK, cam, on_neighbour, n1, within, yaw, 2, &learned, near_only);
  EXPECT_FALSE(stayed.moved_far);
  EXPECT_GT(stayed.fit_cost, 0.05) << "the neighbour should not fit the box's heights";
  EXPECT_LT(found.fit_cost, 0.7 * stayed.fit_cost);
  EXPECT_FALSE(stayed.valid && (stayed.foot - c1).norm() < 0.03) << stayed.foot.transpose();
  // Where the object is, the wider search is not made.
  const cv::Point2d on_box = project(cam, {c1.x(), c1.y(), H / 2});
  const DepthPose there = depthPose(depth, kK, cam, on_box, c1, within, yaw, 2, &learned);
  ASSERT_TRUE(there.valid);
  EXPECT_FALSE(there.moved_far);
  EXPECT_EQ(there.camera_px, on_box);
  EXPECT_LT((there.foot - c1).norm(), 0.005) << there.foot.transpose();
  FootprintPlaceParams bad;
  bad.far_reach_m = -0.1;
  EXPECT_THROW(validate(bad), Error);
  bad = FootprintPlaceParams();
  bad.far_cost = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(validate(bad), Error);
}

TEST(TableWarper, AgreesWithWarpPerspectiveAndKeepsItsMapsWhileTheViewStays) {
  const TableView a = TableView::make(kK, oblique(), {1, 0});
  const TableView b = TableView::make(kK, lookAt({-0.45, 0.05, 0.9}, {0.12, 0.06, 0.0}), {1, 0});
  cv::Mat3b frame(480, 640);
  cv::randu(frame, cv::Scalar::all(0), cv::Scalar::all(255));
  cv::GaussianBlur(frame, frame, {7, 7}, 2.0);
  TableWarper w;
  cv::Mat out, diff;
  for (const TableView* v : {&a, &a, &b, &b, &a}) {
    w.warp(*v, frame, out);
    const cv::Mat ref = v->warp(frame);
    ASSERT_EQ(out.size(), ref.size());
    ASSERT_EQ(out.type(), ref.type());
    cv::absdiff(out, ref, diff);
    double worst = 0;
    cv::minMaxLoc(diff.reshape(1), nullptr, &worst);
    // Both sample at 1/32 px; they may round a sample's place differently by one step.
    EXPECT_LE(worst, 3.0);
    EXPECT_LT(cv::mean(diff.reshape(1))[0], 0.3);
  }
  EXPECT_EQ(w.mapsMade(), 3);  // a, b, a again
  // Outside the camera's picture: black, as warpPerspective.
  const TableView wide = TableView::make(kK, oblique(), {1, 0}, TableViewParams{0.004, 3.0, 2.0});
  w.warp(wide, frame, out);
  EXPECT_EQ(out.at<cv::Vec3b>(0, 0), cv::Vec3b(0, 0, 0));
  // What the camera saw, made with the maps: coverage's footprint, but for its border's pixels.
  const cv::Mat1b& seen = w.seen();
  ASSERT_EQ(seen.size(), wide.size());
  EXPECT_EQ(seen(0, 0), 0);
  EXPECT_EQ(seen(wide.size().height / 2, wide.size().width / 2), 255);
  const cv::Mat1b cover = wide.coverage(frame.size());
  EXPECT_GT(cv::countNonZero(cover == 0), wide.size().area() / 10);  // the wide view reaches beyond the picture
  EXPECT_LT(cv::countNonZero(seen != cover), wide.size().width + wide.size().height);
  // and where it says seen, the view holds the picture (the frame has no black pixel).
  cv::Mat1b black;
  cv::inRange(out, cv::Scalar::all(0), cv::Scalar::all(0), black);
  EXPECT_EQ(cv::countNonZero(black & seen), 0);
  EXPECT_THROW(w.warp(a, cv::Mat(), out), Error);
}
