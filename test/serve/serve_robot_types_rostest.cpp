// rostests of the policy server with a robot's standard message types (test/serve/
// serve_robot_types.test runs every case): the cases start their own server with a model
// written here, whose data spec composes the observation from a nav_msgs/Odometry, a
// sensor_msgs/LaserScan and a tf source, and whose action is published as the spec's type:
//   - a geometry_msgs/Twist on /cmd_vel (the command topic remapped; the server in namespace
//     robot1, /tf and /tf_static global), equal to the policy evaluated here on the same
//     observation; a missing transform gives the safe action and a warning naming the tf source;
//     a reload with another command type is refused; as a node and as a nodelet (loaded into
//     this process, ~inline_callbacks as the launch files set it);
//   - a trajectory_msgs/JointTrajectory (joint names, one point, positions, time_from_start);
//   - in-process: the command messages of the other types (CommandOutput) and the refusals of a
//     tf source as trigger.
#include <geometry_msgs/Twist.h>
#include <geometry_msgs/TwistStamped.h>
#include <geometry_msgs/WrenchStamped.h>
#include <nav_msgs/Odometry.h>
#include <nodelet/loader.h>
#include <rosgraph_msgs/Log.h>
#include <sensor_msgs/LaserScan.h>
#include <tf2_msgs/TFMessage.h>
#include <trajectory_msgs/JointTrajectory.h>

#include <cmath>
#include <cstdlib>
#include <limits>

#include "../common/node_process.h"
#include "adr_imitation/ingest/data_spec.h"
#include "adr_imitation/ros/command_output.h"
#include "adr_imitation/ros/policy_server_input.h"
#include "serve_client.h"

namespace adr_imitation {
namespace {

using namespace serve_test;

// A policy_server_node started by the case, its output in a file.
class ServerProcess : public test_support::NodeProcess {
 public:
  explicit ServerProcess(const std::vector<std::string>& args)
      : NodeProcess(POLICY_SERVER_BIN, args,
                    temp_dir() + "/robot_server_" + std::to_string(++count_) + ".log") {}

 private:
  static inline int count_ = 0;
};

// Messages of one topic, recorded.
template <typename Message>
class Recorder {
 public:
  Recorder(ros::NodeHandle& node, const std::string& topic)
      : subscriber_(node.subscribe(topic, 100, &Recorder::on_message, this)) {}
  std::size_t size() {
    std::lock_guard<std::mutex> lock(mutex_);
    return messages_.size();
  }
  Message at(std::size_t index) {
    std::lock_guard<std::mutex> lock(mutex_);
    return messages_.at(index);
  }
  std::uint32_t publishers() const { return subscriber_.getNumPublishers(); }

 private:
  void on_message(const boost::shared_ptr<const Message>& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    messages_.push_back(*msg);
  }
  std::mutex mutex_;
  std::vector<Message> messages_;
  ros::Subscriber subscriber_;
};

// the observation part shared by the cases' models: odometry (position, heading, forward and
// turn rate), a scan of 8 rays in 4 sectors, and the robot's pose from the tf tree
const char* const kObservation =
    "observation:\n"
    "  - topic: /odom\n"
    "    type: nav_msgs/Odometry\n"
    "    fields: [position.x, position.y, orientation, linear.x, angular.z]\n"
    "    orientation: yaw\n"
    "  - topic: /scan\n"
    "    type: sensor_msgs/LaserScan\n"
    "    dim: 8\n"
    "    sectors: 4\n"
    "  - type: tf2_msgs/TFMessage\n"
    "    target_frame: odom\n"
    "    source_frame: base_link\n"
    "    fields: [translation.x, translation.y, rotation]\n"
    "    orientation: yaw\n"
    "max_slop: 0.05\n";
constexpr int kObservationDim = 6 + 4 + 4;

const char* const kTwistAction =
    "action:\n"
    "  topic: /cmd_vel\n"
    "  type: geometry_msgs/Twist\n"
    "  fields: [linear.x, angular.z]\n";

const char* const kTrajectoryAction =
    "action:\n"
    "  topic: /arm_controller/command\n"
    "  type: trajectory_msgs/JointTrajectory\n"
    "  joints: [shoulder, elbow]\n"
    "  fields: [positions]\n"
    "  time_from_start: 0.25\n";

std::string save_model_with_spec(const core::Model& base, const std::string& spec,
                                 const std::string& name) {
  core::Model model = base;
  model.data_spec = spec;
  const std::string path = temp_dir() + "/" + name;
  EXPECT_TRUE(core::save_model(path, model).ok);
  return path;
}

const core::Model& robot_model() {
  static const core::Model model = train_tiny_model(kObservationDim, 2, 7, false);
  return model;
}

geometry_msgs::Quaternion yaw_quaternion(double yaw) {
  geometry_msgs::Quaternion q;
  q.z = std::sin(0.5 * yaw);
  q.w = std::cos(0.5 * yaw);
  return q;
}

// The robot's side: odometry and scan in the server's namespace, the tf tree on /tf (odom ->
// base_footprint) and /tf_static (base_footprint -> base_link, latched).
class Robot {
 public:
  explicit Robot(const std::string& ns) : node_("/" + ns) {
    odom_pub_ = node_.advertise<nav_msgs::Odometry>("odom", 10);
    scan_pub_ = node_.advertise<sensor_msgs::LaserScan>("scan", 10);
    tf_pub_ = node_.advertise<tf2_msgs::TFMessage>("/tf", 10);
    tf_static_pub_ = node_.advertise<tf2_msgs::TFMessage>("/tf_static", 1, true);
    tf2_msgs::TFMessage statics;
    geometry_msgs::TransformStamped mount;
    mount.header.frame_id = "base_footprint";
    mount.child_frame_id = "base_link";
    mount.transform.translation.z = 0.2;
    mount.transform.rotation.w = 1.0;
    statics.transforms.push_back(mount);
    tf_static_pub_.publish(statics);
  }

  bool connected() const {
    return odom_pub_.getNumSubscribers() > 0 && scan_pub_.getNumSubscribers() > 0 &&
           tf_pub_.getNumSubscribers() > 0 && tf_static_pub_.getNumSubscribers() > 0;
  }

  // Step k at `stamp`: the transform (unless `with_tf` is false), the scan, then the odometry
  // that triggers the observation. Returns the observation the server should compose.
  Eigen::VectorXd step(int k, const ros::Time& stamp, bool with_tf) {
    const double yaw = -1.0 + 0.37 * k, tf_yaw = 0.5 - 0.29 * k;
    const double tx = 0.3 + 0.05 * k, ty = -0.2 + 0.02 * k;
    if (with_tf) {
      tf2_msgs::TFMessage tf;
      geometry_msgs::TransformStamped pose;
      pose.header.stamp = stamp;
      pose.header.frame_id = "odom";
      pose.child_frame_id = "base_footprint";
      pose.transform.translation.x = tx;
      pose.transform.translation.y = ty;
      pose.transform.rotation = yaw_quaternion(tf_yaw);
      tf.transforms.push_back(pose);
      tf_pub_.publish(tf);
    }
    sensor_msgs::LaserScan scan;
    scan.header.stamp = stamp;
    scan.range_min = 0.1f;
    scan.range_max = 10.0f;
    for (int i = 0; i < 8; ++i)
      scan.ranges.push_back(static_cast<float>(1.0 + 0.25 * ((i * 3 + k) % 8)));
    scan_pub_.publish(scan);
    // the scan and the transform are in before the trigger (the server waits for a scan
    // stamped like it, never for a transform: a late one would read as missing)
    ros::WallDuration(0.05).sleep();
    nav_msgs::Odometry odom;
    odom.header.stamp = stamp;
    odom.header.frame_id = "odom";
    odom.child_frame_id = "base_link";
    odom.pose.pose.position.x = 1.0 + 0.1 * k;
    odom.pose.pose.position.y = -0.5 + 0.03 * k;
    odom.pose.pose.orientation = yaw_quaternion(yaw);
    odom.twist.twist.linear.x = 0.2 + 0.01 * k;
    odom.twist.twist.angular.z = -0.1 * k;
    odom_pub_.publish(odom);

    Eigen::VectorXd observation(kObservationDim);
    observation << odom.pose.pose.position.x, odom.pose.pose.position.y, std::sin(yaw),
        std::cos(yaw), odom.twist.twist.linear.x, odom.twist.twist.angular.z, 0, 0, 0, 0, tx, ty,
        std::sin(tf_yaw), std::cos(tf_yaw);
    for (int s = 0; s < 4; ++s)
      observation(6 + s) = std::min(scan.ranges[2 * s], scan.ranges[2 * s + 1]);
    return observation;
  }

 private:
  ros::NodeHandle node_;
  ros::Publisher odom_pub_, scan_pub_, tf_pub_, tf_static_pub_;
};

// --- a mobile base: geometry_msgs/Twist on /cmd_vel ---

// The case, with the server as a node (its own process) or as a nodelet in this process.
void serve_twist(bool as_nodelet) {
  const std::string path = save_model_with_spec(
      robot_model(), std::string(kObservation) + kTwistAction, "twist.adrmodel");
  const std::string name = as_nodelet ? "twist_nodelet" : "twist_server";
  const std::vector<std::pair<std::string, std::string>> params = {
      {"model_path", path}, {"observation_input", "data_spec"}, {"safe_action", "zero"},
      {"clamp", "false"},   {"stale_timeout", "0.0"},           {"diagnostic_period", "0.2"}};
  ros::NodeHandle node;
  Recorder<rosgraph_msgs::Log> log(node, "/rosout");
  std::unique_ptr<ServerProcess> server;
  nodelet::Loader loader(false);
  if (as_nodelet) {
    // the parameters under the nodelet's name, as runtime_node.launch sets them (typed as
    // the command line's `_key:=value` would be)
    for (const auto& [key, value] : params) {
      const std::string where = "/robot1/" + name + "/" + key;
      char* end = nullptr;
      const double number = std::strtod(value.c_str(), &end);
      if (value == "true" || value == "false")
        ros::param::set(where, value == "true");
      else if (end != value.c_str() && *end == '\0')
        ros::param::set(where, number);
      else
        ros::param::set(where, value);
    }
    ros::param::set("/robot1/" + name + "/inline_callbacks", true);
    ASSERT_TRUE(loader.load("/robot1/" + name, "adr_imitation/PolicyServerNodelet",
                            {{"/robot1/adr/command", "/cmd_vel"}}, {}));
  } else {
    std::vector<std::string> args = {"__name:=" + name, "__ns:=/robot1", "adr/command:=/cmd_vel"};
    for (const auto& [key, value] : params)
      args.push_back("_" + key + ":=" + value);
    server = std::make_unique<ServerProcess>(args);
  }
  auto server_output = [&] { return server ? server->output() : std::string("(nodelet)"); };
  Recorder<geometry_msgs::Twist> commands(node, "/cmd_vel");
  Client client(false, "robot1", name);
  Robot robot("robot1");
  ASSERT_TRUE(wait_for([&] { return robot.connected() && commands.publishers() > 0; }, 20.0))
      << server_output();
  client.wait_for_diagnostic("command", "geometry_msgs/Twist [linear.x, angular.z] on /cmd_vel");

  // one step: the Action answering `stamp` and the Twist published with it
  int k = 0;
  auto step = [&](bool with_tf, std::vector<double>* action, geometry_msgs::Twist* twist) {
    const std::size_t before = commands.size();
    const ros::Time stamp(1000.0 + 0.1 * k);
    const Eigen::VectorXd observation = robot.step(k++, stamp, with_tf);
    EXPECT_TRUE(wait_for([&] { return client.answer_of(stamp, action); }, 5.0))
        << "no answer to the step stamped " << stamp << "\n"
        << server_output();
    EXPECT_TRUE(wait_for([&] { return commands.size() == before + 1; }, 5.0))
        << commands.size() << " commands, expected " << before + 1;
    if (commands.size() > before)
      *twist = commands.at(before);
    return observation;
  };

  std::vector<double> action;
  geometry_msgs::Twist twist;
  std::vector<double> first;
  for (int i = 0; i < 4; ++i) {
    const Eigen::VectorXd observation = step(true, &action, &twist);
    const Eigen::VectorXd expected = infer(robot_model(), observation);
    expect_near(action, expected, 1e-9);
    EXPECT_NEAR(twist.linear.x, expected(0), 1e-9);
    EXPECT_NEAR(twist.angular.z, expected(1), 1e-9);
    EXPECT_EQ(twist.linear.y, 0.0);
    EXPECT_EQ(twist.linear.z, 0.0);
    EXPECT_EQ(twist.angular.x, 0.0);
    EXPECT_EQ(twist.angular.y, 0.0);
    if (i == 0)
      first = {twist.linear.x, twist.angular.z};
    else
      EXPECT_NE(first, std::vector<double>({twist.linear.x, twist.angular.z}));
  }

  // /tf stops (the static mount stays): no transform within max_slop, the safe action (zero)
  // on /cmd_vel, and a warning naming the tf source with tf2's reason
  for (int i = 0; i < 2; ++i) {
    step(false, &action, &twist);
    EXPECT_EQ(action, std::vector<double>({0.0, 0.0}));
    EXPECT_EQ(twist.linear.x, 0.0);
    EXPECT_EQ(twist.angular.z, 0.0);
  }
  std::string warning;
  EXPECT_TRUE(wait_for(
      [&] {
        for (std::size_t i = 0; i < log.size() && warning.empty(); ++i) {
          const rosgraph_msgs::Log entry = log.at(i);
          if (entry.level == rosgraph_msgs::Log::WARN &&
              entry.msg.find("could not compose the observation") != std::string::npos)
            warning = entry.msg;
        }
        return !warning.empty();
      },
      5.0))
      << server_output();
  EXPECT_NE(warning.find("(tf2_msgs/TFMessage odom <- base_link: "), std::string::npos) << warning;
  EXPECT_NE(warning.find("extrapolation"), std::string::npos) << warning;
  EXPECT_NE(warning.find("published the safe action (zero)"), std::string::npos) << warning;
  client.wait_for_diagnostic("safe actions: incomplete_observation", "2");
  // /tf back: the policy again
  const Eigen::VectorXd observation = step(true, &action, &twist);
  EXPECT_NEAR(twist.angular.z, infer(robot_model(), observation)(1), 1e-9);

  // a model whose command is another type is refused, naming both; the running one serves on
  const std::string trajectory_path = save_model_with_spec(
      robot_model(), std::string(kObservation) + kTrajectoryAction, "twist_to_trajectory.adrmodel");
  const auto refused = client.load(trajectory_path);
  EXPECT_FALSE(refused.success);
  EXPECT_EQ(refused.message,
            trajectory_path +
                ": the model's command is trajectory_msgs/JointTrajectory [shoulder.positions, "
                "elbow.positions], time_from_start 0.25 s, the server publishes "
                "geometry_msgs/Twist [linear.x, angular.z] on /cmd_vel (the command publisher "
                "is fixed; restart the server to serve another command) (the running policy "
                "keeps serving)");
  // so is another mapping of the same type; the same mapping in other words is not
  const std::string swapped_path = save_model_with_spec(
      robot_model(),
      std::string(kObservation) +
          "action: {topic: /cmd_vel, type: geometry_msgs/Twist, fields: [angular.z, linear.x]}\n",
      "swapped.adrmodel");
  const auto swapped = client.load(swapped_path);
  EXPECT_FALSE(swapped.success);
  EXPECT_NE(swapped.message.find("the model's command is geometry_msgs/Twist [angular.z, "
                                 "linear.x], the server publishes geometry_msgs/Twist "
                                 "[linear.x, angular.z] on /cmd_vel"),
            std::string::npos)
      << swapped.message;
  const auto same = client.load(path);
  EXPECT_TRUE(same.success) << same.message;
  const Eigen::VectorXd again = step(true, &action, &twist);
  EXPECT_NEAR(twist.linear.x, infer(robot_model(), again)(0), 1e-9);
}

TEST(ServeRobotTypes, TwistFromOdometryScanAndTfOnCmdVel) {
  serve_twist(false);
}

TEST(ServeRobotTypes, TwistFromOdometryScanAndTfOnCmdVelAsNodelet) {
  serve_twist(true);
}

// --- an arm: trajectory_msgs/JointTrajectory ---

TEST(ServeRobotTypes, JointTrajectoryCommand) {
  const std::string path = save_model_with_spec(
      robot_model(), std::string(kObservation) + kTrajectoryAction, "trajectory.adrmodel");
  ServerProcess server({"__name:=arm_server", "__ns:=/arm", "adr/command:=/arm_controller/command",
                        "_model_path:=" + path, "_safe_action:=zero", "_clamp:=false",
                        "_stale_timeout:=0.0", "_diagnostic_period:=0.2"});
  ros::NodeHandle node;
  Recorder<trajectory_msgs::JointTrajectory> commands(node, "/arm_controller/command");
  Client client(false, "arm", "arm_server");
  Robot robot("arm");
  ASSERT_TRUE(wait_for([&] { return robot.connected() && commands.publishers() > 0; }, 20.0))
      << server.output();
  for (int k = 0; k < 3; ++k) {
    const std::size_t before = commands.size();
    const ros::Time stamp(2000.0 + 0.1 * k);
    const Eigen::VectorXd expected = infer(robot_model(), robot.step(k, stamp, true));
    std::vector<double> action;
    ASSERT_TRUE(wait_for([&] { return client.answer_of(stamp, &action); }, 5.0)) << server.output();
    expect_near(action, expected, 1e-9);
    ASSERT_TRUE(wait_for([&] { return commands.size() == before + 1; }, 5.0));
    const trajectory_msgs::JointTrajectory command = commands.at(before);
    EXPECT_EQ(command.header.stamp, ros::Time());  // start now
    EXPECT_EQ(command.joint_names, std::vector<std::string>({"shoulder", "elbow"}));
    ASSERT_EQ(command.points.size(), 1u);
    const trajectory_msgs::JointTrajectoryPoint& point = command.points.front();
    expect_near(point.positions, expected, 1e-9);
    EXPECT_TRUE(point.velocities.empty());
    EXPECT_TRUE(point.accelerations.empty());
    EXPECT_TRUE(point.effort.empty());
    EXPECT_EQ(point.time_from_start, ros::Duration(0.25));
  }
}

// --- in-process: the other command types, and the trigger rules ---

// A CommandOutput of `spec` (YAML of an action, over the shared observation) on `topic`,
// publishing `values` once; the message received.
template <typename Message>
Message publish_once(const std::string& action_yaml, const std::vector<double>& values,
                     const ros::Time& stamp, std::string* description = nullptr) {
  const ingest::DataSpecResult parsed =
      ingest::parse_data_spec(std::string(kObservation) + action_yaml);
  EXPECT_TRUE(parsed.ok) << parsed.error;
  ros_serve::CommandOutput output(&parsed.spec.action, static_cast<int>(values.size()));
  if (description != nullptr)
    *description = output.describe();
  static int count = 0;
  const std::string topic = "/command_output_test_" + std::to_string(++count);
  ros::NodeHandle node;
  Recorder<Message> received(node, topic);
  output.advertise(node, topic, 10);
  EXPECT_TRUE(wait_for([&] { return received.publishers() > 0; }, 10.0));
  output.publish(values.data(), values.size(), stamp);
  EXPECT_TRUE(wait_for([&] { return received.size() == 1; }, 5.0));
  return received.size() > 0 ? received.at(0) : Message();
}

TEST(ServeRobotTypes, CommandOutputBuildsEachType) {
  const ros::Time stamp(1234.5);
  std::string description;
  const auto twist_stamped = publish_once<geometry_msgs::TwistStamped>(
      "action: {topic: /c, type: geometry_msgs/TwistStamped, fields: [angular, linear.x]}\n",
      {0.1, 0.2, 0.3, 0.4}, stamp, &description);
  EXPECT_EQ(description, "geometry_msgs/TwistStamped [angular.x, angular.y, angular.z, linear.x]");
  EXPECT_EQ(twist_stamped.header.stamp, stamp);
  EXPECT_EQ(twist_stamped.twist.angular.x, 0.1);
  EXPECT_EQ(twist_stamped.twist.angular.y, 0.2);
  EXPECT_EQ(twist_stamped.twist.angular.z, 0.3);
  EXPECT_EQ(twist_stamped.twist.linear.x, 0.4);
  EXPECT_EQ(twist_stamped.twist.linear.y, 0.0);

  const auto wrench = publish_once<geometry_msgs::WrenchStamped>(
      "action: {topic: /c, type: geometry_msgs/WrenchStamped, fields: [force.z, torque.x]}\n",
      {-1.5, 2.5}, stamp);
  EXPECT_EQ(wrench.header.stamp, stamp);
  EXPECT_EQ(wrench.wrench.force.z, -1.5);
  EXPECT_EQ(wrench.wrench.torque.x, 2.5);
  EXPECT_EQ(wrench.wrench.force.x, 0.0);

  const auto joints = publish_once<sensor_msgs::JointState>(
      "action: {topic: /c, type: sensor_msgs/JointState, joints: [a, b], fields: [position, "
      "effort]}\n",
      {1.0, 2.0, 3.0, 4.0}, stamp, &description);
  EXPECT_EQ(description, "sensor_msgs/JointState [a.position, b.position, a.effort, b.effort]");
  EXPECT_EQ(joints.header.stamp, stamp);
  EXPECT_EQ(joints.name, std::vector<std::string>({"a", "b"}));
  EXPECT_EQ(joints.position, std::vector<double>({1.0, 2.0}));
  EXPECT_TRUE(joints.velocity.empty());
  EXPECT_EQ(joints.effort, std::vector<double>({3.0, 4.0}));

  // a teleoperation label: the Joy's axes, published as its output type
  const auto from_joy = publish_once<geometry_msgs::Twist>(
      "action: {topic: /joy, type: sensor_msgs/Joy, axes: [1, 3], scale: [0.5, 1.0],\n"
      "         output: {type: geometry_msgs/Twist, fields: [linear.x, angular.z]}}\n",
      {0.7, -0.3}, stamp, &description);
  EXPECT_EQ(description, "geometry_msgs/Twist [linear.x, angular.z]");
  EXPECT_EQ(from_joy.linear.x, 0.7);
  EXPECT_EQ(from_joy.angular.z, -0.3);
  const auto joy_array = publish_once<std_msgs::Float64MultiArray>(
      "action: {topic: /joy, type: sensor_msgs/Joy, axes: [0, 1]}\n", {0.25, 0.5}, stamp,
      &description);
  EXPECT_EQ(description, "std_msgs/Float64MultiArray");
  EXPECT_EQ(joy_array.data, std::vector<double>({0.25, 0.5}));
  // adr_imitation/Action: the Float64MultiArray of old (the Action itself is on ~action_topic)
  const auto array = publish_once<std_msgs::Float64MultiArray>(
      "action: {topic: /a, type: adr_imitation/Action}\n", {1.0, -1.0, 0.5}, stamp, &description);
  EXPECT_EQ(description, "std_msgs/Float64MultiArray");
  EXPECT_EQ(array.data, std::vector<double>({1.0, -1.0, 0.5}));
}

TEST(ServeRobotTypes, CommandOutputChecksAModelsCommand) {
  const ingest::DataSpecResult parsed =
      ingest::parse_data_spec(std::string(kObservation) + kTwistAction);
  ASSERT_TRUE(parsed.ok) << parsed.error;
  const ros_serve::CommandOutput output(&parsed.spec.action, 2);
  core::Model model = robot_model();
  // the same components in other words
  model.data_spec = std::string(kObservation) +
                    "action: {topic: /other, type: geometry_msgs/Twist, fields: [linear.x, "
                    "angular.z]}\n";
  EXPECT_EQ(output.check_model(model), "");
  // no data spec: a Float64MultiArray
  model.data_spec.clear();
  EXPECT_EQ(output.check_model(model),
            "the model's command is std_msgs/Float64MultiArray, the server publishes "
            "geometry_msgs/Twist [linear.x, angular.z] (the command publisher is fixed; restart "
            "the server to serve another command)");
  // a command of three values for a model of two
  model.data_spec = std::string(kObservation) +
                    "action: {topic: /c, type: geometry_msgs/Twist, fields: [linear]}\n";
  std::string error;
  EXPECT_EQ(ros_serve::CommandOutput::for_model(model, &error), nullptr);
  EXPECT_EQ(error,
            "the model has 2 action values, its command geometry_msgs/Twist [linear.x, linear.y, "
            "linear.z] carries 3");
}

TEST(ServeRobotTypes, ATfSourceNeverTriggers) {
  const std::string action = "action: {topic: /a, type: adr_imitation/Action}\n";
  const std::string tf_first =
      "observation:\n"
      "  - {type: tf2_msgs/TFMessage, target_frame: odom, source_frame: base_link}\n"
      "  - {topic: /odom, type: nav_msgs/Odometry}\n";
  std::string error;
  // the first message source triggers by default
  const auto input = ros_serve::make_data_spec_input(tf_first + action, "", 1, &error);
  ASSERT_NE(input, nullptr) << error;
  EXPECT_EQ(input->describe(),
            "data spec composer over tf2_msgs/TFMessage odom <- base_link, nav_msgs/Odometry on "
            "/odom (triggered by source 2)");
  EXPECT_EQ(ros_serve::make_data_spec_input(tf_first + action, "/tf", 1, &error), nullptr);
  EXPECT_EQ(error,
            "~trigger_topic '/tf' is a tf source (tf2_msgs/TFMessage odom <- base_link): "
            "transforms are looked up at a trigger's time and cannot trigger; name a message "
            "source of the data spec");
  const std::string only_tf =
      "observation:\n"
      "  - {type: tf2_msgs/TFMessage, target_frame: odom, source_frame: base_link}\n";
  EXPECT_EQ(ros_serve::make_data_spec_input(only_tf + action, "", 1, &error), nullptr);
  EXPECT_EQ(error,
            "data spec: every observation source is a tf source (tf2_msgs/TFMessage); the server "
            "needs a message source whose messages trigger the observations");
}

}  // namespace
}  // namespace adr_imitation

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "serve_robot_types_rostest");
  ros::NodeHandle node;
  ros::AsyncSpinner spinner(2);  // the recorders' callbacks (the Client spins its own)
  spinner.start();
  const int result = RUN_ALL_TESTS();
  spinner.stop();
  return result;
}
