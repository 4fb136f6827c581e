#include "adr_imitation/ros/policy_server_input.h"

#include <adr_imitation/Observation.h>
#include <ros/ros.h>
#include <tf2/exceptions.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <chrono>
#include <fstream>
#include <memory>
#include <sstream>
#include <thread>
#include <vector>

#include "adr_imitation/core/model_file.h"
#include "adr_imitation/core/steady_clock.h"
#include "adr_imitation/ingest/data_spec.h"
#include "adr_imitation/ingest/message_types.h"
#include "adr_imitation/ingest/observation_composer.h"
#include "adr_imitation/ingest/transform_lookup.h"
#include "adr_imitation/ros/policy_server.h"

namespace adr_imitation::ros_serve {

using core::steady_seconds;

namespace {

bool read_text(const std::string& path, std::string* text) {
  std::ifstream file(path);
  if (!file)
    return false;
  std::ostringstream buffer;
  buffer << file.rdbuf();
  *text = buffer.str();
  return true;
}

bool is_tf_source(const ingest::ObservationSource& source) {
  return source.type == ingest::MessageType::kTfMessage;
}

// "tf2_msgs/TFMessage odom <- base_link"
std::string describe_tf_source(const ingest::ObservationSource& source) {
  return std::string(ingest::message_type_name(source.type)) + " " + source.target_frame + " <- " +
         source.source_frame;
}

// the observation part of a spec in normal form: sources and max_slop
std::string observation_part(const ingest::DataSpec& spec) {
  ingest::DataSpec part;
  part.observation = spec.observation;
  part.max_slop = spec.max_slop;
  return ingest::to_yaml(part);
}

// adr_imitation/Observation: the message is the vector
class ObservationMessageInput : public ObservationInput {
 public:
  ObservationMessageInput(std::string topic, int queue_size)
      : topic_(std::move(topic)), queue_size_(queue_size) {}

  void start(ros::NodeHandle& node, const ros::TransportHints& hints, Handler handler,
             ClockCheck clock_check) override {
    handler_ = std::move(handler);
    clock_check_ = std::move(clock_check);
    subscriber_ = node.subscribe<adr_imitation::Observation>(
        topic_, static_cast<std::uint32_t>(queue_size_), &ObservationMessageInput::on_message, this,
        hints);
  }

  std::string check_model(const core::Model& model) const override {
    if (model.data_spec.empty())
      return {};
    const ingest::DataSpecResult parsed = ingest::parse_data_spec(model.data_spec);
    if (!parsed.ok)
      return "the model's data spec does not parse: " + parsed.error;
    const auto& sources = parsed.spec.observation;
    if (sources.size() != 1 || sources[0].type != ingest::MessageType::kObservation ||
        !sources[0].indices.empty()) {
      return "the model composes its observation from " + std::to_string(sources.size()) +
             " source(s) (first: " +
             (sources.empty() ? std::string("none")
                              : std::string(ingest::message_type_name(sources[0].type)) + " on " +
                                    sources[0].topic) +
             "), this server reads whole adr_imitation/Observation messages; start it with "
             "~observation_input data_spec";
    }
    return {};
  }

  std::string describe() const override {
    return std::string("adr_imitation/Observation on ") +
           (subscriber_ ? subscriber_.getTopic() : topic_);
  }

  void reset() override {}  // nothing stored
  void stop() override { subscriber_.shutdown(); }

 private:
  void on_message(const adr_imitation::Observation::ConstPtr& msg) {
    clock_check_(ros::Time::now());
    ObservationSample sample;
    sample.values = msg->data.data();
    sample.size = msg->data.size();
    sample.stamp = msg->header.stamp;
    handler_(sample);
  }

  std::string topic_;
  int queue_size_;
  Handler handler_;
  ClockCheck clock_check_;
  ros::Subscriber subscriber_;
};

// the data spec's sources through the ingestion composer
//
// Sources stamped with the trigger's own stamps (a simulator's or a driver's topics of one
// step) arrive on separate connections, in no guaranteed order. A source is "synchronous" once
// one of its messages has had exactly a trigger message's time; a trigger whose synchronous
// sources have not reached its time yet waits for them (at most `source_wait` seconds of
// steady time, checked by poll(), or until the next trigger), so that each observation is composed
// with the same step's messages whatever order they arrive in. Other sources delay a trigger only
// until their first message (or the next trigger).
//
// tf sources are no messages of their own: a tf2_ros::TransformListener (its own thread) fills
// a buffer from /tf and /tf_static, and each observation looks its transforms up at the
// trigger's time plus the source's time_offset, by training's rule (ingest::lookup_transform).
class DataSpecInput : public ObservationInput {
 public:
  DataSpecInput(const ingest::DataSpec& spec, int trigger_source, int queue_size,
                double source_wait)
      : spec_(spec),
        composer_(spec),
        trigger_source_(trigger_source),
        queue_size_(static_cast<std::uint32_t>(queue_size)),
        normal_form_(observation_part(spec)),
        source_wait_(source_wait),
        synchronous_(spec.observation.size(), 0),
        tf_topic_of_(spec.observation.size(), -1),
        tf_errors_(spec.observation.size()) {
    for (int s = 0; s < composer_.num_sources(); ++s) {
      if (!is_tf_source(composer_.source(s)))
        continue;
      tf_sources_.push_back(s);
      const std::string& topic = composer_.source(s).topic;
      int index = 0;
      while (index < static_cast<int>(tf_topics_.size()) && tf_topics_[index].topic != topic)
        ++index;
      if (index == static_cast<int>(tf_topics_.size()))
        tf_topics_.push_back({topic, nullptr, nullptr});
      tf_topic_of_[s] = index;
    }
  }

  void start(ros::NodeHandle& node, const ros::TransportHints& hints, Handler handler,
             ClockCheck clock_check) override {
    handler_ = std::move(handler);
    clock_check_ = std::move(clock_check);
    std::vector<std::string> topics;
    for (int i = 0; i < composer_.num_sources(); ++i) {
      const ingest::ObservationSource& source = composer_.source(i);
      bool seen = false;
      for (const auto& topic : topics)
        seen |= topic == source.topic;
      if (seen)
        continue;
      topics.push_back(source.topic);
      // every observation type (parse_data_spec rejects an Action as observation source)
      ingest::visit_message_type(source.type, [&](auto tag) {
        using Message = typename decltype(tag)::type;
        if constexpr (ingest::kIsObservationMessage<Message>)
          subscribe<Message>(node, hints, source.topic);
      });
    }
    start_transform_listeners(node, hints);
    // what each source is, under its resolved name (for messages)
    source_names_.clear();
    for (int i = 0; i < composer_.num_sources(); ++i) {
      const ingest::ObservationSource& source = composer_.source(i);
      source_names_.push_back(is_tf_source(source)
                                  ? describe_tf_source(source)
                                  : std::string(ingest::message_type_name(source.type)) + " on " +
                                        node.resolveName(relative_topic(source.topic)));
    }
  }

  void reset() override {
    composer_.clear();
    pending_ = false;
    clear_transforms();
  }
  void stop() override {
    for (ros::Subscriber& subscriber : subscribers_)
      subscriber.shutdown();
    for (TfTopic& tf : tf_topics_)
      tf.listener.reset();  // unsubscribes, joins its thread
  }
  void poll(double steady_now) override {
    // a trigger waiting for a synchronous source past source_wait is composed as it is; one
    // waiting for a source that never sent anything keeps waiting for the next trigger
    if (pending_ && pending_deadline_ > 0.0 && steady_now >= pending_deadline_ &&
        wait_for_sources(pending_time_) != Wait::kUnseen)
      finish_pending();
  }

  std::string check_model(const core::Model& model) const override {
    if (model.data_spec.empty())
      return "the model has no data spec; this server composes " + describe();
    const ingest::DataSpecResult parsed = ingest::parse_data_spec(model.data_spec);
    if (!parsed.ok)
      return "the model's data spec does not parse: " + parsed.error;
    if (observation_part(parsed.spec) != normal_form_) {
      return "the model's observation sources differ from the server's subscriptions (model:\n" +
             observation_part(parsed.spec) + "server:\n" + normal_form_ + ")";
    }
    return {};
  }

  std::string describe() const override {
    std::string text = "data spec composer over";
    for (int i = 0; i < composer_.num_sources(); ++i) {
      const ingest::ObservationSource& source = composer_.source(i);
      text += std::string(i ? ", " : " ") +
              (i < static_cast<int>(source_names_.size()) ? source_names_[i]
               : is_tf_source(source)
                   ? describe_tf_source(source)
                   : std::string(ingest::message_type_name(source.type)) + " on " + source.topic);
    }
    return text + " (triggered by source " + std::to_string(trigger_source_ + 1) + ")";
  }

 private:
  // one buffer and listener per tf topic (/tf, with /tf_static beside it)
  struct TfTopic {
    std::string topic;
    std::unique_ptr<tf2_ros::Buffer> buffer;  // before the listener that fills it
    std::unique_ptr<tf2_ros::TransformListener> listener;
  };

  void start_transform_listeners(ros::NodeHandle& node, const ros::TransportHints& hints) {
    for (TfTopic& tf : tf_topics_) {
      tf.buffer = std::make_unique<tf2_ros::Buffer>();
      // /tf and /tf_static are global names (a server in a namespace reads the robot's tree);
      // another topic of the spec is resolved like the message sources' (and its "_static")
      ros::NodeHandle tf_node = node;
      if (tf.topic != "/tf") {
        tf_node = ros::NodeHandle(node, "",
                                  {{"/tf", relative_topic(tf.topic)},
                                   {"/tf_static", relative_topic(tf.topic) + "_static"}});
      }
      tf.listener = std::make_unique<tf2_ros::TransformListener>(*tf.buffer, tf_node, true, hints);
    }
  }

  void clear_transforms() {
    for (TfTopic& tf : tf_topics_) {
      if (tf.buffer)
        tf.buffer->clear();  // static transforms stay (tf2 keeps them)
    }
  }

  // Source `s`'s transform at `time` into transform_, by ingest::lookup_transform()'s rule
  // (interpolated, or the newest one when at most max_slop older), without tf2's exceptions
  // (which format an error and allocate) on success: canTransform() first, which neither throws
  // nor allocates, then the interpolation; a trigger stamped a little after the last /tf (the
  // usual case live) takes the newest transform, for which tf2 allocates twice (its search for
  // the chain's newest common time). Frame names of up to 15 characters: tf2 copies them into
  // the result without allocating. lookup_transform() itself runs only when the transform is
  // missing, for tf2's reason.
  bool look_up(int s, double time) {
    const ingest::ObservationSource& source = composer_.source(s);
    const tf2::BufferCore& buffer = *tf_topics_[tf_topic_of_[s]].buffer;
    if (!(time >= 0.0)) {
      tf_errors_[s] = "the lookup time " + std::to_string(time) + " s is before 0";
      return false;
    }
    const std::string& target = source.target_frame;
    const std::string& child = source.source_frame;
    try {
      if (buffer.canTransform(target, child, ros::Time(time))) {
        transform_ = buffer.lookupTransform(target, child, ros::Time(time));
        return true;
      }
      // the newest (throws only when a frame is missing or the tree is not connected)
      transform_ = buffer.lookupTransform(target, child, ros::Time(0));
      const double age = time - transform_.header.stamp.toSec();
      if (age >= 0.0 && age <= composer_.max_slop() + 1e-9)
        return true;
    } catch (const tf2::TransformException&) {
    }
    return ingest::lookup_transform(buffer, source, time, composer_.max_slop(), &transform_,
                                    &tf_errors_[s]);
  }

  // As tf2_ros::MessageFilter holds a message until its frame can be transformed: waits, at
  // most source_wait seconds, for tf data at or after `time` (the listener's thread fills the
  // buffer meanwhile), so that a trigger that arrives before the /tf of the same stamp (a
  // simulator or a driver publishes both at once, on separate connections) is composed with
  // that transform, not the previous one. canTransform() neither throws nor allocates.
  void wait_for_transform(int s, double time) const {
    if (source_wait_ <= 0.0 || !(time > 0.0))
      return;
    const ingest::ObservationSource& source = composer_.source(s);
    const tf2::BufferCore& buffer = *tf_topics_[tf_topic_of_[s]].buffer;
    const ros::Time at(time);
    const double deadline = steady_seconds() + source_wait_;
    while (!buffer.canTransform(source.target_frame, source.source_frame, at) &&
           steady_seconds() < deadline)
      std::this_thread::sleep_for(std::chrono::microseconds(50));
  }

  template <typename Message>
  void subscribe(ros::NodeHandle& node, const ros::TransportHints& hints,
                 const std::string& topic) {
    const std::vector<int> sources = composer_.sources_of_topic(topic);
    bool triggers = false;
    for (int s : sources)
      triggers |= s == trigger_source_;
    boost::function<void(const boost::shared_ptr<const Message>&)> callback =
        [this, sources, triggers](const boost::shared_ptr<const Message>& msg) {
          on_message(*msg, sources, triggers);
        };
    subscribers_.push_back(node.subscribe<Message>(relative_topic(topic), queue_size_, callback,
                                                   ros::VoidConstPtr(), hints));
  }

  template <typename Message>
  void on_message(const Message& msg, const std::vector<int>& sources, bool triggers) {
    const ros::Time receive = ros::Time::now();
    clock_check_(receive);  // a jump of the ROS clock resets the composer first
    const std_msgs::Header* header = ingest::header_of(msg);
    const double time = composer_.message_time(sources.front(), header, receive);
    // a pending trigger is composed before a message that cannot belong to it: the next
    // trigger, or a message stamped after it (its source has nothing newer at or before it)
    if (pending_ && (triggers || time > pending_time_))
      finish_pending();
    for (int s : sources) {
      if (!composer_.update(s, msg, receive)) {
        // older than this source's newest message: its timeline restarted (a bag replayed
        // again without --clock, a driver restarted with other stamps)
        composer_.clear();
        clear_transforms();
        pending_ = false;
        timeline_restarted_ = true;
        for (int again : sources)
          composer_.update(again, msg, receive);
        break;
      }
      if (s != trigger_source_ && composer_.message_time(s, header, receive) == last_trigger_time_)
        synchronous_[s] = 1;
    }
    if (pending_ && wait_for_sources(pending_time_) == Wait::kNone) {
      finish_pending();
      return;
    }
    if (!triggers)
      return;
    const double trigger_time = composer_.message_time(trigger_source_, header, receive);
    last_trigger_time_ = trigger_time;
    for (int s = 0; s < composer_.num_sources(); ++s) {
      if (s != trigger_source_ && tf_topic_of_[s] < 0 && composer_.has_message(s) &&
          composer_.latest_time(s) == trigger_time)
        synchronous_[s] = 1;
    }
    pending_time_ = trigger_time;
    pending_stamp_ = header != nullptr ? header->stamp : receive;
    const Wait wait = source_wait_ > 0.0 ? wait_for_sources(trigger_time) : Wait::kNone;
    if (wait != Wait::kNone) {
      pending_ = true;
      pending_deadline_ = wait == Wait::kSynchronous ? steady_seconds() + source_wait_ : 0.0;
      return;
    }
    compose_and_hand_over();
  }

  // What a trigger at `time` waits for: a synchronous source behind it (at most source_wait),
  // or a source without any message yet (until its first message or the next trigger: at a
  // start a simulator's first state message can precede the subscription; it publishes both
  // again with the same stamp when the observation stays unanswered). tf sources are looked up
  // when the observation is composed: nothing to wait for.
  enum class Wait : std::uint8_t { kNone, kUnseen, kSynchronous };
  Wait wait_for_sources(double time) const {
    Wait wait = Wait::kNone;
    for (int s = 0; s < composer_.num_sources(); ++s) {
      if (s == trigger_source_ || tf_topic_of_[s] >= 0)
        continue;
      if (!composer_.has_message(s))
        wait = Wait::kUnseen;
      else if (synchronous_[s] && composer_.latest_time(s) < time)
        return Wait::kSynchronous;
    }
    return wait;
  }

  void finish_pending() {
    if (!pending_)
      return;
    pending_ = false;
    compose_and_hand_over();
  }

  // composes the observation of the trigger at pending_time_ and hands it to the server
  void compose_and_hand_over() {
    ObservationSample sample;
    sample.stamp = pending_stamp_;
    sample.timeline_restarted = timeline_restarted_;
    timeline_restarted_ = false;
    if (!composer_.dimensions_known()) {
      sample.failure = serve::GuardEvent::kIncompleteObservation;
      handler_(sample);
      return;
    }
    const std::size_t dim = static_cast<std::size_t>(composer_.dimension());
    if (buffer_.size() != dim)
      buffer_.resize(dim);  // once, when the dimensions become known
    // the tf sources at the trigger's time, as training looks them up at the action's
    for (int s : tf_sources_) {
      wait_for_transform(s, pending_time_);
      composer_.update_transform(s, transform_, pending_time_, look_up(s, pending_time_));
    }
    switch (composer_.compose(pending_time_, buffer_.data())) {
      case ingest::PairStatus::kOk:
        sample.values = buffer_.data();
        sample.size = dim;
        break;
      case ingest::PairStatus::kNonFinite:
        sample.failure = serve::GuardEvent::kNonFiniteObservation;
        break;
      case ingest::PairStatus::kWrongDimension:
        sample.failure = serve::GuardEvent::kWrongLength;
        break;
      default:
        sample.failure = serve::GuardEvent::kIncompleteObservation;
        break;
    }
    const int failed = composer_.last_failed_source();
    if (sample.failure != serve::GuardEvent::kNone && failed >= 0 &&
        failed < static_cast<int>(source_names_.size())) {
      sample.failed_source = &source_names_[failed];
      if (tf_topic_of_[failed] >= 0 && !tf_errors_[failed].empty())
        sample.failure_reason = &tf_errors_[failed];
    }
    handler_(sample);
  }

  ingest::DataSpec spec_;
  ingest::ObservationComposer composer_;
  int trigger_source_;
  std::uint32_t queue_size_;
  std::string normal_form_;
  Handler handler_;
  ClockCheck clock_check_;
  std::vector<ros::Subscriber> subscribers_;
  std::vector<std::string> source_names_;
  std::vector<double> buffer_;
  bool timeline_restarted_ = false;
  double source_wait_;
  std::vector<char> synchronous_;  // per source: stamped like the trigger
  double last_trigger_time_ = -1.0;
  bool pending_ = false;  // a trigger waits for its synchronous sources
  double pending_time_ = 0.0;
  ros::Time pending_stamp_;
  double pending_deadline_ = 0.0;  // steady seconds; 0: no deadline
  std::vector<TfTopic> tf_topics_;
  std::vector<int> tf_sources_;                // the indices of the tf sources
  std::vector<int> tf_topic_of_;               // per source: its tf_topics_ index, -1 for messages
  std::vector<std::string> tf_errors_;         // per tf source: tf2's reason of its last failure
  geometry_msgs::TransformStamped transform_;  // the last lookup's result
};

}  // namespace

std::string relative_topic(const std::string& topic) {
  std::size_t start = 0;
  while (start < topic.size() && topic[start] == '/')
    ++start;
  return topic.substr(start);
}

std::unique_ptr<ObservationInput> make_observation_message_input(const std::string& topic,
                                                                 int queue_size) {
  return std::make_unique<ObservationMessageInput>(topic, queue_size);
}

std::unique_ptr<ObservationInput> make_data_spec_input(const std::string& data_spec_yaml,
                                                       const std::string& trigger_topic,
                                                       int queue_size, std::string* error,
                                                       double source_wait) {
  const ingest::DataSpecResult parsed = ingest::parse_data_spec(data_spec_yaml);
  if (!parsed.ok) {
    *error = parsed.error;  // "data spec: ..." already
    return nullptr;
  }
  const std::vector<ingest::ObservationSource>& sources = parsed.spec.observation;
  if (sources.empty()) {
    *error = "data spec: no observation sources";
    return nullptr;
  }
  // the trigger: the first message source, or the one ~trigger_topic names (never a tf source:
  // transforms are looked up at a trigger's time)
  int trigger = -1, tf_named = -1;
  for (std::size_t i = 0; i < sources.size() && trigger < 0; ++i) {
    const bool named =
        trigger_topic.empty() || relative_topic(sources[i].topic) == relative_topic(trigger_topic);
    if (named && !is_tf_source(sources[i]))
      trigger = static_cast<int>(i);
    else if (named && tf_named < 0)
      tf_named = static_cast<int>(i);
  }
  if (trigger < 0 && trigger_topic.empty()) {
    *error =
        "data spec: every observation source is a tf source (tf2_msgs/TFMessage); the server "
        "needs a message source whose messages trigger the observations";
    return nullptr;
  }
  if (trigger < 0 && tf_named >= 0) {
    *error = "~trigger_topic '" + trigger_topic + "' is a tf source (" +
             describe_tf_source(sources[tf_named]) +
             "): transforms are looked up at a trigger's time and cannot trigger; name a message "
             "source of the data spec";
    return nullptr;
  }
  if (trigger < 0) {
    *error = "~trigger_topic '" + trigger_topic + "' is not an observation source of the data spec";
    return nullptr;
  }
  return std::make_unique<DataSpecInput>(parsed.spec, trigger, queue_size, source_wait);
}

// The node's input (declared in policy_server.h; here beside the inputs it chooses from):
// ~observation_input with the data spec of ~data_spec_file or of the start-up model.
bool PolicyServerNode::make_input() {
  // the data spec: from ~data_spec_file, else from the start-up model
  std::string spec_text;
  if (!params_.data_spec_file.empty()) {
    if (!read_text(params_.data_spec_file, &spec_text)) {
      error_ = "~data_spec_file: cannot read '" + params_.data_spec_file + "'";
      return false;
    }
  } else if (params_.observation_input != "observation_message" && !params_.model_path.empty()) {
    core::Model model;
    const core::FileStatus status = core::load_model(params_.model_path, &model);
    if (!status.ok) {
      error_ = "cannot load ~model_path: " + status.message;
      return false;
    }
    spec_text = model.data_spec;
  }
  const bool use_spec = params_.observation_input == "data_spec" ||
                        (params_.observation_input == "auto" && !spec_text.empty());
  if (!use_spec) {
    input_ = make_observation_message_input(params_.observation_topic, params_.queue_size);
    return true;
  }
  if (spec_text.empty()) {
    error_ =
        "~observation_input data_spec needs ~data_spec_file or a ~model_path whose model "
        "carries a data spec";
    return false;
  }
  input_ = make_data_spec_input(spec_text, params_.trigger_topic, params_.queue_size, &error_,
                                params_.source_wait);
  return input_ != nullptr;
}

}  // namespace adr_imitation::ros_serve
