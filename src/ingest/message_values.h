// The value readers the observation composer and the action extractor share: finiteness, the
// component tables, joint lookups by name and the array-length messages.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "adr_imitation/ingest/message_fields.h"
#include "adr_imitation/ingest/observation_composer.h"

namespace adr_imitation::ingest::detail {

inline ValueStatus finite_status(const double* values, int count) {
  for (int i = 0; i < count; ++i) {
    if (!std::isfinite(values[i]))
      return ValueStatus::kNonFinite;
  }
  return ValueStatus::kOk;
}

/// The components of a geometry message by their codes (message_fields.h).
template <typename Geometry>
ValueStatus geometry_values(const std::vector<int>& components, const Geometry& msg, double* out) {
  const auto& fields = GeometryFields<Geometry>::kFields;
  for (std::size_t k = 0; k < components.size(); ++k)
    out[k] = fields[components[k]].read(msg);
  return finite_status(out, static_cast<int>(components.size()));
}

/// The codes of the components named in `names` (message_fields.h), in that order.
inline std::vector<int> component_codes(MessageType type, const std::vector<std::string>& names) {
  std::vector<int> codes;
  for (const std::string& name : names) {
    const int code = geometry_field_code(type, name);
    if (code >= 0)
      codes.push_back(code);
  }
  return codes;
}

/// Finds each of `wanted` in `names`, reusing the cached position when it still matches
/// (no allocation); false when one is missing.
inline bool map_names(const std::vector<std::string>& wanted, const std::vector<std::string>& names,
                      std::vector<int>& cache) {
  for (std::size_t j = 0; j < wanted.size(); ++j) {
    int& cached = cache[j];
    if (cached >= 0 && static_cast<std::size_t>(cached) < names.size() &&
        names[cached] == wanted[j])
      continue;
    cached = -1;
    for (std::size_t k = 0; k < names.size(); ++k) {
      if (names[k] == wanted[j]) {
        cached = static_cast<int>(k);
        break;
      }
    }
    if (cached < 0)
      return false;
  }
  return true;
}

/// "joint 'elbow' is not in the <what> (it names: shoulder, wrist)", or "" when every one is.
inline std::string missing_name(const std::vector<std::string>& wanted,
                                const std::vector<std::string>& names, const char* what) {
  std::string list;
  for (const auto& name : names)
    list += (list.empty() ? "" : ", ") + name;
  for (const std::string& joint : wanted) {
    if (std::find(names.begin(), names.end(), joint) == names.end())
      return "joint '" + joint + "' is not in the " + what +
             " (it names: " + (list.empty() ? std::string("no joints") : list) + ")";
  }
  return {};
}

/// Why an array of `length` values does not fit a source of `type` with the spec's `dim` and
/// `indices` (`known`: the length fixed so far, 0 = none); "" when it fits.
inline std::string describe_array_mismatch(MessageType type, int dim,
                                           const std::vector<int>& indices, int known,
                                           std::size_t length, const char* unit = "value") {
  const std::string found = std::string(message_type_name(type)) + " message has " +
                            std::to_string(length) + " " + unit + (length == 1 ? "" : "s");
  if (dim > 0 && length != static_cast<std::size_t>(dim))
    return found + "; the data spec's dim is " + std::to_string(dim);
  if (!indices.empty()) {
    const int need = *std::max_element(indices.begin(), indices.end()) + 1;
    if (length < static_cast<std::size_t>(need))
      return found + "; the data spec's indices need " + std::to_string(need);
    return "";
  }
  if (length == 0)
    return found;
  if (known > 0 && length != static_cast<std::size_t>(known))
    return found + "; earlier messages had " + std::to_string(known);
  return "";
}

}  // namespace adr_imitation::ingest::detail
