// render_scene: quick look at the renderer (a fixed camera over the table, a row of objects).
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include "neurodyn/sim/renderer.h"
using namespace neurodyn::sim;
int main(int argc, char** argv) {
  if (argc < 3) { std::cerr << "usage: render_scene CATALOGUE OUT.png\n"; return 2; }
  const Catalogue cat = loadCatalogue(argv[1]);
  Scene scene;
  int i = 0;
  for (const auto& o : cat.objects) {
    if (o.name == "hand") continue;
    const double x = -0.25 + 0.12 * (i / 8), y = -0.42 + 0.12 * (i % 8);
    scene.objects.push_back({o.name, o, tablePose(x, y, 0.3 * i)});
    ++i;
  }
  Eigen::Isometry3d cam = Eigen::Isometry3d::Identity();
  // camera at (-0.5, 0, 0.6), looking at the origin
  const Eigen::Vector3d eye(-0.55, 0, 0.75), target(0.0, 0, 0), up(0, 0, 1);
  const Eigen::Vector3d z = (target - eye).normalized(), x = z.cross(up).normalized(), y = z.cross(x);
  cam.linear().col(0) = x; cam.linear().col(1) = y; cam.linear().col(2) = z; cam.translation() = eye;
  Renderer r(CameraIntrinsics{});
  Frame f = r.render(scene, cam);
  cv::imwrite(argv[2], f.bgr);
  cv::Mat ids8; f.ids.convertTo(ids8, CV_8U, 7);
  cv::imwrite(std::string(argv[2]) + ".ids.png", ids8);
  return 0;
}
