#include "adr_imitation/ingest/observation_composer.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "data_spec_detail.h"
#include "message_values.h"

namespace adr_imitation::ingest {

using detail::finite_status;

namespace {

// the array values the spec selects (`indices`, or all `dim` of them)
ValueStatus array_values(const std::vector<int>& indices, int spec_dim, int dim,
                         const std::vector<double>& data, double* out) {
  if (!indices.empty()) {
    if (spec_dim > 0 && data.size() != static_cast<std::size_t>(spec_dim))
      return ValueStatus::kWrongDimension;
    for (std::size_t k = 0; k < indices.size(); ++k) {
      const auto index = static_cast<std::size_t>(indices[k]);
      if (index >= data.size())
        return ValueStatus::kWrongDimension;
      out[k] = data[index];
    }
    return finite_status(out, dim);
  }
  if (dim == 0 || data.size() != static_cast<std::size_t>(dim))
    return ValueStatus::kWrongDimension;
  std::copy(data.begin(), data.end(), out);
  return finite_status(out, dim);
}

// One range per ray or per sector (the minimum of its rays), REP 117: a range below range_min
// (-inf included) reads as range_min, one above range_max (+inf included) as range_max, NaN
// rays are skipped; a ray or sector of NaN only stays NaN (the message is non-finite).
ValueStatus scan_values(const sensor_msgs::LaserScan& msg, int sectors, double* out) {
  const std::size_t rays = msg.ranges.size();
  const std::size_t count = sectors > 0 ? static_cast<std::size_t>(sectors) : rays;
  const double low = msg.range_min, high = msg.range_max;
  for (std::size_t k = 0; k < count; ++k) {
    const std::size_t begin = k * rays / count, end = (k + 1) * rays / count;
    double nearest = std::numeric_limits<double>::quiet_NaN();
    for (std::size_t r = begin; r < end; ++r) {
      const double range = msg.ranges[r];
      if (std::isnan(range))
        continue;
      const double clamped = range < low ? low : (range > high ? high : range);
      if (!(clamped >= nearest))  // true for the first (nearest is NaN) and every nearer one
        nearest = clamped;
    }
    out[k] = nearest;
  }
  return finite_status(out, static_cast<int>(count));
}

}  // namespace

const char* pair_status_name(PairStatus status) {
  switch (status) {
    case PairStatus::kOk:
      return "ok";
    case PairStatus::kBeforeFirstObservation:
      return "before_first_observation";
    case PairStatus::kSlopExceeded:
      return "slop_exceeded";
    case PairStatus::kNonFinite:
      return "non_finite";
    case PairStatus::kWrongDimension:
      return "wrong_dimension";
    case PairStatus::kNonMonotonic:
      return "non_monotonic_stamps";
    case PairStatus::kNoTransform:
      return "no_transform";
    case PairStatus::kCount:
      break;
  }
  return "unknown";
}

PairStatus pair_rule(bool have, double observation_time, ValueStatus value_status,
                     double action_time, double max_slop) {
  if (!have || observation_time > action_time)
    return PairStatus::kBeforeFirstObservation;
  if (value_status == ValueStatus::kWrongDimension)
    return PairStatus::kWrongDimension;
  if (value_status == ValueStatus::kNonFinite)
    return PairStatus::kNonFinite;
  if (value_status == ValueStatus::kNoTransform)
    return PairStatus::kNoTransform;
  // a tiny tolerance so that stamps equal up to rounding of the offsets still pair
  if (action_time - observation_time > max_slop + 1e-9)
    return PairStatus::kSlopExceeded;
  return PairStatus::kOk;
}

ObservationComposer::ObservationComposer(const DataSpec& spec) : max_slop_(spec.max_slop) {
  for (const ObservationSource& source : spec.observation) {
    Slot slot;
    slot.spec = source;
    slot.dim = source.declared_dimension();
    slot.fixed_dim = slot.dim > 0;
    if (source.type == MessageType::kJointState)
      slot.joint_indices.assign(source.joints.size(), -1);
    slot.components = detail::component_codes(source.type, ingest::value_names(source));
    slot.latest = Eigen::VectorXd::Zero(slot.dim);
    sources_.push_back(std::move(slot));
  }
}

std::vector<int> ObservationComposer::sources_of_topic(const std::string& topic) const {
  std::vector<int> out;
  for (int i = 0; i < num_sources(); ++i) {
    if (sources_[i].spec.topic == topic)
      out.push_back(i);
  }
  return out;
}

bool ObservationComposer::dimensions_known() const {
  for (const Slot& slot : sources_) {
    if (slot.dim == 0)
      return false;
  }
  return true;
}

int ObservationComposer::dimension() const {
  int total = 0;
  for (const Slot& slot : sources_)
    total += slot.dim;
  return total;
}

int ObservationComposer::source_offset(int index) const {
  int offset = 0;
  for (int i = 0; i < index; ++i)
    offset += sources_[i].dim;
  return offset;
}

ObservationSource ObservationComposer::resolved_source(int index) const {
  const Slot& slot = sources_[index];
  ObservationSource resolved = slot.spec;
  if (detail::is_array_type(resolved.type) && resolved.indices.empty() && resolved.dim == 0)
    resolved.dim = slot.dim;
  if (resolved.type == MessageType::kLaserScan && resolved.dim == 0)
    resolved.dim = slot.rays;  // rays, also when they are reduced to sectors
  if (resolved.type == MessageType::kJoy && resolved.axes.empty() && resolved.buttons.empty()) {
    for (int i = 0; i < slot.axes; ++i)
      resolved.axes.push_back(i);
    for (int i = 0; i < slot.buttons; ++i)
      resolved.buttons.push_back(i);
  }
  return resolved;
}

std::vector<std::string> ObservationComposer::value_names() const {
  std::vector<std::string> names;
  for (int s = 0; s < num_sources(); ++s) {
    for (const std::string& name : ingest::value_names(resolved_source(s)))
      names.push_back(sources_[s].spec.topic + ":" + name);
  }
  return names;
}

template <typename Message>
bool ObservationComposer::is_type_of(const Slot& slot) const {
  if constexpr (std::is_same_v<Message, geometry_msgs::TransformStamped>)
    return slot.spec.type == MessageType::kTfMessage;
  else
    return visit_message_type(slot.spec.type, [](auto tag) {
      return std::is_same_v<typename decltype(tag)::type, Message>;
    });
}

template <typename Message>
bool ObservationComposer::resolve_dimension(Slot& slot, const Message& msg) {
  if constexpr (kIsArrayMessage<Message>) {
    if (slot.dim == 0 && slot.spec.indices.empty()) {
      if (msg.data.empty())
        return false;
      slot.dim = static_cast<int>(msg.data.size());
    }
  } else if constexpr (std::is_same_v<Message, sensor_msgs::LaserScan>) {
    if (slot.rays == 0) {
      const int rays = static_cast<int>(msg.ranges.size());
      if (rays == 0 || (slot.spec.dim > 0 && rays != slot.spec.dim) || rays < slot.spec.sectors)
        return false;
      slot.rays = rays;
      if (slot.dim == 0)
        slot.dim = rays;
    }
  } else if constexpr (std::is_same_v<Message, sensor_msgs::Joy>) {
    if (slot.spec.axes.empty() && slot.spec.buttons.empty() && slot.axes < 0) {
      if (msg.axes.empty() && msg.buttons.empty())
        return false;
      slot.axes = static_cast<int>(msg.axes.size());
      slot.buttons = static_cast<int>(msg.buttons.size());
      slot.dim = slot.axes + slot.buttons;
    }
  }
  return true;
}

template <typename Message>
ValueStatus ObservationComposer::extract(int index, const Message& msg, double* out) {
  Slot& slot = sources_[index];
  if (!is_type_of<Message>(slot) || !resolve_dimension(slot, msg))
    return ValueStatus::kWrongDimension;
  if constexpr (kIsArrayMessage<Message>) {
    return array_values(slot.spec.indices, slot.spec.dim, slot.dim, msg.data, out);
  } else if constexpr (std::is_same_v<Message, sensor_msgs::JointState>) {
    if (!detail::map_names(slot.spec.joints, msg.name, slot.joint_indices))
      return ValueStatus::kWrongDimension;
    int written = 0;
    for (const std::string& field : slot.spec.fields) {
      const std::vector<double>& values = field == "position"   ? msg.position
                                          : field == "velocity" ? msg.velocity
                                                                : msg.effort;
      for (const int k : slot.joint_indices) {
        if (static_cast<std::size_t>(k) >= values.size())
          return ValueStatus::kWrongDimension;
        out[written++] = values[k];
      }
    }
    return finite_status(out, written);
  } else if constexpr (std::is_same_v<Message, sensor_msgs::LaserScan>) {
    if (msg.ranges.size() != static_cast<std::size_t>(slot.rays))
      return ValueStatus::kWrongDimension;
    return scan_values(msg, slot.spec.sectors, out);
  } else if constexpr (std::is_same_v<Message, sensor_msgs::Joy>) {
    int written = 0;
    if (slot.spec.axes.empty() && slot.spec.buttons.empty()) {
      if (msg.axes.size() != static_cast<std::size_t>(slot.axes) ||
          msg.buttons.size() != static_cast<std::size_t>(slot.buttons))
        return ValueStatus::kWrongDimension;
      for (const float axis : msg.axes)
        out[written++] = axis;
      for (const int button : msg.buttons)
        out[written++] = button;
    } else {
      for (const int k : slot.spec.axes) {
        if (static_cast<std::size_t>(k) >= msg.axes.size())
          return ValueStatus::kWrongDimension;
        out[written++] = msg.axes[k];
      }
      for (const int k : slot.spec.buttons) {
        if (static_cast<std::size_t>(k) >= msg.buttons.size())
          return ValueStatus::kWrongDimension;
        out[written++] = msg.buttons[k];
      }
    }
    return finite_status(out, written);
  } else {
    return detail::geometry_values(slot.components, msg, out);
  }
}

template <typename Message>
std::string ObservationComposer::describe_mismatch(int index, const Message& msg) const {
  const Slot& slot = sources_[index];
  const MessageType type = slot.spec.type;
  if constexpr (kIsArrayMessage<Message>) {
    return detail::describe_array_mismatch(type, slot.spec.dim, slot.spec.indices, slot.dim,
                                           msg.data.size());
  } else if constexpr (std::is_same_v<Message, sensor_msgs::JointState>) {
    if (std::string why = detail::missing_name(slot.spec.joints, msg.name, "message"); !why.empty())
      return why;
    for (const std::string& field : slot.spec.fields) {
      const std::vector<double>& values = field == "position"   ? msg.position
                                          : field == "velocity" ? msg.velocity
                                                                : msg.effort;
      if (values.size() < msg.name.size())
        return field + " has " + std::to_string(values.size()) + " values for " +
               std::to_string(msg.name.size()) + " joints";
    }
    return {};
  } else if constexpr (std::is_same_v<Message, sensor_msgs::LaserScan>) {
    const std::size_t rays = msg.ranges.size();
    if (slot.spec.sectors > 0 && rays < static_cast<std::size_t>(slot.spec.sectors))
      return "sensor_msgs/LaserScan message has " + std::to_string(rays) +
             " rays, fewer than the data spec's " + std::to_string(slot.spec.sectors) + " sectors";
    return detail::describe_array_mismatch(type, slot.spec.dim, {}, slot.rays, rays, "ray");
  } else if constexpr (std::is_same_v<Message, sensor_msgs::Joy>) {
    const auto need = [](const std::vector<int>& indices) {
      return indices.empty() ? 0 : *std::max_element(indices.begin(), indices.end()) + 1;
    };
    const std::string counts = "sensor_msgs/Joy message has " + std::to_string(msg.axes.size()) +
                               " axes and " + std::to_string(msg.buttons.size()) + " buttons";
    if (slot.spec.axes.empty() && slot.spec.buttons.empty()) {
      if (slot.axes >= 0 && (msg.axes.size() != static_cast<std::size_t>(slot.axes) ||
                             msg.buttons.size() != static_cast<std::size_t>(slot.buttons)))
        return counts + "; earlier messages had " + std::to_string(slot.axes) + " and " +
               std::to_string(slot.buttons);
      return msg.axes.empty() && msg.buttons.empty() ? counts : "";
    }
    if (msg.axes.size() < static_cast<std::size_t>(need(slot.spec.axes)) ||
        msg.buttons.size() < static_cast<std::size_t>(need(slot.spec.buttons)))
      return counts + "; the data spec's indices need " + std::to_string(need(slot.spec.axes)) +
             " and " + std::to_string(need(slot.spec.buttons));
    return {};
  } else {
    (void)msg;
    (void)type;
    return {};  // a fixed layout: never a mismatch to describe
  }
}

double ObservationComposer::message_time(int index, const std_msgs::Header* header,
                                         const ros::Time& receive) const {
  const ObservationSource& spec = sources_[index].spec;
  const double base = (spec.stamp == StampSource::kHeader && header != nullptr)
                          ? seconds_of(header->stamp)
                          : seconds_of(receive);
  return base + spec.time_offset;
}

template <typename Message>
bool ObservationComposer::update(int index, const Message& msg, const ros::Time& receive) {
  Slot& slot = sources_[index];
  const double time = message_time(index, header_of(msg), receive);
  if (slot.have && time < slot.latest_time)
    return false;
  // a source whose length is not known yet takes it from this message
  resolve_dimension(slot, msg);
  if (slot.latest.size() != slot.dim)
    slot.latest.resize(slot.dim);
  slot.latest_status = extract(index, msg, slot.latest.data());
  slot.latest_time = time;
  slot.have = true;
  return true;
}

void ObservationComposer::update_transform(int index,
                                           const geometry_msgs::TransformStamped& transform,
                                           double time, bool found) {
  Slot& slot = sources_[index];
  // not found: an incomplete observation until the transform can be looked up again
  slot.latest_status =
      found ? extract(index, transform, slot.latest.data()) : ValueStatus::kNoTransform;
  slot.latest_time = time;
  slot.have = true;
}

PairStatus ObservationComposer::compose(double action_time, double* out) const {
  for (int i = 0; i < num_sources(); ++i) {
    const Slot& slot = sources_[i];
    const PairStatus status =
        pair_rule(slot.have, slot.latest_time, slot.latest_status, action_time, max_slop_);
    if (status != PairStatus::kOk) {
      last_failed_source_ = i;
      return status;
    }
  }
  int offset = 0;
  for (const Slot& slot : sources_) {
    for (int k = 0; k < slot.dim; ++k)
      out[offset + k] = slot.latest[k];
    offset += slot.dim;
  }
  last_failed_source_ = -1;
  return PairStatus::kOk;
}

void ObservationComposer::clear() {
  for (Slot& slot : sources_) {
    slot.have = false;
    slot.latest_time = 0.0;
    slot.latest_status = ValueStatus::kOk;
  }
}

// every class a source reads (message_types.h), and a tf source's looked-up transform
#define ADR_COMPOSER_CLASS(Message)                                                       \
  template ValueStatus ObservationComposer::extract(int, const Message&, double*);        \
  template std::string ObservationComposer::describe_mismatch(int, const Message&) const; \
  template bool ObservationComposer::update(int, const Message&, const ros::Time&);
ADR_COMPOSER_CLASS(sensor_msgs::JointState)
ADR_COMPOSER_CLASS(adr_imitation::Observation)
ADR_COMPOSER_CLASS(std_msgs::Float64MultiArray)
ADR_COMPOSER_CLASS(geometry_msgs::PoseStamped)
ADR_COMPOSER_CLASS(geometry_msgs::PointStamped)
ADR_COMPOSER_CLASS(geometry_msgs::TwistStamped)
ADR_COMPOSER_CLASS(geometry_msgs::Twist)
ADR_COMPOSER_CLASS(geometry_msgs::WrenchStamped)
ADR_COMPOSER_CLASS(nav_msgs::Odometry)
ADR_COMPOSER_CLASS(sensor_msgs::Imu)
ADR_COMPOSER_CLASS(sensor_msgs::LaserScan)
ADR_COMPOSER_CLASS(sensor_msgs::Joy)
ADR_COMPOSER_CLASS(geometry_msgs::TransformStamped)
#undef ADR_COMPOSER_CLASS

}  // namespace adr_imitation::ingest
