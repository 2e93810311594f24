#include "neurodyn/servo/grasp_law.h"

#include <cmath>

#include <visp3/core/vpVelocityTwistMatrix.h>
#include <visp3/visual_features/vpFeatureThetaU.h>
#include <visp3/visual_features/vpFeatureTranslation.h>
#include <visp3/vs/vpAdaptiveGain.h>
#include <visp3/vs/vpServo.h>

#include "neurodyn/core/error.h"
#include "neurodyn/servo/visp_conversions.h"

namespace neurodyn::servo {

double yawOf(const Eigen::Matrix3d& R) { return std::atan2(R(1, 0), R(0, 0)); }

Eigen::Isometry3d preGraspPose(const Eigen::Isometry3d& workspace_T_object, const PreGraspParams& p,
                               double gripper_yaw) {
  double yaw = yawOf(workspace_T_object.linear()) + p.yaw_offset_rad;
  if (p.symmetric_gripper) {
    // of yaw and yaw + pi, the one nearer the gripper's present yaw
    const double d = std::remainder(yaw - gripper_yaw, 2 * M_PI);
    if (std::abs(d) > M_PI / 2) yaw += M_PI;
  }
  yaw = std::remainder(yaw, 2 * M_PI);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = workspace_T_object.translation() + Eigen::Vector3d::UnitZ() * p.offset_m;
  t.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX())).toRotationMatrix();
  return t;
}

PoseError poseError(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  PoseError e;
  e.translation_m = (a.translation() - b.translation()).norm();
  e.rotation_rad = Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
  return e;
}

struct GraspLaw::Impl {
  vpServo task;
  vpFeatureTranslation t{vpFeatureTranslation::cdMc};
  vpFeatureThetaU tu{vpFeatureThetaU::cdRc};
};

GraspLaw::GraspLaw(const AdaptiveGainParams& gain) : impl_(std::make_unique<Impl>()) {
  impl_->task.setServo(vpServo::EYEINHAND_L_cVe_eJe);
  impl_->task.setInteractionMatrixType(vpServo::CURRENT, vpServo::PSEUDO_INVERSE);
  vpHomogeneousMatrix I;
  impl_->t.buildFrom(I);
  impl_->tu.buildFrom(I);
  impl_->task.addFeature(impl_->t);
  impl_->task.addFeature(impl_->tu);
  impl_->task.set_cVe(vpVelocityTwistMatrix());  // the controlled frame is the gripper itself
  setGain(gain);
}
GraspLaw::~GraspLaw() { impl_->task.kill(); }

void GraspLaw::setGain(const AdaptiveGainParams& g) {
  impl_->task.setLambda(vpAdaptiveGain(g.gain_at_zero, g.gain_at_infinity, g.slope_at_zero));
}

std::vector<double> GraspLaw::compute(const Eigen::Isometry3d& w_M_g, const Eigen::Isometry3d& w_M_gd,
                                      const Eigen::MatrixXd& eJe) {
  if (eJe.rows() != 6 || eJe.cols() < 1) throw Error("GraspLaw: eJe must be 6 x n");
  const vpHomogeneousMatrix cdMc = toVisp(Eigen::Isometry3d(w_M_gd.inverse() * w_M_g));
  impl_->t.buildFrom(cdMc);
  impl_->tu.buildFrom(cdMc);
  impl_->task.set_eJe(toVisp(eJe));
  const vpColVector qdot = impl_->task.computeControlLaw();
  std::vector<double> out(qdot.size());
  for (unsigned i = 0; i < qdot.size(); ++i) out[i] = qdot[i];
  return out;
}

}  // namespace neurodyn::servo
