// The state of one bag ingestion (private to src/ingest): the streams read from a bag, how its
// actions were paired and split into episodes, and the Ingestion class. bag_ingest.cpp drives it
// bag by bag; bag_ingest_read.cpp, _pairing.cpp and _episodes.cpp define its steps.
#pragma once

#include <adr_imitation/EpisodeResult.h>
#include <rosbag/bag.h>
#include <rosbag/message_instance.h>
#include <std_msgs/Float64.h>
#include <tf2/buffer_core.h>

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "adr_imitation/ingest/bag_ingest.h"
#include "adr_imitation/ingest/message_types.h"
#include "adr_imitation/ingest/transform_lookup.h"

namespace adr_imitation::ingest::detail {

// what a topic feeds (kTransform: the tf buffer of the tf sources)
enum class Role { kObservation, kAction, kEpisode, kReward, kTransform };

struct TopicRole {
  Role role;
  MessageType type = MessageType::kObservation;  // observation / action
  std::vector<int> sources;                      // observation: source indices
  int report_index = 0;
  bool static_transforms = false;  // kTransform: /tf_static (may be absent from a bag)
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

// Where a message is, for errors: "bag 'b.bag', topic '/t': message 12 (t=3.000000)".
struct MessagePlace {
  const std::string& prefix;
  const std::string& topic;
  std::int64_t index;
  ros::Time receive;
  std::string text() const;  // bag_ingest_read.cpp
};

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
  // a bag whose episodes have no return gave pairs (reward.source episode_return, its role not
  // split at the markers): the dataset then gets no rewards
  bool missing_returns = false;

 private:
  std::string read_messages(rosbag::Bag& bag, const std::string& path, BagReport& report);
  // the steps of read_messages()
  void assign_roles();
  std::string check_topics(rosbag::Bag& bag, const std::string& prefix, BagReport& report,
                           std::vector<std::string>& topics);
  std::string read_message(const rosbag::MessageInstance& message, const std::string& prefix,
                           BagReport& report);
  void read_marker(const rosbag::MessageInstance& message, const ros::Time& receive);
  std::string read_transforms(const MessagePlace& place, const TopicRole& role, BagReport& report);
  // the tf sources' streams: each one's transform at every action time (after reading a bag)
  void look_up_transforms(const std::string& prefix, BagReport& report);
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
  std::vector<double> pair_rewards(const BagPairs& pairs);
  // the splitting of the bag being read (its role's)
  const EpisodeSpec& episodes() const { return spec_.episodes_of(source_); }
  const DataSpec& spec_;
  ObservationComposer composer_;
  ActionExtractor action_;
  const std::atomic<bool>* cancel_;

  // which topic plays which role, what type it must have (topic -> type name, md5; "" = any),
  // for the bags of roles_source_
  std::map<std::string, TopicRole> roles_;
  std::map<std::string, std::pair<std::string, std::string>> expected_;
  std::unordered_map<std::string, const TopicRole*> role_of_topic_;
  std::set<std::string> optional_topics_;          // may be absent from a bag (/tf_static)
  std::map<std::string, bool> marker_has_header_;  // episode topic -> its type has a header
  MessageSet messages_;                            // reused decoding targets
  adr_imitation::EpisodeResult episode_result_;
  std_msgs::Float64 reward_;

  // per bag
  core::Source source_ = core::Source::kDemonstration;
  bool roles_assigned_ = false;
  core::Source roles_source_ = core::Source::kDemonstration;  // the role roles_ were made for
  std::set<int> reported_sources_;  // sources (-1: the action) whose first mismatch is reported
  std::vector<Stream> streams_;
  ActionStream action_stream_;
  std::vector<double> marker_times_, marker_returns_;
  std::vector<std::pair<double, double>> reward_messages_;
  std::vector<std::uint8_t> bytes_;
  std::vector<double> scratch_;
  std::unique_ptr<tf2::BufferCore> transforms_;  // the bag's tf tree, when a source reads it
  TransformStamps transform_stamps_;             // the stamps of its dynamic transforms
  std::int64_t rejected_transforms_ = 0;         // TransformStamped the buffer refused
};

// "episode 3 (t 1.000-5.000, 200 pairs): 1 actions missing (...)", for the report and the
// warnings (bag_ingest_report.cpp)
std::string describe_gaps(const EpisodeGaps& gaps);

}  // namespace adr_imitation::ingest::detail
