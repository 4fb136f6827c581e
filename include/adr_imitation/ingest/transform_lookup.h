// A tf source's value: the transform between its two frames at a time, from a tf2 buffer (a
// BufferCore fed with a bag's /tf and /tf_static in training, the listener's tf2_ros::Buffer in
// the server), by one rule for both.
#pragma once

#include <geometry_msgs/TransformStamped.h>
#include <tf2/buffer_core.h>

#include <string>

#include "adr_imitation/ingest/data_spec.h"

namespace adr_imitation::ingest {

/// Looks up `source`'s transform (target_frame <- source_frame) at `time` (seconds) into `out`:
/// interpolated where the buffer covers that time; the newest transform when `time` is past
/// the newest data by at most `max_slop` (a sensor's message stamped just after the last tf
/// update); otherwise false with tf2's reason in `error` (the frame does not exist, the tree
/// is not connected, the time is outside the buffer). No allocation on success.
bool lookup_transform(const tf2::BufferCore& buffer, const ObservationSource& source, double time,
                      double max_slop, geometry_msgs::TransformStamped* out, std::string* error);

}  // namespace adr_imitation::ingest
