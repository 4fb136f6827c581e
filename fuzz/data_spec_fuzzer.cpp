// Fuzz target: the data-spec parser. Any text either parses, or is refused with a message that
// names a key; a parsed spec re-emitted in normal form parses to the same normal form.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "adr_imitation/ingest/data_spec.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace adr_imitation::ingest;
  const std::string text(reinterpret_cast<const char*>(data), size);
  const DataSpecResult parsed = parse_data_spec(text);
  if (!parsed.ok) {
    if (parsed.error.rfind("data spec: ", 0) != 0) {
      std::fprintf(stderr, "error without the 'data spec: ' prefix: %s\n", parsed.error.c_str());
      std::abort();
    }
    return 0;
  }
  const std::string normal = to_yaml(parsed.spec);
  const DataSpecResult again = parse_data_spec(normal);
  if (!again.ok || to_yaml(again.spec) != normal) {
    std::fprintf(stderr, "normal form does not round-trip: %s\n%s\n", again.error.c_str(),
                 normal.c_str());
    std::abort();
  }
  return 0;
}
