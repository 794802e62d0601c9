#include "dkff_localization/ros/master_watchdog.h"

#include <ros/master.h>
#include <ros/this_node.h>
#include <xmlrpcpp/XmlRpcValue.h>

namespace dkff_localization {

namespace {
constexpr double kQueryPeriodS = 0.5;
constexpr double kDeadlinePeriodS = 0.25;

/// One XML-RPC call to the master without waiting for it; the payload as a string ("" on failure).
std::string ask(const std::string& method, const std::string& arg) {
  XmlRpc::XmlRpcValue request, response, payload;
  request[0] = ros::this_node::getName();
  if (!arg.empty()) request[1] = arg;
  if (!ros::master::execute(method, request, response, payload, false)) return "";
  if (payload.getType() == XmlRpc::XmlRpcValue::TypeString) return static_cast<std::string>(payload);
  if (payload.getType() == XmlRpc::XmlRpcValue::TypeInt) return std::to_string(static_cast<int>(payload));
  return "";
}
}  // namespace

std::string MasterWatchdog::Judge::update(const std::string& identity, double now_s) {
  if (!started_) {
    started_ = true;
    last_answer_s_ = now_s;  // the node has just registered: the master was there
  }
  if (identity.empty()) return check(now_s);
  last_answer_s_ = now_s;
  if (identity_.empty()) identity_ = identity;
  if (identity != identity_) return "the ROS master was restarted (" + identity_ + " -> " + identity + ")";
  return "";
}

std::string MasterWatchdog::Judge::check(double now_s) const {
  if (!started_ || now_s - last_answer_s_ <= timeout_s_) return "";
  return "the ROS master has not answered for " + std::to_string(now_s - last_answer_s_) + " s";
}

std::string MasterWatchdog::queryIdentity() {
  // getPid alone could repeat after a restart; roscore's /run_id is a fresh UUID every time.
  const std::string pid = ask("getPid", "");
  if (pid.empty()) return "";
  const std::string run_id = ask("getParam", "/run_id");
  return (run_id.empty() ? std::string("no run_id") : run_id) + " pid " + pid;
}

MasterWatchdog::MasterWatchdog(double timeout_s, std::function<void(const std::string&)> on_trip)
    : state_(std::make_shared<State>(timeout_s)) {
  state_->on_trip = std::move(on_trip);
  query_thread_ = std::thread(&MasterWatchdog::queryLoop, state_);
  deadline_thread_ = std::thread(&MasterWatchdog::deadlineLoop, state_);
}

MasterWatchdog::~MasterWatchdog() {
  {
    std::lock_guard<std::mutex> lock(state_->mutex);
    state_->stopping = true;
  }
  state_->wake.notify_all();
  deadline_thread_.join();
  // A query blocked on an unreachable master can take minutes (TCP connect): it ends on its own, holding State.
  query_thread_.detach();
}

bool MasterWatchdog::State::trip(const std::string& reason) {
  if (stopping || tripped) return true;
  if (reason.empty()) return false;
  tripped = true;
  on_trip(reason);  // under the lock: the destructor cannot begin meanwhile (keep on_trip short)
  return true;
}

void MasterWatchdog::queryLoop(std::shared_ptr<State> state) {
  std::unique_lock<std::mutex> lock(state->mutex);
  while (!state->stopping && !state->tripped) {
    lock.unlock();
    const std::string identity = queryIdentity();
    lock.lock();
    if (state->trip(state->judge.update(identity, state->nowS()))) return;
    state->wake.wait_for(lock, std::chrono::duration<double>(kQueryPeriodS), [&] { return state->stopping; });
  }
}

void MasterWatchdog::deadlineLoop(std::shared_ptr<State> state) {
  std::unique_lock<std::mutex> lock(state->mutex);
  while (!state->stopping && !state->tripped) {
    state->wake.wait_for(lock, std::chrono::duration<double>(kDeadlinePeriodS), [&] { return state->stopping; });
    if (state->trip(state->judge.check(state->nowS()))) return;
  }
}

}  // namespace dkff_localization
