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
  EXPECT_EQ(toYaml(file), toYaml(Params()));
}

TEST(Params, WrittenParametersReadBackTheSame) {
  Params p;
  p.histograms.rf_sigmas = {9.5, 19.0};
  p.dynamics.shift.layer2.c_glob = 0.375;
  p.dynamics.backprojection = false;
  p.match.gamma_pattern[kCb] = 3.25;
  const Params q = parseParams(toYaml(p), "written");
  EXPECT_EQ(toYaml(q), toYaml(p));
  EXPECT_EQ(q.dynamics.shift.layer2.c_glob, 0.375);
  EXPECT_FALSE(q.dynamics.backprojection);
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
  EXPECT_NE(errorOf("dynamics:\n  shift:\n    layer2: {tau: 0.1, taus: 2}\n").find("dynamics.shift.layer2.taus"),
            std::string::npos);
  EXPECT_NE(errorOf("dynamics:\n  dt: 0\n").find("dynamics.dt"), std::string::npos);
  EXPECT_THROW(loadParams("/nonexistent/params.yaml"), Error);
}

// config/cluttered.yaml is an overlay of the defaults: the view search with the colour layout, and
// the pattern match's hues weighted by their rarity around the attended place.
TEST(Params, TheClutteredConfigTurnsOnTheViewSearchWithTheLayout) {
  const Params p = loadParams(std::string(NEURODYN_SOURCE_DIR) + "/config/cluttered.yaml");
  EXPECT_TRUE(p.dynamics.view_search);
  EXPECT_GT(p.dynamics.layout_search_gain, 0.0);
  EXPECT_GT(p.dynamics.layout_pattern_gain, 0.0);
  EXPECT_GT(p.dynamics.layout_rotation_gain, 0.0);
  EXPECT_GT(p.dynamics.hue_common_fraction, 0.0);
  Params q = p;
  q.dynamics.view_search = false;
  q.dynamics.layout_search_gain = q.dynamics.layout_pattern_gain = q.dynamics.layout_rotation_gain = 0.0;
  q.dynamics.hue_common_fraction = 0.0;
  EXPECT_EQ(toYaml(q), toYaml(Params())) << "nothing else differs from the defaults";
}
