// libFuzzer target: the strict parameter YAML reader (parseParams, the body of loadParams). Parameters
// that parse are written out (toYaml) and must read back, and a Memory and a Recognizer must be
// constructible from them (and a SceneTracker): what validate() accepts, the node will build.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "neurodyn/core/error.h"
#include "neurodyn/core/memory.h"
#include "neurodyn/core/params.h"
#include "neurodyn/core/recognizer.h"
#include "neurodyn/core/scene.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  neurodyn::Params p;
  try {
    p = neurodyn::parseParams(text, "fuzz.yaml");
  } catch (const neurodyn::Error&) {
    return 0;
  }
  try {
    (void)neurodyn::parseParams(neurodyn::toYaml(p), "fuzz.yaml written back");
  } catch (const neurodyn::Error&) {
    std::abort();  // what was accepted must read back
  }
  neurodyn::Memory memory(p);
  neurodyn::Recognizer recognizer(p);
  neurodyn::SceneTracker scene(p);
  return 0;
}
