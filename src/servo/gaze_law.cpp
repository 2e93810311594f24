#include "neurodyn/servo/gaze_law.h"

#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpVelocityTwistMatrix.h>
#include <visp3/visual_features/vpFeaturePoint.h>
#include <visp3/vs/vpAdaptiveGain.h>
#include <visp3/vs/vpServo.h>

#include "neurodyn/core/error.h"
#include "neurodyn/servo/visp_conversions.h"

namespace neurodyn::servo {

struct GazeLaw::Impl {
  vpServo task;
  vpFeaturePoint s, sd;  // vpServo keeps pointers to these: they live as long as the task
};

GazeLaw::GazeLaw(const AdaptiveGainParams& gain) : impl_(std::make_unique<Impl>()) {
  impl_->task.setServo(vpServo::EYEINHAND_L_cVe_eJe);
  impl_->task.setInteractionMatrixType(vpServo::CURRENT, vpServo::PSEUDO_INVERSE);
  impl_->s.buildFrom(0, 0, 1);
  impl_->sd.buildFrom(0, 0, 1);
  impl_->task.addFeature(impl_->s, impl_->sd);
  setGain(gain);
}
GazeLaw::~GazeLaw() { impl_->task.kill(); }

void GazeLaw::setGain(const AdaptiveGainParams& g) {
  impl_->task.setLambda(vpAdaptiveGain(g.gain_at_zero, g.gain_at_infinity, g.slope_at_zero));
}

std::vector<double> GazeLaw::compute(double x, double y, double Z, double xd, double yd,
                                     const Eigen::Isometry3d& c_M_e, const Eigen::MatrixXd& eJe,
                                     const Eigen::Vector2d& sdot) {
  if (!(Z > 0)) throw Error("GazeLaw: depth Z must be positive");
  if (eJe.rows() != 6 || eJe.cols() < 1) throw Error("GazeLaw: eJe must be 6 x n");
  impl_->s.buildFrom(x, y, Z);
  impl_->sd.buildFrom(xd, yd, Z);
  impl_->task.set_cVe(vpVelocityTwistMatrix(toVisp(c_M_e)));
  impl_->task.set_eJe(toVisp(eJe));
  vpColVector qdot = impl_->task.computeControlLaw();
  if (sdot.squaredNorm() > 0) {
    vpColVector ff(2);
    ff[0] = sdot.x(), ff[1] = sdot.y();
    qdot -= impl_->task.getTaskJacobianPseudoInverse() * ff;
  }
  error_ = Eigen::Vector2d(x - xd, y - yd);
  std::vector<double> out(qdot.size());
  for (unsigned i = 0; i < qdot.size(); ++i) out[i] = qdot[i];
  return out;
}

Eigen::Vector2d GazeLaw::pointMotion(const Eigen::Vector3d& p, const Eigen::Vector3d& v) {
  if (!(p.z() > 0)) return Eigen::Vector2d::Zero();
  return Eigen::Vector2d((v.x() - p.x() / p.z() * v.z()) / p.z(), (v.y() - p.y() / p.z() * v.z()) / p.z());
}

}  // namespace neurodyn::servo
