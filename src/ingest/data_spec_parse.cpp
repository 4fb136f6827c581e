// Parsing a data spec from YAML: every key checked, every error naming its key.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>

#include "adr_imitation/core/dataset.h"
#include "adr_imitation/ingest/data_spec.h"
#include "adr_imitation/ingest/message_fields.h"
#include "data_spec_detail.h"

namespace adr_imitation::ingest {

namespace {

// a parse error that names the key
struct SpecError {
  std::string text;
};

[[noreturn]] void fail(const std::string& key, const std::string& what) {
  throw SpecError{key + ": " + what};
}

void check_keys(const YAML::Node& node, const std::string& where,
                const std::set<std::string>& allowed) {
  if (!node.IsMap())
    fail(where.empty() ? "(top level)" : where, "must be a mapping");
  for (const auto& item : node) {
    const std::string key = item.first.as<std::string>();
    if (!allowed.count(key)) {
      std::string list;
      for (const std::string& name : allowed)
        list += (list.empty() ? "" : ", ") + name;
      fail(where.empty() ? key : where + "." + key, "unknown key (allowed: " + list + ")");
    }
  }
}

std::string get_string(const YAML::Node& node, const std::string& key) {
  if (!node.IsScalar())
    fail(key, "must be a string");
  return node.as<std::string>();
}

double get_double(const YAML::Node& node, const std::string& key) {
  double value = 0.0;
  try {
    if (!node.IsScalar())
      fail(key, "must be a number");
    value = node.as<double>();
  } catch (const YAML::Exception&) {
    fail(key, "must be a number, got '" + node.Scalar() + "'");
  }
  if (!std::isfinite(value))
    fail(key, "must be finite");
  return value;
}

bool get_bool(const YAML::Node& node, const std::string& key) {
  try {
    if (!node.IsScalar())
      fail(key, "must be true or false");
    return node.as<bool>();
  } catch (const YAML::Exception&) {
    fail(key, "must be true or false, got '" + node.Scalar() + "'");
  }
}

int get_int(const YAML::Node& node, const std::string& key) {
  try {
    if (!node.IsScalar())
      fail(key, "must be an integer");
    return node.as<int>();
  } catch (const YAML::Exception&) {
    fail(key, "must be an integer, got '" + node.Scalar() + "'");
  }
}

std::vector<std::string> get_strings(const YAML::Node& node, const std::string& key) {
  if (!node.IsSequence())
    fail(key, "must be a list of strings");
  std::vector<std::string> out;
  for (std::size_t i = 0; i < node.size(); ++i)
    out.push_back(get_string(node[i], key + "[" + std::to_string(i) + "]"));
  return out;
}

std::vector<int> get_indices(const YAML::Node& node, const std::string& key) {
  if (!node.IsSequence())
    fail(key, "must be a list of non-negative integers");
  std::vector<int> out;
  for (std::size_t i = 0; i < node.size(); ++i) {
    const int value = get_int(node[i], key + "[" + std::to_string(i) + "]");
    if (value < 0)
      fail(key + "[" + std::to_string(i) + "]", "must be >= 0");
    out.push_back(value);
  }
  return out;
}

StampSource get_stamp(const YAML::Node& node, const std::string& key, MessageType type) {
  const std::string text = get_string(node, key);
  if (text == "header") {
    if (!has_header(type)) {
      fail(key, std::string(message_type_name(type)) +
                    " has no header; use 'receive' (the bag's receive time)");
    }
    return StampSource::kHeader;
  }
  if (text == "receive")
    return StampSource::kReceive;
  if (text == "observation_stamp") {
    if (type != MessageType::kAction)
      fail(key, "'observation_stamp' exists only for adr_imitation/Action");
    return StampSource::kObservationStamp;
  }
  fail(key, "must be 'header', 'receive' or 'observation_stamp', got '" + text + "'");
}

MessageType get_type(const YAML::Node& node, const std::string& key,
                     const std::vector<MessageType>& allowed) {
  const std::string text = get_string(node, key);
  MessageType type;
  const bool known = parse_message_type(text, &type);
  if (!known || std::find(allowed.begin(), allowed.end(), type) == allowed.end()) {
    std::string list;
    for (MessageType t : allowed)
      list += (list.empty() ? "" : ", ") + std::string(message_type_name(t));
    fail(key, "unsupported type '" + text + "' (supported: " + list + ")");
  }
  return type;
}

std::vector<double> get_doubles(const YAML::Node& node, const std::string& key) {
  if (!node.IsSequence())
    fail(key, "must be a list of numbers");
  std::vector<double> out;
  for (std::size_t i = 0; i < node.size(); ++i)
    out.push_back(get_double(node[i], key + "[" + std::to_string(i) + "]"));
  return out;
}

bool has_orientation(MessageType type) {
  for (const GeometryFieldName& component : geometry_fields(type)) {
    if (component.form != ComponentForm::kAlways)
      return true;
  }
  return false;
}

// the names a component group list may hold, for an error message
std::string group_list(MessageType type) {
  std::string list;
  for (const std::string& group : geometry_groups(type))
    list += (list.empty() ? "" : ", ") + group + "[.x|.y|...]";
  return list;
}

// a list of joint names: non-empty, each once
std::vector<std::string> get_joints(const YAML::Node& node, const std::string& key,
                                    MessageType type) {
  if (!node)
    fail(key, std::string(message_type_name(type)) + " needs a non-empty list of joint names");
  std::vector<std::string> joints = get_strings(node, key);
  if (joints.empty())
    fail(key, std::string(message_type_name(type)) + " needs a non-empty list of joint names");
  if (std::set<std::string>(joints.begin(), joints.end()).size() != joints.size())
    fail(key, "lists a joint twice");
  return joints;
}

// `fields` of a joint type: each one of `allowed`, each once
std::vector<std::string> get_joint_fields(const YAML::Node& node, const std::string& key,
                                          const std::vector<std::string>& allowed) {
  std::vector<std::string> fields = get_strings(node, key);
  if (fields.empty())
    fail(key, "must not be empty");
  std::string list;
  for (const std::string& name : allowed)
    list += (list.empty() ? "" : (&name == &allowed.back() ? " or " : ", ")) + name;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    if (std::find(allowed.begin(), allowed.end(), fields[i]) == allowed.end())
      fail(key + "[" + std::to_string(i) + "]", "must be " + list + ", got '" + fields[i] + "'");
  }
  if (std::set<std::string>(fields.begin(), fields.end()).size() != fields.size())
    fail(key, "lists a field twice");
  return fields;
}

// `fields` of a component type: groups or components of the table (a command: writable ones)
std::vector<std::string> get_component_fields(const YAML::Node& node, const std::string& key,
                                              MessageType type, OrientationForm orientation,
                                              bool command) {
  if (!node)
    return geometry_groups(type);
  std::vector<std::string> fields = get_strings(node, key);
  if (fields.empty())
    fail(key, "must not be empty");
  for (std::size_t i = 0; i < fields.size(); ++i) {
    std::vector<std::string> expanded;
    if (!detail::expand_geometry_field(type, orientation, fields[i], command, &expanded))
      fail(key + "[" + std::to_string(i) + "]", "unknown field '" + fields[i] + "' of " +
                                                    message_type_name(type) + " (" +
                                                    group_list(type) + ")");
  }
  return fields;
}

const std::vector<std::string> kJointStateFields = {"position", "velocity", "effort"};
const std::vector<std::string> kTrajectoryFields = {"positions", "velocities", "accelerations",
                                                    "effort"};

ObservationSource parse_source(const YAML::Node& node, const std::string& where) {
  check_keys(node, where,
             {"topic", "type", "joints", "fields", "indices", "dim", "stamp", "time_offset",
              "orientation", "sectors", "axes", "buttons", "target_frame", "source_frame"});
  ObservationSource source;
  if (!node["type"])
    fail(where + ".type", "missing");
  source.type = get_type(node["type"], where + ".type", observation_types());
  const MessageType type = source.type;
  const bool tf = type == MessageType::kTfMessage;
  if (node["topic"])
    source.topic = get_string(node["topic"], where + ".topic");
  else if (tf)
    source.topic = "/tf";
  else
    fail(where + ".topic", "missing");
  if (source.topic.empty())
    fail(where + ".topic", "must not be empty");
  source.stamp = has_header(type) ? StampSource::kHeader : StampSource::kReceive;
  if (node["stamp"]) {
    if (tf)
      fail(where + ".stamp", "a tf source is looked up at the action's time, not stamped");
    source.stamp = get_stamp(node["stamp"], where + ".stamp", type);
  }
  if (node["time_offset"]) {
    if (tf)
      fail(where + ".time_offset", "not for a tf source (its transforms carry their own stamps)");
    source.time_offset = get_double(node["time_offset"], where + ".time_offset");
  }

  // which keys go with which types
  const bool array = detail::is_array_type(type);
  const auto only_for = [&](const char* key, bool applies, const char* types) {
    if (node[key] && !applies)
      fail(where + "." + key, std::string("only for ") + types);
  };
  only_for("joints", type == MessageType::kJointState, "sensor_msgs/JointState");
  only_for("fields", !array && type != MessageType::kLaserScan && type != MessageType::kJoy,
           "sensor_msgs/JointState and the component types (arrays use indices)");
  only_for("indices", array, "array types");
  only_for("dim", array || type == MessageType::kLaserScan,
           "array types and sensor_msgs/LaserScan");
  only_for("sectors", type == MessageType::kLaserScan, "sensor_msgs/LaserScan");
  only_for("axes", type == MessageType::kJoy, "sensor_msgs/Joy");
  only_for("buttons", type == MessageType::kJoy, "sensor_msgs/Joy");
  only_for("target_frame", tf, "tf2_msgs/TFMessage");
  only_for("source_frame", tf, "tf2_msgs/TFMessage");
  only_for("orientation", has_orientation(type),
           "types with an orientation (PoseStamped, Odometry, Imu, TFMessage)");

  if (node["orientation"]) {
    const std::string form = get_string(node["orientation"], where + ".orientation");
    if (form == "yaw")
      source.orientation = OrientationForm::kYaw;
    else if (form != "quaternion")
      fail(where + ".orientation", "must be quaternion or yaw, got '" + form + "'");
  }
  if (type == MessageType::kJointState) {
    source.joints = get_joints(node["joints"], where + ".joints", type);
    source.fields = node["fields"]
                        ? get_joint_fields(node["fields"], where + ".fields", kJointStateFields)
                        : std::vector<std::string>{"position", "velocity"};
  } else if (is_geometry_type(type)) {
    source.fields =
        get_component_fields(node["fields"], where + ".fields", type, source.orientation, false);
  }
  if (tf) {
    for (const char* key : {"target_frame", "source_frame"}) {
      if (!node[key])
        fail(where + "." + key, "missing (a tf source names the transform's two frames)");
      std::string frame = get_string(node[key], where + "." + key);
      if (!frame.empty() && frame.front() == '/')
        frame.erase(0, 1);  // tf2 frames have no leading slash
      if (frame.empty())
        fail(where + "." + key, "must not be empty");
      (key == std::string("target_frame") ? source.target_frame : source.source_frame) = frame;
    }
    if (source.target_frame == source.source_frame)
      fail(where + ".source_frame", "is the target frame");
  }
  if (node["indices"])
    source.indices = get_indices(node["indices"], where + ".indices");
  if (node["axes"])
    source.axes = get_indices(node["axes"], where + ".axes");
  if (node["buttons"])
    source.buttons = get_indices(node["buttons"], where + ".buttons");
  if (node["sectors"]) {
    source.sectors = get_int(node["sectors"], where + ".sectors");
    if (source.sectors < 0)
      fail(where + ".sectors", "must be >= 0 (0 = every ray)");
  }
  if (node["dim"]) {
    source.dim = get_int(node["dim"], where + ".dim");
    if (source.dim < 0)
      fail(where + ".dim", "must be >= 0");
    for (int index : source.indices) {
      if (source.dim > 0 && index >= source.dim)
        fail(where + ".indices", "index " + std::to_string(index) + " >= dim");
    }
    if (source.sectors > 0 && source.dim > 0 && source.sectors > source.dim)
      fail(where + ".sectors", "more sectors than rays (dim " + std::to_string(source.dim) + ")");
  }
  const std::vector<std::string> names = value_names(source);
  if (std::set<std::string>(names.begin(), names.end()).size() != names.size())
    fail(where, "selects a value twice");
  return source;
}

ActionSource parse_action(const YAML::Node& node) {
  check_keys(node, "action",
             {"topic", "type", "indices", "dim", "stamp", "time_offset", "fields", "joints",
              "time_from_start", "axes", "scale", "output"});
  ActionSource action;
  if (!node["topic"])
    fail("action.topic", "missing");
  action.topic = get_string(node["topic"], "action.topic");
  if (action.topic.empty())
    fail("action.topic", "must not be empty");
  if (!node["type"])
    fail("action.type", "missing");
  action.type = get_type(node["type"], "action.type", action_types());
  const MessageType type = action.type;
  // an adr_imitation/Action is placed at the observation it answers: exact in every mode, and
  // immune to a policy node that stamps its first answers before it has received /clock
  action.stamp = type == MessageType::kAction ? StampSource::kObservationStamp
                 : has_header(type)           ? StampSource::kHeader
                                              : StampSource::kReceive;
  if (node["stamp"])
    action.stamp = get_stamp(node["stamp"], "action.stamp", type);
  if (node["time_offset"])
    action.time_offset = get_double(node["time_offset"], "action.time_offset");

  const bool array = detail::is_array_type(type);
  const bool joint_type = type == MessageType::kJointState || type == MessageType::kJointTrajectory;
  const auto only_for = [&](const char* key, bool applies, const char* types) {
    if (node[key] && !applies)
      fail(std::string("action.") + key, std::string("only for ") + types);
  };
  only_for("indices", array, "array types");
  only_for("dim", array, "array types");
  only_for("joints", joint_type, "sensor_msgs/JointState and trajectory_msgs/JointTrajectory");
  only_for("fields", !array && type != MessageType::kJoy,
           "Twist, TwistStamped, WrenchStamped, JointState and JointTrajectory");
  only_for("time_from_start", type == MessageType::kJointTrajectory,
           "trajectory_msgs/JointTrajectory");
  only_for("axes", type == MessageType::kJoy, "sensor_msgs/Joy");
  only_for("scale", type == MessageType::kJoy, "sensor_msgs/Joy");
  only_for("output", type == MessageType::kJoy, "sensor_msgs/Joy");

  if (node["indices"])
    action.indices = get_indices(node["indices"], "action.indices");
  if (node["dim"]) {
    action.dim = get_int(node["dim"], "action.dim");
    if (action.dim < 0)
      fail("action.dim", "must be >= 0");
  }
  const auto joint_fields = [](MessageType joints_type, const YAML::Node& fields,
                               const std::string& key) {
    const bool state = joints_type == MessageType::kJointState;
    if (!fields)
      return std::vector<std::string>{state ? "position" : "positions"};
    return get_joint_fields(fields, key, state ? kJointStateFields : kTrajectoryFields);
  };
  const auto read_time_from_start = [&action](const YAML::Node& value, const std::string& key) {
    if (!value)
      return;
    action.time_from_start = get_double(value, key);
    if (!(action.time_from_start > 0))
      fail(key, "must be > 0 seconds");
  };
  if (joint_type) {
    action.joints = get_joints(node["joints"], "action.joints", type);
    action.fields = joint_fields(type, node["fields"], "action.fields");
    read_time_from_start(node["time_from_start"], "action.time_from_start");
  } else if (is_geometry_type(type)) {
    action.fields = get_component_fields(node["fields"], "action.fields", type,
                                         OrientationForm::kQuaternion, true);
  }
  if (type == MessageType::kJoy) {
    if (!node["axes"])
      fail("action.axes", "missing (the axes of the sensor_msgs/Joy that make the action)");
    action.axes = get_indices(node["axes"], "action.axes");
    if (action.axes.empty())
      fail("action.axes", "must not be empty");
    action.scale.assign(action.axes.size(), 1.0);
    if (node["scale"]) {
      action.scale = get_doubles(node["scale"], "action.scale");
      if (action.scale.size() != action.axes.size())
        fail("action.scale", "has " + std::to_string(action.scale.size()) + " factors for " +
                                 std::to_string(action.axes.size()) + " axes");
    }
    if (node["output"]) {
      const YAML::Node output = node["output"];
      check_keys(output, "action.output", {"type", "fields", "joints", "time_from_start"});
      if (!output["type"])
        fail("action.output.type", "missing");
      action.output = get_type(output["type"], "action.output.type", command_types());
      const MessageType out = action.output;
      const bool out_joints =
          out == MessageType::kJointState || out == MessageType::kJointTrajectory;
      if (out_joints) {
        action.output_joints = get_joints(output["joints"], "action.output.joints", out);
        action.output_fields = joint_fields(out, output["fields"], "action.output.fields");
      } else if (is_geometry_type(out)) {
        action.output_fields = get_component_fields(output["fields"], "action.output.fields", out,
                                                    OrientationForm::kQuaternion, true);
      } else if (output["fields"] || output["joints"]) {
        fail("action.output", std::string(message_type_name(out)) + " takes no fields or joints");
      }
      if (output["time_from_start"] && out != MessageType::kJointTrajectory)
        fail("action.output.time_from_start", "only for trajectory_msgs/JointTrajectory");
      read_time_from_start(output["time_from_start"], "action.output.time_from_start");
      const int count = action.published().declared_dimension();
      if (count > 0 && count != static_cast<int>(action.axes.size()))
        fail("action.output", std::string(message_type_name(out)) + " carries " +
                                  std::to_string(count) + " values, the action has " +
                                  std::to_string(action.axes.size()) + " axes");
    }
  }
  const std::vector<std::string> names = action_value_names(action);
  if (std::set<std::string>(names.begin(), names.end()).size() != names.size())
    fail("action", "selects a value twice");
  return action;
}

// the keys of an episodes block, and the roles that may have a block of their own
const std::set<std::string> kEpisodeKeys = {"split",      "topic",      "stamp",         "gap",
                                            "min_length", "action_gap", "drop_with_gaps"};
constexpr const char* kRoleKeys[] = {"demonstrations", "suboptimal"};

// the keys of one episodes block (`where`: "episodes" or "episodes.<role>") into `episodes`,
// which holds the values of the keys not given
void parse_episodes(const YAML::Node& node, const std::string& where, EpisodeSpec* episodes) {
  if (node["split"]) {
    const std::string split = get_string(node["split"], where + ".split");
    if (split == "per_bag")
      episodes->split = EpisodeSplit::kPerBag;
    else if (split == "topic")
      episodes->split = EpisodeSplit::kTopic;
    else if (split == "time_gap")
      episodes->split = EpisodeSplit::kTimeGap;
    else
      fail(where + ".split", "must be per_bag, topic or time_gap, got '" + split + "'");
  }
  if (node["topic"])
    episodes->topic = get_string(node["topic"], where + ".topic");
  if (node["gap"])
    episodes->gap = get_double(node["gap"], where + ".gap");
  if (node["min_length"])
    episodes->min_length = get_int(node["min_length"], where + ".min_length");
  if (node["stamp"]) {
    const std::string stamp = get_string(node["stamp"], where + ".stamp");
    if (stamp == "header")
      episodes->stamp = StampSource::kHeader;
    else if (stamp == "receive")
      episodes->stamp = StampSource::kReceive;
    else
      fail(where + ".stamp", "must be 'header' or 'receive', got '" + stamp + "'");
  }
  if (episodes->split == EpisodeSplit::kTopic && episodes->topic.empty())
    fail(where + ".topic", "split 'topic' needs the marker topic");
  if (episodes->split == EpisodeSplit::kTimeGap && !(episodes->gap > 0))
    fail(where + ".gap", "must be > 0 seconds");
  if (episodes->min_length < 1)
    fail(where + ".min_length", "must be >= 1");
  if (node["action_gap"]) {
    episodes->action_gap = get_double(node["action_gap"], where + ".action_gap");
    if (!(episodes->action_gap > 1))
      fail(where + ".action_gap", "must be > 1 (a multiple of the median action interval)");
  }
  if (node["drop_with_gaps"])
    episodes->drop_with_gaps = get_bool(node["drop_with_gaps"], where + ".drop_with_gaps");
}

DataSpec parse(const YAML::Node& root) {
  DataSpec spec;
  if (!root || root.IsNull())
    fail("(top level)", "the data spec is empty");
  check_keys(root, "",
             {"observation", "action", "max_slop", "max_dropped_fraction", "repeated_observation",
              "episodes", "reward", "bags"});
  if (!root["observation"])
    fail("observation", "missing (a list of observation sources)");
  const YAML::Node sources = root["observation"];
  if (!sources.IsSequence() || sources.size() == 0)
    fail("observation", "must be a non-empty list of sources");
  for (std::size_t i = 0; i < sources.size(); ++i)
    spec.observation.push_back(parse_source(sources[i], "observation[" + std::to_string(i) + "]"));
  if (!root["action"])
    fail("action", "missing");
  spec.action = parse_action(root["action"]);
  for (std::size_t i = 0; i < spec.observation.size(); ++i) {
    if (spec.observation[i].topic == spec.action.topic)
      fail("observation[" + std::to_string(i) + "].topic", "is the action topic");
    for (std::size_t j = 0; j < i; ++j) {
      if (spec.observation[j].topic == spec.observation[i].topic &&
          spec.observation[j].type != spec.observation[i].type)
        fail("observation[" + std::to_string(i) + "].type",
             "topic " + spec.observation[i].topic + " is listed with two types");
    }
  }
  if (root["max_slop"]) {
    spec.max_slop = get_double(root["max_slop"], "max_slop");
    if (spec.max_slop < 0)
      fail("max_slop", "must be >= 0 seconds");
  }
  if (root["max_dropped_fraction"]) {
    spec.max_dropped_fraction = get_double(root["max_dropped_fraction"], "max_dropped_fraction");
    if (spec.max_dropped_fraction < 0 || spec.max_dropped_fraction > 1)
      fail("max_dropped_fraction", "must be in [0, 1]");
  }
  if (root["repeated_observation"]) {
    const std::string rule = get_string(root["repeated_observation"], "repeated_observation");
    if (rule == "first_answer")
      spec.repeated_observation = RepeatedObservation::kFirstAnswer;
    else if (rule == "every_answer")
      spec.repeated_observation = RepeatedObservation::kEveryAnswer;
    else
      fail("repeated_observation", "must be first_answer or every_answer, got '" + rule + "'");
  }
  if (root["episodes"]) {
    const YAML::Node node = root["episodes"];
    std::set<std::string> keys = kEpisodeKeys;
    keys.insert(std::begin(kRoleKeys), std::end(kRoleKeys));
    check_keys(node, "episodes", keys);
    parse_episodes(node, "episodes", &spec.episodes);
    // a role's own block: the keys of `episodes`, each key not given taken from there
    for (const char* role : kRoleKeys) {
      if (!node[role])
        continue;
      const std::string where = std::string("episodes.") + role;
      check_keys(node[role], where, kEpisodeKeys);
      EpisodeSpec own = spec.episodes;
      parse_episodes(node[role], where, &own);
      (role == std::string("demonstrations") ? spec.demonstration_episodes
                                             : spec.suboptimal_episodes) = own;
    }
  }
  if (root["reward"]) {
    const YAML::Node node = root["reward"];
    check_keys(node, "reward", {"source", "topic", "time_offset"});
    if (node["source"]) {
      const std::string source = get_string(node["source"], "reward.source");
      if (source == "none")
        spec.reward.source = RewardSource::kNone;
      else if (source == "topic")
        spec.reward.source = RewardSource::kTopic;
      else if (source == "episode_return")
        spec.reward.source = RewardSource::kEpisodeReturn;
      else
        fail("reward.source", "must be none, topic or episode_return, got '" + source + "'");
    }
    if (node["topic"])
      spec.reward.topic = get_string(node["topic"], "reward.topic");
    if (node["time_offset"])
      spec.reward.time_offset = get_double(node["time_offset"], "reward.time_offset");
    if (spec.reward.source == RewardSource::kTopic && spec.reward.topic.empty())
      fail("reward.topic", "source 'topic' needs a std_msgs/Float64 topic");
    if (spec.reward.source == RewardSource::kEpisodeReturn &&
        spec.episodes_of(core::Source::kDemonstration).split != EpisodeSplit::kTopic &&
        spec.episodes_of(core::Source::kSuboptimal).split != EpisodeSplit::kTopic)
      fail("reward.source",
           "'episode_return' needs episodes.split 'topic' with an adr_imitation/EpisodeResult "
           "topic");
  }
  if (root["bags"]) {
    const YAML::Node node = root["bags"];
    check_keys(node, "bags", {"demonstrations", "suboptimal"});
    if (node["demonstrations"])
      spec.demonstration_bags = get_strings(node["demonstrations"], "bags.demonstrations");
    if (node["suboptimal"])
      spec.suboptimal_bags = get_strings(node["suboptimal"], "bags.suboptimal");
  }
  return spec;
}

}  // namespace

DataSpecResult parse_data_spec(const std::string& yaml_text) {
  DataSpecResult result;
  try {
    result.spec = parse(YAML::Load(yaml_text));
    result.ok = true;
  } catch (const SpecError& e) {
    result.error = "data spec: " + e.text;
  } catch (const YAML::Exception& e) {
    result.error = std::string("data spec: invalid YAML: ") + e.what();
  }
  return result;
}

DataSpecResult load_data_spec(const std::string& path) {
  std::ifstream file(path);
  if (!file) {
    DataSpecResult result;
    result.error = "data spec '" + path + "': cannot read the file";
    return result;
  }
  std::stringstream text;
  text << file.rdbuf();
  DataSpecResult result = parse_data_spec(text.str());
  if (!result.ok)
    result.error = "'" + path + "': " + result.error;
  return result;
}

}  // namespace adr_imitation::ingest
