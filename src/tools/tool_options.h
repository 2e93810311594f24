// The command-line tools' options ("--flag value" pairs, -h or --help for the usage) and their JSON
// figures.
#pragma once
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <string>

#include "neurodyn/core/error.h"

namespace neurodyn::tools {

/// Calls set(flag, value) for each "--flag value" pair of argv[1..], in order; -h or --help prints
/// `usage` and exits with status 0; a flag without a value throws neurodyn::Error. `set` throws for
/// a flag it does not know.
template <class Set>
void forEachOption(int argc, char** argv, const std::string& usage, Set set) {
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (flag == "-h" || flag == "--help") {
      std::cout << usage;
      std::exit(0);
    }
    if (i + 1 >= argc) throw Error("option " + flag + " needs a value (or is unknown)");
    set(flag, std::string(argv[++i]));
  }
}

/// A figure for a JSON line: `v` with `precision` decimals, or null where it is not a number (a
/// median or mean of no tests).
inline std::string jsonNumber(double v, int precision = 4) {
  if (!std::isfinite(v)) return "null";
  std::ostringstream s;
  s.precision(precision);
  s << std::fixed << v;
  return s.str();
}

}  // namespace neurodyn::tools
