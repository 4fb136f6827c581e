// Bag faults that used to pass as something else: a wrong time in a bag's index (the rosbag API
// would deliver that message out of order and ingestion would skip the next ones as
// non-monotonic) is refused naming the bag, the topic and both times; a data spec whose `dim`
// does not fit the bag names the source, its type and both lengths, without the timing hint.
// Each through ingest_bags(), the entry point of adr_train and the trainer node.
#include <adr_imitation/Action.h>
#include <adr_imitation/EpisodeResult.h>
#include <adr_imitation/Observation.h>
#include <gtest/gtest.h>
#include <rosbag/bag.h>
#include <std_msgs/Float64MultiArray.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "../common/process.h"
#include "adr_imitation/ingest/bag_check.h"
#include "adr_imitation/ingest/bag_ingest.h"
#include "adr_imitation/ingest/data_spec.h"
#include "test_bags.h"

namespace adr_imitation::ingest {
namespace {

using test_support::read_bytes;

std::uint32_t u32_at(const std::string& bytes, std::size_t at) {
  std::uint32_t value = 0;
  std::memcpy(&value, bytes.data() + at, 4);
  return value;
}

void set_u32(std::string& bytes, std::size_t at, std::uint32_t value) {
  std::memcpy(&bytes[at], &value, 4);
}

// the header fields of the record whose header (of `length` bytes) starts at `at`
std::map<std::string, std::string> fields_at(const std::string& bytes, std::size_t at,
                                             std::size_t length) {
  std::map<std::string, std::string> fields;
  for (std::size_t pos = at; pos < at + length;) {
    const std::uint32_t size = u32_at(bytes, pos);
    const std::string field = bytes.substr(pos + 4, size);
    const std::size_t equals = field.find('=');
    fields[field.substr(0, equals)] = field.substr(equals + 1);
    pos += 4 + size;
  }
  return fields;
}

// One entry of an index record of a bag written by rosbag, found by walking the file's
// top-level records.
struct IndexEntry {
  std::size_t index_record = 0;  // byte of the index record
  std::size_t chunk = 0;         // byte of the chunk before it
  std::uint32_t connection = 0;
  std::size_t entry = 0;  // byte of the entry (time sec, time nsec, offset)
  std::uint32_t sec = 0, nsec = 0, offset = 0;
};

// the `k`-th entry of the first index record of connection `connection`
IndexEntry find_entry(const std::string& bytes, std::uint32_t connection, std::uint32_t k) {
  IndexEntry found;
  std::size_t chunk = 0;
  for (std::size_t pos = 13; pos + 4 <= bytes.size();) {
    const std::uint32_t header_length = u32_at(bytes, pos);
    const auto fields = fields_at(bytes, pos + 4, header_length);
    const std::size_t data_length_at = pos + 4 + header_length;
    const std::uint32_t data_length = u32_at(bytes, data_length_at);
    const std::uint8_t op = static_cast<std::uint8_t>(fields.at("op")[0]);
    if (op == 0x05)
      chunk = pos;
    if (op == 0x04) {
      std::uint32_t conn = 0;
      std::memcpy(&conn, fields.at("conn").data(), 4);
      if (conn == connection) {
        found.index_record = pos;
        found.chunk = chunk;
        found.connection = conn;
        found.entry = data_length_at + 4 + 12 * k;
        found.sec = u32_at(bytes, found.entry);
        found.nsec = u32_at(bytes, found.entry + 4);
        found.offset = u32_at(bytes, found.entry + 8);
        return found;
      }
    }
    pos = data_length_at + 4 + data_length;
  }
  ADD_FAILURE() << "no index record of connection " << connection;
  return found;
}

std::string time_text(std::uint32_t sec, std::uint32_t nsec) {
  char text[32];
  std::snprintf(text, sizeof(text), "%u.%09u", sec, nsec);
  return text;
}

using test_bags::action;
using test_bags::observation;

// `steps` observation (dim `observation_dim`) / action (dim 1) pairs at 50 Hz from t = 1 s
// and an episode result; the observation topic is connection 0
void write_bag(
    const std::string& path, int steps, int observation_dim = 3,
    rosbag::compression::CompressionType compression = rosbag::compression::Uncompressed) {
  rosbag::Bag bag(path, rosbag::bagmode::Write);
  bag.setCompression(compression);
  for (int k = 0; k < steps; ++k) {
    const double t = 1.0 + 0.02 * k;
    bag.write("/adr/observation", ros::Time(t),
              observation(t, std::vector<double>(observation_dim, 0.1 * k)));
    bag.write("/adr/action", ros::Time(t), action(t, {0.01 * k}));
  }
  adr_imitation::EpisodeResult result;
  result.header.stamp = ros::Time(1.0 + 0.02 * steps);
  result.episode_return = -1.0;
  bag.write("/adr/episode_result", ros::Time(1.0 + 0.02 * steps), result);
}

class BagFaults : public ::testing::Test {
 protected:
  void SetUp() override {
    char pattern[] = "/tmp/adr_ingest_index_test_XXXXXX";
    dir_ = mkdtemp(pattern);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string path(const std::string& name) const { return dir_ + "/" + name; }

  // writes a bag, moves one index entry's time of the observation topic by one nanosecond
  // and checks the exact refusal of ingest_bags()
  void expect_index_time_refused(rosbag::compression::CompressionType compression) {
    write_bag(path("good.bag"), 1200, 3, compression);
    ASSERT_TRUE(ingest_bags(default_data_spec(), {path("good.bag")}, {}).ok);
    std::string bytes = read_bytes(path("good.bag"));
    const IndexEntry entry = find_entry(bytes, 0, 400);
    ASSERT_GT(entry.index_record, 0u);
    set_u32(bytes, entry.entry + 4, entry.nsec + 1);
    std::ofstream(path("index.bag"), std::ios::binary) << bytes;
    const IngestionResult r = ingest_bags(default_data_spec(), {path("index.bag")}, {});
    EXPECT_FALSE(r.ok);
    EXPECT_EQ(r.error, "bag '" + path("index.bag") +
                           "': index corrupted: run rosbag reindex (index record at byte " +
                           std::to_string(entry.index_record) +
                           ", topic '/adr/observation' (connection 0), gives time " +
                           time_text(entry.sec, entry.nsec + 1) + " for the message at offset " +
                           std::to_string(entry.offset) + " of the chunk at byte " +
                           std::to_string(entry.chunk) + ", whose record has time " +
                           time_text(entry.sec, entry.nsec) + ")");
    EXPECT_EQ(check_bag_structure(path("index.bag")), r.error);
  }
  std::string dir_;
};

TEST_F(BagFaults, AWrongTimeInTheIndexOfAnUncompressedBagIsRefused) {
  expect_index_time_refused(rosbag::compression::Uncompressed);
}

// the pre-check decompresses every chunk, so a compressed bag's index is checked the same way
TEST_F(BagFaults, AWrongTimeInTheIndexOfAnLz4BagIsRefused) {
  expect_index_time_refused(rosbag::compression::LZ4);
}

TEST_F(BagFaults, AnObservationDimThatDoesNotFitTheBagNamesSourceTypeAndBothLengths) {
  write_bag(path("wide.bag"), 40, 17);
  DataSpec spec = default_data_spec();
  spec.observation[0].dim = 11;
  const IngestionResult r = ingest_bags(spec, {path("wide.bag")}, {});
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.error, "bag '" + path("wide.bag") +
                         "': all 40 pairs dropped (wrong_dimension 40); first mismatch: bag '" +
                         path("wide.bag") +
                         "', topic '/adr/observation': message 0 (t=1.000000): "
                         "adr_imitation/Observation message has 17 values; the data spec's dim "
                         "is 11");
  // the indices of a source reaching beyond the message
  spec.observation[0].dim = 0;
  spec.observation[0].indices = {0, 20};
  EXPECT_EQ(ingest_bags(spec, {path("wide.bag")}, {}).error,
            "bag '" + path("wide.bag") +
                "': all 40 pairs dropped (wrong_dimension 40); first mismatch: bag '" +
                path("wide.bag") +
                "', topic '/adr/observation': message 0 (t=1.000000): adr_imitation/Observation "
                "message has 17 values; the data spec's indices need 21");
}

TEST_F(BagFaults, AnActionDimThatDoesNotFitTheBagNamesSourceTypeAndBothLengths) {
  write_bag(path("action.bag"), 40);
  DataSpec spec = default_data_spec();
  spec.action.dim = 2;
  const IngestionResult r = ingest_bags(spec, {path("action.bag")}, {});
  EXPECT_EQ(r.error, "bag '" + path("action.bag") +
                         "': all 40 pairs dropped (wrong_dimension 40); first mismatch: bag '" +
                         path("action.bag") +
                         "', topic '/adr/action': message 0 (t=1.000000): adr_imitation/Action "
                         "message has 1 value; the data spec's dim is 2");
}

// the timing hint stays for drops about timing, beside a dimension mismatch
TEST_F(BagFaults, TheTimingHintComesWithTimingDropsOnly) {
  {
    rosbag::Bag bag(path("mixed.bag"), rosbag::bagmode::Write);
    for (int k = 0; k < 20; ++k) {
      const double t = 1.0 + 0.02 * k;
      // the first half of the observations is 2 long (the spec asks for 3); the second half
      // of the actions comes half a second after its observation
      bag.write("/adr/observation", ros::Time(t),
                observation(t, std::vector<double>(k < 10 ? 2 : 3, 1.0)));
      const double answer = k < 10 ? t : t + 0.5;
      bag.write("/adr/action", ros::Time(answer), action(answer, {0.1}));
    }
    bag.write("/adr/episode_result", ros::Time(3.0), adr_imitation::EpisodeResult());
  }
  DataSpec spec = default_data_spec();
  spec.observation[0].dim = 3;
  EXPECT_EQ(ingest_bags(spec, {path("mixed.bag")}, {}).error,
            "bag '" + path("mixed.bag") +
                "': all 20 pairs dropped (slop_exceeded 10, wrong_dimension 10); first mismatch: "
                "bag '" +
                path("mixed.bag") +
                "', topic '/adr/observation': message 0 (t=1.000000): adr_imitation/Observation "
                "message has 2 values; the data spec's dim is 3; check the topics' stamps, "
                "max_slop and time offsets in the data spec");
}

}  // namespace
}  // namespace adr_imitation::ingest
