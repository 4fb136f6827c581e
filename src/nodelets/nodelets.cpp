// The three runtime nodes as nodelets, for one process with the user's own nodelets (a driver,
// perception): the node classes are the same as the executables', these shells only give them
// the nodelet's handles and threads. Messages between nodelets of one manager go by shared
// pointer, without serialisation.
//
// Threads (docs/nodelets.md):
//   SimNodelet           the simulation loop on a thread of its own (not onInit's, which
//                        must return); subscriptions and services on the node's own queue,
//                        served by two spinner threads of its own
//   PolicyServerNodelet  the control path (observation callbacks, timers) on the nodelet's
//                        single-threaded queue, served by the manager's worker threads one
//                        callback at a time; the loader and OOD threads as in the node.
//                        With ~realtime_priority the control path moves to a SCHED_FIFO
//                        thread of the server's own (the manager's workers keep diagnostics),
//                        and the manager's memory is locked
// With ~inline_callbacks (set by the launch files with use_nodelets) the simulator's actions
// and the server's observations are handled in the thread that delivers them whenever the node
// is free: the round trip becomes nested function calls (ros_common::InlineCallbackQueue).
//   EvaluatorNodelet     its result queue served by a thread of its own
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <memory>
#include <thread>
#include <utility>

#include "adr_imitation/ros/evaluator_node.h"
#include "adr_imitation/ros/policy_server.h"
#include "adr_imitation/ros/sim_node.h"

namespace adr_imitation::nodelets {

// A nodelet whose node class has a run() loop: the loop gets a thread of its own (onInit must
// return), and unloading stops it and waits for it.
template <typename Node>
class LoopNodelet : public nodelet::Nodelet {
 public:
  ~LoopNodelet() override {
    if (node_)
      node_->stop();
    if (loop_.joinable())
      loop_.join();
  }

 protected:
  template <typename Loop>
  void start_loop(Loop&& loop) {
    loop_ = std::thread(std::forward<Loop>(loop));
  }
  std::unique_ptr<Node> node_;

 private:
  std::thread loop_;
};

class SimNodelet : public LoopNodelet<ros_sim::SimNode> {
 private:
  void onInit() override {
    node_ = std::make_unique<ros_sim::SimNode>(getNodeHandle(), getPrivateNodeHandle());
    if (!node_->ok()) {
      NODELET_FATAL("adr sim: %s", node_->error().c_str());
      return;
    }
    start_loop([this] { node_->run(); });
  }
};

class PolicyServerNodelet : public nodelet::Nodelet {
 private:
  void onInit() override {
    server_ =
        std::make_unique<ros_serve::PolicyServerNode>(getNodeHandle(), getPrivateNodeHandle());
    // a failed start leaves the nodelet idle (the manager may hold the user's other nodelets)
    if (!server_->ok()) {
      NODELET_FATAL("adr policy server: %s", server_->error().c_str());
      server_.reset();
    }
  }

  std::unique_ptr<ros_serve::PolicyServerNode> server_;
};

class EvaluatorNodelet : public LoopNodelet<ros_eval::EvaluatorNode> {
 private:
  void onInit() override {
    node_ = std::make_unique<ros_eval::EvaluatorNode>(getNodeHandle(), getPrivateNodeHandle());
    start_loop([this] {
      const bool done = node_->run();
      // a nodelet has no exit code for roslaunch to see: with ~end_launch a failed evaluation
      // (a timeout, an unwritable CSV) ends the launch too, its error in the log; not an
      // unload or a shutdown, which also make run() return false
      if (!done && node_->end_launch() && !node_->stopped() && ros::ok())
        node_->end_parent_launch();
    });
  }
};

}  // namespace adr_imitation::nodelets

PLUGINLIB_EXPORT_CLASS(adr_imitation::nodelets::SimNodelet, nodelet::Nodelet)
PLUGINLIB_EXPORT_CLASS(adr_imitation::nodelets::PolicyServerNodelet, nodelet::Nodelet)
PLUGINLIB_EXPORT_CLASS(adr_imitation::nodelets::EvaluatorNodelet, nodelet::Nodelet)
