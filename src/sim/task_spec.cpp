#include "adr_imitation/sim/task_spec.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

namespace adr_imitation::sim {

namespace {

// Internal: thrown while parsing, turned into TaskSpecResult::error at the boundary.
struct ParseError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

[[noreturn]] void fail(const std::string& where, const std::string& what) {
  throw ParseError(where + ": " + what);
}

std::string join(const std::set<std::string>& names) {
  std::string out;
  for (const auto& name : names) {
    out += (out.empty() ? "" : ", ") + name;
  }
  return out;
}

// every key of a map must be in `allowed`
void check_keys(const YAML::Node& node, const std::string& where,
                const std::set<std::string>& allowed) {
  if (!node.IsMap()) {
    fail(where, "expected a mapping");
  }
  for (const auto& item : node) {
    const std::string key = item.first.as<std::string>();
    if (!allowed.count(key)) {
      fail(where, "unknown key '" + key + "' (allowed: " + join(allowed) + ")");
    }
  }
}

template <typename T>
T read(const YAML::Node& node, const std::string& where, const char* what) {
  try {
    return node.as<T>();
  } catch (const YAML::Exception&) {
    fail(where, std::string("expected ") + what);
  }
}

double read_double(const YAML::Node& node, const std::string& where) {
  const double value = read<double>(node, where, "a number");
  if (!std::isfinite(value)) {
    fail(where, "expected a finite number");
  }
  return value;
}

std::string read_string(const YAML::Node& node, const std::string& where) {
  if (!node.IsScalar()) {
    fail(where, "expected a string");
  }
  return node.as<std::string>();
}

std::vector<std::string> read_names(const YAML::Node& node, const std::string& where) {
  if (node.IsScalar()) {
    return {node.as<std::string>()};
  }
  if (!node.IsSequence() || node.size() == 0) {
    fail(where, "expected a non-empty list of names");
  }
  std::vector<std::string> names;
  for (std::size_t i = 0; i < node.size(); ++i) {
    names.push_back(read_string(node[i], where + "[" + std::to_string(i) + "]"));
  }
  return names;
}

std::vector<double> read_doubles(const YAML::Node& node, const std::string& where) {
  if (!node.IsSequence() || node.size() == 0) {
    fail(where, "expected a non-empty list of numbers");
  }
  std::vector<double> values;
  for (std::size_t i = 0; i < node.size(); ++i) {
    values.push_back(read_double(node[i], where + "[" + std::to_string(i) + "]"));
  }
  return values;
}

std::pair<double, double> read_range(const YAML::Node& node, const std::string& where) {
  const auto values = read_doubles(node, where);
  if (values.size() != 2) {
    fail(where, "expected [low, high]");
  }
  if (values[0] > values[1]) {
    fail(where, "low > high");
  }
  return {values[0], values[1]};
}

int read_axis(const YAML::Node& node, const std::string& where) {
  const std::string axis = read_string(node, where);
  if (axis == "x")
    return 0;
  if (axis == "y")
    return 1;
  if (axis == "z")
    return 2;
  fail(where, "unknown axis '" + axis + "' (allowed: x, y, z)");
}

const YAML::Node require(const YAML::Node& map, const std::string& key, const std::string& where) {
  const YAML::Node node = map[key];
  if (!node) {
    fail(where, "missing key '" + key + "'");
  }
  return node;
}

PointRef read_point(const YAML::Node& node, const std::string& where) {
  check_keys(node, where, {"site", "body"});
  PointRef point;
  if (node["site"])
    point.site = read_string(node["site"], where + ".site");
  if (node["body"])
    point.body = read_string(node["body"], where + ".body");
  if (point.site.empty() == point.body.empty()) {
    fail(where, "give exactly one of 'site' or 'body'");
  }
  return point;
}

ObservationTermSpec read_observation(const YAML::Node& node, const std::string& where) {
  static const std::map<std::string, std::pair<ObservationType, std::string>> types = {
      {"joint_pos", {ObservationType::kJointPos, "joints"}},
      {"joint_vel", {ObservationType::kJointVel, "joints"}},
      {"actuator", {ObservationType::kActuator, "actuators"}},
      {"sensor", {ObservationType::kSensor, "sensors"}},
      {"body_pos", {ObservationType::kBodyPos, "bodies"}},
      {"body_quat", {ObservationType::kBodyQuat, "bodies"}},
      {"body_linvel", {ObservationType::kBodyLinVel, "bodies"}},
      {"body_angvel", {ObservationType::kBodyAngVel, "bodies"}},
      {"site_pos", {ObservationType::kSitePos, "sites"}},
      {"site_quat", {ObservationType::kSiteQuat, "sites"}},
      {"difference", {ObservationType::kDifference, ""}},
      {"local_position", {ObservationType::kLocalPosition, ""}},
      {"local_velocity", {ObservationType::kLocalVelocity, "bodies"}},
      {"rangefinders", {ObservationType::kRangefinders, "sensors"}},
  };
  if (!node.IsMap()) {
    fail(where, "expected a mapping with a 'type'");
  }
  const std::string type = read_string(require(node, "type", where), where + ".type");
  const auto it = types.find(type);
  if (it == types.end()) {
    std::set<std::string> names;
    for (const auto& entry : types)
      names.insert(entry.first);
    fail(where + ".type", "unknown observation type '" + type + "' (allowed: " + join(names) + ")");
  }
  ObservationTermSpec term;
  term.type = it->second.first;
  const std::string& list_key = it->second.second;
  std::set<std::string> allowed = {"type", "clip"};
  const bool two_points =
      term.type == ObservationType::kDifference || term.type == ObservationType::kLocalPosition;
  if (two_points) {
    allowed.insert({"a", "b"});
  } else {
    allowed.insert(list_key);
  }
  if (term.type == ObservationType::kJointPos)
    allowed.insert("cos_sin");
  if (term.type == ObservationType::kActuator)
    allowed.insert("field");
  if (term.type == ObservationType::kLocalPosition)
    allowed.insert("axes");
  if (term.type == ObservationType::kLocalVelocity)
    allowed.insert("components");
  if (term.type == ObservationType::kRangefinders)
    allowed.insert({"sectors", "range"});
  check_keys(node, where, allowed);

  if (two_points) {
    term.a = read_point(require(node, "a", where), where + ".a");
    term.b = read_point(require(node, "b", where), where + ".b");
  } else {
    term.names = read_names(require(node, list_key, where), where + "." + list_key);
  }
  if (term.type == ObservationType::kLocalPosition) {
    term.axes = {0, 1, 2};
    if (node["axes"]) {
      term.axes.clear();
      const std::vector<std::string> axes = read_names(node["axes"], where + ".axes");
      for (std::size_t i = 0; i < axes.size(); ++i)
        term.axes.push_back(
            read_axis(YAML::Node(axes[i]), where + ".axes[" + std::to_string(i) + "]"));
    }
  }
  if (term.type == ObservationType::kLocalVelocity) {
    static const std::vector<std::string> names = {"linear.x",  "linear.y",  "linear.z",
                                                   "angular.x", "angular.y", "angular.z"};
    term.components = {0, 1, 2, 3, 4, 5};
    if (node["components"]) {
      term.components.clear();
      const auto components = read_names(node["components"], where + ".components");
      for (std::size_t i = 0; i < components.size(); ++i) {
        const auto it = std::find(names.begin(), names.end(), components[i]);
        if (it == names.end())
          fail(where + ".components[" + std::to_string(i) + "]",
               "unknown component '" + components[i] +
                   "' (allowed: linear.x, linear.y, linear.z, angular.x, angular.y, angular.z)");
        term.components.push_back(static_cast<int>(it - names.begin()));
      }
    }
  }
  if (term.type == ObservationType::kRangefinders) {
    if (node["sectors"]) {
      term.sectors = read<int>(node["sectors"], where + ".sectors", "an integer");
      if (term.sectors < 0 || term.sectors > static_cast<int>(term.names.size()))
        fail(where + ".sectors", "must be in [0, the number of sensors]");
    }
    if (node["range"]) {
      const auto range = read_range(node["range"], where + ".range");
      term.range_min = range.first;
      term.range_max = range.second;
    }
  }
  if (node["cos_sin"])
    term.cos_sin = read<bool>(node["cos_sin"], where + ".cos_sin", "true/false");
  if (node["field"]) {
    term.field = read_string(node["field"], where + ".field");
    static const std::set<std::string> fields = {"ctrl", "force", "length", "velocity"};
    if (!fields.count(term.field)) {
      fail(where + ".field",
           "unknown actuator field '" + term.field + "' (allowed: " + join(fields) + ")");
    }
  }
  if (node["clip"])
    term.clip = read_range(node["clip"], where + ".clip");
  return term;
}

RewardTermSpec read_reward(const YAML::Node& node, const std::string& where) {
  static const std::map<std::string, RewardType> types = {
      {"forward_velocity", RewardType::kForwardVelocity},
      {"alive", RewardType::kAlive},
      {"control_cost", RewardType::kControlCost},
      {"distance", RewardType::kDistance},
      {"upright", RewardType::kUpright},
      {"joint_angle_cost", RewardType::kJointAngleCost},
      {"joint_velocity_cost", RewardType::kJointVelocityCost},
  };
  if (!node.IsMap()) {
    fail(where, "expected a mapping with a 'type'");
  }
  const std::string type = read_string(require(node, "type", where), where + ".type");
  const auto it = types.find(type);
  if (it == types.end()) {
    std::set<std::string> names;
    for (const auto& entry : types)
      names.insert(entry.first);
    fail(where + ".type", "unknown reward type '" + type + "' (allowed: " + join(names) + ")");
  }
  RewardTermSpec term;
  term.type = it->second;
  std::set<std::string> allowed = {"type", "weight"};
  switch (term.type) {
    case RewardType::kForwardVelocity:
      allowed.insert({"body", "axis"});
      break;
    case RewardType::kUpright:
      allowed.insert({"body", "axis"});
      term.axis = 2;
      break;
    case RewardType::kDistance:
      allowed.insert({"a", "b"});
      break;
    case RewardType::kJointAngleCost:
      allowed.insert({"joint", "target"});
      break;
    case RewardType::kJointVelocityCost:
      allowed.insert("joint");
      break;
    default:
      break;
  }
  check_keys(node, where, allowed);
  if (node["weight"])
    term.weight = read_double(node["weight"], where + ".weight");
  if (allowed.count("body"))
    term.body = read_string(require(node, "body", where), where + ".body");
  if (node["axis"])
    term.axis = read_axis(node["axis"], where + ".axis");
  if (allowed.count("joint")) {
    term.joint = read_string(require(node, "joint", where), where + ".joint");
  }
  if (node["target"])
    term.target = read_double(node["target"], where + ".target");
  if (term.type == RewardType::kDistance) {
    term.a = read_point(require(node, "a", where), where + ".a");
    term.b = read_point(require(node, "b", where), where + ".b");
  }
  return term;
}

HealthySpec read_healthy(const YAML::Node& node, const std::string& where) {
  check_keys(node, where, {"joint", "range", "body", "height", "angle", "axis"});
  HealthySpec spec;
  if (node["joint"]) {
    if (node["body"] || node["height"] || node["angle"] || node["axis"]) {
      fail(where, "a joint condition takes only 'joint' and 'range'");
    }
    spec.kind = HealthySpec::Kind::kJointRange;
    spec.name = read_string(node["joint"], where + ".joint");
    std::tie(spec.low, spec.high) = read_range(require(node, "range", where), where + ".range");
  } else if (node["body"]) {
    spec.name = read_string(node["body"], where + ".body");
    if (node["range"] || (node["height"] && node["angle"]) || (!node["height"] && !node["angle"])) {
      fail(where, "a body condition takes exactly one of 'height' or 'angle'");
    }
    if (node["height"]) {
      spec.kind = HealthySpec::Kind::kBodyHeight;
      std::tie(spec.low, spec.high) = read_range(node["height"], where + ".height");
      if (node["axis"])
        fail(where, "'axis' applies to 'angle' only");
    } else {
      spec.kind = HealthySpec::Kind::kBodyAngle;
      std::tie(spec.low, spec.high) = read_range(node["angle"], where + ".angle");
      if (node["axis"])
        spec.axis = read_axis(node["axis"], where + ".axis");
    }
  } else {
    fail(where, "give 'joint' (with 'range') or 'body' (with 'height' or 'angle')");
  }
  return spec;
}

TargetSpec read_target(const YAML::Node& node, const std::string& where) {
  check_keys(node, where, {"joints", "mocap_body", "low", "high", "norm_range", "center"});
  TargetSpec spec;
  if (node["joints"].IsDefined() == node["mocap_body"].IsDefined()) {
    fail(where, "give exactly one of 'joints' or 'mocap_body'");
  }
  std::size_t dim = 3;
  if (node["joints"]) {
    spec.joints = read_names(node["joints"], where + ".joints");
    dim = spec.joints.size();
  } else {
    spec.mocap_body = read_string(node["mocap_body"], where + ".mocap_body");
  }
  spec.low = read_doubles(require(node, "low", where), where + ".low");
  spec.high = read_doubles(require(node, "high", where), where + ".high");
  if (spec.low.size() != dim || spec.high.size() != dim) {
    fail(where, "'low' and 'high' need " + std::to_string(dim) + " values");
  }
  for (std::size_t i = 0; i < dim; ++i) {
    if (spec.low[i] > spec.high[i])
      fail(where, "low > high at index " + std::to_string(i));
  }
  spec.center.assign(dim, 0.0);
  if (node["center"]) {
    spec.center = read_doubles(node["center"], where + ".center");
    if (spec.center.size() != dim) {
      fail(where + ".center", "needs " + std::to_string(dim) + " values");
    }
  }
  if (node["norm_range"])
    spec.norm_range = read_range(node["norm_range"], where + ".norm_range");
  return spec;
}

std::vector<std::pair<std::string, double>> read_joint_values(const YAML::Node& node,
                                                              const std::string& where) {
  if (!node.IsMap()) {
    fail(where, "expected a mapping joint_name: value");
  }
  std::vector<std::pair<std::string, double>> values;
  for (const auto& item : node) {
    const std::string name = item.first.as<std::string>();
    values.emplace_back(name, read_double(item.second, where + "." + name));
  }
  return values;
}

// A perturbed expert's parameters (degraded:, imperfect:, failing:); keys absent keep their
// values.
void read_perturbation(const YAML::Node& node, const std::string& key, DegradedSpec& spec) {
  check_keys(node, key, {"noise_std", "gain_scale", "delay_steps", "random_prob"});
  if (node["noise_std"])
    spec.noise_std = read_double(node["noise_std"], key + ".noise_std");
  if (node["gain_scale"])
    spec.gain_scale = read_double(node["gain_scale"], key + ".gain_scale");
  if (node["delay_steps"]) {
    spec.delay_steps = read<int>(node["delay_steps"], key + ".delay_steps", "an integer");
    if (spec.delay_steps < 0)
      fail(key + ".delay_steps", "must be >= 0");
  }
  if (node["random_prob"]) {
    spec.random_prob = read_double(node["random_prob"], key + ".random_prob");
    if (spec.random_prob < 0 || spec.random_prob > 1)
      fail(key + ".random_prob", "must be in [0, 1]");
  }
}

// The `robot:` block: the standard topics the simulator publishes for this task.
RobotInterfaceSpec read_robot(const YAML::Node& node, const std::string& base_dir) {
  const std::string where = "robot";
  check_keys(node, where, {"odometry", "imu", "laser_scan", "frames", "command", "data_spec"});
  RobotInterfaceSpec robot;
  const auto text = [](const YAML::Node& map, const char* key, const std::string& at,
                       std::string& out) {
    if (map[key])
      out = read_string(map[key], at + "." + key);
  };
  if (node["odometry"]) {
    const YAML::Node o = node["odometry"];
    const std::string at = where + ".odometry";
    check_keys(o, at, {"topic", "frame_id", "child_frame_id", "body", "publish_tf"});
    RobotInterfaceSpec::Odometry odometry;
    text(o, "topic", at, odometry.topic);
    text(o, "frame_id", at, odometry.frame_id);
    text(o, "child_frame_id", at, odometry.child_frame_id);
    odometry.body = read_string(require(o, "body", at), at + ".body");
    if (o["publish_tf"])
      odometry.publish_tf = read<bool>(o["publish_tf"], at + ".publish_tf", "true/false");
    robot.odometry = odometry;
  }
  if (node["imu"]) {
    const YAML::Node i = node["imu"];
    const std::string at = where + ".imu";
    check_keys(i, at, {"topic", "frame_id", "gyro", "accelerometer", "orientation"});
    RobotInterfaceSpec::Imu imu;
    text(i, "topic", at, imu.topic);
    text(i, "frame_id", at, imu.frame_id);
    text(i, "gyro", at, imu.gyro);
    text(i, "accelerometer", at, imu.accelerometer);
    text(i, "orientation", at, imu.orientation);
    robot.imu = imu;
  }
  if (node["laser_scan"]) {
    const YAML::Node l = node["laser_scan"];
    const std::string at = where + ".laser_scan";
    check_keys(l, at, {"topic", "frame_id", "sensors", "angle_min", "angle_increment", "range"});
    RobotInterfaceSpec::LaserScan scan;
    text(l, "topic", at, scan.topic);
    text(l, "frame_id", at, scan.frame_id);
    scan.sensors = read_names(require(l, "sensors", at), at + ".sensors");
    scan.angle_min = read_double(require(l, "angle_min", at), at + ".angle_min");
    scan.angle_increment = read_double(require(l, "angle_increment", at), at + ".angle_increment");
    const auto range = read_range(require(l, "range", at), at + ".range");
    scan.range_min = range.first;
    scan.range_max = range.second;
    robot.laser_scan = scan;
  }
  if (node["frames"]) {
    const YAML::Node frames = node["frames"];
    if (!frames.IsSequence())
      fail(where + ".frames", "expected a list of frames");
    for (std::size_t k = 0; k < frames.size(); ++k) {
      const std::string at = where + ".frames[" + std::to_string(k) + "]";
      check_keys(frames[k], at, {"frame_id", "child_frame_id", "body", "site", "static"});
      RobotInterfaceSpec::Frame frame;
      frame.frame_id = read_string(require(frames[k], "frame_id", at), at + ".frame_id");
      frame.child_frame_id =
          read_string(require(frames[k], "child_frame_id", at), at + ".child_frame_id");
      text(frames[k], "site", at, frame.point.site);
      text(frames[k], "body", at, frame.point.body);
      if (frame.point.site.empty() == frame.point.body.empty())
        fail(at, "give exactly one of 'site' or 'body'");
      if (frames[k]["static"])
        frame.is_static = read<bool>(frames[k]["static"], at + ".static", "true/false");
      robot.frames.push_back(frame);
    }
  }
  if (node["command"]) {
    const YAML::Node c = node["command"];
    const std::string at = where + ".command";
    check_keys(c, at, {"topic", "type", "fields"});
    RobotInterfaceSpec::Command command;
    text(c, "topic", at, command.topic);
    text(c, "type", at, command.type);
    if (command.type != "geometry_msgs/Twist" && command.type != "std_msgs/Float64MultiArray")
      fail(at + ".type",
           "must be geometry_msgs/Twist or std_msgs/Float64MultiArray, got '" + command.type + "'");
    if (c["fields"])
      command.fields = read_names(c["fields"], at + ".fields");
    if (command.type == "geometry_msgs/Twist" && command.fields.empty())
      fail(at + ".fields", "a geometry_msgs/Twist command needs one field per action entry");
    robot.command = command;
  }
  if (node["data_spec"]) {
    std::filesystem::path path = read_string(node["data_spec"], where + ".data_spec");
    if (path.is_relative() && !base_dir.empty())
      path = std::filesystem::path(base_dir) / path;
    robot.data_spec = path.lexically_normal().string();
  }
  return robot;
}

void parse_into(const YAML::Node& root, TaskSpec& spec, const std::string& base_dir) {
  const std::string top = "task";
  check_keys(root, top,
             {"name", "model", "frame_skip", "max_episode_steps", "observation", "action", "reward",
              "termination", "reset", "expert", "degraded", "imperfect", "failing",
              "reference_returns", "robot"});
  if (root["robot"])
    spec.robot = read_robot(root["robot"], base_dir);
  spec.name = read_string(require(root, "name", top), "name");
  std::filesystem::path model = read_string(require(root, "model", top), "model");
  if (model.is_relative() && !base_dir.empty()) {
    model = std::filesystem::path(base_dir) / model;
  }
  spec.model_path = model.lexically_normal().string();
  if (root["frame_skip"]) {
    spec.frame_skip = read<int>(root["frame_skip"], "frame_skip", "an integer");
    if (spec.frame_skip < 1)
      fail("frame_skip", "must be >= 1");
  }
  if (root["max_episode_steps"]) {
    spec.max_episode_steps =
        read<int>(root["max_episode_steps"], "max_episode_steps", "an integer");
    if (spec.max_episode_steps < 1)
      fail("max_episode_steps", "must be >= 1");
  }

  const YAML::Node observation = require(root, "observation", top);
  if (!observation.IsSequence() || observation.size() == 0) {
    fail("observation", "expected a non-empty list of terms");
  }
  for (std::size_t i = 0; i < observation.size(); ++i) {
    spec.observation.push_back(
        read_observation(observation[i], "observation[" + std::to_string(i) + "]"));
  }

  if (root["action"]) {
    const YAML::Node action = root["action"];
    check_keys(action, "action", {"actuators", "scaling"});
    if (action["actuators"])
      spec.actuators = read_names(action["actuators"], "action.actuators");
    if (action["scaling"]) {
      const std::string scaling = read_string(action["scaling"], "action.scaling");
      if (scaling == "normalized") {
        spec.normalized_actions = true;
      } else if (scaling == "raw") {
        spec.normalized_actions = false;
      } else {
        fail("action.scaling", "unknown scaling '" + scaling + "' (allowed: normalized, raw)");
      }
    }
  }

  const YAML::Node reward = require(root, "reward", top);
  if (!reward.IsSequence() || reward.size() == 0) {
    fail("reward", "expected a non-empty list of terms");
  }
  for (std::size_t i = 0; i < reward.size(); ++i) {
    spec.reward.push_back(read_reward(reward[i], "reward[" + std::to_string(i) + "]"));
  }

  if (root["termination"]) {
    const YAML::Node termination = root["termination"];
    check_keys(termination, "termination", {"healthy", "non_finite", "mujoco_warnings"});
    if (termination["healthy"]) {
      const YAML::Node healthy = termination["healthy"];
      if (!healthy.IsSequence())
        fail("termination.healthy", "expected a list of conditions");
      for (std::size_t i = 0; i < healthy.size(); ++i) {
        spec.healthy.push_back(
            read_healthy(healthy[i], "termination.healthy[" + std::to_string(i) + "]"));
      }
    }
    if (termination["non_finite"]) {
      spec.terminate_non_finite =
          read<bool>(termination["non_finite"], "termination.non_finite", "true/false");
    }
    if (termination["mujoco_warnings"]) {
      spec.terminate_mujoco_warnings =
          read<bool>(termination["mujoco_warnings"], "termination.mujoco_warnings", "true/false");
    }
  }

  if (root["reset"]) {
    const YAML::Node reset = root["reset"];
    check_keys(reset, "reset",
               {"initial_qpos", "initial_qvel", "qpos_noise", "qvel_noise", "targets"});
    if (reset["initial_qpos"]) {
      spec.initial_qpos = read_joint_values(reset["initial_qpos"], "reset.initial_qpos");
    }
    if (reset["initial_qvel"]) {
      spec.initial_qvel = read_joint_values(reset["initial_qvel"], "reset.initial_qvel");
    }
    if (reset["qpos_noise"])
      spec.qpos_noise = read_double(reset["qpos_noise"], "reset.qpos_noise");
    if (reset["qvel_noise"])
      spec.qvel_noise = read_double(reset["qvel_noise"], "reset.qvel_noise");
    if (spec.qpos_noise < 0)
      fail("reset.qpos_noise", "must be >= 0");
    if (spec.qvel_noise < 0)
      fail("reset.qvel_noise", "must be >= 0");
    if (reset["targets"]) {
      const YAML::Node targets = reset["targets"];
      if (!targets.IsSequence())
        fail("reset.targets", "expected a list of targets");
      for (std::size_t i = 0; i < targets.size(); ++i) {
        spec.targets.push_back(read_target(targets[i], "reset.targets[" + std::to_string(i) + "]"));
      }
    }
  }

  if (root["expert"])
    spec.expert = read_string(root["expert"], "expert");
  if (root["degraded"])
    read_perturbation(root["degraded"], "degraded", spec.degraded);
  if (root["imperfect"])
    read_perturbation(root["imperfect"], "imperfect", spec.imperfect);
  if (root["failing"])
    read_perturbation(root["failing"], "failing", spec.failing);
  if (root["reference_returns"]) {
    const YAML::Node refs = root["reference_returns"];
    check_keys(refs, "reference_returns", {"expert", "random"});
    if (refs["expert"]) {
      spec.reference_expert = read_double(refs["expert"], "reference_returns.expert");
    }
    if (refs["random"]) {
      spec.reference_random = read_double(refs["random"], "reference_returns.random");
    }
    if (spec.reference_expert && spec.reference_random &&
        *spec.reference_expert <= *spec.reference_random) {
      fail("reference_returns", "expert must be greater than random");
    }
  }
}

}  // namespace

TaskSpecResult parse_task_spec_string(const std::string& yaml_text, const std::string& origin,
                                      const std::string& base_dir) {
  TaskSpecResult result;
  try {
    const YAML::Node root = YAML::Load(yaml_text);
    if (!root.IsMap()) {
      result.error = origin + ": task: expected a mapping at the top level";
      return result;
    }
    TaskSpec spec;
    spec.yaml_path = origin;
    parse_into(root, spec, base_dir);
    result.spec = std::move(spec);
  } catch (const ParseError& error) {
    result.error = origin + ": " + error.what();
  } catch (const YAML::Exception& error) {
    result.error = origin + ": YAML syntax error: " + error.what();
  }
  return result;
}

TaskSpecResult parse_task_spec_file(const std::string& yaml_path) {
  std::ifstream file(yaml_path);
  if (!file) {
    TaskSpecResult result;
    result.error = yaml_path + ": cannot open task file";
    return result;
  }
  std::stringstream text;
  text << file.rdbuf();
  const std::string base_dir = std::filesystem::path(yaml_path).parent_path().string();
  auto result = parse_task_spec_string(text.str(), yaml_path, base_dir);
  return result;
}

}  // namespace adr_imitation::sim
