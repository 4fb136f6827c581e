// The action topic's message -> vector conversion: arrays, the command types' components, joint
// commands and trajectories by joint name, and a joystick's axes as a teleoperation label.
#include <algorithm>

#include "adr_imitation/ingest/observation_composer.h"
#include "message_values.h"

namespace adr_imitation::ingest {

using detail::finite_status;

namespace {

// the values of `field` of a JointState ("position", ...) or of a trajectory point
// ("positions", ...)
const std::vector<double>& joint_field(const sensor_msgs::JointState& msg,
                                       const std::string& field) {
  return field == "position" ? msg.position : field == "velocity" ? msg.velocity : msg.effort;
}
const std::vector<double>& joint_field(const trajectory_msgs::JointTrajectoryPoint& point,
                                       const std::string& field) {
  return field == "positions"       ? point.positions
         : field == "velocities"    ? point.velocities
         : field == "accelerations" ? point.accelerations
                                    : point.effort;
}

}  // namespace

ActionExtractor::ActionExtractor(const ActionSource& spec) : spec_(spec) {
  dim_ = spec.declared_dimension();
  fixed_dim_ = dim_ > 0;
  joint_indices_.assign(spec.joints.size(), -1);
  components_ = detail::component_codes(spec.type, action_value_names(spec));
}

ValueStatus ActionExtractor::values(const std::vector<double>& data, double* out) {
  if (!spec_.indices.empty()) {
    if (spec_.dim > 0 && data.size() != static_cast<std::size_t>(spec_.dim))
      return ValueStatus::kWrongDimension;
    for (std::size_t k = 0; k < spec_.indices.size(); ++k) {
      const auto index = static_cast<std::size_t>(spec_.indices[k]);
      if (index >= data.size())
        return ValueStatus::kWrongDimension;
      out[k] = data[index];
    }
    return finite_status(out, dim_);
  }
  if (dim_ == 0) {
    if (data.empty())
      return ValueStatus::kWrongDimension;
    dim_ = static_cast<int>(data.size());
  }
  if (data.size() != static_cast<std::size_t>(dim_))
    return ValueStatus::kWrongDimension;
  std::copy(data.begin(), data.end(), out);
  return finite_status(out, dim_);
}

template <typename Message>
ValueStatus ActionExtractor::extract(const Message& msg, double* out) {
  const bool right_type = visit_message_type(
      spec_.type, [](auto tag) { return std::is_same_v<typename decltype(tag)::type, Message>; });
  if (!right_type)
    return ValueStatus::kWrongDimension;
  if constexpr (kIsArrayMessage<Message>) {
    return values(msg.data, out);
  } else if constexpr (std::is_same_v<Message, sensor_msgs::JointState>) {
    if (!detail::map_names(spec_.joints, msg.name, joint_indices_))
      return ValueStatus::kWrongDimension;
    int written = 0;
    for (const std::string& field : spec_.fields) {
      const std::vector<double>& values = joint_field(msg, field);
      for (const int k : joint_indices_) {
        if (static_cast<std::size_t>(k) >= values.size())
          return ValueStatus::kWrongDimension;
        out[written++] = values[k];
      }
    }
    return finite_status(out, written);
  } else if constexpr (std::is_same_v<Message, trajectory_msgs::JointTrajectory>) {
    // the first point: what the controller was told to reach next
    if (msg.points.empty() || !detail::map_names(spec_.joints, msg.joint_names, joint_indices_))
      return ValueStatus::kWrongDimension;
    int written = 0;
    for (const std::string& field : spec_.fields) {
      const std::vector<double>& values = joint_field(msg.points.front(), field);
      for (const int k : joint_indices_) {
        if (static_cast<std::size_t>(k) >= values.size())
          return ValueStatus::kWrongDimension;
        out[written++] = values[k];
      }
    }
    return finite_status(out, written);
  } else if constexpr (std::is_same_v<Message, sensor_msgs::Joy>) {
    for (std::size_t k = 0; k < spec_.axes.size(); ++k) {
      const auto axis = static_cast<std::size_t>(spec_.axes[k]);
      if (axis >= msg.axes.size())
        return ValueStatus::kWrongDimension;
      out[k] = spec_.scale[k] * msg.axes[axis];
    }
    return finite_status(out, dim_);
  } else {
    // a command type's components (Twist, TwistStamped, WrenchStamped)
    return detail::geometry_values(components_, msg, out);
  }
}

template <typename Message>
std::string ActionExtractor::describe_mismatch(const Message& msg) const {
  if constexpr (kIsArrayMessage<Message>) {
    return detail::describe_array_mismatch(spec_.type, spec_.dim, spec_.indices, dim_,
                                           msg.data.size());
  } else if constexpr (std::is_same_v<Message, sensor_msgs::JointState>) {
    return detail::missing_name(spec_.joints, msg.name, "message");
  } else if constexpr (std::is_same_v<Message, trajectory_msgs::JointTrajectory>) {
    if (msg.points.empty())
      return "the trajectory has no points";
    if (std::string why = detail::missing_name(spec_.joints, msg.joint_names, "trajectory");
        !why.empty())
      return why;
    for (const std::string& field : spec_.fields) {
      if (joint_field(msg.points.front(), field).size() < msg.joint_names.size())
        return "the trajectory's first point has " +
               std::to_string(joint_field(msg.points.front(), field).size()) + " " + field +
               " for " + std::to_string(msg.joint_names.size()) + " joints";
    }
    return {};
  } else if constexpr (std::is_same_v<Message, sensor_msgs::Joy>) {
    const int need = *std::max_element(spec_.axes.begin(), spec_.axes.end()) + 1;
    if (msg.axes.size() < static_cast<std::size_t>(need))
      return "sensor_msgs/Joy message has " + std::to_string(msg.axes.size()) +
             " axes; the data spec's axes need " + std::to_string(need);
    return {};
  } else {
    (void)msg;
    return {};
  }
}

template <typename Message>
double ActionExtractor::message_time(const Message& msg, const ros::Time& receive) const {
  double base = seconds_of(receive);
  if constexpr (!kIsHeaderless<Message>) {
    if (spec_.stamp == StampSource::kHeader && !msg.header.stamp.isZero())
      base = seconds_of(msg.header.stamp);
  }
  if constexpr (std::is_same_v<Message, adr_imitation::Action>) {
    if (spec_.stamp == StampSource::kObservationStamp)
      base = seconds_of(msg.observation_stamp);
  }
  return base + spec_.time_offset;
}

// every class the action may have (message_types.h)
#define ADR_ACTION_CLASS(Message)                                                \
  template ValueStatus ActionExtractor::extract(const Message&, double*);        \
  template std::string ActionExtractor::describe_mismatch(const Message&) const; \
  template double ActionExtractor::message_time(const Message&, const ros::Time&) const;
ADR_ACTION_CLASS(adr_imitation::Action)
ADR_ACTION_CLASS(std_msgs::Float64MultiArray)
ADR_ACTION_CLASS(geometry_msgs::Twist)
ADR_ACTION_CLASS(geometry_msgs::TwistStamped)
ADR_ACTION_CLASS(geometry_msgs::WrenchStamped)
ADR_ACTION_CLASS(sensor_msgs::JointState)
ADR_ACTION_CLASS(trajectory_msgs::JointTrajectory)
ADR_ACTION_CLASS(sensor_msgs::Joy)
#undef ADR_ACTION_CLASS

}  // namespace adr_imitation::ingest
