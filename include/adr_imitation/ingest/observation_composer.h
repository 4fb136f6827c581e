// Message -> vector conversion and the pairing rule of a data spec, shared by bag ingestion
// (training) and the policy server (live messages), so that both compose observations the same
// way.
//
// Live use (policy server):
//   ObservationComposer composer(spec);           // spec from Model::data_spec
//   // in each subscriber callback, for every source reading that topic:
//   for (int s : composer.sources_of_topic(topic)) composer.update(s, *msg, receive_time);
//   // on the action tick:
//   Eigen::VectorXd obs(composer.dimension());    // allocate once
//   PairStatus why = composer.compose(now_seconds, obs.data());
// extract()/update()/compose() never allocate once the dimensions are known (a JointState
// whose joint order changes is re-mapped by a linear search, still without allocation).
#pragma once

#include <geometry_msgs/TransformStamped.h>
#include <ros/time.h>
#include <std_msgs/Header.h>

#include <string>
#include <vector>

#include <Eigen/Core>

#include "adr_imitation/ingest/data_spec.h"
#include "adr_imitation/ingest/message_types.h"

namespace adr_imitation::ingest {

/// Outcome of turning one message into values.
enum class ValueStatus : unsigned char {
  kOk,
  kWrongDimension,  ///< a named joint or field is missing, or the array has the wrong length
  kNonFinite,       ///< a selected value is NaN or Inf
  kNoTransform,     ///< a tf source: the transform cannot be looked up at that time
};

/// Outcome of pairing an action time with the observation sources; also the reasons a pair is
/// dropped during ingestion (the report uses pair_status_name()).
enum class PairStatus : unsigned char {
  kOk,
  kBeforeFirstObservation,  ///< a source has no message at or before the action time
  kSlopExceeded,            ///< a source's newest message is older than max_slop
  kNonFinite,               ///< a value of the action or of a source's newest message is NaN/Inf
  kWrongDimension,          ///< the action or a source's newest message has the wrong size
  kNonMonotonic,            ///< the action's stamp is earlier than the previous action's
  kNoTransform,             ///< a tf source's transform cannot be looked up at the action time
  kCount
};

/// "ok", "before_first_observation", "slop_exceeded", "non_finite", "wrong_dimension",
/// "non_monotonic_stamps", "no_transform".
const char* pair_status_name(PairStatus status);

/// Seconds (as a double) of a ros::Time.
inline double seconds_of(const ros::Time& time) {
  return time.toSec();
}

/// The pairing rule: `action_time` pairs with a source whose newest message is at
/// `observation_time` (<= action_time) with status `value_status`. `have` is false when the
/// source has no message at or before the action time yet.
PairStatus pair_rule(bool have, double observation_time, ValueStatus value_status,
                     double action_time, double max_slop);

/// Composes the observation vector of a data spec from messages of its sources.
class ObservationComposer {
 public:
  /// `spec` must come from parse_data_spec() (or default_data_spec()).
  explicit ObservationComposer(const DataSpec& spec);

  int num_sources() const { return static_cast<int>(sources_.size()); }
  const ObservationSource& source(int index) const { return sources_[index].spec; }
  /// Indices of the sources that read `topic` (several sources may share one topic).
  std::vector<int> sources_of_topic(const std::string& topic) const;
  /// Number of values of source `index`; 0 while an array source without `dim` has not seen a
  /// message yet.
  int source_dimension(int index) const { return sources_[index].dim; }
  /// True when every source's dimension is known.
  bool dimensions_known() const;
  /// Length of the composed vector (sum of the sources'; meaningful when dimensions_known()).
  int dimension() const;
  /// Position of source `index`'s first value in the composed vector.
  int source_offset(int index) const;
  /// Names of the composed values ("/joint_states:hinge.position", "/adr/observation:data[0]").
  std::vector<std::string> value_names() const;
  /// Source `index`'s spec with the lengths its first message fixed written in: an array's
  /// `dim`, a LaserScan's `dim` (its rays), a Joy's `axes` and `buttons` (every one) where the
  /// spec leaves them open. Its value_names() are the source's; a composer of the resolved
  /// sources knows every dimension before any message (what the model file stores).
  ObservationSource resolved_source(int index) const;
  double max_slop() const { return max_slop_; }

  /// Writes source `index`'s values of `msg` to `out` (source_dimension(index) values; the
  /// first message of a source whose length the spec leaves open fixes it). `Message` is any
  /// class of MessageSet an observation source reads, or geometry_msgs::TransformStamped (a tf
  /// source's looked-up transform); a class that is not the source's type returns
  /// kWrongDimension.
  template <typename Message>
  ValueStatus extract(int index, const Message& msg, double* out);
  /// Why extract() gave kWrongDimension for `msg`: "joint 'elbow' is not in the message (it
  /// names: shoulder, wrist)", "velocity has 2 values for 3 joints", "adr_imitation/Observation
  /// message has 17 values; the data spec's dim is 11", "sensor_msgs/LaserScan message has 359
  /// rays; earlier messages had 360"; "" when it would not. For reports: it allocates.
  template <typename Message>
  std::string describe_mismatch(int index, const Message& msg) const;

  /// The time (seconds) a message of source `index` is placed at: its header stamp or the
  /// receive time (per the spec) plus the source's time_offset. `header` may be null for
  /// header-less types.
  double message_time(int index, const std_msgs::Header* header, const ros::Time& receive) const;

  /// Live use: stores `msg` as source `index`'s newest message (values, status and time).
  /// A message older than the stored one is ignored and returns false.
  template <typename Message>
  bool update(int index, const Message& msg, const ros::Time& receive);
  /// Live use, a tf source: stores the transform looked up for time `time` (seconds) as its
  /// newest value, or (`found` false) that none could be looked up then.
  void update_transform(int index, const geometry_msgs::TransformStamped& transform, double time,
                        bool found);

  /// Live use: composes the newest messages for an action at `action_time` (seconds) into `out`
  /// (dimension() values) and returns kOk, or why they do not pair (pair_rule() per source;
  /// the first failing source wins). `out` is written only on kOk.
  PairStatus compose(double action_time, double* out) const;
  /// Live use: whether source `index` has a stored message, and its time (seconds; 0 without).
  bool has_message(int index) const { return sources_[index].have; }
  double latest_time(int index) const { return sources_[index].latest_time; }
  /// Index of the source that made the last compose() fail (-1 after success).
  int last_failed_source() const { return last_failed_source_; }
  /// Forgets every stored message (e.g. on an episode reset).
  void clear();

 private:
  struct Slot {
    ObservationSource spec;
    int dim = 0;
    bool fixed_dim = false;          // dim came from the spec
    std::vector<int> joint_indices;  // JointState: index of each joint in the last message
    std::vector<int> components;     // geometry: component codes
    int rays = 0;                    // LaserScan: rays per message, once known
    int axes = -1, buttons = -1;     // Joy without index lists: counts, once known
    Eigen::VectorXd latest;          // live: newest values
    double latest_time = 0.0;
    bool have = false;
    ValueStatus latest_status = ValueStatus::kOk;
  };
  // fixes the source's dimension from its first message where the spec leaves it open; false
  // when this message cannot fix it (an empty array)
  template <typename Message>
  bool resolve_dimension(Slot& slot, const Message& msg);
  template <typename Message>
  bool is_type_of(const Slot& slot) const;

  std::vector<Slot> sources_;
  double max_slop_ = 0.0;
  mutable int last_failed_source_ = -1;
};

/// Message -> vector conversion of the action topic (the training label).
class ActionExtractor {
 public:
  explicit ActionExtractor(const ActionSource& spec);
  /// 0 until the first message when the spec fixes no length (an array without dim or indices).
  int dimension() const { return dim_; }
  const ActionSource& spec() const { return spec_; }
  /// The action's values of `msg` (any class of MessageSet the action may have; a class that is
  /// not the spec's type returns kWrongDimension).
  template <typename Message>
  ValueStatus extract(const Message& msg, double* out);
  /// Why extract() gave kWrongDimension for `msg`, as ObservationComposer::describe_mismatch()
  /// says it ("joint 'wrist' is not in the trajectory (it names: ...)", "the trajectory has no
  /// points"); "" when it would not.
  template <typename Message>
  std::string describe_mismatch(const Message& msg) const;
  /// Time (seconds) of an action message per the spec (header, observation_stamp or receive)
  /// plus time_offset; a header stamped zero (a trajectory "to start now") counts as receive.
  template <typename Message>
  double message_time(const Message& msg, const ros::Time& receive) const;

 private:
  ValueStatus values(const std::vector<double>& data, double* out);
  ActionSource spec_;
  int dim_ = 0;
  bool fixed_dim_ = false;
  std::vector<int> joint_indices_;  // JointState / JointTrajectory: cached name lookups
  std::vector<int> components_;     // Twist, TwistStamped, WrenchStamped: component codes
};

}  // namespace adr_imitation::ingest
