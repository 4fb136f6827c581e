// The standard topics of a task with a `robot:` block (sim::RobotInterfaceSpec), shared by the
// simulator node and the collect tool: nav_msgs/Odometry, sensor_msgs/Imu,
// sensor_msgs/LaserScan and tf frames built from the simulation, and the robot's command
// (geometry_msgs/Twist or std_msgs/Float64MultiArray) turned into the task's action.
//
//   std::string error;
//   auto robot = RobotTopics::create(env, &error);   // nullptr: no robot block, or error set
//   robot->update(env, stamp);                        // every control step, no allocation
//   publish(robot->odometry()); ... robot->dynamic_transforms(); robot->static_transforms();
#pragma once

#include <geometry_msgs/Twist.h>
#include <nav_msgs/Odometry.h>
#include <ros/time.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/LaserScan.h>
#include <std_msgs/Float64MultiArray.h>
#include <tf2_msgs/TFMessage.h>

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "adr_imitation/sim/environment.h"

namespace adr_imitation::ros_sim {

class RobotTopics {
 public:
  /// The topics of `env`'s robot block; nullptr when the task has none (`error` empty) or when
  /// a name in it is not in the model (`error` names the key and the name).
  static std::unique_ptr<RobotTopics> create(const sim::Environment& env, std::string* error);

  /// Fills every message from the current state, stamped `stamp` (no allocation).
  void update(const sim::Environment& env, const ros::Time& stamp);

  const sim::RobotInterfaceSpec& spec() const { return spec_; }
  bool has_odometry() const { return spec_.odometry.has_value(); }
  bool has_imu() const { return spec_.imu.has_value(); }
  bool has_laser_scan() const { return spec_.laser_scan.has_value(); }
  const nav_msgs::Odometry& odometry() const { return odometry_; }
  const sensor_msgs::Imu& imu() const { return imu_; }
  const sensor_msgs::LaserScan& laser_scan() const { return scan_; }
  /// The odometry frame -> base frame and every dynamic frame, for /tf.
  const tf2_msgs::TFMessage& dynamic_transforms() const { return dynamic_; }
  /// The static frames (poses relative to their parent body), for /tf_static; empty when none.
  const tf2_msgs::TFMessage& static_transforms() const { return static_; }

  /// The command's topic and type ("" when the block has no command).
  std::string command_topic() const;
  /// The action a Twist command asks for (one entry per command field, in order); false when
  /// the task's command is not a Twist or a value is not finite.
  bool action_of(const geometry_msgs::Twist& command, Eigen::VectorXd* action) const;
  /// The Twist command of an action (its entries into the command fields, the others zero), as
  /// the robot's driver receives it; the task's command must be a Twist.
  void twist_of(const Eigen::VectorXd& action, geometry_msgs::Twist* command) const;

 private:
  RobotTopics() = default;
  sim::RobotInterfaceSpec spec_;
  int odometry_body_ = -1, gyro_ = -1, accelerometer_ = -1, orientation_ = -1;
  std::vector<int> rays_;  // rangefinder sensor ids
  struct FrameSource {
    int kind = 0;  // 0 body, 1 site
    int id = -1;
    bool is_static = false;
  };
  std::vector<FrameSource> frames_;
  std::vector<int> twist_components_;  // per command field: its code in the Twist's table
  nav_msgs::Odometry odometry_;
  sensor_msgs::Imu imu_;
  sensor_msgs::LaserScan scan_;
  tf2_msgs::TFMessage dynamic_, static_;
};

}  // namespace adr_imitation::ros_sim
