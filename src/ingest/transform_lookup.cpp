#include "adr_imitation/ingest/transform_lookup.h"

#include <tf2/exceptions.h>

#include <algorithm>
#include <cstdio>

namespace adr_imitation::ingest {

namespace {

// `frame` and its ancestors up to the root of its tree at `time`, frame first
std::vector<std::string> ancestors(const tf2::BufferCore& buffer, const std::string& frame,
                                   const ros::Time& time) {
  std::vector<std::string> chain{frame};
  std::string parent;
  while (chain.size() <= tf2::BufferCore::MAX_GRAPH_DEPTH &&
         buffer._getParent(chain.back(), time, parent))
    chain.push_back(parent);
  return chain;
}

// "" when every dynamic transform between the source's frames (the chain tf2 composed at `used`)
// has one at most max_slop before `time`, otherwise why not
std::string check_chain_ages(const tf2::BufferCore& buffer, const ObservationSource& source,
                             double time, const ros::Time& used, double max_slop,
                             const TransformStamps& stamps) {
  const std::vector<std::string> up = ancestors(buffer, source.source_frame, used);
  const std::vector<std::string> down = ancestors(buffer, source.target_frame, used);
  // the edges child -> parent from each frame up to their common ancestor
  for (const std::vector<std::string>* chain : {&up, &down}) {
    const std::vector<std::string>& other = chain == &up ? down : up;
    for (std::size_t i = 0; i + 1 < chain->size(); ++i) {
      const std::string& child = (*chain)[i];
      if (std::find(other.begin(), other.end(), child) != other.end())
        break;  // the common ancestor
      if (!stamps.is_dynamic(child))
        continue;
      const std::string edge = "transform '" + (*chain)[i + 1] + "' -> '" + child + "': ";
      double stamp = 0.0;
      if (!stamps.newest_at_or_before(child, time, &stamp))
        return edge + "none at or before this time";
      if (time - stamp > max_slop + 1e-9) {
        char text[160];
        std::snprintf(text, sizeof(text),
                      "the newest at or before this time is at t=%.6f, %.3f s earlier (more than "
                      "max_slop %g)",
                      stamp, time - stamp, max_slop);
        return edge + text;
      }
    }
  }
  return "";
}

}  // namespace

void TransformStamps::add(const geometry_msgs::TransformStamped& transform) {
  std::vector<double>& stamps = stamps_[transform.child_frame_id];
  const double stamp = transform.header.stamp.toSec();
  // in time order (a bag's tf messages mostly are: appended)
  stamps.insert(std::upper_bound(stamps.begin(), stamps.end(), stamp), stamp);
}

bool TransformStamps::newest_at_or_before(const std::string& child_frame, double time,
                                          double* stamp) const {
  const auto it = stamps_.find(child_frame);
  if (it == stamps_.end())
    return false;
  const std::vector<double>& stamps = it->second;
  const auto after = std::upper_bound(stamps.begin(), stamps.end(), time);
  if (after == stamps.begin())
    return false;
  *stamp = *(after - 1);
  return true;
}

bool lookup_transform(const tf2::BufferCore& buffer, const ObservationSource& source, double time,
                      double max_slop, geometry_msgs::TransformStamped* out, std::string* error,
                      const TransformStamps* stamps) {
  bool found = false;
  try {
    *out = buffer.lookupTransform(source.target_frame, source.source_frame, ros::Time(time));
    found = true;
  } catch (const tf2::ExtrapolationException& e) {
    // past the newest data by a little: the newest transform, as a message source's newest
    // message pairs within max_slop
    try {
      *out = buffer.lookupTransform(source.target_frame, source.source_frame, ros::Time(0));
      const double age = time - out->header.stamp.toSec();
      found = age >= 0.0 && age <= max_slop + 1e-9;
    } catch (const tf2::TransformException&) {
    }
    if (!found)
      *error = e.what();
  } catch (const tf2::TransformException& e) {
    *error = e.what();
  }
  if (found && stamps != nullptr) {
    const std::string why =
        check_chain_ages(buffer, source, time, out->header.stamp, max_slop, *stamps);
    if (!why.empty()) {
      *error = why;
      return false;
    }
  }
  return found;
}

}  // namespace adr_imitation::ingest
