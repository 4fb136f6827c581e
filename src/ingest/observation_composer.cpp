#include "adr_imitation/ingest/observation_composer.h"

#include <algorithm>
#include <cmath>

#include "adr_imitation/ingest/message_fields.h"

namespace adr_imitation::ingest {

namespace {

bool all_finite(const double* values, int count) {
  for (int i = 0; i < count; ++i) {
    if (!std::isfinite(values[i]))
      return false;
  }
  return true;
}

ValueStatus finite_status(const double* values, int count) {
  return all_finite(values, count) ? ValueStatus::kOk : ValueStatus::kNonFinite;
}

// the components of a geometry message by their codes (message_fields.h)
template <typename Geometry>
ValueStatus geometry_values(const std::vector<int>& components, int dim, const Geometry& msg,
                            double* out) {
  const auto& fields = GeometryFields<Geometry>::kFields;
  for (std::size_t k = 0; k < components.size(); ++k)
    out[k] = fields[components[k]].read(msg);
  return finite_status(out, dim);
}

// Why an array of `length` values does not fit a source of `type` with the spec's `dim` and
// `indices` (`known`: the length fixed so far, 0 = none); "" when it fits.
std::string describe_array_mismatch(MessageType type, int dim, const std::vector<int>& indices,
                                    int known, std::size_t length) {
  const std::string found = std::string(message_type_name(type)) + " message has " +
                            std::to_string(length) + (length == 1 ? " value" : " values");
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
    for (const std::string& name : ingest::value_names(source)) {
      const int code = geometry_field_code(source.type, name);
      if (code >= 0)
        slot.components.push_back(code);
    }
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

std::vector<std::string> ObservationComposer::value_names() const {
  std::vector<std::string> names;
  for (const Slot& slot : sources_) {
    ObservationSource resolved = slot.spec;
    if (resolved.indices.empty() && resolved.dim == 0)
      resolved.dim = slot.dim;
    for (const std::string& name : ingest::value_names(resolved))
      names.push_back(slot.spec.topic + ":" + name);
  }
  return names;
}

bool ObservationComposer::array_dim(Slot& slot, std::size_t length) {
  if (slot.dim == 0 && slot.spec.indices.empty()) {
    if (length == 0)
      return false;
    slot.dim = static_cast<int>(length);
  }
  return true;
}

ValueStatus ObservationComposer::array_values(Slot& slot, const std::vector<double>& data,
                                              double* out) {
  if (!array_dim(slot, data.size()))
    return ValueStatus::kWrongDimension;
  if (!slot.spec.indices.empty()) {
    if (slot.spec.dim > 0 && data.size() != static_cast<std::size_t>(slot.spec.dim))
      return ValueStatus::kWrongDimension;
    for (std::size_t k = 0; k < slot.spec.indices.size(); ++k) {
      const auto index = static_cast<std::size_t>(slot.spec.indices[k]);
      if (index >= data.size())
        return ValueStatus::kWrongDimension;
      out[k] = data[index];
    }
    return finite_status(out, slot.dim);
  }
  if (data.size() != static_cast<std::size_t>(slot.dim))
    return ValueStatus::kWrongDimension;
  for (int k = 0; k < slot.dim; ++k)
    out[k] = data[k];
  return finite_status(out, slot.dim);
}

ValueStatus ObservationComposer::extract(int index, const sensor_msgs::JointState& msg,
                                         double* out) {
  Slot& slot = sources_[index];
  if (slot.spec.type != MessageType::kJointState)
    return ValueStatus::kWrongDimension;
  const std::vector<std::string>& joints = slot.spec.joints;
  // re-map the joints when the cached indices do not match this message's names
  for (std::size_t j = 0; j < joints.size(); ++j) {
    int& cached = slot.joint_indices[j];
    if (cached >= 0 && static_cast<std::size_t>(cached) < msg.name.size() &&
        msg.name[cached] == joints[j])
      continue;
    cached = -1;
    for (std::size_t k = 0; k < msg.name.size(); ++k) {
      if (msg.name[k] == joints[j]) {
        cached = static_cast<int>(k);
        break;
      }
    }
    if (cached < 0)
      return ValueStatus::kWrongDimension;
  }
  int written = 0;
  for (const std::string& field : slot.spec.fields) {
    const std::vector<double>& values = field == "position"   ? msg.position
                                        : field == "velocity" ? msg.velocity
                                                              : msg.effort;
    for (std::size_t j = 0; j < joints.size(); ++j) {
      const auto k = static_cast<std::size_t>(slot.joint_indices[j]);
      if (k >= values.size())
        return ValueStatus::kWrongDimension;
      out[written++] = values[k];
    }
  }
  return finite_status(out, written);
}

std::string ObservationComposer::describe_mismatch(int index,
                                                   const sensor_msgs::JointState& msg) const {
  const Slot& slot = sources_[index];
  std::string names;
  for (const auto& name : msg.name)
    names += (names.empty() ? "" : ", ") + name;
  for (const std::string& joint : slot.spec.joints) {
    if (std::find(msg.name.begin(), msg.name.end(), joint) == msg.name.end())
      return "joint '" + joint + "' is not in the message (it names: " +
             (names.empty() ? std::string("no joints") : names) + ")";
  }
  for (const std::string& field : slot.spec.fields) {
    const std::vector<double>& values = field == "position"   ? msg.position
                                        : field == "velocity" ? msg.velocity
                                                              : msg.effort;
    if (values.size() < msg.name.size()) {
      return field + " has " + std::to_string(values.size()) + " values for " +
             std::to_string(msg.name.size()) + " joints";
    }
  }
  return {};
}

std::string ObservationComposer::describe_mismatch(int index,
                                                   const adr_imitation::Observation& msg) const {
  const Slot& slot = sources_[index];
  return describe_array_mismatch(slot.spec.type, slot.spec.dim, slot.spec.indices, slot.dim,
                                 msg.data.size());
}

std::string ObservationComposer::describe_mismatch(int index,
                                                   const std_msgs::Float64MultiArray& msg) const {
  const Slot& slot = sources_[index];
  return describe_array_mismatch(slot.spec.type, slot.spec.dim, slot.spec.indices, slot.dim,
                                 msg.data.size());
}

ValueStatus ObservationComposer::extract(int index, const adr_imitation::Observation& msg,
                                         double* out) {
  Slot& slot = sources_[index];
  if (slot.spec.type != MessageType::kObservation)
    return ValueStatus::kWrongDimension;
  return array_values(slot, msg.data, out);
}

ValueStatus ObservationComposer::extract(int index, const std_msgs::Float64MultiArray& msg,
                                         double* out) {
  Slot& slot = sources_[index];
  if (slot.spec.type != MessageType::kFloat64MultiArray)
    return ValueStatus::kWrongDimension;
  return array_values(slot, msg.data, out);
}

ValueStatus ObservationComposer::extract(int index, const geometry_msgs::PoseStamped& msg,
                                         double* out) {
  Slot& slot = sources_[index];
  if (slot.spec.type != MessageType::kPoseStamped)
    return ValueStatus::kWrongDimension;
  return geometry_values(slot.components, slot.dim, msg, out);
}

ValueStatus ObservationComposer::extract(int index, const geometry_msgs::PointStamped& msg,
                                         double* out) {
  Slot& slot = sources_[index];
  if (slot.spec.type != MessageType::kPointStamped)
    return ValueStatus::kWrongDimension;
  return geometry_values(slot.components, slot.dim, msg, out);
}

ValueStatus ObservationComposer::extract(int index, const geometry_msgs::TwistStamped& msg,
                                         double* out) {
  Slot& slot = sources_[index];
  if (slot.spec.type != MessageType::kTwistStamped)
    return ValueStatus::kWrongDimension;
  return geometry_values(slot.components, slot.dim, msg, out);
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
bool ObservationComposer::update_slot(int index, const Message& msg, const std_msgs::Header* header,
                                      const ros::Time& receive) {
  Slot& slot = sources_[index];
  const double time = message_time(index, header, receive);
  if (slot.have && time < slot.latest_time)
    return false;
  // an array source whose length is not known yet takes it from this message
  if constexpr (std::is_same_v<Message, adr_imitation::Observation> ||
                std::is_same_v<Message, std_msgs::Float64MultiArray>) {
    array_dim(slot, msg.data.size());
  }
  if (slot.latest.size() != slot.dim)
    slot.latest.resize(slot.dim);
  slot.latest_status = extract(index, msg, slot.latest.data());
  slot.latest_time = time;
  slot.have = true;
  return true;
}

bool ObservationComposer::update(int index, const sensor_msgs::JointState& msg,
                                 const ros::Time& receive) {
  return update_slot(index, msg, &msg.header, receive);
}
bool ObservationComposer::update(int index, const adr_imitation::Observation& msg,
                                 const ros::Time& receive) {
  return update_slot(index, msg, &msg.header, receive);
}
bool ObservationComposer::update(int index, const std_msgs::Float64MultiArray& msg,
                                 const ros::Time& receive) {
  return update_slot(index, msg, nullptr, receive);
}
bool ObservationComposer::update(int index, const geometry_msgs::PoseStamped& msg,
                                 const ros::Time& receive) {
  return update_slot(index, msg, &msg.header, receive);
}
bool ObservationComposer::update(int index, const geometry_msgs::PointStamped& msg,
                                 const ros::Time& receive) {
  return update_slot(index, msg, &msg.header, receive);
}
bool ObservationComposer::update(int index, const geometry_msgs::TwistStamped& msg,
                                 const ros::Time& receive) {
  return update_slot(index, msg, &msg.header, receive);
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

ActionExtractor::ActionExtractor(const ActionSource& spec) : spec_(spec) {
  dim_ = !spec.indices.empty() ? static_cast<int>(spec.indices.size()) : spec.dim;
  fixed_dim_ = dim_ > 0;
}

ValueStatus ActionExtractor::values(const std::vector<double>& data, double* out) {
  if (!spec_.indices.empty()) {
    if (spec_.dim > 0 && data.size() != static_cast<std::size_t>(spec_.dim))
      return ValueStatus::kWrongDimension;
    for (std::size_t k = 0; k < spec_.indices.size(); ++k) {
      const auto index = static_cast<std::size_t>(spec_.indices[k]);
      if (index >= data.size())
        return ValueStatus::kWrongDimension;
      out[k] = data[index];
    }
    return finite_status(out, dim_);
  }
  if (dim_ == 0) {
    if (data.empty())
      return ValueStatus::kWrongDimension;
    dim_ = static_cast<int>(data.size());
  }
  if (data.size() != static_cast<std::size_t>(dim_))
    return ValueStatus::kWrongDimension;
  for (int k = 0; k < dim_; ++k)
    out[k] = data[k];
  return finite_status(out, dim_);
}

ValueStatus ActionExtractor::extract(const adr_imitation::Action& msg, double* out) {
  if (spec_.type != MessageType::kAction)
    return ValueStatus::kWrongDimension;
  return values(msg.data, out);
}

ValueStatus ActionExtractor::extract(const std_msgs::Float64MultiArray& msg, double* out) {
  if (spec_.type != MessageType::kFloat64MultiArray)
    return ValueStatus::kWrongDimension;
  return values(msg.data, out);
}

std::string ActionExtractor::describe_mismatch(const adr_imitation::Action& msg) const {
  return describe_array_mismatch(spec_.type, spec_.dim, spec_.indices, dim_, msg.data.size());
}

std::string ActionExtractor::describe_mismatch(const std_msgs::Float64MultiArray& msg) const {
  return describe_array_mismatch(spec_.type, spec_.dim, spec_.indices, dim_, msg.data.size());
}

double ActionExtractor::message_time(const adr_imitation::Action& msg,
                                     const ros::Time& receive) const {
  double base = seconds_of(receive);
  if (spec_.stamp == StampSource::kHeader)
    base = seconds_of(msg.header.stamp);
  else if (spec_.stamp == StampSource::kObservationStamp)
    base = seconds_of(msg.observation_stamp);
  return base + spec_.time_offset;
}

double ActionExtractor::message_time(const std_msgs::Float64MultiArray&,
                                     const ros::Time& receive) const {
  return seconds_of(receive) + spec_.time_offset;
}

}  // namespace adr_imitation::ingest
