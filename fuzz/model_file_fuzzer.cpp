// Fuzz target: the model loader. Any bytes either load as a model that is consistent, or are
// refused with a message; a loaded model serialises and loads again to the same bytes. Each
// input is tried as it is and, so that mutations reach the payload parser behind the checksum,
// once more as a payload under a correct header (magic, version, size, CRC-32).
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "adr_imitation/core/model_file.h"

namespace {

using namespace adr_imitation::core;

constexpr char kMagic[8] = {'A', 'D', 'R', 'M', 'O', 'D', 'E', 'L'};
constexpr std::size_t kHeaderSize = 8 + 4 + 8 + 4;

void put(std::string& out, const void* data, std::size_t size) {
  out.append(static_cast<const char*>(data), size);  // little-endian host, as the format
}

// the input's payload (after a header if it has one) under a header that matches it
std::string with_valid_header(const std::string& bytes) {
  const bool has_header =
      bytes.size() >= kHeaderSize && std::memcmp(bytes.data(), kMagic, sizeof(kMagic)) == 0;
  const std::string payload = has_header ? bytes.substr(kHeaderSize) : bytes;
  std::string out(kMagic, sizeof(kMagic));
  const std::uint32_t version = kModelFormatVersion;
  const std::uint64_t size = payload.size();
  const std::uint32_t checksum = crc32(payload.data(), payload.size());
  put(out, &version, sizeof(version));
  put(out, &size, sizeof(size));
  put(out, &checksum, sizeof(checksum));
  return out + payload;
}

void load(const std::string& bytes) {
  Model model;
  const FileStatus status = deserialize_model(bytes, "fuzz", &model);
  if (!status.ok) {
    if (status.message.rfind("model file 'fuzz': ", 0) != 0) {
      std::fprintf(stderr, "refused without naming the file: '%s'\n", status.message.c_str());
      std::abort();
    }
    return;
  }
  const std::string consistency = model.check_consistency();
  if (!consistency.empty()) {
    std::fprintf(stderr, "loaded an inconsistent model: %s\n", consistency.c_str());
    std::abort();
  }
  const std::string again = serialize_model(model);
  Model reloaded;
  if (!deserialize_model(again, "fuzz", &reloaded).ok || serialize_model(reloaded) != again) {
    std::fprintf(stderr, "a loaded model does not round-trip\n");
    std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  load(bytes);
  load(with_valid_header(bytes));
  return 0;
}
