// neurodyn core: the evaluation manifest, CSV with the header `split,image,label,x,y,angle`,
// optionally followed by `,scale` and then `,symmetry`.
//
// A train row learns `label` from `image` centred at pixel (x, y) at in-plane angle `angle` [deg];
// a test row gives the expected label and pose. Test rows naming the same image are alternative right
// answers (either object of a touching pair). Image paths are relative to the manifest's folder
// unless absolute.
// `scale` (default 1): the object's size in a test image relative to its learned view [ratio, > 0];
// a train row's scale is 1, since the learned view is what sizes are measured against.
// `symmetry` (default 1): the object's turn-symmetry order n (include/neurodyn/core/symmetry.h):
// angles compare modulo 360 / n; 0: any angle is right; one value for every row of a label.
// An empty optional field takes its default.
#pragma once
#include <string>
#include <vector>

namespace neurodyn {

enum class Split { kTrain, kTest };

struct ManifestRow {
  int line = 0;           ///< 1-based line in the file
  Split split = Split::kTrain;
  std::string image;      ///< as written
  std::string path;       ///< resolved against the manifest's folder
  std::string label;
  double x = 0, y = 0;    ///< [px]
  double angle = 0;       ///< [deg, ccw as displayed]
  double scale = 1;       ///< size relative to the learned view [ratio]
  int symmetry = 1;       ///< turn-symmetry order: 1 none, n alike modulo 360 / n, 0 any angle
};

/// One test: an image and its alternative right answers, in the order of the manifest.
struct TestCase {
  std::string path;
  std::vector<ManifestRow> answers;
  int first_line = 0;
};

struct Manifest {
  std::string file;
  /// The header's columns: 6, 7 (with scale) or 8 (with scale and symmetry).
  int columns = 6;
  std::vector<ManifestRow> rows;
  /// Train rows, in order.
  std::vector<ManifestRow> train() const;
  /// Test rows grouped by image, in the order of each image's first row.
  std::vector<TestCase> tests() const;
};

/// Parses manifest text. Throws neurodyn::Error "FILE:LINE: what is wrong" for a wrong header, a row
/// with another number of fields than the header, an unknown split, an empty label or image, a number
/// that does not parse or is not finite, a scale that is not positive or a train row's scale other
/// than 1, a symmetry that is not a whole number in 0..360 or differs between rows of one label, and a
/// test row before any train row.
Manifest parseManifest(const std::string& text, const std::string& file);
Manifest readManifest(const std::string& file);

/// Splits one CSV line (double quotes protect commas; "" is a quote).
std::vector<std::string> splitCsvLine(const std::string& line);
/// Quotes a field for CSV output where needed.
std::string csvField(const std::string& s);

}  // namespace neurodyn
