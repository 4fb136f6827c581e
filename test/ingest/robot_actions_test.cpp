// Every action type in recorded bags (robot_bags.h): TwistStamped commands at their header
// stamps, a JointState command read by joint name, a JointTrajectory's first point (at its receive
// time when stamped zero) and its faults, a Joy label's scaled axes with the type the server
// publishes.
#include <gtest/gtest.h>
#include <rosbag/bag.h>

#include <string>
#include <vector>

#include "adr_imitation/ingest/bag_ingest.h"
#include "adr_imitation/ingest/data_spec.h"
#include "adr_imitation/ingest/observation_composer.h"
#include "robot_bags.h"

namespace adr_imitation::ingest {
namespace {

using robot_bags::add_joint_states;
using robot_bags::f32;
using robot_bags::kJointStatesSource;
using robot_bags::lag_ms;
using robot_bags::ms;
using robot_bags::parse_ok;
using robot_bags::Recorder;
using robot_bags::RobotTypes;

TEST_F(RobotTypes, TwistStampedActionsArePlacedAtTheirHeaderStamps) {
  Recorder recorder;
  add_joint_states(recorder, 30000, 30);
  for (int k = 0; k < 29; ++k) {
    geometry_msgs::TwistStamped command;
    command.header.stamp = ms(30000 + 20 * k + 1);  // 1 ms after joint state k
    command.twist.linear.x = 0.1 * k;
    command.twist.angular.z = -0.1 * k;
    // received 25 ms late: after the next joint state, whose stamp it must not pair with
    recorder.add("/cmd", command.header.stamp + ros::Duration(0, 25000000), command);
  }
  recorder.write(path("twist_stamped.bag"));
  const DataSpec spec = parse_ok(std::string(kJointStatesSource) +
                                 "action: {topic: /cmd, type: geometry_msgs/TwistStamped, "
                                 "fields: [linear.x, angular]}\n");
  EXPECT_EQ(spec.action.stamp, StampSource::kHeader);
  const IngestionResult result = ingest_bags(spec, {path("twist_stamped.bag")}, {});
  ASSERT_TRUE(result.ok) << result.error;
  EXPECT_EQ(result.report.bags[0].pairs, 29);
  EXPECT_EQ(result.report.action_names,
            (std::vector<std::string>{"/cmd:linear.x", "/cmd:angular.x", "/cmd:angular.y",
                                      "/cmd:angular.z"}));
  for (int k = 0; k < 29; ++k) {
    EXPECT_DOUBLE_EQ(result.dataset.observations(0, k), 0.01 * k);  // joint state k
    EXPECT_DOUBLE_EQ(result.dataset.actions(0, k), 0.1 * k);
    EXPECT_DOUBLE_EQ(result.dataset.actions(1, k), 0.0);
    EXPECT_DOUBLE_EQ(result.dataset.actions(3, k), -0.1 * k);
  }
}

TEST_F(RobotTypes, AJointStateCommandIsReadByJointName) {
  Recorder recorder;
  add_joint_states(recorder, 30000, 20);
  for (int k = 0; k < 19; ++k) {
    sensor_msgs::JointState command;
    command.header.stamp = ms(30000 + 20 * k + 5);
    command.name = {"wrist", "elbow", "shoulder"};  // another order than the spec's
    command.position = {9.0, 1.0 + k, 2.0 + k};
    command.velocity = {9.0, -1.0, -2.0};
    recorder.add("/arm/command", command.header.stamp + ros::Duration(0, 3000000), command);
  }
  recorder.write(path("joint_command.bag"));
  const DataSpec spec =
      parse_ok(std::string(kJointStatesSource) +
               "action: {topic: /arm/command, type: sensor_msgs/JointState, joints: [shoulder, "
               "elbow], fields: [position, velocity]}\n");
  const IngestionResult result = ingest_bags(spec, {path("joint_command.bag")}, {});
  ASSERT_TRUE(result.ok) << result.error;
  EXPECT_EQ(
      result.report.action_names,
      (std::vector<std::string>{"/arm/command:shoulder.position", "/arm/command:elbow.position",
                                "/arm/command:shoulder.velocity", "/arm/command:elbow.velocity"}));
  ASSERT_EQ(result.dataset.size(), 19);
  for (int k = 0; k < 19; ++k) {
    EXPECT_EQ(result.dataset.actions(0, k), 2.0 + k);
    EXPECT_EQ(result.dataset.actions(1, k), 1.0 + k);
    EXPECT_EQ(result.dataset.actions(2, k), -2.0);
    EXPECT_EQ(result.dataset.actions(3, k), -1.0);
  }
}

// the first point of each trajectory, by joint name; stamped zero ("start now"): placed at the
// receive time
TEST_F(RobotTypes, AJointTrajectoryActionIsItsFirstPointAtItsReceiveTimeWhenStampedZero) {
  Recorder recorder;
  add_joint_states(recorder, 30000, 20);
  for (int k = 0; k < 19; ++k) {
    trajectory_msgs::JointTrajectory trajectory;  // header.stamp zero
    trajectory.joint_names = {"elbow", "shoulder"};
    trajectory.points.resize(2);
    trajectory.points[0].positions = {-0.5 * k, 0.5 * k};
    trajectory.points[0].velocities = {0.1, 0.2};
    trajectory.points[0].time_from_start = ros::Duration(0.1);
    trajectory.points[1].positions = {99.0, 99.0};
    trajectory.points[1].time_from_start = ros::Duration(0.2);
    // received 12 ms after joint state k: it pairs with k (the receive time), not with an
    // action at t = 0
    recorder.add("/arm/trajectory", ms(30000 + 20 * k + 12), trajectory);
  }
  recorder.write(path("trajectory.bag"));
  const DataSpec spec =
      parse_ok(std::string(kJointStatesSource) +
               "action: {topic: /arm/trajectory, type: trajectory_msgs/JointTrajectory, joints: "
               "[shoulder, elbow], fields: [positions, velocities], time_from_start: 0.2}\n");
  EXPECT_EQ(spec.action.stamp, StampSource::kHeader);
  const IngestionResult result = ingest_bags(spec, {path("trajectory.bag")}, {});
  ASSERT_TRUE(result.ok) << result.error;
  const BagReport& bag = result.report.bags[0];
  EXPECT_EQ(bag.pairs, 19);
  EXPECT_EQ(bag.total_dropped(), 0);
  EXPECT_EQ(result.report.action_names,
            (std::vector<std::string>{
                "/arm/trajectory:shoulder.positions", "/arm/trajectory:elbow.positions",
                "/arm/trajectory:shoulder.velocities", "/arm/trajectory:elbow.velocities"}));
  for (int k = 0; k < 19; ++k) {
    EXPECT_DOUBLE_EQ(result.dataset.observations(0, k), 0.01 * k);
    EXPECT_EQ(result.dataset.actions(0, k), 0.5 * k);
    EXPECT_EQ(result.dataset.actions(1, k), -0.5 * k);
    EXPECT_EQ(result.dataset.actions(2, k), 0.2);
    EXPECT_EQ(result.dataset.actions(3, k), 0.1);
  }
  // the rule itself: a stamp is used when it is not zero
  ActionExtractor extractor(spec.action);
  trajectory_msgs::JointTrajectory trajectory;
  EXPECT_DOUBLE_EQ(extractor.message_time(trajectory, ms(40000)), 40.0);
  trajectory.header.stamp = ms(39990);
  EXPECT_DOUBLE_EQ(extractor.message_time(trajectory, ms(40000)), 39.99);
  // a trajectory without points, or without a joint
  std::vector<double> out(4);
  EXPECT_EQ(extractor.extract(trajectory, out.data()), ValueStatus::kWrongDimension);
  EXPECT_EQ(extractor.describe_mismatch(trajectory), "the trajectory has no points");
  trajectory.joint_names = {"shoulder", "wrist"};
  trajectory.points.resize(1);
  trajectory.points[0].positions = {1.0, 2.0};
  trajectory.points[0].velocities = {1.0, 2.0};
  EXPECT_EQ(extractor.extract(trajectory, out.data()), ValueStatus::kWrongDimension);
  EXPECT_EQ(extractor.describe_mismatch(trajectory),
            "joint 'elbow' is not in the trajectory (it names: shoulder, wrist)");
}

// a teleoperator's joystick as the label: chosen axes times their scale; the server publishes
// the output type
TEST_F(RobotTypes, AJoyLabelIsItsScaledAxes) {
  Recorder recorder;
  add_joint_states(recorder, 30000, 20);
  for (int k = 0; k < 19; ++k) {
    sensor_msgs::Joy joy;
    joy.header.stamp = ms(30000 + 20 * k + 4);
    joy.axes = {0.9f, 0.05f * k, 0.3f, -0.04f * k};
    joy.buttons = {1, 0, 0};
    recorder.add("/joy", joy.header.stamp + ros::Duration(0, lag_ms(6, k) * 1000000), joy);
  }
  recorder.write(path("joy_label.bag"));
  const DataSpec spec = parse_ok(std::string(kJointStatesSource) + R"(action:
  topic: /joy
  type: sensor_msgs/Joy
  axes: [1, 3]
  scale: [0.5, -2.0]
  output: {type: geometry_msgs/Twist, fields: [linear.x, angular.z]}
)");
  EXPECT_EQ(spec.action.output_type(), MessageType::kTwist);
  EXPECT_EQ(spec.action.output_fields, (std::vector<std::string>{"linear.x", "angular.z"}));
  const IngestionResult result = ingest_bags(spec, {path("joy_label.bag")}, {});
  ASSERT_TRUE(result.ok) << result.error;
  EXPECT_EQ(result.report.action_names, (std::vector<std::string>{"/joy:axes[1]", "/joy:axes[3]"}));
  ASSERT_EQ(result.dataset.size(), 19);
  for (int k = 0; k < 19; ++k) {
    EXPECT_EQ(result.dataset.actions(0, k), 0.5 * f32(0.05f * k));
    EXPECT_EQ(result.dataset.actions(1, k), -2.0 * f32(-0.04f * k));
  }
}

}  // namespace
}  // namespace adr_imitation::ingest
