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
  /// source could not compose it (kNonFiniteObservation, kWrongLength).
  serve::GuardEvent failure = serve::GuardEvent::kNone;
};

class ObservationInput {
 public:
  using Handler = std::function<void(const ObservationSample&)>;
  virtual ~ObservationInput() = default;

  /// Subscribes on `node` (its callback queue is the control thread's) with `hints`; calls
  /// `handler` once per new observation, on that queue.
  virtual void start(ros::NodeHandle& node, const ros::TransportHints& hints, Handler handler) = 0;
  /// Empty when `model`'s data spec can be composed from this source's subscriptions;
  /// otherwise why not. Called from the loader thread.
  virtual std::string check_model(const core::Model& model) const = 0;
  /// "adr_imitation/Observation on /adr/observation".
  virtual std::string describe() const = 0;
};

/// The default source: adr_imitation/Observation messages on `topic` carry the whole vector
/// (what the simulator publishes and what a model trained on its bags expects). Any data spec
/// is accepted; the dimension check of the reload covers the vector's length.
std::unique_ptr<ObservationInput> make_observation_message_input(const std::string& topic,
                                                                 int queue_size);

}  // namespace adr_imitation::ros_serve
