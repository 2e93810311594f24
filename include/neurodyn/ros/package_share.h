// The package's share folder, where the tools find config/, urdf/ and the scenarios.
#pragma once
#include <string>

namespace neurodyn {

/// The folder of package neurodyn that holds config/, launch/ and urdf/: rospack's answer (the
/// package on ROS_PACKAGE_PATH: <prefix>/share/neurodyn in an install space, the package's folder in
/// a devel space), else <prefix>/share/neurodyn beside the running executable's <prefix>/lib/neurodyn
/// when that holds package.xml (an installed tool run without setup.bash). Throws neurodyn::Error
/// saying what to source when neither is found.
std::string packageShare();

}  // namespace neurodyn
