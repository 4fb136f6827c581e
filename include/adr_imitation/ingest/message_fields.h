// The geometry types' components in one table: the names a data spec's `fields` may select
// ("position" for a group, "position.x" for one component), each component's code (its row) and
// how the observation composer reads it. A new geometry type adds its GeometryFields here.
#pragma once

#include <geometry_msgs/PointStamped.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/TwistStamped.h>
#include <sensor_msgs/JointState.h>

#include <array>
#include <iterator>
#include <string>
#include <tuple>
#include <type_traits>
#include <vector>

#include "adr_imitation/ingest/message_types.h"

namespace adr_imitation::ingest {

/// One component of a geometry message: its group ("position"), its axis ("x"; the data spec
/// names the component "position.x") and how to read it.
template <typename Message>
struct GeometryField {
  const char* group;
  const char* axis;
  double (*read)(const Message&);
};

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
      {"position", "x", [](const M& m) { return m.pose.position.x; }},
      {"position", "y", [](const M& m) { return m.pose.position.y; }},
      {"position", "z", [](const M& m) { return m.pose.position.z; }},
      {"orientation", "x", [](const M& m) { return m.pose.orientation.x; }},
      {"orientation", "y", [](const M& m) { return m.pose.orientation.y; }},
      {"orientation", "z", [](const M& m) { return m.pose.orientation.z; }},
      {"orientation", "w", [](const M& m) { return m.pose.orientation.w; }},
  };
};

template <>
struct GeometryFields<geometry_msgs::PointStamped> {
  using M = geometry_msgs::PointStamped;
  static constexpr GeometryField<M> kFields[] = {
      {"point", "x", [](const M& m) { return m.point.x; }},
      {"point", "y", [](const M& m) { return m.point.y; }},
      {"point", "z", [](const M& m) { return m.point.z; }},
  };
};

template <>
struct GeometryFields<geometry_msgs::TwistStamped> {
  using M = geometry_msgs::TwistStamped;
  static constexpr GeometryField<M> kFields[] = {
      {"linear", "x", [](const M& m) { return m.twist.linear.x; }},
      {"linear", "y", [](const M& m) { return m.twist.linear.y; }},
      {"linear", "z", [](const M& m) { return m.twist.linear.z; }},
      {"angular", "x", [](const M& m) { return m.twist.angular.x; }},
      {"angular", "y", [](const M& m) { return m.twist.angular.y; }},
      {"angular", "z", [](const M& m) { return m.twist.angular.z; }},
  };
};

/// True for the classes with a component table (PoseStamped, PointStamped, TwistStamped).
template <typename Message>
constexpr bool kIsGeometryMessage = std::size(GeometryFields<Message>::kFields) > 0;

namespace message_fields_detail {
template <typename Message>
constexpr bool kHasValues =
    kIsArrayMessage<Message> || std::is_same_v<Message, sensor_msgs::JointState> ||
    kIsGeometryMessage<Message>;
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
};

/// The components of `type` in code order; empty when it is not a geometry type.
inline std::vector<GeometryFieldName> geometry_fields(MessageType type) {
  return visit_message_type(type, [](auto tag) {
    using Message = typename decltype(tag)::type;
    std::vector<GeometryFieldName> out;
    for (const auto& field : GeometryFields<Message>::kFields)
      out.push_back({field.group, std::string(field.group) + "." + field.axis});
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
