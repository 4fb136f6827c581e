// What the data spec's parser and its emitter share: which types are arrays and how a
// component group expands.
#pragma once

#include <string>
#include <vector>

#include "adr_imitation/ingest/data_spec.h"

namespace adr_imitation::ingest::detail {

/// Observation, Float64MultiArray and Action: values in a `data` array.
bool is_array_type(MessageType type);

/// Expands a component group ("position" -> position.x, .y, .z; a quaternion group in the
/// `orientation` form) or keeps one component ("position.x") into `out`; `command` keeps only
/// the components a command can carry (no yaw). False when `field` is neither (the names are
/// those of the component table, message_fields.h).
bool expand_geometry_field(MessageType type, OrientationForm orientation, const std::string& field,
                           bool command, std::vector<std::string>* out);

}  // namespace adr_imitation::ingest::detail
