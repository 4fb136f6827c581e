#include "adr_imitation/ingest/bag_check.h"

#include <bzlib.h>
#include <fcntl.h>
#include <roslz4/lz4s.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <set>
#include <unordered_map>
#include <unordered_set>
#include <vector>

namespace adr_imitation::ingest {

namespace {

constexpr char kVersionLine[] = "#ROSBAG V2.0\n";
constexpr std::size_t kVersionLength = sizeof(kVersionLine) - 1;

constexpr std::uint8_t kOpMessage = 0x02;
constexpr std::uint8_t kOpBagHeader = 0x03;
constexpr std::uint8_t kOpIndex = 0x04;
constexpr std::uint8_t kOpChunk = 0x05;
constexpr std::uint8_t kOpChunkInfo = 0x06;
constexpr std::uint8_t kOpConnection = 0x07;

// a record header is a set of name=value fields
using Fields = std::map<std::string, std::string>;

struct Problem {
  std::string text;
};

[[noreturn]] void fail(const std::string& text) {
  throw Problem{text};
}

std::uint32_t read_u32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}

std::uint64_t read_u64(const std::uint8_t* p) {
  return static_cast<std::uint64_t>(read_u32(p)) |
         (static_cast<std::uint64_t>(read_u32(p + 4)) << 32);
}

// parses the fields of a header of `length` bytes; `where` describes the record for messages
Fields parse_fields(const std::uint8_t* data, std::size_t length, const std::string& where) {
  Fields fields;
  std::size_t pos = 0;
  while (pos < length) {
    if (length - pos < 4)
      fail("corrupted: " + where + " has a header field cut short");
    const std::uint32_t field_length = read_u32(data + pos);
    pos += 4;
    if (field_length > length - pos)
      fail("corrupted: " + where + " has a header field of " + std::to_string(field_length) +
           " bytes in a header with " + std::to_string(length - pos) + " bytes left");
    const char* text = reinterpret_cast<const char*>(data + pos);
    const void* equals = std::memchr(text, '=', field_length);
    if (equals == nullptr)
      fail("corrupted: " + where + " has a header field without '='");
    const std::size_t name_length = static_cast<const char*>(equals) - text;
    fields[std::string(text, name_length)] =
        std::string(text + name_length + 1, field_length - name_length - 1);
    pos += field_length;
  }
  return fields;
}

const std::string& field(const Fields& fields, const char* name, std::size_t size,
                         const std::string& where) {
  auto it = fields.find(name);
  if (it == fields.end())
    fail("corrupted: " + where + " lacks its '" + name + "' field");
  if (size > 0 && it->second.size() != size)
    fail("corrupted: " + where + " has a '" + name + "' field of " +
         std::to_string(it->second.size()) + " bytes instead of " + std::to_string(size));
  return it->second;
}

std::uint32_t field_u32(const Fields& fields, const char* name, const std::string& where) {
  return read_u32(reinterpret_cast<const std::uint8_t*>(field(fields, name, 4, where).data()));
}

std::uint64_t field_u64(const Fields& fields, const char* name, const std::string& where) {
  return read_u64(reinterpret_cast<const std::uint8_t*>(field(fields, name, 8, where).data()));
}

std::uint8_t record_op(const Fields& fields, const std::string& where) {
  return static_cast<std::uint8_t>(field(fields, "op", 1, where)[0]);
}

// the file, read with pread
class File {
 public:
  explicit File(int fd, std::uint64_t size) : fd_(fd), size_(size) {}
  ~File() { ::close(fd_); }
  std::uint64_t size() const { return size_; }
  void read(std::uint64_t offset, std::size_t length, std::vector<std::uint8_t>& out) const {
    out.resize(length);
    std::size_t done = 0;
    while (done < length) {
      const ssize_t n = ::pread(fd_, out.data() + done, length - done, offset + done);
      if (n <= 0)
        fail(std::string("read error at byte ") + std::to_string(offset + done) + ": " +
             (n == 0 ? "unexpected end of file" : std::strerror(errno)));
      done += static_cast<std::size_t>(n);
    }
  }

 private:
  int fd_;
  std::uint64_t size_;
};

struct Record {
  std::uint64_t position = 0;  // of the header length
  Fields fields;
  std::uint64_t data_position = 0;
  std::uint32_t data_length = 0;
  std::uint64_t end = 0;
};

// reads the record at `position` of the file (headers bounded by the remaining bytes)
Record read_record(const File& file, std::uint64_t position, std::vector<std::uint8_t>& buffer) {
  Record record;
  record.position = position;
  const std::string where = "record at byte " + std::to_string(position);
  const std::uint64_t remaining = file.size() - position;
  if (remaining < 4)
    fail("truncated: " + where + " is cut short (" + std::to_string(remaining) +
         " bytes left, the file ends at byte " + std::to_string(file.size()) + ")");
  file.read(position, 4, buffer);
  const std::uint32_t header_length = read_u32(buffer.data());
  if (header_length > remaining - 4)
    fail("truncated or corrupted: " + where + " declares a " + std::to_string(header_length) +
         "-byte header but the file ends " + std::to_string(remaining - 4) + " bytes later");
  if (header_length == 0)
    fail("corrupted: " + where + " has an empty header");
  file.read(position + 4, header_length, buffer);
  record.fields = parse_fields(buffer.data(), header_length, where);
  const std::uint64_t length_position = position + 4 + header_length;
  if (file.size() - length_position < 4)
    fail("truncated: " + where + " ends before its data length (the file ends at byte " +
         std::to_string(file.size()) + ")");
  file.read(length_position, 4, buffer);
  record.data_length = read_u32(buffer.data());
  record.data_position = length_position + 4;
  if (record.data_length > file.size() - record.data_position)
    fail("truncated or corrupted: " + where + " declares " + std::to_string(record.data_length) +
         " data bytes but the file ends " + std::to_string(file.size() - record.data_position) +
         " bytes later");
  record.end = record.data_position + record.data_length;
  return record;
}

void check_connection_header(const std::uint8_t* data, std::size_t length,
                             const std::string& where) {
  const Fields fields = parse_fields(data, length, where + " (connection header)");
  field(fields, "type", 0, where + " (connection header)");
  field(fields, "md5sum", 0, where + " (connection header)");
}

// a message record of a chunk: its connection and its time (the 8 bytes of its "time" field:
// seconds, then nanoseconds, as an index entry holds them)
struct ChunkMessage {
  std::uint32_t connection = 0;
  std::uint64_t time = 0;
};

struct Chunk {
  std::uint64_t position = 0;
  // offsets (in the uncompressed data) of message records -> connection and time
  std::unordered_map<std::uint32_t, ChunkMessage> messages;
  std::set<std::uint32_t> connections_used;
};

// "12.000000345" of a time field's 8 bytes (seconds, then nanoseconds)
std::string time_text(std::uint64_t time) {
  char text[32];
  std::snprintf(text, sizeof(text), "%u.%09u", static_cast<unsigned>(time & 0xFFFFFFFFu),
                static_cast<unsigned>(time >> 32));
  return text;
}

// the records nested in a chunk's (uncompressed or decompressed) data; the topic of each
// connection record goes to `topics`
void check_chunk_data(const std::uint8_t* data, std::size_t length, Chunk& chunk,
                      std::set<std::uint32_t>& chunk_connections,
                      std::map<std::uint32_t, std::string>& topics) {
  std::size_t pos = 0;
  while (pos < length) {
    const std::string where = "record at offset " + std::to_string(pos) + " of the chunk at byte " +
                              std::to_string(chunk.position);
    if (length - pos < 4)
      fail("corrupted: " + where + " is cut short");
    const std::uint32_t header_length = read_u32(data + pos);
    if (header_length == 0 || header_length > length - pos - 4)
      fail("corrupted: " + where + " declares a " + std::to_string(header_length) +
           "-byte header beyond the end of its chunk");
    const Fields fields = parse_fields(data + pos + 4, header_length, where);
    const std::size_t length_pos = pos + 4 + header_length;
    if (length - length_pos < 4)
      fail("corrupted: " + where + " ends before its data length");
    const std::uint32_t data_length = read_u32(data + length_pos);
    if (data_length > length - length_pos - 4)
      fail("corrupted: " + where + " declares " + std::to_string(data_length) +
           " data bytes beyond the end of its chunk");
    const std::uint8_t op = record_op(fields, where);
    if (op == kOpMessage) {
      const std::uint32_t connection = field_u32(fields, "conn", where);
      chunk.messages[static_cast<std::uint32_t>(pos)] = {connection,
                                                         field_u64(fields, "time", where)};
      chunk.connections_used.insert(connection);
    } else if (op == kOpConnection) {
      const std::uint32_t connection = field_u32(fields, "conn", where);
      chunk_connections.insert(connection);
      topics[connection] = field(fields, "topic", 0, where);
      check_connection_header(data + length_pos + 4, data_length, where);
    } else {
      fail("corrupted: " + where + " has op " + std::to_string(op) +
           " (a chunk holds only messages and connections)");
    }
    pos = length_pos + 4 + data_length;
  }
}

// the "#ROSBAG V2.0" line at the start of the file
void check_version(const File& file, std::vector<std::uint8_t>& buffer) {
  if (file.size() < kVersionLength)
    fail("not a rosbag (the file has only " + std::to_string(file.size()) + " bytes)");
  file.read(0, kVersionLength, buffer);
  const std::string version(buffer.begin(), buffer.end());
  if (version == kVersionLine)
    return;
  if (version.rfind("#ROSBAG V", 0) == 0)
    fail("unsupported bag format '" + version.substr(1, version.find('\n') - 1) +
         "' (only V2.0 is supported)");
  fail("not a rosbag (no '#ROSBAG V2.0' line at the start)");
}

// Opens the bag at `path` and runs `check` on it: "" or the problem, prefixed with
// "bag '<path>': ".
template <typename Check>
std::string with_bag_file(const std::string& path, Check&& check) {
  const std::string prefix = "bag '" + path + "': ";
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0)
    return prefix + "cannot open: " + std::strerror(errno);
  struct stat info;
  if (::fstat(fd, &info) != 0 || !S_ISREG(info.st_mode)) {
    ::close(fd);
    return prefix + "not a regular file";
  }
  File file(fd, static_cast<std::uint64_t>(info.st_size));
  try {
    check(file);
  } catch (const Problem& problem) {
    return prefix + problem.text;
  } catch (const std::exception& e) {
    return prefix + "cannot check the file: " + e.what();
  }
  return "";
}

// The walk over a bag's records: each record checked as it comes (check_record() dispatches
// on its op), then the counts and cross-references of the whole file (check_totals()).
class StructureCheck {
 public:
  explicit StructureCheck(const File& file) : file_(file) {}

  void run() {
    check_version(file_, buffer_);
    std::uint64_t position = kVersionLength;
    while (position < file_.size()) {
      const Record record = read_record(file_, position, buffer_);
      record_starts_.insert(position);
      check_record(record);
      first_ = false;
      position = record.end;
    }
    check_totals();
  }

 private:
  void check_record(const Record& record) {
    const std::string where = "record at byte " + std::to_string(record.position);
    const std::uint8_t op = record_op(record.fields, where);
    if (first_ && op != kOpBagHeader)
      fail("corrupted: the first record (byte " + std::to_string(record.position) +
           ") is not the bag header");
    switch (op) {
      case kOpBagHeader:
        return bag_header(record, where);
      case kOpChunk:
        return chunk(record, where);
      case kOpIndex:
        return index(record, where);
      case kOpConnection:
        return connection(record, where);
      case kOpChunkInfo:
        return chunk_info(record, where);
      case kOpMessage:
        fail("corrupted: a message record outside any chunk at byte " +
             std::to_string(record.position));
      default:
        fail("corrupted: " + where + " has unknown op " + std::to_string(op));
    }
  }

  // the bag header: where the index is and how many connections and chunks there are
  void bag_header(const Record& record, const std::string& where) {
    if (!first_)
      fail("corrupted: a second bag header at byte " + std::to_string(record.position));
    index_position_ = field_u64(record.fields, "index_pos", where);
    connection_count_ = field_u32(record.fields, "conn_count", where);
    chunk_count_ = field_u32(record.fields, "chunk_count", where);
    if (index_position_ == 0)
      fail(
          "unindexed (the recording did not finish; `rosbag reindex` may recover it, or the "
          "file was truncated)");
    if (index_position_ == file_.size() && connection_count_ == 0 && chunk_count_ == 0)
      fail("empty: the bag holds no messages (no connections, no chunks)");
    if (index_position_ >= file_.size())
      fail("truncated: the bag header places the index at byte " + std::to_string(index_position_) +
           " but the file has " + std::to_string(file_.size()) + " bytes");
  }

  // A connection record of the index section: its id, topic and connection header.
  void connection(const Record& record, const std::string& where) {
    const std::uint32_t id = field_u32(record.fields, "conn", where);
    connections_.insert(id);
    topics_[id] = field(record.fields, "topic", 0, where);
    file_.read(record.data_position, record.data_length, buffer_);
    check_connection_header(buffer_.data(), record.data_length, where);
  }

  // A chunk: its records checked in the plain data. A compressed chunk is decompressed here,
  // into a buffer of the declared size, and checked the same way: the rosbag API trusts both
  // the size and the records.
  void chunk(const Record& record, const std::string& where) {
    const std::string& compression = field(record.fields, "compression", 0, where);
    const std::uint32_t size = field_u32(record.fields, "size", where);
    const std::string at = " chunk at byte " + std::to_string(record.position);
    auto chunk = std::make_unique<Chunk>();
    chunk->position = record.position;
    if (compression == "none") {
      if (size != record.data_length)
        fail("corrupted: uncompressed" + at + " declares " + std::to_string(size) +
             " bytes but holds " + std::to_string(record.data_length));
      file_.read(record.data_position, record.data_length, buffer_);
      check_chunk_data(buffer_.data(), record.data_length, *chunk, chunk_connections_, topics_);
    } else if (compression == "bz2" || compression == "lz4") {
      const bool lz4 = compression == "lz4";
      const std::uint64_t limit = lz4 ? 256ull * record.data_length + 1024 : std::uint64_t{1} << 30;
      if (size > (1u << 30) || size > limit)
        fail("corrupted: " + compression + at + " declares " + std::to_string(size) +
             " uncompressed bytes from " + std::to_string(record.data_length) + " compressed ones");
      file_.read(record.data_position, record.data_length, buffer_);
      plain_.resize(size);
      unsigned int produced = size;
      const int status =
          lz4 ? roslz4_buffToBuffDecompress(reinterpret_cast<char*>(buffer_.data()),
                                            record.data_length,
                                            reinterpret_cast<char*>(plain_.data()), &produced)
              : BZ2_bzBuffToBuffDecompress(reinterpret_cast<char*>(plain_.data()), &produced,
                                           reinterpret_cast<char*>(buffer_.data()),
                                           record.data_length, 0, 0);
      if (status != (lz4 ? ROSLZ4_OK : BZ_OK) || produced != size)
        fail("corrupted: " + compression + at + " does not decompress to its declared " +
             std::to_string(size) + " bytes");
      check_chunk_data(plain_.data(), size, *chunk, chunk_connections_, topics_);
    } else {
      fail("corrupted:" + at + " has unknown compression '" + compression + "'");
    }
    // index records refer to the chunk before them only: the previous chunk's messages are
    // not needed any more (a long bag would otherwise keep every message's entry)
    if (current_chunk_ != nullptr)
      std::unordered_map<std::uint32_t, ChunkMessage>().swap(current_chunk_->messages);
    current_chunk_ = chunk.get();
    chunks_[record.position] = std::move(chunk);
  }

  // An index record of the chunk before it: every entry must point at a message record of its
  // connection and give that record's time. A wrong time is not harmless: the rosbag API orders
  // messages by the index, so ingestion would get the message out of order and skip the ones
  // after it as non-monotonic.
  void index(const Record& record, const std::string& where) {
    const std::string at = "index record at byte " + std::to_string(record.position);
    if (current_chunk_ == nullptr)
      fail("corrupted: " + at + " before any chunk");
    const std::uint32_t version_field = field_u32(record.fields, "ver", where);
    const std::uint32_t connection = field_u32(record.fields, "conn", where);
    const std::uint32_t count = field_u32(record.fields, "count", where);
    if (version_field != 1)
      fail("corrupted: " + at + " has version " + std::to_string(version_field));
    if (static_cast<std::uint64_t>(count) * 12 != record.data_length)
      fail("corrupted: " + at + " counts " + std::to_string(count) + " entries in " +
           std::to_string(record.data_length) + " bytes");
    file_.read(record.data_position, record.data_length, buffer_);
    for (std::uint32_t k = 0; k < count; ++k) {
      const std::uint8_t* entry = buffer_.data() + 12 * k;
      const std::uint32_t offset = read_u32(entry + 8);
      auto it = current_chunk_->messages.find(offset);
      if (it == current_chunk_->messages.end() || it->second.connection != connection)
        fail("corrupted: " + at + " points at offset " + std::to_string(offset) +
             ", which is not a message of connection " + std::to_string(connection) +
             " in the chunk at byte " + std::to_string(current_chunk_->position));
      if (const std::uint64_t time = read_u64(entry); time != it->second.time) {
        auto topic = topics_.find(connection);
        fail("index corrupted: run rosbag reindex (" + at + ", topic '" +
             (topic == topics_.end() ? std::string("?") : topic->second) + "' (connection " +
             std::to_string(connection) + "), gives time " + time_text(time) +
             " for the message at offset " + std::to_string(offset) + " of the chunk at byte " +
             std::to_string(current_chunk_->position) + ", whose record has time " +
             time_text(it->second.time) + ")");
      }
    }
    current_chunk_->connections_used.insert(connection);
  }

  // A chunk-info record of the index section: it must point at a chunk.
  void chunk_info(const Record& record, const std::string& where) {
    const std::string at = "chunk-info record at byte " + std::to_string(record.position);
    const std::uint32_t version_field = field_u32(record.fields, "ver", where);
    const std::uint64_t chunk_position = field_u64(record.fields, "chunk_pos", where);
    field_u64(record.fields, "start_time", where);
    field_u64(record.fields, "end_time", where);
    const std::uint32_t count = field_u32(record.fields, "count", where);
    if (version_field != 1)
      fail("corrupted: " + at + " has version " + std::to_string(version_field));
    if (static_cast<std::uint64_t>(count) * 8 != record.data_length)
      fail("corrupted: " + at + " counts " + std::to_string(count) + " connections in " +
           std::to_string(record.data_length) + " bytes");
    if (!chunks_.count(chunk_position))
      fail("corrupted: " + at + " points at byte " + std::to_string(chunk_position) +
           ", which is not a chunk");
    file_.read(record.data_position, record.data_length, buffer_);
    for (std::uint32_t k = 0; k < count; ++k)
      chunk_connections_.insert(read_u32(buffer_.data() + 8 * k));
    ++chunk_infos_;
  }

  // the whole file: the header's counts and the index's position, every connection a chunk
  // uses present in the index
  void check_totals() const {
    if (first_)
      fail("truncated: the file ends after the version line");
    if (!record_starts_.count(index_position_))
      fail("corrupted: the bag header places the index at byte " + std::to_string(index_position_) +
           ", which is not the start of a record");
    if (chunks_.size() != chunk_count_ || chunk_infos_ != chunk_count_)
      fail("corrupted or truncated: the bag header announces " + std::to_string(chunk_count_) +
           " chunks; found " + std::to_string(chunks_.size()) + " chunks and " +
           std::to_string(chunk_infos_) + " chunk-info records");
    if (connections_.size() != connection_count_)
      fail("corrupted or truncated: the bag header announces " + std::to_string(connection_count_) +
           " connections; the index holds " + std::to_string(connections_.size()));
    for (const auto& [chunk_position, chunk] : chunks_) {
      for (std::uint32_t connection : chunk->connections_used) {
        if (!connections_.count(connection))
          fail("corrupted: the chunk at byte " + std::to_string(chunk_position) +
               " uses connection " + std::to_string(connection) + ", which the index lacks");
      }
    }
    for (std::uint32_t connection : chunk_connections_) {
      if (!connections_.count(connection))
        fail("corrupted: connection " + std::to_string(connection) +
             " is used in a chunk but missing from the index");
    }
  }

  const File& file_;
  std::vector<std::uint8_t> buffer_, plain_;
  bool first_ = true;
  std::uint64_t index_position_ = 0;
  std::uint32_t connection_count_ = 0, chunk_count_ = 0, chunk_infos_ = 0;
  std::set<std::uint64_t> record_starts_;
  std::map<std::uint64_t, std::unique_ptr<Chunk>> chunks_;
  Chunk* current_chunk_ = nullptr;
  std::set<std::uint32_t> connections_, chunk_connections_;
  std::map<std::uint32_t, std::string> topics_;  // connection id -> topic
};

// bounds-checked walk over serialized bytes
class Wire {
 public:
  Wire(const std::uint8_t* data, std::size_t size) : data_(data), left_(size) {}
  bool skip(std::size_t bytes) {
    if (bytes > left_)
      return false;
    data_ += bytes;
    left_ -= bytes;
    return true;
  }
  bool u32(std::uint32_t* value) {
    if (left_ < 4)
      return false;
    *value = read_u32(data_);
    return skip(4);
  }
  bool string() {
    std::uint32_t length = 0;
    return u32(&length) && skip(length);
  }
  bool array(std::size_t element) {
    std::uint32_t count = 0;
    return u32(&count) && static_cast<std::uint64_t>(count) * element <= left_ &&
           skip(static_cast<std::size_t>(count) * element);
  }
  bool strings() {
    std::uint32_t count = 0;
    if (!u32(&count) || count > left_ / 4)
      return false;
    for (std::uint32_t i = 0; i < count; ++i) {
      if (!string())
        return false;
    }
    return true;
  }
  bool header() { return skip(4) && skip(8) && string(); }
  bool done() const { return left_ == 0; }

 private:
  const std::uint8_t* data_;
  std::size_t left_;
};

}  // namespace

std::string check_bag_structure(const std::string& path) {
  return with_bag_file(path, [](const File& file) { StructureCheck(file).run(); });
}

std::string check_bag_opens(const std::string& path) {
  return with_bag_file(path, [](const File& file) {
    std::vector<std::uint8_t> buffer;
    check_version(file, buffer);
  });
}

WireType wire_type_of(MessageType type) {
  switch (type) {
    case MessageType::kJointState:
      return WireType::kJointState;
    case MessageType::kObservation:
      return WireType::kObservation;
    case MessageType::kFloat64MultiArray:
      return WireType::kFloat64MultiArray;
    case MessageType::kPoseStamped:
      return WireType::kPoseStamped;
    case MessageType::kPointStamped:
      return WireType::kPointStamped;
    case MessageType::kTwistStamped:
      return WireType::kTwistStamped;
    case MessageType::kAction:
      return WireType::kAction;
    case MessageType::kOdometry:
      return WireType::kOdometry;
    case MessageType::kImu:
      return WireType::kImu;
    case MessageType::kLaserScan:
      return WireType::kLaserScan;
    case MessageType::kWrenchStamped:
      return WireType::kWrenchStamped;
    case MessageType::kTwist:
      return WireType::kTwist;
    case MessageType::kJoy:
      return WireType::kJoy;
    case MessageType::kTfMessage:
      return WireType::kTfMessage;
    case MessageType::kJointTrajectory:
      return WireType::kJointTrajectory;
  }
  return WireType::kObservation;
}

bool check_message_bytes(WireType type, const std::uint8_t* data, std::size_t size) {
  Wire wire(data, size);
  bool ok = true;
  switch (type) {
    case WireType::kJointState:
      ok = wire.header() && wire.strings() && wire.array(8) && wire.array(8) && wire.array(8);
      break;
    case WireType::kObservation:
      ok = wire.header() && wire.array(8);
      break;
    case WireType::kAction:
      ok = wire.header() && wire.skip(8) && wire.array(8);
      break;
    case WireType::kFloat64MultiArray: {
      // layout: MultiArrayDimension[] (string label, uint32 size, uint32 stride), data_offset
      std::uint32_t dims = 0;
      ok = wire.u32(&dims) && dims <= size / 12;
      for (std::uint32_t i = 0; ok && i < dims; ++i)
        ok = wire.string() && wire.skip(8);
      ok = ok && wire.skip(4) && wire.array(8);
      break;
    }
    case WireType::kPoseStamped:
      ok = wire.header() && wire.skip(7 * 8);
      break;
    case WireType::kPointStamped:
      ok = wire.header() && wire.skip(3 * 8);
      break;
    case WireType::kTwistStamped:
    case WireType::kWrenchStamped:
      ok = wire.header() && wire.skip(6 * 8);
      break;
    case WireType::kTwist:
      ok = wire.skip(6 * 8);
      break;
    case WireType::kOdometry:
      // child_frame_id, pose (7) + covariance (36), twist (6) + covariance (36)
      ok = wire.header() && wire.string() && wire.skip((7 + 36 + 6 + 36) * 8);
      break;
    case WireType::kImu:
      // orientation (4), angular velocity (3), linear acceleration (3), three 3x3 covariances
      ok = wire.header() && wire.skip((4 + 3 + 3 + 3 * 9) * 8);
      break;
    case WireType::kLaserScan:
      // seven float32 (angles, increments, times, range limits), ranges, intensities
      ok = wire.header() && wire.skip(7 * 4) && wire.array(4) && wire.array(4);
      break;
    case WireType::kJoy:
      ok = wire.header() && wire.array(4) && wire.array(4);
      break;
    case WireType::kTfMessage: {
      // TransformStamped[]: header, child_frame_id, translation (3) and rotation (4)
      std::uint32_t count = 0;
      ok = wire.u32(&count) && count <= size / (12 + 4 + 4 + 56);
      for (std::uint32_t i = 0; ok && i < count; ++i)
        ok = wire.header() && wire.string() && wire.skip(7 * 8);
      break;
    }
    case WireType::kJointTrajectory: {
      // joint_names, then points: four float64 arrays and a duration each
      std::uint32_t count = 0;
      ok = wire.header() && wire.strings() && wire.u32(&count) && count <= size / (4 * 4 + 8);
      for (std::uint32_t i = 0; ok && i < count; ++i)
        ok = wire.array(8) && wire.array(8) && wire.array(8) && wire.array(8) && wire.skip(8);
      break;
    }
    case WireType::kFloat64:
      ok = wire.skip(8);
      break;
    case WireType::kEpisodeResult:
      ok = wire.header() && wire.string() && wire.skip(4 + 8 + 8 + 4) && wire.string() &&
           wire.skip(8 + 4) && wire.string();
      break;
  }
  return ok && wire.done();
}

}  // namespace adr_imitation::ingest
