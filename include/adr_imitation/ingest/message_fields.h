// The geometry types' components in one table: the names a data spec's `fields` may select
// ("position" for a group, "position.x" for one component), each component's code (its row) and
// how the observation composer reads it. A new geometry type adds its GeometryFields here.
#pragma once

#include <array>
#include <cmath>
#include <iterator>
#include <string>
#include <tuple>
#include <type_traits>
#include <vector>

#include "adr_imitation/ingest/message_types.h"

namespace adr_imitation::ingest {

/// Which orientation form a component belongs to: every source takes kAlways components of a
/// group it selects; a quaternion group's x, y, z, w are kQuaternion and its sin_yaw, cos_yaw
/// kYaw (ObservationSource::orientation picks one form for the whole group).
enum class ComponentForm : unsigned char { kAlways, kQuaternion, kYaw };

/// One component of a geometry message: its group ("position"), its axis ("x"; the data spec
/// names the component "position.x"), how to read it and (nullptr for a derived component such
/// as a yaw) how to write it when the message is a command.
template <typename Message>
struct GeometryField {
  const char* group;
  const char* axis;
  double (*read)(const Message&);
  void (*write)(Message&, double) = nullptr;
  ComponentForm form = ComponentForm::kAlways;
};

/// sin and cos of the yaw of quaternion (x, y, z, w): the heading about z, from the rotated x
/// axis's projection on the xy plane (not normalised: NaN for a zero quaternion).
inline double sin_yaw(double x, double y, double z, double w) {
  const double s = 2.0 * (w * z + x * y), c = 1.0 - 2.0 * (y * y + z * z);
  return s / std::hypot(s, c);
}
inline double cos_yaw(double x, double y, double z, double w) {
  const double s = 2.0 * (w * z + x * y), c = 1.0 - 2.0 * (y * y + z * z);
  return c / std::hypot(s, c);
}

// The table rows of a vector3 group `g` at member path `m`, and of a quaternion group (its four
// components and its yaw form).
#define ADR_VECTOR3_FIELDS(M, g, m)                                                    \
  {g, "x", [](const M& v) { return v.m.x; }, [](M& v, double x) { v.m.x = x; }},       \
      {g, "y", [](const M& v) { return v.m.y; }, [](M& v, double y) { v.m.y = y; }}, { \
    g, "z", [](const M& v) { return v.m.z; }, [](M& v, double z) { v.m.z = z; }        \
  }
#define ADR_QUATERNION_FIELDS(M, g, m)                                                        \
  {g, "x", [](const M& v) { return v.m.x; }, nullptr, ComponentForm::kQuaternion},            \
      {g, "y", [](const M& v) { return v.m.y; }, nullptr, ComponentForm::kQuaternion},        \
      {g, "z", [](const M& v) { return v.m.z; }, nullptr, ComponentForm::kQuaternion},        \
      {g, "w", [](const M& v) { return v.m.w; }, nullptr, ComponentForm::kQuaternion},        \
      {g, "sin_yaw", [](const M& v) { return sin_yaw(v.m.x, v.m.y, v.m.z, v.m.w); }, nullptr, \
       ComponentForm::kYaw},                                                                  \
  {                                                                                           \
    g, "cos_yaw", [](const M& v) { return cos_yaw(v.m.x, v.m.y, v.m.z, v.m.w); }, nullptr,    \
        ComponentForm::kYaw                                                                   \
  }

/// The components of a message class, the components of a group next to each other; a
/// component's code is its index here. Empty for the classes that are not geometry types.
template <typename Message>
struct GeometryFields {
  static constexpr std::array<GeometryField<Message>, 0> kFields{};
};

template <>
struct GeometryFields<geometry_msgs::PoseStamped> {
  using M = geometry_msgs::PoseStamped;
  static constexpr GeometryField<M> kFields[] = {
      ADR_VECTOR3_FIELDS(M, "position", pose.position),
      ADR_QUATERNION_FIELDS(M, "orientation", pose.orientation),
  };
};

template <>
struct GeometryFields<geometry_msgs::PointStamped> {
  using M = geometry_msgs::PointStamped;
  static constexpr GeometryField<M> kFields[] = {ADR_VECTOR3_FIELDS(M, "point", point)};
};

template <>
struct GeometryFields<geometry_msgs::TwistStamped> {
  using M = geometry_msgs::TwistStamped;
  static constexpr GeometryField<M> kFields[] = {
      ADR_VECTOR3_FIELDS(M, "linear", twist.linear),
      ADR_VECTOR3_FIELDS(M, "angular", twist.angular),
  };
};

template <>
struct GeometryFields<geometry_msgs::Twist> {
  using M = geometry_msgs::Twist;
  static constexpr GeometryField<M> kFields[] = {
      ADR_VECTOR3_FIELDS(M, "linear", linear),
      ADR_VECTOR3_FIELDS(M, "angular", angular),
  };
};

template <>
struct GeometryFields<geometry_msgs::WrenchStamped> {
  using M = geometry_msgs::WrenchStamped;
  static constexpr GeometryField<M> kFields[] = {
      ADR_VECTOR3_FIELDS(M, "force", wrench.force),
      ADR_VECTOR3_FIELDS(M, "torque", wrench.torque),
  };
};

/// Odometry: the pose (in header.frame_id) and the twist (in child_frame_id).
template <>
struct GeometryFields<nav_msgs::Odometry> {
  using M = nav_msgs::Odometry;
  static constexpr GeometryField<M> kFields[] = {
      ADR_VECTOR3_FIELDS(M, "position", pose.pose.position),
      ADR_QUATERNION_FIELDS(M, "orientation", pose.pose.orientation),
      ADR_VECTOR3_FIELDS(M, "linear", twist.twist.linear),
      ADR_VECTOR3_FIELDS(M, "angular", twist.twist.angular),
  };
};

template <>
struct GeometryFields<sensor_msgs::Imu> {
  using M = sensor_msgs::Imu;
  static constexpr GeometryField<M> kFields[] = {
      ADR_QUATERNION_FIELDS(M, "orientation", orientation),
      ADR_VECTOR3_FIELDS(M, "angular_velocity", angular_velocity),
      ADR_VECTOR3_FIELDS(M, "linear_acceleration", linear_acceleration),
  };
};

/// A tf source's components: the looked-up transform.
template <>
struct GeometryFields<geometry_msgs::TransformStamped> {
  using M = geometry_msgs::TransformStamped;
  static constexpr GeometryField<M> kFields[] = {
      ADR_VECTOR3_FIELDS(M, "translation", transform.translation),
      ADR_QUATERNION_FIELDS(M, "rotation", transform.rotation),
  };
};

#undef ADR_VECTOR3_FIELDS
#undef ADR_QUATERNION_FIELDS

/// The class whose component table a source of message class `Message` reads: the class
/// itself, or the looked-up TransformStamped for a tf source.
template <typename Message>
struct ComponentClass {
  using type = Message;
};
template <>
struct ComponentClass<tf2_msgs::TFMessage> {
  using type = geometry_msgs::TransformStamped;
};

/// True for the classes with a component table (PoseStamped, PointStamped, TwistStamped, Twist,
/// WrenchStamped, Odometry, Imu, and TFMessage through its TransformStamped).
template <typename Message>
constexpr bool kIsGeometryMessage =
    std::size(GeometryFields<typename ComponentClass<Message>::type>::kFields) > 0;

namespace message_fields_detail {
template <typename Message>
constexpr bool kHasValues =
    kIsArrayMessage<Message> || std::is_same_v<Message, sensor_msgs::JointState> ||
    kIsGeometryMessage<Message> || std::is_same_v<Message, sensor_msgs::LaserScan> ||
    std::is_same_v<Message, sensor_msgs::Joy> ||
    std::is_same_v<Message, trajectory_msgs::JointTrajectory>;
template <typename... Message>
constexpr bool every_class_has_values(const std::tuple<Message...>*) {
  return (kHasValues<Message> && ...);
}
}  // namespace message_fields_detail

// Every supported class gives its values as a data array, as a JointState or through its
// component table: a new class that is neither needs its GeometryFields.
static_assert(
    message_fields_detail::every_class_has_values(static_cast<const MessageSet*>(nullptr)),
    "a supported message class has no GeometryFields table");

/// A component of a geometry type by name.
struct GeometryFieldName {
  std::string group;  ///< "position"
  std::string name;   ///< "position.x"
  ComponentForm form = ComponentForm::kAlways;
  bool writable = false;  ///< a command of this type can carry it
};

/// The components of `type` in code order; empty when it is not a geometry type.
inline std::vector<GeometryFieldName> geometry_fields(MessageType type) {
  return visit_message_type(type, [](auto tag) {
    using Message = typename ComponentClass<typename decltype(tag)::type>::type;
    std::vector<GeometryFieldName> out;
    for (const auto& field : GeometryFields<Message>::kFields)
      out.push_back({field.group, std::string(field.group) + "." + field.axis, field.form,
                     field.write != nullptr});
    return out;
  });
}

/// True for the types whose values come from their component table.
inline bool is_geometry_type(MessageType type) {
  return !geometry_fields(type).empty();
}

/// The groups of `type`, each once, in code order ("position", "orientation").
inline std::vector<std::string> geometry_groups(MessageType type) {
  std::vector<std::string> groups;
  for (const GeometryFieldName& field : geometry_fields(type)) {
    if (groups.empty() || groups.back() != field.group)
      groups.push_back(field.group);
  }
  return groups;
}

/// The code of component `name` of `type` ("orientation.w" -> 6 for a PoseStamped), or -1
/// when it is not one (a group name, another type's component, a non-geometry type).
inline int geometry_field_code(MessageType type, const std::string& name) {
  const std::vector<GeometryFieldName> fields = geometry_fields(type);
  for (std::size_t code = 0; code < fields.size(); ++code) {
    if (fields[code].name == name)
      return static_cast<int>(code);
  }
  return -1;
}

}  // namespace adr_imitation::ingest
