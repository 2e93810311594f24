// libFuzzer target: the evaluation manifest reader (parseManifest, the body of readManifest), and
// the CSV field writer against the reader: a field written by csvField reads back as itself.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "neurodyn/core/error.h"
#include "neurodyn/core/manifest.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const neurodyn::Manifest m = neurodyn::parseManifest(text, "fuzz/manifest.csv");
    (void)m.train();
    (void)m.tests();
  } catch (const neurodyn::Error&) {
  }
  const auto back = neurodyn::splitCsvLine(neurodyn::csvField(text));
  if (back.size() != 1 || back[0] != text) std::abort();  // csvField and splitCsvLine disagree
  return 0;
}
