#include "neurodyn/ros/memory_folder.h"

#include <ctime>
#include <filesystem>
#include <system_error>

#include "neurodyn/core/error.h"

namespace neurodyn {

namespace fs = std::filesystem;

std::string resolveInFolder(const std::string& folder, const std::string& name) {
  if (name.empty()) throw Error("empty file name");
  const fs::path rel(name);
  if (rel.is_absolute()) throw Error("'" + name + "': absolute paths are refused; give a name inside " + folder);
  for (const auto& part : rel)
    if (part == "..") throw Error("'" + name + "': '..' is refused; give a name inside " + folder);
  std::error_code ec;
  const fs::path root = fs::weakly_canonical(fs::absolute(folder), ec);
  if (ec) throw Error(folder + ": " + ec.message());
  const fs::path full = fs::weakly_canonical(root / rel, ec);
  if (ec) throw Error("'" + name + "': " + ec.message());
  // Inside means: the root is a leading sequence of the path's components, and the path is not the
  // root itself (a symbolic link inside the folder may point anywhere).
  auto r = root.begin(), f = full.begin();
  for (; r != root.end() && f != full.end(); ++r, ++f)
    if (*r != *f) break;
  if (r != root.end() || f == full.end() || full.filename().empty())
    throw Error("'" + name + "' resolves to " + full.string() + ", outside " + root.string());
  return full.string();
}

std::string setAside(const std::string& path) {
  const std::string aside = path + ".corrupt-" + std::to_string(static_cast<long long>(std::time(nullptr)));
  std::error_code ec;
  fs::rename(path, aside, ec);
  if (ec) throw Error("cannot move " + path + " aside to " + aside + ": " + ec.message());
  return aside;
}

}  // namespace neurodyn
