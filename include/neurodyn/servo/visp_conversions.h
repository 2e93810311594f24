// neurodyn servo: Eigen <-> ViSP, the only place the two meet (visp_bridge-like free functions).
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpMatrix.h>

namespace neurodyn::servo {

inline vpHomogeneousMatrix toVisp(const Eigen::Isometry3d& t) {
  vpHomogeneousMatrix m;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) m[r][c] = t.linear()(r, c);
    m[r][3] = t.translation()(r);
  }
  return m;
}

inline vpMatrix toVisp(const Eigen::MatrixXd& a) {
  vpMatrix m(unsigned(a.rows()), unsigned(a.cols()));
  for (int r = 0; r < a.rows(); ++r)
    for (int c = 0; c < a.cols(); ++c) m[r][c] = a(r, c);
  return m;
}

}  // namespace neurodyn::servo
