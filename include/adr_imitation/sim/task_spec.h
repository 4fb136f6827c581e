// The YAML task specification: what a user writes to turn any MJCF model into an environment.
//
// A task file (see tasks/*/task.yaml and config/sim_task_template.yaml for a commented example):
//
//   name: pendulum
//   model: model.xml              # MJCF, relative to this YAML file
//   frame_skip: 5                 # physics steps per control step
//   max_episode_steps: 200        # truncation
//   observation:                  # terms, concatenated in order
//     - {type: joint_pos, joints: [hinge], cos_sin: true}
//     - {type: joint_vel, joints: [hinge], clip: [-10, 10]}
//   action: {actuators: [torque], scaling: normalized}      # or raw
//   reward:
//     - {type: upright, body: pole, axis: z, weight: 1.0}
//     - {type: control_cost, weight: -0.001}
//   termination:
//     healthy: [{joint: slider, range: [-2, 2]}, {body: torso, height: [0.8, 2]}]
//     non_finite: true
//     mujoco_warnings: true
//   reset:
//     initial_qpos: {hinge: 3.14159}
//     qpos_noise: 0.05
//     qvel_noise: 0.05
//     targets: [{mocap_body: target, low: [-.2, 0, .1], high: [.2, 0, .3]}]
//   expert: pendulum_swingup      # scripted expert for built-in tasks (optional)
//   degraded: {noise_std: 0.5, gain_scale: 1.0, delay_steps: 0, random_prob: 0.0}
//   imperfect: {noise_std: 0.2, random_prob: 0.05}   # the imperfect demonstrator (same keys)
//   failing: {noise_std: 0.6, random_prob: 0.6}      # the failing demonstrator (same keys)
//   reference_returns: {expert: 150.0, random: -180.0}
//
// parse_task_spec() checks the YAML's structure (types, required and unknown keys); names of
// joints, actuators, sensors, bodies and sites are checked against the model by Environment.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace adr_imitation::sim {

// A point in the model: a site or a body (exactly one name set).
struct PointRef {
  std::string site;
  std::string body;
};

enum class ObservationType {
  kJointPos,    // qpos of joints (cos/sin for hinges when cos_sin)
  kJointVel,    // qvel of joints
  kActuator,    // field of actuators: ctrl, force, length, velocity
  kSensor,      // sensordata of sensors
  kBodyPos,     // world position (3 per body)
  kBodyQuat,    // world orientation quaternion w,x,y,z (4 per body)
  kBodyLinVel,  // world-frame linear velocity (3 per body)
  kBodyAngVel,  // world-frame angular velocity (3 per body)
  kSitePos,     // world position (3 per site)
  kSiteQuat,    // world orientation quaternion w,x,y,z (4 per site)
  kDifference,  // position of `a` minus position of `b` (3)
  // position of `a` in the frame of `b` (a body or site), the selected `axes`: where a goal
  // is from the robot, as a tf lookup base_link <- goal gives it
  kLocalPosition,
  // a body's velocity in its own frame, the selected `components` (linear.x ... angular.z):
  // the twist of nav_msgs/Odometry
  kLocalVelocity,
  // rangefinder sensors read as a sensor_msgs/LaserScan carries them and reduced as a data
  // spec's `sectors` reduces them (float32 ranges, no hit = +inf, clamped to `range`, the
  // minimum of each sector): what the ROS data spec composes from /scan, exactly
  kRangefinders,
};

struct ObservationTermSpec {
  ObservationType type = ObservationType::kJointPos;
  std::vector<std::string> names;  // joints / actuators / sensors / bodies / sites
  bool cos_sin = false;            // joint_pos only
  std::string field = "force";     // actuator only
  std::optional<std::pair<double, double>> clip;
  PointRef a, b;                // difference, local_position
  std::vector<int> axes;        // local_position: 0, 1, 2 for x, y, z (default all three)
  std::vector<int> components;  // local_velocity: 0-2 linear x, y, z, 3-5 angular x, y, z
  int sectors = 0;              // rangefinders: 0 = one value per sensor
  double range_min = 0.0, range_max = 10.0;  // rangefinders
};

enum class RewardType {
  kForwardVelocity,    // finite-difference velocity of `body` along world `axis` over the step
  kAlive,              // 1 per step
  kControlCost,        // sum of squares of the applied action (in the task's action convention)
  kDistance,           // Euclidean distance between points a and b
  kUpright,            // dot(body's local `axis` in world, world z): 1 upright, -1 upside down
  kJointAngleCost,     // (q - target)^2, hinge angles wrapped to [-pi, pi]
  kJointVelocityCost,  // qvel^2
};

struct RewardTermSpec {
  RewardType type = RewardType::kAlive;
  double weight = 1.0;
  std::string body;   // forward_velocity, upright
  int axis = 0;       // 0,1,2 = x,y,z
  std::string joint;  // joint costs
  double target = 0.0;
  PointRef a, b;  // distance
};

// A "healthy" condition; the episode terminates ("unhealthy") when one is violated.
struct HealthySpec {
  enum class Kind { kJointRange, kBodyHeight, kBodyAngle } kind = Kind::kJointRange;
  std::string name;  // joint or body
  double low = 0.0, high = 0.0;
  int axis = 2;  // body_angle: the body's local axis whose tilt from world z is measured
};

// A per-episode randomised target: a uniform sample in [low, high] written into joints' qpos or
// a mocap body's position; with norm_range the sample (relative to `center`) is redrawn until
// its Euclidean norm lies in [norm_low, norm_high].
struct TargetSpec {
  std::vector<std::string> joints;  // either joints ...
  std::string mocap_body;           // ... or a mocap body (3 values)
  std::vector<double> low, high;
  std::optional<std::pair<double, double>> norm_range;
  std::vector<double> center;  // same size as low; zeros by default
};

// Parameters of a perturbed expert: the "degraded", "imperfect_expert" and "failing_expert"
// behaviours (see
// behaviour.h). The defaults are the degraded behaviour's.
struct DegradedSpec {
  double noise_std = 0.5;
  double gain_scale = 1.0;
  int delay_steps = 0;
  double random_prob = 0.0;
};

// The "imperfect_expert" behaviour's defaults: action noise and occasional random actions.
inline DegradedSpec default_imperfect_spec() {
  DegradedSpec spec;
  spec.noise_std = 0.2;
  spec.random_prob = 0.05;
  return spec;
}

// The "failing_expert" behaviour's defaults: a demonstrator whose mistakes are bad enough to
// fail the task (about 20-50 normalised): heavy action noise and frequent random actions.
inline DegradedSpec default_failing_spec() {
  DegradedSpec spec;
  spec.noise_std = 0.6;
  spec.random_prob = 0.6;
  return spec;
}

/// How the simulator speaks a real robot's topics for this task (the `robot:` block): which
/// standard messages it publishes from which parts of the model, and the command it takes.
/// ROS-free: names and numbers only; the ROS layer builds the messages.
struct RobotInterfaceSpec {
  struct Odometry {
    std::string topic = "/odom", frame_id = "odom", child_frame_id = "base_link", body;
    bool publish_tf = true;  ///< also frame_id -> child_frame_id on /tf
  };
  struct Imu {
    std::string topic = "/imu", frame_id = "base_link";
    std::string gyro, accelerometer, orientation;  ///< sensor names ("" = not published)
  };
  struct LaserScan {
    std::string topic = "/scan", frame_id = "laser";
    std::vector<std::string> sensors;  ///< rangefinders, in ray order
    double angle_min = 0.0, angle_increment = 0.0, range_min = 0.0, range_max = 10.0;
  };
  /// A tf frame published every step: `child_frame_id` at the pose of `point` (a body or a
  /// site) in `frame_id`, which is the odometry frame (the world) or the frame of `parent`
  /// (`static`: published once on /tf_static, from the pose in the parent body's frame).
  struct Frame {
    std::string frame_id, child_frame_id;
    PointRef point;
    bool is_static = false;
    std::string parent_body;  ///< static frames: the body frame_id names
  };
  struct Command {
    std::string topic = "/cmd_vel";
    std::string type = "geometry_msgs/Twist";  ///< or std_msgs/Float64MultiArray
    std::vector<std::string> fields;           ///< Twist: one component per action entry
  };
  std::optional<Odometry> odometry;
  std::optional<Imu> imu;
  std::optional<LaserScan> laser_scan;
  std::vector<Frame> frames;
  std::optional<Command> command;
  std::string data_spec;  ///< the shipped data spec for these topics (resolved path)
};

struct TaskSpec {
  std::string name;
  std::string yaml_path;   // the file this was read from ("" when parsed from a string)
  std::string model_path;  // absolute or relative to the working directory (already resolved)
  int frame_skip = 1;
  int max_episode_steps = 1000;

  std::vector<ObservationTermSpec> observation;

  std::vector<std::string> actuators;  // empty = all actuators in model order
  bool normalized_actions = true;

  std::vector<RewardTermSpec> reward;

  std::vector<HealthySpec> healthy;
  bool terminate_non_finite = true;
  bool terminate_mujoco_warnings = true;

  std::vector<std::pair<std::string, double>> initial_qpos, initial_qvel;  // by joint name
  double qpos_noise = 0.0, qvel_noise = 0.0;
  std::vector<TargetSpec> targets;

  std::string expert;  // name of a scripted expert, "" if none
  DegradedSpec degraded;
  DegradedSpec imperfect = default_imperfect_spec();
  DegradedSpec failing = default_failing_spec();
  std::optional<double> reference_expert, reference_random;
  std::optional<RobotInterfaceSpec> robot;  ///< the standard topics, when the task has them
};

struct TaskSpecResult {
  std::optional<TaskSpec> spec;
  std::string error;  // "<file>: <where>: <what>" when !spec
  bool ok() const { return spec.has_value(); }
};

// Reads a task YAML file. The model path inside it is resolved relative to the file.
TaskSpecResult parse_task_spec_file(const std::string& yaml_path);

// Parses YAML text; `origin` names it in error messages and relative model paths are resolved
// against `base_dir`.
TaskSpecResult parse_task_spec_string(const std::string& yaml_text, const std::string& origin,
                                      const std::string& base_dir);

}  // namespace adr_imitation::sim
