// The client side of the policy server's rostests: tiny models trained in-process, and a Client
// that publishes observations, records the answers, OOD scores and diagnostics of one server
// (in any namespace) and calls its ~load_policy.
#pragma once

#include <adr_imitation/Action.h>
#include <adr_imitation/LoadPolicy.h>
#include <adr_imitation/Observation.h>
#include <adr_imitation/OodScore.h>
#include <diagnostic_msgs/DiagnosticArray.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Float64MultiArray.h>
#include <std_msgs/String.h>

#include <atomic>
#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>
#include <vector>

#include "../common/wait_for.h"
#include "adr_imitation/core/policy_runtime.h"
#include "test_models.h"

namespace adr_imitation::serve_test {

using test_support::wait_for;

inline std::string temp_dir() {
  static const std::string dir = [] {
    char pattern[] = "/tmp/serve_rostest_XXXXXX";
    return std::string(mkdtemp(pattern));
  }();
  return dir;
}

// models shared by the cases of one process
struct Models {
  core::Model a, b, other_dims;
  std::string a_path, b_path, other_path, truncated_path;
};
inline const Models& models() {
  static const Models m = [] {
    Models out;
    out.a = serve_test::train_tiny_model(4, 2, 1);
    out.b = serve_test::train_tiny_model(4, 2, 2);
    out.other_dims = serve_test::train_tiny_model(5, 2, 3, false);
    out.a_path = temp_dir() + "/a.adrmodel";
    out.b_path = temp_dir() + "/b.adrmodel";
    out.other_path = temp_dir() + "/other.adrmodel";
    out.truncated_path = temp_dir() + "/truncated.adrmodel";
    EXPECT_TRUE(core::save_model(out.a_path, out.a).ok);
    EXPECT_TRUE(core::save_model(out.b_path, out.b).ok);
    EXPECT_TRUE(core::save_model(out.other_path, out.other_dims).ok);
    const std::string bytes = core::serialize_model(out.b);
    std::ofstream(out.truncated_path, std::ios::binary) << bytes.substr(0, bytes.size() - 100);
    return out;
  }();
  return m;
}

inline Eigen::VectorXd infer(const core::Model& model, const Eigen::VectorXd& observation) {
  const core::PolicyRuntime runtime(model);
  Eigen::VectorXd action(runtime.action_dim());
  runtime.act(observation, action);
  return action;
}

// The other side of the server: publishes observations, records actions, OOD scores and
// diagnostics.
class Client {
 public:
  /// `ns`: the namespace the server runs in ("" = global, "robot1"); `server` its node name.
  explicit Client(bool observation_topic = true, const std::string& ns = "",
                  const std::string& server = "policy_server")
      : node_(ns.empty() ? std::string("/") : "/" + ns),
        server_(node_.resolveName(server)),
        load_service_(server_ + "/load_policy") {
    const auto hints = ros::TransportHints().tcpNoDelay();
    observation_pub_ = node_.advertise<adr_imitation::Observation>("adr/observation", 1000);
    action_sub_ = node_.subscribe("adr/action", 1000, &Client::on_action, this, hints);
    command_sub_ = node_.subscribe("adr/command", 1000, &Client::on_command, this, hints);
    ood_sub_ = node_.subscribe(server_ + "/ood", 1000, &Client::on_ood, this, hints);
    diagnostics_sub_ = node_.subscribe("/diagnostics", 10, &Client::on_diagnostics, this);
    model_pub_ = node_.advertise<std_msgs::String>("adr_trainer/model_updates", 1, true);
    spinner_.start();
    EXPECT_TRUE(ros::service::waitForService(load_service_, ros::Duration(20.0)));
    EXPECT_TRUE(wait_for(
        [&] {
          return (!observation_topic || observation_pub_.getNumSubscribers() > 0) &&
                 action_sub_.getNumPublishers() > 0;
        },
        20.0));
  }

  // Stops the spinner (joining its threads) before the members its callbacks write are
  // destroyed: the server keeps publishing (the stale watchdog at 50 Hz) while a case ends.
  ~Client() { spinner_.stop(); }

  adr_imitation::LoadPolicy::Response load(const std::string& path) {
    adr_imitation::LoadPolicy srv;
    srv.request.path = path;
    EXPECT_TRUE(ros::service::call(load_service_, srv));
    return srv.response;
  }

  ros::Time next_stamp() { return ros::Time(100.0 + 0.001 * static_cast<double>(++stamps_)); }

  void send(const Eigen::VectorXd& observation, const ros::Time& stamp) {
    adr_imitation::Observation msg;
    msg.header.stamp = stamp;
    msg.data.assign(observation.data(), observation.data() + observation.size());
    observation_pub_.publish(msg);
  }

  // sends and waits for the Action answering it
  std::vector<double> ask(const Eigen::VectorXd& observation, double timeout = 5.0) {
    const ros::Time stamp = next_stamp();
    send(observation, stamp);
    std::vector<double> answer;
    EXPECT_TRUE(wait_for([&] { return answer_of(stamp, &answer); }, timeout))
        << "no answer to the observation stamped " << stamp;
    return answer;
  }

  bool answer_of(const ros::Time& stamp, std::vector<double>* out) {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = answers_.find(stamp);
    if (it == answers_.end())
      return false;
    *out = it->second;
    return true;
  }

  std::size_t action_count() {
    std::lock_guard<std::mutex> lock(mutex_);
    return actions_.size();
  }
  std::vector<adr_imitation::Action> actions() {
    std::lock_guard<std::mutex> lock(mutex_);
    return actions_;
  }
  std::size_t command_count() {
    std::lock_guard<std::mutex> lock(mutex_);
    return commands_;
  }
  std::vector<adr_imitation::OodScore> ood() {
    std::lock_guard<std::mutex> lock(mutex_);
    return ood_;
  }
  void clear() {
    std::lock_guard<std::mutex> lock(mutex_);
    actions_.clear();
    ood_.clear();
  }
  // a key of the server's diagnostics ("" until seen)
  std::string diagnostic(const std::string& key) {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = diagnostics_.find(key);
    return it == diagnostics_.end() ? std::string() : it->second;
  }
  void wait_for_diagnostic(const std::string& key, const std::string& value) {
    EXPECT_TRUE(wait_for([&] { return diagnostic(key) == value; }, 5.0))
        << key << " = '" << diagnostic(key) << "', expected '" << value << "' (observations "
        << diagnostic("observations") << ", policy actions " << diagnostic("policy actions") << ")";
  }
  void announce(const std::string& path) {
    std_msgs::String msg;
    msg.data = path;
    model_pub_.publish(msg);
  }

 private:
  void on_action(const adr_imitation::Action::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    actions_.push_back(*msg);
    answers_[msg->observation_stamp] = msg->data;
  }
  void on_command(const std_msgs::Float64MultiArray::ConstPtr&) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++commands_;
  }
  void on_ood(const adr_imitation::OodScore::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    ood_.push_back(*msg);
  }
  void on_diagnostics(const diagnostic_msgs::DiagnosticArray::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    // "<node name>: policy server" (the node name without its leading slash)
    const std::string name = server_.substr(1) + ": policy server";
    for (const auto& status : msg->status) {
      if (status.name != name)
        continue;
      diagnostics_["level"] = std::to_string(static_cast<int>(status.level));
      diagnostics_["message"] = status.message;
      for (const auto& kv : status.values)
        diagnostics_[kv.key] = kv.value;
    }
  }

  ros::NodeHandle node_;
  std::string server_, load_service_;
  ros::AsyncSpinner spinner_{2};
  ros::Publisher observation_pub_, model_pub_;
  ros::Subscriber action_sub_, command_sub_, ood_sub_, diagnostics_sub_;
  std::mutex mutex_;
  std::vector<adr_imitation::Action> actions_;
  std::map<ros::Time, std::vector<double>> answers_;
  std::vector<adr_imitation::OodScore> ood_;
  std::map<std::string, std::string> diagnostics_;
  std::size_t commands_ = 0;
  long stamps_ = 0;
};

inline Eigen::VectorXd typical_state(const core::Model& model, double offset = 0.0) {
  return model.normalizer.state_mean + offset * model.normalizer.state_scale;
}

inline void expect_near(const std::vector<double>& actual, const Eigen::VectorXd& expected,
                        double tolerance = 1e-12) {
  ASSERT_EQ(actual.size(), static_cast<std::size_t>(expected.size()));
  for (int i = 0; i < expected.size(); ++i)
    EXPECT_NEAR(actual[i], expected(i), tolerance) << "value " << i;
}

inline std::string read_text(const std::string& path) {
  std::ifstream file(path);
  std::ostringstream text;
  text << file.rdbuf();
  return text.str();
}

}  // namespace adr_imitation::serve_test
