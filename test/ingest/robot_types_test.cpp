// The standard robot message types in bags written the way `rosbag record` writes them (every
// receive time lags its header stamp by a few ms with jitter, the topics interleaved in receive
// order): a mobile base (Odometry, LaserScan, Imu, tf, Twist commands) checked against a hand
// computation, tf faults, scans whose ray count changes, NaN sources, WrenchStamped and Joy
// sources, every action type, the data spec's normal form and errors, corrupted messages.
#include <gtest/gtest.h>
#include <rosbag/bag.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "adr_imitation/ingest/bag_ingest.h"
#include "adr_imitation/ingest/data_spec.h"
#include "adr_imitation/ingest/message_types.h"
#include "adr_imitation/ingest/observation_composer.h"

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

// ---- times: integer milliseconds, so that every stamp is exact in a ros::Time ----

ros::Time ms(std::int64_t milliseconds) {
  return ros::Time().fromNSec(static_cast<std::uint64_t>(milliseconds) * 1000000ull);
}

// A recorder's lag behind the publisher: 2 to 6 ms, jittering from message to message
// (`seed` makes each topic's pattern its own).
std::int64_t lag_ms(int seed, int k) {
  return 2 + (7 * k + seed) % 5;
}

// Messages collected with their receive times, written in receive order as `rosbag record`
// writes them.
class Recorder {
 public:
  template <typename Message>
  void add(const std::string& topic, const ros::Time& receive, const Message& msg) {
    entries_.push_back(
        {receive, [topic, receive, msg](rosbag::Bag& bag) { bag.write(topic, receive, msg); }});
  }
  void write(const std::string& path) {
    // (equal receive times in the order the messages were added)
    std::stable_sort(entries_.begin(), entries_.end(),
                     [](const Entry& a, const Entry& b) { return a.receive < b.receive; });
    rosbag::Bag bag(path, rosbag::bagmode::Write);
    for (const Entry& entry : entries_)
      entry.write(bag);
  }

 private:
  struct Entry {
    ros::Time receive;
    std::function<void(rosbag::Bag&)> write;
  };
  std::vector<Entry> entries_;
};

geometry_msgs::Quaternion yaw_quaternion(double yaw) {
  geometry_msgs::Quaternion q;
  q.z = std::sin(yaw / 2);
  q.w = std::cos(yaw / 2);
  return q;
}

geometry_msgs::TransformStamped transform(const ros::Time& stamp, const std::string& parent,
                                          const std::string& child, double x, double y, double z,
                                          double yaw) {
  geometry_msgs::TransformStamped t;
  t.header.stamp = stamp;
  t.header.frame_id = parent;
  t.child_frame_id = child;
  t.transform.translation.x = x;
  t.transform.translation.y = y;
  t.transform.translation.z = z;
  t.transform.rotation = yaw_quaternion(yaw);
  return t;
}

// `value` rounded to a float, as a message's float32 field holds it. Through a volatile: GCC 12's
// SLP vectorizer (-O2 and above) drops the rounding of neighbouring (double)(float) conversions
// in an initializer list.
double f32(double value) {
  const volatile float rounded = static_cast<float>(value);
  return rounded;
}

const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

class RobotTypes : public ::testing::Test {
 protected:
  void SetUp() override {
    char pattern[] = "/tmp/adr_robot_types_test_XXXXXX";
    dir_ = mkdtemp(pattern);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string path(const std::string& name) const { return dir_ + "/" + name; }
  std::string dir_;
};

DataSpec parse_ok(const std::string& text) {
  const DataSpecResult parsed = parse_data_spec(text);
  EXPECT_TRUE(parsed.ok) << parsed.error;
  return parsed.spec;
}

std::string spec_error(const std::string& text) {
  return parse_data_spec(text).error;
}

const TopicReport* topic_report(const BagReport& bag, const std::string& topic) {
  for (const TopicReport& report : bag.topics) {
    if (report.topic == topic)
      return &report;
  }
  return nullptr;
}

std::int64_t dropped(const BagReport& bag, PairStatus status) {
  return bag.dropped[static_cast<int>(status)];
}

// ---- the mobile base ----
//
// From t = 99.9 s: /odom at 50 Hz, /scan at 25 Hz (360 rays), /imu at 100 Hz, /tf (odom ->
// base_link) every tf_period_ms (50 Hz), /tf_static (base_link -> laser) once, until 101.1 s;
// 20 /cmd_vel Twists at 20 Hz from 100.0 s (no header: placed at their receive times).

constexpr std::int64_t kStart = 99900;  // ms
constexpr std::int64_t kEnd = 101100;
constexpr int kCommands = 20;

// the laser in base_link
constexpr double kLaserX = 0.2, kLaserZ = 0.15, kLaserYaw = 0.1;

struct MobileBase {
  std::int64_t tf_period_ms = 20;
  // no /tf stamps strictly between these (ms; -1: no gap)
  std::int64_t tf_gap_from = -1, tf_gap_to = -1;
  // the frame the laser is attached to on /tf_static
  std::string laser_parent = "base_link";
  // scans from this index on have 359 rays (-1: never)
  int short_scans_from = -1;
};

// base_link in odom at the tf message stamped `at` (ms), tau = seconds since kStart:
// x = 5 tau^2, y = tau, yaw = 0.3 + 2 tau
double tau_of(std::int64_t at) {
  return (at - kStart) / 1000.0;
}
double base_x(std::int64_t at) {
  return 5.0 * tau_of(at) * tau_of(at);
}
double base_y(std::int64_t at) {
  return tau_of(at);
}
double base_yaw(std::int64_t at) {
  return 0.3 + 2.0 * tau_of(at);
}

// scan m's rays: in each sector of 45 rays the values 3.0 + 0.001 m + 0.01 v, v a permutation
// of 0..44 (v = 0 at the sector's ray 2, v = 1 at its ray 10), then the REP 117 cases: -inf in
// sector 0, a ray below range_min in 1, the nearest ray NaN in 2, a ray above range_max and a
// +inf ray in 3 and 4, sector 5 NaN but one +inf, sector 6 +inf only, every even ray NaN in 7;
// scan 13 has sector 3 NaN only.
constexpr int kNanSectorScan = 13;

sensor_msgs::LaserScan scan(const ros::Time& stamp, int m, int rays) {
  sensor_msgs::LaserScan msg;
  msg.header.stamp = stamp;
  msg.header.frame_id = "laser";
  msg.angle_min = -3.14159274f;
  msg.angle_increment = 2 * 3.14159274f / 360;
  msg.angle_max = msg.angle_min + msg.angle_increment * 359;
  msg.scan_time = 0.04f;
  msg.range_min = 0.1f;
  msg.range_max = 10.0f;
  msg.ranges.resize(rays);
  for (int i = 0; i < rays; ++i) {
    const int local = i % 45, sector = i / 45;
    const int v = (17 * local + 11) % 45;
    double range = 3.0 + 0.01 * v + 0.001 * m;
    if (i == 0)
      range = -kInf;
    if (i == 45 + 5)
      range = 0.05;
    if (i == 90 + 2)
      range = kNaN;
    if (i == 135 + 20)
      range = kInf;
    if (i == 180 + 7)
      range = 12.0;
    if (sector == 5)
      range = i == 240 ? kInf : kNaN;
    if (sector == 6)
      range = kInf;
    if (sector == 7 && local % 2 == 0)
      range = kNaN;
    if (sector == 3 && m == kNanSectorScan)
      range = kNaN;
    msg.ranges[i] = static_cast<float>(range);
  }
  return msg;
}

// scan m's eight sectors, by construction
std::vector<double> scan_sectors(int m) {
  return {f32(0.1),
          f32(0.1),
          f32(3.0 + 0.01 * 1 + 0.001 * m),
          f32(3.0 + 0.01 * 0 + 0.001 * m),
          f32(3.0 + 0.01 * 0 + 0.001 * m),
          10.0,
          10.0,
          f32(3.0 + 0.01 * 6 + 0.001 * m)};  // the nearest odd ray: v = 6 at ray 5
}

void write_mobile_base(const std::string& path, const MobileBase& options = {}) {
  Recorder recorder;
  for (int i = 0; kStart + 20 * i <= kEnd; ++i) {
    const ros::Time stamp = ms(kStart + 20 * i);
    nav_msgs::Odometry odom;
    odom.header.stamp = stamp;
    odom.header.frame_id = "odom";
    odom.child_frame_id = "base_link";
    odom.pose.pose.position.x = 0.01 * i;
    odom.pose.pose.position.y = -0.02 * i;
    odom.pose.pose.orientation = yaw_quaternion(0.05 * i);
    odom.twist.twist.linear.x = 0.5 + 0.01 * i;
    odom.twist.twist.angular.z = 0.25 - 0.005 * i;
    recorder.add("/odom", stamp + ros::Duration(0, lag_ms(1, i) * 1000000), odom);
  }
  for (int m = 0; kStart + 40 * m <= kEnd; ++m) {
    const ros::Time stamp = ms(kStart + 40 * m);
    const int rays = options.short_scans_from >= 0 && m >= options.short_scans_from ? 359 : 360;
    recorder.add("/scan", stamp + ros::Duration(0, lag_ms(2, m) * 1000000), scan(stamp, m, rays));
  }
  for (int n = 0; kStart + 10 * n <= kEnd; ++n) {
    const ros::Time stamp = ms(kStart + 10 * n);
    sensor_msgs::Imu imu;
    imu.header.stamp = stamp;
    imu.orientation.w = 1.0;
    imu.angular_velocity.z = 0.001 * n;
    imu.linear_acceleration.x = 1.0 - 0.002 * n;
    recorder.add("/imu", stamp + ros::Duration(0, lag_ms(3, n) * 1000000), imu);
  }
  for (int j = 0; kStart + options.tf_period_ms * j <= kEnd; ++j) {
    const std::int64_t at = kStart + options.tf_period_ms * j;
    if (at > options.tf_gap_from && at < options.tf_gap_to)
      continue;
    tf2_msgs::TFMessage tf;
    tf.transforms.push_back(
        transform(ms(at), "odom", "base_link", base_x(at), base_y(at), 0.0, base_yaw(at)));
    recorder.add("/tf", ms(at) + ros::Duration(0, lag_ms(4, j) * 1000000), tf);
  }
  tf2_msgs::TFMessage tf_static;
  tf_static.transforms.push_back(
      transform(ms(kStart), options.laser_parent, "laser", kLaserX, 0.0, kLaserZ, kLaserYaw));
  recorder.add("/tf_static", ms(kStart + 1), tf_static);
  for (int k = 0; k < kCommands; ++k) {
    geometry_msgs::Twist command;
    command.linear.x = 0.1 * k;
    command.linear.y = 99.0;  // not selected
    command.angular.z = -0.05 * k;
    recorder.add("/cmd_vel", ms(100000 + 50 * k + lag_ms(0, k)), command);
  }
  recorder.write(path);
}

// the receive time of command k: the action's time
ros::Time command_time(int k) {
  return ms(100000 + 50 * k + lag_ms(0, k));
}

const char* const kMobileBaseSpec = R"(
observation:
  - {topic: /odom, type: nav_msgs/Odometry, orientation: yaw,
     fields: [position.x, position.y, orientation, linear.x, angular.z]}
  - {topic: /scan, type: sensor_msgs/LaserScan, sectors: 8}
  - {topic: /imu, type: sensor_msgs/Imu, fields: [angular_velocity.z, linear_acceleration.x]}
  - {type: tf2_msgs/TFMessage, target_frame: odom, source_frame: laser,
     fields: [translation.x, translation.y, rotation], orientation: yaw}
action: {topic: /cmd_vel, type: geometry_msgs/Twist, fields: [linear.x, angular.z]}
max_slop: 0.05
)";

// odom <- laser at `t`: base_link interpolated between the /tf messages around t (translation
// linearly, the yaw linearly: slerp about one axis), then the laser's static offset
std::vector<double> expected_laser_in_odom(const ros::Time& t, const MobileBase& options = {}) {
  std::int64_t before = -1, after = -1;  // ms
  for (std::int64_t at = kStart; at <= kEnd; at += options.tf_period_ms) {
    if (at > options.tf_gap_from && at < options.tf_gap_to)
      continue;
    if (ms(at) <= t)
      before = at;
    else if (after < 0)
      after = at;
  }
  const double r = (t - ms(before)).toSec() / (ms(after) - ms(before)).toSec();
  const double x = base_x(before) + r * (base_x(after) - base_x(before));
  const double y = base_y(before) + r * (base_y(after) - base_y(before));
  const double yaw = base_yaw(before) + r * (base_yaw(after) - base_yaw(before));
  return {x + kLaserX * std::cos(yaw), y + kLaserX * std::sin(yaw), std::sin(yaw + kLaserYaw),
          std::cos(yaw + kLaserYaw)};
}

// the whole observation of command k, by hand: each source's newest message at or before it
std::vector<double> expected_mobile_base(int k, const MobileBase& options = {}) {
  const ros::Time t = command_time(k);
  const std::int64_t since = (t - ms(kStart)).toNSec() / 1000000;  // ms
  const int i = static_cast<int>(since / 20), m = static_cast<int>(since / 40),
            n = static_cast<int>(since / 10);
  std::vector<double> out = {0.01 * i,           -0.02 * i,      std::sin(0.05 * i),
                             std::cos(0.05 * i), 0.5 + 0.01 * i, 0.25 - 0.005 * i};
  const std::vector<double> sectors = scan_sectors(m);
  out.insert(out.end(), sectors.begin(), sectors.end());
  out.push_back(0.001 * n);
  out.push_back(1.0 - 0.002 * n);
  const std::vector<double> tf = expected_laser_in_odom(t, options);
  out.insert(out.end(), tf.begin(), tf.end());
  return out;
}

TEST_F(RobotTypes, AMobileBaseBagComposesAsComputedByHand) {
  write_mobile_base(path("base.bag"));
  const DataSpec spec = parse_ok(kMobileBaseSpec);
  const IngestionResult result = ingest_bags(spec, {path("base.bag")}, {});
  ASSERT_TRUE(result.ok) << result.error;
  const BagReport& bag = result.report.bags[0];

  // counts: one action pairs with scan 13 (its sector 3 is NaN only)
  EXPECT_EQ(bag.actions, kCommands);
  EXPECT_EQ(bag.pairs, kCommands - 1);
  EXPECT_EQ(dropped(bag, PairStatus::kNonFinite), 1);
  EXPECT_EQ(bag.total_dropped(), 1);
  EXPECT_TRUE(bag.problems.empty()) << bag.problems.front();
  const std::vector<std::pair<std::string, std::int64_t>> messages = {
      {"/odom", 61}, {"/scan", 31},     {"/imu", 121},
      {"/tf", 61},   {"/tf_static", 1}, {"/cmd_vel", 20}};
  for (const auto& [topic, count] : messages) {
    const TopicReport* report = topic_report(bag, topic);
    ASSERT_NE(report, nullptr) << topic;
    EXPECT_EQ(report->messages, count) << topic;
    EXPECT_EQ(report->non_monotonic, 0) << topic;
  }
  EXPECT_EQ(topic_report(bag, "/tf_static")->type, "tf2_msgs/TFMessage");

  // the layout
  const std::vector<std::string> names = {"/odom:position.x",
                                          "/odom:position.y",
                                          "/odom:orientation.sin_yaw",
                                          "/odom:orientation.cos_yaw",
                                          "/odom:linear.x",
                                          "/odom:angular.z",
                                          "/scan:sector[0]",
                                          "/scan:sector[1]",
                                          "/scan:sector[2]",
                                          "/scan:sector[3]",
                                          "/scan:sector[4]",
                                          "/scan:sector[5]",
                                          "/scan:sector[6]",
                                          "/scan:sector[7]",
                                          "/imu:angular_velocity.z",
                                          "/imu:linear_acceleration.x",
                                          "/tf:translation.x",
                                          "/tf:translation.y",
                                          "/tf:rotation.sin_yaw",
                                          "/tf:rotation.cos_yaw"};
  EXPECT_EQ(result.report.observation_names, names);
  EXPECT_EQ(result.report.action_names,
            (std::vector<std::string>{"/cmd_vel:linear.x", "/cmd_vel:angular.z"}));
  const core::Dataset& d = result.dataset;
  ASSERT_EQ(d.observation_dim(), 20);
  ASSERT_EQ(d.action_dim(), 2);
  ASSERT_EQ(d.size(), kCommands - 1);

  // command 3 at 100.153 s, written out: odom 12 (100.14), scan 6 (100.14), imu 25 (100.15),
  // base_link 65% of the way from the tf at 100.14 s (x 0.288, y 0.24, yaw 0.78) to the one at
  // 100.16 s (x 0.338, y 0.26, yaw 0.82): x 0.3205, y 0.253, yaw 0.806
  ASSERT_EQ(command_time(3), ms(100153));
  const double command3[20] = {0.12,
                               -0.24,
                               0.56464247339503537,  // sin(0.6)
                               0.82533561490967833,  // cos(0.6)
                               0.62,
                               0.19,
                               0.10000000149011612,  // range_min (a float)
                               0.10000000149011612,
                               3.0160000324249268,  // 3.016 as a float
                               3.0060000419616699,
                               3.0060000419616699,
                               10.0,
                               10.0,
                               3.0659999847412109,
                               0.025,
                               0.95,
                               0.45897801158867901,  // 0.3205 + 0.2 cos(0.806)
                               0.39730467874066211,  // 0.253 + 0.2 sin(0.806)
                               0.78704244721711514,  // sin(0.906)
                               0.6168988460667556};  // cos(0.906)
  for (int r = 0; r < 20; ++r)
    EXPECT_NEAR(d.observations(r, 3), command3[r], 1e-12) << names[r];
  EXPECT_NEAR(d.actions(0, 3), 0.3, 1e-15);
  EXPECT_NEAR(d.actions(1, 3), -0.15, 1e-15);

  // every pair: command 9 (at 100.454 s, scan 13) is dropped
  int column = 0;
  for (int k = 0; k < kCommands; ++k) {
    if (k == 9)
      continue;
    SCOPED_TRACE("command " + std::to_string(k));
    const std::vector<double> expected = expected_mobile_base(k);
    for (int r = 0; r < 20; ++r)
      EXPECT_NEAR(d.observations(r, column), expected[r], 1e-12) << names[r];
    EXPECT_DOUBLE_EQ(d.actions(0, column), 0.1 * k);
    EXPECT_DOUBLE_EQ(d.actions(1, column), -0.05 * k);
    ++column;
  }
  EXPECT_EQ((command_time(9) - ms(kStart)).toNSec() / 40000000, kNanSectorScan);

  // the resolved spec (what the model file stores) composes the bag's messages as ingestion did:
  // the scan's rays stay rays
  const DataSpecResult stored = parse_data_spec(to_yaml(result.resolved_spec));
  ASSERT_TRUE(stored.ok) << stored.error << "\n" << to_yaml(result.resolved_spec);
  EXPECT_EQ(stored.spec.observation[1].dim, 360);
  EXPECT_EQ(stored.spec.observation[1].sectors, 8);
  EXPECT_EQ(to_yaml(stored.spec), to_yaml(result.resolved_spec));
  ObservationComposer server(stored.spec);
  ASSERT_TRUE(server.dimensions_known());
  EXPECT_EQ(server.dimension(), 20);
  std::vector<double> sectors(8);
  ASSERT_EQ(server.extract(1, scan(ms(100140), 6, 360), sectors.data()), ValueStatus::kOk);
  for (int s = 0; s < 8; ++s)
    EXPECT_EQ(sectors[s], command3[6 + s]) << s;
}

// A tf at 10 Hz: an action up to 0.1 s after its newest transform. With max_slop 0.05 those
// more than 0.05 s after it are refused, as a 10 Hz message source's would be (and as the server
// refuses them, live, before the next transform arrives); a max_slop of the tf's period pairs
// them all, interpolated.
TEST_F(RobotTypes, ASlowTfPairsWithinMaxSlopOfItsNewestTransform) {
  MobileBase options;
  options.tf_period_ms = 100;
  write_mobile_base(path("slow_tf.bag"), options);
  DataSpec spec = parse_ok(kMobileBaseSpec);
  spec.max_dropped_fraction = 0.6;
  const IngestionResult strict = ingest_bags(spec, {path("slow_tf.bag")}, {});
  ASSERT_TRUE(strict.ok) << strict.error;
  // the odd commands (100.05 s + 2..6 ms, ...) are 52..56 ms after a transform; command 9 pairs
  // with the NaN scan first
  EXPECT_EQ(dropped(strict.report.bags[0], PairStatus::kNoTransform), 9);
  EXPECT_EQ(dropped(strict.report.bags[0], PairStatus::kNonFinite), 1);
  EXPECT_EQ(strict.report.bags[0].problems[0],
            "bag '" + path("slow_tf.bag") +
                "', tf source 'odom' <- 'laser': no transform for 10 of 20 action times (first at "
                "t=100.054000: transform 'odom' -> 'base_link': the newest at or before this "
                "time is at t=100.000000, 0.054 s earlier (more than max_slop 0.05))");

  spec.max_slop = 0.1;
  const IngestionResult result = ingest_bags(spec, {path("slow_tf.bag")}, {});
  ASSERT_TRUE(result.ok) << result.error;
  EXPECT_EQ(result.report.bags[0].pairs, kCommands - 1);
  EXPECT_TRUE(result.report.bags[0].problems.empty());
  // command 3 at 100.153 s: base_link 53% of the way from the tf at 100.1 s (x 0.2, y 0.2,
  // yaw 0.7) to the one at 100.2 s (x 0.45, y 0.3, yaw 0.9): x 0.3325, y 0.253, yaw 0.806
  const double command3[4] = {0.47097801158867902,  // 0.3325 + 0.2 cos(0.806)
                              0.39730467874066211,  // 0.253 + 0.2 sin(0.806)
                              0.78704244721711503,  // sin(0.906)
                              0.6168988460667556};  // cos(0.906)
  for (int r = 0; r < 4; ++r)
    EXPECT_NEAR(result.dataset.observations(16 + r, 3), command3[r], 1e-12);
  int column = 0;
  for (int k = 0; k < kCommands; ++k) {
    if (k == 9)
      continue;
    const std::vector<double> expected = expected_mobile_base(k, options);
    for (int r = 0; r < 20; ++r)
      EXPECT_NEAR(result.dataset.observations(r, column), expected[r], 1e-12) << k << ", " << r;
    ++column;
  }
}

// REP 117 ray by ray (sectors 0) and in sectors that do not divide the rays evenly
TEST(LaserScan, RangesFollowRep117) {
  const DataSpec every = parse_ok(
      "observation:\n  - {topic: /scan, type: sensor_msgs/LaserScan}\n"
      "action: {topic: /a, type: std_msgs/Float64MultiArray}\n");
  ObservationComposer rays(every);
  EXPECT_EQ(rays.source_dimension(0), 0);  // fixed by the first message
  sensor_msgs::LaserScan msg;
  msg.range_min = 0.5f;
  msg.range_max = 4.0f;
  msg.ranges = {1.0f, -static_cast<float>(kInf), 0.25f, static_cast<float>(kInf), 5.0f, 2.0f, 0.5f};
  std::vector<double> out(7, -1.0);
  ASSERT_EQ(rays.extract(0, msg, out.data()), ValueStatus::kOk);
  EXPECT_EQ(rays.source_dimension(0), 7);
  EXPECT_EQ(out, (std::vector<double>{1.0, 0.5, 0.5, 4.0, 4.0, 2.0, 0.5}));
  EXPECT_EQ(rays.value_names(),
            (std::vector<std::string>{"/scan:range[0]", "/scan:range[1]", "/scan:range[2]",
                                      "/scan:range[3]", "/scan:range[4]", "/scan:range[5]",
                                      "/scan:range[6]"}));
  // one NaN ray: nothing to skip it for
  msg.ranges[5] = static_cast<float>(kNaN);
  EXPECT_EQ(rays.extract(0, msg, out.data()), ValueStatus::kNonFinite);
  // another number of rays
  msg.ranges.push_back(1.0f);
  EXPECT_EQ(rays.extract(0, msg, out.data()), ValueStatus::kWrongDimension);
  EXPECT_EQ(rays.describe_mismatch(0, msg),
            "sensor_msgs/LaserScan message has 8 rays; earlier messages had 7");

  // 3 sectors of 7 rays: rays [0, 2), [2, 4), [4, 7)
  const DataSpec three = parse_ok(
      "observation:\n  - {topic: /scan, type: sensor_msgs/LaserScan, sectors: 3}\n"
      "action: {topic: /a, type: std_msgs/Float64MultiArray}\n");
  ObservationComposer sectors(three);
  EXPECT_EQ(sectors.source_dimension(0), 3);
  msg.ranges = {3.0f, static_cast<float>(kNaN), static_cast<float>(kInf),
                2.5f, static_cast<float>(kNaN), 6.0f,
                3.5f};
  ASSERT_EQ(sectors.extract(0, msg, out.data()), ValueStatus::kOk);
  EXPECT_EQ(std::vector<double>(out.begin(), out.begin() + 3),
            (std::vector<double>{3.0, 2.5, 3.5}));
  msg.ranges = {static_cast<float>(kNaN), static_cast<float>(kNaN), 1.0f, 1.0f, 1.0f, 1.0f, 1.0f};
  EXPECT_EQ(sectors.extract(0, msg, out.data()), ValueStatus::kNonFinite);
  // fewer rays than sectors
  sensor_msgs::LaserScan two;
  two.ranges = {1.0f, 1.0f};
  ObservationComposer fresh(three);
  EXPECT_EQ(fresh.extract(0, two, out.data()), ValueStatus::kWrongDimension);
  EXPECT_EQ(fresh.describe_mismatch(0, two),
            "sensor_msgs/LaserScan message has 2 rays, fewer than the data spec's 3 sectors");
}

// ---- tf faults ----

TEST_F(RobotTypes, ATfGapLongerThanMaxSlopDropsItsActionsAsNoTransform) {
  // odom -> base_link at 50 Hz with nothing between 100.3 s and 100.7 s
  MobileBase options;
  options.tf_period_ms = 20;
  options.tf_gap_from = 100300;
  options.tf_gap_to = 100700;
  write_mobile_base(path("gap.bag"), options);
  DataSpec spec = parse_ok(kMobileBaseSpec);
  spec.max_dropped_fraction = 0.5;
  const IngestionResult result = ingest_bags(spec, {path("gap.bag")}, {});
  ASSERT_TRUE(result.ok) << result.error;
  const BagReport& bag = result.report.bags[0];
  // commands 7..13 (100.356 s .. 100.653 s) are more than max_slop after the last transform
  // before the gap; command 6 (100.304 s) is 4 ms after it, command 14 (100.705 s) after the
  // gap. Command 9 pairs with the NaN scan, the source before the tf source: non_finite.
  EXPECT_EQ(dropped(bag, PairStatus::kNoTransform), 6);
  EXPECT_EQ(dropped(bag, PairStatus::kNonFinite), 1);
  EXPECT_EQ(bag.pairs, kCommands - 7);
  ASSERT_EQ(bag.problems.size(), 1u);
  EXPECT_EQ(bag.problems[0], "bag '" + path("gap.bag") +
                                 "', tf source 'odom' <- 'laser': no transform for 7 of 20 "
                                 "action times (first at t=100.356000: transform 'odom' -> "
                                 "'base_link': the newest at or before this time is at "
                                 "t=100.300000, 0.056 s earlier (more than max_slop 0.05))");
  EXPECT_NE(result.report.to_text().find("non_finite 1, wrong_dimension 0, non_monotonic_stamps "
                                         "0, no_transform 6"),
            std::string::npos)
      << result.report.to_text();
  EXPECT_NE(result.report.to_text().find("first mismatch: " + bag.problems[0]), std::string::npos);
  // the pairs around the gap hold the transform interpolated as before
  // (command 6 between the transforms at 100.3 s and 100.7 s)
  const std::vector<double> before = expected_laser_in_odom(command_time(6), options);
  const std::vector<double> after = expected_laser_in_odom(command_time(14), options);
  for (int r = 0; r < 4; ++r) {
    EXPECT_NEAR(result.dataset.observations(16 + r, 6), before[r], 1e-12);
    EXPECT_NEAR(result.dataset.observations(16 + r, 7), after[r], 1e-12);
  }
  // the default max_dropped_fraction refuses the bag, naming the frames
  const IngestionResult refused = ingest_bags(parse_ok(kMobileBaseSpec), {path("gap.bag")}, {});
  EXPECT_EQ(refused.error, "bag '" + path("gap.bag") +
                               "': 7 of 20 pairs dropped (35.0%: non_finite 1, no_transform 6), "
                               "more than "
                               "max_dropped_fraction 0.1; first mismatch: " +
                               bag.problems[0]);
}

TEST_F(RobotTypes, ATfTreeThatIsNotConnectedDropsEveryPair) {
  MobileBase options;
  options.laser_parent = "base_laser";  // not attached to base_link
  write_mobile_base(path("apart.bag"), options);
  const IngestionResult result = ingest_bags(parse_ok(kMobileBaseSpec), {path("apart.bag")}, {});
  ASSERT_FALSE(result.ok);
  const BagReport& bag = result.report.bags[0];
  // command 9 pairs with the NaN scan first
  EXPECT_EQ(dropped(bag, PairStatus::kNoTransform), kCommands - 1);
  EXPECT_EQ(dropped(bag, PairStatus::kNonFinite), 1);
  const std::string problem =
      "bag '" + path("apart.bag") +
      "', tf source 'odom' <- 'laser': no transform for 20 of 20 action times (first at "
      "t=100.002000: Could not find a connection between 'odom' and 'laser' because they are "
      "not part of the same tree.Tf has two or more unconnected trees.)";
  ASSERT_EQ(bag.problems.size(), 1u);
  EXPECT_EQ(bag.problems[0], problem);
  EXPECT_EQ(
      result.error,
      "bag '" + path("apart.bag") +
          "': all 20 pairs dropped (non_finite 1, no_transform 19); first mismatch: " + problem);
}

TEST_F(RobotTypes, AFrameThatNeverAppearsDropsEveryPairAndIsNamed) {
  write_mobile_base(path("base.bag"));
  std::string text = kMobileBaseSpec;
  text.replace(text.find("source_frame: laser"), 19, "source_frame: camera");
  const IngestionResult result = ingest_bags(parse_ok(text), {path("base.bag")}, {});
  ASSERT_FALSE(result.ok);
  const std::string problem =
      "bag '" + path("base.bag") +
      "', tf source 'odom' <- 'camera': no transform for 20 of 20 action times (first at "
      "t=100.002000: \"camera\" passed to lookupTransform argument source_frame does not exist. )";
  ASSERT_EQ(result.report.bags[0].problems.size(), 1u);
  EXPECT_EQ(result.report.bags[0].problems[0], problem);
  EXPECT_EQ(
      result.error,
      "bag '" + path("base.bag") +
          "': all 20 pairs dropped (non_finite 1, no_transform 19); first mismatch: " + problem);
}

// A tf source has no time_offset (nor stamp): its transforms carry their own stamps, and its
// normal form has neither key.
TEST_F(RobotTypes, ATfSourceHasNoTimeOffset) {
  std::string text = kMobileBaseSpec;
  text.replace(text.find("orientation: yaw}\naction"), 17, "orientation: yaw, time_offset: 0.02}");
  EXPECT_EQ(spec_error(text),
            "data spec: observation[3].time_offset: not for a tf source (its transforms carry "
            "their own stamps)");
  // the stored spec of a bag with a tf source reads back
  write_mobile_base(path("base.bag"));
  const IngestionResult result = ingest_bags(parse_ok(kMobileBaseSpec), {path("base.bag")}, {});
  ASSERT_TRUE(result.ok) << result.error;
  const std::string normal = to_yaml(result.resolved_spec);
  const std::size_t tf = normal.find("  - topic: \"/tf\"\n");
  ASSERT_NE(tf, std::string::npos);
  EXPECT_EQ(normal.substr(tf, normal.find("action:") - tf),
            "  - topic: \"/tf\"\n"
            "    type: tf2_msgs/TFMessage\n"
            "    fields: [\"translation.x\", \"translation.y\", \"rotation\"]\n"
            "    target_frame: \"odom\"\n"
            "    source_frame: \"laser\"\n"
            "    orientation: yaw\n");
  const DataSpecResult stored = parse_data_spec(normal);
  ASSERT_TRUE(stored.ok) << stored.error;
  EXPECT_EQ(to_yaml(stored.spec), normal);
}

// ---- scans and sources that do not fit ----

TEST_F(RobotTypes, AScanWhoseRayCountChangesIsDroppedAsWrongDimension) {
  MobileBase options;
  options.short_scans_from = 20;  // 100.7 s on
  write_mobile_base(path("rays.bag"), options);
  DataSpec spec = parse_ok(kMobileBaseSpec);
  spec.max_dropped_fraction = 0.5;
  const IngestionResult result = ingest_bags(spec, {path("rays.bag")}, {});
  ASSERT_TRUE(result.ok) << result.error;
  const BagReport& bag = result.report.bags[0];
  // commands 14..19 (from 100.706 s) pair with the short scans; command 9 with the NaN one
  EXPECT_EQ(dropped(bag, PairStatus::kWrongDimension), 6);
  EXPECT_EQ(dropped(bag, PairStatus::kNonFinite), 1);
  EXPECT_EQ(bag.pairs, kCommands - 7);
  const std::string problem = "bag '" + path("rays.bag") +
                              "', topic '/scan': message 20 (t=100.704000): sensor_msgs/LaserScan "
                              "message has 359 rays; earlier messages had 360";
  ASSERT_EQ(bag.problems.size(), 1u);
  EXPECT_EQ(bag.problems[0], problem);
  EXPECT_NE(result.report.to_text().find("\n  first mismatch: " + problem + "\n"),
            std::string::npos);
  // with the rays fixed by the spec, the message says so
  spec.observation[1].dim = 360;
  const IngestionResult fixed = ingest_bags(spec, {path("rays.bag")}, {});
  ASSERT_TRUE(fixed.ok) << fixed.error;
  EXPECT_EQ(fixed.report.bags[0].problems[0],
            "bag '" + path("rays.bag") +
                "', topic '/scan': message 20 (t=100.704000): sensor_msgs/LaserScan message "
                "has 359 rays; the data spec's dim is 360");
}

// a Twist observation (no header: at its receive time) with NaN in two messages
TEST_F(RobotTypes, NanInATwistSourceDropsItsPairsAsNonFinite) {
  Recorder recorder;
  for (int k = 0; k < 40; ++k) {
    geometry_msgs::Twist velocity;
    velocity.linear.x = 0.1 * k;
    velocity.angular.z = k == 11 || k == 12 ? kNaN : 0.01 * k;
    velocity.angular.x = kNaN;  // not selected
    recorder.add("/velocity", ms(10000 + 20 * k + lag_ms(0, k)), velocity);
    sensor_msgs::JointState command;
    command.header.stamp = ms(10000 + 20 * k + 10);
    command.name = {"wheel"};
    command.velocity = {1.0 * k};
    recorder.add("/wheel_command", command.header.stamp + ros::Duration(0, lag_ms(1, k) * 1000000),
                 command);
  }
  recorder.write(path("twist.bag"));
  const DataSpec spec = parse_ok(R"(
observation:
  - {topic: /velocity, type: geometry_msgs/Twist, fields: [linear.x, angular.z]}
action: {topic: /wheel_command, type: sensor_msgs/JointState, joints: [wheel], fields: [velocity]}
)");
  EXPECT_EQ(spec.observation[0].stamp, StampSource::kReceive);
  const IngestionResult result = ingest_bags(spec, {path("twist.bag")}, {});
  ASSERT_TRUE(result.ok) << result.error;
  const BagReport& bag = result.report.bags[0];
  EXPECT_EQ(dropped(bag, PairStatus::kNonFinite), 2);
  EXPECT_EQ(bag.pairs, 38);
  EXPECT_EQ(bag.total_dropped(), 2);
  EXPECT_EQ(result.report.action_names,
            (std::vector<std::string>{"/wheel_command:wheel.velocity"}));
  EXPECT_DOUBLE_EQ(result.dataset.observations(0, 11), 1.3);  // command 13
  EXPECT_DOUBLE_EQ(result.dataset.actions(0, 11), 13.0);
}

// WrenchStamped and Joy observation sources; the Joy's default: every axis, then every button
TEST_F(RobotTypes, WrenchAndJoySources) {
  Recorder recorder;
  for (int k = 0; k < 30; ++k) {
    const ros::Time stamp = ms(20000 + 20 * k);
    geometry_msgs::WrenchStamped wrench;
    wrench.header.stamp = stamp;
    wrench.wrench.force.x = 1.0 + k;
    wrench.wrench.force.y = 2.0;
    wrench.wrench.force.z = -9.81;
    wrench.wrench.torque.x = 0.01 * k;
    wrench.wrench.torque.y = -0.02 * k;
    wrench.wrench.torque.z = 0.5;
    recorder.add("/wrench", stamp + ros::Duration(0, lag_ms(0, k) * 1000000), wrench);
    sensor_msgs::Joy joy;
    joy.header.stamp = stamp + ros::Duration(0, 5000000);
    joy.axes = {0.1f * k, -0.5f, 0.25f};
    joy.buttons = {k % 2, 1};
    recorder.add("/joy", joy.header.stamp + ros::Duration(0, lag_ms(1, k) * 1000000), joy);
    std_msgs::Float64MultiArray command;
    command.data = {0.5 * k};
    recorder.add("/command", stamp + ros::Duration(0, 10000000), command);
  }
  recorder.write(path("wrench_joy.bag"));
  const DataSpec spec = parse_ok(R"(
observation:
  - {topic: /wrench, type: geometry_msgs/WrenchStamped, fields: [force, torque.z]}
  - {topic: /joy, type: sensor_msgs/Joy}
  - {topic: /joy, type: sensor_msgs/Joy, axes: [2, 0], buttons: [1]}
action: {topic: /command, type: std_msgs/Float64MultiArray}
)");
  EXPECT_EQ(spec.observation[1].declared_dimension(), 0);  // fixed by the first message
  EXPECT_EQ(spec.observation[2].declared_dimension(), 3);
  const IngestionResult result = ingest_bags(spec, {path("wrench_joy.bag")}, {});
  ASSERT_TRUE(result.ok) << result.error;
  EXPECT_EQ(result.report.bags[0].pairs, 30);
  EXPECT_EQ(result.report.observation_names,
            (std::vector<std::string>{"/wrench:force.x", "/wrench:force.y", "/wrench:force.z",
                                      "/wrench:torque.z", "/joy:axes[0]", "/joy:axes[1]",
                                      "/joy:axes[2]", "/joy:buttons[0]", "/joy:buttons[1]",
                                      "/joy:axes[2]", "/joy:axes[0]", "/joy:buttons[1]"}));
  const core::Dataset& d = result.dataset;
  ASSERT_EQ(d.observation_dim(), 12);
  for (int k = 0; k < 30; ++k) {
    SCOPED_TRACE(k);
    const std::vector<double> expected = {
        1.0 + k, 2.0,  -9.81,         0.5, f32(0.1f * k), -0.5, 0.25, static_cast<double>(k % 2),
        1.0,     0.25, f32(0.1f * k), 1.0};
    for (int r = 0; r < 12; ++r)
      EXPECT_EQ(d.observations(r, k), expected[r]) << result.report.observation_names[r];
  }
  // the stored spec lists the Joy's axes and buttons: the server knows the layout
  const DataSpecResult stored = parse_data_spec(to_yaml(result.resolved_spec));
  ASSERT_TRUE(stored.ok) << stored.error;
  EXPECT_EQ(stored.spec.observation[1].axes, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(stored.spec.observation[1].buttons, (std::vector<int>{0, 1}));
  EXPECT_EQ(ObservationComposer(stored.spec).dimension(), 12);
}

TEST_F(RobotTypes, AJoyWhoseAxesChangeIsDroppedAsWrongDimension) {
  Recorder recorder;
  for (int k = 0; k < 20; ++k) {
    sensor_msgs::Joy joy;
    joy.header.stamp = ms(20000 + 20 * k);
    joy.axes.assign(k >= 15 ? 2 : 3, 0.5f);
    joy.buttons = {1, 0};
    recorder.add("/joy", joy.header.stamp + ros::Duration(0, 3000000), joy);
    std_msgs::Float64MultiArray command;
    command.data = {0.5 * k};
    recorder.add("/command", joy.header.stamp + ros::Duration(0, 10000000), command);
  }
  recorder.write(path("joy.bag"));
  DataSpec spec = parse_ok(R"(
observation:
  - {topic: /joy, type: sensor_msgs/Joy}
action: {topic: /command, type: std_msgs/Float64MultiArray}
max_dropped_fraction: 0.5
)");
  const IngestionResult result = ingest_bags(spec, {path("joy.bag")}, {});
  ASSERT_TRUE(result.ok) << result.error;
  EXPECT_EQ(dropped(result.report.bags[0], PairStatus::kWrongDimension), 5);
  ASSERT_EQ(result.report.bags[0].problems.size(), 1u);
  EXPECT_EQ(result.report.bags[0].problems[0],
            "bag '" + path("joy.bag") +
                "', topic '/joy': message 15 (t=20.303000): sensor_msgs/Joy message has 2 axes "
                "and 2 buttons; earlier messages had 3 and 2");
}

// ---- action types ----

// a JointState observation at 50 Hz from t0 (ms), stamped, received a few ms later
void add_joint_states(Recorder& recorder, std::int64_t t0, int count) {
  for (int k = 0; k < count; ++k) {
    sensor_msgs::JointState js;
    js.header.stamp = ms(t0 + 20 * k);
    js.name = {"shoulder", "elbow"};
    js.position = {0.01 * k, -0.02 * k};
    recorder.add("/joint_states", js.header.stamp + ros::Duration(0, lag_ms(5, k) * 1000000), js);
  }
}

const char* const kJointStatesSource =
    "observation:\n  - {topic: /joint_states, type: sensor_msgs/JointState, joints: [shoulder, "
    "elbow], fields: [position]}\n";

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
