// A structural check of a rosbag (format 2.0) file, run before the rosbag C++ API touches it:
// that API trusts the file and may crash or allocate without bound on a corrupted bag
// (Debian's rosbag reads record lengths from the file unchecked). Also a bounds check of serialized
// message bytes, so that a corrupted array length cannot make deserialisation allocate gigabytes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "adr_imitation/ingest/data_spec.h"

namespace adr_imitation::ingest {

/// Checks the record structure of the bag at `path`: the "#ROSBAG V2.0" line, every record's
/// header and data lengths against the file size, the header fields each record kind needs, the
/// records nested in every chunk (a bz2 or lz4 chunk is decompressed into a buffer of its
/// declared size first), that every index entry points at a message record of its connection
/// inside its chunk and gives that record's time, that every chunk-info record points at a
/// chunk, the connection records and the bag header's index position and counts. Returns ""
/// when the structure is sound, otherwise a message starting with "bag '<path>': " that says
/// what is wrong and where ("truncated: ...", "corrupted: ...", "not a rosbag ...", "cannot
/// open ...", "unindexed ...", "index corrupted: run rosbag reindex (... topic '<topic>'
/// (connection <id>), gives time <index time> for the message at offset ... whose record has
/// time <message time>)").
std::string check_bag_structure(const std::string& path);

/// The cheap part of check_bag_structure(), for checking a request before accepting it: the
/// file opens for reading, is a regular file and starts with the "#ROSBAG V2.0" line. Returns
/// "" or the same messages as check_bag_structure() ("bag '<path>': cannot open: No such file
/// or directory", "bag '<path>': not a regular file", "bag '<path>': not a rosbag (...)").
std::string check_bag_opens(const std::string& path);

/// The message kinds whose serialized form check_message_bytes() understands: the observation
/// and action types of MessageType plus std_msgs/Float64 and adr_imitation/EpisodeResult.
enum class WireType {
  kJointState,
  kObservation,
  kFloat64MultiArray,
  kPoseStamped,
  kPointStamped,
  kTwistStamped,
  kAction,
  kOdometry,
  kImu,
  kLaserScan,
  kWrenchStamped,
  kTwist,
  kJoy,
  kTfMessage,
  kJointTrajectory,
  kFloat64,
  kEpisodeResult
};

WireType wire_type_of(MessageType type);

/// True when `size` bytes are exactly one well-formed serialized message of `type` (every array
/// and string length fits in the bytes that follow it).
bool check_message_bytes(WireType type, const std::uint8_t* data, std::size_t size);

}  // namespace adr_imitation::ingest
