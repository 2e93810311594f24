// neurodyn ROS edge: file names that a service caller gives, kept inside the node's memory folder.
// ROS-free, so that it is tested without a roscore.
#pragma once
#include <string>

namespace neurodyn {

/// The path of `name` inside `folder`. Throws neurodyn::Error for an empty or absolute name, a name
/// with a ".." component, or one that resolves (through symbolic links too) outside the folder.
std::string resolveInFolder(const std::string& folder, const std::string& name);

/// Moves a file that could not be read aside to "<path>.corrupt-<unix time>"; returns the new name.
/// Throws neurodyn::Error when the rename fails.
std::string setAside(const std::string& path);

}  // namespace neurodyn
