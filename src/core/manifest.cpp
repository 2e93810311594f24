#include "neurodyn/core/manifest.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include "neurodyn/core/error.h"
#include "neurodyn/core/symmetry.h"

namespace neurodyn {

namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

double number(const std::string& s, const std::string& where, const char* name) {
  const std::string t = trim(s);
  if (t.empty()) throw Error(where + ": " + name + " is empty");
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(t.c_str(), &end);
  if (end != t.c_str() + t.size() || errno == ERANGE || !std::isfinite(v))
    throw Error(where + ": " + name + " '" + t + "' is not a finite number");
  return v;
}

// A whole number in 0..kMaxSymmetryOrder.
int symmetryOrder(const std::string& t, const std::string& where) {
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(t.c_str(), &end, 10);
  if (end != t.c_str() + t.size() || errno == ERANGE || v < 0 || v > kMaxSymmetryOrder)
    throw Error(where + ": symmetry '" + t + "' is not a whole number in 0.." +
                std::to_string(kMaxSymmetryOrder) + " (0: any angle, 1: none, n: alike every 360/n deg)");
  return static_cast<int>(v);
}

const std::vector<std::string> kColumns = {"split", "image", "label", "x", "y", "angle", "scale", "symmetry"};
constexpr std::size_t kRequiredColumns = 6;
const char* kHeaderForm =
    "'split,image,label,x,y,angle', optionally followed by ',scale' and then ',symmetry'";

std::string folderOf(const std::string& file) {
  const auto slash = file.find_last_of('/');
  return slash == std::string::npos ? std::string(".") : file.substr(0, slash);
}

}  // namespace

std::vector<std::string> splitCsvLine(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char ch = line[i];
    if (quoted) {
      if (ch == '"') {
        if (i + 1 < line.size() && line[i + 1] == '"') {
          cur += '"';
          ++i;
        } else {
          quoted = false;
        }
      } else {
        cur += ch;
      }
    } else if (ch == '"') {
      quoted = true;
    } else if (ch == ',') {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += ch;
    }
  }
  if (quoted) throw Error("unterminated quote");
  out.push_back(cur);
  return out;
}

std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

Manifest parseManifest(const std::string& text, const std::string& file) {
  Manifest m;
  m.file = file;
  const std::string folder = folderOf(file);
  std::istringstream in(text);
  std::string line;
  int n = 0;
  bool header = false, seen_train = false;
  std::map<std::string, std::pair<int, int>> symmetry_of;  // label -> (order, first line)
  while (std::getline(in, line)) {
    ++n;
    const std::string where = file + ":" + std::to_string(n);
    if (trim(line).empty()) continue;
    std::vector<std::string> f;
    try {
      f = splitCsvLine(line);
    } catch (const Error& e) {
      throw Error(where + ": " + e.what());
    }
    for (auto& s : f) s = trim(s);
    if (!header) {
      const bool ok = f.size() >= kRequiredColumns && f.size() <= kColumns.size() &&
                      std::equal(f.begin(), f.end(), kColumns.begin());
      if (!ok) throw Error(where + ": the header must be " + kHeaderForm);
      m.columns = static_cast<int>(f.size());
      header = true;
      continue;
    }
    if (f.size() != static_cast<std::size_t>(m.columns))
      throw Error(where + ": expected " + std::to_string(m.columns) + " fields, found " +
                  std::to_string(f.size()) + (m.columns > 6 ? " (as many as the header's columns)" : ""));
    ManifestRow r;
    r.line = n;
    if (f[0] == "train")
      r.split = Split::kTrain;
    else if (f[0] == "test")
      r.split = Split::kTest;
    else
      throw Error(where + ": unknown split '" + f[0] + "' (train or test)");
    if (f[1].empty()) throw Error(where + ": the image is empty");
    if (f[2].empty()) throw Error(where + ": the label is empty");
    r.image = f[1];
    r.path = f[1][0] == '/' ? f[1] : folder + "/" + f[1];
    r.label = f[2];
    r.x = number(f[3], where, "x");
    r.y = number(f[4], where, "y");
    r.angle = number(f[5], where, "angle");
    if (f.size() > 6 && !f[6].empty()) {
      r.scale = number(f[6], where, "scale");
      if (!(r.scale > 0)) throw Error(where + ": scale '" + f[6] + "' must be positive (a size ratio)");
      if (r.split == Split::kTrain && r.scale != 1.0)
        throw Error(where + ": a train row's scale must be 1 (test scales are relative to the learned "
                            "view), found '" + f[6] + "'");
    }
    if (f.size() > 7 && !f[7].empty()) r.symmetry = symmetryOrder(f[7], where);
    const auto sym = symmetry_of.emplace(r.label, std::make_pair(r.symmetry, n));
    if (sym.first->second.first != r.symmetry)
      throw Error(where + ": '" + r.label + "' has symmetry " + std::to_string(r.symmetry) +
                  " here but " + std::to_string(sym.first->second.first) + " on line " +
                  std::to_string(sym.first->second.second) + " (one value per object)");
    if (r.split == Split::kTrain) seen_train = true;
    if (r.split == Split::kTest && !seen_train)
      throw Error(where + ": a test row before any train row: nothing has been learned yet");
    m.rows.push_back(std::move(r));
  }
  if (!header) throw Error(file + ": empty manifest (no header " + kHeaderForm + ")");
  return m;
}

Manifest readManifest(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw Error(file + ": cannot open manifest: " + std::strerror(errno));
  std::stringstream ss;
  ss << in.rdbuf();
  return parseManifest(ss.str(), file);
}

std::vector<ManifestRow> Manifest::train() const {
  std::vector<ManifestRow> out;
  for (const auto& r : rows)
    if (r.split == Split::kTrain) out.push_back(r);
  return out;
}

std::vector<TestCase> Manifest::tests() const {
  std::vector<TestCase> out;
  std::map<std::string, std::size_t> index;
  for (const auto& r : rows) {
    if (r.split != Split::kTest) continue;
    auto it = index.find(r.path);
    if (it == index.end()) {
      index[r.path] = out.size();
      out.push_back(TestCase{r.path, {r}, r.line});
    } else {
      out[it->second].answers.push_back(r);
    }
  }
  return out;
}

}  // namespace neurodyn
