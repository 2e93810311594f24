// bench_sim: frames per second of the synthetic camera's work per frame (step the scenario, render
// colour, copy out) at 640 x 480 with the default scenario's first five objects; printed, not asserted.
//   taskset -c 1 devel/lib/neurodyn/bench_sim [--frames N] [--ids]
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>

#include "neurodyn/ros/package_share.h"
#include "neurodyn/sim/renderer.h"
#include "neurodyn/sim/robot.h"
#include "neurodyn/sim/scenario.h"

using namespace neurodyn::sim;

int main(int argc, char** argv) {
  int frames = 300;
  bool ids = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--frames") && i + 1 < argc) frames = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--ids")) ids = true;
  }
  const std::string share = neurodyn::packageShare();
  const Catalogue cat = loadCatalogue(share + "/config/objects.yaml");
  Scenario sc = loadScenario(share + "/config/scenarios/default.yaml", cat);
  sc.objects.resize(5);  // five objects; the hand is the sixth entry
  Robot robot = Robot::fromFile(share + "/urdf/neurodyn_robot.urdf");
  robot.setBasePose(sc.workspace_T_base);
  robot.lookAt(sc.look_at);
  Renderer r(CameraIntrinsics{});
  const int outputs = kColour | (ids ? kIds : 0);
  for (int i = 0; i < 10; ++i) r.render(sc.sceneAt(0), robot.cameraPose(), outputs);  // warm-up
  robot.command(headJoints(), {0.05, 0.0});
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < frames; ++i) {
    robot.step(1.0 / 30);
    r.render(sc.sceneAt(i / 30.0), robot.cameraPose(), outputs);
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("{\"frames\": %d, \"width\": 640, \"height\": 480, \"objects\": 5, \"ids\": %s, "
              "\"ms_per_frame\": %.2f, \"fps\": %.1f}\n", frames, ids ? "true" : "false", 1000 * s / frames, frames / s);
  return 0;
}
