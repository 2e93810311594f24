// The recogniser nodelet as a robot uses it (started by test/ros/recognizer_node.test through
// launch/recognizer.launch): COIL photographs composed onto a black canvas are published on /image,
// objects are taught through ~learn, and ~recognition must name them and follow them. Every wait is
// on a condition with a deadline. The tests share one running nodelet and run in the order written;
// each one first brings the memory to the state it needs.
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <iostream>
#include <string>
#include <vector>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <dynamic_reconfigure/Reconfigure.h>
#include <gtest/gtest.h>
#include <nodelet/NodeletLoad.h>
#include <nodelet/NodeletUnload.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <visualization_msgs/MarkerArray.h>
#include <geometry_msgs/PointStamped.h>
#include <geometry_msgs/PoseStamped.h>
#include <rosgraph_msgs/Log.h>
#include <sensor_msgs/CameraInfo.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/static_transform_broadcaster.h>

#include "neurodyn/Forget.h"
#include "neurodyn/Learn.h"
#include "neurodyn/List.h"
#include "neurodyn/Recognition.h"
#include "neurodyn/Find.h"
#include "neurodyn/SaveLoad.h"
#include "ros_test_util.h"

namespace fs = std::filesystem;
using neurodyn::Recognition;

using neurodyn_test::spinFor;
using neurodyn_test::waitFor;

namespace {

// The folder CMake passes in; the environment variable of the same name overrides it.
const std::string kCoil = std::getenv("NEURODYN_COIL_DIR") ? std::getenv("NEURODYN_COIL_DIR") : NEURODYN_COIL_DIR;
const cv::Size kCanvas(256, 256);
constexpr double kSide = 128;  // COIL images are 128 x 128, the object in the middle
struct Object { const char* file; const char* label; cv::Point learn_at; };
// Green, blue and orange objects, each learned alone at its own place.
const Object kObjects[] = {{"obj34__0.png", "green-dish", {90, 100}},
                           {"obj36__0.png", "blue-hook", {150, 120}},
                           {"obj52__0.png", "orange-toy", {128, 150}}};
constexpr int kMaxFramesToRecognize = 60;

/// The object's picture pasted onto the black canvas so that its centre is at `centre`.
cv::Mat compose(const cv::Mat& object, cv::Point centre) {
  cv::Mat canvas(kCanvas, CV_8UC3, cv::Scalar::all(0));
  const cv::Point origin(centre.x - static_cast<int>(kSide / 2), centre.y - static_cast<int>(kSide / 2));
  const cv::Rect dst = cv::Rect(origin, object.size()) & cv::Rect(cv::Point(0, 0), kCanvas);
  object(cv::Rect(dst.tl() - origin, dst.size())).copyTo(canvas(dst));
  return canvas;
}

/// The centre of a composed object in pixel coordinates (the COIL object's middle is 63.5, 63.5).
cv::Point2d truth(cv::Point centre) { return {centre.x - 0.5, centre.y - 0.5}; }

sensor_msgs::Image toMsg(const cv::Mat& bgr, const std::string& encoding = "bgr8") {
  sensor_msgs::Image m;
  m.height = bgr.rows;
  m.width = bgr.cols;
  m.encoding = encoding;
  m.step = static_cast<uint32_t>(bgr.cols * bgr.elemSize());
  m.data.assign(bgr.datastart, bgr.dataend);
  return m;
}

class RecognizerNode : public ::testing::Test {
protected:
  static void SetUpTestSuite() {
    nh_ = new ros::NodeHandle;
    image_pub_ = new ros::Publisher(nh_->advertise<sensor_msgs::Image>("/image", 2));
    recognition_sub_ = new ros::Subscriber(nh_->subscribe("/recognizer/recognition", 50, &onRecognition));
  }
  static void onRecognition(const Recognition::ConstPtr& m) { received_.push_back(*m); }
  static void TearDownTestSuite() {
    // The folder is this run's own (see recognizer_node.test); nothing of it is kept.
    std::string dir;
    if (ros::param::get("/recognizer/memory_dir", dir) && dir.rfind("/tmp/neurodyn_rostest_", 0) == 0)
      fs::remove_all(dir);
    delete recognition_sub_;
    delete image_pub_;
    delete nh_;
  }

  void SetUp() override {
    if (!fs::is_directory(kCoil)) GTEST_SKIP() << "COIL photographs not found in " << kCoil;
    for (const auto& o : kObjects) {
      images_.push_back(cv::imread(kCoil + "/" + o.file, cv::IMREAD_COLOR));
      ASSERT_FALSE(images_.back().empty()) << o.file;
      ASSERT_EQ(images_.back().size(), cv::Size(128, 128)) << o.file;
    }
    ASSERT_TRUE(ros::service::waitForService("/recognizer/learn", ros::Duration(30))) << "the nodelet did not start";
    connect();
  }

  // Until the nodelet is subscribed to the images and its recognition reaches us.
  void connect() {
    ASSERT_TRUE(waitFor([] { return image_pub_->getNumSubscribers() > 0 && recognition_sub_->getNumPublishers() > 0; },
                        30))
        << "no connection to the nodelet";
  }

  /// Publishes one frame and waits for its recognition (matched by stamp); false when none comes.
  bool send(const sensor_msgs::Image& image, Recognition* out = nullptr, double seconds = 10) {
    sensor_msgs::Image m = image;
    m.header.stamp = ros::Time(++frame_, 0);
    m.header.frame_id = "camera";
    const ros::Time stamp = m.header.stamp;
    image_pub_->publish(m);
    auto it = received_.end();
    const bool ok = waitFor([&] {
      it = std::find_if(received_.begin(), received_.end(), [&](const Recognition& r) { return r.header.stamp == stamp; });
      return it != received_.end();
    }, seconds);
    if (ok && out) *out = *it;
    if (received_.size() > 200) received_.erase(received_.begin(), received_.begin() + 100);
    return ok;
  }
  /// Publishes `bad`, then `good`: true when the answer to good comes and none to bad (the nodelet
  /// takes its images in order, so an answer to bad would have come first).
  bool dropped(const sensor_msgs::Image& bad, const cv::Mat& good) {
    sensor_msgs::Image m = bad;
    m.header.stamp = ros::Time(++frame_, 0);
    const ros::Time bad_stamp = m.header.stamp;
    image_pub_->publish(m);
    if (!send(toMsg(good))) return false;
    return std::none_of(received_.begin(), received_.end(),
                        [&](const Recognition& r) { return r.header.stamp == bad_stamp; });
  }
  bool sendObject(int k, cv::Point at, Recognition* out = nullptr) {
    return send(toMsg(compose(images_[k], at)), out);
  }

  template <class Srv> static Srv call(const std::string& name, Srv srv = Srv()) {
    EXPECT_TRUE(ros::service::call("/recognizer/" + name, srv)) << name << " could not be called";
    return srv;
  }
  static neurodyn::List::Response list() { return call<neurodyn::List>("list").response; }
  static void reset() { EXPECT_TRUE(call<std_srvs::Trigger>("reset").response.success); }

  neurodyn::Learn::Response learn(int k) {
    Recognition r;
    EXPECT_TRUE(sendObject(k, kObjects[k].learn_at, &r));
    const cv::Point2d at = truth(kObjects[k].learn_at);
    return call("learn", neurodyn_test::learnAtPixel(kObjects[k].label, at.x, at.y)).response;
  }

  /// The memory holds exactly the three objects, one view each.
  void learnAll() {
    const auto l = list();
    if (l.total_views == 3 && l.labels.size() == 3) return;
    for (const auto& label : l.labels) {
      neurodyn::Forget f;
      f.request.label = label;
      EXPECT_TRUE(call("forget", f).response.success);
    }
    for (int k = 0; k < 3; ++k) {
      const auto res = learn(k);
      ASSERT_TRUE(res.success) << res.message;
    }
    ASSERT_EQ(list().total_views, 3);
  }

  /// Shows object k at `at` from rest until RECOGNIZED, at most kMaxFramesToRecognize frames.
  Recognition recognize(int k, cv::Point at, int* frames = nullptr) {
    reset();
    Recognition r;
    for (int f = 1; f <= kMaxFramesToRecognize; ++f) {
      if (!sendObject(k, at, &r)) {
        ADD_FAILURE() << "no recognition for frame " << f;
        return r;
      }
      if (r.state == Recognition::RECOGNIZED) {
        if (frames) *frames = f;
        return r;
      }
    }
    return r;
  }

  void expectRecognized(int k, cv::Point at) {
    int frames = 0;
    const Recognition r = recognize(k, at, &frames);
    ASSERT_EQ(r.state, Recognition::RECOGNIZED) << kObjects[k].label << " not recognised within "
                                                << kMaxFramesToRecognize << " frames";
    EXPECT_EQ(r.label, kObjects[k].label);
    EXPECT_LT(std::hypot(r.x - truth(at).x, r.y - truth(at).y), 10.0)
        << kObjects[k].label << " at " << truth(at) << " found at (" << r.x << ", " << r.y << ")";
    EXPECT_EQ(r.labels.size(), r.activations.size());
    std::cout << "[ recognised ] " << r.label << " after " << frames << " frames (" << r.iterations
              << " iterations), at (" << r.x << ", " << r.y << "), angle " << r.angle << " rad\n";
  }

  static std::string memoryDir() {
    std::string dir;
    EXPECT_TRUE(ros::param::get("/recognizer/memory_dir", dir));
    return dir;
  }

  /// Unloads the nodelet from its manager and loads it again: a restart with the same parameters.
  void restartNodelet() {
    nodelet::NodeletUnload unload;
    unload.request.name = "/recognizer";
    ASSERT_TRUE(ros::service::call("/recognizer_manager/unload_nodelet", unload));
    ASSERT_TRUE(unload.response.success);
    ASSERT_TRUE(waitFor([] { return !ros::service::exists("/recognizer/learn", false); }, 10));
    nodelet::NodeletLoad load;
    load.request.name = "/recognizer";
    load.request.type = "neurodyn/Recognizer";
    ASSERT_TRUE(ros::service::call("/recognizer_manager/load_nodelet", load));
    ASSERT_TRUE(load.response.success);
    ASSERT_TRUE(ros::service::waitForService("/recognizer/learn", ros::Duration(10)));
    connect();
  }

  // A camera 1 m above the table looking straight down (tf2: table -> camera), focal length kF px.
  static constexpr double kF = 256, kC = 127.5;
  void publishCamera() {
    geometry_msgs::TransformStamped t;
    t.header.stamp = ros::Time::now();
    t.header.frame_id = "table";
    t.child_frame_id = "camera";
    t.transform.translation.z = 1.0;
    t.transform.rotation.x = 1.0;  // half a turn about x: the optical axis points down, image y along -y
    broadcaster_.sendTransform(t);
    sensor_msgs::CameraInfo info;
    info.header.frame_id = "camera";
    info.width = kCanvas.width;
    info.height = kCanvas.height;
    info.distortion_model = "plumb_bob";
    info.D = {0, 0, 0, 0, 0};
    info.K = {kF, 0, kC, 0, kF, kC, 0, 0, 1};
    info.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    info.P = {kF, 0, kC, 0, 0, kF, kC, 0, 0, 0, 1, 0};
    info_pub_ = nh_->advertise<sensor_msgs::CameraInfo>("/camera_info", 1, true);
    info_pub_.publish(info);
    ASSERT_TRUE(waitFor([&] { return info_pub_.getNumSubscribers() > 0; }, 10));
  }
  /// Where the camera above sees an image point on the table [m].
  static cv::Point2d onTable(cv::Point2d px) { return {(px.x - kC) / kF, -(px.y - kC) / kF}; }

  tf2_ros::StaticTransformBroadcaster broadcaster_;
  ros::Publisher info_pub_;
  std::vector<cv::Mat> images_;
  static ros::NodeHandle* nh_;
  static ros::Publisher* image_pub_;
  static ros::Subscriber* recognition_sub_;
  static std::vector<Recognition> received_;
  static uint32_t frame_;
};

ros::NodeHandle* RecognizerNode::nh_ = nullptr;
ros::Publisher* RecognizerNode::image_pub_ = nullptr;
ros::Subscriber* RecognizerNode::recognition_sub_ = nullptr;
std::vector<Recognition> RecognizerNode::received_;
uint32_t RecognizerNode::frame_ = 0;

}  // namespace

// Three objects taught one by one, each shown alone; the memory file follows every learn.
TEST_F(RecognizerNode, LearnsThreeObjects) {
  learnAll();
  const auto l = list();
  EXPECT_EQ(l.labels, (std::vector<std::string>{"blue-hook", "green-dish", "orange-toy"}));
  EXPECT_TRUE(fs::exists(memoryDir() + "/memory.ndm"));
}

// Each object, shown alone somewhere else, is recognised at the right place within a bounded number of frames.
TEST_F(RecognizerNode, RecognizesEachObjectWhereItIs) {
  learnAll();
  const cv::Point places[] = {{140, 130}, {110, 140}, {130, 115}};
  for (int k = 0; k < 3; ++k) expectRecognized(k, places[k]);
}

// Moving a few pixels per frame (2.2 px, at 3 iterations per frame), the reported position follows
// with a lag of about one grid step (8 px) and catches up once the object stops; the label stays.
TEST_F(RecognizerNode, FollowsAMovingObject) {
  learnAll();
  cv::Point at(100, 110);
  expectRecognized(1, at);
  Recognition r;
  ASSERT_TRUE(sendObject(1, at, &r));
  const cv::Point2d start(r.x, r.y);
  double worst = 0;
  for (int f = 0; f < 25; ++f) {
    at += cv::Point(2, 1);
    ASSERT_TRUE(sendObject(1, at, &r));
    EXPECT_EQ(r.state, Recognition::RECOGNIZED) << "frame " << f;
    EXPECT_EQ(r.label, kObjects[1].label) << "frame " << f;
    worst = std::max(worst, std::hypot(r.x - truth(at).x, r.y - truth(at).y));
  }
  const double travelled = std::hypot(50, 25), followed = std::hypot(r.x - start.x, r.y - start.y);
  EXPECT_GT(followed, 0.7 * travelled) << "the estimate moved " << followed << " px of " << travelled;
  EXPECT_LT(worst, 16.0) << "the lag while moving";
  bool caught_up = false;
  for (int f = 0; f < 10 && !caught_up; ++f) {
    ASSERT_TRUE(sendObject(1, at, &r));
    caught_up = r.state == Recognition::RECOGNIZED && r.label == kObjects[1].label &&
                std::hypot(r.x - truth(at).x, r.y - truth(at).y) < 10.0;
  }
  EXPECT_TRUE(caught_up) << "at " << truth(at) << " reported (" << r.x << ", " << r.y << ")";
  std::cout << "[ tracking   ] moved " << travelled << " px in 25 frames, the estimate " << followed
            << " px, worst lag " << worst << " px\n";
}

// The debug images come once somebody subscribes (they cost nothing before), and the markers with them.
TEST_F(RecognizerNode, PublishesDebugImagesToSubscribers) {
  learnAll();
  std::map<std::string, sensor_msgs::Image> got;
  std::vector<ros::Subscriber> subs;
  for (const char* topic : {"fields", "backprojection", "overlay"})
    subs.push_back(nh_->subscribe<sensor_msgs::Image>(
        std::string("/recognizer/debug/") + topic, 1,
        [&got, topic](const sensor_msgs::Image::ConstPtr& m) { got[topic] = *m; }));
  bool markers = false;
  visualization_msgs::MarkerArray last_markers;
  subs.push_back(nh_->subscribe<visualization_msgs::MarkerArray>(
      "/recognizer/markers", 1, [&](const visualization_msgs::MarkerArray::ConstPtr& m) {
        markers = !m->markers.empty();
        last_markers = *m;
      }));
  ASSERT_TRUE(waitFor([&] { return std::all_of(subs.begin(), subs.end(), [](const ros::Subscriber& s) {
                              return s.getNumPublishers() > 0; }); }, 10));
  Recognition r;
  const cv::Point at(128, 128);
  recognize(0, at);
  EXPECT_TRUE(waitFor([&] { return got.size() == 3 && markers; }, 10))
      << got.size() << " of 3 debug images, markers " << markers;
  for (const auto& [topic, image] : got) {
    EXPECT_EQ(image.encoding, "bgr8") << topic;
    EXPECT_GT(image.width * image.height, 0u) << topic;
  }
  // The overlay and the back-projection are drawn on the input, in its size.
  EXPECT_EQ(got["overlay"].width, static_cast<uint32_t>(kCanvas.width));
  EXPECT_EQ(got["backprojection"].height, static_cast<uint32_t>(kCanvas.height));
  // No camera_info nor tf yet: no metric pose, so the markers are in the image's frame, and the
  // diagnostics say so (workspace_frame is set: a warning).
  ASSERT_FALSE(last_markers.markers.empty());
  EXPECT_EQ(last_markers.markers[0].header.frame_id, "camera");
  EXPECT_EQ(last_markers.markers[0].action, visualization_msgs::Marker::ADD);
  std::string where, summary;
  subs.push_back(nh_->subscribe<diagnostic_msgs::DiagnosticArray>(
      "/diagnostics", 5, [&](const diagnostic_msgs::DiagnosticArray::ConstPtr& m) {
        for (const auto& st : m->status)
          if (st.name.find("recognizer") != std::string::npos)
            for (const auto& kv : st.values)
              if (kv.key == "markers") where = kv.value, summary = st.message;
      }));
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(5);
  while (where.empty() && ros::WallTime::now() < deadline) ASSERT_TRUE(sendObject(0, at));
  EXPECT_EQ(where.rfind("the image's frame camera", 0), 0u) << where;
  EXPECT_EQ(summary, "markers in the image's frame: no metric pose");
}

// Once a second, /diagnostics says how the recogniser runs: rate, time per iteration, views, state.
TEST_F(RecognizerNode, ReportsDiagnostics) {
  learnAll();
  std::map<std::string, std::string> values;
  ros::Subscriber sub = nh_->subscribe<diagnostic_msgs::DiagnosticArray>(
      "/diagnostics", 5, [&values](const diagnostic_msgs::DiagnosticArray::ConstPtr& m) {
        for (const auto& st : m->status)
          if (st.name.find("recognizer") != std::string::npos)
            for (const auto& kv : st.values) values[kv.key] = kv.value;
      });
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(5);
  while (values.empty() && ros::WallTime::now() < deadline) ASSERT_TRUE(sendObject(0, {128, 128}));
  ASSERT_FALSE(values.empty()) << "no diagnostics from the recogniser";
  EXPECT_EQ(values["views"], "3");
  EXPECT_EQ(values["objects"], "3");
  for (const char* key : {"input rate [Hz]", "time per iteration [ms]", "time per metric pose [ms]", "state", "frames dropped"})
    EXPECT_TRUE(values.count(key)) << key;
  std::cout << "[ diagnostics] " << values["input rate [Hz]"] << " Hz, " << values["time per frame [ms]"]
            << " ms per frame, " << values["time per iteration [ms]"] << " ms per iteration\n";
}

// dynamic_reconfigure starts from the loaded parameters, and a change takes effect at the next frame;
// a change of a core parameter rebuilds the core, which still recognises.
TEST_F(RecognizerNode, Reconfigures) {
  learnAll();
  double threshold = 0;
  ASSERT_TRUE(waitFor([&] { return ros::param::get("/recognizer/edge_threshold_y", threshold); }, 5));
  EXPECT_DOUBLE_EQ(threshold, 0.03) << "the value of config/recognizer.yaml";
  auto set = [](const std::string& name, double value) {
    dynamic_reconfigure::Reconfigure srv;
    if (name == "iterations_per_frame") {
      dynamic_reconfigure::IntParameter p;
      p.name = name;
      p.value = static_cast<int>(value);
      srv.request.config.ints.push_back(p);
    } else {
      dynamic_reconfigure::DoubleParameter p;
      p.name = name;
      p.value = value;
      srv.request.config.doubles.push_back(p);
    }
    EXPECT_TRUE(ros::service::call("/recognizer/set_parameters", srv)) << name;
  };
  set("iterations_per_frame", 1);
  Recognition a, b;
  ASSERT_TRUE(sendObject(0, {128, 128}, &a));
  ASSERT_TRUE(sendObject(0, {128, 128}, &b));
  EXPECT_EQ(b.iterations - a.iterations, 1);
  set("iterations_per_frame", 3);
  set("gamma_pattern_hue", 60.0);
  expectRecognized(0, {128, 128});
  set("gamma_pattern_hue", 54.0);
}

// With the camera 1 m above the table looking straight down (tf2) and its intrinsics (camera_info),
// ~object_pose is the recognised position on the table, within the 10 px of the image test.
TEST_F(RecognizerNode, PublishesTheObjectPoseOnTheTable) {
  learnAll();
  publishCamera();
  std::vector<geometry_msgs::PoseStamped> poses;
  ros::Subscriber sub = nh_->subscribe<geometry_msgs::PoseStamped>(
      "/recognizer/object_pose", 10, [&poses](const geometry_msgs::PoseStamped::ConstPtr& m) { poses.push_back(*m); });
  ASSERT_TRUE(waitFor([&] { return sub.getNumPublishers() > 0; }, 10));

  const cv::Point at(140, 118);
  expectRecognized(0, at);
  Recognition r;
  ASSERT_TRUE(waitFor([&] {
    if (!sendObject(0, at, &r)) return false;
    return !poses.empty() && poses.back().header.stamp == r.header.stamp;
  }, 10)) << "no object_pose";
  const geometry_msgs::PoseStamped& pose = poses.back();
  EXPECT_EQ(pose.header.frame_id, "table");
  EXPECT_NEAR(pose.pose.position.x, onTable(truth(at)).x, 10 / kF);
  EXPECT_NEAR(pose.pose.position.y, onTable(truth(at)).y, 10 / kF);
  EXPECT_NEAR(pose.pose.position.z, 0.0, 1e-9);
  const double yaw = 2 * std::atan2(pose.pose.orientation.z, pose.pose.orientation.w);
  EXPECT_NEAR(std::remainder(yaw - r.angle, 2 * M_PI), 0.0, 1e-6)
      << "looking straight down, the angle on the table is the angle in the image";
}

// Teaching by pointing: a point clicked in rviz (PointStamped on /clicked_point, in the table frame)
// is projected into the image and learned there, as ~teach_label or by the next bare learn call.
TEST_F(RecognizerNode, TeachesAtAClickedPoint) {
  learnAll();
  publishCamera();
  const cv::Point at(100, 150);
  ASSERT_TRUE(sendObject(2, at));
  ros::Publisher click = nh_->advertise<geometry_msgs::PointStamped>("/clicked_point", 1);
  ASSERT_TRUE(waitFor([&] { return click.getNumSubscribers() > 0; }, 10));
  geometry_msgs::PointStamped p;
  p.header.frame_id = "table";
  p.point.x = onTable(truth(at)).x;
  p.point.y = onTable(truth(at)).y;

  ros::param::set("/recognizer/teach_label", "clicked-toy");
  click.publish(p);
  auto has = [](const std::string& label) {
    const auto l = list();
    return std::find(l.labels.begin(), l.labels.end(), label) != l.labels.end();
  };
  EXPECT_TRUE(waitFor([&] { return has("clicked-toy"); }, 10)) << "not learned at the clicked point";
  ros::param::del("/recognizer/teach_label");

  // No teach_label: kept for the next learn call without region or point. The click has no reply; the
  // nodelet's log line on /rosout says it has taken it.
  bool taken = false;
  ros::Subscriber log = nh_->subscribe<rosgraph_msgs::Log>("/rosout", 50, [&taken](const rosgraph_msgs::Log::ConstPtr& m) {
    taken |= m->msg.find("the next learn without a region or point learns there") != std::string::npos;
  });
  ASSERT_TRUE(waitFor([&] { return log.getNumPublishers() > 0; }, 10));
  ASSERT_TRUE(waitFor([&] {
    click.publish(p);
    return waitFor([&] { return taken; }, 0.5);
  }, 10)) << "the click was not taken";
  neurodyn::Learn learn;
  learn.request.label = "clicked-later";
  const auto res = call("learn", learn).response;
  EXPECT_TRUE(res.success) << res.message;
  EXPECT_NE(res.message.find("(99.5, 149.5)"), std::string::npos) << res.message;
  for (const char* label : {"clicked-toy", "clicked-later"}) {
    neurodyn::Forget f;
    f.request.label = label;
    EXPECT_TRUE(call("forget", f).response.success) << label;
  }
}

// Without images for image_timeout (1.5 s in recognizer_node.test), what was recognised is LOST,
// with the last decision's label.
TEST_F(RecognizerNode, ReportsLostWhenImagesStop) {
  learnAll();
  const Recognition seen = recognize(1, {128, 128});
  ASSERT_EQ(seen.state, Recognition::RECOGNIZED);
  const std::size_t before = received_.size();
  ASSERT_TRUE(waitFor([&] { return received_.size() > before; }, 10)) << "no LOST message";
  const Recognition& lost = received_.back();
  EXPECT_EQ(lost.state, Recognition::LOST);
  EXPECT_EQ(lost.label, kObjects[1].label);
  EXPECT_NEAR(lost.x, seen.x, 10);

  // The camera comes back (no reset in between): the same object is recognised again.
  Recognition r;
  bool back = false;
  for (int f = 0; f < kMaxFramesToRecognize && !back; ++f) {
    ASSERT_TRUE(sendObject(1, {128, 128}, &r)) << "no recognition after the camera came back";
    back = r.state == Recognition::RECOGNIZED;
  }
  ASSERT_TRUE(back) << "not recognised again after the camera came back (state " << int(r.state) << ")";
  EXPECT_EQ(r.label, kObjects[1].label);
  EXPECT_NEAR(r.x, seen.x, 10);
}

// Hides the object (an empty canvas) for `hidden` frames; during and after, no other label may be
// reported as recognised, and the object is recognised as itself again when it comes back.
class Occlusion : public RecognizerNode {
protected:
  void run(int hidden) {
    learnAll();
    const cv::Point at(120, 125);
    expectRecognized(2, at);
    const sensor_msgs::Image empty = toMsg(cv::Mat(kCanvas, CV_8UC3, cv::Scalar::all(0)));
    Recognition r;
    for (int f = 0; f < hidden; ++f) {
      ASSERT_TRUE(send(empty, &r));
      if (r.state == Recognition::RECOGNIZED) {
        EXPECT_EQ(r.label, kObjects[2].label) << "hidden frame " << f;
      }
    }
    bool back = false;
    for (int f = 0; f < kMaxFramesToRecognize && !back; ++f) {
      ASSERT_TRUE(sendObject(2, at, &r));
      if (r.state == Recognition::RECOGNIZED) {
        EXPECT_EQ(r.label, kObjects[2].label) << "frame " << f << " after the occlusion";
        back = true;
      }
    }
    EXPECT_TRUE(back) << "not recognised again after the occlusion";
  }
};

// Two frames (6 iterations, 0.24 s of field time) of nothing: the decision holds.
TEST_F(Occlusion, KeepsTheLabelThroughABriefOcclusion) { run(2); }

// Four frames (12 iterations) of nothing. Without the core's evidence gate the pattern neurons,
// fed an empty view normalised to full strength, settled on another memory after about 9 iterations.
TEST_F(Occlusion, KeepsTheLabelThroughFourHiddenFrames) { run(4); }

// Each bad input is refused with the node still running and the memory as it was.
TEST_F(RecognizerNode, BadInputLeavesNodeAndMemoryIntact) {
  learnAll();
  const cv::Mat good = compose(images_[0], {128, 128});
  sensor_msgs::Image bad = toMsg(good, "32FC1");
  EXPECT_TRUE(dropped(bad, good)) << "an unknown encoding is dropped";
  bad = toMsg(good);
  bad.width = bad.height = 0;
  bad.data.clear();
  EXPECT_TRUE(dropped(bad, good)) << "a zero-size image is dropped";
  bad = toMsg(good);
  bad.step = bad.width;  // a mono row length for a colour image
  EXPECT_TRUE(dropped(bad, good)) << "a step shorter than the row is dropped";
  bad = toMsg(good);
  bad.data.resize(bad.data.size() / 2);
  EXPECT_TRUE(dropped(bad, good)) << "data shorter than step x height is dropped";

  neurodyn::Learn learn;
  learn.request.label = "";
  EXPECT_FALSE(call("learn", learn).response.success) << "an empty label";
  learn.request.label = "outside";
  learn.request.roi.x_offset = 200;
  learn.request.roi.y_offset = 10;
  learn.request.roi.width = learn.request.roi.height = 100;
  EXPECT_FALSE(call("learn", learn).response.success) << "a region outside the image";
  learn.request.roi = sensor_msgs::RegionOfInterest();
  learn.request.use_point = true;
  learn.request.point.x = -5;
  EXPECT_FALSE(call("learn", learn).response.success) << "a point outside the image";

  neurodyn::Forget forget;
  forget.request.label = "no-such-object";
  EXPECT_FALSE(call("forget", forget).response.success);
  for (const char* name : {"no-such-file.ndm", "../escape.ndm", "/etc/passwd", "a/../../b.ndm", ""}) {
    neurodyn::SaveLoad sl;
    sl.request.name = name;
    EXPECT_FALSE(call("load", sl).response.success) << "load '" << name << "'";
    if (std::string(name) != "no-such-file.ndm") {
      EXPECT_FALSE(call("save", sl).response.success) << "save '" << name << "'";
    }
  }
  EXPECT_FALSE(fs::exists(fs::path(memoryDir()).parent_path() / "escape.ndm"));

  const auto l = list();
  EXPECT_EQ(l.total_views, 3) << "the memory is intact";
  Recognition r;
  EXPECT_TRUE(send(toMsg(good), &r)) << "the node still answers a good image";
  // mono8 and rgb8 are taken too.
  cv::Mat grey;
  cv::cvtColor(good, grey, cv::COLOR_BGR2GRAY);
  EXPECT_TRUE(send(toMsg(grey, "mono8"), &r));
  cv::Mat rgb;
  cv::cvtColor(good, rgb, cv::COLOR_BGR2RGB);
  EXPECT_TRUE(send(toMsg(rgb, "rgb8"), &r));
}

// A save that fails (here: memory.ndm is a directory, so the rename onto it fails) is reported and
// logged; the view stays learned and what was at memory.ndm is untouched.
TEST_F(RecognizerNode, FailedSaveKeepsMemoryAndPreviousFile) {
  learnAll();
  const std::string target = memoryDir() + "/memory.ndm";
  ASSERT_TRUE(fs::remove(target));
  fs::create_directory(target);
  std::ofstream(target + "/sentinel") << "previous";
  const auto res = learn(0);
  EXPECT_TRUE(res.success) << res.message;
  EXPECT_NE(res.message.find("NOT saved"), std::string::npos) << res.message;
  EXPECT_EQ(list().total_views, 4) << "the view is learned all the same";
  EXPECT_TRUE(fs::exists(target + "/sentinel"));
  for (const auto& entry : fs::directory_iterator(memoryDir()))
    EXPECT_EQ(entry.path().filename().string().find(".tmp."), std::string::npos) << "left behind: " << entry.path();
  fs::remove_all(target);
  learnAll();  // forgets and learns again, saving each time
  EXPECT_TRUE(fs::is_regular_file(target));
}

// A memory saved, changed, loaded again, and kept across a restart of the nodelet recognises the same
// objects; a corrupt memory file at start is set aside and the nodelet starts empty.
// Two learned objects in one wider image: ~find names one, and the recogniser settles on that one
// (top-down), whichever it would have chosen alone; an unknown name is refused and changes nothing;
// forgetting the object looked for goes back to any object.
TEST_F(RecognizerNode, FindsTheNamedObjectAmongOthers) {
  learnAll();
  const cv::Size wide(420, 256);
  const int a = 0, b = 2;  // green-dish, orange-toy
  const cv::Point at_a(110, 128), at_b(310, 128);
  cv::Mat image(wide, CV_8UC3, cv::Scalar::all(0));
  for (const auto& [k, at] : {std::pair<int, cv::Point>{a, at_a}, {b, at_b}}) {
    const cv::Rect dst(at.x - static_cast<int>(kSide / 2), at.y - static_cast<int>(kSide / 2), 128, 128);
    cv::Mat roi = image(dst);
    cv::max(roi, images_[k], roi);
  }
  const sensor_msgs::Image msg = toMsg(image);
  auto find = [](const std::string& label) {
    neurodyn::Find f;
    f.request.label = label;
    return call("find", f).response;
  };
  auto until = [&](const std::function<bool(const Recognition&)>& done) {
    Recognition r;
    for (int f = 0; f < kMaxFramesToRecognize; ++f) {
      if (!send(msg, &r)) break;
      if (done(r)) return r;
    }
    return r;
  };
  for (const auto& [k, at] : {std::pair<int, cv::Point>{b, at_b}, {a, at_a}, {b, at_b}}) {
    const auto res = find(kObjects[k].label);
    ASSERT_TRUE(res.success) << res.message;
    const Recognition r = until([](const Recognition& r) { return r.state == Recognition::RECOGNIZED; });
    ASSERT_EQ(r.state, Recognition::RECOGNIZED) << "looking for " << kObjects[k].label;
    EXPECT_EQ(r.target, kObjects[k].label);
    EXPECT_EQ(r.label, kObjects[k].label);
    EXPECT_LT(std::hypot(r.x - truth(at).x, r.y - truth(at).y), 10.0)
        << kObjects[k].label << " at " << truth(at) << " found at (" << r.x << ", " << r.y << ")";
    std::cout << "[ found ] " << r.label << " at (" << r.x << ", " << r.y << ") after " << r.iterations
              << " iterations\n";
  }
  // Unknown and empty-memory names are refused; the node goes on looking for the last one.
  const auto unknown = find("teapot");
  EXPECT_FALSE(unknown.success);
  EXPECT_NE(unknown.message.find("teapot"), std::string::npos) << unknown.message;
  Recognition r;
  ASSERT_TRUE(send(msg, &r)) << "the node answers after a refused find";
  EXPECT_EQ(r.target, kObjects[b].label);
  EXPECT_EQ(list().total_views, 3);
  // Any object again.
  ASSERT_TRUE(find("").success);
  r = until([](const Recognition& r) { return r.state == Recognition::RECOGNIZED; });
  EXPECT_EQ(r.target, "");
  EXPECT_TRUE(r.label == kObjects[a].label || r.label == kObjects[b].label) << r.label;
  // Forgetting the object looked for drops the target.
  ASSERT_TRUE(find(kObjects[a].label).success);
  neurodyn::Forget forget;
  forget.request.label = kObjects[a].label;
  const auto fr = call("forget", forget).response;
  ASSERT_TRUE(fr.success) << fr.message;
  EXPECT_NE(fr.message.find("any object"), std::string::npos) << fr.message;
  ASSERT_TRUE(send(msg, &r));
  EXPECT_EQ(r.target, "");
  learnAll();
}

TEST_F(RecognizerNode, SaveLoadAndRestart) {
  learnAll();
  neurodyn::SaveLoad sl;
  sl.request.name = "backup.ndm";
  ASSERT_TRUE(call("save", sl).response.success);
  neurodyn::Forget forget;
  forget.request.label = kObjects[0].label;
  ASSERT_TRUE(call("forget", forget).response.success);
  EXPECT_EQ(list().total_views, 2);
  ASSERT_TRUE(call("load", sl).response.success);
  EXPECT_EQ(list().total_views, 3);
  expectRecognized(0, {135, 125});

  restartNodelet();
  if (HasFatalFailure()) return;
  EXPECT_EQ(list().total_views, 3) << "memory.ndm is loaded at start";
  expectRecognized(0, {120, 135});

  // A corrupt memory.ndm: set aside, start empty, then load the backup.
  const std::string dir = memoryDir();
  std::ofstream(dir + "/memory.ndm", std::ios::trunc) << "this is not a memory file";
  restartNodelet();
  if (HasFatalFailure()) return;
  EXPECT_EQ(list().total_views, 0);
  bool aside = false;
  for (const auto& entry : fs::directory_iterator(dir))
    aside |= entry.path().filename().string().rfind("memory.ndm.corrupt-", 0) == 0;
  EXPECT_TRUE(aside) << "the corrupt file is kept under another name";
  ASSERT_TRUE(call("load", sl).response.success);
  expectRecognized(2, {130, 130});
}

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_recognizer_node");
  return RUN_ALL_TESTS();
}
