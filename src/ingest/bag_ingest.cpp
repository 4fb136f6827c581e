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
#include <map>
#include <set>
#include <sstream>
#include <unordered_map>

#include "adr_imitation/ingest/bag_check.h"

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
  switch (type) {
    case MessageType::kJointState:
      return md5_of<sensor_msgs::JointState>();
    case MessageType::kObservation:
      return md5_of<adr_imitation::Observation>();
    case MessageType::kFloat64MultiArray:
      return md5_of<std_msgs::Float64MultiArray>();
    case MessageType::kPoseStamped:
      return md5_of<geometry_msgs::PoseStamped>();
    case MessageType::kPointStamped:
      return md5_of<geometry_msgs::PointStamped>();
    case MessageType::kTwistStamped:
      return md5_of<geometry_msgs::TwistStamped>();
    case MessageType::kAction:
      return md5_of<adr_imitation::Action>();
  }
  return "";
}

// deserialises a message from checked bytes
template <typename T>
void decode(const std::vector<std::uint8_t>& bytes, T& msg) {
  ros::serialization::IStream stream(const_cast<std::uint8_t*>(bytes.data()),
                                     static_cast<std::uint32_t>(bytes.size()));
  ros::serialization::deserialize(stream, msg);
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
  std::string pair_and_split(const std::string& path, core::Source source, BagReport& report);
  const DataSpec& spec_;
  ObservationComposer composer_;
  ActionExtractor action_;
  const std::atomic<bool>* cancel_;

  // per bag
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

std::string Ingestion::read_messages(rosbag::Bag& bag, const std::string& path, BagReport& report) {
  const std::string prefix = "bag '" + path + "'";
  std::set<int> reported_sources;  // sources whose first mismatch is in report.problems
  std::map<std::string, bool> marker_has_header;  // episode topic -> its type has a header
  // which topic plays which role, and what type it must have
  std::map<std::string, TopicRole> roles;
  std::map<std::string, std::pair<std::string, std::string>> expected;  // topic -> type, md5
  for (int s = 0; s < composer_.num_sources(); ++s) {
    const ObservationSource& source = composer_.source(s);
    TopicRole& role = roles[source.topic];
    role.role = Role::kObservation;
    role.type = source.type;
    role.sources.push_back(s);
    expected[source.topic] = {message_type_name(source.type), md5_of_type(source.type)};
  }
  roles[spec_.action.topic] = {Role::kAction, spec_.action.type, {}, 0};
  expected[spec_.action.topic] = {message_type_name(spec_.action.type),
                                  md5_of_type(spec_.action.type)};
  if (spec_.episodes.split == EpisodeSplit::kTopic) {
    roles[spec_.episodes.topic] = {Role::kEpisode, MessageType::kObservation, {}, 0};
    if (spec_.reward.source == RewardSource::kEpisodeReturn)
      expected[spec_.episodes.topic] = {"adr_imitation/EpisodeResult",
                                        md5_of<adr_imitation::EpisodeResult>()};
    else
      expected[spec_.episodes.topic] = {"", ""};  // any type
  }
  if (spec_.reward.source == RewardSource::kTopic) {
    roles[spec_.reward.topic] = {Role::kReward, MessageType::kObservation, {}, 0};
    expected[spec_.reward.topic] = {"std_msgs/Float64", md5_of<std_msgs::Float64>()};
  }

  // every topic must be there with the expected type
  rosbag::View everything(bag);
  std::map<std::string, std::vector<const rosbag::ConnectionInfo*>> connections;
  for (const rosbag::ConnectionInfo* info : everything.getConnections())
    connections[info->topic].push_back(info);
  std::vector<std::string> topics;
  for (const auto& [topic, type] : expected) {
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
    roles[topic].report_index = static_cast<int>(report.topics.size());
    report.topics.push_back(topic_report);
    topics.push_back(topic);
  }

  streams_.assign(composer_.num_sources(), Stream{});
  action_stream_ = ActionStream{};
  marker_times_.clear();
  marker_returns_.clear();
  reward_messages_.clear();

  // reused messages
  sensor_msgs::JointState joint_state;
  adr_imitation::Observation observation;
  std_msgs::Float64MultiArray array;
  geometry_msgs::PoseStamped pose;
  geometry_msgs::PointStamped point;
  geometry_msgs::TwistStamped twist;
  adr_imitation::Action action;
  adr_imitation::EpisodeResult episode_result;
  std_msgs::Float64 reward;

  std::unordered_map<std::string, const TopicRole*> lookup;
  for (const auto& [topic, role] : roles)
    lookup[topic] = &role;

  rosbag::View view(bag, rosbag::TopicQuery(topics));
  std::int64_t count = 0;
  for (const rosbag::MessageInstance& m : view) {
    if (cancel_ != nullptr && (++count & 1023) == 0 && cancel_->load())
      return "ingestion cancelled";
    const std::string& topic = m.getTopic();
    const TopicRole& role = *lookup.at(topic);
    TopicReport& topic_report = report.topics[role.report_index];
    const std::int64_t index = topic_report.messages++;
    const ros::Time receive = m.getTime();
    const auto where = [&]() {
      return prefix + ", topic '" + topic + "': message " + std::to_string(index) +
             " (t=" + format_time(receive.toSec()) + ")";
    };
    // the bytes, bounds-checked before deserialisation
    const std::uint32_t size = m.size();
    bytes_.resize(size);
    ros::serialization::OStream out(bytes_.data(), size);
    m.write(out);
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
      return where() + " is corrupted (its serialized form does not match " + topic_report.type +
             ")";

    if (role.role == Role::kEpisode) {
      // the marker's header stamp (the first field of a type with a header: seq, then the
      // stamp's sec and nsec), unless the spec asks for the receive time
      double marker_time = receive.toSec();
      if (spec_.episodes.stamp == StampSource::kHeader && bytes_.size() >= 12) {
        auto known = marker_has_header.find(topic);
        if (known == marker_has_header.end())
          known = marker_has_header.emplace(topic, has_header(m.getMessageDefinition())).first;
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
        decode(bytes_, episode_result);
        marker_returns_.push_back(episode_result.episode_return);
      }
      continue;
    }
    if (role.role == Role::kReward) {
      decode(bytes_, reward);
      reward_messages_.emplace_back(receive.toSec() + spec_.reward.time_offset, reward.data);
      continue;
    }

    // the array length of the message (array types), for the dimension-change check
    std::size_t array_length = 0;
    const std_msgs::Header* header = nullptr;
    switch (role.type) {
      case MessageType::kJointState:
        decode(bytes_, joint_state);
        header = &joint_state.header;
        break;
      case MessageType::kObservation:
        decode(bytes_, observation);
        header = &observation.header;
        array_length = observation.data.size();
        break;
      case MessageType::kFloat64MultiArray:
        decode(bytes_, array);
        array_length = array.data.size();
        break;
      case MessageType::kPoseStamped:
        decode(bytes_, pose);
        header = &pose.header;
        break;
      case MessageType::kPointStamped:
        decode(bytes_, point);
        header = &point.header;
        break;
      case MessageType::kTwistStamped:
        decode(bytes_, twist);
        header = &twist.header;
        break;
      case MessageType::kAction:
        decode(bytes_, action);
        header = &action.header;
        array_length = action.data.size();
        break;
    }
    const bool is_array = role.type == MessageType::kObservation ||
                          role.type == MessageType::kFloat64MultiArray ||
                          role.type == MessageType::kAction;
    const auto dimension_changed = [&](int known, bool bag_has_earlier) {
      return where() + " has " + std::to_string(array_length) + " values, " +
             (bag_has_earlier
                  ? "earlier messages had " + std::to_string(known) + " (dimension changed mid-bag)"
                  : "earlier bags had " + std::to_string(known) +
                        " (dimension differs between bags)") +
             "; set 'dim' in the data spec to drop such messages instead";
    };

    if (role.role == Role::kAction) {
      const double time = role.type == MessageType::kAction ? action_.message_time(action, receive)
                                                            : action_.message_time(array, receive);
      const bool inferred = spec_.action.dim == 0 && spec_.action.indices.empty();
      if (inferred && action_.dimension() > 0 &&
          array_length != static_cast<std::size_t>(action_.dimension()))
        return dimension_changed(action_.dimension(), !action_stream_.times.empty());
      scratch_.resize(std::max<std::size_t>(array_length, action_.dimension()));
      PairStatus status = PairStatus::kOk;
      if (!action_stream_.times.empty() && time < action_stream_.times.back()) {
        status = PairStatus::kNonMonotonic;
      } else {
        const ValueStatus value = role.type == MessageType::kAction
                                      ? action_.extract(action, scratch_.data())
                                      : action_.extract(array, scratch_.data());
        status = value == ValueStatus::kOk               ? PairStatus::kOk
                 : value == ValueStatus::kWrongDimension ? PairStatus::kWrongDimension
                                                         : PairStatus::kNonFinite;
      }
      if (action_.dimension() == 0)
        return where() + " is an empty action";
      // a non-monotonic action is dropped without moving the reference time
      if (status != PairStatus::kNonMonotonic || action_stream_.times.empty())
        action_stream_.times.push_back(time);
      else
        action_stream_.times.push_back(action_stream_.times.back());
      action_stream_.status.push_back(status);
      if (status == PairStatus::kOk && report.first_absurd.empty()) {
        if (const int k = first_absurd(scratch_.data(), action_.dimension()); k >= 0)
          report.first_absurd =
              describe_absurd(where(), scratch_[k], "action[" + std::to_string(k) + "]");
      }
      for (int k = 0; k < action_.dimension(); ++k)
        action_stream_.values.push_back(status == PairStatus::kOk ? scratch_[k] : 0.0);
      continue;
    }

    // an observation topic feeds one or more sources
    for (int s : role.sources) {
      Stream& stream = streams_[s];
      const ObservationSource& source = composer_.source(s);
      const double time = composer_.message_time(s, header, receive);
      if (!stream.times.empty() && time < stream.times.back()) {
        ++topic_report.non_monotonic;
        continue;
      }
      const int known = composer_.source_dimension(s);
      if (is_array && source.dim == 0 && source.indices.empty() && known > 0 &&
          array_length != static_cast<std::size_t>(known))
        return dimension_changed(known, !stream.times.empty());
      scratch_.resize(std::max<std::size_t>(array_length, known) + 16);
      ValueStatus status = ValueStatus::kOk;
      switch (role.type) {
        case MessageType::kJointState:
          status = composer_.extract(s, joint_state, scratch_.data());
          break;
        case MessageType::kObservation:
          status = composer_.extract(s, observation, scratch_.data());
          break;
        case MessageType::kFloat64MultiArray:
          status = composer_.extract(s, array, scratch_.data());
          break;
        case MessageType::kPoseStamped:
          status = composer_.extract(s, pose, scratch_.data());
          break;
        case MessageType::kPointStamped:
          status = composer_.extract(s, point, scratch_.data());
          break;
        case MessageType::kTwistStamped:
          status = composer_.extract(s, twist, scratch_.data());
          break;
        case MessageType::kAction:
          break;
      }
      if (status == ValueStatus::kWrongDimension && role.type == MessageType::kJointState &&
          reported_sources.insert(s).second) {
        const std::string why = composer_.describe_mismatch(s, joint_state);
        if (!why.empty())
          report.problems.push_back(where() + ": " + why);
      }
      const int dim = composer_.source_dimension(s);
      if (dim == 0)
        return where() + " is an empty array";
      if (status == ValueStatus::kOk && report.first_absurd.empty()) {
        if (const int k = first_absurd(scratch_.data(), dim); k >= 0) {
          const std::vector<std::string> names = composer_.value_names();
          const auto index = static_cast<std::size_t>(composer_.source_offset(s) + k);
          report.first_absurd = describe_absurd(
              where(), scratch_[k], index < names.size() ? names[index] : std::string("?"));
        }
      }
      stream.times.push_back(time);
      stream.status.push_back(status);
      for (int k = 0; k < dim; ++k)
        stream.values.push_back(status == ValueStatus::kOk ? scratch_[k] : 0.0);
    }
  }
  return "";
}

std::string Ingestion::pair_and_split(const std::string& path, core::Source source,
                                      BagReport& report) {
  const std::string prefix = "bag '" + path + "'";
  const int action_dim = action_.dimension();
  const std::int64_t action_count = static_cast<std::int64_t>(action_stream_.times.size());
  report.actions = action_count;
  if (action_count == 0)
    return prefix + ", topic '" + spec_.action.topic + "': no action messages";

  // pair every action with the newest message of each source at or before it
  const int sources_count = composer_.num_sources();
  std::vector<std::size_t> cursor(sources_count, 0);
  std::vector<std::int64_t> kept;  // action indices of the pairs
  std::vector<std::vector<std::size_t>> chosen(sources_count);
  std::vector<std::size_t> picks(sources_count, 0);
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
    if (status != PairStatus::kOk) {
      ++report.dropped[static_cast<int>(status)];
      continue;
    }
    kept.push_back(k);
    for (int s = 0; s < sources_count; ++s)
      chosen[s].push_back(picks[s]);
  }

  // episodes of the kept pairs: local index per pair (-1 = dropped)
  const std::size_t pairs = kept.size();
  std::vector<std::int64_t> local(pairs, 0);
  std::int64_t local_count = 1;
  if (spec_.episodes.split == EpisodeSplit::kTopic) {
    // markers in time order (header stamps need not arrive in order), their returns with them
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
    local_count = static_cast<std::int64_t>(marker_times_.size()) + 1;
    for (std::size_t i = 0; i < pairs; ++i) {
      const double t = action_stream_.times[kept[i]];
      local[i] =
          std::lower_bound(marker_times_.begin(), marker_times_.end(), t) - marker_times_.begin();
      // pairs after the last episode result have no return
      if (spec_.reward.source == RewardSource::kEpisodeReturn &&
          local[i] == static_cast<std::int64_t>(marker_times_.size())) {
        local[i] = -1;
        ++report.dropped_no_episode_return;
      }
    }
  } else if (spec_.episodes.split == EpisodeSplit::kTimeGap) {
    std::int64_t episode = 0;
    for (std::size_t i = 0; i < pairs; ++i) {
      if (i > 0 &&
          action_stream_.times[kept[i]] - action_stream_.times[kept[i - 1]] > spec_.episodes.gap)
        ++episode;
      local[i] = episode;
    }
    local_count = episode + 1;
  }
  std::vector<std::int64_t> lengths(local_count, 0);
  for (std::int64_t e : local) {
    if (e >= 0)
      ++lengths[e];
  }
  std::vector<std::int64_t> global(local_count, -1);
  for (std::int64_t e = 0; e < local_count; ++e) {
    if (lengths[e] == 0)
      continue;
    if (lengths[e] < spec_.episodes.min_length) {
      report.dropped_short_episodes += lengths[e];
      continue;
    }
    global[e] = next_episode++;
    report.episode_lengths.push_back(lengths[e]);
  }

  const std::int64_t dropped = report.total_dropped();
  if (dropped >= action_count || report.episode_lengths.empty()) {
    std::string reasons;
    for (int r = 1; r < kReasons; ++r) {
      if (report.dropped[r] > 0)
        reasons += (reasons.empty() ? "" : ", ") +
                   std::string(pair_status_name(static_cast<PairStatus>(r))) + " " +
                   std::to_string(report.dropped[r]);
    }
    if (report.dropped_no_episode_return > 0)
      reasons += (reasons.empty() ? "" : ", ") + std::string("no_episode_return ") +
                 std::to_string(report.dropped_no_episode_return);
    if (report.dropped_short_episodes > 0)
      reasons += (reasons.empty() ? "" : ", ") + std::string("short_episodes ") +
                 std::to_string(report.dropped_short_episodes);
    std::string first_problems;
    for (const auto& problem : report.problems)
      first_problems += "; first mismatch: " + problem;
    return prefix + ": all " + std::to_string(action_count) + " pairs dropped (" + reasons + ")" +
           first_problems +
           (first_problems.empty()
                ? "; check the topics' stamps, max_slop and time offsets in the data spec"
                : "");
  }
  const double fraction = static_cast<double>(dropped) / static_cast<double>(action_count);
  if (fraction > spec_.max_dropped_fraction) {
    std::string reasons;
    for (int r = 1; r < kReasons; ++r) {
      if (report.dropped[r] > 0)
        reasons += (reasons.empty() ? "" : ", ") +
                   std::string(pair_status_name(static_cast<PairStatus>(r))) + " " +
                   std::to_string(report.dropped[r]);
    }
    if (report.dropped_no_episode_return > 0)
      reasons += (reasons.empty() ? "" : ", ") + std::string("no_episode_return ") +
                 std::to_string(report.dropped_no_episode_return);
    return prefix + ": " + std::to_string(dropped) + " of " + std::to_string(action_count) +
           " pairs dropped (" + percent(fraction) + ": " + reasons +
           "), more than max_dropped_fraction " + short_number(spec_.max_dropped_fraction);
  }

  // per-pair rewards of this bag
  std::vector<double> bag_rewards;
  if (spec_.reward.source != RewardSource::kNone) {
    bag_rewards.assign(pairs, 0.0);
    if (spec_.reward.source == RewardSource::kEpisodeReturn) {
      for (std::size_t i = 0; i < pairs; ++i) {
        if (local[i] >= 0 && global[local[i]] >= 0)
          bag_rewards[i] = marker_returns_[local[i]] / static_cast<double>(lengths[local[i]]);
      }
    } else {
      std::vector<double> times(pairs);
      for (std::size_t i = 0; i < pairs; ++i)
        times[i] = action_stream_.times[kept[i]];
      for (const auto& [time, value] : reward_messages_) {
        const auto it = std::upper_bound(times.begin(), times.end(), time);
        if (it == times.begin())
          continue;
        bag_rewards[(it - times.begin()) - 1] += value;
      }
    }
  }

  // append the kept pairs
  for (std::size_t i = 0; i < pairs; ++i) {
    if (local[i] < 0 || global[local[i]] < 0)
      continue;
    for (int s = 0; s < sources_count; ++s) {
      const int dim = composer_.source_dimension(s);
      const double* values = streams_[s].values.data() + chosen[s][i] * dim;
      observations.insert(observations.end(), values, values + dim);
    }
    const double* values = action_stream_.values.data() + kept[i] * action_dim;
    actions.insert(actions.end(), values, values + action_dim);
    episode_ids.push_back(global[local[i]]);
    sources.push_back(source);
    if (!bag_rewards.empty())
      rewards.push_back(bag_rewards[i]);
    ++report.pairs;
  }
  return "";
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
  const std::int64_t actions = result.report.actions();
  const std::int64_t dropped = result.report.dropped();
  if (actions > 0 &&
      static_cast<double>(dropped) / static_cast<double>(actions) > spec.max_dropped_fraction) {
    result.error = "overall " + std::to_string(dropped) + " of " + std::to_string(actions) +
                   " pairs dropped (" + percent(static_cast<double>(dropped) / actions) +
                   "), more than max_dropped_fraction " + short_number(spec.max_dropped_fraction);
    return result;
  }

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
