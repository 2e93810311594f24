#include "neurodyn/sim/robot.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/tree.hpp>
#include <kdl_parser/kdl_parser.hpp>
#include <urdf/model.h>

#include "neurodyn/core/error.h"

namespace neurodyn::sim {

const std::vector<std::string>& headJoints() {
  static const std::vector<std::string> j{"head_pan_joint", "head_tilt_joint"};
  return j;
}
const std::vector<std::string>& armJoints() {
  static const std::vector<std::string> j{"arm_joint_1", "arm_joint_2", "arm_joint_3", "arm_joint_4",
                                          "arm_joint_5", "arm_joint_6", "arm_joint_7"};
  return j;
}

struct Robot::Impl {
  KDL::Tree tree;
};

Robot::Robot() : impl_(std::make_unique<Impl>()) {}
Robot::Robot(Robot&&) noexcept = default;
Robot& Robot::operator=(Robot&&) noexcept = default;
Robot::~Robot() = default;

Robot Robot::fromUrdf(const std::string& xml, const std::string& origin) {
  urdf::Model model;
  if (!model.initString(xml)) throw Error(origin + ": not a valid URDF");
  Robot r;
  if (!kdl_parser::treeFromUrdfModel(model, r.impl_->tree))
    throw Error(origin + ": kdl_parser cannot make a kinematic tree of it");
  r.root_ = model.getRoot()->name;
  // Movable joints in the order the file's tree gives them (urdf::Model keeps a sorted map; use KDL's
  // segment order instead, which follows the tree from the root, for a stable joint_states order).
  std::vector<std::string> order;
  std::vector<const KDL::TreeElement*> stack{&r.impl_->tree.getRootSegment()->second};
  while (!stack.empty()) {
    const KDL::TreeElement* e = stack.back();
    stack.pop_back();
    const KDL::Joint& j = GetTreeElementSegment(*e).getJoint();
    if (j.getType() != KDL::Joint::None) order.push_back(j.getName());
    const auto& ch = GetTreeElementChildren(*e);
    for (auto it = ch.rbegin(); it != ch.rend(); ++it) stack.push_back(&(*it)->second);
  }
  for (const auto& name : order) {
    const auto j = model.getJoint(name);
    JointInfo info;
    info.name = name;
    if (j->type == urdf::Joint::CONTINUOUS || !j->limits) {
      info.lower = -1e9;
      info.upper = 1e9;
      info.max_velocity = j->limits ? j->limits->velocity : 1.0;
    } else {
      info.lower = j->limits->lower;
      info.upper = j->limits->upper;
      info.max_velocity = j->limits->velocity;
    }
    r.joints_.push_back(info);
  }
  // Visuals of primitive geometry (mesh visuals are skipped).
  std::vector<urdf::LinkSharedPtr> links;
  model.getLinks(links);
  for (const auto& link : links)
    for (const auto& vis : link->visual_array) {
      if (!vis || !vis->geometry) continue;
      Visual v;
      v.link = link->name;
      v.spec.name = "robot/" + link->name;
      v.spec.pattern = Pattern::kPlain;
      if (vis->material) {
        const auto& c = vis->material->color;
        v.spec.colour = cv::Vec3b(cv::saturate_cast<uchar>(255 * c.r), cv::saturate_cast<uchar>(255 * c.g),
                                  cv::saturate_cast<uchar>(255 * c.b));
      }
      double lift = 0;  // the models stand on z = 0; URDF geometry is centred
      if (vis->geometry->type == urdf::Geometry::BOX) {
        const auto* b = static_cast<const urdf::Box*>(vis->geometry.get());
        v.spec.shape = Shape::kBox;
        v.spec.size = {b->dim.x, b->dim.y, b->dim.z};
        lift = b->dim.z / 2;
      } else if (vis->geometry->type == urdf::Geometry::CYLINDER) {
        const auto* c = static_cast<const urdf::Cylinder*>(vis->geometry.get());
        v.spec.shape = Shape::kCylinder;
        v.spec.size = {2 * c->radius, 2 * c->radius, c->length};
        lift = c->length / 2;
      } else if (vis->geometry->type == urdf::Geometry::SPHERE) {
        const auto* sp = static_cast<const urdf::Sphere*>(vis->geometry.get());
        v.spec.shape = Shape::kBall;
        v.spec.size = Eigen::Vector3d::Constant(2 * sp->radius);
        lift = sp->radius;
      } else {
        continue;
      }
      const auto& o = vis->origin;
      Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
      t.translation() = Eigen::Vector3d(o.position.x, o.position.y, o.position.z);
      t.linear() = Eigen::Quaterniond(o.rotation.w, o.rotation.x, o.rotation.y, o.rotation.z).toRotationMatrix();
      v.link_T_visual = t * Eigen::Translation3d(0, 0, -lift);
      r.visuals_.push_back(v);
    }
  std::sort(r.visuals_.begin(), r.visuals_.end(), [](const Visual& a, const Visual& b) { return a.link < b.link; });
  r.q_.assign(r.joints_.size(), 0.0);
  for (std::size_t i = 0; i < r.joints_.size(); ++i)
    r.q_[i] = std::clamp(0.0, r.joints_[i].lower, r.joints_[i].upper);
  r.v_cmd_.assign(r.joints_.size(), 0.0);
  for (const auto* g : {&headJoints(), &armJoints()})
    for (const auto& n : *g) r.index(n);  // throws when missing
  r.pose("camera_optical_frame");
  return r;
}

Robot Robot::fromFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot read the URDF");
  std::stringstream ss;
  ss << in.rdbuf();
  return fromUrdf(ss.str(), path);
}

int Robot::index(const std::string& joint) const {
  for (std::size_t i = 0; i < joints_.size(); ++i)
    if (joints_[i].name == joint) return int(i);
  throw Error("robot: no movable joint '" + joint + "'");
}

double Robot::position(const std::string& joint) const { return q_[index(joint)]; }

void Robot::setPosition(const std::string& joint, double q) {
  const int i = index(joint);
  if (!std::isfinite(q)) throw Error("robot: position of " + joint + " is not finite");
  q_[i] = std::clamp(q, joints_[i].lower, joints_[i].upper);
}

void Robot::command(const std::vector<std::string>& group, const std::vector<double>& v) {
  if (v.size() != group.size())
    throw Error("robot: a velocity command for " + std::to_string(group.size()) + " joints has " +
                std::to_string(v.size()) + " values");
  for (double x : v)
    if (!std::isfinite(x)) throw Error("robot: a velocity command is not finite");
  for (std::size_t k = 0; k < group.size(); ++k) v_cmd_[index(group[k])] = v[k];
}

void Robot::stop() { std::fill(v_cmd_.begin(), v_cmd_.end(), 0.0); }

std::vector<double> Robot::step(double dt) {
  std::vector<double> applied(q_.size(), 0.0);
  for (std::size_t i = 0; i < q_.size(); ++i) {
    const JointInfo& j = joints_[i];
    const double v = std::clamp(v_cmd_[i], -j.max_velocity, j.max_velocity);
    const double q = std::clamp(q_[i] + v * dt, j.lower, j.upper);
    applied[i] = dt > 0 ? (q - q_[i]) / dt : 0.0;
    q_[i] = q;
  }
  return applied;
}

Eigen::Isometry3d Robot::pose(const std::string& frame) const {
  KDL::Chain chain;
  if (!impl_->tree.getChain(root_, frame, chain)) throw Error("robot: no frame '" + frame + "'");
  KDL::JntArray q(chain.getNrOfJoints());
  unsigned k = 0;
  for (const auto& seg : chain.segments)
    if (seg.getJoint().getType() != KDL::Joint::None) q(k++) = q_[index(seg.getJoint().getName())];
  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::Frame f;
  if (fk.JntToCart(q, f) < 0) throw Error("robot: forward kinematics failed for " + frame);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    t.translation()[r] = f.p[r];
    for (int c = 0; c < 3; ++c) t.linear()(r, c) = f.M(r, c);
  }
  return workspace_T_base_ * t;
}

std::vector<Placement> Robot::visuals(const std::vector<std::string>& prefixes) const {
  std::vector<Placement> out;
  for (const Visual& v : visuals_) {
    bool take = false;
    for (const auto& p : prefixes) take = take || v.link.rfind(p, 0) == 0;
    if (take) out.push_back({v.spec.name, v.spec, pose(v.link) * v.link_T_visual});
  }
  return out;
}

double Robot::lookAt(const Eigen::Vector3d& target) {
  // Gauss-Newton on (pan, tilt) driving the target's normalised image coordinates to zero, with a
  // numerical Jacobian; joint limits clamp every step.
  const int ip = index("head_pan_joint"), it = index("head_tilt_joint");
  auto err = [&]() {
    const Eigen::Vector3d p = cameraPose().inverse() * target;
    return Eigen::Vector2d(p.x() / std::max(1e-6, p.z()), p.y() / std::max(1e-6, p.z()));
  };
  for (int iter = 0; iter < 30; ++iter) {
    const Eigen::Vector2d e = err();
    if (e.norm() < 1e-10) break;
    Eigen::Matrix2d J;
    const double h = 1e-6;
    for (int c = 0; c < 2; ++c) {
      const int i = c == 0 ? ip : it;
      const double keep = q_[i];
      q_[i] = keep + h;
      J.col(c) = (err() - e) / h;
      q_[i] = keep;
    }
    const Eigen::Vector2d dq = -J.colPivHouseholderQr().solve(e);
    q_[ip] = std::clamp(q_[ip] + dq[0], joints_[ip].lower, joints_[ip].upper);
    q_[it] = std::clamp(q_[it] + dq[1], joints_[it].lower, joints_[it].upper);
  }
  const Eigen::Vector2d e = err();
  return std::atan(e.norm());
}

}  // namespace neurodyn::sim
