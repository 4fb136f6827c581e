// A task that publishes like a real robot (mobile_base): the standard messages the simulator
// builds (nav_msgs/Odometry, sensor_msgs/LaserScan, sensor_msgs/Imu, tf) composed by the task's
// shipped data spec, exactly as training and the policy server compose them, give the task's
// in-process observation, step after step; and the messages say what the model does.
#include <gtest/gtest.h>
#include <tf2/buffer_core.h>

#include <cmath>
#include <memory>

#include "adr_imitation/ingest/data_spec.h"
#include "adr_imitation/ingest/observation_composer.h"
#include "adr_imitation/ingest/transform_lookup.h"
#include "adr_imitation/ros/robot_topics.h"
#include "adr_imitation/ros/sim_ros.h"
#include "adr_imitation/sim/behaviour.h"
#include "adr_imitation/sim/builtin_tasks.h"

namespace adr_imitation {
namespace {

struct RobotTask {
  std::unique_ptr<sim::Environment> env;
  std::unique_ptr<ros_sim::RobotTopics> robot;
  ingest::DataSpec spec;
};

RobotTask load(const std::string& task) {
  RobotTask out;
  auto loaded = sim::Environment::load(sim::builtin_task_path(task));
  EXPECT_TRUE(loaded.ok()) << loaded.error;
  out.env = std::move(loaded.env);
  std::string error;
  out.robot = ros_sim::RobotTopics::create(*out.env, &error);
  EXPECT_TRUE(out.robot) << error;
  const ingest::DataSpecResult spec = ingest::load_data_spec(out.env->spec().robot->data_spec);
  EXPECT_TRUE(spec.ok) << spec.error;
  out.spec = spec.spec;
  return out;
}

class RobotTaskTest : public ::testing::TestWithParam<const char*> {};

// Step after step, every source of the shipped data spec fed with the message the simulator
// publishes (tf through a tf2 buffer, as ingestion and the server feed it) composes the task's
// in-process observation: the same numbers, except a tf lookup's, which composes two
// transforms where the simulator rotates one difference (rounding only).
TEST_P(RobotTaskTest, TheShippedDataSpecComposesTheInProcessObservation) {
  RobotTask task = load(GetParam());
  ASSERT_TRUE(task.robot);
  sim::Environment& env = *task.env;
  ingest::ObservationComposer composer(task.spec);
  std::string error;
  auto expert = sim::make_behaviour("noisy_expert", env, error);
  ASSERT_TRUE(expert) << error;
  sensor_msgs::JointState joints;
  ros_sim::init_joint_state(env, joints);
  tf2::BufferCore buffer(ros::Duration(1000));
  Eigen::VectorXd composed(env.observation_dim()), action(env.action_dim());
  double worst_tf = 0.0;
  int steps = 0, tf_values = 0;
  for (std::uint64_t episode = 0; episode < 3; ++episode) {
    env.reset(100 + episode);
    expert->reset(100 + episode);
    buffer.clear();
    composer.clear();
    const double start = 1.0 + 20.0 * static_cast<double>(episode);
    while (!env.done()) {
      const ros::Time stamp(start + env.episode_time());
      task.robot->update(env, stamp);
      ros_sim::update_joint_state(env, stamp, joints);
      for (const auto& transform : task.robot->static_transforms().transforms)
        ASSERT_TRUE(buffer.setTransform(transform, "test", true));
      for (const auto& transform : task.robot->dynamic_transforms().transforms)
        ASSERT_TRUE(buffer.setTransform(transform, "test", false));
      std::vector<bool> from_tf;
      for (int s = 0; s < composer.num_sources(); ++s) {
        const ingest::ObservationSource& source = composer.source(s);
        for (int k = 0; k < composer.source_dimension(s); ++k)
          from_tf.push_back(source.type == ingest::MessageType::kTfMessage);
        switch (source.type) {
          case ingest::MessageType::kOdometry:
            composer.update(s, task.robot->odometry(), stamp);
            break;
          case ingest::MessageType::kLaserScan:
            composer.update(s, task.robot->laser_scan(), stamp);
            break;
          case ingest::MessageType::kImu:
            composer.update(s, task.robot->imu(), stamp);
            break;
          case ingest::MessageType::kJointState:
            composer.update(s, joints, stamp);
            break;
          case ingest::MessageType::kTfMessage: {
            geometry_msgs::TransformStamped transform;
            ASSERT_TRUE(ingest::lookup_transform(buffer, source, stamp.toSec(), task.spec.max_slop,
                                                 &transform, &error))
                << error;
            composer.update_transform(s, transform, stamp.toSec(), true);
            break;
          }
          default:
            FAIL() << "a source type this test does not feed: "
                   << ingest::message_type_name(source.type);
        }
      }
      ASSERT_EQ(composer.dimension(), env.observation_dim());
      ASSERT_EQ(composer.compose(stamp.toSec(), composed.data()), ingest::PairStatus::kOk);
      for (int k = 0; k < env.observation_dim(); ++k) {
        if (from_tf[k]) {
          worst_tf = std::max(worst_tf, std::abs(composed[k] - env.observation()[k]));
          ++tf_values;
        } else {
          ASSERT_EQ(composed[k], env.observation()[k]) << "value " << k << " at step " << steps;
        }
      }
      expert->act(env, env.observation(), action);
      env.step(action);
      ++steps;
    }
  }
  EXPECT_GT(steps, 300);
  EXPECT_GT(tf_values, 0);
  EXPECT_LT(worst_tf, 1e-12);
}

INSTANTIATE_TEST_SUITE_P(Tasks, RobotTaskTest, ::testing::Values("mobile_base", "arm"));

TEST(RobotTopics, TheMessagesDescribeTheBase) {
  RobotTask base = load("mobile_base");
  ASSERT_TRUE(base.robot);
  sim::Environment& env = *base.env;
  env.reset(7);
  // drive straight ahead at 0.4 m/s for 2 s
  Eigen::VectorXd action(2);
  action << 0.4, 0.0;
  for (int k = 0; k < 40; ++k)
    env.step(action);
  base.robot->update(env, ros::Time(5.0));
  const nav_msgs::Odometry& odometry = base.robot->odometry();
  EXPECT_EQ(odometry.header.frame_id, "odom");
  EXPECT_EQ(odometry.child_frame_id, "base_link");
  EXPECT_NEAR(odometry.twist.twist.linear.x, 0.4, 0.01);  // forward, in the base's own frame
  EXPECT_NEAR(odometry.twist.twist.linear.y, 0.0, 1e-3);  // a differential drive: no sideways
  const auto& q = odometry.pose.pose.orientation;
  EXPECT_NEAR(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w, 1.0, 1e-9);
  const sensor_msgs::LaserScan& scan = base.robot->laser_scan();
  EXPECT_EQ(scan.ranges.size(), 36u);
  EXPECT_FLOAT_EQ(scan.angle_min, static_cast<float>(-M_PI));
  EXPECT_FLOAT_EQ(scan.range_max, 3.0F);
  for (const float range : scan.ranges)
    EXPECT_TRUE(range > 0.0F) << range;  // a wall or an obstacle, or +inf (none within reach)
  const sensor_msgs::Imu& imu = base.robot->imu();
  EXPECT_NEAR(imu.linear_acceleration.z, 9.81, 0.1);  // an accelerometer at rest in z feels g
  // tf: odom -> base_link (from the odometry) and odom -> goal; base_link -> laser static
  ASSERT_EQ(base.robot->dynamic_transforms().transforms.size(), 2u);
  EXPECT_EQ(base.robot->dynamic_transforms().transforms[1].child_frame_id, "goal");
  ASSERT_EQ(base.robot->static_transforms().transforms.size(), 1u);
  const auto& laser = base.robot->static_transforms().transforms[0];
  EXPECT_EQ(laser.header.frame_id, "base_link");
  EXPECT_NEAR(laser.transform.translation.x, 0.05, 1e-9);
  EXPECT_NEAR(laser.transform.translation.z, 0.12, 1e-9);
  // the command: a Twist's linear.x and angular.z are the action
  geometry_msgs::Twist twist;
  twist.linear.x = 0.3;
  twist.angular.z = -1.0;
  twist.linear.y = 5.0;  // not a field of the command: ignored
  Eigen::VectorXd commanded;
  ASSERT_TRUE(base.robot->action_of(twist, &commanded));
  ASSERT_EQ(commanded.size(), 2);
  EXPECT_EQ(commanded[0], 0.3);
  EXPECT_EQ(commanded[1], -1.0);
  twist.angular.z = std::nan("");
  EXPECT_FALSE(base.robot->action_of(twist, &commanded));
}

TEST(RobotTopics, ANameTheModelLacksIsNamed) {
  const std::string dir = sim::builtin_tasks_dir() + "/mobile_base/";
  auto parsed = sim::parse_task_spec_string(
      "name: t\nmodel: model.xml\nobservation: [{type: joint_vel, joints: [base_x]}]\n"
      "action: {actuators: [forward, turn], scaling: raw}\nreward: [{type: alive}]\n"
      "robot:\n  odometry: {body: chassis_link}\n",
      "t.yaml", dir);
  ASSERT_TRUE(parsed.ok()) << parsed.error;
  auto env = sim::Environment::create(*parsed.spec);
  ASSERT_TRUE(env.ok()) << "error: " << env.error;
  std::string error;
  EXPECT_EQ(ros_sim::RobotTopics::create(*env.env, &error), nullptr);
  EXPECT_EQ(error, "robot.odometry.body: 'chassis_link' is not in the model");
}

}  // namespace
}  // namespace adr_imitation
