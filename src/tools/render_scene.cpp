// render_scene: one frame of a scenario as the robot's head camera sees it, for a look.
//
//   rosrun neurodyn render_scene --scenario NAME|FILE [--t SECONDS] --out FILE.png
//                                [--catalogue FILE] [--urdf FILE] [--width W --height H --f PX]
// Also writes FILE.png.ids.png (object ids, stretched) and FILE.png.depth.png (depth, mm / 4).
#include <cstdlib>
#include <iostream>
#include <string>

#include <opencv2/imgcodecs.hpp>

#include "neurodyn/core/error.h"
#include "neurodyn/ros/package_share.h"
#include "neurodyn/sim/renderer.h"
#include "neurodyn/sim/robot.h"
#include "neurodyn/sim/scenario.h"

using namespace neurodyn::sim;

int main(int argc, char** argv) {
  try {
    std::string scenario = "default", out, catalogue, urdf;  // default: the package's config/ and urdf/
    double t = 0;
    CameraIntrinsics k;
    for (int i = 1; i + 1 < argc; i += 2) {
      const std::string a = argv[i], v = argv[i + 1];
      if (a == "--scenario") scenario = v;
      else if (a == "--t") t = std::stod(v);
      else if (a == "--out") out = v;
      else if (a == "--catalogue") catalogue = v;
      else if (a == "--urdf") urdf = v;
      else if (a == "--width") k.width = std::stoi(v), k.cx = (k.width - 1) / 2.0;
      else if (a == "--height") k.height = std::stoi(v), k.cy = (k.height - 1) / 2.0;
      else if (a == "--f") k.fx = k.fy = std::stod(v);
      else throw neurodyn::Error("unknown option " + a);
    }
    if (out.empty()) throw neurodyn::Error("usage: render_scene --scenario NAME|FILE [--t S] --out FILE.png");
    if (scenario.find('/') == std::string::npos && scenario.find(".yaml") == std::string::npos)
      scenario = neurodyn::packageShare() + "/config/scenarios/" + scenario + ".yaml";
    if (catalogue.empty()) catalogue = neurodyn::packageShare() + "/config/objects.yaml";
    if (urdf.empty()) urdf = neurodyn::packageShare() + "/urdf/neurodyn_robot.urdf";
    const Catalogue cat = loadCatalogue(catalogue);
    const Scenario sc = loadScenario(scenario, cat);
    Robot robot = Robot::fromFile(urdf);
    robot.setBasePose(sc.workspace_T_base);
    if (sc.head_look_at) robot.lookAt(sc.look_at);
    else {
      robot.setPosition("head_pan_joint", sc.head_pan);
      robot.setPosition("head_tilt_joint", sc.head_tilt);
    }
    Renderer r(k);
    const Frame f = r.render(sc.sceneAt(t), robot.cameraPose());
    if (!cv::imwrite(out, f.bgr)) throw neurodyn::Error("cannot write " + out);
    cv::Mat ids8, d16;
    f.ids.convertTo(ids8, CV_8U, 255.0 / std::max<std::size_t>(1, sc.objects.size()));
    cv::imwrite(out + ".ids.png", ids8);
    f.depth.convertTo(d16, CV_16U, 250.0);
    cv::imwrite(out + ".depth.png", d16);
    std::cout << "head pan " << robot.position("head_pan_joint") << " tilt "
              << robot.position("head_tilt_joint") << " rad; camera at "
              << robot.cameraPose().translation().transpose() << " m\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "render_scene: " << e.what() << "\n";
    return 1;
  }
}
