#include "neurodyn/servo/kinematics.h"

#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/tree.hpp>
#include <kdl_parser/kdl_parser.hpp>

#include "neurodyn/core/error.h"

namespace neurodyn::servo {

struct ChainKinematics::Impl {
  KDL::Chain chain;
};

ChainKinematics::ChainKinematics(const std::string& urdf_xml, const std::string& base, const std::string& tip)
    : impl_(std::make_unique<Impl>()) {
  KDL::Tree tree;
  if (!kdl_parser::treeFromString(urdf_xml, tree)) throw Error("ChainKinematics: the URDF does not parse");
  if (!tree.getChain(base, tip, impl_->chain))
    throw Error("ChainKinematics: no chain from " + base + " to " + tip + " in the URDF");
  for (const auto& seg : impl_->chain.segments)
    if (seg.getJoint().getType() != KDL::Joint::None) joints_.push_back(seg.getJoint().getName());
}
ChainKinematics::~ChainKinematics() = default;
ChainKinematics::ChainKinematics(ChainKinematics&&) noexcept = default;
ChainKinematics& ChainKinematics::operator=(ChainKinematics&&) noexcept = default;

namespace {
KDL::JntArray toKdl(const std::vector<double>& q, std::size_t n) {
  if (q.size() != n) throw Error("ChainKinematics: " + std::to_string(q.size()) + " joint values for " +
                                 std::to_string(n) + " joints");
  KDL::JntArray a(n);
  for (std::size_t i = 0; i < n; ++i) a(i) = q[i];
  return a;
}
Eigen::Isometry3d toEigen(const KDL::Frame& f) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    t.translation()(r) = f.p(r);
    for (int c = 0; c < 3; ++c) t.linear()(r, c) = f.M(r, c);
  }
  return t;
}
}  // namespace

Eigen::Isometry3d ChainKinematics::pose(const std::vector<double>& q) const {
  KDL::ChainFkSolverPos_recursive fk(impl_->chain);
  KDL::Frame f;
  fk.JntToCart(toKdl(q, joints_.size()), f);
  return toEigen(f);
}

Eigen::MatrixXd ChainKinematics::jacobianInTip(const std::vector<double>& q) const {
  const KDL::JntArray a = toKdl(q, joints_.size());
  KDL::ChainJntToJacSolver solver(impl_->chain);
  KDL::Jacobian j(joints_.size());
  solver.JntToJac(a, j);  // base frame, reference point at the tip
  const Eigen::Matrix3d Rt = pose(q).linear().transpose();
  Eigen::MatrixXd out(6, joints_.size());
  out.topRows(3) = Rt * j.data.topRows(3);
  out.bottomRows(3) = Rt * j.data.bottomRows(3);
  return out;
}

}  // namespace neurodyn::servo
