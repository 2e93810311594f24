#include "neurodyn/core/params.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <vector>
#include <sstream>

#include "neurodyn/core/error.h"

namespace neurodyn {

const char* channelName(int channel) {
  static const char* names[kChannels] = {"hue", "y", "cr", "cb", "shape"};
  if (channel < 0 || channel >= kChannels) return "?";
  return names[channel];
}

namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw Error("invalid parameter: " + what);
}

// Every key of the parameter file, once: describe() walks the structs, and a Visitor either reads
// the keys from YAML or writes them, so the reader and the writer cannot disagree.
class Visitor {
public:
  virtual ~Visitor() = default;
  virtual void begin(const char* section) = 0;
  virtual void end() = 0;
  virtual void key(const char* name, int& v) = 0;
  virtual void key(const char* name, double& v) = 0;
  virtual void key(const char* name, bool& v) = 0;
  virtual void key(const char* name, std::vector<double>& v) = 0;
  void gammas(const char* name, std::array<double, kChannels>& g) {
    begin(name);
    for (int c = 0; c < kChannels; ++c) key(channelName(c), g[c]);
    end();
  }
};

void describe(FieldParams& f, Visitor& v, const char* name) {
  v.begin(name);
  v.key("tau", f.tau);
  v.key("h", f.h);
  v.key("beta", f.beta);
  v.key("c_exc", f.c_exc);
  v.key("sigma_exc", f.sigma_exc);
  v.key("c_inh", f.c_inh);
  v.key("sigma_inh", f.sigma_inh);
  v.key("c_glob", f.c_glob);
  v.end();
}

void describe(TwoLayerFieldParams& t, Visitor& v, const char* name) {
  v.begin(name);
  describe(t.layer1, v, "layer1");
  describe(t.layer2, v, "layer2");
  v.key("input_gain", t.input_gain);
  v.key("feed_gain", t.feed_gain);
  v.key("feed_sigma", t.feed_sigma);
  v.begin("peak");
  v.key("tau", t.peak.tau);
  v.key("h", t.peak.h);
  v.key("gain", t.peak.gain);
  v.key("beta", t.peak.beta);
  v.end();
  v.end();
}

void describe(Params& p, Visitor& v) {
  auto& f = p.features;
  v.begin("features");
  v.key("downsample", f.downsample);
  v.key("hue_min_saturation", f.hue_min_saturation);
  v.key("hue_min_value", f.hue_min_value);
  v.key("filter_sigma", f.filter_sigma);
  v.key("edge_threshold_y", f.edge_threshold_y);
  v.key("edge_threshold_c", f.edge_threshold_c);
  v.key("shape_pool", f.shape_pool);
  v.end();
  auto& h = p.histograms;
  v.begin("histograms");
  v.key("hue_bins", h.hue_bins);
  v.key("orientation_bins", h.orientation_bins);
  v.key("rf_sigmas", h.rf_sigmas);
  v.key("rf_truncate", h.rf_truncate);
  v.key("recursive_grid", h.recursive_grid);
  v.key("grid_step", h.grid_step);
  v.key("shape_cells", h.shape_cells);
  v.key("extent_threshold", h.extent_threshold);
  v.key("extent_margin_cells", h.extent_margin_cells);
  v.end();
  auto& m = p.match;
  v.begin("match");
  v.key("rotation_steps", m.rotation_steps);
  v.gammas("gamma_shift", m.gamma_shift);
  v.gammas("gamma_pattern", m.gamma_pattern);
  v.key("shape_reference", m.shape_reference);
  v.key("histogram_power", m.histogram_power);
  v.key("pose_refine_cells", m.pose_refine_cells);
  v.key("rotation_blur", m.rotation_blur);
  v.key("scale_steps", m.scale_steps);
  v.key("scale_range", m.scale_range);
  v.end();
  auto& d = p.dynamics;
  v.begin("dynamics");
  v.key("dt", d.dt);
  v.key("max_iterations", d.max_iterations);
  v.key("decision_iterations", d.decision_iterations);
  v.gammas("gamma_shift", d.gamma_shift);
  v.gammas("gamma_rotation", d.gamma_rotation);
  v.key("shift_energy", d.shift_energy);
  v.key("rotation_energy", d.rotation_energy);
  v.key("one_object_turn_search", d.one_object_turn_search);
  v.key("view_search", d.view_search);
  v.key("view_search_temperature", d.view_search_temperature);
  v.key("view_search_stride", d.view_search_stride);
  v.key("layout_search_gain", d.layout_search_gain);
  v.key("layout_pattern_gain", d.layout_pattern_gain);
  v.key("layout_rotation_gain", d.layout_rotation_gain);
  v.key("layout_rotation_blur_deg", d.layout_rotation_blur_deg);
  v.key("layout_tolerance", d.layout_tolerance);
  v.key("layout_miss_cap", d.layout_miss_cap);
  v.key("layout_y_weight", d.layout_y_weight);
  v.key("layout_common_fraction", d.layout_common_fraction);
  v.key("hue_common_fraction", d.hue_common_fraction);
  v.key("pattern_on_extent", d.pattern_on_extent);
  v.key("forward_power", d.forward_power);
  v.key("rotation_after_shift", d.rotation_after_shift);
  v.key("evidence_fraction", d.evidence_fraction);
  v.key("backprojection", d.backprojection);
  v.key("backprojection_threshold", d.backprojection_threshold);
  v.key("backprojection_margin", d.backprojection_margin);
  v.key("backprojection_move_cells", d.backprojection_move_cells);
  v.key("backprojection_turn_deg", d.backprojection_turn_deg);
  describe(d.shift, v, "shift");
  describe(d.rotation, v, "rotation");
  describe(d.scale, v, "scale");
  auto& n = d.pattern;
  v.begin("pattern");
  v.key("tau1", n.tau1);
  v.key("tau2", n.tau2);
  v.key("h", n.h);
  v.key("boost", n.boost);
  v.key("beta", n.beta);
  v.key("input_gain", n.input_gain);
  v.key("exc1", n.exc1);
  v.key("inh1", n.inh1);
  v.key("feed_gain", n.feed_gain);
  v.key("exc2", n.exc2);
  v.key("inh2", n.inh2);
  v.end();
  v.end();
  auto& r = p.refine;
  v.begin("refine");
  v.key("enabled", r.enabled);
  v.key("search_cells", r.search_cells);
  v.key("min_score", r.min_score);
  v.key("max_offset_cells", r.max_offset_cells);
  v.key("twin_margin", r.twin_margin);
  v.end();
  auto& s = p.scene;
  v.begin("scene");
  v.key("max_entries", s.max_entries);
  describe(s.inhibition, v, "inhibition");
  v.key("inhibition_input", s.inhibition_input);
  v.key("inhibition_strength", s.inhibition_strength);
  v.key("attraction", s.attraction);
  v.key("attraction_sigma_cells", s.attraction_sigma_cells);
  v.key("revisit_period", s.revisit_period);
  v.key("search_by_label_max", s.search_by_label_max);
  v.key("search_iterations", s.search_iterations);
  v.key("settle_iterations", s.settle_iterations);
  v.key("verify", s.verify);
  v.key("verify_iterations", s.verify_iterations);
  v.key("verify_radius_cells", s.verify_radius_cells);
  v.key("label_search_fit", s.label_search_fit);
  v.key("confirm_fit", s.confirm_fit);
  v.key("revisit_reach_cells", s.revisit_reach_cells);
  v.key("revisit_iterations", s.revisit_iterations);
  v.key("track_cells", s.track_cells);
  v.key("track_period", s.track_period);
  v.key("track_fit", s.track_fit);
  v.key("lost_after", s.lost_after);
  v.key("drop_after", s.drop_after);
  v.key("same_place_cells", s.same_place_cells);
  v.key("footprint_overlap", s.footprint_overlap);
  v.end();
}

// Reads what the YAML holds; a key it holds that describe() does not name is an error.
class Reader : public Visitor {
public:
  Reader(const YAML::Node& root, std::string origin) : origin_(std::move(origin)) {
    stack_.push_back({root, "", {}});
  }
  void begin(const char* section) override {
    Frame& top = stack_.back();
    top.seen.insert(section);
    const YAML::Node child = top.node.IsMap() ? top.node[section] : YAML::Node();
    const std::string path = top.path.empty() ? section : top.path + "." + section;
    if (child.IsDefined() && !child.IsNull() && !child.IsMap())
      throw Error(origin_ + ": '" + path + "' must be a map");
    stack_.push_back({child, path, {}});
  }
  void end() override {
    const Frame top = stack_.back();
    stack_.pop_back();
    if (!top.node.IsDefined() || !top.node.IsMap()) return;
    for (const auto& kv : top.node) {
      const std::string k = kv.first.as<std::string>();
      if (!top.seen.count(k)) throw Error(origin_ + ": unknown parameter '" + top.path + "." + k + "'");
    }
  }
  void key(const char* name, int& v) override { read(name, v); }
  void key(const char* name, double& v) override { read(name, v); }
  void key(const char* name, bool& v) override { read(name, v); }
  void key(const char* name, std::vector<double>& v) override { read(name, v); }
  void finish() {
    for (const auto& kv : stack_.back().node) {
      const std::string k = kv.first.as<std::string>();
      if (!stack_.back().seen.count(k)) throw Error(origin_ + ": unknown section '" + k + "'");
    }
  }

private:
  struct Frame {
    YAML::Node node;
    std::string path;
    std::set<std::string> seen;
  };
  template <typename T>
  void read(const char* name, T& v) {
    Frame& top = stack_.back();
    top.seen.insert(name);
    if (!top.node.IsDefined() || !top.node.IsMap()) return;
    const YAML::Node n = top.node[name];
    if (!n.IsDefined()) return;
    try {
      v = n.as<T>();
    } catch (const YAML::Exception& e) {
      throw Error(origin_ + ": parameter '" + top.path + "." + name + "' has the wrong type (" + e.msg + ")");
    }
  }
  std::string origin_;
  std::vector<Frame> stack_;
};

class Writer : public Visitor {
public:
  Writer() { out_ << YAML::BeginMap; }
  void begin(const char* section) override { out_ << YAML::Key << section << YAML::Value << YAML::BeginMap; }
  void end() override { out_ << YAML::EndMap; }
  void key(const char* name, int& v) override { out_ << YAML::Key << name << YAML::Value << v; }
  void key(const char* name, double& v) override { out_ << YAML::Key << name << YAML::Value << v; }
  void key(const char* name, bool& v) override { out_ << YAML::Key << name << YAML::Value << v; }
  void key(const char* name, std::vector<double>& v) override {
    out_ << YAML::Key << name << YAML::Value << YAML::Flow << v;
  }
  std::string text() {
    out_ << YAML::EndMap;
    return out_.c_str();
  }

private:
  YAML::Emitter out_;
};

}  // namespace

void validateScene(const SceneParams& s) {
  require(s.max_entries >= 0 && s.max_entries <= 100, "scene.max_entries in 0..100");
  const FieldParams& f = s.inhibition;
  require(f.tau > 0 && f.tau <= 1000 && f.beta > 0 && f.beta <= 100, "scene.inhibition tau in (0, 1000] s, beta in (0, 100]");
  require(f.sigma_exc >= 0 && f.sigma_exc <= 20 && f.sigma_inh >= 0 && f.sigma_inh <= 20,
          "scene.inhibition sigmas in [0, 20] cells");
  require(std::isfinite(f.h) && std::isfinite(f.c_exc) && std::isfinite(f.c_inh) && std::isfinite(f.c_glob),
          "scene.inhibition h and strengths finite");
  require(s.inhibition_input >= 0 && s.inhibition_input <= 100, "scene.inhibition_input in [0, 100]");
  require(s.inhibition_strength >= 0 && s.inhibition_strength <= 100, "scene.inhibition_strength in [0, 100]");
  require(s.attraction >= 0 && s.attraction <= 100, "scene.attraction in [0, 100]");
  require(s.attraction_sigma_cells > 0 && s.attraction_sigma_cells <= 64, "scene.attraction_sigma_cells in (0, 64]");
  require(s.revisit_period >= 0 && s.revisit_period <= 3600, "scene.revisit_period in [0, 3600] s");
  require(s.search_by_label_max >= 0 && s.search_by_label_max <= 1000, "scene.search_by_label_max in 0..1000");
  require(s.search_iterations >= 1 && s.search_iterations <= 10000, "scene.search_iterations in 1..10000");
  require(s.settle_iterations >= 0 && s.settle_iterations <= 1000, "scene.settle_iterations in 0..1000");
  require(s.verify_iterations >= 1 && s.verify_iterations <= 10000, "scene.verify_iterations in 1..10000");
  require(s.verify_radius_cells > 0 && s.verify_radius_cells <= 64, "scene.verify_radius_cells in (0, 64]");
  require(s.confirm_fit >= -1 && s.confirm_fit <= 1, "scene.confirm_fit in [-1, 1]");
  require(s.revisit_reach_cells >= 0 && std::isfinite(s.revisit_reach_cells), "scene.revisit_reach_cells >= 0");
  require(s.label_search_fit >= -1 && s.label_search_fit <= 2, "scene.label_search_fit in [-1, 2]");
  require(s.revisit_iterations >= 1 && s.revisit_iterations <= 10000, "scene.revisit_iterations in 1..10000");
  require(s.track_cells >= 0 && s.track_cells <= 16, "scene.track_cells in [0, 16]");
  require(s.track_period >= 0 && s.track_period <= 60, "scene.track_period in [0, 60] s");
  require(s.track_fit >= -1 && s.track_fit <= 1, "scene.track_fit in [-1, 1]");
  require(s.lost_after >= 0 && s.lost_after <= 3600, "scene.lost_after in [0, 3600] s");
  require(s.drop_after >= s.lost_after && s.drop_after <= 86400, "scene.drop_after in [lost_after, 86400] s");
  require(s.same_place_cells > 0 && s.same_place_cells <= 64, "scene.same_place_cells in (0, 64]");
  require(s.footprint_overlap > 0 && s.footprint_overlap <= 1, "scene.footprint_overlap in (0, 1]");
}

void validate(const Params& p) {
  const auto& f = p.features;
  require(f.downsample >= 1 && f.downsample <= 16, "features.downsample must be in 1..16");
  require(f.hue_min_saturation >= 0 && f.hue_min_saturation <= 1, "features.hue_min_saturation in 0..1");
  require(f.hue_min_value >= 0 && f.hue_min_value <= 1, "features.hue_min_value in 0..1");
  require(f.filter_sigma >= 0.3 && f.filter_sigma <= 10, "features.filter_sigma in 0.3..10 map px");
  require(f.edge_threshold_y >= 0 && f.edge_threshold_c >= 0, "features.edge_threshold_* must be >= 0");
  require(f.shape_pool >= 1 && f.shape_pool <= 63 && f.shape_pool % 2 == 1, "features.shape_pool must be odd, 1..63 map px");
  const auto& h = p.histograms;
  require(h.hue_bins >= 2 && h.hue_bins <= 360, "histograms.hue_bins in 2..360");
  require(h.orientation_bins >= 2 && h.orientation_bins <= 180, "histograms.orientation_bins in 2..180");
  require(!h.rf_sigmas.empty() && h.rf_sigmas.size() <= 8, "histograms.rf_sigmas needs 1 to 8 extents");
  for (double s : h.rf_sigmas) require(s > 0.5 && s <= 200, "histograms.rf_sigmas in 0.5..200 map px");
  require(h.rf_truncate >= 1 && h.rf_truncate <= 6, "histograms.rf_truncate in 1..6");
  require(h.grid_step >= 1 && h.grid_step <= 32, "histograms.grid_step in 1..32 map px");
  require(h.shape_cells >= 3 && h.shape_cells <= 63 && h.shape_cells % 2 == 1,
          "histograms.shape_cells must be odd, 3..63");
  const auto& m = p.match;
  require(m.rotation_steps >= 1 && m.rotation_steps <= 360, "match.rotation_steps in 1..360");
  for (int c = 0; c < kChannels; ++c) {
    require(m.gamma_shift[c] >= 0, std::string("match.gamma_shift.") + channelName(c) + " >= 0");
    require(m.gamma_pattern[c] >= 0, std::string("match.gamma_pattern.") + channelName(c) + " >= 0");
  }
  require(m.shape_reference > 0, "match.shape_reference must be > 0");
  require(m.pose_refine_cells >= 0 && m.pose_refine_cells <= 64, "match.pose_refine_cells in 0..64");
  const auto& d = p.dynamics;
  require(d.dt > 0 && d.dt <= 1, "dynamics.dt in (0, 1] s");
  require(d.max_iterations >= 1 && d.decision_iterations >= 1, "dynamics iteration counts must be >= 1");
  require(d.backprojection_threshold >= 0 && d.backprojection_threshold < 1, "dynamics.backprojection_threshold in [0, 1)");
  require(d.backprojection_margin >= 0 && d.backprojection_margin <= 64, "dynamics.backprojection_margin in 0..64 map px");
  require(d.backprojection_move_cells >= 0 && d.backprojection_move_cells <= 4, "dynamics.backprojection_move_cells in [0, 4]");
  require(d.evidence_fraction >= 0 && d.evidence_fraction <= 1, "dynamics.evidence_fraction in [0, 1]");
  require(p.histograms.extent_threshold >= 0 && p.histograms.extent_threshold < 1,
          "histograms.extent_threshold in [0, 1)");
  require(p.histograms.extent_margin_cells >= 0 && p.histograms.extent_margin_cells <= p.histograms.shape_cells,
          "histograms.extent_margin_cells in [0, shape_cells]");
  require(d.view_search_temperature > 0 && std::isfinite(d.view_search_temperature),
          "dynamics.view_search_temperature > 0");
  require(p.match.scale_steps >= 1 && p.match.scale_steps <= 101 && p.match.scale_steps % 2 == 1,
          "match.scale_steps must be odd, 1..101");
  require(p.match.scale_range >= 1 && p.match.scale_range <= 4, "match.scale_range in 1..4");
  require(d.view_search_stride >= 1 && d.view_search_stride <= 360, "dynamics.view_search_stride in 1..360");
  require(d.layout_search_gain >= 0 && std::isfinite(d.layout_search_gain), "dynamics.layout_search_gain >= 0");
  require(d.layout_pattern_gain >= 0 && std::isfinite(d.layout_pattern_gain), "dynamics.layout_pattern_gain >= 0");
  require(d.layout_rotation_gain >= 0 && std::isfinite(d.layout_rotation_gain), "dynamics.layout_rotation_gain >= 0");
  require(d.layout_rotation_blur_deg >= 0 && d.layout_rotation_blur_deg <= 180, "dynamics.layout_rotation_blur_deg in [0, 180]");
  require(d.layout_tolerance > 0 && d.layout_tolerance <= 3, "dynamics.layout_tolerance in (0, 3] intensity^2");
  require(d.layout_miss_cap >= 0 && std::isfinite(d.layout_miss_cap), "dynamics.layout_miss_cap >= 0");
  require(d.layout_y_weight >= 0 && d.layout_y_weight <= 10, "dynamics.layout_y_weight in [0, 10]");
  require(d.layout_common_fraction >= 0 && d.layout_common_fraction < 1, "dynamics.layout_common_fraction in [0, 1)");
  require(d.hue_common_fraction >= 0 && d.hue_common_fraction < 1, "dynamics.hue_common_fraction in [0, 1)");
  require(d.backprojection_turn_deg >= 0 && d.backprojection_turn_deg <= 45, "dynamics.backprojection_turn_deg in [0, 45]");
  for (const auto* t : {&d.shift, &d.rotation, &d.scale})
    for (const auto* f : {&t->layer1, &t->layer2})
      require(f->tau > 0 && f->beta > 0 && f->sigma_exc >= 0 && f->sigma_inh >= 0,
              "dynamics field tau, beta > 0 and sigmas >= 0");
  require(d.shift.peak.tau > 0 && d.rotation.peak.tau > 0 && d.scale.peak.tau > 0, "dynamics peak detector tau > 0");
  require(d.pattern.tau1 > 0 && d.pattern.tau2 > 0 && d.pattern.beta > 0, "dynamics.pattern tau and beta > 0");
  require(m.histogram_power > 0 && m.histogram_power <= 2, "match.histogram_power in (0, 2]");
  require(m.rotation_blur >= 0 && m.rotation_blur <= 3, "match.rotation_blur in [0, 3] grid cells");
  require(p.refine.search_cells > 0 && p.refine.search_cells <= 8, "refine.search_cells in (0, 8] grid cells");
  require(p.refine.min_score >= -1 && p.refine.min_score <= 1, "refine.min_score in [-1, 1]");
  require(p.refine.max_offset_cells > 0 && p.refine.max_offset_cells <= 64, "refine.max_offset_cells in (0, 64] grid cells");
  require(p.refine.twin_margin >= 0 && p.refine.twin_margin <= 2, "refine.twin_margin in [0, 2]");
  validateScene(p.scene);
}

Params parseParams(const std::string& text, const std::string& origin) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw Error(origin + ": not valid YAML: " + e.what());
  }
  Params p;
  if (root.IsNull()) return p;
  if (!root.IsMap()) throw Error(origin + ": the top level must be a map of sections");
  // Every YAML error becomes neurodyn::Error: a key that is itself a map or a list ("{{}}: 1",
  // found by test/fuzz/fuzz_params) made kv.first.as<std::string>() throw YAML::TypedBadConversion,
  // which escaped to the caller (the nodelet's onInit).
  try {
    Reader reader(root, origin);
    describe(p, reader);
    reader.finish();
  } catch (const YAML::Exception& e) {
    throw Error(origin + ": " + e.what());
  }
  try {
    validate(p);
  } catch (const Error& e) {
    throw Error(origin + ": " + e.what());
  }
  return p;
}

std::string toYaml(const Params& params) {
  Params copy = params;
  Writer writer;
  describe(copy, writer);
  return writer.text();
}

Params loadParams(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open parameter file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parseParams(ss.str(), path);
}

}  // namespace neurodyn
