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

#include <adr_imitation/Action.h>
#include <adr_imitation/Observation.h>
#include <geometry_msgs/PointStamped.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/TwistStamped.h>
#include <ros/time.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Float64MultiArray.h>
#include <std_msgs/Header.h>

#include <string>
#include <vector>

#include <Eigen/Core>

#include "adr_imitation/ingest/data_spec.h"

namespace adr_imitation::ingest {

/// Outcome of turning one message into values.
enum class ValueStatus : unsigned char {
  kOk,
  kWrongDimension,  ///< a named joint or field is missing, or the array has the wrong length
  kNonFinite,       ///< a selected value is NaN or Inf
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
  kCount
};

/// "ok", "before_first_observation", "slop_exceeded", "non_finite", "wrong_dimension",
/// "non_monotonic_stamps".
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
  double max_slop() const { return max_slop_; }

  /// Writes source `index`'s values of `msg` to `out` (source_dimension(index) values; the
  /// first message of an array source without `dim` fixes its dimension). The overload must
  /// match the source's type (a mismatch returns kWrongDimension).
  ValueStatus extract(int index, const sensor_msgs::JointState& msg, double* out);
  /// Why extract() gave kWrongDimension for `msg` ("joint 'elbow' is not in the message (it
  /// names: shoulder, wrist)", "velocity has 2 values for 3 joints"); "" when it would not.
  /// For reports: it allocates.
  std::string describe_mismatch(int index, const sensor_msgs::JointState& msg) const;
  /// Why extract() gave kWrongDimension for an array message: its type, the length found and
  /// the one the data spec asks for ("adr_imitation/Observation message has 17 values; the data
  /// spec's dim is 11", "... has 5 values; the data spec's indices need 8"); "" when it would
  /// not. For reports: it allocates.
  std::string describe_mismatch(int index, const adr_imitation::Observation& msg) const;
  std::string describe_mismatch(int index, const std_msgs::Float64MultiArray& msg) const;
  /// Geometry messages have a fixed layout: never a mismatch to describe.
  template <typename Geometry>
  std::string describe_mismatch(int, const Geometry&) const {
    return {};
  }
  ValueStatus extract(int index, const adr_imitation::Observation& msg, double* out);
  ValueStatus extract(int index, const std_msgs::Float64MultiArray& msg, double* out);
  ValueStatus extract(int index, const geometry_msgs::PoseStamped& msg, double* out);
  ValueStatus extract(int index, const geometry_msgs::PointStamped& msg, double* out);
  ValueStatus extract(int index, const geometry_msgs::TwistStamped& msg, double* out);

  /// The time (seconds) a message of source `index` is placed at: its header stamp or the
  /// receive time (per the spec) plus the source's time_offset. `header` may be null for
  /// header-less types.
  double message_time(int index, const std_msgs::Header* header, const ros::Time& receive) const;

  /// Live use: stores `msg` as source `index`'s newest message (values, status and time).
  /// A message older than the stored one is ignored and returns false.
  bool update(int index, const sensor_msgs::JointState& msg, const ros::Time& receive);
  bool update(int index, const adr_imitation::Observation& msg, const ros::Time& receive);
  bool update(int index, const std_msgs::Float64MultiArray& msg, const ros::Time& receive);
  bool update(int index, const geometry_msgs::PoseStamped& msg, const ros::Time& receive);
  bool update(int index, const geometry_msgs::PointStamped& msg, const ros::Time& receive);
  bool update(int index, const geometry_msgs::TwistStamped& msg, const ros::Time& receive);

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
    Eigen::VectorXd latest;          // live: newest values
    double latest_time = 0.0;
    bool have = false;
    ValueStatus latest_status = ValueStatus::kOk;
  };
  bool array_dim(Slot& slot, std::size_t length);
  ValueStatus array_values(Slot& slot, const std::vector<double>& data, double* out);
  template <typename Message>
  bool update_slot(int index, const Message& msg, const std_msgs::Header* header,
                   const ros::Time& receive);

  std::vector<Slot> sources_;
  double max_slop_ = 0.0;
  mutable int last_failed_source_ = -1;
};

/// Message -> vector conversion of the action topic.
class ActionExtractor {
 public:
  explicit ActionExtractor(const ActionSource& spec);
  /// 0 until the first message when the spec has neither dim nor indices.
  int dimension() const { return dim_; }
  const ActionSource& spec() const { return spec_; }
  ValueStatus extract(const adr_imitation::Action& msg, double* out);
  ValueStatus extract(const std_msgs::Float64MultiArray& msg, double* out);
  /// Why extract() gave kWrongDimension for `msg`, as ObservationComposer::describe_mismatch()
  /// says it for an array source; "" when it would not.
  std::string describe_mismatch(const adr_imitation::Action& msg) const;
  std::string describe_mismatch(const std_msgs::Float64MultiArray& msg) const;
  /// Time (seconds) of an action message per the spec (header, observation_stamp or receive)
  /// plus time_offset.
  double message_time(const adr_imitation::Action& msg, const ros::Time& receive) const;
  double message_time(const std_msgs::Float64MultiArray& msg, const ros::Time& receive) const;

 private:
  ValueStatus values(const std::vector<double>& data, double* out);
  ActionSource spec_;
  int dim_ = 0;
  bool fixed_dim_ = false;
};

}  // namespace adr_imitation::ingest
