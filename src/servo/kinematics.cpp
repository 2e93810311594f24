#include "neurodyn/servo/kinematics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_nr_jl.hpp>
#include <kdl/chainiksolvervel_pinv.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/tree.hpp>
#include <kdl_parser/kdl_parser.hpp>
#include <urdf/model.h>

#include "neurodyn/core/error.h"

namespace neurodyn::servo {

struct ChainKinematics::Impl {
  KDL::Chain chain;
  std::vector<std::vector<Eigen::Vector3d>> points;  // per segment, in its link frame
};

namespace {
// The corners of a URDF geometry's bounding box, in its link's frame.
void addCorners(const urdf::Geometry& g, const urdf::Pose& o, std::vector<Eigen::Vector3d>& out) {
  Eigen::Vector3d h;
  if (g.type == urdf::Geometry::BOX) {
    const auto& b = static_cast<const urdf::Box&>(g);
    h = Eigen::Vector3d(b.dim.x, b.dim.y, b.dim.z) / 2;
  } else if (g.type == urdf::Geometry::CYLINDER) {
    const auto& c = static_cast<const urdf::Cylinder&>(g);
    h = Eigen::Vector3d(c.radius, c.radius, c.length / 2);
  } else if (g.type == urdf::Geometry::SPHERE) {
    h = Eigen::Vector3d::Constant(static_cast<const urdf::Sphere&>(g).radius);
  } else {
    return;  // meshes: the link's origin stands for them
  }
  const Eigen::Quaterniond r(o.rotation.w, o.rotation.x, o.rotation.y, o.rotation.z);
  const Eigen::Vector3d c(o.position.x, o.position.y, o.position.z);
  for (int k = 0; k < 8; ++k)
    out.push_back(c + r * Eigen::Vector3d(k & 1 ? h.x() : -h.x(), k & 2 ? h.y() : -h.y(), k & 4 ? h.z() : -h.z()));
}
}  // namespace

ChainKinematics::ChainKinematics(const std::string& urdf_xml, const std::string& base, const std::string& tip)
    : impl_(std::make_unique<Impl>()) {
  urdf::Model model;
  if (!model.initString(urdf_xml)) throw Error("ChainKinematics: the URDF does not parse");
  KDL::Tree tree;
  if (!kdl_parser::treeFromUrdfModel(model, tree)) throw Error("ChainKinematics: the URDF does not parse");
  if (!tree.getChain(base, tip, impl_->chain))
    throw Error("ChainKinematics: no chain from " + base + " to " + tip + " in the URDF");
  // The shoulder: the origin of the last movable joint in chain order that no earlier joint moves (it
  // lies on every earlier joint's axis); reach_: what the segments after it can add up to.
  KDL::Frame f = KDL::Frame::Identity();  // the segment's parent frame at q = 0
  std::vector<std::pair<KDL::Vector, KDL::Vector>> axes;  // earlier joints' (point, direction), base frame
  std::vector<double> spans;
  int shoulder_seg = -1;
  for (std::size_t si = 0; si < impl_->chain.segments.size(); ++si) {
    const auto& seg = impl_->chain.segments[si];
    std::vector<Eigen::Vector3d> pts;
    if (const auto link = model.getLink(seg.getName())) {
      if (!link->collision_array.empty()) {
        for (const auto& c : link->collision_array)
          if (c && c->geometry) addCorners(*c->geometry, c->origin, pts);
      } else {
        for (const auto& v : link->visual_array)
          if (v && v->geometry) addCorners(*v->geometry, v->origin, pts);
      }
    }
    if (pts.empty()) pts.push_back(Eigen::Vector3d::Zero());
    impl_->points.push_back(pts);
    const KDL::Joint& j = seg.getJoint();
    // How far this segment can carry its tip from its parent's frame, whatever the joint's value.
    const KDL::Vector o = j.JointOrigin();
    spans.push_back(o.Norm() + (seg.getFrameToTip().p - o).Norm());
    if (j.getType() != KDL::Joint::None) {
      const KDL::Vector w_o = f * o, w_axis = f.M * j.JointAxis();
      bool fixed = true;
      for (const auto& [pt, dir] : axes) fixed = fixed && ((w_o - pt) * dir).Norm() < 1e-9 * std::max(1.0, dir.Norm());
      if (fixed) {
        shoulder_seg = int(si);
        shoulder_ = Eigen::Vector3d(w_o.x(), w_o.y(), w_o.z());
        reach_ = (seg.getFrameToTip().p - o).Norm();  // from the joint's origin to its own tip
      }
      axes.emplace_back(w_o, w_axis);
      joints_.push_back(j.getName());
      const auto uj = model.getJoint(j.getName());
      const bool limited = uj && uj->limits && uj->type != urdf::Joint::CONTINUOUS;
      lower_.push_back(limited ? uj->limits->lower : -1e9);
      upper_.push_back(limited ? uj->limits->upper : 1e9);
      velocity_.push_back(uj && uj->limits ? uj->limits->velocity : 0.0);
      if (first_moving_ < 0) first_moving_ = int(si);
    }
    f = f * seg.pose(0.0);
  }
  for (std::size_t si = std::size_t(std::max(shoulder_seg, 0)) + 1; si < spans.size(); ++si) reach_ += spans[si];
  if (shoulder_seg < 0) reach_ = std::numeric_limits<double>::infinity();  // no movable joint
}
ChainKinematics::~ChainKinematics() = default;
ChainKinematics::ChainKinematics(ChainKinematics&&) noexcept = default;
ChainKinematics& ChainKinematics::operator=(ChainKinematics&&) noexcept = default;

void ChainKinematics::setLimits(const std::vector<double>& lower, const std::vector<double>& upper) {
  if (lower.size() != joints_.size() || upper.size() != joints_.size())
    throw Error("ChainKinematics: limits need " + std::to_string(joints_.size()) + " values each");
  for (std::size_t i = 0; i < lower.size(); ++i)
    if (!(lower[i] <= upper[i])) throw Error("ChainKinematics: lower limit above upper for " + joints_[i]);
  lower_ = lower;
  upper_ = upper;
}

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
KDL::Frame toKdl(const Eigen::Isometry3d& t) {
  KDL::Frame f;
  for (int r = 0; r < 3; ++r) {
    f.p(r) = t.translation()(r);
    for (int c = 0; c < 3; ++c) f.M(r, c) = t.linear()(r, c);
  }
  return f;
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

std::optional<std::vector<double>> ChainKinematics::inverse(const Eigen::Isometry3d& base_M_tip,
                                                            const std::vector<double>& seed) const {
  const std::size_t n = joints_.size();
  KDL::JntArray qmin(n), qmax(n), init = toKdl(seed, n), out(n);
  for (std::size_t i = 0; i < n; ++i) {
    qmin(i) = lower_[i], qmax(i) = upper_[i];
    init(i) = std::clamp(init(i), lower_[i], upper_[i]);
  }
  KDL::ChainFkSolverPos_recursive fk(impl_->chain);
  KDL::ChainIkSolverVel_pinv vel(impl_->chain);
  KDL::ChainIkSolverPos_NR_JL ik(impl_->chain, qmin, qmax, fk, vel, 150, 1e-6);
  const KDL::Frame goal = toKdl(base_M_tip);
  if (ik.CartToJnt(init, goal, out) < 0) return std::nullopt;
  std::vector<double> q(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(out(i)) || out(i) < lower_[i] - 1e-9 || out(i) > upper_[i] + 1e-9) return std::nullopt;
    q[i] = out(i);
  }
  const Eigen::Isometry3d got = pose(q);
  if ((got.translation() - base_M_tip.translation()).norm() > 1e-4 ||
      Eigen::AngleAxisd(got.linear().transpose() * base_M_tip.linear()).angle() > 1e-2 * M_PI / 180)
    return std::nullopt;
  return q;
}

std::vector<Eigen::Vector3d> ChainKinematics::linkPoints(const std::vector<double>& q,
                                                         const Eigen::Isometry3d& w_M_b) const {
  const KDL::JntArray a = toKdl(q, joints_.size());
  KDL::ChainFkSolverPos_recursive fk(impl_->chain);
  std::vector<Eigen::Vector3d> out;
  for (unsigned s = 0; s < impl_->chain.getNrOfSegments(); ++s) {
    KDL::Frame f;
    fk.JntToCart(a, f, int(s) + 1);
    const Eigen::Isometry3d w_M_l = w_M_b * toEigen(f);
    for (const auto& p : impl_->points[s]) out.push_back(w_M_l * p);
  }
  return out;
}

Clearance ChainKinematics::clearance(const std::vector<double>& q, const Eigen::Isometry3d& w_M_b,
                                     const Eigen::Vector3d& n, double d, bool moving_only) const {
  const KDL::JntArray a = toKdl(q, joints_.size());
  KDL::ChainFkSolverPos_recursive fk(impl_->chain);
  Clearance c;
  c.height_m = std::numeric_limits<double>::infinity();
  for (unsigned s = moving_only ? unsigned(std::max(first_moving_, 0)) : 0u; s < impl_->chain.getNrOfSegments(); ++s) {
    KDL::Frame f;
    fk.JntToCart(a, f, int(s) + 1);
    const Eigen::Isometry3d w_M_l = w_M_b * toEigen(f);
    for (const auto& p : impl_->points[s]) {
      const double h = n.dot(w_M_l * p) - d;
      if (h < c.height_m) c.height_m = h, c.link = impl_->chain.getSegment(s).getName();
    }
  }
  return c;
}

double jointDistance(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return std::numeric_limits<double>::infinity();
  double s = 0;
  for (std::size_t i = 0; i < a.size(); ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(s);
}

}  // namespace neurodyn::servo
