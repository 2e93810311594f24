#include "neurodyn/core/params.h"

#include <yaml-cpp/yaml.h>

#include <fstream>
#include <functional>
#include <map>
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

// One section of the file: a map from key to a setter that reads the node.
using Setter = std::function<void(const YAML::Node&)>;

template <typename T>
Setter into(T& target) {
  return [&target](const YAML::Node& node) { target = node.as<T>(); };
}

void readSection(const YAML::Node& section, const std::string& name,
                 const std::map<std::string, Setter>& keys, const std::string& origin) {
  if (!section.IsMap()) throw Error(origin + ": section '" + name + "' must be a map");
  for (const auto& kv : section) {
    const std::string key = kv.first.as<std::string>();
    auto it = keys.find(key);
    if (it == keys.end()) throw Error(origin + ": unknown parameter '" + name + "." + key + "'");
    try {
      it->second(kv.second);
    } catch (const YAML::Exception& e) {
      throw Error(origin + ": parameter '" + name + "." + key + "' has the wrong type (" + e.msg + ")");
    }
  }
}

Setter gammaSetter(std::array<double, kChannels>& gamma, const std::string& name,
                   const std::string& origin) {
  return [&gamma, name, origin](const YAML::Node& node) {
    std::map<std::string, Setter> keys;
    for (int c = 0; c < kChannels; ++c) keys[channelName(c)] = into(gamma[c]);
    readSection(node, name, keys, origin);
  };
}

}  // namespace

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
  require(m.histogram_power > 0 && m.histogram_power <= 2, "match.histogram_power in (0, 2]");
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

  auto& f = p.features;
  auto& h = p.histograms;
  auto& m = p.match;
  const std::map<std::string, std::map<std::string, Setter>> sections = {
      {"features",
       {{"downsample", into(f.downsample)},
        {"hue_min_saturation", into(f.hue_min_saturation)},
        {"hue_min_value", into(f.hue_min_value)},
        {"filter_sigma", into(f.filter_sigma)},
        {"edge_threshold_y", into(f.edge_threshold_y)},
        {"edge_threshold_c", into(f.edge_threshold_c)},
        {"shape_pool", into(f.shape_pool)}}},
      {"histograms",
       {{"hue_bins", into(h.hue_bins)},
        {"orientation_bins", into(h.orientation_bins)},
        {"rf_sigmas", into(h.rf_sigmas)},
        {"rf_truncate", into(h.rf_truncate)},
        {"grid_step", into(h.grid_step)},
        {"shape_cells", into(h.shape_cells)}}},
      {"match",
       {{"rotation_steps", into(m.rotation_steps)},
        {"gamma_shift", gammaSetter(m.gamma_shift, "match.gamma_shift", origin)},
        {"gamma_pattern", gammaSetter(m.gamma_pattern, "match.gamma_pattern", origin)},
        {"shape_reference", into(m.shape_reference)},
        {"histogram_power", into(m.histogram_power)},
        {"pose_refine_cells", into(m.pose_refine_cells)}}},
  };
  for (const auto& kv : root) {
    const std::string name = kv.first.as<std::string>();
    auto it = sections.find(name);
    if (it == sections.end()) throw Error(origin + ": unknown section '" + name + "'");
    readSection(kv.second, name, it->second, origin);
  }
  try {
    validate(p);
  } catch (const Error& e) {
    throw Error(origin + ": " + e.what());
  }
  return p;
}

Params loadParams(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open parameter file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parseParams(ss.str(), path);
}

}  // namespace neurodyn
