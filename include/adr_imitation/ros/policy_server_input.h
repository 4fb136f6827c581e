// Where the policy server's observation vectors come from. The server is written against this
// small interface: a source subscribes to its topics and hands the control thread one composed,
// stamped vector per new observation; it also says whether a model's data spec can be composed
// from its subscriptions (checked before a hot reload is accepted).
#pragma once

#include <ros/node_handle.h>
#include <ros/time.h>
#include <ros/transport_hints.h>

#include <cstddef>
#include <functional>
#include <memory>
#include <string>

#include "adr_imitation/core/model.h"
#include "adr_imitation/serve/safety.h"

namespace adr_imitation::ros_serve {

/// One observation as a source delivers it.
struct ObservationSample {
  const double* values = nullptr;  ///< may be null when size is 0 or failure is set
  std::size_t size = 0;
  ros::Time stamp;  ///< the time it describes (carried by the answering Action)
  /// kNone (values/size are the observation, still to be checked by the server), or why the
  /// source could not compose it (kNonFiniteObservation, kWrongLength,
  /// kIncompleteObservation).
  serve::GuardEvent failure = serve::GuardEvent::kNone;
  /// With a failure: which source failed ("sensor_msgs/JointState on /robot1/joint_states"),
  /// owned by the input (no allocation per observation); may be null.
  const std::string* failed_source = nullptr;
  /// With a failure: why, in the failed source's words where it has them (tf2's reason for a
  /// tf source: "Lookup would require extrapolation ..."), owned by the input; may be null.
  const std::string* failure_reason = nullptr;
  /// A source's stamps went back in time (a replayed bag, a restarted driver): the input
  /// forgot its stored messages before this observation; the server resets its own state.
  bool timeline_restarted = false;
};

class ObservationInput {
 public:
  using Handler = std::function<void(const ObservationSample&)>;
  /// Called with the current ROS time on every message before it is stored: the server's time
  /// jump check (which may call reset()).
  using ClockCheck = std::function<void(const ros::Time& now)>;
  virtual ~ObservationInput() = default;

  /// Subscribes on `node` (its callback queue is the control thread's) with `hints`; calls
  /// `clock_check`, then `handler` once per new observation, on that queue. Topic names are
  /// resolved relative to `node`'s namespace (the data spec's absolute names included), so
  /// `__ns`, `<group ns>` and remapping work as for any ROS node.
  virtual void start(ros::NodeHandle& node, const ros::TransportHints& hints, Handler handler,
                     ClockCheck clock_check) = 0;
  /// Forgets every stored message (ROS time jumped; control thread).
  virtual void reset() = 0;
  /// Called by the server's periodic clock check (control thread, steady seconds): an input
  /// that holds an observation back (waiting for a source) releases it when its wait is over.
  virtual void poll(double /*steady_now*/) {}
  /// Unsubscribes; returns once no handler call runs any more (a call inline in a
  /// publisher's thread included).
  virtual void stop() = 0;
  /// Empty when `model`'s data spec can be composed from this source's subscriptions;
  /// otherwise why not. Called from the loader thread.
  virtual std::string check_model(const core::Model& model) const = 0;
  /// "adr_imitation/Observation on /adr/observation".
  virtual std::string describe() const = 0;
};

/// adr_imitation/Observation messages on `topic` carry the whole vector (what the simulator
/// publishes). Accepts models without a data spec and models whose data spec has a single
/// adr_imitation/Observation source without indices (the simulator's bags); the dimension
/// check of the reload covers the vector's length.
std::unique_ptr<ObservationInput> make_observation_message_input(const std::string& topic,
                                                                 int queue_size);

/// A topic name of a data spec as the server subscribes to it: relative to the node's
/// namespace ("/joint_states" -> "joint_states"; a private "~x" name stays private).
std::string relative_topic(const std::string& topic);

/// The observation composed from the topics of a data spec (YAML text, as stored in the model
/// file) with ingest::ObservationComposer, the code bag ingestion uses, so that serving and
/// training compose identically. Every message on `trigger_topic` (empty: the first source's
/// topic that is not a tf source) composes one observation at its time; a source without a
/// message within max_slop gives kIncompleteObservation. tf sources (tf2_msgs/TFMessage) are
/// read through a tf2_ros::TransformListener on the node's handle (/tf and /tf_static, global
/// names) and looked up at the trigger's time plus their time_offset by training's rule
/// (ingest::lookup_transform()); a failed lookup gives kIncompleteObservation naming the source
/// ("tf2_msgs/TFMessage odom <- base_link") with tf2's reason. A model is accepted when its
/// data spec's observation part (sources and max_slop) equals this one's. Returns null with
/// `error` set when the YAML does not parse (ingest::parse_data_spec()'s error: "data spec:
/// observation: must be a non-empty list of sources"), when every source is a tf source, or
/// when the trigger topic is not a source or is a tf source (transforms cannot trigger).
/// `source_wait` (seconds of steady time, 0: never): how long a trigger waits for the sources
/// stamped like it (a simulator's topics of one step) to reach its stamp, so that an
/// observation is never composed with the previous step's message of a source whose message
/// arrives after the trigger's.
std::unique_ptr<ObservationInput> make_data_spec_input(const std::string& data_spec_yaml,
                                                       const std::string& trigger_topic,
                                                       int queue_size, std::string* error,
                                                       double source_wait = 0.1);

}  // namespace adr_imitation::ros_serve
