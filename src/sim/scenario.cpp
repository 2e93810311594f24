#include "neurodyn/sim/scenario.h"

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "neurodyn/core/error.h"

namespace neurodyn::sim {
namespace {

void checkKeys(const YAML::Node& n, const std::set<std::string>& known, const std::string& where) {
  if (!n.IsMap()) throw Error(where + ": expected a map");
  for (const auto& kv : n) {
    const auto k = kv.first.as<std::string>();
    if (!known.count(k)) throw Error(where + ": unknown key '" + k + "'");
  }
}

double number(const YAML::Node& n, const char* key, double def) {
  if (!n[key]) return def;
  const double v = n[key].as<double>();
  if (!std::isfinite(v)) throw Error(std::string(key) + " is not finite");
  return v;
}

Waypoint waypoint(const YAML::Node& n, const Eigen::Vector3d& from, const std::string& where) {
  Waypoint w;
  w.p = from;
  if (n.IsSequence()) {
    if (n.size() < 2 || n.size() > 3) throw Error(where + ": a point is [x, y] or [x, y, z]");
    w.p.x() = n[0].as<double>();
    w.p.y() = n[1].as<double>();
    if (n.size() == 3) w.p.z() = n[2].as<double>();
    if (!w.p.allFinite()) throw Error(where + ": a point's coordinates must be finite");
  } else {
    checkKeys(n, {"x", "y", "z", "wait_s"}, where);
    w.p = {number(n, "x", from.x()), number(n, "y", from.y()), number(n, "z", from.z())};
    w.wait_s = number(n, "wait_s", 0);
    if (w.wait_s < 0) throw Error(where + ": wait_s must not be negative");
  }
  return w;
}

}  // namespace

Eigen::Vector3d Path::at(const Eigen::Vector3d& from, double t) const {
  if (points.empty() || t <= start_s) return from;
  // Walk the legs: travel at `speed`, then wait; a loop adds the way back and repeats.
  std::vector<Waypoint> legs = points;
  if (loop) legs.push_back({from, 0});
  double total = 0;
  Eigen::Vector3d p = from;
  for (const auto& w : legs) {
    total += (w.p - p).norm() / speed + w.wait_s;
    p = w.p;
  }
  double s = t - start_s;
  if (loop && total > 0) s = std::fmod(s, total);
  p = from;
  for (const auto& w : legs) {
    const double travel = (w.p - p).norm() / speed;
    if (s < travel) return p + (w.p - p) * (s / travel);
    s -= travel;
    if (s < w.wait_s) return w.p;
    s -= w.wait_s;
    p = w.p;
  }
  return p;
}

Scene Scenario::sceneAt(double t) const {
  Scene s;
  for (const auto& o : objects) {
    const Eigen::Vector3d p = o.path.at(o.position, t);
    s.objects.push_back({o.name, o.spec, tablePose(p.x(), p.y(), o.yaw, p.z())});
  }
  return s;
}

Scenario parseScenario(const std::string& text, const std::string& origin, const Catalogue& cat) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw Error(origin + ": " + e.what());
  }
  Scenario sc;
  sc.name = origin;
  try {
    checkKeys(root, {"objects", "head", "robot", "description"}, origin);
    if (root["robot"]) {
      const YAML::Node r = root["robot"];
      checkKeys(r, {"x", "y", "z", "roll_deg", "pitch_deg", "yaw_deg"}, origin + ": robot");
      const Eigen::Vector3d t = sc.workspace_T_base.translation();
      const double d = M_PI / 180;
      sc.workspace_T_base = Eigen::Translation3d(number(r, "x", t.x()), number(r, "y", t.y()), number(r, "z", t.z())) *
                            Eigen::AngleAxisd(number(r, "yaw_deg", 0) * d, Eigen::Vector3d::UnitZ()) *
                            Eigen::AngleAxisd(number(r, "pitch_deg", 0) * d, Eigen::Vector3d::UnitY()) *
                            Eigen::AngleAxisd(number(r, "roll_deg", 0) * d, Eigen::Vector3d::UnitX());
    }
    if (root["head"]) {
      const YAML::Node h = root["head"];
      checkKeys(h, {"pan", "tilt", "look_at"}, origin + ": head");
      if (h["look_at"]) {
        const auto v = h["look_at"].as<std::vector<double>>();
        if (v.size() != 3) throw Error(origin + ": head: look_at is [x, y, z]");
        for (double c : v)
          if (!std::isfinite(c)) throw Error(origin + ": head: look_at must be finite");
        sc.head_look_at = true;
        sc.look_at = {v[0], v[1], v[2]};
      }
      sc.head_pan = number(h, "pan", sc.head_pan);
      sc.head_tilt = number(h, "tilt", sc.head_tilt);
    }
    if (!root["objects"] || !root["objects"].IsSequence()) throw Error(origin + ": needs a list 'objects'");
    std::set<std::string> names;
    int i = 0;
    for (const auto& n : root["objects"]) {
      const std::string where = origin + ": object " + std::to_string(++i);
      checkKeys(n, {"object", "name", "x", "y", "z", "yaw_deg", "next_to", "path"}, where);
      if (!n["object"]) throw Error(where + ": needs 'object' (a catalogue name)");
      ScenarioObject o;
      o.spec = cat.find(n["object"].as<std::string>());
      o.name = n["name"] ? n["name"].as<std::string>() : o.spec.name;
      if (!names.insert(o.name).second) throw Error(where + ": name '" + o.name + "' twice (set name:)");
      o.yaw = number(n, "yaw_deg", 0) * M_PI / 180;
      o.position = {number(n, "x", 0), number(n, "y", 0), number(n, "z", 0)};
      if (n["next_to"]) {
        const YAML::Node t = n["next_to"];
        checkKeys(t, {"name", "direction_deg", "gap"}, where + ": next_to");
        if (n["x"] || n["y"]) throw Error(where + ": next_to replaces x and y");
        const std::string other = t["name"].as<std::string>();
        const ScenarioObject* b = nullptr;
        for (const auto& q : sc.objects)
          if (q.name == other) b = &q;
        if (!b) throw Error(where + ": next_to names '" + other + "', which is not listed before it");
        const double a = number(t, "direction_deg", 0) * M_PI / 180;
        const Eigen::Vector2d dir(std::cos(a), std::sin(a));
        const double d = touchingDistance(b->spec, b->yaw, o.spec, o.yaw, dir) + number(t, "gap", 0);
        o.position.x() = b->position.x() + d * dir.x();
        o.position.y() = b->position.y() + d * dir.y();
      }
      if (n["path"]) {
        const YAML::Node p = n["path"];
        checkKeys(p, {"speed", "start_s", "loop", "points"}, where + ": path");
        o.path.speed = number(p, "speed", o.path.speed);
        if (!(o.path.speed > 0)) throw Error(where + ": path: speed must be positive");
        o.path.start_s = number(p, "start_s", 0);
        o.path.loop = p["loop"] ? p["loop"].as<bool>() : false;
        if (!p["points"] || !p["points"].IsSequence() || p["points"].size() == 0)
          throw Error(where + ": path: needs a list of points");
        Eigen::Vector3d from = o.position;
        int k = 0;
        for (const auto& w : p["points"]) {
          o.path.points.push_back(waypoint(w, from, where + ": path: point " + std::to_string(++k)));
          from = o.path.points.back().p;
        }
      }
      sc.objects.push_back(o);
    }
  } catch (const YAML::Exception& e) {
    throw Error(origin + ": " + e.what());
  }
  return sc;
}

Scenario loadScenario(const std::string& path, const Catalogue& cat) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot read the scenario");
  std::stringstream ss;
  ss << in.rdbuf();
  Scenario s = parseScenario(ss.str(), path, cat);
  return s;
}

}  // namespace neurodyn::sim
