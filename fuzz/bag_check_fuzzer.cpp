// Fuzz target: the bag pre-check, then ingestion when the check passes, as the trainer runs
// them. Any file must give either a sound bag that ingests (or is refused with an error naming
// it) or a structural error; nothing may crash, hang or allocate without bound (libFuzzer's
// -rss_limit_mb and -timeout). Every message checker also sees the raw bytes.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "adr_imitation/ingest/bag_check.h"
#include "adr_imitation/ingest/bag_ingest.h"

namespace {

std::string bag_path() {
  static const std::string path = (std::filesystem::temp_directory_path() /
                                   ("adr_fuzz_bag_" + std::to_string(getpid()) + ".bag"))
                                      .string();
  return path;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace adr_imitation::ingest;
  for (int type = 0; type <= static_cast<int>(WireType::kEpisodeResult); ++type)
    check_message_bytes(static_cast<WireType>(type), data, size);
  {
    std::ofstream out(bag_path(), std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  const std::string structure = check_bag_structure(bag_path());
  if (!structure.empty()) {
    if (structure.rfind("bag '" + bag_path() + "': ", 0) != 0) {
      std::fprintf(stderr, "error without the bag's name: %s\n", structure.c_str());
      std::abort();
    }
    return 0;
  }
  const IngestionResult result = ingest_bags(default_data_spec(), {bag_path()}, {});
  if (!result.ok && result.error.empty()) {
    std::fprintf(stderr, "ingestion failed without an error\n");
    std::abort();
  }
  return 0;
}
