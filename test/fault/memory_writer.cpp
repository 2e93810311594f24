// The kill -9 test helper (test/cli/test_kill_during_save.sh):
//   memory_writer FILE learn   loads FILE when it exists, then learns and saves one view after
//                              another, printing "saved N" (N views in the file) after each save
//                              returned; runs until killed
//   memory_writer FILE check   loads FILE and prints "views N"; exit 1 when it does not load
#include <cstdio>
#include <cstring>
#include <string>

#include <sys/stat.h>

#include <opencv2/imgproc.hpp>

#include "neurodyn/core/error.h"
#include "neurodyn/core/memory.h"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: memory_writer FILE learn|check\n");
    return 2;
  }
  const std::string file = argv[1];
  neurodyn::Memory memory;
  struct stat st;
  try {
    if (::stat(file.c_str(), &st) == 0) memory.load(file);
  } catch (const neurodyn::Error& e) {
    std::printf("load failed: %s\n", e.what());
    return 1;
  }
  if (std::strcmp(argv[2], "check") == 0) {
    std::printf("views %zu\n", memory.size());
    return 0;
  }
  cv::Mat3b image(96, 96, cv::Vec3b(0, 0, 0));
  for (int i = static_cast<int>(memory.size());; ++i) {
    image.setTo(cv::Scalar::all(0));
    cv::circle(image, {48, 48}, 10 + i % 20, cv::Scalar(40 * (i % 6), 200, 255 - 30 * (i % 8)), -1);
    cv::rectangle(image, cv::Rect(30, 40 + i % 10, 36, 8), cv::Scalar(250, 250, 250), -1);
    memory.learn(image, "view" + std::to_string(i), {48, 48}, i % 360);
    memory.save(file);
    std::printf("saved %zu\n", memory.size());
    std::fflush(stdout);
  }
}
