// The data spec: how recorded topics become observation and action vectors, how they are
// paired in time, where episodes end and where rewards come from. Parsed from YAML (see
// config/data_spec_template.yaml, the manual), stored verbatim in the model file so that the
// policy server composes observations exactly as training did.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace adr_imitation::core {
enum class Source : std::uint8_t;  // core/dataset.h
}  // namespace adr_imitation::core

namespace adr_imitation::ingest {

/// Message types an observation source or the action may have (which role takes which:
/// observation_types(), action_types()).
enum class MessageType {
  kJointState,         ///< sensor_msgs/JointState
  kObservation,        ///< adr_imitation/Observation
  kFloat64MultiArray,  ///< std_msgs/Float64MultiArray
  kPoseStamped,        ///< geometry_msgs/PoseStamped
  kPointStamped,       ///< geometry_msgs/PointStamped
  kTwistStamped,       ///< geometry_msgs/TwistStamped
  kAction,             ///< adr_imitation/Action
  kOdometry,           ///< nav_msgs/Odometry
  kImu,                ///< sensor_msgs/Imu
  kLaserScan,          ///< sensor_msgs/LaserScan
  kWrenchStamped,      ///< geometry_msgs/WrenchStamped
  kTwist,              ///< geometry_msgs/Twist (no header: placed at its receive time)
  kJoy,                ///< sensor_msgs/Joy
  kTfMessage,          ///< tf2_msgs/TFMessage: one transform of the tf tree (/tf, /tf_static)
  kJointTrajectory,    ///< trajectory_msgs/JointTrajectory (action only; its first point)
};

/// The types an observation source may have, in the order the manual lists them.
const std::vector<MessageType>& observation_types();
/// The types the action may have (the training label; the server publishes output_type()).
const std::vector<MessageType>& action_types();
/// The types the server can publish as its command (every action type but sensor_msgs/Joy).
const std::vector<MessageType>& command_types();

/// The ROS type name ("sensor_msgs/JointState", ...).
const char* message_type_name(MessageType type);
/// Parses a ROS type name of message_type_name(); false when unsupported.
bool parse_message_type(const std::string& name, MessageType* type);
/// True for the types that carry a std_msgs/Header.
bool has_header(MessageType type);

/// Which time a message is placed at.
enum class StampSource {
  kHeader,           ///< header.stamp (default for types with a header)
  kReceive,          ///< the time the bag (or the live subscriber) received it
  kObservationStamp  ///< adr_imitation/Action only: the stamp of the observation it answers
};

const char* stamp_source_name(StampSource source);

/// How a source gives an orientation (a quaternion group: "orientation", "rotation").
enum class OrientationForm : unsigned char {
  kQuaternion,  ///< x, y, z, w (the default)
  kYaw,         ///< sin(yaw), cos(yaw): the heading of a planar robot, continuous at +-pi
};

/// One observation source: a topic whose chosen values form a contiguous slice of the vector.
struct ObservationSource {
  std::string topic;
  MessageType type = MessageType::kObservation;
  /// JointState: joint names (in this order); required.
  std::vector<std::string> joints;
  /// JointState: any of "position", "velocity", "effort" (default position, velocity),
  /// emitted field-major (all positions, then all velocities, ...).
  /// Component types (Pose, Point, Twist, Odometry, Imu, Wrench, tf): components, e.g.
  /// "position", "orientation", "position.x", "point", "linear", "angular.z", "force"
  /// (default: every group of the type).
  std::vector<std::string> fields;
  /// Observation / Float64MultiArray: indices into data to keep (empty = all of it).
  std::vector<int> indices;
  /// Observation / Float64MultiArray without indices: expected length; LaserScan: expected
  /// number of rays; 0 = fixed by the first message (a later change of length is then an error
  /// for an array, "dimension changed mid-bag", and a wrong_dimension drop for a scan).
  int dim = 0;
  /// Quaternion groups as x, y, z, w or as sin(yaw), cos(yaw).
  OrientationForm orientation = OrientationForm::kQuaternion;
  /// LaserScan: reduce the rays to this many sectors, each the minimum of its rays (0 = every
  /// ray). Ranges follow REP 117 (see docs/own_robot.md): -inf (closer than range_min) reads
  /// as range_min, +inf (nothing within range_max) as range_max, NaN rays are ignored within a
  /// sector, and a ray or sector that is only NaN makes the message non-finite.
  int sectors = 0;
  /// Joy: the axes and buttons to keep, by index (both empty = every axis, then every button,
  /// the counts fixed by the first message).
  std::vector<int> axes, buttons;
  /// tf2_msgs/TFMessage: the transform that takes points in `source_frame` to `target_frame`
  /// (tf2's lookupTransform(target_frame, source_frame, time)), at the action's time in
  /// training and at the trigger's stamp in the server; the topic is /tf, /tf_static is read
  /// with it.
  std::string target_frame, source_frame;
  StampSource stamp = StampSource::kHeader;
  double time_offset = 0.0;  ///< seconds added to the message time before pairing

  /// Number of values this source contributes, or 0 when it is only known from the first
  /// message (array types without `dim` and `indices`).
  int declared_dimension() const;
};

/// Names of the values a source contributes, in order: "hinge.position", "position.x",
/// "data[3]"; for array sources without `indices` "data[0]".."data[dim-1]" (empty when dim is
/// 0, i.e. only known from the first message).
std::vector<std::string> value_names(const ObservationSource& source);

/// The action topic: the training label and, as output_type(), what the server publishes on its
/// command topic.
struct ActionSource {
  std::string topic;
  MessageType type = MessageType::kAction;  ///< one of action_types()
  std::vector<int> indices;                 ///< array types: entries of data to keep (empty = all)
  int dim = 0;  ///< array types: expected length; 0 = fixed by the first message
  /// Twist / TwistStamped / WrenchStamped: the components ("linear.x", "angular", ...; default
  /// every one); JointState: position, velocity and/or effort (default position);
  /// JointTrajectory: positions, velocities, accelerations and/or effort of the first point
  /// (default positions). Components not selected are published as 0.
  std::vector<std::string> fields;
  /// JointState / JointTrajectory: the joints, in this order (required).
  std::vector<std::string> joints;
  /// JointTrajectory output: the point's time_from_start, seconds (> 0).
  double time_from_start = 0.1;
  /// Joy: the axes making the action (required) and a factor for each (default 1): a
  /// teleoperator's stick deflection as the command it produced.
  std::vector<int> axes;
  std::vector<double> scale;
  /// Joy: what the server publishes instead (`output: {type, fields, joints}`); an action of
  /// another type is published as its own type. kFloat64MultiArray when not given.
  MessageType output = MessageType::kFloat64MultiArray;
  std::vector<std::string> output_fields, output_joints;

  /// The type the server publishes: `type`, or `output` for a Joy label.
  MessageType output_type() const { return type == MessageType::kJoy ? output : type; }
  /// What the server publishes, as an action of that type: this action, or for a Joy label its
  /// `output` (type, fields, joints; topic and time_from_start kept).
  ActionSource published() const;
  /// The number of values when the spec fixes it (0: fixed by the first message).
  int declared_dimension() const;
  /// Parsed default: kObservationStamp for adr_imitation/Action (it pairs with exactly the
  /// observation it answers), kReceive for Float64MultiArray.
  StampSource stamp = StampSource::kObservationStamp;
  double time_offset = 0.0;
};

/// Names of the action's values in order: "linear.x", "elbow.positions", "axes[1]",
/// "data[0]" (empty for an array without dim or indices: fixed by the first message).
std::vector<std::string> action_value_names(const ActionSource& action);

/// Where episodes end.
enum class EpisodeSplit {
  kPerBag,  ///< one episode per bag
  kTopic,   ///< a message on `topic` (any type; adr_imitation/EpisodeResult typically) ends one
  kTimeGap  ///< a gap between consecutive actions longer than `gap` seconds starts a new one
};

struct EpisodeSpec {
  EpisodeSplit split = EpisodeSplit::kPerBag;
  std::string topic;  ///< kTopic: the marker topic
  /// kTopic: where a marker is placed: its header stamp when its type has a header (the
  /// default: `rosbag record` receive times lag the stamps), or the bag's receive time.
  StampSource stamp = StampSource::kHeader;
  double gap = 1.0;    ///< kTimeGap: seconds
  int min_length = 1;  ///< episodes with fewer pairs are dropped (counted in the report)
  /// An interval between consecutive actions of one episode longer than `action_gap` times the
  /// bag's median action interval is a gap: actions are missing (a recorder's queue overflowed,
  /// a node stalled). Gaps are reported per episode with a warning.
  double action_gap = 1.5;
  /// Drop episodes that have a gap (missing actions, or actions without an observation within
  /// max_slop) instead of only warning; their pairs are counted as dropped_gap_episodes.
  bool drop_with_gaps = false;
};

/// What to do with several actions answering the same observation (every source's newest
/// message has the same stamp as for the previous action): a simulator in lockstep publishes an
/// unanswered observation again after its timeout, and a slow policy then answers every copy.
enum class RepeatedObservation {
  kFirstAnswer,  ///< pair only the first action (the one the simulator applied); the default
  kEveryAnswer   ///< pair every action (a controller running faster than its only sensor)
};

/// Where per-sample rewards come from (they enable BC-top-x%).
enum class RewardSource {
  kNone,
  kTopic,          ///< std_msgs/Float64 on `topic`: each reward is added to the newest pair at
                   ///< or before its (receive + offset) time
  kEpisodeReturn,  ///< adr_imitation/EpisodeResult on the episode topic: its episode_return is
                   ///< spread evenly over the episode's pairs (so the episode sums to it)
};

struct RewardSpec {
  RewardSource source = RewardSource::kNone;
  std::string topic;
  double time_offset = 0.0;
};

/// The whole spec.
struct DataSpec {
  std::vector<ObservationSource> observation;
  ActionSource action;
  double max_slop = 0.05;  ///< seconds an observation may be older than the action it pairs with
  /// How the bags are split into episodes (`episodes:`), those of a role with its own splitting
  /// below excepted.
  EpisodeSpec episodes;
  /// The demonstration bags' and the suboptimal bags' own splitting (`episodes.demonstrations`,
  /// `episodes.suboptimal`: the keys of `episodes`, each key not given taken from `episodes`);
  /// absent = `episodes`. For example demonstrations recorded one per bag without a marker
  /// (split per_bag) beside logs split at the marker topic.
  std::optional<EpisodeSpec> demonstration_episodes, suboptimal_episodes;
  RewardSpec reward;
  /// Share of actions whose pair may be dropped (slop, NaN, dimension, ...) before ingestion
  /// fails; per bag and overall.
  double max_dropped_fraction = 0.1;
  RepeatedObservation repeated_observation = RepeatedObservation::kFirstAnswer;
  /// Optional bag lists (the CLI and the retrain service add to them).
  std::vector<std::string> demonstration_bags;
  std::vector<std::string> suboptimal_bags;

  /// The splitting of the bags of `source`: its role's own, or `episodes`.
  const EpisodeSpec& episodes_of(core::Source source) const;
  /// True when the episodes of the bags of `source` have a return: reward.source is
  /// episode_return and they split at the marker topic (the returns are the markers').
  bool has_episode_returns(core::Source source) const;
  /// The key of the split of the bags of `source` in the YAML form: "episodes.demonstrations",
  /// "episodes.suboptimal" for a role with its own splitting, else "episodes".
  std::string episodes_key(core::Source source) const;
};

/// Outcome of parse_data_spec(): `ok`, or an error naming the key ("observation[1].joints:
/// must be a non-empty list of joint names").
struct DataSpecResult {
  bool ok = false;
  std::string error;
  DataSpec spec;
};

/// The name of a split in the YAML form: "per_bag", "topic", "time_gap".
const char* episode_split_name(EpisodeSplit split);

/// Parses a data spec from YAML text. Unknown keys are errors (typos must not be silently
/// ignored). Missing keys take the defaults of DataSpec. reward.source episode_return needs at
/// least one role splitting at the marker topic; the episodes of a role that does not have no
/// return (has_episode_returns()), and the dataset then has no rewards.
DataSpecResult parse_data_spec(const std::string& yaml_text);

/// Reads and parses a data-spec file; errors are prefixed with the path.
DataSpecResult load_data_spec(const std::string& path);

/// The spec re-emitted as YAML in normal form (every key explicit; a role's own splitting as
/// `episodes.demonstrations` / `episodes.suboptimal` only when it has one, so a spec without
/// one reads as it always did); parse_data_spec() of it gives the same spec. This is what the
/// model file stores.
std::string to_yaml(const DataSpec& spec);

/// The simulator's bags as written by `collect` (config/sim_topics.yaml): observation
/// /adr/observation (adr_imitation/Observation), action /adr/action (adr_imitation/Action),
/// episodes split at /adr/episode_result, rewards from its episode_return, slop 0.05 s.
DataSpec default_data_spec();

}  // namespace adr_imitation::ingest
