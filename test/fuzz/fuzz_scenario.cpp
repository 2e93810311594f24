// libFuzzer target: the scenario YAML reader (parseScenario, the body of loadScenario) against the
// shipped object catalogue; a scenario that parses is then posed at a few times (Path::at).
#include <cstdint>
#include <string>

#include "neurodyn/core/error.h"
#include "neurodyn/sim/catalogue.h"
#include "neurodyn/sim/scenario.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const neurodyn::sim::Catalogue cat =
      neurodyn::sim::loadCatalogue(std::string(NEURODYN_SOURCE_DIR) + "/config/objects.yaml");
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const neurodyn::sim::Scenario s = neurodyn::sim::parseScenario(text, "fuzz.yaml", cat);
    for (double t : {0.0, 0.5, 3.0, 1e4}) (void)s.sceneAt(t);
  } catch (const neurodyn::Error&) {
  }
  return 0;
}
