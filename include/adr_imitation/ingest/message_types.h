// The C++ message class of every MessageType, in one place. Bag ingestion (decoding recorded
// bytes) and the policy server (subscribing to live topics) both dispatch on a data spec's
// MessageType through visit_message_type(), so a new supported type is added here once:
//
//   visit_message_type(source.type, [&](auto tag) {
//     using Message = typename decltype(tag)::type;   // e.g. sensor_msgs::JointState
//     subscribe<Message>(topic);
//   });
#pragma once

#include <adr_imitation/Action.h>
#include <adr_imitation/Observation.h>
#include <geometry_msgs/PointStamped.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/Twist.h>
#include <geometry_msgs/TwistStamped.h>
#include <geometry_msgs/WrenchStamped.h>
#include <nav_msgs/Odometry.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/Joy.h>
#include <sensor_msgs/LaserScan.h>
#include <std_msgs/Float64MultiArray.h>
#include <std_msgs/Header.h>
#include <tf2_msgs/TFMessage.h>
#include <trajectory_msgs/JointTrajectory.h>

#include <cstddef>
#include <tuple>
#include <type_traits>
#include <utility>

#include "adr_imitation/ingest/data_spec.h"

namespace adr_imitation::ingest {

/// Names a message class as a value (the argument visit_message_type() passes).
template <typename Message>
struct MessageTag {
  using type = Message;
};

/// Calls `visitor(MessageTag<Message>{})` with `Message` the class of `type` and returns what
/// it returns (every branch must return the same type).
template <typename Visitor>
decltype(auto) visit_message_type(MessageType type, Visitor&& visitor) {
  switch (type) {
    case MessageType::kJointState:
      return visitor(MessageTag<sensor_msgs::JointState>{});
    case MessageType::kObservation:
      return visitor(MessageTag<adr_imitation::Observation>{});
    case MessageType::kFloat64MultiArray:
      return visitor(MessageTag<std_msgs::Float64MultiArray>{});
    case MessageType::kPoseStamped:
      return visitor(MessageTag<geometry_msgs::PoseStamped>{});
    case MessageType::kPointStamped:
      return visitor(MessageTag<geometry_msgs::PointStamped>{});
    case MessageType::kTwistStamped:
      return visitor(MessageTag<geometry_msgs::TwistStamped>{});
    case MessageType::kOdometry:
      return visitor(MessageTag<nav_msgs::Odometry>{});
    case MessageType::kImu:
      return visitor(MessageTag<sensor_msgs::Imu>{});
    case MessageType::kLaserScan:
      return visitor(MessageTag<sensor_msgs::LaserScan>{});
    case MessageType::kWrenchStamped:
      return visitor(MessageTag<geometry_msgs::WrenchStamped>{});
    case MessageType::kTwist:
      return visitor(MessageTag<geometry_msgs::Twist>{});
    case MessageType::kJoy:
      return visitor(MessageTag<sensor_msgs::Joy>{});
    case MessageType::kTfMessage:
      return visitor(MessageTag<tf2_msgs::TFMessage>{});
    case MessageType::kJointTrajectory:
      return visitor(MessageTag<trajectory_msgs::JointTrajectory>{});
    case MessageType::kAction:
      break;
  }
  return visitor(MessageTag<adr_imitation::Action>{});
}

/// One reusable instance of every supported message class (decoding without allocation once
/// the arrays have grown).
using MessageSet =
    std::tuple<sensor_msgs::JointState, adr_imitation::Observation, std_msgs::Float64MultiArray,
               geometry_msgs::PoseStamped, geometry_msgs::PointStamped, geometry_msgs::TwistStamped,
               adr_imitation::Action, nav_msgs::Odometry, sensor_msgs::Imu, sensor_msgs::LaserScan,
               geometry_msgs::WrenchStamped, geometry_msgs::Twist, sensor_msgs::Joy,
               tf2_msgs::TFMessage, trajectory_msgs::JointTrajectory>;

/// True for the classes an observation source may read from its own topic (a tf source's
/// TFMessage is fed to a transform buffer instead; Action and JointTrajectory are actions).
template <typename Message>
constexpr bool kIsObservationMessage = !std::is_same_v<Message, adr_imitation::Action> &&
                                       !std::is_same_v<Message, trajectory_msgs::JointTrajectory> &&
                                       !std::is_same_v<Message, tf2_msgs::TFMessage>;

/// True for the classes the action topic may have (action_types()).
template <typename Message>
constexpr bool kIsActionMessage = std::is_same_v<Message, adr_imitation::Action> ||
                                  std::is_same_v<Message, std_msgs::Float64MultiArray> ||
                                  std::is_same_v<Message, geometry_msgs::Twist> ||
                                  std::is_same_v<Message, geometry_msgs::TwistStamped> ||
                                  std::is_same_v<Message, geometry_msgs::WrenchStamped> ||
                                  std::is_same_v<Message, sensor_msgs::JointState> ||
                                  std::is_same_v<Message, trajectory_msgs::JointTrajectory> ||
                                  std::is_same_v<Message, sensor_msgs::Joy>;

/// True for the classes without a std_msgs/Header.
template <typename Message>
constexpr bool kIsHeaderless =
    std::is_same_v<Message, std_msgs::Float64MultiArray> ||
    std::is_same_v<Message, geometry_msgs::Twist> || std::is_same_v<Message, tf2_msgs::TFMessage>;

/// True for the classes with a `data` array of values (Observation, Float64MultiArray, Action).
template <typename Message>
constexpr bool kIsArrayMessage = std::is_same_v<Message, adr_imitation::Observation> ||
                                 std::is_same_v<Message, std_msgs::Float64MultiArray> ||
                                 std::is_same_v<Message, adr_imitation::Action>;

/// The message's header, or nullptr for a class without one (Float64MultiArray, Twist).
template <typename Message>
const std_msgs::Header* header_of(const Message& message) {
  if constexpr (kIsHeaderless<Message>)
    return nullptr;
  else
    return &message.header;
}

/// The length of the message's `data` array for the array classes, of `ranges` for a
/// LaserScan, of axes + buttons for a Joy; 0 for the others.
template <typename Message>
std::size_t array_length_of(const Message& message) {
  if constexpr (kIsArrayMessage<Message>)
    return message.data.size();
  else if constexpr (std::is_same_v<Message, sensor_msgs::LaserScan>)
    return message.ranges.size();
  else if constexpr (std::is_same_v<Message, sensor_msgs::Joy>)
    return message.axes.size() + message.buttons.size();
  else
    return 0;
}

}  // namespace adr_imitation::ingest
