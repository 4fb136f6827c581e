// Bags of the standard robot message types for the robot-type tests (robot_*_test.cpp), written
// the way `rosbag record` writes them: every receive time lags its header stamp by a few ms with
// jitter, the topics interleaved in receive order. The mobile base (Odometry, LaserScan, Imu, tf,
// Twist commands) with the hand computation of its observations, a JointState source, and what
// the tests share around them: a fixture with a temporary directory and the data spec's parser.
#pragma once

#include <gtest/gtest.h>
#include <rosbag/bag.h>
#include <stdlib.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "adr_imitation/ingest/bag_ingest.h"
#include "adr_imitation/ingest/data_spec.h"
#include "adr_imitation/ingest/message_types.h"

namespace adr_imitation::ingest::robot_bags {

// ---- times: integer milliseconds, so that every stamp is exact in a ros::Time ----

// `milliseconds` since the epoch as a ros::Time.
inline ros::Time ms(std::int64_t milliseconds) {
  return ros::Time().fromNSec(static_cast<std::uint64_t>(milliseconds) * 1000000ull);
}

// A recorder's lag behind the publisher: 2 to 6 ms, jittering from message to message
// (`seed` makes each topic's pattern its own).
inline std::int64_t lag_ms(int seed, int k) {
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

// The rotation by `yaw` (radians) about z.
inline geometry_msgs::Quaternion yaw_quaternion(double yaw) {
  geometry_msgs::Quaternion q;
  q.z = std::sin(yaw / 2);
  q.w = std::cos(yaw / 2);
  return q;
}

// `child` in `parent` at `stamp`: translated by (x, y, z), rotated by `yaw` about z.
inline geometry_msgs::TransformStamped transform(const ros::Time& stamp, const std::string& parent,
                                                 const std::string& child, double x, double y,
                                                 double z, double yaw) {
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
inline double f32(double value) {
  const volatile float rounded = static_cast<float>(value);
  return rounded;
}

// a quiet NaN and +infinity, for the non-finite values of messages
inline const double kNaN = std::numeric_limits<double>::quiet_NaN();
inline const double kInf = std::numeric_limits<double>::infinity();

// ---- the tests' support ----

// A test with a temporary directory of its own for its bags, removed after the test.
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

// `text` parsed as a data spec; a failed expectation (with the parser's error) when it does
// not parse.
inline DataSpec parse_ok(const std::string& text) {
  const DataSpecResult parsed = parse_data_spec(text);
  EXPECT_TRUE(parsed.ok) << parsed.error;
  return parsed.spec;
}

// The parser's error for `text` (empty when it parses).
inline std::string spec_error(const std::string& text) {
  return parse_data_spec(text).error;
}

// How many of the bag's pairs were dropped as `status`.
inline std::int64_t dropped(const BagReport& bag, PairStatus status) {
  return bag.dropped[static_cast<int>(status)];
}

// ---- the mobile base ----
//
// From t = 99.9 s: /odom at 50 Hz, /scan at 25 Hz (360 rays), /imu at 100 Hz, /tf (odom ->
// base_link) every tf_period_ms (50 Hz), /tf_static (base_link -> laser) once, until 101.1 s;
// 20 /cmd_vel Twists at 20 Hz from 100.0 s (no header: placed at their receive times).

// the bag's first and last stamp, and the number of commands
inline constexpr std::int64_t kStart = 99900;  // ms
inline constexpr std::int64_t kEnd = 101100;
inline constexpr int kCommands = 20;

// the laser in base_link
inline constexpr double kLaserX = 0.2, kLaserZ = 0.15, kLaserYaw = 0.1;

// How write_mobile_base() departs from the sound mobile base (the defaults).
struct MobileBase {
  // the period of /tf (ms)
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
inline double tau_of(std::int64_t at) {
  return (at - kStart) / 1000.0;
}
inline double base_x(std::int64_t at) {
  return 5.0 * tau_of(at) * tau_of(at);
}
inline double base_y(std::int64_t at) {
  return tau_of(at);
}
inline double base_yaw(std::int64_t at) {
  return 0.3 + 2.0 * tau_of(at);
}

// scan m's rays: in each sector of 45 rays the values 3.0 + 0.001 m + 0.01 v, v a permutation
// of 0..44 (v = 0 at the sector's ray 2, v = 1 at its ray 10), then the REP 117 cases: -inf in
// sector 0, a ray below range_min in 1, the nearest ray NaN in 2, a ray above range_max and a
// +inf ray in 3 and 4, sector 5 NaN but one +inf, sector 6 +inf only, every even ray NaN in 7;
// scan 13 has sector 3 NaN only.
inline constexpr int kNanSectorScan = 13;

// Scan `m` stamped `stamp` in frame laser: `rays` rays (360 cover the full circle), valued as
// above.
inline sensor_msgs::LaserScan scan(const ros::Time& stamp, int m, int rays) {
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
inline std::vector<double> scan_sectors(int m) {
  return {f32(0.1),
          f32(0.1),
          f32(3.0 + 0.01 * 1 + 0.001 * m),
          f32(3.0 + 0.01 * 0 + 0.001 * m),
          f32(3.0 + 0.01 * 0 + 0.001 * m),
          10.0,
          10.0,
          f32(3.0 + 0.01 * 6 + 0.001 * m)};  // the nearest odd ray: v = 6 at ray 5
}

// Writes the mobile base's bag, as described above, to `path`.
inline void write_mobile_base(const std::string& path, const MobileBase& options = {}) {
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
inline ros::Time command_time(int k) {
  return ms(100000 + 50 * k + lag_ms(0, k));
}

// The data spec of the mobile base: odom, scan sectors, imu, and the laser in odom from tf;
// the Twist commands as the action.
inline const char* const kMobileBaseSpec = R"(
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
inline std::vector<double> expected_laser_in_odom(const ros::Time& t,
                                                  const MobileBase& options = {}) {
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
inline std::vector<double> expected_mobile_base(int k, const MobileBase& options = {}) {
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

// ---- a joint state source ----

// a JointState observation at 50 Hz from t0 (ms), stamped, received a few ms later
inline void add_joint_states(Recorder& recorder, std::int64_t t0, int count) {
  for (int k = 0; k < count; ++k) {
    sensor_msgs::JointState js;
    js.header.stamp = ms(t0 + 20 * k);
    js.name = {"shoulder", "elbow"};
    js.position = {0.01 * k, -0.02 * k};
    recorder.add("/joint_states", js.header.stamp + ros::Duration(0, lag_ms(5, k) * 1000000), js);
  }
}

// The data spec's observation for add_joint_states(): both joints' positions.
inline const char* const kJointStatesSource =
    "observation:\n  - {topic: /joint_states, type: sensor_msgs/JointState, joints: [shoulder, "
    "elbow], fields: [position]}\n";

}  // namespace adr_imitation::ingest::robot_bags
