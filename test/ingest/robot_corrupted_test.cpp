// Corrupted messages of the robot types in a recorded bag: scans, tf messages and trajectories cut
// short, claiming huge arrays or with a trailing byte are refused as corrupted, naming the bag,
// the topic and the message, never a crash.
#include <gtest/gtest.h>
#include <rosbag/bag.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "adr_imitation/ingest/bag_ingest.h"
#include "adr_imitation/ingest/data_spec.h"
#include "robot_bags.h"

// A message of any type given as its serialized bytes (to write corrupted messages to a bag).
struct RawMessage {
  std::string datatype, md5sum, definition;
  std::vector<std::uint8_t> bytes;
};

namespace ros {
namespace message_traits {
template <>
struct IsMessage<RawMessage> : TrueType {};
template <>
struct MD5Sum<RawMessage> {
  static const char* value(const RawMessage& m) { return m.md5sum.c_str(); }
};
template <>
struct DataType<RawMessage> {
  static const char* value(const RawMessage& m) { return m.datatype.c_str(); }
};
template <>
struct Definition<RawMessage> {
  static const char* value(const RawMessage& m) { return m.definition.c_str(); }
};
}  // namespace message_traits
namespace serialization {
template <>
struct Serializer<RawMessage> {
  template <typename Stream>
  static void write(Stream& stream, const RawMessage& m) {
    if (!m.bytes.empty())
      std::memcpy(stream.advance(static_cast<std::uint32_t>(m.bytes.size())), m.bytes.data(),
                  m.bytes.size());
  }
  static std::uint32_t serializedLength(const RawMessage& m) {
    return static_cast<std::uint32_t>(m.bytes.size());
  }
};
}  // namespace serialization
}  // namespace ros

namespace adr_imitation::ingest {
namespace {

using robot_bags::lag_ms;
using robot_bags::ms;
using robot_bags::parse_ok;
using robot_bags::Recorder;
using robot_bags::RobotTypes;
using robot_bags::scan;
using robot_bags::transform;

// ---- corrupted messages ----

// The serialized bytes of `msg` as a RawMessage of its type.
template <typename Message>
RawMessage raw(const Message& msg) {
  RawMessage out;
  out.datatype = ros::message_traits::datatype(msg);
  out.md5sum = ros::message_traits::md5sum(msg);
  out.definition = ros::message_traits::definition(msg);
  out.bytes.resize(ros::serialization::serializationLength(msg));
  ros::serialization::OStream stream(out.bytes.data(),
                                     static_cast<std::uint32_t>(out.bytes.size()));
  ros::serialization::serialize(stream, msg);
  return out;
}

// Sets the little-endian uint32 at `offset`.
void set_u32(RawMessage& msg, std::size_t offset, std::uint32_t value) {
  for (int b = 0; b < 4; ++b)
    msg.bytes[offset + b] = static_cast<std::uint8_t>(value >> (8 * b));
}

// The mobile base's bag with message 3 of `topic` replaced by `bad` (a scan, a tf message or a
// trajectory on /arm/trajectory).
std::string corrupted_bag(const std::string& path, const std::string& topic,
                          const RawMessage& bad) {
  Recorder recorder;
  for (int k = 0; k < 10; ++k) {
    const ros::Time stamp = ms(50000 + 20 * k);
    const ros::Time receive = stamp + ros::Duration(0, lag_ms(0, k) * 1000000);
    sensor_msgs::JointState js;
    js.header.stamp = stamp;
    js.name = {"a"};
    js.position = {0.1 * k};
    recorder.add("/joint_states", receive, js);
    const sensor_msgs::LaserScan laser = scan(stamp, k, 360);
    tf2_msgs::TFMessage tf;
    tf.transforms.push_back(transform(stamp, "odom", "base_link", 0.1 * k, 0.0, 0.0, 0.0));
    trajectory_msgs::JointTrajectory trajectory;
    trajectory.header.stamp = stamp + ros::Duration(0, 5000000);
    trajectory.joint_names = {"a"};
    trajectory.points.resize(1);
    trajectory.points[0].positions = {0.5 * k};
    const ros::Time late = receive + ros::Duration(0, 1000000);
    const auto add = [&](const std::string& name, const auto& sound) {
      if (k == 3 && name == topic)
        recorder.add(name, late, bad);
      else
        recorder.add(name, late, sound);
    };
    add("/scan", laser);
    add("/tf", tf);
    add("/arm/trajectory", trajectory);
  }
  recorder.write(path);
  return path;
}

const char* const kCorruptionSpec = R"(
observation:
  - {topic: /joint_states, type: sensor_msgs/JointState, joints: [a], fields: [position]}
  - {topic: /scan, type: sensor_msgs/LaserScan, sectors: 8}
  - {type: tf2_msgs/TFMessage, target_frame: odom, source_frame: base_link, fields: [translation]}
action: {topic: /arm/trajectory, type: trajectory_msgs/JointTrajectory, joints: [a]}
max_slop: 0.05
)";

TEST_F(RobotTypes, TruncatedOrOverlongMessagesAreCorruptedNeverACrash) {
  const DataSpec spec = parse_ok(kCorruptionSpec);
  // the sound bag ingests
  const IngestionResult sound =
      ingest_bags(spec, {corrupted_bag(path("sound.bag"), "", RawMessage{})}, {});
  ASSERT_TRUE(sound.ok) << sound.error;
  EXPECT_EQ(sound.report.bags[0].pairs, 10);

  const sensor_msgs::LaserScan laser = scan(ms(50060), 3, 360);
  tf2_msgs::TFMessage tf;
  tf.transforms.push_back(transform(ms(50060), "odom", "base_link", 0.3, 0.0, 0.0, 0.0));
  tf.transforms.push_back(transform(ms(50060), "base_link", "laser", 0.2, 0.0, 0.0, 0.0));
  trajectory_msgs::JointTrajectory trajectory;
  trajectory.header.stamp = ms(50065);
  trajectory.joint_names = {"a"};
  trajectory.points.resize(2);
  trajectory.points[0].positions = {1.0};
  trajectory.points[1].positions = {2.0};

  struct Case {
    std::string name, topic, type;
    RawMessage bytes;
  };
  std::vector<Case> cases;
  const auto truncated = [](RawMessage msg, std::size_t cut) {
    msg.bytes.resize(msg.bytes.size() - cut);
    return msg;
  };
  // header: seq, stamp, frame_id "laser" (4 + 5): 21 bytes; seven floats; the ranges' length
  const std::size_t scan_ranges = 21 + 7 * 4;
  RawMessage huge_scan = raw(laser);
  set_u32(huge_scan, scan_ranges, 0x7fffffffu);
  RawMessage huge_intensities = raw(laser);
  set_u32(huge_intensities, scan_ranges + 4 + 360 * 4, 0x40000000u);
  cases.push_back(
      {"scan cut in its ranges", "/scan", "sensor_msgs/LaserScan", truncated(raw(laser), 100)});
  cases.push_back({"scan without its intensities' length", "/scan", "sensor_msgs/LaserScan",
                   truncated(raw(laser), 4)});
  cases.push_back({"scan claiming 2^31 - 1 rays", "/scan", "sensor_msgs/LaserScan", huge_scan});
  cases.push_back(
      {"scan claiming 2^30 intensities", "/scan", "sensor_msgs/LaserScan", huge_intensities});
  // the transforms' count, then each: header (seq, stamp, frame_id), child_frame_id, 7 doubles
  RawMessage many_transforms = raw(tf);
  set_u32(many_transforms, 0, 0x10000000u);
  RawMessage long_frame = raw(tf);
  set_u32(long_frame, 4 + 12, 0xfffffff0u);  // the first frame_id's length
  cases.push_back({"tf message cut in its second transform", "/tf", "tf2_msgs/TFMessage",
                   truncated(raw(tf), 20)});
  cases.push_back(
      {"tf message claiming 2^28 transforms", "/tf", "tf2_msgs/TFMessage", many_transforms});
  cases.push_back({"tf message with a frame id of 4 GB", "/tf", "tf2_msgs/TFMessage", long_frame});
  // header (seq, stamp, frame_id ""), joint_names [a], the points' count
  const std::size_t trajectory_points = 16 + 4 + 4 + 1;
  RawMessage many_points = raw(trajectory);
  set_u32(many_points, trajectory_points, 0x20000000u);
  RawMessage many_positions = raw(trajectory);
  set_u32(many_positions, trajectory_points + 4, 0x08000000u);
  RawMessage many_names = raw(trajectory);
  set_u32(many_names, 16, 0x40000000u);
  cases.push_back({"trajectory cut in its last point", "/arm/trajectory",
                   "trajectory_msgs/JointTrajectory", truncated(raw(trajectory), 3)});
  cases.push_back({"trajectory claiming 2^29 points", "/arm/trajectory",
                   "trajectory_msgs/JointTrajectory", many_points});
  cases.push_back({"trajectory point claiming 2^27 positions", "/arm/trajectory",
                   "trajectory_msgs/JointTrajectory", many_positions});
  cases.push_back({"trajectory claiming 2^30 joint names", "/arm/trajectory",
                   "trajectory_msgs/JointTrajectory", many_names});
  // one byte too many
  RawMessage longer = raw(trajectory);
  longer.bytes.push_back(0);
  cases.push_back({"trajectory with a trailing byte", "/arm/trajectory",
                   "trajectory_msgs/JointTrajectory", longer});

  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string file = path("corrupt.bag");
    corrupted_bag(file, c.topic, c.bytes);
    const IngestionResult result = ingest_bags(spec, {file}, {});
    ASSERT_FALSE(result.ok);
    // message 3 of the topic, received 1 ms after the joint state stamped 50.060 s (lag 3 ms)
    EXPECT_EQ(result.error, "bag '" + file + "', topic '" + c.topic +
                                "': message 3 (t=50.064000) is corrupted (its serialized form "
                                "does not match " +
                                c.type + ")");
  }
}

}  // namespace
}  // namespace adr_imitation::ingest
