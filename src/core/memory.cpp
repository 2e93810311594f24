#include "neurodyn/core/memory.h"
#include "neurodyn/core/symmetry.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>

#include "neurodyn/core/error.h"
#include "neurodyn/core/receptive_field.h"
#include "neurodyn/core/shape.h"

namespace neurodyn {

namespace {

// File layout, version 1, little-endian:
//   "NDYNMEM\0" | u32 version | u64 payload bytes | payload | u32 crc32(everything before it)
// payload: layout (u32 hue_bins, orientation_bins, shape_cells, grid_step, downsample; u32 extents,
//          f64 rf_sigma per extent)
//          u32 views, then per view: u32 label bytes, label, f64 cx, cy, angle,
//          f32 histograms ((hue_bins + 3 * orientation_bins) * extents), f32 shape (shape_cells^2)
// version 2 adds per view: i32 symmetry, f64 height, u32 has_extent, [f32 extent (shape_cells^2)]
// version 3 adds per view: u32 has_layout, [f32 Y, Cr, Cb layout (3 * shape_cells^2)]
constexpr char kMagic[8] = {'N', 'D', 'Y', 'N', 'M', 'E', 'M', '\0'};
constexpr std::size_t kHeaderBytes = 8 + 4 + 8;
constexpr std::uint32_t kMaxLabelBytes = 4096;
constexpr std::uint32_t kMaxViews = 10000000;
constexpr std::uint32_t kMaxExtents = 8;

static_assert(sizeof(float) == 4 && sizeof(double) == 8, "IEEE types expected");

class Writer {
public:
  template <typename T>
  void put(T v) {
    const char* p = reinterpret_cast<const char*>(&v);
    buf.insert(buf.end(), p, p + sizeof(T));
  }
  void bytes(const void* p, std::size_t n) {
    const char* c = static_cast<const char*>(p);
    buf.insert(buf.end(), c, c + n);
  }
  std::vector<char> buf;
};

class Reader {
public:
  Reader(const std::vector<char>& b, std::size_t begin, std::size_t end, const std::string& path)
      : buf_(b), pos_(begin), end_(end), path_(path) {}
  template <typename T>
  T get(const char* what) {
    need(sizeof(T), what);
    T v;
    std::memcpy(&v, buf_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  void bytes(void* dst, std::size_t n, const char* what) {
    need(n, what);
    std::memcpy(dst, buf_.data() + pos_, n);
    pos_ += n;
  }
  bool atEnd() const { return pos_ == end_; }
  std::size_t remaining() const { return end_ - pos_; }

private:
  void need(std::size_t n, const char* what) {
    if (end_ - pos_ < n) throw Error(path_ + ": memory file ends inside " + what);
  }
  const std::vector<char>& buf_;
  std::size_t pos_, end_;
  std::string path_;
};

std::uint32_t crc(const char* p, std::size_t n) {
  return static_cast<std::uint32_t>(
      crc32(crc32(0L, Z_NULL, 0), reinterpret_cast<const Bytef*>(p), static_cast<uInt>(n)));
}

std::string errnoText() { return std::strerror(errno); }

void writeAll(int fd, const char* p, std::size_t n, const std::string& tmp) {
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      throw Error(tmp + ": cannot write memory file: " + errnoText());
    }
    p += w;
    n -= static_cast<std::size_t>(w);
  }
}

std::string dirOf(const std::string& path) {
  const auto slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

/// Removes "<path>.tmp.<pid>" files that a save killed before its rename left behind (kill -9, power
/// loss), so that they do not pile up in the memory folder: only those whose process is gone.
void removeStaleTemporaries(const std::string& path) {
  namespace fs = std::filesystem;
  const std::string prefix = fs::path(path).filename().string() + ".tmp.";
  std::error_code ec;
  for (fs::directory_iterator it(dirOf(path), ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string digits = name.substr(prefix.size());
    if (digits.empty() || digits.size() > 9 || digits.find_first_not_of("0123456789") != std::string::npos)
      continue;
    const pid_t pid = static_cast<pid_t>(std::stol(digits));
    if (pid == ::getpid() || ::kill(pid, 0) == 0 || errno != ESRCH) continue;
    std::error_code ignored;
    fs::remove(it->path(), ignored);
  }
}

}  // namespace

MemoryLayout MemoryLayout::of(const Params& p) {
  MemoryLayout l;
  l.hue_bins = p.histograms.hue_bins;
  l.orientation_bins = p.histograms.orientation_bins;
  l.shape_cells = p.histograms.shape_cells;
  l.grid_step = p.histograms.grid_step;
  l.downsample = p.features.downsample;
  l.rf_sigmas = p.histograms.rf_sigmas;
  return l;
}

bool MemoryLayout::operator==(const MemoryLayout& o) const { return difference(o).empty(); }

std::string MemoryLayout::difference(const MemoryLayout& o) const {
  std::ostringstream s;
  auto cmp = [&s](const char* name, double a, double b) {
    if (s.tellp() == 0 && a != b) s << name << " " << a << " (file) vs " << b << " (parameters)";
  };
  cmp("hue_bins", hue_bins, o.hue_bins);
  cmp("orientation_bins", orientation_bins, o.orientation_bins);
  cmp("shape_cells", shape_cells, o.shape_cells);
  cmp("grid_step", grid_step, o.grid_step);
  cmp("downsample", downsample, o.downsample);
  if (s.tellp() == 0 && rf_sigmas != o.rf_sigmas) {
    s << "rf_sigmas";
    for (const auto* v : {&rf_sigmas, &o.rf_sigmas}) {
      s << (v == &rf_sigmas ? " [" : " (file) vs [");
      for (std::size_t i = 0; i < v->size(); ++i) s << (i ? ", " : "") << (*v)[i];
      s << "]";
    }
    s << " (parameters)";
  }
  return s.str();
}

View extractView(const FeatureMaps& maps, const std::string& label, cv::Point2d centre_px,
                 double angle_deg, const HistogramParams& p) {
  View v;
  v.label = label;
  v.centre = centre_px;
  v.angle_deg = angle_deg;
  const cv::Point2d c = maps.toMap(centre_px);
  for (int ch = 0; ch < kHistogramChannels; ++ch)
    v.hist[ch] = receptiveFieldHistograms(maps.channel(ch), ch, c, p);
  v.shape = shapeTemplate(maps.shape, c, p.grid_step, p.shape_cells);
  if (p.extent_threshold > 0) v.extent = objectExtent(v.shape, p.extent_threshold, p.extent_margin_cells);
  if (!maps.intensity[0].empty()) v.layout = colourLayout(maps.intensity, c, p.grid_step, p.shape_cells);
  return v;
}

Memory::Memory(const Params& params) : params_(params), layout_(MemoryLayout::of(params)) {
  validate(params_);
}

namespace {
// What learning needs of its arguments, checked before any work (the image's size: `image`).
void checkLearn(const std::string& label, cv::Point2d c, double angle_deg, cv::Size image) {
  if (label.empty()) throw Error("learn: the label is empty");
  if (!std::isfinite(c.x) || !std::isfinite(c.y) || !std::isfinite(angle_deg))
    throw Error("learn: the centre and angle must be finite numbers");
  if (c.x < 0 || c.y < 0 || c.x > image.width - 1 || c.y > image.height - 1)
    throw Error("learn: the centre (" + std::to_string(c.x) + ", " + std::to_string(c.y) + ") lies outside the " +
                std::to_string(image.width) + " x " + std::to_string(image.height) + " image");
}
}  // namespace

const View& Memory::learn(const cv::Mat& image, const std::string& label, cv::Point2d centre_px,
                          double angle_deg, int symmetry, double height_m) {
  if (image.empty()) throw Error("learn: the image is empty");
  checkLearn(label, centre_px, angle_deg, image.size());
  return learn(computeFeatures(image, params_.features), label, centre_px, angle_deg, symmetry, height_m);
}

const View& Memory::learn(const FeatureMaps& maps, const std::string& label, cv::Point2d centre_px,
                          double angle_deg, int symmetry, double height_m) {
  if (maps.hue.empty() && maps.orientation[0].empty()) throw Error("learn: the feature maps are empty");
  checkLearn(label, centre_px, angle_deg, maps.input_size);
  View view = extractView(maps, label, centre_px, angle_deg, params_.histograms);
  view.symmetry = symmetry;
  view.height_m = height_m;
  return add(std::move(view));  // add() checks the symmetry order and the height
}

void Memory::setHeight(std::size_t index, double height_m) {
  if (index >= views_.size()) throw Error("memory: no view " + std::to_string(index));
  if (std::isinf(height_m)) throw Error("memory: a view's height must be finite or NaN");
  views_[index].height_m = height_m;
  ++revision_;
}

const View& Memory::add(View v) {
  if (v.label.empty()) throw Error("memory: a view needs a label");
  if (v.label.size() > kMaxLabelBytes) throw Error("memory: label longer than 4096 bytes");
  for (int c = 0; c < kHistogramChannels; ++c)
    if (static_cast<int>(v.hist[c].size()) != channelBins(c, params_.histograms))
      throw Error("memory: view '" + v.label + "' has " + std::to_string(v.hist[c].size()) +
                  " bins in channel " + channelName(c) + ", this memory uses " +
                  std::to_string(channelBins(c, params_.histograms)));
  const int k = params_.histograms.shape_cells;
  if (v.shape.rows != k || v.shape.cols != k)
    throw Error("memory: view '" + v.label + "' has a shape template of another size");
  if (v.symmetry < 0 || v.symmetry > kMaxSymmetryOrder)
    throw Error("memory: view '" + v.label + "' has a symmetry order outside 0.." + std::to_string(kMaxSymmetryOrder));
  if (std::isinf(v.height_m)) throw Error("memory: view '" + v.label + "' has an infinite height");
  if (!v.extent.empty() && (v.extent.rows != k || v.extent.cols != k))
    throw Error("memory: view '" + v.label + "' has an extent of another size than its shape template");
  if (v.hasLayout())
    for (const cv::Mat1f& m : v.layout) {
      if (m.rows != k || m.cols != k)
        throw Error("memory: view '" + v.label + "' has a colour layout of another size than its shape template");
      for (float x : m)
        if (!(x >= 0.0f && x <= 1.0f)) throw Error("memory: view '" + v.label + "' has a colour layout value outside [0, 1]");
    }
  views_.push_back(std::move(v));
  ++revision_;
  return views_.back();
}

std::size_t Memory::forget(const std::string& label) {
  const auto before = views_.size();
  views_.erase(std::remove_if(views_.begin(), views_.end(),
                              [&label](const View& v) { return v.label == label; }),
               views_.end());
  if (views_.size() != before) ++revision_;
  return before - views_.size();
}

void Memory::clear() {
  views_.clear();
  ++revision_;
}

std::vector<std::string> Memory::labels() const {
  std::set<std::string> s;
  for (const auto& v : views_) s.insert(v.label);
  return {s.begin(), s.end()};
}

void Memory::save(const std::string& path) const {
  Writer payload;
  payload.put<std::uint32_t>(layout_.hue_bins);
  payload.put<std::uint32_t>(layout_.orientation_bins);
  payload.put<std::uint32_t>(layout_.shape_cells);
  payload.put<std::uint32_t>(layout_.grid_step);
  payload.put<std::uint32_t>(layout_.downsample);
  payload.put<std::uint32_t>(static_cast<std::uint32_t>(layout_.rf_sigmas.size()));
  for (double s : layout_.rf_sigmas) payload.put<double>(s);
  payload.put<std::uint32_t>(static_cast<std::uint32_t>(views_.size()));
  for (const auto& v : views_) {
    payload.put<std::uint32_t>(static_cast<std::uint32_t>(v.label.size()));
    payload.bytes(v.label.data(), v.label.size());
    payload.put<double>(v.centre.x);
    payload.put<double>(v.centre.y);
    payload.put<double>(v.angle_deg);
    for (const auto& h : v.hist) payload.bytes(h.data(), h.size() * sizeof(float));
    cv::Mat1f s = v.shape.isContinuous() ? v.shape : v.shape.clone();
    payload.bytes(s.ptr<float>(), s.total() * sizeof(float));
    payload.put<std::int32_t>(v.symmetry);
    payload.put<double>(v.height_m);
    payload.put<std::uint32_t>(v.extent.empty() ? 0u : 1u);
    if (!v.extent.empty()) {
      cv::Mat1f e = v.extent.isContinuous() ? v.extent : v.extent.clone();
      payload.bytes(e.ptr<float>(), e.total() * sizeof(float));
    }
    payload.put<std::uint32_t>(v.hasLayout() ? 1u : 0u);
    if (v.hasLayout())
      for (const cv::Mat1f& m : v.layout) {
        cv::Mat1f e = m.isContinuous() ? m : m.clone();
        payload.bytes(e.ptr<float>(), e.total() * sizeof(float));
      }
  }
  Writer file;
  file.bytes(kMagic, sizeof kMagic);
  file.put<std::uint32_t>(kFileVersion);
  file.put<std::uint64_t>(payload.buf.size());
  file.bytes(payload.buf.data(), payload.buf.size());
  file.put<std::uint32_t>(crc(file.buf.data(), file.buf.size()));

  removeStaleTemporaries(path);
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw Error(path + ": cannot save memory: " + errnoText());
  try {
    writeAll(fd, file.buf.data(), file.buf.size(), tmp);
    if (::fsync(fd) != 0) throw Error(tmp + ": cannot sync memory file: " + errnoText());
  } catch (...) {
    ::close(fd);
    ::unlink(tmp.c_str());
    throw;
  }
  if (::close(fd) != 0) {
    ::unlink(tmp.c_str());
    throw Error(tmp + ": cannot close memory file: " + errnoText());
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = errnoText();
    ::unlink(tmp.c_str());
    throw Error(path + ": cannot replace memory file: " + why);
  }
  // Make the rename itself durable.
  const int dfd = ::open(dirOf(path).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

void Memory::load(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open memory file: " + errnoText());
  std::vector<char> buf((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw Error(path + ": cannot read memory file");
  loadBytes(buf, path);
}

void Memory::loadBytes(const std::vector<char>& buf, const std::string& path) {
  if (buf.size() < sizeof kMagic || std::memcmp(buf.data(), kMagic, sizeof kMagic) != 0)
    throw Error(path + ": not a neurodyn memory file (wrong magic bytes)");
  if (buf.size() < kHeaderBytes + 4)
    throw Error(path + ": memory file truncated (" + std::to_string(buf.size()) + " bytes)");
  std::uint32_t version;
  std::uint64_t payload_bytes;
  std::memcpy(&version, buf.data() + 8, 4);
  std::memcpy(&payload_bytes, buf.data() + 12, 8);
  const std::uint64_t expected = kHeaderBytes + payload_bytes + 4;
  if (payload_bytes > buf.size() || buf.size() != expected) {
    if (buf.size() < expected)
      throw Error(path + ": memory file truncated (" + std::to_string(buf.size()) +
                  " bytes, its header announces " + std::to_string(expected) + ")");
    throw Error(path + ": memory file has " + std::to_string(buf.size()) +
                " bytes, its header announces " + std::to_string(expected) + " (corrupt)");
  }
  std::uint32_t stored;
  std::memcpy(&stored, buf.data() + buf.size() - 4, 4);
  if (stored != crc(buf.data(), buf.size() - 4))
    throw Error(path + ": memory file checksum mismatch (the file is corrupt)");
  if (version < 1 || version > kFileVersion)
    throw Error(path + ": memory file version " + std::to_string(version) +
                " is not supported (this build reads version " + std::to_string(kFileVersion) + ")");

  Reader r(buf, kHeaderBytes, buf.size() - 4, path);
  MemoryLayout l;
  l.hue_bins = static_cast<int>(r.get<std::uint32_t>("the layout"));
  l.orientation_bins = static_cast<int>(r.get<std::uint32_t>("the layout"));
  l.shape_cells = static_cast<int>(r.get<std::uint32_t>("the layout"));
  l.grid_step = static_cast<int>(r.get<std::uint32_t>("the layout"));
  l.downsample = static_cast<int>(r.get<std::uint32_t>("the layout"));
  const std::uint32_t extents = r.get<std::uint32_t>("the layout");
  if (extents == 0 || extents > kMaxExtents) throw Error(path + ": memory file has a bad number of extents");
  for (std::uint32_t i = 0; i < extents; ++i) l.rf_sigmas.push_back(r.get<double>("the layout"));
  const std::string diff = l.difference(layout_);
  if (!diff.empty())
    throw Error(path + ": memory was learned with other feature parameters: " + diff);
  const std::uint32_t count = r.get<std::uint32_t>("the view count");
  if (count > kMaxViews) throw Error(path + ": memory file announces too many views");
  std::vector<View> views;
  // Each view takes at least its label's length, one byte of label, its centre and angle: a count the
  // payload cannot hold must not reserve room for it (8 million announced views asked for 3 GB).
  constexpr std::size_t kMinViewBytes = 4 + 1 + 3 * sizeof(double);
  views.reserve(std::min<std::size_t>(count, r.remaining() / kMinViewBytes));
  for (std::uint32_t i = 0; i < count; ++i) {
    View v;
    const std::uint32_t n = r.get<std::uint32_t>("a label");
    if (n == 0 || n > kMaxLabelBytes) throw Error(path + ": memory file has a bad label length");
    v.label.resize(n);
    r.bytes(&v.label[0], n, "a label");
    v.centre.x = r.get<double>("a view");
    v.centre.y = r.get<double>("a view");
    v.angle_deg = r.get<double>("a view");
    for (int c = 0; c < kHistogramChannels; ++c) {
      v.hist[c].resize((c == kHue ? l.hue_bins : l.orientation_bins) * l.rf_sigmas.size());
      r.bytes(v.hist[c].data(), v.hist[c].size() * sizeof(float), "a histogram");
    }
    v.shape.create(l.shape_cells, l.shape_cells);
    r.bytes(v.shape.ptr<float>(), v.shape.total() * sizeof(float), "a shape template");
    if (version >= 2) {
      v.symmetry = r.get<std::int32_t>("a view's symmetry");
      if (v.symmetry < 0 || v.symmetry > kMaxSymmetryOrder) throw Error(path + ": memory file has a bad symmetry order");
      v.height_m = r.get<double>("a view's height");
      if (std::isinf(v.height_m)) throw Error(path + ": memory file has an infinite height");
      const std::uint32_t has_extent = r.get<std::uint32_t>("a view's extent");
      if (has_extent > 1) throw Error(path + ": memory file has a bad extent flag");
      if (has_extent) {
        v.extent.create(l.shape_cells, l.shape_cells);
        r.bytes(v.extent.ptr<float>(), v.extent.total() * sizeof(float), "an extent");
        for (float x : v.extent)
          if (!(x >= 0.0f && x <= 1.0f)) throw Error(path + ": memory file has an extent weight outside [0, 1]");
      }
    }
    if (version >= 3) {
      const std::uint32_t has_layout = r.get<std::uint32_t>("a view's colour layout");
      if (has_layout > 1) throw Error(path + ": memory file has a bad colour layout flag");
      if (has_layout)
        for (cv::Mat1f& m : v.layout) {
          m.create(l.shape_cells, l.shape_cells);
          r.bytes(m.ptr<float>(), m.total() * sizeof(float), "a colour layout");
          for (float x : m)
            if (!(x >= 0.0f && x <= 1.0f)) throw Error(path + ": memory file has a colour layout value outside [0, 1]");
        }
    }
    views.push_back(std::move(v));
  }
  if (!r.atEnd()) throw Error(path + ": memory file has bytes after its last view (corrupt)");
  views_ = std::move(views);
  ++revision_;
}

}  // namespace neurodyn
