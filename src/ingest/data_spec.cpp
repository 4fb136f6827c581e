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
};

bool is_array(MessageType type) {
  return type == MessageType::kObservation || type == MessageType::kFloat64MultiArray ||
         type == MessageType::kAction;
}

// expands "position" to position.x, .y, .z; keeps "position.x"; false when unknown (the names
// are those of the component table, message_fields.h)
bool expand_geometry_field(MessageType type, const std::string& field,
                           std::vector<std::string>* out) {
  const std::vector<GeometryFieldName> components = geometry_fields(type);
  bool group = false;
  for (const GeometryFieldName& component : components) {
    if (field == component.group) {
      out->push_back(component.name);
      group = true;
    }
  }
  if (group)
    return true;
  for (const GeometryFieldName& component : components) {
    if (field == component.name) {
      out->push_back(field);
      return true;
    }
  }
  return false;
}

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

ObservationSource parse_source(const YAML::Node& node, const std::string& where) {
  check_keys(node, where,
             {"topic", "type", "joints", "fields", "indices", "dim", "stamp", "time_offset"});
  ObservationSource source;
  if (!node["topic"])
    fail(where + ".topic", "missing");
  source.topic = get_string(node["topic"], where + ".topic");
  if (source.topic.empty())
    fail(where + ".topic", "must not be empty");
  if (!node["type"])
    fail(where + ".type", "missing");
  source.type = get_type(
      node["type"], where + ".type",
      {MessageType::kJointState, MessageType::kObservation, MessageType::kFloat64MultiArray,
       MessageType::kPoseStamped, MessageType::kPointStamped, MessageType::kTwistStamped});
  source.stamp = has_header(source.type) ? StampSource::kHeader : StampSource::kReceive;
  if (node["stamp"])
    source.stamp = get_stamp(node["stamp"], where + ".stamp", source.type);
  if (node["time_offset"])
    source.time_offset = get_double(node["time_offset"], where + ".time_offset");

  const bool array = is_array(source.type);
  if (node["joints"]) {
    if (source.type != MessageType::kJointState)
      fail(where + ".joints", "only for sensor_msgs/JointState");
    source.joints = get_strings(node["joints"], where + ".joints");
  }
  if (source.type == MessageType::kJointState) {
    if (source.joints.empty())
      fail(where + ".joints", "sensor_msgs/JointState needs a non-empty list of joint names");
    std::set<std::string> unique(source.joints.begin(), source.joints.end());
    if (unique.size() != source.joints.size())
      fail(where + ".joints", "lists a joint twice");
  }
  if (node["fields"]) {
    if (array)
      fail(where + ".fields", "not for array types (use indices)");
    source.fields = get_strings(node["fields"], where + ".fields");
    if (source.fields.empty())
      fail(where + ".fields", "must not be empty");
  }
  if (source.type == MessageType::kJointState) {
    if (source.fields.empty())
      source.fields = {"position", "velocity"};
    for (std::size_t i = 0; i < source.fields.size(); ++i) {
      const std::string& field = source.fields[i];
      if (field != "position" && field != "velocity" && field != "effort") {
        fail(where + ".fields[" + std::to_string(i) + "]",
             "must be position, velocity or effort, got '" + field + "'");
      }
    }
  } else if (is_geometry_type(source.type)) {
    if (source.fields.empty())
      source.fields = geometry_groups(source.type);
    for (std::size_t i = 0; i < source.fields.size(); ++i) {
      std::vector<std::string> expanded;
      if (!expand_geometry_field(source.type, source.fields[i], &expanded)) {
        std::string list;
        for (const std::string& group : geometry_groups(source.type))
          list += (list.empty() ? "" : ", ") + group + "[.x|.y|...]";
        fail(where + ".fields[" + std::to_string(i) + "]",
             "unknown field '" + source.fields[i] + "' of " + message_type_name(source.type) +
                 " (" + list + ")");
      }
    }
  }
  if (node["indices"]) {
    if (!array)
      fail(where + ".indices", "only for array types");
    source.indices = get_indices(node["indices"], where + ".indices");
  }
  if (node["dim"]) {
    if (!array)
      fail(where + ".dim", "only for array types");
    source.dim = get_int(node["dim"], where + ".dim");
    if (source.dim < 0)
      fail(where + ".dim", "must be >= 0");
    for (int index : source.indices) {
      if (source.dim > 0 && index >= source.dim)
        fail(where + ".indices", "index " + std::to_string(index) + " >= dim");
    }
  }
  const std::vector<std::string> names = value_names(source);
  if (std::set<std::string>(names.begin(), names.end()).size() != names.size())
    fail(where, "selects a value twice");
  return source;
}

ActionSource parse_action(const YAML::Node& node) {
  check_keys(node, "action", {"topic", "type", "indices", "dim", "stamp", "time_offset"});
  ActionSource action;
  if (!node["topic"])
    fail("action.topic", "missing");
  action.topic = get_string(node["topic"], "action.topic");
  if (action.topic.empty())
    fail("action.topic", "must not be empty");
  if (!node["type"])
    fail("action.type", "missing");
  action.type = get_type(node["type"], "action.type",
                         {MessageType::kAction, MessageType::kFloat64MultiArray});
  // an adr_imitation/Action is placed at the observation it answers: exact in every mode, and
  // immune to a policy node that stamps its first answers before it has received /clock
  action.stamp = action.type == MessageType::kAction ? StampSource::kObservationStamp
                 : has_header(action.type)           ? StampSource::kHeader
                                                     : StampSource::kReceive;
  if (node["stamp"])
    action.stamp = get_stamp(node["stamp"], "action.stamp", action.type);
  if (node["time_offset"])
    action.time_offset = get_double(node["time_offset"], "action.time_offset");
  if (node["indices"])
    action.indices = get_indices(node["indices"], "action.indices");
  if (node["dim"]) {
    action.dim = get_int(node["dim"], "action.dim");
    if (action.dim < 0)
      fail("action.dim", "must be >= 0");
  }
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
  if (source.type == MessageType::kJointState) {
    for (const std::string& field : source.fields) {
      for (const std::string& joint : source.joints)
        names.push_back(joint + "." + field);
    }
  } else if (is_geometry_type(source.type)) {
    for (const std::string& field : source.fields)
      expand_geometry_field(source.type, field, &names);
  } else if (!source.indices.empty()) {
    for (int index : source.indices)
      names.push_back("data[" + std::to_string(index) + "]");
  } else {
    for (int i = 0; i < source.dim; ++i)
      names.push_back("data[" + std::to_string(i) + "]");
  }
  return names;
}

int ObservationSource::declared_dimension() const {
  return static_cast<int>(value_names(*this).size());
}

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
    if (is_array(source.type)) {
      out << "    indices: ";
      emit_indices(out, source.indices);
      out << "\n    dim: " << source.dim << "\n";
    }
    out << "    stamp: " << stamp_source_name(source.stamp) << "\n";
    out << "    time_offset: " << number(source.time_offset) << "\n";
  }
  out << "action:\n";
  out << "  topic: " << quoted(spec.action.topic) << "\n";
  out << "  type: " << message_type_name(spec.action.type) << "\n";
  out << "  indices: ";
  emit_indices(out, spec.action.indices);
  out << "\n  dim: " << spec.action.dim << "\n";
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
