// A tf source's value: the transform between its two frames at a time, from a tf2 buffer (a
// BufferCore fed with a bag's /tf and /tf_static in training, the listener's tf2_ros::Buffer in
// the server), by one rule for both.
#pragma once

#include <geometry_msgs/TransformStamped.h>
#include <tf2/buffer_core.h>

#include <string>
#include <unordered_map>
#include <vector>

#include "adr_imitation/ingest/data_spec.h"

namespace adr_imitation::ingest {

/// The stamps of the dynamic transforms a tf2 buffer holds, per child frame, in time order:
/// what tf2 does not tell and lookup_transform() needs to refuse a transform interpolated
/// across a gap (tf2 interpolates between any two transforms, however far apart). Bag
/// ingestion keeps them beside its buffer, which holds the whole bag; a live buffer fills as
/// time passes, so the newest-transform rule already covers its gaps.
class TransformStamps {
 public:
  /// A dynamic transform the buffer was given (static ones are valid at every time).
  void add(const geometry_msgs::TransformStamped& transform);
  void clear() { stamps_.clear(); }
  /// The newest stamp (seconds) of a transform of `child_frame` at or before `time`; false when
  /// there is none (a frame without dynamic transforms, or none yet by then).
  bool newest_at_or_before(const std::string& child_frame, double time, double* stamp) const;
  /// True when `child_frame` has dynamic transforms.
  bool is_dynamic(const std::string& child_frame) const { return stamps_.count(child_frame) > 0; }

 private:
  std::unordered_map<std::string, std::vector<double>> stamps_;
};

/// Looks up `source`'s transform (target_frame <- source_frame) at `time` (seconds) into `out`:
/// interpolated where the buffer covers that time; the newest transform when `time` is past
/// the newest data by at most `max_slop` (a sensor's message stamped just after the last tf
/// update); otherwise false with tf2's reason in `error` (the frame does not exist, the tree
/// is not connected, the time is outside the buffer). No allocation on success.
///
/// With `stamps` (those of the buffer's dynamic transforms), each dynamic transform of the
/// chain between the two frames must also have one at most `max_slop` before `time`, as a
/// message source's newest message must: a time inside a gap of the tf data longer than that
/// is refused ("transform 'odom' -> 'base_link': the newest at or before this time is at
/// t=100.300000, 0.056 s earlier (more than max_slop 0.05)") instead of interpolated across it.
/// This check allocates.
bool lookup_transform(const tf2::BufferCore& buffer, const ObservationSource& source, double time,
                      double max_slop, geometry_msgs::TransformStamped* out, std::string* error,
                      const TransformStamps* stamps = nullptr);

}  // namespace adr_imitation::ingest
