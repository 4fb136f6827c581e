#include "adr_imitation/ingest/bag_ingest.h"

#include <adr_imitation/EpisodeResult.h>
#include <ros/serialization.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <std_msgs/Float64.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <tuple>
#include <type_traits>
#include <unordered_map>

#include "adr_imitation/ingest/bag_check.h"
#include "adr_imitation/ingest/drop_limits.h"
#include "adr_imitation/ingest/message_types.h"

namespace adr_imitation::ingest {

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

constexpr int kReasons = static_cast<int>(PairStatus::kCount);

// what a topic feeds
enum class Role { kObservation, kAction, kEpisode, kReward };

struct TopicRole {
  Role role;
  MessageType type = MessageType::kObservation;  // observation / action
  std::vector<int> sources;                      // observation: source indices
  int report_index = 0;
};

// one source's messages in one bag, in order (non-monotonic ones skipped)
struct Stream {
  std::vector<double> times;
  std::vector<double> values;  // dim per message
  std::vector<ValueStatus> status;
};

struct ActionStream {
  std::vector<double> times;
  std::vector<double> values;
  std::vector<PairStatus> status;  // kOk, kNonMonotonic, kWrongDimension, kNonFinite
  // adr_imitation/Action: the stamp of the observation it answers; NaN for other types
  std::vector<double> answers;
};

// How the actions of one bag were paired and split into episodes.
struct BagPairs {
  std::vector<std::int64_t> kept;                // action indices of the pairs
  std::vector<std::vector<std::size_t>> chosen;  // per source: message index of each pair
  std::vector<PairStatus> outcome;               // per action: kOk or why it was dropped
  std::vector<bool> repeated;                    // per action: a repeated answer, not paired
  std::vector<std::int64_t> action_episode;      // per action: local episode
  std::int64_t episodes = 1;                     // local episodes in the bag
  std::vector<EpisodeGaps> gaps;                 // per local episode
  std::vector<std::int64_t> local;               // per pair: local episode, -1 = no return
  std::vector<std::int64_t> lengths;             // per local episode: pairs
  std::vector<std::int64_t> global;              // per local episode: dataset id, -1 = out
};

std::string format_time(double seconds) {
  char text[64];
  std::snprintf(text, sizeof(text), "%.6f", seconds);
  return text;
}

std::string short_number(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%g", value);
  return text;
}

std::string percent(double fraction) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.1f%%", 100.0 * fraction);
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

// Where a message is, for errors: "bag 'b.bag', topic '/t': message 12 (t=3.000000)".
struct MessagePlace {
  const std::string& prefix;
  const std::string& topic;
  std::int64_t index;
  ros::Time receive;
  std::string text() const {
    return prefix + ", topic '" + topic + "': message " + std::to_string(index) +
           " (t=" + format_time(receive.toSec()) + ")";
  }
};

// The error of an array whose length differs from the one fixed earlier.
std::string dimension_changed(const MessagePlace& place, std::size_t length, int known,
                              bool bag_has_earlier) {
  return place.text() + " has " + std::to_string(length) + " values, " +
         (bag_has_earlier
              ? "earlier messages had " + std::to_string(known) + " (dimension changed mid-bag)"
              : "earlier bags had " + std::to_string(known) + " (dimension differs between bags)") +
         "; set 'dim' in the data spec to drop such messages instead";
}

// the state shared by all bags of one ingestion
class Ingestion {
 public:
  Ingestion(const DataSpec& spec, const std::atomic<bool>* cancel)
      : spec_(spec), composer_(spec), action_(spec.action), cancel_(cancel) {}

  // reads one bag and appends its pairs; "" or the error
  std::string add_bag(const std::string& path, core::Source source, BagReport& report);

  ObservationComposer& composer() { return composer_; }
  ActionExtractor& action() { return action_; }
  std::vector<double> observations, actions, rewards;
  std::vector<std::int64_t> episode_ids;
  std::vector<core::Source> sources;
  std::int64_t next_episode = 0;

 private:
  std::string read_messages(rosbag::Bag& bag, const std::string& path, BagReport& report);
  // the steps of read_messages()
  void assign_roles();
  std::string check_topics(rosbag::Bag& bag, const std::string& prefix, BagReport& report,
                           std::vector<std::string>& topics);
  std::string read_message(const rosbag::MessageInstance& message, const std::string& prefix,
                           BagReport& report);
  void read_marker(const rosbag::MessageInstance& message, const ros::Time& receive);
  template <typename Message>
  std::string read_action(const Message& message, const MessagePlace& place, BagReport& report);
  template <typename Message>
  std::string read_observation(const Message& message, const TopicRole& role,
                               const MessagePlace& place, TopicReport& topic_report,
                               BagReport& report);

  std::string pair_and_split(const std::string& path, core::Source source, BagReport& report);
  // the steps of pair_and_split()
  void pair_actions(BagReport& report, BagPairs& pairs);
  void assign_episodes(BagPairs& pairs);
  void find_gaps(BagPairs& pairs, BagReport& report);
  void select_episodes(BagPairs& pairs, BagReport& report);
  std::vector<double> pair_rewards(const BagPairs& pairs) const;
  const DataSpec& spec_;
  ObservationComposer composer_;
  ActionExtractor action_;
  const std::atomic<bool>* cancel_;

  // which topic plays which role, what type it must have (topic -> type name, md5; "" = any)
  std::map<std::string, TopicRole> roles_;
  std::map<std::string, std::pair<std::string, std::string>> expected_;
  std::unordered_map<std::string, const TopicRole*> role_of_topic_;
  std::map<std::string, bool> marker_has_header_;  // episode topic -> its type has a header
  MessageSet messages_;                            // reused decoding targets
  adr_imitation::EpisodeResult episode_result_;
  std_msgs::Float64 reward_;

  // per bag
  std::set<int> reported_sources_;  // sources (-1: the action) whose first mismatch is reported
  std::vector<Stream> streams_;
  ActionStream action_stream_;
  std::vector<double> marker_times_, marker_returns_;
  std::vector<std::pair<double, double>> reward_messages_;
  std::vector<std::uint8_t> bytes_;
  std::vector<double> scratch_;
};

std::string Ingestion::add_bag(const std::string& path, core::Source source, BagReport& report) {
  report.path = path;
  report.source = source;
  const std::string structure = check_bag_structure(path);
  if (!structure.empty())
    return structure;
  const std::string prefix = "bag '" + path + "': ";
  rosbag::Bag bag;
  try {
    bag.open(path, rosbag::bagmode::Read);
  } catch (const std::exception& e) {
    return prefix + "rosbag cannot read it: " + e.what();
  }
  std::string error;
  try {
    error = read_messages(bag, path, report);
  } catch (const std::exception& e) {
    error = prefix + "reading failed (corrupted bag?): " + e.what();
  }
  bag.close();
  if (!error.empty())
    return error;
  return pair_and_split(path, source, report);
}

// Reads every message of the spec's topics into per-source streams, the action stream, the
// episode markers and the rewards, in bag order. Each message's bytes are bounds-checked
// against its type before they are deserialised.
std::string Ingestion::read_messages(rosbag::Bag& bag, const std::string& path, BagReport& report) {
  const std::string prefix = "bag '" + path + "'";
  if (roles_.empty())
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

  rosbag::View view(bag, rosbag::TopicQuery(topics));
  std::int64_t count = 0;
  for (const rosbag::MessageInstance& message : view) {
    if (cancel_ != nullptr && (++count & 1023) == 0 && cancel_->load())
      return "ingestion cancelled";
    if (std::string error = read_message(message, prefix, report); !error.empty())
      return error;
  }
  return "";
}

// Which topic feeds what (the same for every bag of the ingestion).
void Ingestion::assign_roles() {
  for (int s = 0; s < composer_.num_sources(); ++s) {
    const ObservationSource& source = composer_.source(s);
    TopicRole& role = roles_[source.topic];
    role.role = Role::kObservation;
    role.type = source.type;
    role.sources.push_back(s);
    expected_[source.topic] = {message_type_name(source.type), md5_of_type(source.type)};
  }
  roles_[spec_.action.topic] = {Role::kAction, spec_.action.type, {}, 0};
  expected_[spec_.action.topic] = {message_type_name(spec_.action.type),
                                   md5_of_type(spec_.action.type)};
  if (spec_.episodes.split == EpisodeSplit::kTopic) {
    roles_[spec_.episodes.topic] = {Role::kEpisode, MessageType::kObservation, {}, 0};
    if (spec_.reward.source == RewardSource::kEpisodeReturn)
      expected_[spec_.episodes.topic] = {"adr_imitation/EpisodeResult",
                                         md5_of<adr_imitation::EpisodeResult>()};
    else
      expected_[spec_.episodes.topic] = {"", ""};  // any type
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
  if (spec_.episodes.stamp == StampSource::kHeader && bytes_.size() >= 12) {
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
  const bool inferred = spec_.action.dim == 0 && spec_.action.indices.empty();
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
  if (role.role == Role::kObservation || role.role == Role::kAction)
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

// Step 1 of a bag: pair every action with the newest message of each source at or before it.
// An action answering the same observation as the previous pair is a repeated answer: the
// simulator applied the first one only. An adr_imitation/Action says which observation it
// answers (observation_stamp); for other types an action at the same time as the previous pair
// whose sources' messages are the same ones (a frozen sim clock) is taken as repeated. An
// action pairing with an older observation only because newer ones were lost is not.
void Ingestion::pair_actions(BagReport& report, BagPairs& pairs) {
  const int sources_count = composer_.num_sources();
  const std::int64_t action_count = static_cast<std::int64_t>(action_stream_.times.size());
  const bool first_answer_only = spec_.repeated_observation == RepeatedObservation::kFirstAnswer;
  std::vector<std::size_t> cursor(sources_count, 0);
  std::vector<std::size_t> picks(sources_count, 0);
  pairs.kept.clear();
  pairs.chosen.assign(sources_count, {});
  pairs.outcome.assign(action_count, PairStatus::kOk);
  pairs.repeated.assign(action_count, false);
  for (std::int64_t k = 0; k < action_count; ++k) {
    PairStatus status = action_stream_.status[k];
    const double t = action_stream_.times[k];
    for (int s = 0; s < sources_count && status == PairStatus::kOk; ++s) {
      const Stream& stream = streams_[s];
      std::size_t& p = cursor[s];
      while (p + 1 < stream.times.size() && stream.times[p + 1] <= t)
        ++p;
      const bool have = !stream.times.empty() && stream.times[p] <= t;
      status = pair_rule(have, have ? stream.times[p] : 0.0,
                         have ? stream.status[p] : ValueStatus::kOk, t, spec_.max_slop);
      picks[s] = p;
    }
    pairs.outcome[k] = status;
    if (status != PairStatus::kOk) {
      ++report.dropped[static_cast<int>(status)];
      continue;
    }
    if (first_answer_only && !pairs.kept.empty()) {
      const std::int64_t last = pairs.kept.back();
      const double answers = action_stream_.answers[k];
      bool same = answers == action_stream_.answers[last];
      if (std::isnan(answers)) {
        same = t == action_stream_.times[last];
        for (int s = 0; s < sources_count && same; ++s)
          same = streams_[s].times[picks[s]] == streams_[s].times[pairs.chosen[s].back()];
      }
      if (same) {
        pairs.repeated[k] = true;
        ++report.repeated_answers;
        continue;
      }
    }
    pairs.kept.push_back(k);
    for (int s = 0; s < sources_count; ++s)
      pairs.chosen[s].push_back(picks[s]);
  }
}

// Step 2: the episode of every action of the bag (local index, from 0), and how many episodes
// the bag has. Markers are put in time order first: header stamps need not arrive in order.
void Ingestion::assign_episodes(BagPairs& pairs) {
  const std::int64_t action_count = static_cast<std::int64_t>(action_stream_.times.size());
  pairs.action_episode.assign(action_count, 0);
  pairs.episodes = 1;
  if (spec_.episodes.split == EpisodeSplit::kTopic) {
    if (!std::is_sorted(marker_times_.begin(), marker_times_.end())) {
      std::vector<std::size_t> order(marker_times_.size());
      for (std::size_t i = 0; i < order.size(); ++i)
        order[i] = i;
      std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
        return marker_times_[a] < marker_times_[b];
      });
      std::vector<double> times, returns;
      for (std::size_t i : order) {
        times.push_back(marker_times_[i]);
        if (i < marker_returns_.size())
          returns.push_back(marker_returns_[i]);
      }
      marker_times_.swap(times);
      if (returns.size() == marker_returns_.size())
        marker_returns_.swap(returns);
    }
    pairs.episodes = static_cast<std::int64_t>(marker_times_.size()) + 1;
    for (std::int64_t k = 0; k < action_count; ++k)
      pairs.action_episode[k] =
          std::lower_bound(marker_times_.begin(), marker_times_.end(), action_stream_.times[k]) -
          marker_times_.begin();
  } else if (spec_.episodes.split == EpisodeSplit::kTimeGap) {
    // a new episode where the gap between consecutive paired actions exceeds `gap`; actions
    // without a pair belong to the episode of the pair before them
    std::int64_t episode = 0;
    double last_paired = 0.0;
    bool any_paired = false;
    for (std::int64_t k = 0; k < action_count; ++k) {
      const bool paired = pairs.outcome[k] == PairStatus::kOk && !pairs.repeated[k];
      if (paired) {
        if (any_paired && action_stream_.times[k] - last_paired > spec_.episodes.gap)
          ++episode;
        last_paired = action_stream_.times[k];
        any_paired = true;
      }
      pairs.action_episode[k] = episode;
    }
    pairs.episodes = episode + 1;
  }
}

// Step 3: gaps inside episodes. Intervals between consecutive actions of one episode are
// compared with the bag's median interval (robust to a few gaps); actions dropped for a stale
// observation count as unpaired. Both are reported per episode.
void Ingestion::find_gaps(BagPairs& pairs, BagReport& report) {
  const std::int64_t action_count = static_cast<std::int64_t>(action_stream_.times.size());
  std::vector<double> intervals;
  std::int64_t previous = -1;
  for (std::int64_t k = 0; k < action_count; ++k) {
    if (pairs.outcome[k] == PairStatus::kNonMonotonic)
      continue;
    if (previous >= 0 && pairs.action_episode[previous] == pairs.action_episode[k])
      intervals.push_back(action_stream_.times[k] - action_stream_.times[previous]);
    previous = k;
  }
  double median = 0.0;
  if (!intervals.empty()) {
    std::nth_element(intervals.begin(), intervals.begin() + intervals.size() / 2, intervals.end());
    median = intervals[intervals.size() / 2];
  }
  report.median_action_interval = median;
  pairs.gaps.assign(pairs.episodes, EpisodeGaps{});
  std::vector<bool> seen(pairs.episodes, false);
  previous = -1;
  for (std::int64_t k = 0; k < action_count; ++k) {
    if (pairs.outcome[k] == PairStatus::kNonMonotonic)
      continue;
    const std::int64_t e = pairs.action_episode[k];
    EpisodeGaps& gaps = pairs.gaps[e];
    const double t = action_stream_.times[k];
    if (!seen[e]) {
      seen[e] = true;
      gaps.episode = e;
      gaps.start = t;
    }
    gaps.end = t;
    if (pairs.outcome[k] == PairStatus::kSlopExceeded)
      ++gaps.unpaired_actions;
    if (previous >= 0 && pairs.action_episode[previous] == e && median > 0) {
      const double interval = t - action_stream_.times[previous];
      if (interval > spec_.episodes.action_gap * median) {
        gaps.missing_actions += std::max<std::int64_t>(1, std::llround(interval / median) - 1);
        if (interval > gaps.longest_gap) {
          gaps.longest_gap = interval;
          gaps.longest_gap_at = t;
        }
      }
    }
    previous = k;
  }
}

// Step 4: the dataset episodes: local episode -> global id (-1 = left out), lengths, and the
// per-pair episode (-1 for pairs after the last episode result when returns come from it).
void Ingestion::select_episodes(BagPairs& pairs, BagReport& report) {
  const std::size_t count = pairs.kept.size();
  pairs.local.assign(count, 0);
  for (std::size_t i = 0; i < count; ++i) {
    pairs.local[i] = pairs.action_episode[pairs.kept[i]];
    if (spec_.episodes.split == EpisodeSplit::kTopic &&
        spec_.reward.source == RewardSource::kEpisodeReturn &&
        pairs.local[i] == static_cast<std::int64_t>(marker_times_.size())) {
      pairs.local[i] = -1;
      ++report.dropped_no_episode_return;
    }
  }
  pairs.lengths.assign(pairs.episodes, 0);
  for (std::int64_t e : pairs.local) {
    if (e >= 0)
      ++pairs.lengths[e];
  }
  pairs.global.assign(pairs.episodes, -1);
  for (std::int64_t e = 0; e < pairs.episodes; ++e) {
    const std::int64_t length = pairs.lengths[e];
    if (length == 0)
      continue;
    EpisodeGaps& gaps = pairs.gaps[e];
    gaps.pairs = length;
    const bool has_gap = gaps.missing_actions > 0 || gaps.unpaired_actions > 0;
    if (has_gap) {
      gaps.dropped = spec_.episodes.drop_with_gaps;
      report.gap_episodes.push_back(gaps);
    }
    if (length < spec_.episodes.min_length) {
      report.dropped_short_episodes += length;
      continue;
    }
    if (has_gap && spec_.episodes.drop_with_gaps) {
      report.dropped_gap_episodes += length;
      continue;
    }
    pairs.global[e] = next_episode++;
    report.episode_lengths.push_back(length);
  }
}

// Step 6: per-pair rewards of this bag (empty without a reward source).
std::vector<double> Ingestion::pair_rewards(const BagPairs& pairs) const {
  std::vector<double> rewards;
  if (spec_.reward.source == RewardSource::kNone)
    return rewards;
  const std::size_t count = pairs.kept.size();
  rewards.assign(count, 0.0);
  if (spec_.reward.source == RewardSource::kEpisodeReturn) {
    for (std::size_t i = 0; i < count; ++i) {
      const std::int64_t e = pairs.local[i];
      if (e >= 0 && pairs.global[e] >= 0)
        rewards[i] = marker_returns_[e] / static_cast<double>(pairs.lengths[e]);
    }
    return rewards;
  }
  std::vector<double> times(count);
  for (std::size_t i = 0; i < count; ++i)
    times[i] = action_stream_.times[pairs.kept[i]];
  for (const auto& [time, value] : reward_messages_) {
    const auto it = std::upper_bound(times.begin(), times.end(), time);
    if (it == times.begin())
      continue;
    rewards[(it - times.begin()) - 1] += value;
  }
  return rewards;
}

std::string Ingestion::pair_and_split(const std::string& path, core::Source source,
                                      BagReport& report) {
  const std::string prefix = "bag '" + path + "'";
  report.actions = static_cast<std::int64_t>(action_stream_.times.size());
  if (report.actions == 0)
    return prefix + ", topic '" + spec_.action.topic + "': no action messages";
  BagPairs pairs;
  pair_actions(report, pairs);
  assign_episodes(pairs);
  find_gaps(pairs, report);
  select_episodes(pairs, report);
  const std::string error = check_bag_drops(prefix, report, spec_.max_dropped_fraction);
  if (!error.empty())
    return error;
  const std::vector<double> bag_rewards = pair_rewards(pairs);

  // append the kept pairs
  const int sources_count = composer_.num_sources();
  const int action_dim = action_.dimension();
  for (std::size_t i = 0; i < pairs.kept.size(); ++i) {
    const std::int64_t e = pairs.local[i];
    if (e < 0 || pairs.global[e] < 0)
      continue;
    for (int s = 0; s < sources_count; ++s) {
      const int dim = composer_.source_dimension(s);
      const double* values = streams_[s].values.data() + pairs.chosen[s][i] * dim;
      observations.insert(observations.end(), values, values + dim);
    }
    const double* values = action_stream_.values.data() + pairs.kept[i] * action_dim;
    actions.insert(actions.end(), values, values + action_dim);
    episode_ids.push_back(pairs.global[e]);
    sources.push_back(source);
    if (!bag_rewards.empty())
      rewards.push_back(bag_rewards[i]);
    ++report.pairs;
  }
  return "";
}

std::string describe_gaps(const EpisodeGaps& gaps) {
  char text[256];
  std::snprintf(text, sizeof(text),
                "episode %lld (t %.3f-%.3f, %lld pairs): ", static_cast<long long>(gaps.episode),
                gaps.start, gaps.end, static_cast<long long>(gaps.pairs));
  std::string out = text;
  if (gaps.missing_actions > 0) {
    std::snprintf(text, sizeof(text), "%lld actions missing (longest gap %.3f s, ending at t %.3f)",
                  static_cast<long long>(gaps.missing_actions), gaps.longest_gap,
                  gaps.longest_gap_at);
    out += text;
  }
  if (gaps.unpaired_actions > 0)
    out += std::string(gaps.missing_actions > 0 ? ", " : "") +
           std::to_string(gaps.unpaired_actions) +
           " actions without an observation within max_slop";
  if (gaps.dropped)
    out += "; dropped";
  return out;
}

void append_ranges(std::ostringstream& out, const std::vector<std::string>& names,
                   const Eigen::VectorXd& low, const Eigen::VectorXd& high,
                   const std::vector<int>& constant) {
  for (Eigen::Index i = 0; i < low.size(); ++i) {
    const bool is_constant = std::find(constant.begin(), constant.end(), i) != constant.end();
    char line[256];
    std::snprintf(line, sizeof(line), "    [%2ld] %-40s min %12.6g  max %12.6g%s\n",
                  static_cast<long>(i),
                  i < static_cast<Eigen::Index>(names.size()) ? names[i].c_str() : "?", low[i],
                  high[i], is_constant ? "  CONSTANT" : "");
    out << line;
  }
}

}  // namespace

std::int64_t BagReport::total_dropped() const {
  std::int64_t total = dropped_no_episode_return;
  for (int r = 1; r < kReasons; ++r)
    total += dropped[r];
  return total;
}

std::int64_t IngestionReport::messages() const {
  std::int64_t total = 0;
  for (const BagReport& bag : bags) {
    for (const TopicReport& topic : bag.topics)
      total += topic.messages;
  }
  return total;
}

std::int64_t IngestionReport::actions() const {
  std::int64_t total = 0;
  for (const BagReport& bag : bags)
    total += bag.actions;
  return total;
}

std::int64_t IngestionReport::pairs() const {
  std::int64_t total = 0;
  for (const BagReport& bag : bags)
    total += bag.pairs;
  return total;
}

std::int64_t IngestionReport::dropped() const {
  std::int64_t total = 0;
  for (const BagReport& bag : bags)
    total += bag.total_dropped();
  return total;
}

std::string IngestionReport::to_text() const {
  std::ostringstream out;
  out << "ingestion report\n";
  for (const BagReport& bag : bags) {
    out << "bag " << bag.path << " ("
        << (bag.source == core::Source::kDemonstration ? "demonstration" : "suboptimal") << ")\n";
    for (const TopicReport& topic : bag.topics) {
      out << "  topic " << topic.topic << " [" << topic.type << "]: " << topic.messages
          << " messages";
      if (topic.non_monotonic > 0)
        out << ", " << topic.non_monotonic << " skipped (non-monotonic stamps)";
      out << "\n";
    }
    out << "  actions " << bag.actions << ", pairs " << bag.pairs << ", dropped "
        << bag.total_dropped();
    for (int r = 1; r < kReasons; ++r)
      out << (r == 1 ? " (" : ", ") << pair_status_name(static_cast<PairStatus>(r)) << " "
          << bag.dropped[r];
    out << ", no_episode_return " << bag.dropped_no_episode_return << ")";
    if (bag.dropped_short_episodes > 0)
      out << "; " << bag.dropped_short_episodes << " pairs in episodes below min_length";
    if (bag.dropped_gap_episodes > 0)
      out << "; " << bag.dropped_gap_episodes << " pairs in episodes with gaps (drop_with_gaps)";
    if (bag.repeated_answers > 0)
      out << "\n  repeated answers " << bag.repeated_answers
          << " (actions answering an observation already paired; not paired)";
    if (!bag.gap_episodes.empty()) {
      out << "\n  episodes with gaps " << bag.gap_episodes.size() << " (median action interval "
          << short_number(bag.median_action_interval) << " s):";
      for (std::size_t i = 0; i < bag.gap_episodes.size() && i < 20; ++i)
        out << "\n    " << describe_gaps(bag.gap_episodes[i]);
      if (bag.gap_episodes.size() > 20)
        out << "\n    ... " << bag.gap_episodes.size() - 20 << " more";
    }
    for (const auto& problem : bag.problems)
      out << "\n  first mismatch: " << problem;
    if (!bag.first_absurd.empty())
      out << "\n  first absurd value: " << bag.first_absurd;
    out << "\n  episodes " << bag.episode_lengths.size() << ", lengths";
    for (std::size_t i = 0; i < bag.episode_lengths.size() && i < 50; ++i)
      out << " " << bag.episode_lengths[i];
    if (bag.episode_lengths.size() > 50)
      out << " ...";
    out << "\n";
  }
  const std::int64_t total_actions = actions();
  out << "total: " << bags.size() << " bags, " << messages() << " messages, " << total_actions
      << " actions, " << pairs() << " pairs (demonstration " << summary.demonstration_samples
      << ", suboptimal " << summary.suboptimal_samples << "), dropped " << dropped() << " ("
      << percent(total_actions > 0 ? static_cast<double>(dropped()) / total_actions : 0.0) << ")\n";
  out << "episodes: " << summary.episodes << " (demonstration " << summary.demonstration_episodes
      << ")";
  if (summary.has_rewards)
    out << ", mean return demonstration " << summary.mean_demonstration_return << ", suboptimal "
        << summary.mean_suboptimal_return;
  out << "\n";
  char timing[64];
  std::snprintf(timing, sizeof(timing), "ingestion time: %.3f s\n", seconds);
  out << timing;
  if (summary.samples > 0) {
    out << "observation ranges (" << summary.observation_min.size() << " dimensions):\n";
    append_ranges(out, observation_names, summary.observation_min, summary.observation_max,
                  constant_observations);
    out << "action ranges (" << summary.action_min.size() << " dimensions):\n";
    append_ranges(out, action_names, summary.action_min, summary.action_max, constant_actions);
  }
  out << "constant dimensions: ";
  if (constant_observations.empty() && constant_actions.empty())
    out << "none";
  for (int i : constant_observations)
    out << "observation[" << i << "] ";
  for (int i : constant_actions)
    out << "action[" << i << "] ";
  out << "\n";
  for (const std::string& warning : warnings)
    out << "warning: " << warning << "\n";
  return out.str();
}

core::Metrics IngestionReport::metrics() const {
  core::Metrics out;
  out.emplace_back("ingest_bags", static_cast<double>(bags.size()));
  out.emplace_back("ingest_messages", static_cast<double>(messages()));
  out.emplace_back("ingest_actions", static_cast<double>(actions()));
  out.emplace_back("ingest_pairs", static_cast<double>(pairs()));
  out.emplace_back("ingest_dropped", static_cast<double>(dropped()));
  for (int r = 1; r < kReasons; ++r) {
    std::int64_t total = 0;
    for (const BagReport& bag : bags)
      total += bag.dropped[r];
    out.emplace_back(std::string("ingest_dropped_") + pair_status_name(static_cast<PairStatus>(r)),
                     static_cast<double>(total));
  }
  std::int64_t no_return = 0;
  for (const BagReport& bag : bags)
    no_return += bag.dropped_no_episode_return;
  out.emplace_back("ingest_dropped_no_episode_return", static_cast<double>(no_return));
  std::int64_t repeated = 0, gap_episodes = 0, gap_pairs = 0;
  for (const BagReport& bag : bags) {
    repeated += bag.repeated_answers;
    gap_episodes += static_cast<std::int64_t>(bag.gap_episodes.size());
    gap_pairs += bag.dropped_gap_episodes;
  }
  out.emplace_back("ingest_repeated_answers", static_cast<double>(repeated));
  out.emplace_back("ingest_gap_episodes", static_cast<double>(gap_episodes));
  out.emplace_back("ingest_dropped_gap_episodes", static_cast<double>(gap_pairs));
  out.emplace_back("ingest_episodes", static_cast<double>(summary.episodes));
  out.emplace_back("ingest_constant_dimensions",
                   static_cast<double>(constant_observations.size() + constant_actions.size()));
  out.emplace_back("ingest_seconds", seconds);
  return out;
}

IngestionResult ingest_bags(const DataSpec& spec,
                            const std::vector<std::string>& demonstration_bags,
                            const std::vector<std::string>& suboptimal_bags,
                            const std::atomic<bool>* cancel) {
  const auto start = std::chrono::steady_clock::now();
  IngestionResult result;
  if (demonstration_bags.empty()) {
    result.error = "no demonstration data: no demonstration bags were given";
    return result;
  }
  Ingestion ingestion(spec, cancel);
  std::vector<std::pair<std::string, core::Source>> bags;
  for (const std::string& path : demonstration_bags)
    bags.emplace_back(path, core::Source::kDemonstration);
  for (const std::string& path : suboptimal_bags)
    bags.emplace_back(path, core::Source::kSuboptimal);
  for (const auto& [path, source] : bags) {
    BagReport report;
    const std::string error = ingestion.add_bag(path, source, report);
    result.report.bags.push_back(report);
    if (!error.empty()) {
      result.error = error;
      return result;
    }
  }
  result.error = check_overall_drops(result.report, spec.max_dropped_fraction);
  if (!result.error.empty())
    return result;

  // the dataset
  ObservationComposer& composer = ingestion.composer();
  const int observation_dim = composer.dimension();
  const int action_dim = ingestion.action().dimension();
  const auto size = static_cast<Eigen::Index>(ingestion.episode_ids.size());
  core::Dataset& dataset = result.dataset;
  dataset.observations =
      Eigen::Map<const Eigen::MatrixXd>(ingestion.observations.data(), observation_dim, size);
  std::vector<double>().swap(ingestion.observations);
  dataset.actions = Eigen::Map<const Eigen::MatrixXd>(ingestion.actions.data(), action_dim, size);
  std::vector<double>().swap(ingestion.actions);
  dataset.episode_ids = std::move(ingestion.episode_ids);
  dataset.sources = std::move(ingestion.sources);
  dataset.rewards = std::move(ingestion.rewards);

  // the spec with every dimension explicit
  result.resolved_spec = spec;
  for (int s = 0; s < composer.num_sources(); ++s) {
    ObservationSource& source = result.resolved_spec.observation[s];
    if (source.indices.empty() && source.dim == 0)
      source.dim = composer.source_dimension(s);
  }
  if (result.resolved_spec.action.indices.empty() && result.resolved_spec.action.dim == 0)
    result.resolved_spec.action.dim = action_dim;

  IngestionReport& report = result.report;
  report.observation_names = composer.value_names();
  for (int k = 0; k < action_dim; ++k) {
    const int index = spec.action.indices.empty() ? k : spec.action.indices[k];
    report.action_names.push_back(spec.action.topic + ":data[" + std::to_string(index) + "]");
  }
  report.summary = core::summarize(dataset);
  const core::ValidationLimits limits;
  if (dataset.size() > 0) {
    for (int i = 0; i < observation_dim; ++i) {
      if (report.summary.observation_max[i] - report.summary.observation_min[i] <
          limits.constant_tolerance)
        report.constant_observations.push_back(i);
    }
    for (int i = 0; i < action_dim; ++i) {
      if (report.summary.action_max[i] - report.summary.action_min[i] < limits.constant_tolerance)
        report.constant_actions.push_back(i);
    }
  }
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (report.summary.demonstration_samples == 0) {
    result.error = "no demonstration data: the demonstration bags produced no pairs";
    return result;
  }
  const core::ValidationReport validation = core::validate(dataset, limits);
  report.warnings = validation.warnings;
  for (const BagReport& bag : report.bags) {
    if (bag.gap_episodes.empty())
      continue;
    std::int64_t missing = 0, unpaired = 0;
    for (const EpisodeGaps& gaps : bag.gap_episodes) {
      missing += gaps.missing_actions;
      unpaired += gaps.unpaired_actions;
    }
    report.warnings.push_back(
        "bag '" + bag.path + "': " + std::to_string(bag.gap_episodes.size()) +
        " episodes have gaps (" + std::to_string(missing) + " actions missing, " +
        std::to_string(unpaired) + " without an observation within max_slop)" +
        (spec.episodes.drop_with_gaps ? ", dropped"
                                      : "; kept (episodes.drop_with_gaps: true leaves them out)") +
        "; first: " + describe_gaps(bag.gap_episodes.front()));
  }
  if (!validation.ok()) {
    result.error = "the ingested dataset is invalid:\n" + validation.to_string();
    // where the first absurd values came from
    for (const BagReport& bag : report.bags) {
      if (!bag.first_absurd.empty())
        result.error += "\n  at " + bag.first_absurd;
    }
    return result;
  }
  result.ok = true;
  return result;
}

}  // namespace adr_imitation::ingest
