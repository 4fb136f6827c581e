#include "adr_imitation/ingest/data_spec.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>

#include "adr_imitation/core/dataset.h"
#include "adr_imitation/ingest/message_fields.h"

namespace adr_imitation::ingest {

namespace {

struct TypeName {
  MessageType type;
  const char* name;
  bool header;
};

constexpr TypeName kTypes[] = {
    {MessageType::kJointState, "sensor_msgs/JointState", true},
    {MessageType::kObservation, "adr_imitation/Observation", true},
    {MessageType::kFloat64MultiArray, "std_msgs/Float64MultiArray", false},
    {MessageType::kPoseStamped, "geometry_msgs/PoseStamped", true},
    {MessageType::kPointStamped, "geometry_msgs/PointStamped", true},
    {MessageType::kTwistStamped, "geometry_msgs/TwistStamped", true},
    {MessageType::kAction, "adr_imitation/Action", true},
    {MessageType::kOdometry, "nav_msgs/Odometry", true},
    {MessageType::kImu, "sensor_msgs/Imu", true},
    {MessageType::kLaserScan, "sensor_msgs/LaserScan", true},
    {MessageType::kWrenchStamped, "geometry_msgs/WrenchStamped", true},
    {MessageType::kTwist, "geometry_msgs/Twist", false},
    {MessageType::kJoy, "sensor_msgs/Joy", true},
    // a tf source is placed at the time it is looked up at, never at a message's header
    {MessageType::kTfMessage, "tf2_msgs/TFMessage", false},
    {MessageType::kJointTrajectory, "trajectory_msgs/JointTrajectory", true},
};

void emit_indices(std::ostringstream& out, const std::vector<int>& indices) {
  out << "[";
  for (std::size_t i = 0; i < indices.size(); ++i)
    out << (i ? ", " : "") << indices[i];
  out << "]";
}

// a YAML double-quoted scalar that reads back as `text`, whatever it holds (quotes, backslashes,
// control bytes; the fuzzer found topics with a quote breaking the normal form)
std::string quoted(const std::string& text) {
  std::string out = "\"";
  for (const unsigned char c : text) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += static_cast<char>(c);
    } else if (c < 0x20 || c == 0x7f) {
      char escape[8];
      std::snprintf(escape, sizeof(escape), "\\x%02x", c);
      out += escape;
    } else {
      out += static_cast<char>(c);
    }
  }
  return out + "\"";
}

void emit_strings(std::ostringstream& out, const std::vector<std::string>& values) {
  out << "[";
  for (std::size_t i = 0; i < values.size(); ++i)
    out << (i ? ", " : "") << quoted(values[i]);
  out << "]";
}

std::string number(double value) {
  std::ostringstream out;
  out.precision(17);
  out << value;
  return out.str();
}

// the keys of one episodes block, each line indented by `indent`
void emit_episodes(std::ostringstream& out, const EpisodeSpec& episodes, const char* indent) {
  out << indent << "split: " << episode_split_name(episodes.split) << "\n"
      << indent << "topic: " << quoted(episodes.topic) << "\n"
      << indent << "stamp: " << stamp_source_name(episodes.stamp) << "\n"
      << indent << "gap: " << number(episodes.gap) << "\n"
      << indent << "min_length: " << episodes.min_length << "\n"
      << indent << "action_gap: " << number(episodes.action_gap) << "\n"
      << indent << "drop_with_gaps: " << (episodes.drop_with_gaps ? "true" : "false") << "\n";
}

}  // namespace

namespace detail {

bool is_array_type(MessageType type) {
  return type == MessageType::kObservation || type == MessageType::kFloat64MultiArray ||
         type == MessageType::kAction;
}

bool expand_geometry_field(MessageType type, OrientationForm orientation, const std::string& field,
                           bool command, std::vector<std::string>* out) {
  const ComponentForm wanted =
      orientation == OrientationForm::kYaw ? ComponentForm::kYaw : ComponentForm::kQuaternion;
  const std::vector<GeometryFieldName> components = geometry_fields(type);
  bool group = false;
  for (const GeometryFieldName& component : components) {
    if (field != component.group)
      continue;
    group = true;
    if (command ? component.writable
                : component.form == ComponentForm::kAlways || component.form == wanted)
      out->push_back(component.name);
  }
  if (group)
    return true;
  for (const GeometryFieldName& component : components) {
    if (field == component.name && (!command || component.writable)) {
      out->push_back(field);
      return true;
    }
  }
  return false;
}

}  // namespace detail

const std::vector<MessageType>& observation_types() {
  static const std::vector<MessageType> types = {
      MessageType::kJointState,  MessageType::kObservation,   MessageType::kFloat64MultiArray,
      MessageType::kPoseStamped, MessageType::kPointStamped,  MessageType::kTwistStamped,
      MessageType::kTwist,       MessageType::kOdometry,      MessageType::kImu,
      MessageType::kLaserScan,   MessageType::kWrenchStamped, MessageType::kJoy,
      MessageType::kTfMessage};
  return types;
}

const std::vector<MessageType>& action_types() {
  static const std::vector<MessageType> types = {
      MessageType::kAction,          MessageType::kFloat64MultiArray,
      MessageType::kTwist,           MessageType::kTwistStamped,
      MessageType::kJointTrajectory, MessageType::kJointState,
      MessageType::kWrenchStamped,   MessageType::kJoy};
  return types;
}

const std::vector<MessageType>& command_types() {
  static const std::vector<MessageType> types = {
      MessageType::kAction,       MessageType::kFloat64MultiArray, MessageType::kTwist,
      MessageType::kTwistStamped, MessageType::kJointTrajectory,   MessageType::kJointState,
      MessageType::kWrenchStamped};
  return types;
}

const char* episode_split_name(EpisodeSplit split) {
  switch (split) {
    case EpisodeSplit::kPerBag:
      return "per_bag";
    case EpisodeSplit::kTopic:
      return "topic";
    case EpisodeSplit::kTimeGap:
      return "time_gap";
  }
  return "unknown";
}

const EpisodeSpec& DataSpec::episodes_of(core::Source source) const {
  const std::optional<EpisodeSpec>& own =
      source == core::Source::kDemonstration ? demonstration_episodes : suboptimal_episodes;
  return own ? *own : episodes;
}

bool DataSpec::has_episode_returns(core::Source source) const {
  return reward.source == RewardSource::kEpisodeReturn &&
         episodes_of(source).split == EpisodeSplit::kTopic;
}

std::string DataSpec::episodes_key(core::Source source) const {
  if (source == core::Source::kDemonstration)
    return demonstration_episodes ? "episodes.demonstrations" : "episodes";
  return suboptimal_episodes ? "episodes.suboptimal" : "episodes";
}

const char* message_type_name(MessageType type) {
  for (const TypeName& entry : kTypes) {
    if (entry.type == type)
      return entry.name;
  }
  return "unknown";
}

bool parse_message_type(const std::string& name, MessageType* type) {
  for (const TypeName& entry : kTypes) {
    if (name == entry.name) {
      *type = entry.type;
      return true;
    }
  }
  return false;
}

bool has_header(MessageType type) {
  for (const TypeName& entry : kTypes) {
    if (entry.type == type)
      return entry.header;
  }
  return false;
}

const char* stamp_source_name(StampSource source) {
  switch (source) {
    case StampSource::kHeader:
      return "header";
    case StampSource::kReceive:
      return "receive";
    case StampSource::kObservationStamp:
      return "observation_stamp";
  }
  return "unknown";
}

std::vector<std::string> value_names(const ObservationSource& source) {
  std::vector<std::string> names;
  const auto indexed = [&names](const char* prefix, int count) {
    for (int i = 0; i < count; ++i)
      names.push_back(std::string(prefix) + "[" + std::to_string(i) + "]");
  };
  if (source.type == MessageType::kJointState) {
    for (const std::string& field : source.fields) {
      for (const std::string& joint : source.joints)
        names.push_back(joint + "." + field);
    }
  } else if (is_geometry_type(source.type)) {
    for (const std::string& field : source.fields)
      detail::expand_geometry_field(source.type, source.orientation, field, false, &names);
  } else if (source.type == MessageType::kLaserScan) {
    if (source.sectors > 0)
      indexed("sector", source.sectors);
    else
      indexed("range", source.dim);
  } else if (source.type == MessageType::kJoy) {
    for (int index : source.axes)
      names.push_back("axes[" + std::to_string(index) + "]");
    for (int index : source.buttons)
      names.push_back("buttons[" + std::to_string(index) + "]");
  } else if (!source.indices.empty()) {
    for (int index : source.indices)
      names.push_back("data[" + std::to_string(index) + "]");
  } else {
    indexed("data", source.dim);
  }
  return names;
}

int ObservationSource::declared_dimension() const {
  return static_cast<int>(value_names(*this).size());
}

std::vector<std::string> action_value_names(const ActionSource& action) {
  std::vector<std::string> names;
  switch (action.type) {
    case MessageType::kTwist:
    case MessageType::kTwistStamped:
    case MessageType::kWrenchStamped:
      for (const std::string& field : action.fields)
        detail::expand_geometry_field(action.type, OrientationForm::kQuaternion, field, true,
                                      &names);
      break;
    case MessageType::kJointState:
    case MessageType::kJointTrajectory:
      for (const std::string& field : action.fields) {
        for (const std::string& joint : action.joints)
          names.push_back(joint + "." + field);
      }
      break;
    case MessageType::kJoy:
      for (int index : action.axes)
        names.push_back("axes[" + std::to_string(index) + "]");
      break;
    default:
      if (!action.indices.empty()) {
        for (int index : action.indices)
          names.push_back("data[" + std::to_string(index) + "]");
      } else {
        for (int i = 0; i < action.dim; ++i)
          names.push_back("data[" + std::to_string(i) + "]");
      }
  }
  return names;
}

ActionSource ActionSource::published() const {
  if (type != MessageType::kJoy)
    return *this;
  ActionSource out;
  out.topic = topic;
  out.type = output;
  out.fields = output_fields;
  out.joints = output_joints;
  out.time_from_start = time_from_start;
  return out;
}

int ActionSource::declared_dimension() const {
  return static_cast<int>(action_value_names(*this).size());
}

std::string to_yaml(const DataSpec& spec) {
  std::ostringstream out;
  out << "# data spec (normal form, written by adr_imitation)\n";
  out << "observation:\n";
  for (const ObservationSource& source : spec.observation) {
    out << "  - topic: " << quoted(source.topic) << "\n";
    out << "    type: " << message_type_name(source.type) << "\n";
    if (source.type == MessageType::kJointState) {
      out << "    joints: ";
      emit_strings(out, source.joints);
      out << "\n";
    }
    if (!source.fields.empty()) {
      out << "    fields: ";
      emit_strings(out, source.fields);
      out << "\n";
    }
    if (detail::is_array_type(source.type)) {
      out << "    indices: ";
      emit_indices(out, source.indices);
      out << "\n    dim: " << source.dim << "\n";
    }
    // the keys of the newer types only where they apply, so older specs keep their normal form
    if (source.type == MessageType::kLaserScan)
      out << "    dim: " << source.dim << "\n    sectors: " << source.sectors << "\n";
    if (source.type == MessageType::kJoy) {
      out << "    axes: ";
      emit_indices(out, source.axes);
      out << "\n    buttons: ";
      emit_indices(out, source.buttons);
      out << "\n";
    }
    if (source.type == MessageType::kTfMessage)
      out << "    target_frame: " << quoted(source.target_frame)
          << "\n    source_frame: " << quoted(source.source_frame) << "\n";
    if (source.orientation == OrientationForm::kYaw)
      out << "    orientation: yaw\n";
    // a tf source has no stamp and no time offset of its own (the parser refuses the keys)
    if (source.type != MessageType::kTfMessage)
      out << "    stamp: " << stamp_source_name(source.stamp) << "\n"
          << "    time_offset: " << number(source.time_offset) << "\n";
  }
  out << "action:\n";
  out << "  topic: " << quoted(spec.action.topic) << "\n";
  out << "  type: " << message_type_name(spec.action.type) << "\n";
  if (detail::is_array_type(spec.action.type)) {
    out << "  indices: ";
    emit_indices(out, spec.action.indices);
    out << "\n  dim: " << spec.action.dim << "\n";
  }
  if (!spec.action.joints.empty()) {
    out << "  joints: ";
    emit_strings(out, spec.action.joints);
    out << "\n";
  }
  if (!spec.action.fields.empty()) {
    out << "  fields: ";
    emit_strings(out, spec.action.fields);
    out << "\n";
  }
  if (spec.action.type == MessageType::kJointTrajectory)
    out << "  time_from_start: " << number(spec.action.time_from_start) << "\n";
  if (spec.action.type == MessageType::kJoy) {
    out << "  axes: ";
    emit_indices(out, spec.action.axes);
    out << "\n  scale: [";
    for (std::size_t i = 0; i < spec.action.scale.size(); ++i)
      out << (i ? ", " : "") << number(spec.action.scale[i]);
    out << "]\n  output:\n    type: " << message_type_name(spec.action.output) << "\n";
    if (!spec.action.output_fields.empty()) {
      out << "    fields: ";
      emit_strings(out, spec.action.output_fields);
      out << "\n";
    }
    if (!spec.action.output_joints.empty()) {
      out << "    joints: ";
      emit_strings(out, spec.action.output_joints);
      out << "\n";
    }
    if (spec.action.output == MessageType::kJointTrajectory)
      out << "    time_from_start: " << number(spec.action.time_from_start) << "\n";
  }
  out << "  stamp: " << stamp_source_name(spec.action.stamp) << "\n";
  out << "  time_offset: " << number(spec.action.time_offset) << "\n";
  out << "max_slop: " << number(spec.max_slop) << "\n";
  out << "max_dropped_fraction: " << number(spec.max_dropped_fraction) << "\n";
  out << "repeated_observation: "
      << (spec.repeated_observation == RepeatedObservation::kFirstAnswer ? "first_answer"
                                                                         : "every_answer")
      << "\n";
  out << "episodes:\n";
  emit_episodes(out, spec.episodes, "  ");
  if (spec.demonstration_episodes) {
    out << "  demonstrations:\n";
    emit_episodes(out, *spec.demonstration_episodes, "    ");
  }
  if (spec.suboptimal_episodes) {
    out << "  suboptimal:\n";
    emit_episodes(out, *spec.suboptimal_episodes, "    ");
  }
  const char* reward = spec.reward.source == RewardSource::kNone    ? "none"
                       : spec.reward.source == RewardSource::kTopic ? "topic"
                                                                    : "episode_return";
  out << "reward:\n  source: " << reward << "\n  topic: " << quoted(spec.reward.topic)
      << "\n  time_offset: " << number(spec.reward.time_offset) << "\n";
  return out.str();
}

DataSpec default_data_spec() {
  DataSpec spec;
  ObservationSource observation;
  observation.topic = "/adr/observation";
  observation.type = MessageType::kObservation;
  spec.observation.push_back(observation);
  spec.action.topic = "/adr/action";
  spec.action.type = MessageType::kAction;
  spec.action.stamp = StampSource::kObservationStamp;
  spec.max_slop = 0.05;
  spec.episodes.split = EpisodeSplit::kTopic;
  spec.episodes.topic = "/adr/episode_result";
  spec.reward.source = RewardSource::kEpisodeReturn;
  return spec;
}

}  // namespace adr_imitation::ingest
