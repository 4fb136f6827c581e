// The model file: one versioned, checksummed binary file, written atomically.
//
// Layout (little-endian): magic "ADRMODEL" (8 bytes), format version (u32), payload size (u64),
// CRC-32 of the payload (u32), payload. The payload is a fixed sequence of sections (dimensions,
// normaliser, policy, density models, training config, dataset summary, metrics, data spec).
#pragma once

#include <cstdint>
#include <string>

#include "adr_imitation/core/model.h"

namespace adr_imitation::core {

constexpr std::uint32_t kModelFormatVersion = 1;

/// Outcome of a save or load: `ok`, or a message meant for the user.
struct FileStatus {
  bool ok = true;
  std::string message;
  static FileStatus failure(std::string text) { return {false, std::move(text)}; }
};

/// The bytes of a model file.
std::string serialize_model(const Model& model);

/// Parses the bytes of a model file. Rejects, with specific messages and never crashing or
/// allocating without bound: short/truncated input, a wrong magic, an unsupported version, a
/// checksum mismatch, malformed sections and inconsistent dimensions. `source` names the input
/// in messages (usually the path).
FileStatus deserialize_model(const std::string& bytes, const std::string& source, Model* model);

/// Writes `model` to `path` atomically: a temporary file in the same directory, fsync, rename,
/// fsync of the directory. On failure the previous file at `path` is untouched. On success
/// `file_crc32` (optional) receives the CRC-32 of the whole file written: the model's identity,
/// as the policy server reports it ("model crc32") and as files written beside the model name
/// it (format_crc32()).
FileStatus save_model(const std::string& path, const Model& model,
                      std::uint32_t* file_crc32 = nullptr);

/// Reads and validates a model file.
FileStatus load_model(const std::string& path, Model* model);

/// CRC-32 (IEEE 802.3) of `size` bytes.
std::uint32_t crc32(const void* data, std::size_t size);

/// A CRC-32 as 8 lower-case hex digits ("0a1b2c3d"), the form the policy server shows.
std::string format_crc32(std::uint32_t crc);

}  // namespace adr_imitation::core
