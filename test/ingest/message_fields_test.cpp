// The geometry component table (message_fields.h): every name the data spec accepts in a
// geometry source's `fields` the composer extracts, with that field's value (written out here,
// apart from the table), in both orientation forms; every component the composer has a code for
// the data spec accepts; and every component a command type's action accepts the action extractor
// reads.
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

// One geometry type: a message whose every component has its own value, those values by the
// name a data spec gives them (the yaw components written out from the yaw the quaternion was
// made from), and the value names of the default `fields` (every group) in each orientation
// form (yaw_defaults empty: the type has no orientation).
template <typename Message>
struct Geometry {
  MessageType type;
  Message message;  // a tf source: the looked-up transform
  std::map<std::string, double> values;
  std::vector<std::string> quaternion_defaults, yaw_defaults;
};

const std::vector<std::string> kXyz = {"x", "y", "z"};

// "<group>.x", "<group>.y", "<group>.z" (or the given axes)
std::vector<std::string> names_of(const std::string& group,
                                  const std::vector<std::string>& axes = kXyz) {
  std::vector<std::string> out;
  for (const std::string& axis : axes)
    out.push_back(group + "." + axis);
  return out;
}

std::vector<std::string> concat(std::initializer_list<std::vector<std::string>> parts) {
  std::vector<std::string> out;
  for (const auto& part : parts)
    out.insert(out.end(), part.begin(), part.end());
  return out;
}

const std::vector<std::string> kQuaternionAxes = {"x", "y", "z", "w"};
const std::vector<std::string> kYawAxes = {"sin_yaw", "cos_yaw"};

// A pose with roll 0.3, pitch 0.2, yaw 0.7 (ZYX): its heading is the yaw, whatever the roll
// and pitch.
Geometry<geometry_msgs::PoseStamped> pose() {
  Geometry<geometry_msgs::PoseStamped> g{MessageType::kPoseStamped, {}, {}, {}, {}};
  g.message.pose.position.x = 1.5;
  g.message.pose.position.y = 2.5;
  g.message.pose.position.z = 3.5;
  g.message.pose.orientation.x = 0.10582853428747291;
  g.message.pose.orientation.y = 0.14371374164799117;
  g.message.pose.orientation.z = 0.32333918401776668;
  g.message.pose.orientation.w = 0.92929998056108043;
  g.values = {{"position.x", 1.5},
              {"position.y", 2.5},
              {"position.z", 3.5},
              {"orientation.x", 0.10582853428747291},
              {"orientation.y", 0.14371374164799117},
              {"orientation.z", 0.32333918401776668},
              {"orientation.w", 0.92929998056108043},
              {"orientation.sin_yaw", 0.64421768723769102},  // sin(0.7)
              {"orientation.cos_yaw", 0.7648421872844885}};  // cos(0.7)
  g.quaternion_defaults = concat({names_of("position"), names_of("orientation", kQuaternionAxes)});
  g.yaw_defaults = concat({names_of("position"), names_of("orientation", kYawAxes)});
  return g;
}

Geometry<geometry_msgs::PointStamped> point() {
  Geometry<geometry_msgs::PointStamped> g{MessageType::kPointStamped, {}, {}, {}, {}};
  g.message.point.x = 11.0;
  g.message.point.y = 12.0;
  g.message.point.z = 13.0;
  g.values = {{"point.x", 11.0}, {"point.y", 12.0}, {"point.z", 13.0}};
  g.quaternion_defaults = names_of("point");
  return g;
}

Geometry<geometry_msgs::TwistStamped> twist_stamped() {
  Geometry<geometry_msgs::TwistStamped> g{MessageType::kTwistStamped, {}, {}, {}, {}};
  g.message.twist.linear.x = 21.0;
  g.message.twist.linear.y = 22.0;
  g.message.twist.linear.z = 23.0;
  g.message.twist.angular.x = 24.0;
  g.message.twist.angular.y = 25.0;
  g.message.twist.angular.z = 26.0;
  g.values = {{"linear.x", 21.0},  {"linear.y", 22.0},  {"linear.z", 23.0},
              {"angular.x", 24.0}, {"angular.y", 25.0}, {"angular.z", 26.0}};
  g.quaternion_defaults = concat({names_of("linear"), names_of("angular")});
  return g;
}

Geometry<geometry_msgs::Twist> twist() {
  Geometry<geometry_msgs::Twist> g{MessageType::kTwist, {}, {}, {}, {}};
  g.message.linear.x = 31.0;
  g.message.linear.y = 32.0;
  g.message.linear.z = 33.0;
  g.message.angular.x = 34.0;
  g.message.angular.y = 35.0;
  g.message.angular.z = 36.0;
  g.values = {{"linear.x", 31.0},  {"linear.y", 32.0},  {"linear.z", 33.0},
              {"angular.x", 34.0}, {"angular.y", 35.0}, {"angular.z", 36.0}};
  g.quaternion_defaults = concat({names_of("linear"), names_of("angular")});
  return g;
}

Geometry<geometry_msgs::WrenchStamped> wrench() {
  Geometry<geometry_msgs::WrenchStamped> g{MessageType::kWrenchStamped, {}, {}, {}, {}};
  g.message.wrench.force.x = 41.0;
  g.message.wrench.force.y = 42.0;
  g.message.wrench.force.z = 43.0;
  g.message.wrench.torque.x = 44.0;
  g.message.wrench.torque.y = 45.0;
  g.message.wrench.torque.z = 46.0;
  g.values = {{"force.x", 41.0},  {"force.y", 42.0},  {"force.z", 43.0},
              {"torque.x", 44.0}, {"torque.y", 45.0}, {"torque.z", 46.0}};
  g.quaternion_defaults = concat({names_of("force"), names_of("torque")});
  return g;
}

// roll 0.1, pitch -0.15, yaw -2.5: a heading in the third quadrant
Geometry<nav_msgs::Odometry> odometry() {
  Geometry<nav_msgs::Odometry> g{MessageType::kOdometry, {}, {}, {}, {}};
  g.message.pose.pose.position.x = 51.0;
  g.message.pose.pose.position.y = 52.0;
  g.message.pose.pose.position.z = 53.0;
  g.message.pose.pose.orientation.x = -0.055303027561685168;
  g.message.pose.pose.orientation.y = -0.070893614776711272;
  g.message.pose.pose.orientation.z = -0.94395334288663402;
  g.message.pose.pose.orientation.w = 0.31759684661462173;
  g.message.twist.twist.linear.x = 54.0;
  g.message.twist.twist.linear.y = 55.0;
  g.message.twist.twist.linear.z = 56.0;
  g.message.twist.twist.angular.x = 57.0;
  g.message.twist.twist.angular.y = 58.0;
  g.message.twist.twist.angular.z = 59.0;
  // covariances are not components
  g.message.pose.covariance.fill(-1.0);
  g.message.twist.covariance.fill(-2.0);
  g.values = {{"position.x", 51.0},
              {"position.y", 52.0},
              {"position.z", 53.0},
              {"orientation.x", -0.055303027561685168},
              {"orientation.y", -0.070893614776711272},
              {"orientation.z", -0.94395334288663402},
              {"orientation.w", 0.31759684661462173},
              {"orientation.sin_yaw", -0.59847214410395655},  // sin(-2.5)
              {"orientation.cos_yaw", -0.8011436155469337},   // cos(-2.5)
              {"linear.x", 54.0},
              {"linear.y", 55.0},
              {"linear.z", 56.0},
              {"angular.x", 57.0},
              {"angular.y", 58.0},
              {"angular.z", 59.0}};
  g.quaternion_defaults = concat({names_of("position"), names_of("orientation", kQuaternionAxes),
                                  names_of("linear"), names_of("angular")});
  g.yaw_defaults = concat({names_of("position"), names_of("orientation", kYawAxes),
                           names_of("linear"), names_of("angular")});
  return g;
}

// roll -0.2, pitch 0.25, yaw 3.0: a heading just short of pi
Geometry<sensor_msgs::Imu> imu() {
  Geometry<sensor_msgs::Imu> g{MessageType::kImu, {}, {}, {}, {}};
  g.message.orientation.x = -0.13074796435222069;
  g.message.orientation.y = -0.090031267517677621;
  g.message.orientation.z = 0.98564820526768715;
  g.message.orientation.w = 0.057419126948239002;
  g.message.angular_velocity.x = 61.0;
  g.message.angular_velocity.y = 62.0;
  g.message.angular_velocity.z = 63.0;
  g.message.linear_acceleration.x = 64.0;
  g.message.linear_acceleration.y = 65.0;
  g.message.linear_acceleration.z = 66.0;
  g.message.orientation_covariance.fill(-1.0);
  g.message.angular_velocity_covariance.fill(-2.0);
  g.message.linear_acceleration_covariance.fill(-3.0);
  g.values = {{"orientation.x", -0.13074796435222069},
              {"orientation.y", -0.090031267517677621},
              {"orientation.z", 0.98564820526768715},
              {"orientation.w", 0.057419126948239002},
              {"orientation.sin_yaw", 0.14112000805986721},   // sin(3.0)
              {"orientation.cos_yaw", -0.98999249660044542},  // cos(3.0)
              {"angular_velocity.x", 61.0},
              {"angular_velocity.y", 62.0},
              {"angular_velocity.z", 63.0},
              {"linear_acceleration.x", 64.0},
              {"linear_acceleration.y", 65.0},
              {"linear_acceleration.z", 66.0}};
  g.quaternion_defaults = concat({names_of("orientation", kQuaternionAxes),
                                  names_of("angular_velocity"), names_of("linear_acceleration")});
  g.yaw_defaults = concat({names_of("orientation", kYawAxes), names_of("angular_velocity"),
                           names_of("linear_acceleration")});
  return g;
}

// a tf source's looked-up transform: yaw 1.2 about z
Geometry<geometry_msgs::TransformStamped> transform() {
  Geometry<geometry_msgs::TransformStamped> g{MessageType::kTfMessage, {}, {}, {}, {}};
  g.message.transform.translation.x = 71.0;
  g.message.transform.translation.y = 72.0;
  g.message.transform.translation.z = 73.0;
  g.message.transform.rotation.x = 0.0;
  g.message.transform.rotation.y = 0.0;
  g.message.transform.rotation.z = 0.56464247339503537;
  g.message.transform.rotation.w = 0.82533561490967833;
  g.values = {{"translation.x", 71.0},
              {"translation.y", 72.0},
              {"translation.z", 73.0},
              {"rotation.x", 0.0},
              {"rotation.y", 0.0},
              {"rotation.z", 0.56464247339503537},
              {"rotation.w", 0.82533561490967833},
              {"rotation.sin_yaw", 0.93203908596722629},   // sin(1.2)
              {"rotation.cos_yaw", 0.36235775447667362}};  // cos(1.2)
  g.quaternion_defaults = concat({names_of("translation"), names_of("rotation", kQuaternionAxes)});
  g.yaw_defaults = concat({names_of("translation"), names_of("rotation", kYawAxes)});
  return g;
}

// a spec of one source of `type` with `fields` (a YAML flow list; "" = the key left out) and
// `orientation` ("" = the key left out)
DataSpecResult spec_with(MessageType type, const std::string& fields,
                         const std::string& orientation = "") {
  std::string source = std::string("{topic: /g, type: ") + message_type_name(type);
  if (type == MessageType::kTfMessage)
    source += ", target_frame: odom, source_frame: base_link";
  if (!fields.empty())
    source += ", fields: " + fields;
  if (!orientation.empty())
    source += ", orientation: " + orientation;
  return parse_data_spec("observation:\n  - " + source +
                         "}\naction: {topic: /a, type: std_msgs/Float64MultiArray}\n");
}

// the yaw components are computed (sin and cos of a rounded quaternion's heading); the others
// are copied
void expect_value(double actual, double expected, const std::string& name) {
  if (name.size() > 4 && name.compare(name.size() - 4, 4, "_yaw") == 0)
    EXPECT_NEAR(actual, expected, 1e-15) << name;
  else
    EXPECT_EQ(actual, expected) << name;
}

// What the data spec accepts for `field` and what the composer then extracts: every selected
// value is named like a component of the message and has that component's value.
template <typename Message>
void check_field(const Geometry<Message>& g, const std::string& field, bool expect_ok,
                 const std::string& orientation) {
  SCOPED_TRACE(std::string(message_type_name(g.type)) + " field '" + field + "' orientation '" +
               orientation + "'");
  const DataSpecResult parsed = spec_with(g.type, "['" + field + "']", orientation);
  ASSERT_EQ(parsed.ok, expect_ok) << parsed.error;
  if (!parsed.ok) {
    EXPECT_EQ(parsed.error.rfind("data spec: observation[0].fields[0]: unknown field '" + field +
                                     "' of " + message_type_name(g.type) + " (",
                                 0),
              0u)
        << parsed.error;
    return;
  }
  const std::vector<std::string> names = value_names(parsed.spec.observation[0]);
  ObservationComposer composer(parsed.spec);
  ASSERT_EQ(composer.source_dimension(0), static_cast<int>(names.size()));
  ASSERT_FALSE(names.empty());
  std::vector<double> out(names.size(), -1.0);
  ASSERT_EQ(composer.extract(0, g.message, out.data()), ValueStatus::kOk);
  for (std::size_t k = 0; k < names.size(); ++k) {
    ASSERT_EQ(g.values.count(names[k]), 1u) << names[k];
    expect_value(out[k], g.values.at(names[k]), names[k]);
    // a group selects its components, a component itself
    EXPECT_TRUE(names[k] == field || names[k].rfind(field + ".", 0) == 0) << names[k];
  }
}

// the value names of the default fields in one orientation form ("" = the key left out)
template <typename Message>
void check_defaults(const Geometry<Message>& g, const std::string& orientation,
                    const std::vector<std::string>& expected) {
  SCOPED_TRACE("defaults, orientation '" + orientation + "'");
  const DataSpecResult defaults = spec_with(g.type, "", orientation);
  ASSERT_TRUE(defaults.ok) << defaults.error;
  EXPECT_EQ(value_names(defaults.spec.observation[0]), expected);
  EXPECT_EQ(defaults.spec.observation[0].fields, geometry_groups(g.type));
  // the composer extracts them with their values
  ObservationComposer composer(defaults.spec);
  std::vector<double> out(expected.size(), -1.0);
  ASSERT_EQ(composer.source_dimension(0), static_cast<int>(expected.size()));
  ASSERT_EQ(composer.extract(0, g.message, out.data()), ValueStatus::kOk);
  for (std::size_t k = 0; k < expected.size(); ++k)
    expect_value(out[k], g.values.at(expected[k]), expected[k]);
}

template <typename Message>
void check_type(const Geometry<Message>& g) {
  SCOPED_TRACE(message_type_name(g.type));
  std::set<std::string> groups;
  for (const auto& [name, value] : g.values)
    groups.insert(name.substr(0, name.find('.')));
  const bool has_orientation = !g.yaw_defaults.empty();

  // every name the data spec accepts, the composer extracts; the others are refused; in each
  // orientation form the type has
  const std::vector<std::string> candidate_groups = {"position",
                                                     "orientation",
                                                     "point",
                                                     "linear",
                                                     "angular",
                                                     "force",
                                                     "torque",
                                                     "wrench",
                                                     "angular_velocity",
                                                     "linear_acceleration",
                                                     "translation",
                                                     "rotation",
                                                     "pose",
                                                     "twist",
                                                     "transform",
                                                     "x",
                                                     "orientation_yaw",
                                                     ""};
  const std::vector<std::string> suffixes = {"",         ".x",       ".y",   ".z", ".w",
                                             ".sin_yaw", ".cos_yaw", ".yaw", ".q", "x"};
  std::vector<std::string> forms = {""};
  if (has_orientation)
    forms = {"", "quaternion", "yaw"};
  for (const std::string& form : forms) {
    for (const std::string& group : candidate_groups) {
      for (const std::string& suffix : suffixes) {
        const std::string field = group + suffix;
        const bool known = suffix.empty() ? groups.count(group) > 0 : g.values.count(field) > 0;
        check_field(g, field, known, form);
      }
    }
  }
  // a type without an orientation takes no orientation key
  if (!has_orientation) {
    const DataSpecResult refused = spec_with(g.type, "", "yaw");
    EXPECT_EQ(refused.error,
              "data spec: observation[0].orientation: only for types with an orientation "
              "(PoseStamped, Odometry, Imu, TFMessage)");
  }

  // every component the composer has a code for is a name the spec accepts, with its value
  const std::vector<GeometryFieldName> table = geometry_fields(g.type);
  std::set<std::string> table_names;
  for (std::size_t code = 0; code < table.size(); ++code) {
    const GeometryFieldName& component = table[code];
    table_names.insert(component.name);
    EXPECT_EQ(geometry_field_code(g.type, component.name), static_cast<int>(code));
    EXPECT_EQ(component.name.rfind(component.group + ".", 0), 0u) << component.name;
    // the vector components can be written in a command; a quaternion's never (no command
    // type has one), its yaw form is derived
    const bool yaw = component.form == ComponentForm::kYaw;
    const bool quaternion = component.form == ComponentForm::kQuaternion;
    EXPECT_EQ(yaw, component.name.size() > 4 &&
                       component.name.compare(component.name.size() - 4, 4, "_yaw") == 0)
        << component.name;
    EXPECT_EQ(component.writable, !yaw && !quaternion) << component.name;
    check_field(g, component.name, true, "");
  }
  std::set<std::string> expected_names;
  for (const auto& [name, value] : g.values)
    expected_names.insert(name);
  EXPECT_EQ(table_names, expected_names);
  EXPECT_EQ(table_names.size(), table.size()) << "a component twice";

  // the default selects every group, its components in code order, in the orientation form
  check_defaults(g, "", g.quaternion_defaults);
  if (has_orientation) {
    check_defaults(g, "quaternion", g.quaternion_defaults);
    check_defaults(g, "yaw", g.yaw_defaults);
  }
  // the groups in code order, as the defaults list them
  std::vector<std::string> expected_groups;
  for (const std::string& name : g.quaternion_defaults) {
    const std::string group = name.substr(0, name.find('.'));
    if (expected_groups.empty() || expected_groups.back() != group)
      expected_groups.push_back(group);
  }
  EXPECT_EQ(geometry_groups(g.type), expected_groups);
  EXPECT_EQ(std::set<std::string>(expected_groups.begin(), expected_groups.end()), groups);
}

TEST(MessageFields, EveryNameTheSpecAcceptsTheComposerExtracts) {
  check_type(pose());
  check_type(point());
  check_type(twist_stamped());
  check_type(twist());
  check_type(wrench());
  check_type(odometry());
  check_type(imu());
  check_type(transform());
}

// A command type as the action: every name the spec accepts in action.fields the action
// extractor reads, with its value; the yaw form exists only for observations.
template <typename Message>
void check_command(const Geometry<Message>& g) {
  SCOPED_TRACE(std::string("action ") + message_type_name(g.type));
  for (const std::string field :
       {"linear", "angular", "force", "torque", "linear.x", "angular.z", "force.y", "torque.x",
        "orientation", "orientation.sin_yaw", "position", "linear.w", "x"}) {
    SCOPED_TRACE(field);
    const bool known =
        g.values.count(field) > 0 || g.values.count(std::string(field) + ".x") > 0;  // a group
    const DataSpecResult parsed = parse_data_spec(
        std::string("observation:\n  - {topic: /o, type: adr_imitation/Observation}\n"
                    "action: {topic: /a, type: ") +
        message_type_name(g.type) + ", fields: ['" + field + "']}\n");
    ASSERT_EQ(parsed.ok, known) << parsed.error;
    if (!known) {
      EXPECT_EQ(parsed.error.rfind(std::string("data spec: action.fields[0]: unknown field '") +
                                       field + "' of " + message_type_name(g.type) + " (",
                                   0),
                0u)
          << parsed.error;
      continue;
    }
    const std::vector<std::string> names = action_value_names(parsed.spec.action);
    ActionExtractor extractor(parsed.spec.action);
    ASSERT_EQ(extractor.dimension(), static_cast<int>(names.size()));
    std::vector<double> out(names.size(), -1.0);
    ASSERT_EQ(extractor.extract(g.message, out.data()), ValueStatus::kOk);
    for (std::size_t k = 0; k < names.size(); ++k) {
      ASSERT_EQ(g.values.count(names[k]), 1u) << names[k];
      EXPECT_EQ(out[k], g.values.at(names[k])) << names[k];
    }
  }
  // the default: every component, in code order
  const DataSpecResult defaults =
      parse_data_spec(std::string("observation:\n  - {topic: /o, type: adr_imitation/Observation}\n"
                                  "action: {topic: /a, type: ") +
                      message_type_name(g.type) + "}\n");
  ASSERT_TRUE(defaults.ok) << defaults.error;
  EXPECT_EQ(action_value_names(defaults.spec.action), g.quaternion_defaults);
}

TEST(MessageFields, EveryNameACommandAcceptsTheActionExtractorReads) {
  check_command(twist());
  check_command(twist_stamped());
  check_command(wrench());
}

// every MessageType reads its values as an array, as a JointState, a LaserScan, a Joy or a
// JointTrajectory does, or through its table, and only the geometry types have a table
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
    const bool own_reader = type == MessageType::kJointState || type == MessageType::kLaserScan ||
                            type == MessageType::kJoy || type == MessageType::kJointTrajectory;
    const bool geometry = type == MessageType::kPoseStamped || type == MessageType::kPointStamped ||
                          type == MessageType::kTwistStamped || type == MessageType::kTwist ||
                          type == MessageType::kWrenchStamped || type == MessageType::kOdometry ||
                          type == MessageType::kImu || type == MessageType::kTfMessage;
    EXPECT_TRUE(array || own_reader || !geometry_fields(type).empty());
    EXPECT_EQ(is_geometry_type(type), geometry);
    EXPECT_EQ(geometry_fields(type).empty(), !geometry);
    EXPECT_FALSE(array && own_reader);
  }
  EXPECT_EQ(types, 15) << "a new MessageType: add it to this test's lists";
}

// codes of names that are not components
TEST(MessageFields, OnlyComponentsHaveCodes) {
  EXPECT_EQ(geometry_field_code(MessageType::kPoseStamped, "orientation.w"), 6);
  EXPECT_EQ(geometry_field_code(MessageType::kPoseStamped, "orientation.sin_yaw"), 7);
  EXPECT_EQ(geometry_field_code(MessageType::kPoseStamped, "orientation.cos_yaw"), 8);
  EXPECT_EQ(geometry_field_code(MessageType::kPoseStamped, "position"), -1);
  EXPECT_EQ(geometry_field_code(MessageType::kPoseStamped, "orientation.yaw"), -1);
  EXPECT_EQ(geometry_field_code(MessageType::kPoseStamped, "point.x"), -1);
  EXPECT_EQ(geometry_field_code(MessageType::kTwistStamped, "angular.z"), 5);
  EXPECT_EQ(geometry_field_code(MessageType::kTwist, "angular.z"), 5);
  EXPECT_EQ(geometry_field_code(MessageType::kWrenchStamped, "torque.x"), 3);
  EXPECT_EQ(geometry_field_code(MessageType::kOdometry, "linear.x"), 9);
  EXPECT_EQ(geometry_field_code(MessageType::kOdometry, "angular.z"), 14);
  EXPECT_EQ(geometry_field_code(MessageType::kImu, "linear_acceleration.z"), 11);
  EXPECT_EQ(geometry_field_code(MessageType::kTfMessage, "rotation.cos_yaw"), 8);
  EXPECT_EQ(geometry_field_code(MessageType::kJointState, "hinge.position"), -1);
  EXPECT_EQ(geometry_field_code(MessageType::kLaserScan, "range[0]"), -1);
  EXPECT_EQ(geometry_field_code(MessageType::kObservation, "data[0]"), -1);
}

}  // namespace
}  // namespace adr_imitation::ingest
