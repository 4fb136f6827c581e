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
/// fsync of the directory. On failure the previous file at `path` is untouched.
FileStatus save_model(const std::string& path, const Model& model);

/// Reads and validates a model file.
FileStatus load_model(const std::string& path, Model* model);

/// CRC-32 (IEEE 802.3) of `size` bytes.
std::uint32_t crc32(const void* data, std::size_t size);

}  // namespace adr_imitation::core
