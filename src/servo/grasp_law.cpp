#include "neurodyn/servo/grasp_law.h"

#include <algorithm>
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

GraspLaw::GraspLaw(const AdaptiveGainParams& gain, const JointLimitAvoidanceParams& jl)
    : impl_(std::make_unique<Impl>()), jl_(jl) {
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

double limitScale(const std::vector<double>& q, const std::vector<double>& v, const std::vector<double>& lower,
                  const std::vector<double>& upper, double horizon_s) {
  if (q.size() != v.size() || lower.size() != q.size() || upper.size() != q.size())
    throw Error("limitScale: vectors of different lengths");
  double s = 1.0;
  for (std::size_t i = 0; i < q.size(); ++i) {
    const double step = v[i] * horizon_s;
    if (step > 0) {
      const double room = upper[i] - q[i];
      s = std::min(s, room <= 0 ? 0.0 : room / step);
    } else if (step < 0) {
      const double room = q[i] - lower[i];
      s = std::min(s, room <= 0 ? 0.0 : room / -step);
    }
  }
  return std::clamp(s, 0.0, 1.0);
}

std::vector<double> GraspLaw::compute(const Eigen::Isometry3d& w_M_g, const Eigen::Isometry3d& w_M_gd,
                                      const Eigen::MatrixXd& eJe, const std::vector<double>& q,
                                      const std::vector<double>& lower, const std::vector<double>& upper,
                                      const std::vector<double>& q_goal, double horizon_s) {
  const std::size_t n = std::size_t(eJe.cols());
  if (q.size() != n || lower.size() != n || upper.size() != n || (!q_goal.empty() && q_goal.size() != n))
    throw Error("GraspLaw: joints, limits and goal need " + std::to_string(n) + " values each");
  std::vector<double> out = compute(w_M_g, w_M_gd, eJe);  // the pose task; sets the projection operators
  const unsigned nu = unsigned(n);
  vpColVector v(nu), qv(nu), qmin(nu), qmax(nu);
  for (unsigned i = 0; i < n; ++i) v[i] = out[i], qv[i] = q[i], qmin[i] = lower[i], qmax[i] = upper[i];
  if (n > 6) {  // a redundant arm: the secondary tasks act in the pose task's null space
    try {
      vpColVector sec(nu, 0.0);
      if (jl_.enabled)
        sec += impl_->task.secondaryTaskJointLimitAvoidance(qv, v, qmin, qmax, jl_.rho, jl_.rho1, jl_.lambda_tune);
      if (!q_goal.empty() && jl_.goal_gain > 0) {
        vpColVector de2dt(nu);
        for (unsigned i = 0; i < n; ++i) de2dt[i] = -jl_.goal_gain * (q[i] - q_goal[i]);
        sec += impl_->task.secondaryTask(de2dt);
      }
      for (unsigned i = 0; i < n; ++i)
        if (std::isfinite(sec[i])) v[i] += sec[i];
    } catch (const vpException&) {
      // no free degree of freedom at this configuration (a singularity): the pose task alone
    }
  }
  for (unsigned i = 0; i < n; ++i) out[i] = v[i];
  last_scale_ = limitScale(q, out, lower, upper, horizon_s);
  for (double& x : out) x *= last_scale_;
  return out;
}

}  // namespace neurodyn::servo
