// Observation sources of the standard robot message types in bags written the way `rosbag record`
// writes them (robot_bags.h): a mobile base (Odometry, LaserScan, Imu, tf, Twist commands) checked
// against a hand computation, LaserScan ranges by REP 117, scans whose ray count changes, NaN in a
// Twist source, WrenchStamped and Joy sources and a Joy whose axes change.
#include <gtest/gtest.h>
#include <rosbag/bag.h>

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "adr_imitation/ingest/bag_ingest.h"
#include "adr_imitation/ingest/data_spec.h"
#include "adr_imitation/ingest/observation_composer.h"
#include "robot_bags.h"

namespace adr_imitation::ingest {
namespace {

using robot_bags::command_time;
using robot_bags::dropped;
using robot_bags::expected_mobile_base;
using robot_bags::f32;
using robot_bags::kCommands;
using robot_bags::kInf;
using robot_bags::kMobileBaseSpec;
using robot_bags::kNaN;
using robot_bags::kNanSectorScan;
using robot_bags::kStart;
using robot_bags::lag_ms;
using robot_bags::MobileBase;
using robot_bags::ms;
using robot_bags::parse_ok;
using robot_bags::Recorder;
using robot_bags::RobotTypes;
using robot_bags::scan;
using robot_bags::write_mobile_base;

const TopicReport* topic_report(const BagReport& bag, const std::string& topic) {
  for (const TopicReport& report : bag.topics) {
    if (report.topic == topic)
      return &report;
  }
  return nullptr;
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

}  // namespace
}  // namespace adr_imitation::ingest
