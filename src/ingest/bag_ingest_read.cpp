// Reading the bags: the topics' roles, their connections checked against the expected types and
// md5sums, and every message's bytes bounds-checked, decoded and appended to the per-source
// streams, the action stream, the episode markers and the rewards.
#include <ros/serialization.h>
#include <rosbag/view.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <type_traits>

#include "adr_imitation/ingest/bag_check.h"
#include "adr_imitation/ingest/transform_lookup.h"
#include "bag_ingest_state.h"

namespace adr_imitation::ingest::detail {

namespace {

// Index of the first of `count` values above the absurd-magnitude limit, or -1.
int first_absurd(const double* values, int count) {
  for (int k = 0; k < count; ++k) {
    if (std::abs(values[k]) > core::ValidationLimits{}.absurd_magnitude)
      return k;
  }
  return -1;
}

// "<where>: value 1e+30 in <field> (above the absurd-magnitude limit; the run is refused)"
std::string describe_absurd(const std::string& where, double value, const std::string& field) {
  char text[32];
  std::snprintf(text, sizeof(text), "%g", value);
  return where + ": value " + text + " in " + field +
         " (above the absurd-magnitude limit; the run is refused)";
}

// True when a message definition's first field is a std_msgs/Header ("Header header").
bool has_header(const std::string& definition) {
  std::size_t start = 0;
  while (start < definition.size()) {
    std::size_t end = definition.find('\n', start);
    if (end == std::string::npos)
      end = definition.size();
    std::string line = definition.substr(start, end - start);
    start = end + 1;
    const std::size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#')
      continue;
    line = line.substr(first);
    return line.rfind("Header ", 0) == 0 || line.rfind("std_msgs/Header ", 0) == 0;
  }
  return false;
}

std::string format_time(double seconds) {
  char text[64];
  std::snprintf(text, sizeof(text), "%.6f", seconds);
  return text;
}

template <typename T>
const char* md5_of() {
  return ros::message_traits::MD5Sum<T>::value();
}

const char* md5_of_type(MessageType type) {
  return visit_message_type(type, [](auto tag) { return md5_of<typename decltype(tag)::type>(); });
}

// deserialises a message from checked bytes
template <typename T>
void decode(const std::vector<std::uint8_t>& bytes, T& msg) {
  ros::serialization::IStream stream(const_cast<std::uint8_t*>(bytes.data()),
                                     static_cast<std::uint32_t>(bytes.size()));
  ros::serialization::deserialize(stream, msg);
}

// The error of an array whose length differs from the one fixed earlier.
std::string dimension_changed(const MessagePlace& place, std::size_t length, int known,
                              bool bag_has_earlier) {
  return place.text() + " has " + std::to_string(length) + " values, " +
         (bag_has_earlier
              ? "earlier messages had " + std::to_string(known) + " (dimension changed mid-bag)"
              : "earlier bags had " + std::to_string(known) + " (dimension differs between bags)") +
         "; set 'dim' in the data spec to drop such messages instead";
}

}  // namespace

std::string MessagePlace::text() const {
  return prefix + ", topic '" + topic + "': message " + std::to_string(index) +
         " (t=" + format_time(receive.toSec()) + ")";
}

// Reads every message of the spec's topics into per-source streams, the action stream, the
// episode markers and the rewards, in bag order. Each message's bytes are bounds-checked
// against its type before they are deserialised.
std::string Ingestion::read_messages(rosbag::Bag& bag, const std::string& path, BagReport& report) {
  const std::string prefix = "bag '" + path + "'";
  if (!roles_assigned_ || roles_source_ != source_)
    assign_roles();
  std::vector<std::string> topics;
  if (std::string error = check_topics(bag, prefix, report, topics); !error.empty())
    return error;

  reported_sources_.clear();
  streams_.assign(composer_.num_sources(), Stream{});
  action_stream_ = ActionStream{};
  marker_times_.clear();
  marker_returns_.clear();
  reward_messages_.clear();
  rejected_transforms_ = 0;
  bool reads_tf = false;
  for (int s = 0; s < composer_.num_sources(); ++s)
    reads_tf |= composer_.source(s).type == MessageType::kTfMessage;
  // every transform of the bag stays in the buffer (a bag is read in one pass)
  transforms_ = reads_tf ? std::make_unique<tf2::BufferCore>(ros::Duration(1e7)) : nullptr;
  transform_stamps_.clear();

  rosbag::View view(bag, rosbag::TopicQuery(topics));
  std::int64_t count = 0;
  for (const rosbag::MessageInstance& message : view) {
    if (cancel_ != nullptr && (++count & 1023) == 0 && cancel_->load())
      return "ingestion cancelled";
    if (std::string error = read_message(message, prefix, report); !error.empty())
      return error;
  }
  if (transforms_)
    look_up_transforms(prefix, report);
  return "";
}

// A tf message: every transform into the bag's buffer (static ones from the static topic).
std::string Ingestion::read_transforms(const MessagePlace& place, const TopicRole& role,
                                       BagReport& report) {
  tf2_msgs::TFMessage& decoded = std::get<tf2_msgs::TFMessage>(messages_);
  decode(bytes_, decoded);
  for (const geometry_msgs::TransformStamped& transform : decoded.transforms) {
    // tf2 refuses (and logs) a NaN, an empty or an unnormalised transform: count them instead
    const auto& q = transform.transform.rotation;
    const auto& t = transform.transform.translation;
    const double norm = q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w;
    const bool valid = std::isfinite(t.x + t.y + t.z) && std::isfinite(norm) &&
                       std::abs(norm - 1.0) < 1e-2 && !transform.child_frame_id.empty() &&
                       !transform.header.frame_id.empty() &&
                       transform.child_frame_id != transform.header.frame_id;
    if (!valid || !transforms_->setTransform(transform, "bag", role.static_transforms)) {
      if (rejected_transforms_++ == 0)
        report.problems.push_back(place.text() + ": transform '" + transform.header.frame_id +
                                  "' -> '" + transform.child_frame_id +
                                  "' is invalid (NaN, unnormalised rotation or empty frame); "
                                  "such transforms are skipped");
    } else if (!role.static_transforms) {
      transform_stamps_.add(transform);  // for the lookups' gap rule
    }
  }
  return "";
}

void Ingestion::look_up_transforms(const std::string& prefix, BagReport& report) {
  geometry_msgs::TransformStamped transform;
  std::string error;
  for (int s = 0; s < composer_.num_sources(); ++s) {
    const ObservationSource& source = composer_.source(s);
    if (source.type != MessageType::kTfMessage)
      continue;
    Stream& stream = streams_[s];
    const int dim = composer_.source_dimension(s);
    if (scratch_.size() < static_cast<std::size_t>(dim))
      scratch_.resize(dim);
    std::int64_t failed = 0;
    std::string first_failure;
    for (const double time : action_stream_.times) {
      const double at = time + source.time_offset;
      if (!stream.times.empty() && at == stream.times.back())
        continue;  // repeated answers: one lookup
      ValueStatus status = ValueStatus::kNoTransform;
      if (lookup_transform(*transforms_, source, at, spec_.max_slop, &transform, &error,
                           &transform_stamps_))
        status = composer_.extract(s, transform, scratch_.data());
      else if (failed++ == 0)
        first_failure = format_time(at) + ": " + error;
      stream.times.push_back(at);
      stream.status.push_back(status);
      for (int k = 0; k < dim; ++k)
        stream.values.push_back(status == ValueStatus::kOk ? scratch_[k] : 0.0);
    }
    if (failed > 0)
      report.problems.push_back(
          prefix + ", tf source '" + source.target_frame + "' <- '" + source.source_frame +
          "': no transform for " + std::to_string(failed) + " of " +
          std::to_string(stream.times.size()) + " action times (first at t=" + first_failure + ")");
  }
}

// Which topic feeds what, for the bags of one role (the marker topic is read only where the
// role splits at it).
void Ingestion::assign_roles() {
  roles_.clear();
  expected_.clear();
  role_of_topic_.clear();
  roles_assigned_ = true;
  roles_source_ = source_;
  const EpisodeSpec& split = episodes();
  optional_topics_.clear();
  for (int s = 0; s < composer_.num_sources(); ++s) {
    const ObservationSource& source = composer_.source(s);
    TopicRole& role = roles_[source.topic];
    role.role = source.type == MessageType::kTfMessage ? Role::kTransform : Role::kObservation;
    role.type = source.type;
    role.sources.push_back(s);
    expected_[source.topic] = {message_type_name(source.type), md5_of_type(source.type)};
    if (source.type == MessageType::kTfMessage) {
      // the static transforms beside the dynamic ones: /tf -> /tf_static
      const std::string static_topic = source.topic + "_static";
      roles_[static_topic] = {Role::kTransform, source.type, {}, 0, true};
      expected_[static_topic] = expected_[source.topic];
      optional_topics_.insert(static_topic);
    }
  }
  roles_[spec_.action.topic] = {Role::kAction, spec_.action.type, {}, 0};
  expected_[spec_.action.topic] = {message_type_name(spec_.action.type),
                                   md5_of_type(spec_.action.type)};
  if (split.split == EpisodeSplit::kTopic) {
    roles_[split.topic] = {Role::kEpisode, MessageType::kObservation, {}, 0};
    if (spec_.reward.source == RewardSource::kEpisodeReturn)
      expected_[split.topic] = {"adr_imitation/EpisodeResult",
                                md5_of<adr_imitation::EpisodeResult>()};
    else
      expected_[split.topic] = {"", ""};  // any type
  }
  if (spec_.reward.source == RewardSource::kTopic) {
    roles_[spec_.reward.topic] = {Role::kReward, MessageType::kObservation, {}, 0};
    expected_[spec_.reward.topic] = {"std_msgs/Float64", md5_of<std_msgs::Float64>()};
  }
  for (const auto& [topic, role] : roles_)
    role_of_topic_[topic] = &role;
}

// Every topic of the spec must be in the bag with the expected type and md5sum; lists them in
// `topics` and gives each its TopicReport.
std::string Ingestion::check_topics(rosbag::Bag& bag, const std::string& prefix, BagReport& report,
                                    std::vector<std::string>& topics) {
  rosbag::View everything(bag);
  std::map<std::string, std::vector<const rosbag::ConnectionInfo*>> connections;
  for (const rosbag::ConnectionInfo* info : everything.getConnections())
    connections[info->topic].push_back(info);
  for (const auto& [topic, type] : expected_) {
    auto it = connections.find(topic);
    if (it == connections.end() && optional_topics_.count(topic))
      continue;
    if (it == connections.end()) {
      std::string present;
      for (const auto& [name, list] : connections)
        present += (present.empty() ? "" : ", ") + name;
      return prefix + ": topic '" + topic +
             "' not found (the bag has: " + (present.empty() ? "no topics" : present) + ")";
    }
    for (const rosbag::ConnectionInfo* info : it->second) {
      if (!type.first.empty() && info->datatype != type.first)
        return prefix + ", topic '" + topic + "': wrong message type " + info->datatype +
               " (the data spec expects " + type.first + ")";
      if (!type.second.empty() && info->md5sum != type.second)
        return prefix + ", topic '" + topic + "': message type " + info->datatype + " has md5sum " +
               info->md5sum + ", this build expects " + type.second +
               " (recorded with another version of the message)";
    }
    TopicReport topic_report;
    topic_report.topic = topic;
    topic_report.type = it->second.front()->datatype;
    roles_[topic].report_index = static_cast<int>(report.topics.size());
    report.topics.push_back(topic_report);
    topics.push_back(topic);
  }
  return "";
}

// An episode marker: its header stamp (the first field of a type with a header: seq, then the
// stamp's sec and nsec) unless the spec asks for the receive time; its return when rewards
// come from episode results.
void Ingestion::read_marker(const rosbag::MessageInstance& message, const ros::Time& receive) {
  double marker_time = receive.toSec();
  if (episodes().stamp == StampSource::kHeader && bytes_.size() >= 12) {
    const std::string& topic = message.getTopic();
    auto known = marker_has_header_.find(topic);
    if (known == marker_has_header_.end())
      known = marker_has_header_.emplace(topic, has_header(message.getMessageDefinition())).first;
    if (known->second) {
      std::uint32_t sec = 0, nsec = 0;
      std::memcpy(&sec, bytes_.data() + 4, 4);
      std::memcpy(&nsec, bytes_.data() + 8, 4);
      if (sec != 0 || nsec != 0)
        marker_time = static_cast<double>(sec) + 1e-9 * static_cast<double>(nsec);
    }
  }
  marker_times_.push_back(marker_time);
  if (spec_.reward.source == RewardSource::kEpisodeReturn) {
    decode(bytes_, episode_result_);
    marker_returns_.push_back(episode_result_.episode_return);
  }
}

// An action message: its time, values and status appended to the action stream. A message
// whose stamp goes back is kept as non-monotonic (dropped later) without moving the time.
template <typename Message>
std::string Ingestion::read_action(const Message& message, const MessagePlace& place,
                                   BagReport& report) {
  const std::size_t array_length = array_length_of(message);
  const double time = action_.message_time(message, place.receive);
  // an array action whose length the spec leaves open (the other types have a fixed layout)
  const bool inferred =
      kIsArrayMessage<Message> && spec_.action.dim == 0 && spec_.action.indices.empty();
  if (inferred && action_.dimension() > 0 &&
      array_length != static_cast<std::size_t>(action_.dimension()))
    return dimension_changed(place, array_length, action_.dimension(),
                             !action_stream_.times.empty());
  scratch_.resize(std::max<std::size_t>(array_length, action_.dimension()));
  PairStatus status = PairStatus::kOk;
  if (!action_stream_.times.empty() && time < action_stream_.times.back()) {
    status = PairStatus::kNonMonotonic;
  } else {
    const ValueStatus value = action_.extract(message, scratch_.data());
    status = value == ValueStatus::kOk               ? PairStatus::kOk
             : value == ValueStatus::kWrongDimension ? PairStatus::kWrongDimension
                                                     : PairStatus::kNonFinite;
  }
  if (action_.dimension() == 0)
    return place.text() + " is an empty action";
  if (status == PairStatus::kWrongDimension && reported_sources_.insert(-1).second) {
    if (const std::string why = action_.describe_mismatch(message); !why.empty())
      report.problems.push_back(place.text() + ": " + why);
  }
  if (status != PairStatus::kNonMonotonic || action_stream_.times.empty())
    action_stream_.times.push_back(time);
  else
    action_stream_.times.push_back(action_stream_.times.back());
  action_stream_.status.push_back(status);
  if constexpr (std::is_same_v<Message, adr_imitation::Action>)
    action_stream_.answers.push_back(seconds_of(message.observation_stamp));
  else
    action_stream_.answers.push_back(std::numeric_limits<double>::quiet_NaN());
  if (status == PairStatus::kOk && report.first_absurd.empty()) {
    if (const int k = first_absurd(scratch_.data(), action_.dimension()); k >= 0)
      report.first_absurd =
          describe_absurd(place.text(), scratch_[k], "action[" + std::to_string(k) + "]");
  }
  for (int k = 0; k < action_.dimension(); ++k)
    action_stream_.values.push_back(status == PairStatus::kOk ? scratch_[k] : 0.0);
  return "";
}

// An observation message: appended to the stream of every source reading its topic. A message
// whose stamp goes back is skipped and counted.
template <typename Message>
std::string Ingestion::read_observation(const Message& message, const TopicRole& role,
                                        const MessagePlace& place, TopicReport& topic_report,
                                        BagReport& report) {
  const std::size_t array_length = array_length_of(message);
  for (int s : role.sources) {
    Stream& stream = streams_[s];
    const ObservationSource& source = composer_.source(s);
    const double time = composer_.message_time(s, header_of(message), place.receive);
    if (!stream.times.empty() && time < stream.times.back()) {
      ++topic_report.non_monotonic;
      continue;
    }
    const int known = composer_.source_dimension(s);
    if (kIsArrayMessage<Message> && source.dim == 0 && source.indices.empty() && known > 0 &&
        array_length != static_cast<std::size_t>(known))
      return dimension_changed(place, array_length, known, !stream.times.empty());
    scratch_.resize(std::max<std::size_t>(array_length, known) + 16);
    const ValueStatus status = composer_.extract(s, message, scratch_.data());
    if (status == ValueStatus::kWrongDimension && reported_sources_.insert(s).second) {
      const std::string why = composer_.describe_mismatch(s, message);
      if (!why.empty())
        report.problems.push_back(place.text() + ": " + why);
    }
    const int dim = composer_.source_dimension(s);
    if (dim == 0)
      return place.text() + " is an empty array";
    if (status == ValueStatus::kOk && report.first_absurd.empty()) {
      if (const int k = first_absurd(scratch_.data(), dim); k >= 0) {
        const std::vector<std::string> names = composer_.value_names();
        const auto index = static_cast<std::size_t>(composer_.source_offset(s) + k);
        report.first_absurd = describe_absurd(
            place.text(), scratch_[k], index < names.size() ? names[index] : std::string("?"));
      }
    }
    stream.times.push_back(time);
    stream.status.push_back(status);
    for (int k = 0; k < dim; ++k)
      stream.values.push_back(status == ValueStatus::kOk ? scratch_[k] : 0.0);
  }
  return "";
}

// One message: its bytes checked, then handed to its role's reader.
std::string Ingestion::read_message(const rosbag::MessageInstance& message,
                                    const std::string& prefix, BagReport& report) {
  const std::string& topic = message.getTopic();
  const TopicRole& role = *role_of_topic_.at(topic);
  TopicReport& topic_report = report.topics[role.report_index];
  const ros::Time receive = message.getTime();
  const MessagePlace place{prefix, topic, topic_report.messages++, receive};
  // the bytes, bounds-checked before deserialisation
  const std::uint32_t size = message.size();
  bytes_.resize(size);
  ros::serialization::OStream out(bytes_.data(), size);
  message.write(out);
  WireType wire = WireType::kObservation;
  if (role.role == Role::kObservation || role.role == Role::kAction ||
      role.role == Role::kTransform)
    wire = wire_type_of(role.type);
  else if (role.role == Role::kEpisode)
    wire = WireType::kEpisodeResult;
  else
    wire = WireType::kFloat64;
  const bool check_bytes =
      role.role != Role::kEpisode || spec_.reward.source == RewardSource::kEpisodeReturn;
  if (check_bytes && !check_message_bytes(wire, bytes_.data(), bytes_.size()))
    return place.text() + " is corrupted (its serialized form does not match " + topic_report.type +
           ")";

  if (role.role == Role::kEpisode) {
    read_marker(message, receive);
    return "";
  }
  if (role.role == Role::kTransform)
    return read_transforms(place, role, report);
  if (role.role == Role::kReward) {
    decode(bytes_, reward_);
    reward_messages_.emplace_back(receive.toSec() + spec_.reward.time_offset, reward_.data);
    return "";
  }
  return visit_message_type(role.type, [&](auto tag) -> std::string {
    using Message = typename decltype(tag)::type;
    Message& decoded = std::get<Message>(messages_);
    decode(bytes_, decoded);
    if (role.role == Role::kAction) {
      if constexpr (kIsActionMessage<Message>)
        return read_action(decoded, place, report);
    } else if constexpr (kIsObservationMessage<Message>) {
      return read_observation(decoded, role, place, topic_report, report);
    }
    return place.text() + ": type " + topic_report.type + " cannot play this role";
  });
}

}  // namespace adr_imitation::ingest::detail
