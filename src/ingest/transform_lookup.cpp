#include "adr_imitation/ingest/transform_lookup.h"

#include <tf2/exceptions.h>

namespace adr_imitation::ingest {

bool lookup_transform(const tf2::BufferCore& buffer, const ObservationSource& source, double time,
                      double max_slop, geometry_msgs::TransformStamped* out, std::string* error) {
  try {
    *out = buffer.lookupTransform(source.target_frame, source.source_frame, ros::Time(time));
    return true;
  } catch (const tf2::ExtrapolationException& e) {
    // past the newest data by a little: the newest transform, as a message source's newest
    // message pairs within max_slop
    try {
      *out = buffer.lookupTransform(source.target_frame, source.source_frame, ros::Time(0));
      const double age = time - out->header.stamp.toSec();
      if (age >= 0.0 && age <= max_slop + 1e-9)
        return true;
    } catch (const tf2::TransformException&) {
    }
    *error = e.what();
  } catch (const tf2::TransformException& e) {
    *error = e.what();
  }
  return false;
}

}  // namespace adr_imitation::ingest
