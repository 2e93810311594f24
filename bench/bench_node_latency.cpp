// bench_node_latency: the time from an image message to its recognition message, through the running
// nodelet (bench/node_latency.launch starts both; `make bench-node` runs it on a free master port).
//
//   ~frames (1000)    frames measured, after ~warmup (50)
//   ~views (30)       views learned first, through ~learn, one object each
//   ~width, ~height   (640 x 480) the frames' size
//   ~coil             folder of COIL photographs (objects 31 on); without it, synthetic objects
//
// Lock-step: the next frame is published when the previous one is answered, so the latency is the
// nodelet's own (transport, conversion, features, iterations, publishing), without queueing; the frame
// rate printed is the rate sustained that way. Prints figures; asserts nothing.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <diagnostic_msgs/DiagnosticArray.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <std_srvs/Trigger.h>

#include "neurodyn/Learn.h"
#include "neurodyn/List.h"
#include "neurodyn/Recognition.h"

namespace {

struct Bench {
  ros::NodeHandle nh;
  ros::Publisher image_pub = nh.advertise<sensor_msgs::Image>("image", 2);
  ros::Subscriber sub = nh.subscribe("recognizer/recognition", 10, &Bench::onRecognition, this);
  ros::Time waiting_for;
  bool answered = false;
  neurodyn::Recognition last;
  // The nodelet's own account (diagnostics), summed over the measured reports.
  ros::Subscriber diag = nh.subscribe("/diagnostics", 10, &Bench::onDiagnostics, this);
  bool measuring = false;
  std::map<std::string, std::vector<double>> figures;

  void onDiagnostics(const diagnostic_msgs::DiagnosticArray::ConstPtr& m) {
    if (!measuring) return;
    for (const auto& st : m->status)
      if (st.name.find("recognizer") != std::string::npos)
        for (const auto& kv : st.values) figures[kv.key].push_back(std::atof(kv.value.c_str()));
  }
  double meanFigure(const std::string& key) const {
    const auto it = figures.find(key);
    if (it == figures.end() || it->second.empty()) return -1;
    double sum = 0;
    for (double v : it->second) sum += v;
    return sum / it->second.size();
  }

  void onRecognition(const neurodyn::Recognition::ConstPtr& m) {
    if (m->header.stamp == waiting_for) {
      answered = true;
      last = *m;
    }
  }

  /// Publishes the frame stamped now and waits for its recognition; the latency [ms], or < 0.
  double send(const cv::Mat& bgr) {
    sensor_msgs::Image m;
    m.height = bgr.rows;
    m.width = bgr.cols;
    m.encoding = "bgr8";
    m.step = static_cast<uint32_t>(bgr.cols * 3);
    m.data.assign(bgr.datastart, bgr.dataend);
    m.header.frame_id = "camera";
    answered = false;
    m.header.stamp = waiting_for = ros::Time::now();
    const ros::WallTime sent = ros::WallTime::now();
    image_pub.publish(m);
    while (ros::ok() && !answered && (ros::WallTime::now() - sent).toSec() < 5.0) {
      ros::getGlobalCallbackQueue()->callAvailable(ros::WallDuration(0.001));
    }
    return answered ? (ros::WallTime::now() - sent).toSec() * 1e3 : -1;
  }
};

cv::Mat syntheticObject(int k) {
  cv::Mat obj(128, 128, CV_8UC3, cv::Scalar::all(0));
  cv::RNG rng(1000 + k);
  for (int i = 0; i < 6; ++i) {
    const cv::Scalar colour(rng.uniform(40, 255), rng.uniform(40, 255), rng.uniform(40, 255));
    const cv::Point c(rng.uniform(30, 98), rng.uniform(30, 98));
    if (i % 2) cv::circle(obj, c, rng.uniform(8, 25), colour, cv::FILLED);
    else cv::rectangle(obj, cv::Rect(c.x - 15, c.y - 10, rng.uniform(10, 30), rng.uniform(10, 30)), colour, cv::FILLED);
  }
  return obj;
}

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  const std::size_t i = std::min(v.size() - 1, static_cast<std::size_t>(std::ceil(p * v.size())) - 1);
  return v[i];
}

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "bench_node_latency");
  ros::NodeHandle pnh("~");
  const int frames = pnh.param("frames", 1000), warmup = pnh.param("warmup", 50), views = pnh.param("views", 30);
  const cv::Size size(pnh.param("width", 640), pnh.param("height", 480));
  const std::string coil = pnh.param<std::string>("coil", "");
  Bench b;

  std::vector<cv::Mat> objects;
  const bool use_coil = !coil.empty() && std::filesystem::is_directory(coil);
  for (int k = 0; k < views; ++k) {
    cv::Mat obj;
    if (use_coil) obj = cv::imread(coil + "/obj" + std::to_string(31 + k % 70) + "__0.png", cv::IMREAD_COLOR);
    objects.push_back(obj.size() == cv::Size(128, 128) ? obj : syntheticObject(k));
  }
  auto frame = [&](int k, cv::Point centre) {
    cv::Mat canvas(size, CV_8UC3, cv::Scalar::all(0));
    const cv::Rect r = cv::Rect(centre - cv::Point(64, 64), cv::Size(128, 128)) & cv::Rect(cv::Point(), size);
    objects[k](cv::Rect(r.tl() - (centre - cv::Point(64, 64)), r.size())).copyTo(canvas(r));
    return canvas;
  };

  if (!ros::service::waitForService("recognizer/learn", ros::Duration(30)) ||
      !ros::service::waitForService("recognizer/reset", ros::Duration(5))) {
    std::fprintf(stderr, "bench_node_latency: the nodelet's services did not appear\n");
    return 1;
  }
  const ros::WallTime connect_deadline = ros::WallTime::now() + ros::WallDuration(30);
  while (ros::ok() && (b.image_pub.getNumSubscribers() == 0 || b.sub.getNumPublishers() == 0) &&
         ros::WallTime::now() < connect_deadline)
    ros::getGlobalCallbackQueue()->callAvailable(ros::WallDuration(0.01));

  neurodyn::List list;
  if (ros::service::call("recognizer/list", list) && list.response.total_views > 0)
    std::fprintf(stderr, "bench_node_latency: the memory already holds %d views; they stay\n",
                 list.response.total_views);
  const cv::Point centre(size.width / 2, size.height / 2);
  for (int k = 0; k < views; ++k) {
    if (b.send(frame(k, centre)) < 0) {
      std::fprintf(stderr, "bench_node_latency: no answer while learning\n");
      return 1;
    }
    neurodyn::Learn learn;
    learn.request.label = "object" + std::to_string(k);
    learn.request.use_point = true;
    learn.request.point.x = centre.x - 0.5;
    learn.request.point.y = centre.y - 0.5;
    if (!ros::service::call("recognizer/learn", learn) || !learn.response.success) {
      std::fprintf(stderr, "bench_node_latency: learn failed: %s\n", learn.response.message.c_str());
      return 1;
    }
  }
  ros::service::call("recognizer/list", list);
  std_srvs::Trigger reset;
  ros::service::call("recognizer/reset", reset);

  // One object wanders across the frame; every 200 frames another one comes.
  std::vector<double> latencies;
  int lost = 0, recognized = 0;
  const ros::WallTime start = ros::WallTime::now();
  ros::WallTime measured_start = start;
  for (int i = 0; i < warmup + frames && ros::ok(); ++i) {
    if (i == warmup) {
      measured_start = ros::WallTime::now();
      b.measuring = true;
    }
    const int k = (i / 200) % views;
    const cv::Point at(centre.x + static_cast<int>(80 * std::sin(i * 0.02)), centre.y + static_cast<int>(50 * std::cos(i * 0.03)));
    const double ms = b.send(frame(k, at));
    if (ms < 0) ++lost;
    else if (i >= warmup) {
      latencies.push_back(ms);
      recognized += b.last.state == neurodyn::Recognition::RECOGNIZED;
    }
  }
  const double seconds = (ros::WallTime::now() - measured_start).toSec();
  if (latencies.empty()) {
    std::fprintf(stderr, "bench_node_latency: no frame was answered\n");
    return 1;
  }
  double sum = 0;
  for (double v : latencies) sum += v;
  std::printf("image -> recognition latency, %d x %d bgr8, %d views (%zu objects), %zu frames (lock-step):\n",
              size.width, size.height, list.response.total_views, list.response.labels.size(), latencies.size());
  std::printf("  median %.2f ms   p99 %.2f ms   mean %.2f ms   max %.2f ms\n", percentile(latencies, 0.5),
              percentile(latencies, 0.99), sum / latencies.size(), percentile(latencies, 1.0));
  std::printf("  sustained %.1f frames/s; %d frames unanswered; RECOGNIZED in %.0f %% of the frames\n",
              latencies.size() / seconds, lost, 100.0 * recognized / latencies.size());
  // The memory folder is this run's own (node_latency.launch); nothing of it is kept.
  std::string dir;
  if (ros::param::get("recognizer/memory_dir", dir) && dir.rfind("/tmp/neurodyn_bench_", 0) == 0)
    std::filesystem::remove_all(dir);
  std::printf("  in the nodelet (diagnostics): %.2f ms per frame, %.2f ms per iteration, %.0f iterations per frame\n",
              b.meanFigure("time per frame [ms]"), b.meanFigure("time per iteration [ms]"),
              b.meanFigure("iterations per frame"));
  return 0;
}
