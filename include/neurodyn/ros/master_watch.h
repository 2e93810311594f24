// neurodyn ROS edge: survives a restart of the ROS master.
//
// roscpp tells the master about a publisher, a subscriber or a service once, when the first handle of
// it in the process is made (TopicManager::advertise/subscribe, ServiceManager::advertiseService), and
// never again. A new master therefore knows nothing of a node that was running before it: the node's
// existing peer-to-peer connections keep carrying messages, but nobody new can find its topics or call
// its services, its subscribers never hear of new publishers, and the parameter server is empty.
// Recreating the handles does not fix this: a topic that still has another handle in the process (a
// second nodelet, image_transport, tf) is not registered again, and dropping the last handle of a
// publisher cuts the subscribers connected to it.
//
// MasterWatch polls the master (getPid, every `period`) from a thread of its own, so that a slow or
// vanished master never holds up the callbacks. While the master answers, it keeps a copy of the
// services this process provides (getSystemState) and of the parameters under the given namespaces.
// When the master answers again after not answering, or answers with another pid, it registers with it
// everything the process has, as it is now:
//   - every publication and subscription of the process (the process's own slave API:
//     getPublications, getSubscriptions), each subscription then told of the publishers the master
//     knows plus those it is connected to already (publisherUpdate), so no connection is dropped;
//   - every service of the copy that the process still provides;
//   - every parameter of the copy that the new master does not have (what was set on the new master
//     since it started is kept);
// then calls on_new_master. It covers the whole process (a nodelet manager: every nodelet in it and
// the manager's own services), so one watch per process is enough; two do the same work twice.
// Not covered: other processes (the `nodelet load` client of a nodelet, a rospy node) need their own.
#pragma once
#include <condition_variable>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <xmlrpcpp/XmlRpcValue.h>

namespace neurodyn {
namespace ros_edge {

class MasterWatch {
public:
  struct Options {
    double period = 1.0;                        // [s] between two polls of the master
    std::vector<std::string> param_namespaces;  // resolved names, kept across a restart
  };
  /// Starts polling at once (the first poll, made here, takes the first copy).
  MasterWatch(const Options& options, std::function<void()> on_new_master);
  /// Stops the thread; no on_new_master call runs after it returns.
  ~MasterWatch();
  MasterWatch(const MasterWatch&) = delete;
  MasterWatch& operator=(const MasterWatch&) = delete;

  /// How many times everything was registered with a new master.
  int reregistrations() const;

private:
  void run();
  void poll();
  void takeCopy();
  void reregister();

  Options options_;
  std::function<void()> on_new_master_;
  // Only the thread (and the constructor, before it starts) touch these.
  bool master_up_ = false;
  int master_pid_ = -1;
  std::vector<std::string> services_;                 // this process's, at the last copy
  std::map<std::string, XmlRpc::XmlRpcValue> params_;  // leaves under param_namespaces, by name

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_ = false;
  int reregistrations_ = 0;
  std::thread thread_;
};

}  // namespace ros_edge
}  // namespace neurodyn
