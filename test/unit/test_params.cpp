#include <gtest/gtest.h>

#include "neurodyn/core/error.h"
#include "neurodyn/core/params.h"

using namespace neurodyn;

namespace {

std::string errorOf(const std::string& yaml) {
  try {
    parseParams(yaml, "test.yaml");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

// config/recognizer.yaml is the file a launch loads: it must say what the structs' defaults say.
TEST(Params, ConfigFileMirrorsTheDefaults) {
  const Params file = loadParams(std::string(NEURODYN_SOURCE_DIR) + "/config/recognizer.yaml");
  const Params def;
  const auto &f = file.features, &d = def.features;
  EXPECT_EQ(f.downsample, d.downsample);
  EXPECT_EQ(f.hue_min_saturation, d.hue_min_saturation);
  EXPECT_EQ(f.hue_min_value, d.hue_min_value);
  EXPECT_EQ(f.filter_sigma, d.filter_sigma);
  EXPECT_EQ(f.edge_threshold_y, d.edge_threshold_y);
  EXPECT_EQ(f.edge_threshold_c, d.edge_threshold_c);
  EXPECT_EQ(f.shape_pool, d.shape_pool);
  const auto &h = file.histograms, &dh = def.histograms;
  EXPECT_EQ(h.hue_bins, dh.hue_bins);
  EXPECT_EQ(h.orientation_bins, dh.orientation_bins);
  EXPECT_EQ(h.rf_sigmas, dh.rf_sigmas);
  EXPECT_EQ(h.rf_truncate, dh.rf_truncate);
  EXPECT_EQ(h.grid_step, dh.grid_step);
  EXPECT_EQ(h.shape_cells, dh.shape_cells);
  EXPECT_EQ(file.match.rotation_steps, def.match.rotation_steps);
  EXPECT_EQ(file.match.gamma_pattern, def.match.gamma_pattern);
  EXPECT_EQ(file.match.gamma_shift, def.match.gamma_shift);
  EXPECT_EQ(file.match.shape_reference, def.match.shape_reference);
  EXPECT_EQ(file.match.histogram_power, def.match.histogram_power);
  EXPECT_EQ(file.match.pose_refine_cells, def.match.pose_refine_cells);
}

TEST(Params, PartialFileKeepsDefaultsAndReadsValues) {
  const Params p = parseParams("histograms:\n  rf_sigmas: [7.5]\nmatch:\n  gamma_pattern: {hue: 3}\n", "t");
  EXPECT_EQ(p.histograms.rf_sigmas, std::vector<double>{7.5});
  EXPECT_EQ(p.histograms.hue_bins, Params().histograms.hue_bins);
  EXPECT_EQ(p.match.gamma_pattern[kHue], 3.0);
  EXPECT_EQ(p.match.gamma_pattern[kY], Params().match.gamma_pattern[kY]);
  EXPECT_NO_THROW(parseParams("", "empty"));
}

TEST(Params, MistakesAreNamed) {
  EXPECT_NE(errorOf("histograms:\n  rf_sigm: 3\n").find("histograms.rf_sigm"), std::string::npos);
  EXPECT_NE(errorOf("histogram:\n  rf_sigmas: [3]\n").find("unknown section 'histogram'"), std::string::npos);
  EXPECT_NE(errorOf("histograms:\n  hue_bins: many\n").find("wrong type"), std::string::npos);
  EXPECT_NE(errorOf("histograms:\n  shape_cells: 14\n").find("shape_cells"), std::string::npos);
  EXPECT_NE(errorOf("features:\n  downsample: 0\n").find("downsample"), std::string::npos);
  EXPECT_NE(errorOf("match:\n  gamma_pattern: {colour: 1}\n").find("gamma_pattern.colour"), std::string::npos);
  EXPECT_NE(errorOf("features: [1, 2\n").find("not valid YAML"), std::string::npos);
  EXPECT_NE(errorOf("- 1\n- 2\n").find("top level"), std::string::npos);
  EXPECT_THROW(loadParams("/nonexistent/params.yaml"), Error);
}
