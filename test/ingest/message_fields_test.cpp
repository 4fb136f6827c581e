// The geometry component table (message_fields.h): every name the data spec accepts in a
// geometry source's `fields` the composer extracts, with that field's value (written out here,
// apart from the table), and every component the composer has a code for the data spec accepts.
#include <gtest/gtest.h>

#include <map>
#include <set>
#include <string>
#include <vector>

#include "adr_imitation/ingest/data_spec.h"
#include "adr_imitation/ingest/message_fields.h"
#include "adr_imitation/ingest/message_types.h"
#include "adr_imitation/ingest/observation_composer.h"

namespace adr_imitation::ingest {
namespace {

// One geometry type: a message whose every component has its own value, and those values by
// the name a data spec gives them.
template <typename Message>
struct Geometry {
  MessageType type;
  Message message;
  std::map<std::string, double> values;
};

Geometry<geometry_msgs::PoseStamped> pose() {
  Geometry<geometry_msgs::PoseStamped> g{MessageType::kPoseStamped, {}, {}};
  g.message.pose.position.x = 1.5;
  g.message.pose.position.y = 2.5;
  g.message.pose.position.z = 3.5;
  g.message.pose.orientation.x = 4.5;
  g.message.pose.orientation.y = 5.5;
  g.message.pose.orientation.z = 6.5;
  g.message.pose.orientation.w = 7.5;
  g.values = {{"position.x", 1.5},    {"position.y", 2.5},    {"position.z", 3.5},
              {"orientation.x", 4.5}, {"orientation.y", 5.5}, {"orientation.z", 6.5},
              {"orientation.w", 7.5}};
  return g;
}

Geometry<geometry_msgs::PointStamped> point() {
  Geometry<geometry_msgs::PointStamped> g{MessageType::kPointStamped, {}, {}};
  g.message.point.x = 11.0;
  g.message.point.y = 12.0;
  g.message.point.z = 13.0;
  g.values = {{"point.x", 11.0}, {"point.y", 12.0}, {"point.z", 13.0}};
  return g;
}

Geometry<geometry_msgs::TwistStamped> twist() {
  Geometry<geometry_msgs::TwistStamped> g{MessageType::kTwistStamped, {}, {}};
  g.message.twist.linear.x = 21.0;
  g.message.twist.linear.y = 22.0;
  g.message.twist.linear.z = 23.0;
  g.message.twist.angular.x = 24.0;
  g.message.twist.angular.y = 25.0;
  g.message.twist.angular.z = 26.0;
  g.values = {{"linear.x", 21.0},  {"linear.y", 22.0},  {"linear.z", 23.0},
              {"angular.x", 24.0}, {"angular.y", 25.0}, {"angular.z", 26.0}};
  return g;
}

// a spec of one source of `type` with `fields` (a YAML flow list; "" = the key left out)
DataSpecResult spec_with(MessageType type, const std::string& fields) {
  std::string source = std::string("{topic: /g, type: ") + message_type_name(type);
  if (!fields.empty())
    source += ", fields: " + fields;
  return parse_data_spec("observation:\n  - " + source +
                         "}\naction: {topic: /a, type: std_msgs/Float64MultiArray}\n");
}

// What the data spec accepts for `field` and what the composer then extracts: every selected
// value is named like a component of the message and has that component's value.
template <typename Message>
void check_field(const Geometry<Message>& g, const std::string& field, bool expect_ok) {
  SCOPED_TRACE(std::string(message_type_name(g.type)) + " field '" + field + "'");
  const DataSpecResult parsed = spec_with(g.type, "['" + field + "']");
  ASSERT_EQ(parsed.ok, expect_ok) << parsed.error;
  if (!parsed.ok)
    return;
  const std::vector<std::string> names = value_names(parsed.spec.observation[0]);
  ObservationComposer composer(parsed.spec);
  ASSERT_EQ(composer.source_dimension(0), static_cast<int>(names.size()));
  ASSERT_FALSE(names.empty());
  std::vector<double> out(names.size(), -1.0);
  ASSERT_EQ(composer.extract(0, g.message, out.data()), ValueStatus::kOk);
  for (std::size_t k = 0; k < names.size(); ++k) {
    ASSERT_EQ(g.values.count(names[k]), 1u) << names[k];
    EXPECT_EQ(out[k], g.values.at(names[k])) << names[k];
    // a group selects its components, a component itself
    EXPECT_TRUE(names[k] == field || names[k].rfind(field + ".", 0) == 0) << names[k];
  }
}

template <typename Message>
void check_type(const Geometry<Message>& g) {
  SCOPED_TRACE(message_type_name(g.type));
  std::set<std::string> groups;
  for (const auto& [name, value] : g.values)
    groups.insert(name.substr(0, name.find('.')));

  // every name the data spec accepts, the composer extracts; the others are refused
  const std::vector<std::string> candidates_groups = {
      "position", "orientation", "point", "linear", "angular", "pose", "twist", "x", ""};
  const std::vector<std::string> suffixes = {"", ".x", ".y", ".z", ".w", ".q", "x"};
  for (const std::string& group : candidates_groups) {
    for (const std::string& suffix : suffixes) {
      const std::string field = group + suffix;
      const bool known = suffix.empty() ? groups.count(group) > 0 : g.values.count(field) > 0;
      check_field(g, field, known);
    }
  }

  // every component the composer has a code for is a name the spec accepts, with its value
  const std::vector<GeometryFieldName> table = geometry_fields(g.type);
  std::set<std::string> table_names;
  for (std::size_t code = 0; code < table.size(); ++code) {
    const GeometryFieldName& component = table[code];
    table_names.insert(component.name);
    EXPECT_EQ(geometry_field_code(g.type, component.name), static_cast<int>(code));
    EXPECT_EQ(component.name.rfind(component.group + ".", 0), 0u) << component.name;
    check_field(g, component.name, true);
  }
  std::set<std::string> expected_names;
  for (const auto& [name, value] : g.values)
    expected_names.insert(name);
  EXPECT_EQ(table_names, expected_names);
  EXPECT_EQ(table_names.size(), table.size()) << "a component twice";

  // the default selects every component, in code order
  const DataSpecResult defaults = spec_with(g.type, "");
  ASSERT_TRUE(defaults.ok) << defaults.error;
  const std::vector<std::string> names = value_names(defaults.spec.observation[0]);
  ASSERT_EQ(names.size(), table.size());
  for (std::size_t code = 0; code < table.size(); ++code)
    EXPECT_EQ(names[code], table[code].name);
  EXPECT_EQ(defaults.spec.observation[0].fields, geometry_groups(g.type));

  // a group's components are next to each other: each group starts once
  const std::vector<std::string> ordered = geometry_groups(g.type);
  EXPECT_EQ(std::set<std::string>(ordered.begin(), ordered.end()), groups);
  EXPECT_EQ(ordered.size(), groups.size());
}

TEST(MessageFields, EveryNameTheSpecAcceptsTheComposerExtracts) {
  check_type(pose());
  check_type(point());
  check_type(twist());
}

// every MessageType reads its values as an array, as a JointState or through its table, and
// only the geometry types have a table
TEST(MessageFields, EveryGeometryTypeHasItsTable) {
  int types = 0;
  for (int i = 0;; ++i) {
    const auto type = static_cast<MessageType>(i);
    if (std::string(message_type_name(type)) == "unknown")
      break;
    ++types;
    SCOPED_TRACE(message_type_name(type));
    const bool array = visit_message_type(
        type, [](auto tag) { return kIsArrayMessage<typename decltype(tag)::type>; });
    const bool joints = type == MessageType::kJointState;
    const bool geometry = type == MessageType::kPoseStamped || type == MessageType::kPointStamped ||
                          type == MessageType::kTwistStamped;
    EXPECT_TRUE(array || joints || !geometry_fields(type).empty());
    EXPECT_EQ(is_geometry_type(type), geometry);
    EXPECT_EQ(geometry_fields(type).empty(), !geometry);
  }
  EXPECT_EQ(types, 7) << "a new MessageType: add it to this test's lists";
}

// codes of names that are not components
TEST(MessageFields, OnlyComponentsHaveCodes) {
  EXPECT_EQ(geometry_field_code(MessageType::kPoseStamped, "orientation.w"), 6);
  EXPECT_EQ(geometry_field_code(MessageType::kPoseStamped, "position"), -1);
  EXPECT_EQ(geometry_field_code(MessageType::kPoseStamped, "point.x"), -1);
  EXPECT_EQ(geometry_field_code(MessageType::kTwistStamped, "angular.z"), 5);
  EXPECT_EQ(geometry_field_code(MessageType::kJointState, "hinge.position"), -1);
  EXPECT_EQ(geometry_field_code(MessageType::kObservation, "data[0]"), -1);
}

}  // namespace
}  // namespace adr_imitation::ingest
