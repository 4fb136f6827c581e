// The data spec's parser and its normal form: each error names its key (an unknown type lists the
// supported ones), the default spec and one holding quotes, backslashes and control characters
// read back as themselves, the template in config/ parses.
#include <gtest/gtest.h>

#include <string>

#include "adr_imitation/ingest/data_spec.h"

namespace adr_imitation::ingest {
namespace {

TEST(DataSpec, ErrorsNameTheKey) {
  const auto error = [](const std::string& text) { return parse_data_spec(text).error; };
  EXPECT_EQ(error("observation: []\naction: {topic: /a, type: adr_imitation/Action}"),
            "data spec: observation: must be a non-empty list of sources");
  EXPECT_EQ(error("observation:\n  - {topic: /j, type: sensor_msgs/JointState}\n"
                  "action: {topic: /a, type: adr_imitation/Action}"),
            "data spec: observation[0].joints: sensor_msgs/JointState needs a non-empty list of "
            "joint names");
  EXPECT_EQ(error("observation:\n  - {topic: /o, type: std_msgs/Float64MultiArray, stamp: "
                  "header}\naction: {topic: /a, type: adr_imitation/Action}"),
            "data spec: observation[0].stamp: std_msgs/Float64MultiArray has no header; use "
            "'receive' (the bag's receive time)");
  EXPECT_EQ(error("observation:\n  - {topic: /o, type: sensor_msgs/Range}\n"
                  "action: {topic: /a, type: adr_imitation/Action}"),
            "data spec: observation[0].type: unsupported type 'sensor_msgs/Range' (supported: "
            "sensor_msgs/JointState, adr_imitation/Observation, std_msgs/Float64MultiArray, "
            "geometry_msgs/PoseStamped, geometry_msgs/PointStamped, geometry_msgs/TwistStamped, "
            "geometry_msgs/Twist, nav_msgs/Odometry, sensor_msgs/Imu, sensor_msgs/LaserScan, "
            "geometry_msgs/WrenchStamped, sensor_msgs/Joy, tf2_msgs/TFMessage)");
  // an action type that is an observation type only
  EXPECT_EQ(error("observation:\n  - {topic: /o, type: adr_imitation/Observation}\n"
                  "action: {topic: /a, type: sensor_msgs/Imu}"),
            "data spec: action.type: unsupported type 'sensor_msgs/Imu' (supported: "
            "adr_imitation/Action, std_msgs/Float64MultiArray, geometry_msgs/Twist, "
            "geometry_msgs/TwistStamped, trajectory_msgs/JointTrajectory, sensor_msgs/JointState, "
            "geometry_msgs/WrenchStamped, sensor_msgs/Joy)");
  EXPECT_EQ(error("observation:\n  - {topic: /o, type: adr_imitation/Observation}\n"
                  "action: {topic: /a, type: adr_imitation/Action}\nmax_slop: -1"),
            "data spec: max_slop: must be >= 0 seconds");
  EXPECT_EQ(error("observation:\n  - {topic: /o, type: adr_imitation/Observation}\n"
                  "action: {topic: /a, type: adr_imitation/Action}\nmax_slopp: 1"),
            "data spec: max_slopp: unknown key (allowed: action, bags, episodes, "
            "max_dropped_fraction, max_slop, observation, repeated_observation, reward)");
  EXPECT_EQ(error("observation:\n  - {topic: /o, type: adr_imitation/Observation}\n"
                  "action: {topic: /a, type: adr_imitation/Action}\nreward: {source: "
                  "episode_return}"),
            "data spec: reward.source: 'episode_return' needs episodes.split 'topic' with an "
            "adr_imitation/EpisodeResult topic");
  EXPECT_EQ(error("observation: [\n"), error("observation: [\n"));
  EXPECT_EQ(error("observation: [\n").rfind("data spec: invalid YAML", 0), 0u);
}

TEST(DataSpec, DefaultRoundTripsThroughYaml) {
  const DataSpec spec = default_data_spec();
  const DataSpecResult parsed = parse_data_spec(to_yaml(spec));
  ASSERT_TRUE(parsed.ok) << parsed.error;
  EXPECT_EQ(to_yaml(parsed.spec), to_yaml(spec));
  EXPECT_EQ(parsed.spec.episodes.topic, "/adr/episode_result");
}

// the normal form (stored in model files) reads back whatever the strings hold; a topic with a
// quote once broke it (found by the data-spec fuzzer)
TEST(DataSpec, NormalFormKeepsQuotesBackslashesAndControlCharacters) {
  DataSpec spec = default_data_spec();
  spec.episodes.topic = "/adr/en\"); without it";
  spec.observation[0].topic = "/a\\b";
  ObservationSource joints;
  joints.topic = "/joint_states";
  joints.type = MessageType::kJointState;
  joints.joints = {"elbow \"left\"", "tab\there"};
  joints.fields = {"position", "velocity"};  // what the parser fills in
  spec.observation.push_back(joints);
  const DataSpecResult again = parse_data_spec(to_yaml(spec));
  ASSERT_TRUE(again.ok) << again.error << "\n" << to_yaml(spec);
  EXPECT_EQ(again.spec.episodes.topic, spec.episodes.topic);
  EXPECT_EQ(again.spec.observation[0].topic, spec.observation[0].topic);
  EXPECT_EQ(again.spec.observation[1].joints, joints.joints);
  EXPECT_EQ(to_yaml(again.spec), to_yaml(spec));
}

TEST(DataSpec, TemplateParses) {
  const DataSpecResult parsed =
      load_data_spec(std::string(SOURCE_DIR) + "/config/data_spec_template.yaml");
  ASSERT_TRUE(parsed.ok) << parsed.error;
}

}  // namespace
}  // namespace adr_imitation::ingest
