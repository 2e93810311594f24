// coil_manifest: writes an evaluation manifest (split,image,label,x,y,angle) from COIL-100 views
// and, for the protocols that compose scenes, the scene images it names.
//
//   coil_manifest --coil DIR --objects 31-100 --protocol P --out DIR [--seed N]
//                 [--views-per-object K]
//
// Protocols (see usage()): clean2, clean4 (original files); placed, clutter, pairs, scaled,
// scene (composed scenes). All randomness comes from one std::mt19937 seeded with --seed and passed by reference,
// so the same command writes the same files.
#include "coil_manifest.h"

namespace neurodyn::coil_manifest {

namespace {

const char* usage() {
  return "usage: coil_manifest --coil DIR --objects LIST --protocol P --out DIR [--seed N]\n"
         "                     [--views-per-object K]\n"
         "  --coil DIR    COIL-100 folder with objN__A.png, A = 0,5,...,355\n"
         "  --objects     range and list of objects, e.g. 31-100 or 31,35,40-45\n"
         "  --protocol    clean2   learn views 0,180; test the 70 other original views\n"
         "                clean4   learn views 0,90,180,270; test the 68 other views\n"
         "                placed   learn view 0 centred on 256x256 black; test views 0,5,355\n"
         "                         turned -40,0,+40 deg at random places\n"
         "                clutter  as placed, on textured backgrounds beside a procedural\n"
         "                         distractor\n"
         "                pairs    as placed's learning; test two touching objects on 384x256\n"
         "                scaled   as placed's learning; test view 0 at 0.7, 0.85, 1.2 and 1.4\n"
         "                         times its size, moved up to 24 px and turned up to 40 deg,\n"
         "                         on 320x320 black (the manifest's scale column)\n"
         "                scene    as placed's learning; test four objects apart, moved and turned,\n"
         "                         on a 384x384 texture (each object in K scenes, default 2)\n"
         "  --out DIR     writes DIR/manifest.csv (and DIR/images/ for composed scenes)\n"
         "  --seed N      seed of the one random generator (default 1)\n"
         "  --views-per-object K  at most K test views per object: evenly spread for\n"
         "                clean2/4, the first K of views 0,5,355 for placed/clutter, the first K\n"
         "                of the 2 arrangements for pairs, the first K of the 4 sizes for\n"
         "                scaled, K scenes per object for scene; default all\n";
}

}  // namespace

const ProtocolInfo* findProtocol(const std::string& name) {
  static const ProtocolInfo kProtocols[] = {
      {"clean2", clean2Protocol, false, 1}, {"clean4", clean4Protocol, false, 1},
      {"placed", placedProtocol, true, 1},  {"clutter", clutterProtocol, true, 1},
      {"pairs", pairsProtocol, true, 2},    {"scaled", scaledProtocol, true, 1},
      {"scene", inventoryProtocol, true, 4},
  };
  for (const ProtocolInfo& p : kProtocols)
    if (name == p.name) return &p;
  return nullptr;
}

// -------------------------------------------------------------------------------------------------
// Command line and output
// -------------------------------------------------------------------------------------------------

int parseInt(const std::string& s, const std::string& what) {
  std::size_t used = 0;
  long v = 0;
  try {
    v = std::stol(s, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (s.empty() || used != s.size() || v < 0 || v > 0x7fffffffL)
    throw UsageError("bad " + what + " '" + s + "' (a non-negative integer)");
  return static_cast<int>(v);
}

/// "31-100", "31,35,40-45": sorted, duplicates merged.
std::vector<int> parseObjects(const std::string& spec) {
  std::vector<int> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = spec.find(',', start);
    const std::string item = spec.substr(start, comma == std::string::npos ? std::string::npos
                                                                            : comma - start);
    const std::string bad = "bad --objects '" + spec + "' at '" + item + "' ";
    const std::size_t dash = item.find('-');
    int a = 0, b = 0;
    try {
      a = parseInt(item.substr(0, dash), "object");
      b = dash == std::string::npos ? a : parseInt(item.substr(dash + 1), "object");
    } catch (const UsageError&) {
      throw UsageError(bad + "(a number N or a range A-B, comma-separated)");
    }
    if (b < a) throw UsageError(bad + "(a range A-B needs A <= B)");
    if (a < 1 || b > kCoilObjects)
      throw UsageError(bad + "(COIL-100 objects are 1-" + std::to_string(kCoilObjects) + ")");
    for (int n = a; n <= b; ++n) out.push_back(n);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

const ProtocolInfo* parseProtocol(const std::string& name) {
  if (const ProtocolInfo* p = findProtocol(name)) return p;
  throw UsageError("unknown protocol '" + name + "' (clean2, clean4, placed, clutter, pairs, scaled, scene)");
}

/// Every view of every requested object must be in the folder; names the objects that are not.
void checkObjectsPresent(const Options& opt) {
  std::vector<int> missing;
  std::string first_missing;
  for (int obj : opt.objects)
    for (int v : allViews())
      if (!fs::is_regular_file(coilFile(opt.coil, obj, v))) {
        if (first_missing.empty()) first_missing = coilFile(opt.coil, obj, v).string();
        missing.push_back(obj);
        break;
      }
  if (!missing.empty())
    throw UsageError("objects " + formatObjects(missing) + " missing in " + opt.coil.string() +
                     " (no " + first_missing + ")");
}

/// Returns false after printing the usage for --help.
bool parseArgs(int argc, char** argv, Options& opt) {
  std::string objects, protocol;
  bool have_coil = false, have_out = false;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (flag == "--help" || flag == "-h") {
      std::cout << usage();
      return false;
    }
    if (flag != "--coil" && flag != "--objects" && flag != "--protocol" && flag != "--out" &&
        flag != "--seed" && flag != "--views-per-object")
      throw UsageError("unknown argument '" + flag + "' (see --help)");
    if (i + 1 >= argc) throw UsageError(flag + " needs a value");
    const std::string value = argv[++i];
    if (flag == "--coil") { opt.coil = value; have_coil = true; }
    else if (flag == "--objects") objects = value;
    else if (flag == "--protocol") protocol = value;
    else if (flag == "--out") { opt.out = value; have_out = true; }
    else if (flag == "--seed") {
      std::size_t used = 0;
      unsigned long long s = 0;
      try { s = std::stoull(value, &used); } catch (const std::exception&) { used = 0; }
      if (value.empty() || value[0] == '-' || used != value.size() || s > 0xffffffffULL)
        throw UsageError("bad --seed '" + value + "' (an integer 0..4294967295)");
      opt.seed = static_cast<std::uint32_t>(s);
    } else {
      opt.views_per_object = parseInt(value, "--views-per-object");
      if (opt.views_per_object < 1) throw UsageError("--views-per-object must be at least 1");
    }
  }
  if (!have_coil) throw UsageError("missing --coil (see --help)");
  if (objects.empty()) throw UsageError("missing --objects (see --help)");
  if (protocol.empty()) throw UsageError("missing --protocol (see --help)");
  if (!have_out) throw UsageError("missing --out (see --help)");
  opt.protocol = parseProtocol(protocol);
  opt.objects = parseObjects(objects);
  if (static_cast<int>(opt.objects.size()) < opt.protocol->min_objects)
    throw UsageError("protocol " + protocol + " needs at least two objects");
  if (!fs::is_directory(opt.coil)) throw UsageError("no COIL folder " + opt.coil.string());
  checkObjectsPresent(opt);
  return true;
}

std::string number(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.2f", v + 0.0);  // + 0.0 turns -0 into 0
  std::string s = buf;
  return s == "-0.00" ? "0.00" : s;
}

void writeManifest(const fs::path& file, const Result& res) {
  std::ofstream out(file);
  if (!out) throw Error("cannot write " + file.string());
  out << "split,image,label,x,y,angle" << (res.with_scale ? ",scale" : "") << "\n";
  for (const auto* rows : {&res.train, &res.test})
    for (const Row& r : *rows) {
      out << (r.train ? "train" : "test") << ',' << csvField(r.image) << ',' << csvField(r.label)
          << ',' << number(r.centre.x) << ',' << number(r.centre.y) << ',' << number(r.angle);
      if (res.with_scale) out << ',' << number(r.scale);
      out << '\n';
    }
  out.close();
  if (!out) throw Error("cannot write " + file.string());
}

int run(int argc, char** argv) {
  Options opt;
  if (!parseArgs(argc, argv, opt)) return 0;
  const bool composes = opt.protocol->composes;
  try {
    fs::create_directories(composes ? opt.out / "images" : opt.out);
  } catch (const fs::filesystem_error& e) {
    throw UsageError("cannot create " + opt.out.string() + ": " + e.code().message());
  }
  std::mt19937 rng(opt.seed);
  const Result res = opt.protocol->make(opt, rng);
  const fs::path manifest = opt.out / "manifest.csv";
  writeManifest(manifest, res);
  if (res.distractor_far + res.distractor_overlaps > 0)
    std::cerr << "coil_manifest: note: distractor not next to the target in " << res.distractor_far
              << " tests, overlapping it (under the target) in " << res.distractor_overlaps << "\n";
  if (res.scaled_clipped > 0)
    std::cerr << "coil_manifest: note: " << res.scaled_clipped
              << " scaled tests run over the canvas edge\n";
  if (res.pairs_shifted + res.pairs_without_contact > 0)
    std::cerr << "coil_manifest: note: " << res.pairs_shifted
              << " pair scenes shifted left to fit, " << res.pairs_without_contact
              << " without contact\n";
  std::cout << opt.protocol->name << ": objects " << formatObjects(opt.objects) << " ("
            << opt.objects.size() << "), " << res.train.size() << " train rows, " << res.test.size()
            << " test rows, " << manifest.string() << "\n";
  return 0;
}

}  // namespace neurodyn::coil_manifest

int main(int argc, char** argv) {
  try {
    return neurodyn::coil_manifest::run(argc, argv);
  } catch (const neurodyn::coil_manifest::UsageError& e) {
    std::cerr << "coil_manifest: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "coil_manifest: " << e.what() << "\n";
    return 1;
  }
}
