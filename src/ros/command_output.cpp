#include "adr_imitation/ros/command_output.h"

#include <geometry_msgs/Twist.h>
#include <geometry_msgs/TwistStamped.h>
#include <geometry_msgs/WrenchStamped.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Float64MultiArray.h>
#include <trajectory_msgs/JointTrajectory.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <utility>

#include "adr_imitation/ingest/message_fields.h"
#include "adr_imitation/ros/message_pool.h"

namespace adr_imitation::ros_serve {

using ingest::MessageType;

namespace {

// how the action vector's values land in the message
struct Mapping {
  std::vector<int> codes;  // geometry: the component code of each value
  std::vector<std::string> joints;
  std::vector<int> fields;  // joint types: the message field of each selected field, in order
  double time_from_start = 0.0;
};

// a command resolved from a data spec's action (null: none)
struct Resolved {
  MessageType type = MessageType::kFloat64MultiArray;
  std::string description;
  int values = 0;  // 0: an array, any number
  Mapping mapping;
};

// the message field of a JointState ("position", "velocity", "effort") or of a trajectory point
// ("positions", "velocities", "accelerations", "effort") as an index, -1 when unknown
int joint_field_index(MessageType type, const std::string& field) {
  static const char* const kState[] = {"position", "velocity", "effort"};
  static const char* const kPoint[] = {"positions", "velocities", "accelerations", "effort"};
  const bool state = type == MessageType::kJointState;
  const int count = state ? 3 : 4;
  for (int i = 0; i < count; ++i) {
    if (field == (state ? kState[i] : kPoint[i]))
      return i;
  }
  return -1;
}

Resolved resolve(const ingest::ActionSource* action) {
  Resolved out;
  if (action == nullptr) {
    out.description = ingest::message_type_name(out.type);
    return out;
  }
  const ingest::ActionSource published = action->published();
  switch (published.type) {
    case MessageType::kTwist:
    case MessageType::kTwistStamped:
    case MessageType::kWrenchStamped:
    case MessageType::kJointState:
    case MessageType::kJointTrajectory:
      out.type = published.type;
      break;
    default:  // adr_imitation/Action and Float64MultiArray: the array, as always
      out.type = MessageType::kFloat64MultiArray;
  }
  out.description = ingest::message_type_name(out.type);
  if (out.type == MessageType::kFloat64MultiArray)
    return out;
  const std::vector<std::string> names = ingest::action_value_names(published);
  out.values = static_cast<int>(names.size());
  out.description += " [";
  for (std::size_t i = 0; i < names.size(); ++i)
    out.description += (i ? ", " : "") + names[i];
  out.description += "]";
  if (out.type == MessageType::kJointState || out.type == MessageType::kJointTrajectory) {
    out.mapping.joints = published.joints;
    for (const std::string& field : published.fields)
      out.mapping.fields.push_back(joint_field_index(out.type, field));
  } else {
    for (const std::string& name : names)
      out.mapping.codes.push_back(ingest::geometry_field_code(out.type, name));
  }
  if (out.type == MessageType::kJointTrajectory) {
    out.mapping.time_from_start = published.time_from_start;
    char text[64];
    std::snprintf(text, sizeof(text), ", time_from_start %g s", published.time_from_start);
    out.description += text;
  }
  return out;
}

// --- the message of each type from the action vector ---

void fill(std_msgs::Float64MultiArray& msg, const Mapping&, const double* values, std::size_t size,
          const ros::Time&) {
  msg.data.assign(values, values + size);
}

// Twist, TwistStamped, WrenchStamped: every writable component 0, then the selected ones
template <typename Message>
void fill_components(Message& msg, const Mapping& mapping, const double* values, std::size_t size,
                     const ros::Time& stamp) {
  const auto& fields = ingest::GeometryFields<Message>::kFields;
  for (const auto& field : fields) {
    if (field.write != nullptr)
      field.write(msg, 0.0);
  }
  const std::size_t count = std::min(size, mapping.codes.size());
  for (std::size_t k = 0; k < count; ++k) {
    const int code = mapping.codes[k];
    if (code >= 0 && fields[code].write != nullptr)
      fields[code].write(msg, values[k]);
  }
  if constexpr (!ingest::kIsHeaderless<Message>)
    msg.header.stamp = stamp;
}

void fill(geometry_msgs::Twist& msg, const Mapping& mapping, const double* values, std::size_t size,
          const ros::Time& stamp) {
  fill_components(msg, mapping, values, size, stamp);
}
void fill(geometry_msgs::TwistStamped& msg, const Mapping& mapping, const double* values,
          std::size_t size, const ros::Time& stamp) {
  fill_components(msg, mapping, values, size, stamp);
}
void fill(geometry_msgs::WrenchStamped& msg, const Mapping& mapping, const double* values,
          std::size_t size, const ros::Time& stamp) {
  fill_components(msg, mapping, values, size, stamp);
}

// the values of field `f` (field-major: every joint's value of the first field, then of the
// second, ...), resized to the joints; values missing from a short vector read 0
void fill_field(std::vector<double>& out, std::size_t f, std::size_t joints, const double* values,
                std::size_t size) {
  out.resize(joints);  // keeps its capacity: no allocation after the first fill
  for (std::size_t j = 0; j < joints; ++j) {
    const std::size_t k = f * joints + j;
    out[j] = k < size ? values[k] : 0.0;
  }
}

void fill(sensor_msgs::JointState& msg, const Mapping& mapping, const double* values,
          std::size_t size, const ros::Time& stamp) {
  msg.header.stamp = stamp;
  if (msg.name.size() != mapping.joints.size())
    msg.name = mapping.joints;  // once per pooled message (nobody else changes it)
  std::vector<double>* fields[] = {&msg.position, &msg.velocity, &msg.effort};
  for (std::size_t f = 0; f < mapping.fields.size(); ++f) {
    if (mapping.fields[f] >= 0)  // the parser accepts only these fields
      fill_field(*fields[mapping.fields[f]], f, mapping.joints.size(), values, size);
  }
}

void fill(trajectory_msgs::JointTrajectory& msg, const Mapping& mapping, const double* values,
          std::size_t size, const ros::Time&) {
  msg.header.stamp = ros::Time();  // zero: start now (see command_output.h)
  if (msg.joint_names.size() != mapping.joints.size())
    msg.joint_names = mapping.joints;
  msg.points.resize(1);
  trajectory_msgs::JointTrajectoryPoint& point = msg.points.front();
  point.time_from_start = ros::Duration(mapping.time_from_start);
  std::vector<double>* fields[] = {&point.positions, &point.velocities, &point.accelerations,
                                   &point.effort};
  for (std::size_t f = 0; f < mapping.fields.size(); ++f) {
    if (mapping.fields[f] >= 0)
      fill_field(*fields[mapping.fields[f]], f, mapping.joints.size(), values, size);
  }
}

}  // namespace

// the pooled messages of the published type, and its publisher's type
class CommandOutput::Pool {
 public:
  virtual ~Pool() = default;
  virtual ros::Publisher advertise(ros::NodeHandle& node, const std::string& topic,
                                   std::uint32_t queue_size) = 0;
  virtual void publish(const ros::Publisher& publisher, const double* values, std::size_t size,
                       const ros::Time& stamp) = 0;
};

template <typename Message>
class CommandOutput::TypedPool final : public CommandOutput::Pool {
 public:
  // `dim` > 0: each pooled message filled once, so that its arrays have their size
  TypedPool(Mapping mapping, int dim) : mapping_(std::move(mapping)) {
    if (dim <= 0)
      return;
    const std::vector<double> zeros(static_cast<std::size_t>(dim), 0.0);
    for (std::size_t i = 0; i < messages_.size(); ++i)
      fill(*messages_.next(), mapping_, zeros.data(), zeros.size(), ros::Time());
  }
  ros::Publisher advertise(ros::NodeHandle& node, const std::string& topic,
                           std::uint32_t queue_size) override {
    return node.advertise<Message>(topic, queue_size);
  }
  void publish(const ros::Publisher& publisher, const double* values, std::size_t size,
               const ros::Time& stamp) override {
    boost::shared_ptr<Message>& msg = messages_.next();
    fill(*msg, mapping_, values, size, stamp);
    publisher.publish(msg);  // by pointer: see message_pool.h
  }

 private:
  Mapping mapping_;
  ros_common::MessagePool<Message> messages_;
};

CommandOutput::CommandOutput(const ingest::ActionSource* action, int action_dim) {
  Resolved resolved = resolve(action);
  type_ = resolved.type;
  description_ = std::move(resolved.description);
  values_ = resolved.values;
  const int dim = values_ > 0 ? values_ : action_dim;
  Mapping& mapping = resolved.mapping;
  switch (type_) {
    case MessageType::kTwist:
      pool_ = std::make_unique<TypedPool<geometry_msgs::Twist>>(std::move(mapping), dim);
      break;
    case MessageType::kTwistStamped:
      pool_ = std::make_unique<TypedPool<geometry_msgs::TwistStamped>>(std::move(mapping), dim);
      break;
    case MessageType::kWrenchStamped:
      pool_ = std::make_unique<TypedPool<geometry_msgs::WrenchStamped>>(std::move(mapping), dim);
      break;
    case MessageType::kJointState:
      pool_ = std::make_unique<TypedPool<sensor_msgs::JointState>>(std::move(mapping), dim);
      break;
    case MessageType::kJointTrajectory:
      pool_ =
          std::make_unique<TypedPool<trajectory_msgs::JointTrajectory>>(std::move(mapping), dim);
      break;
    default:
      pool_ = std::make_unique<TypedPool<std_msgs::Float64MultiArray>>(std::move(mapping), dim);
  }
}

CommandOutput::~CommandOutput() = default;

namespace {

// the model's data spec parsed into `parsed` (no spec: `*action` null); false with `error`
bool model_action(const std::string& data_spec, ingest::DataSpecResult* parsed,
                  const ingest::ActionSource** action, std::string* error) {
  *action = nullptr;
  if (data_spec.empty())
    return true;
  *parsed = ingest::parse_data_spec(data_spec);
  if (!parsed->ok) {
    *error = parsed->error;
    return false;
  }
  *action = &parsed->spec.action;
  return true;
}

// empty when `model`'s actions fit the command's values (0: an array, any number)
std::string check_values(const core::Model& model, const Resolved& command) {
  if (command.values == 0 || command.values == model.action_dim)
    return {};
  return "the model has " + std::to_string(model.action_dim) + " action values, its command " +
         command.description + " carries " + std::to_string(command.values);
}

}  // namespace

std::unique_ptr<CommandOutput> CommandOutput::for_model(const core::Model& model,
                                                        std::string* error) {
  ingest::DataSpecResult parsed;
  const ingest::ActionSource* action = nullptr;
  if (!model_action(model.data_spec, &parsed, &action, error))
    return nullptr;
  if (std::string why = check_values(model, resolve(action)); !why.empty()) {
    *error = std::move(why);
    return nullptr;
  }
  return std::make_unique<CommandOutput>(action, model.action_dim);
}

std::unique_ptr<CommandOutput> CommandOutput::for_data_spec_file(const std::string& path,
                                                                 std::string* error) {
  std::ifstream file(path);
  if (!file) {
    *error = "cannot read '" + path + "'";
    return nullptr;
  }
  std::ostringstream text;
  text << file.rdbuf();
  const ingest::DataSpecResult parsed = ingest::parse_data_spec(text.str());
  if (!parsed.ok) {
    *error = parsed.error;
    return nullptr;
  }
  return std::make_unique<CommandOutput>(&parsed.spec.action);
}

std::string CommandOutput::check_model(const core::Model& model) const {
  ingest::DataSpecResult parsed;
  const ingest::ActionSource* action = nullptr;
  std::string error;
  if (!model_action(model.data_spec, &parsed, &action, &error))
    return "the model's data spec does not parse: " + error;
  const Resolved theirs = resolve(action);
  if (theirs.description != description_) {
    const std::string where = topic().empty() ? std::string() : " on " + topic();
    return "the model's command is " + theirs.description + ", the server publishes " +
           description_ + where +
           " (the command publisher is fixed; restart the server to serve another command)";
  }
  return check_values(model, theirs);
}

void CommandOutput::advertise(ros::NodeHandle& node, const std::string& topic,
                              std::uint32_t queue_size) {
  publisher_ = pool_->advertise(node, topic, queue_size);
}

void CommandOutput::publish(const double* values, std::size_t size, const ros::Time& stamp) {
  pool_->publish(publisher_, values, size, stamp);
}

}  // namespace adr_imitation::ros_serve
