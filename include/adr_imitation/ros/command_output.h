// What the policy server publishes on its command topic: the action vector as the message type
// the model's data spec names for it (ingest::ActionSource::output_type()), built with the
// spec's mapping, from a pool of preallocated messages published by pointer (no allocation per
// command once the messages' arrays have their size).
//
//   geometry_msgs/Twist, TwistStamped, WrenchStamped: the components named by
//       ingest::action_value_names() ("linear.x", "angular.z"), the others 0; a stamped type
//       carries the observation's stamp (header.frame_id stays empty: the spec names none).
//   sensor_msgs/JointState: name = the joints, the selected fields (position, velocity,
//       effort) filled, the others empty; stamped with the observation's stamp.
//   trajectory_msgs/JointTrajectory: joint_names = the joints, one point with the selected
//       fields and the spec's time_from_start; header.stamp zero, "start now" (ros_controllers'
//       joint_trajectory_controller then starts the trajectory when it receives it, so that a
//       command is never partly in the past because of the observation's latency or of clocks
//       that differ between machines).
//   std_msgs/Float64MultiArray, adr_imitation/Action, and a model without a data spec: a
//       Float64MultiArray of the whole vector, as the server always published it (the
//       adr_imitation/Action goes on ~action_topic, as always).
//   sensor_msgs/Joy (a teleoperation label): its `output` type, fields and joints.
//
// The publisher is fixed once advertised: a model whose command differs (another type, other
// components, joints or time_from_start) is refused by check_model().
#pragma once

#include <ros/node_handle.h>
#include <ros/publisher.h>
#include <ros/time.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "adr_imitation/core/model.h"
#include "adr_imitation/ingest/data_spec.h"

namespace adr_imitation::ros_serve {

class CommandOutput {
 public:
  /// The command of a parsed data spec's `action` (null: a model without a data spec, a
  /// Float64MultiArray). `action_dim` is the number of values the model produces (0: not known
  /// yet, e.g. from ~data_spec_file); it sizes the pooled messages up front.
  explicit CommandOutput(const ingest::ActionSource* action, int action_dim = 0);
  ~CommandOutput();
  CommandOutput(const CommandOutput&) = delete;
  CommandOutput& operator=(const CommandOutput&) = delete;

  /// The command of `model` (its data spec's action, or a Float64MultiArray without one); null
  /// with `error` set when its data spec does not parse or the command carries another number
  /// of values than the model's actions.
  static std::unique_ptr<CommandOutput> for_model(const core::Model& model, std::string* error);
  /// The command of the data spec in file `path` (~data_spec_file); null with `error` set when
  /// it cannot be read ("cannot read 'PATH'") or does not parse (the parser's error).
  static std::unique_ptr<CommandOutput> for_data_spec_file(const std::string& path,
                                                           std::string* error);

  /// Empty when `model` publishes exactly this command (the same type and mapping, and as many
  /// values as the command carries); otherwise why not, naming both commands: "the model's
  /// command is trajectory_msgs/JointTrajectory [...], the server publishes geometry_msgs/Twist
  /// [linear.x, angular.z] on /cmd_vel (...)". Callable from any thread.
  std::string check_model(const core::Model& model) const;

  /// Advertises the command's type on `topic` (resolved by `node`).
  void advertise(ros::NodeHandle& node, const std::string& topic, std::uint32_t queue_size);
  /// Publishes `values` (`size` of them: the action vector) as the command, `stamp` the
  /// observation it answers. No allocation once each pooled message has been filled once (the
  /// constructor does that when the dimension is known). Control thread only.
  void publish(const double* values, std::size_t size, const ros::Time& stamp);

  /// The message type published ("std_msgs/Float64MultiArray" for an Action or no data spec).
  ingest::MessageType type() const { return type_; }
  /// The type and mapping: "geometry_msgs/Twist [linear.x, angular.z]",
  /// "trajectory_msgs/JointTrajectory [shoulder.positions, elbow.positions], time_from_start
  /// 0.25 s", "std_msgs/Float64MultiArray".
  const std::string& describe() const { return description_; }
  /// The resolved topic once advertised, else "".
  std::string topic() const { return publisher_ ? publisher_.getTopic() : std::string(); }

 private:
  class Pool;  // the pooled messages of the published type (command_output.cpp)
  template <typename Message>
  class TypedPool;

  ingest::MessageType type_ = ingest::MessageType::kFloat64MultiArray;
  std::string description_;
  int values_ = 0;  // values the mapping carries (0: any number, an array)
  std::unique_ptr<Pool> pool_;
  ros::Publisher publisher_;
};

}  // namespace adr_imitation::ros_serve
