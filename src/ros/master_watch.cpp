#include "neurodyn/ros/master_watch.h"

#include <chrono>
#include <set>

#include <ros/connection_manager.h>
#include <ros/master.h>
#include <ros/network.h>
#include <ros/ros.h>
#include <ros/service_manager.h>
#include <ros/xmlrpc_manager.h>

namespace neurodyn {
namespace ros_edge {

namespace {

using XmlRpc::XmlRpcValue;

// A call to the master that neither waits for it nor logs when it does not answer.
bool master(const std::string& method, XmlRpcValue args, XmlRpcValue& payload) {
  XmlRpcValue response;
  return ros::master::execute(method, args, response, payload, false);
}

XmlRpcValue args(std::initializer_list<XmlRpcValue> rest) {
  XmlRpcValue a;
  a[0] = ros::this_node::getName();
  int i = 1;
  for (const XmlRpcValue& v : rest) a[i++] = v;
  return a;
}

// A call to this process's own slave API (the XML-RPC server every ROS node runs).
bool self(const std::string& method, XmlRpcValue a, XmlRpcValue& payload) {
  const ros::XMLRPCManagerPtr& xmlrpc = ros::XMLRPCManager::instance();
  std::string host;
  uint32_t port = 0;
  if (!ros::network::splitURI(xmlrpc->getServerURI(), host, port)) return false;
  XmlRpc::XmlRpcClient* client = xmlrpc->getXMLRPCClient(host, static_cast<int>(port), "/");
  XmlRpcValue response;
  const bool ok = client->execute(method.c_str(), a, response) &&
                  xmlrpc->validateXmlrpcResponse(method, response, payload);
  xmlrpc->releaseXMLRPCClient(client);
  return ok;
}

void flatten(const std::string& name, XmlRpcValue& value, std::map<std::string, XmlRpcValue>& out) {
  if (value.getType() == XmlRpcValue::TypeStruct && value.size() > 0) {
    for (auto& [key, child] : value) flatten(name + "/" + key, child, out);
  } else {
    out[name] = value;
  }
}

std::string serviceUri() {
  return "rosrpc://" + ros::network::getHost() + ":" + std::to_string(ros::ConnectionManager::instance()->getTCPPort());
}

}  // namespace

MasterWatch::MasterWatch(const Options& options, std::function<void()> on_new_master)
    : options_(options), on_new_master_(std::move(on_new_master)) {
  poll();
  thread_ = std::thread([this] { run(); });
}

MasterWatch::~MasterWatch() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

int MasterWatch::reregistrations() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return reregistrations_;
}

void MasterWatch::run() {
  const auto period = std::chrono::duration<double>(options_.period);
  std::unique_lock<std::mutex> lock(mutex_);
  while (!wake_.wait_for(lock, period, [this] { return stop_; })) {
    lock.unlock();
    try {
      poll();
    } catch (const std::exception& e) {
      ROS_ERROR_THROTTLE(10.0, "neurodyn master watch: %s", e.what());
    }
    lock.lock();
  }
}

void MasterWatch::poll() {
  if (ros::isShuttingDown()) return;
  XmlRpcValue pid;
  if (!master("getPid", args({}), pid) || pid.getType() != XmlRpcValue::TypeInt) {
    if (master_up_)
      ROS_WARN("neurodyn master watch: the master at %s does not answer; connections made keep working, "
               "new ones wait for it", ros::master::getURI().c_str());
    master_up_ = false;
    return;
  }
  const bool seen_before = master_pid_ != -1;
  const bool fresh = seen_before && (!master_up_ || static_cast<int>(pid) != master_pid_);
  master_up_ = true;
  master_pid_ = static_cast<int>(pid);
  if (fresh) reregister();
  takeCopy();
}

void MasterWatch::takeCopy() {
  XmlRpcValue state;
  if (master("getSystemState", args({}), state) && state.getType() == XmlRpcValue::TypeArray && state.size() == 3) {
    std::vector<std::string> services;
    XmlRpcValue& listed = state[2];
    for (int i = 0; i < listed.size(); ++i)
      for (int j = 0; j < listed[i][1].size(); ++j)
        if (static_cast<std::string>(listed[i][1][j]) == ros::this_node::getName())
          services.push_back(static_cast<std::string>(listed[i][0]));
    services_ = std::move(services);
  }
  std::map<std::string, XmlRpcValue> params;
  for (const std::string& ns : options_.param_namespaces) {
    XmlRpcValue has, value;
    if (!master("hasParam", args({ns}), has)) return;  // keep the previous copy whole
    if (!static_cast<bool>(has)) continue;
    if (!master("getParam", args({ns}), value)) return;
    flatten(ns, value, params);
  }
  params_ = std::move(params);
}

void MasterWatch::reregister() {
  const std::string me = ros::XMLRPCManager::instance()->getServerURI();
  int params = 0, publications = 0, subscriptions = 0, services = 0;
  XmlRpcValue ignored;
  // Parameters first, so that whatever is started by the topics below finds them.
  for (const auto& [name, value] : params_) {
    XmlRpcValue has;
    if (master("hasParam", args({name}), has) && !static_cast<bool>(has) &&
        master("setParam", args({name, value}), ignored))
      ++params;
  }
  XmlRpcValue pubs, subs, bus;
  if (self("getPublications", args({}), pubs))
    for (int i = 0; i < pubs.size(); ++i)
      if (master("registerPublisher", args({pubs[i][0], pubs[i][1], me}), ignored)) ++publications;
  // The publishers each subscription is connected to now (inbound links: [id, publisher URI, "i", ...]).
  std::map<std::string, std::set<std::string>> connected;
  if (self("getBusInfo", args({}), bus))
    for (int i = 0; i < bus.size(); ++i)
      if (bus[i].size() > 4 && static_cast<std::string>(bus[i][2]) == "i")
        connected[static_cast<std::string>(bus[i][4])].insert(static_cast<std::string>(bus[i][1]));
  if (self("getSubscriptions", args({}), subs))
    for (int i = 0; i < subs.size(); ++i) {
      const std::string topic = subs[i][0];
      XmlRpcValue known;
      if (!master("registerSubscriber", args({topic, subs[i][1], me}), known)) continue;
      ++subscriptions;
      std::set<std::string> uris = connected[topic];
      for (int k = 0; k < known.size(); ++k) uris.insert(static_cast<std::string>(known[k]));
      uris.erase(me);
      XmlRpcValue list;
      list.setSize(0);
      int k = 0;
      for (const std::string& u : uris) list[k++] = u;
      XmlRpcValue update;
      update[0] = std::string("/master");
      update[1] = topic;
      update[2] = list;
      self("publisherUpdate", update, ignored);
    }
  for (const std::string& name : services_)
    if (ros::ServiceManager::instance()->lookupServicePublication(name) &&
        master("registerService", args({name, serviceUri(), me}), ignored))
      ++services;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++reregistrations_;
  }
  ROS_INFO("neurodyn master watch: a new master (pid %d) at %s: registered %d publications, %d subscriptions, "
           "%d services and restored %d parameters", master_pid_, ros::master::getURI().c_str(), publications,
           subscriptions, services, params);
  if (on_new_master_) on_new_master_();
}

}  // namespace ros_edge
}  // namespace neurodyn
