// The data spec of the robot message types: the normal form of every new observation and action
// type reads back as the same spec (two of them written out), an old spec's normal form is as
// before, and each error names its key.
#include <gtest/gtest.h>

#include <cstddef>
#include <string>
#include <vector>

#include "adr_imitation/ingest/data_spec.h"
#include "robot_bags.h"

namespace adr_imitation::ingest {
namespace {

using robot_bags::kJointStatesSource;
using robot_bags::parse_ok;
using robot_bags::spec_error;

// ---- the data spec: normal form and errors ----

// the normal form of every new type reads back as the same spec
TEST(RobotTypesSpec, NormalFormRoundTripsForEveryNewType) {
  const std::string observation = R"(observation:
  - {topic: /odom, type: nav_msgs/Odometry, orientation: yaw, fields: [position, orientation.cos_yaw, linear.x]}
  - {topic: /imu, type: sensor_msgs/Imu, time_offset: -0.005}
  - {topic: /scan, type: sensor_msgs/LaserScan, sectors: 12, dim: 720}
  - {topic: /scan2, type: sensor_msgs/LaserScan}
  - {topic: /wrench, type: geometry_msgs/WrenchStamped, fields: [torque], stamp: receive}
  - {topic: /velocity, type: geometry_msgs/Twist}
  - {topic: /pad, type: sensor_msgs/Joy, axes: [3, 1], buttons: [0]}
  - {topic: /pad2, type: sensor_msgs/Joy}
  - {type: tf2_msgs/TFMessage, target_frame: /map, source_frame: base_link, orientation: yaw}
  - {topic: /tf_robot2, type: tf2_msgs/TFMessage, target_frame: odom, source_frame: tool0, fields: [rotation]}
)";
  const std::vector<std::string> actions = {
      "action: {topic: /cmd_vel, type: geometry_msgs/Twist, fields: [linear.x, angular.z]}\n",
      "action: {topic: /cmd, type: geometry_msgs/TwistStamped}\n",
      "action: {topic: /cmd, type: geometry_msgs/TwistStamped, stamp: receive, time_offset: "
      "0.002}\n",
      "action: {topic: /wrench_cmd, type: geometry_msgs/WrenchStamped, fields: [force.z, "
      "torque]}\n",
      "action: {topic: /arm, type: sensor_msgs/JointState, joints: [b, a], fields: [effort, "
      "position]}\n",
      "action: {topic: /arm, type: trajectory_msgs/JointTrajectory, joints: [a, b, c]}\n",
      "action: {topic: /arm, type: trajectory_msgs/JointTrajectory, joints: [a], fields: "
      "[accelerations, positions], time_from_start: 0.25}\n",
      "action: {topic: /joy, type: sensor_msgs/Joy, axes: [4]}\n",
      "action: {topic: /joy, type: sensor_msgs/Joy, axes: [1, 0], scale: [0.5, 1.5], output: "
      "{type: geometry_msgs/TwistStamped, fields: [linear.x, angular.z]}}\n",
      "action: {topic: /joy, type: sensor_msgs/Joy, axes: [1, 0], output: {type: "
      "sensor_msgs/JointState, joints: [l, r], fields: [velocity]}}\n",
      "action: {topic: /joy, type: sensor_msgs/Joy, axes: [1, 0, 2], output: {type: "
      "trajectory_msgs/JointTrajectory, joints: [x, y, z], time_from_start: 0.5}}\n",
      "action: {topic: /joy, type: sensor_msgs/Joy, axes: [2], output: {type: "
      "adr_imitation/Action}}\n"};
  for (const std::string& action : actions) {
    SCOPED_TRACE(action);
    const DataSpec spec = parse_ok(observation + action);
    const std::string normal = to_yaml(spec);
    const DataSpecResult again = parse_data_spec(normal);
    ASSERT_TRUE(again.ok) << again.error << "\n" << normal;
    EXPECT_EQ(to_yaml(again.spec), normal);
    // the new keys are kept
    const DataSpec& s = again.spec;
    EXPECT_EQ(s.observation[0].orientation, OrientationForm::kYaw);
    EXPECT_EQ(s.observation[0].fields, spec.observation[0].fields);
    EXPECT_EQ(value_names(s.observation[0]),
              (std::vector<std::string>{"position.x", "position.y", "position.z",
                                        "orientation.cos_yaw", "linear.x"}));
    EXPECT_EQ(s.observation[1].orientation, OrientationForm::kQuaternion);
    EXPECT_DOUBLE_EQ(s.observation[1].time_offset, -0.005);
    EXPECT_EQ(s.observation[2].sectors, 12);
    EXPECT_EQ(s.observation[2].dim, 720);
    EXPECT_EQ(s.observation[3].sectors, 0);
    EXPECT_EQ(s.observation[3].dim, 0);
    EXPECT_EQ(s.observation[4].stamp, StampSource::kReceive);
    EXPECT_EQ(s.observation[5].stamp, StampSource::kReceive);
    EXPECT_EQ(s.observation[6].axes, (std::vector<int>{3, 1}));
    EXPECT_EQ(s.observation[6].buttons, (std::vector<int>{0}));
    EXPECT_TRUE(s.observation[7].axes.empty() && s.observation[7].buttons.empty());
    EXPECT_EQ(s.observation[8].topic, "/tf");
    EXPECT_EQ(s.observation[8].target_frame, "map");  // tf2 frames have no leading slash
    EXPECT_EQ(s.observation[8].source_frame, "base_link");
    EXPECT_EQ(s.observation[8].orientation, OrientationForm::kYaw);
    EXPECT_EQ(s.observation[9].topic, "/tf_robot2");
    EXPECT_EQ(s.observation[9].fields, (std::vector<std::string>{"rotation"}));
    EXPECT_EQ(s.observation[9].time_offset, 0.0);
    EXPECT_EQ(s.action.type, spec.action.type);
    EXPECT_EQ(s.action.fields, spec.action.fields);
    EXPECT_EQ(s.action.joints, spec.action.joints);
    EXPECT_EQ(s.action.axes, spec.action.axes);
    EXPECT_EQ(s.action.scale, spec.action.scale);
    EXPECT_EQ(s.action.output, spec.action.output);
    EXPECT_EQ(s.action.output_fields, spec.action.output_fields);
    EXPECT_EQ(s.action.output_joints, spec.action.output_joints);
    EXPECT_EQ(s.action.time_from_start, spec.action.time_from_start);
    EXPECT_EQ(s.action.stamp, spec.action.stamp);
    EXPECT_EQ(s.action.time_offset, spec.action.time_offset);
    EXPECT_EQ(action_value_names(s.action), action_value_names(spec.action));
  }
  // two of them written out
  const DataSpec twist = parse_ok(
      "observation:\n  - {type: tf2_msgs/TFMessage, target_frame: odom, source_frame: laser, "
      "orientation: yaw}\n  - {topic: /scan, type: sensor_msgs/LaserScan, sectors: 4}\n" +
      actions[0]);
  const std::string head = to_yaml(twist).substr(0, to_yaml(twist).find("max_slop"));
  EXPECT_EQ(head,
            "# data spec (normal form, written by adr_imitation)\n"
            "observation:\n"
            "  - topic: \"/tf\"\n"
            "    type: tf2_msgs/TFMessage\n"
            "    fields: [\"translation\", \"rotation\"]\n"
            "    target_frame: \"odom\"\n"
            "    source_frame: \"laser\"\n"
            "    orientation: yaw\n"
            "  - topic: \"/scan\"\n"
            "    type: sensor_msgs/LaserScan\n"
            "    dim: 0\n"
            "    sectors: 4\n"
            "    stamp: header\n"
            "    time_offset: 0\n"
            "action:\n"
            "  topic: \"/cmd_vel\"\n"
            "  type: geometry_msgs/Twist\n"
            "  fields: [\"linear.x\", \"angular.z\"]\n"
            "  stamp: receive\n"
            "  time_offset: 0\n");
  const DataSpec joy = parse_ok(std::string(kJointStatesSource) + actions[8]);
  const std::string normal = to_yaml(joy);
  const std::size_t begin = normal.find("action:"), end = normal.find("max_slop");
  EXPECT_EQ(normal.substr(begin, end - begin),
            "action:\n"
            "  topic: \"/joy\"\n"
            "  type: sensor_msgs/Joy\n"
            "  axes: [1, 0]\n"
            "  scale: [0.5, 1.5]\n"
            "  output:\n"
            "    type: geometry_msgs/TwistStamped\n"
            "    fields: [\"linear.x\", \"angular.z\"]\n"
            "  stamp: header\n"
            "  time_offset: 0\n");
}

// A spec of the types there were before: its normal form as to_yaml printed it then (the model
// files of older versions store it), with no key of the new types.
TEST(RobotTypesSpec, AnOldSpecsNormalFormIsUnchanged) {
  const DataSpec old = parse_ok(
      "observation:\n  - {topic: /obs, type: adr_imitation/Observation, indices: [0, 2]}\n"
      "  - {topic: /pose, type: geometry_msgs/PoseStamped}\n"
      "action: {topic: /act, type: adr_imitation/Action, dim: 1}\n");
  EXPECT_EQ(to_yaml(old),
            "# data spec (normal form, written by adr_imitation)\n"
            "observation:\n"
            "  - topic: \"/obs\"\n"
            "    type: adr_imitation/Observation\n"
            "    indices: [0, 2]\n"
            "    dim: 0\n"
            "    stamp: header\n"
            "    time_offset: 0\n"
            "  - topic: \"/pose\"\n"
            "    type: geometry_msgs/PoseStamped\n"
            "    fields: [\"position\", \"orientation\"]\n"
            "    stamp: header\n"
            "    time_offset: 0\n"
            "action:\n"
            "  topic: \"/act\"\n"
            "  type: adr_imitation/Action\n"
            "  indices: []\n"
            "  dim: 1\n"
            "  stamp: observation_stamp\n"
            "  time_offset: 0\n"
            "max_slop: 0.050000000000000003\n"
            "max_dropped_fraction: 0.10000000000000001\n"
            "repeated_observation: first_answer\n"
            "episodes:\n"
            "  split: per_bag\n"
            "  topic: \"\"\n"
            "  stamp: header\n"
            "  gap: 1\n"
            "  min_length: 1\n"
            "  action_gap: 1.5\n"
            "  drop_with_gaps: false\n"
            "reward:\n"
            "  source: none\n"
            "  topic: \"\"\n"
            "  time_offset: 0\n");
  const DataSpec arrays = parse_ok(
      "observation:\n  - {topic: /joint_states, type: sensor_msgs/JointState, joints: [b, a], "
      "fields: [position]}\n  - {topic: /twist, type: geometry_msgs/TwistStamped, fields: "
      "[linear.x, angular], time_offset: -0.01}\n"
      "action: {topic: /cmd, type: std_msgs/Float64MultiArray, indices: [1, 0]}\n"
      "max_slop: 0.1\n");
  const std::string normal = to_yaml(arrays);
  EXPECT_EQ(normal.substr(0, normal.find("max_dropped_fraction")),
            "# data spec (normal form, written by adr_imitation)\n"
            "observation:\n"
            "  - topic: \"/joint_states\"\n"
            "    type: sensor_msgs/JointState\n"
            "    joints: [\"b\", \"a\"]\n"
            "    fields: [\"position\"]\n"
            "    stamp: header\n"
            "    time_offset: 0\n"
            "  - topic: \"/twist\"\n"
            "    type: geometry_msgs/TwistStamped\n"
            "    fields: [\"linear.x\", \"angular\"]\n"
            "    stamp: header\n"
            "    time_offset: -0.01\n"
            "action:\n"
            "  topic: \"/cmd\"\n"
            "  type: std_msgs/Float64MultiArray\n"
            "  indices: [1, 0]\n"
            "  dim: 0\n"
            "  stamp: receive\n"
            "  time_offset: 0\n"
            "max_slop: 0.10000000000000001\n");
}

TEST(RobotTypesSpec, ErrorsNameTheKey) {
  const std::string obs = "observation:\n  - {topic: /o, type: adr_imitation/Observation}\n";
  const std::string act = "action: {topic: /a, type: std_msgs/Float64MultiArray}\n";
  EXPECT_EQ(
      spec_error("observation:\n  - {topic: /odom, type: nav_msgs/Odometry, sectors: 8}\n" + act),
      "data spec: observation[0].sectors: only for sensor_msgs/LaserScan");
  EXPECT_EQ(spec_error(obs +
                       "  - {topic: /w, type: geometry_msgs/WrenchStamped, orientation: "
                       "yaw}\n" +
                       act),
            "data spec: observation[1].orientation: only for types with an orientation "
            "(PoseStamped, Odometry, Imu, TFMessage)");
  EXPECT_EQ(spec_error("observation:\n  - {topic: /odom, type: nav_msgs/Odometry, orientation: "
                       "euler}\n" +
                       act),
            "data spec: observation[0].orientation: must be quaternion or yaw, got 'euler'");
  EXPECT_EQ(spec_error("observation:\n  - {type: tf2_msgs/TFMessage, source_frame: laser}\n" + act),
            "data spec: observation[0].target_frame: missing (a tf source names the "
            "transform's two frames)");
  EXPECT_EQ(spec_error("observation:\n  - {type: tf2_msgs/TFMessage, target_frame: odom}\n" + act),
            "data spec: observation[0].source_frame: missing (a tf source names the "
            "transform's two frames)");
  EXPECT_EQ(spec_error("observation:\n  - {type: tf2_msgs/TFMessage, target_frame: odom, "
                       "source_frame: /odom}\n" +
                       act),
            "data spec: observation[0].source_frame: is the target frame");
  EXPECT_EQ(spec_error("observation:\n  - {type: tf2_msgs/TFMessage, target_frame: odom, "
                       "source_frame: laser, stamp: header}\n" +
                       act),
            "data spec: observation[0].stamp: a tf source is looked up at the action's time, not "
            "stamped");
  EXPECT_EQ(spec_error("observation:\n  - {topic: /o, type: nav_msgs/Odometry, target_frame: "
                       "odom}\n" +
                       act),
            "data spec: observation[0].target_frame: only for tf2_msgs/TFMessage");
  EXPECT_EQ(spec_error("observation:\n  - {topic: /s, type: sensor_msgs/LaserScan, sectors: 9, "
                       "dim: 8}\n" +
                       act),
            "data spec: observation[0].sectors: more sectors than rays (dim 8)");
  EXPECT_EQ(
      spec_error("observation:\n  - {topic: /s, type: sensor_msgs/LaserScan, sectors: -1}\n" + act),
      "data spec: observation[0].sectors: must be >= 0 (0 = every ray)");
  EXPECT_EQ(spec_error("observation:\n  - {topic: /s, type: sensor_msgs/LaserScan, fields: "
                       "[ranges]}\n" +
                       act),
            "data spec: observation[0].fields: only for sensor_msgs/JointState and the component "
            "types (arrays use indices)");
  EXPECT_EQ(
      spec_error("observation:\n  - {topic: /j, type: sensor_msgs/Joy, axes: [0, 0]}\n" + act),
      "data spec: observation[0]: selects a value twice");
  EXPECT_EQ(spec_error(obs + "action: {topic: /joy, type: sensor_msgs/Joy}\n"),
            "data spec: action.axes: missing (the axes of the sensor_msgs/Joy that make the "
            "action)");
  EXPECT_EQ(spec_error(obs + "action: {topic: /joy, type: sensor_msgs/Joy, axes: [0, 1], scale: "
                             "[1, 2, 3]}\n"),
            "data spec: action.scale: has 3 factors for 2 axes");
  EXPECT_EQ(spec_error(obs + "action: {topic: /arm, type: trajectory_msgs/JointTrajectory}\n"),
            "data spec: action.joints: trajectory_msgs/JointTrajectory needs a non-empty list of "
            "joint names");
  EXPECT_EQ(spec_error(obs + "action: {topic: /arm, type: trajectory_msgs/JointTrajectory, "
                             "joints: [a], fields: [position]}\n"),
            "data spec: action.fields[0]: must be positions, velocities, accelerations or "
            "effort, got 'position'");
  EXPECT_EQ(spec_error(obs + "action: {topic: /arm, type: trajectory_msgs/JointTrajectory, "
                             "joints: [a], time_from_start: 0}\n"),
            "data spec: action.time_from_start: must be > 0 seconds");
  EXPECT_EQ(spec_error(obs + "action: {topic: /arm, type: sensor_msgs/JointState, joints: [a], "
                             "time_from_start: 1}\n"),
            "data spec: action.time_from_start: only for trajectory_msgs/JointTrajectory");
  // a command's field must be one it can carry: a group and a component are, a yaw is not
  EXPECT_TRUE(parse_data_spec(obs + "action: {topic: /cmd_vel, type: geometry_msgs/Twist, fields: "
                                    "[linear]}\n")
                  .ok);
  EXPECT_EQ(spec_error(obs + "action: {topic: /cmd_vel, type: geometry_msgs/Twist, fields: "
                             "[linear, orientation.sin_yaw]}\n"),
            "data spec: action.fields[1]: unknown field 'orientation.sin_yaw' of "
            "geometry_msgs/Twist (linear[.x|.y|...], angular[.x|.y|...])");
  EXPECT_EQ(spec_error(obs + "action: {topic: /cmd_vel, type: geometry_msgs/Twist, orientation: "
                             "yaw}\n"),
            "data spec: action.orientation: unknown key (allowed: axes, dim, fields, indices, "
            "joints, output, scale, stamp, time_from_start, time_offset, topic, type)");
  EXPECT_EQ(spec_error(obs + "action: {topic: /joy, type: sensor_msgs/Joy, axes: [0, 1], output: "
                             "{type: geometry_msgs/Twist, fields: [linear]}}\n"),
            "data spec: action.output: geometry_msgs/Twist carries 3 values, the action has 2 "
            "axes");
  EXPECT_EQ(spec_error(obs + "action: {topic: /joy, type: sensor_msgs/Joy, axes: [0], output: "
                             "{type: sensor_msgs/Joy}}\n"),
            "data spec: action.output.type: unsupported type 'sensor_msgs/Joy' (supported: "
            "adr_imitation/Action, std_msgs/Float64MultiArray, geometry_msgs/Twist, "
            "geometry_msgs/TwistStamped, trajectory_msgs/JointTrajectory, sensor_msgs/JointState, "
            "geometry_msgs/WrenchStamped)");
  EXPECT_EQ(spec_error(obs + "action: {topic: /joy, type: sensor_msgs/Joy, axes: [0], output: "
                             "{type: std_msgs/Float64MultiArray, fields: [data]}}\n"),
            "data spec: action.output: std_msgs/Float64MultiArray takes no fields or joints");
  EXPECT_EQ(spec_error(obs + "action: {topic: /cmd, type: geometry_msgs/Twist, axes: [0]}\n"),
            "data spec: action.axes: only for sensor_msgs/Joy");
  EXPECT_EQ(spec_error(obs + "action: {topic: /cmd, type: geometry_msgs/Twist, stamp: header}\n"),
            "data spec: action.stamp: geometry_msgs/Twist has no header; use 'receive' (the bag's "
            "receive time)");
}

}  // namespace
}  // namespace adr_imitation::ingest
