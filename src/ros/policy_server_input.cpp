#include "adr_imitation/ros/policy_server_input.h"

#include <adr_imitation/Observation.h>
#include <ros/ros.h>

namespace adr_imitation::ros_serve {

namespace {

// adr_imitation/Observation: the message is the vector
class ObservationMessageInput : public ObservationInput {
 public:
  ObservationMessageInput(std::string topic, int queue_size)
      : topic_(std::move(topic)), queue_size_(queue_size) {}

  void start(ros::NodeHandle& node, const ros::TransportHints& hints, Handler handler) override {
    handler_ = std::move(handler);
    subscriber_ = node.subscribe<adr_imitation::Observation>(
        topic_, static_cast<std::uint32_t>(queue_size_), &ObservationMessageInput::on_message, this,
        hints);
  }

  std::string check_model(const core::Model&) const override { return {}; }

  std::string describe() const override {
    return std::string("adr_imitation/Observation on ") +
           (subscriber_ ? subscriber_.getTopic() : topic_);
  }

 private:
  void on_message(const adr_imitation::Observation::ConstPtr& msg) {
    ObservationSample sample;
    sample.values = msg->data.data();
    sample.size = msg->data.size();
    sample.stamp = msg->header.stamp;
    handler_(sample);
  }

  std::string topic_;
  int queue_size_;
  Handler handler_;
  ros::Subscriber subscriber_;
};

}  // namespace

std::unique_ptr<ObservationInput> make_observation_message_input(const std::string& topic,
                                                                 int queue_size) {
  return std::make_unique<ObservationMessageInput>(topic, queue_size);
}

}  // namespace adr_imitation::ros_serve
