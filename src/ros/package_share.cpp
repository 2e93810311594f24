#include "neurodyn/ros/package_share.h"

#include <filesystem>
#include <system_error>

#include <ros/package.h>

#include "neurodyn/core/error.h"

namespace neurodyn {

std::string packageShare() {
  const std::string found = ros::package::getPath("neurodyn");
  if (!found.empty()) return found;
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path share = exe.parent_path().parent_path().parent_path() / "share" / "neurodyn";
    if (fs::exists(share / "package.xml", ec)) return share.string();
  }
  throw Error("cannot find the package neurodyn (its config/ and urdf/): source the setup.bash of "
              "its install or devel space, or name the files with --catalogue and --urdf");
}

}  // namespace neurodyn
