#include "adr_imitation/core/model_file.h"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "adr_imitation/core/atomic_file.h"

namespace adr_imitation::core {

namespace {

constexpr char kMagic[8] = {'A', 'D', 'R', 'M', 'O', 'D', 'E', 'L'};
constexpr std::size_t kHeaderSize = 8 + 4 + 8 + 4;
// sanity bounds: no dimension or count in a model file comes near these
constexpr std::uint64_t kMaxDimension = 1 << 16;
constexpr std::uint64_t kMaxElements = std::uint64_t(1) << 31;

// ---- writing ----------------------------------------------------------------------------

class Writer {
 public:
  void u8(std::uint8_t value) { bytes_.push_back(static_cast<char>(value)); }
  void u32(std::uint32_t value) { raw(&value, sizeof(value)); }
  void u64(std::uint64_t value) { raw(&value, sizeof(value)); }
  void i64(std::int64_t value) { raw(&value, sizeof(value)); }
  void f64(double value) { raw(&value, sizeof(value)); }
  void text(const std::string& value) {
    u64(value.size());
    bytes_.append(value);
  }
  void floats(const Eigen::VectorXf& values) {
    u64(static_cast<std::uint64_t>(values.size()));
    raw(values.data(), sizeof(float) * values.size());
  }
  void doubles(const Eigen::VectorXd& values) {
    u64(static_cast<std::uint64_t>(values.size()));
    raw(values.data(), sizeof(double) * values.size());
  }
  void sizes(const std::vector<int>& values) {
    u64(values.size());
    for (int value : values)
      u32(static_cast<std::uint32_t>(value));
  }
  void key_values(const KeyValues& values) {
    u64(values.size());
    for (const auto& [key, value] : values) {
      text(key);
      text(value);
    }
  }
  const std::string& bytes() const { return bytes_; }

 private:
  void raw(const void* data, std::size_t size) {
    bytes_.append(static_cast<const char*>(data), size);
  }
  std::string bytes_;
};

// ---- reading: every read is bounds-checked and throws Malformed ----------------------------

struct Malformed : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class Reader {
 public:
  Reader(const std::string& bytes, std::size_t begin) : bytes_(bytes), position_(begin) {}

  std::uint8_t u8(const char* what) {
    std::uint8_t value;
    raw(&value, 1, what);
    return value;
  }
  std::uint32_t u32(const char* what) {
    std::uint32_t value;
    raw(&value, 4, what);
    return value;
  }
  std::uint64_t u64(const char* what) {
    std::uint64_t value;
    raw(&value, 8, what);
    return value;
  }
  std::int64_t i64(const char* what) {
    std::int64_t value;
    raw(&value, 8, what);
    return value;
  }
  double f64(const char* what) {
    double value;
    raw(&value, 8, what);
    return value;
  }
  std::string text(const char* what) {
    const std::uint64_t size = count(what, 1);
    std::string value = bytes_.substr(position_, size);
    position_ += size;
    return value;
  }
  Eigen::VectorXf floats(const char* what) {
    const std::uint64_t size = count(what, sizeof(float));
    Eigen::VectorXf values(static_cast<Eigen::Index>(size));
    raw(values.data(), size * sizeof(float), what);
    return values;
  }
  Eigen::VectorXd doubles(const char* what) {
    const std::uint64_t size = count(what, sizeof(double));
    Eigen::VectorXd values(static_cast<Eigen::Index>(size));
    raw(values.data(), size * sizeof(double), what);
    return values;
  }
  std::vector<int> sizes(const char* what) {
    const std::uint64_t size = count(what, 4);
    std::vector<int> values;
    for (std::uint64_t i = 0; i < size; ++i) {
      const std::uint32_t value = u32(what);
      if (value == 0 || value > kMaxDimension)
        fail(what, "layer size out of range");
      values.push_back(static_cast<int>(value));
    }
    return values;
  }
  KeyValues key_values(const char* what) {
    const std::uint64_t size = count(what, 16);
    KeyValues values;
    for (std::uint64_t i = 0; i < size; ++i) {
      std::string key = text(what);
      std::string value = text(what);
      values.emplace_back(std::move(key), std::move(value));
    }
    return values;
  }
  bool at_end() const { return position_ == bytes_.size(); }
  std::size_t position() const { return position_; }

  [[noreturn]] void fail(const char* what, const char* why) const {
    std::ostringstream message;
    message << "malformed " << what << " at byte " << position_ << ": " << why;
    throw Malformed(message.str());
  }

 private:
  // element count followed by count * element_size bytes that must fit in what is left
  std::uint64_t count(const char* what, std::size_t element_size) {
    const std::uint64_t size = u64(what);
    if (size > kMaxElements || size * element_size > bytes_.size() - position_) {
      fail(what, "length exceeds the file");
    }
    return size;
  }
  void raw(void* out, std::size_t size, const char* what) {
    if (size == 0)
      return;  // an empty vector's data() may be null, which memcpy must not get
    if (size > bytes_.size() - position_)
      fail(what, "unexpected end of data");
    std::memcpy(out, bytes_.data() + position_, size);
    position_ += size;
  }

  const std::string& bytes_;
  std::size_t position_;
};

void write_shape(Writer& out, const MlpShape& shape) {
  out.sizes(shape.sizes);
  out.u8(static_cast<std::uint8_t>(shape.hidden));
  out.u8(static_cast<std::uint8_t>(shape.output));
  out.f64(shape.output_scale);
}

Activation read_activation(Reader& in, const char* what) {
  const std::uint8_t value = in.u8(what);
  if (value > static_cast<std::uint8_t>(Activation::kTanh))
    in.fail(what, "unknown activation");
  return static_cast<Activation>(value);
}

MlpShape read_shape(Reader& in) {
  MlpShape shape;
  shape.sizes = in.sizes("policy shape");
  if (shape.sizes.size() < 2)
    in.fail("policy shape", "fewer than two layers");
  shape.hidden = read_activation(in, "policy shape");
  shape.output = read_activation(in, "policy shape");
  shape.output_scale = in.f64("policy shape");
  return shape;
}

void write_vae(Writer& out, const VaeConfig& config, const Eigen::VectorXf& parameters) {
  out.u32(static_cast<std::uint32_t>(config.state_dim));
  out.u32(static_cast<std::uint32_t>(config.action_dim));
  out.u32(static_cast<std::uint32_t>(config.resolved_latent_dim()));
  out.sizes(config.hidden);
  out.f64(config.beta);
  out.f64(config.max_action);
  out.f64(config.log_std_min);
  out.f64(config.log_std_max);
  out.floats(parameters);
}

void read_vae(Reader& in, VaeConfig* config, Eigen::VectorXf* parameters) {
  const char* what = "density model";
  const auto dimension = [&] {
    const std::uint32_t value = in.u32(what);
    if (value == 0 || value > kMaxDimension)
      in.fail(what, "dimension out of range");
    return static_cast<int>(value);
  };
  config->state_dim = dimension();
  config->action_dim = dimension();
  config->latent_dim = dimension();
  config->hidden = in.sizes(what);
  if (config->hidden.empty())
    in.fail(what, "no hidden layers");
  config->beta = in.f64(what);
  config->max_action = in.f64(what);
  config->log_std_min = in.f64(what);
  config->log_std_max = in.f64(what);
  if (!(config->beta > 0.0))
    in.fail(what, "beta must be > 0");
  *parameters = in.floats(what);
}

// parameter count of a VAE of this config, computed without constructing it
Eigen::Index vae_parameter_count(const VaeConfig& config) {
  const int latent = config.resolved_latent_dim();
  MlpShape encoder{{config.state_dim + config.action_dim}};
  MlpShape decoder{{config.state_dim + latent}};
  for (int width : config.hidden) {
    encoder.sizes.push_back(width);
    decoder.sizes.push_back(width);
  }
  decoder.sizes.push_back(config.action_dim);
  MlpShape head{{config.hidden.back(), 2 * latent}};
  return encoder.parameter_count() + head.parameter_count() + decoder.parameter_count();
}

std::string describe_errno(const std::string& action, const std::string& path) {
  return action + " '" + path + "': " + std::strerror(errno);
}

}  // namespace

std::uint32_t crc32(const void* data, std::size_t size) {
  static const auto table = [] {
    std::array<std::uint32_t, 256> entries{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k)
        c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      entries[i] = c;
    }
    return entries;
  }();
  std::uint32_t crc = 0xFFFFFFFFu;
  const auto* bytes = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < size; ++i)
    crc = table[(crc ^ bytes[i]) & 0xFFu] ^ (crc >> 8);
  return crc ^ 0xFFFFFFFFu;
}

std::string format_crc32(std::uint32_t crc) {
  char text[16];
  std::snprintf(text, sizeof(text), "%08x", crc);
  return text;
}

void add_new_metrics(Metrics& metrics, const Metrics& more) {
  for (const auto& metric : more) {
    const auto same = [&](const auto& held) { return held.first == metric.first; };
    if (std::none_of(metrics.begin(), metrics.end(), same))
      metrics.push_back(metric);
  }
}

double Model::metric(const std::string& name, double fallback) const {
  for (const auto& [key, value] : metrics) {
    if (key == name)
      return value;
  }
  return fallback;
}

std::string Model::check_consistency() const {
  std::ostringstream error;
  if (observation_dim <= 0 || action_dim <= 0) {
    error << "dimensions must be positive (observations " << observation_dim << ", actions "
          << action_dim << ")";
  } else if (normalizer.state_dim() != observation_dim ||
             normalizer.state_scale.size() != observation_dim) {
    error << "normaliser has " << normalizer.state_dim() << " observation dimensions, model "
          << observation_dim;
  } else if (normalizer.action_dim() != action_dim ||
             normalizer.action_scale.size() != action_dim) {
    error << "normaliser has " << normalizer.action_dim() << " action dimensions, model "
          << action_dim;
  } else if (policy_shape.sizes.size() < 2 || policy_shape.input_size() != observation_dim ||
             policy_shape.output_size() != action_dim) {
    error << "policy maps " << (policy_shape.sizes.empty() ? 0 : policy_shape.input_size())
          << " inputs to " << (policy_shape.sizes.empty() ? 0 : policy_shape.output_size())
          << " outputs, model " << observation_dim << " to " << action_dim;
  } else if (policy_parameters.size() != policy_shape.parameter_count()) {
    error << "policy has " << policy_parameters.size() << " parameters, its shape needs "
          << policy_shape.parameter_count();
  } else if (!policy_parameters.allFinite()) {
    error << "policy parameters are not finite";
  } else if (!normalizer.state_mean.allFinite() || !normalizer.state_scale.allFinite() ||
             !normalizer.action_center.allFinite() || !normalizer.action_scale.allFinite() ||
             (normalizer.state_scale.array() <= 0.0).any() ||
             (normalizer.action_scale.array() <= 0.0).any()) {
    error << "normaliser values are not finite and positive";
  } else if (has_density_models) {
    for (const auto* entry : {&expert_vae_config, &suboptimal_vae_config}) {
      if (entry->state_dim != observation_dim || entry->action_dim != action_dim) {
        error << "density model maps " << entry->state_dim << " observations and "
              << entry->action_dim << " actions, model " << observation_dim << " and "
              << action_dim;
        break;
      }
    }
    if (error.tellp() == 0) {
      if (expert_vae_parameters.size() != vae_parameter_count(expert_vae_config) ||
          suboptimal_vae_parameters.size() != vae_parameter_count(suboptimal_vae_config)) {
        error << "density model parameter counts do not match their shapes";
      } else if (!expert_vae_parameters.allFinite() || !suboptimal_vae_parameters.allFinite()) {
        error << "density model parameters are not finite";
      }
    }
  }
  return error.str();
}

namespace {
// index of the first value that is not finite, or -1
template <typename Vector>
Eigen::Index first_non_finite(const Vector& values) {
  for (Eigen::Index i = 0; i < values.size(); ++i) {
    if (!std::isfinite(static_cast<double>(values(i))))
      return i;
  }
  return -1;
}
}  // namespace

std::string Model::check_finite() const {
  const std::pair<const char*, Eigen::Index> parts[] = {
      {"the normaliser's observation means", first_non_finite(normalizer.state_mean)},
      {"the normaliser's observation scales", first_non_finite(normalizer.state_scale)},
      {"the normaliser's action centres", first_non_finite(normalizer.action_center)},
      {"the normaliser's action scales", first_non_finite(normalizer.action_scale)},
      {"the policy parameters", first_non_finite(policy_parameters)},
      {"the expert density model's parameters", first_non_finite(expert_vae_parameters)},
      {"the auxiliary density model's parameters", first_non_finite(suboptimal_vae_parameters)},
  };
  for (const auto& [name, index] : parts) {
    if (index >= 0) {
      return std::string(name) + " hold NaN or Inf (first at index " + std::to_string(index) +
             "; a diverged training?)";
    }
  }
  return {};
}

std::string Model::check_dimensions(int expected_observation_dim, int expected_action_dim) const {
  if (observation_dim == expected_observation_dim && action_dim == expected_action_dim)
    return "";
  std::ostringstream error;
  error << "wrong dimensions: the model maps " << observation_dim << " observations to "
        << action_dim << " actions, but " << expected_observation_dim << " observations and "
        << expected_action_dim << " actions are expected";
  return error.str();
}

std::string serialize_model(const Model& model) {
  Writer payload;
  payload.u32(static_cast<std::uint32_t>(model.observation_dim));
  payload.u32(static_cast<std::uint32_t>(model.action_dim));
  payload.doubles(model.normalizer.state_mean);
  payload.doubles(model.normalizer.state_scale);
  payload.doubles(model.normalizer.action_center);
  payload.doubles(model.normalizer.action_scale);
  write_shape(payload, model.policy_shape);
  payload.floats(model.policy_parameters);
  payload.u8(model.has_density_models ? 1 : 0);
  if (model.has_density_models) {
    write_vae(payload, model.expert_vae_config, model.expert_vae_parameters);
    write_vae(payload, model.suboptimal_vae_config, model.suboptimal_vae_parameters);
  }
  payload.key_values(model.training_config);
  const DatasetSummary& summary = model.dataset_summary;
  payload.i64(summary.samples);
  payload.i64(summary.demonstration_samples);
  payload.i64(summary.suboptimal_samples);
  payload.i64(summary.episodes);
  payload.i64(summary.demonstration_episodes);
  payload.u8(summary.has_rewards ? 1 : 0);
  payload.f64(summary.mean_demonstration_return);
  payload.f64(summary.mean_suboptimal_return);
  payload.doubles(summary.observation_min);
  payload.doubles(summary.observation_max);
  payload.doubles(summary.action_min);
  payload.doubles(summary.action_max);
  payload.u64(model.metrics.size());
  for (const auto& [key, value] : model.metrics) {
    payload.text(key);
    payload.f64(value);
  }
  payload.text(model.data_spec);

  Writer file;
  std::string bytes(kMagic, sizeof(kMagic));
  file.u32(kModelFormatVersion);
  file.u64(payload.bytes().size());
  file.u32(crc32(payload.bytes().data(), payload.bytes().size()));
  return bytes + file.bytes() + payload.bytes();
}

FileStatus deserialize_model(const std::string& bytes, const std::string& source, Model* model) {
  const std::string prefix = "model file '" + source + "': ";
  if (bytes.empty())
    return FileStatus::failure(prefix + "file is empty");
  if (bytes.size() < sizeof(kMagic) ||
      std::memcmp(bytes.data(), kMagic, std::min(bytes.size(), sizeof(kMagic))) != 0) {
    return FileStatus::failure(prefix + "not an adr_imitation model file (bad magic)");
  }
  if (bytes.size() < kHeaderSize) {
    return FileStatus::failure(prefix + "truncated: " + std::to_string(bytes.size()) +
                               " bytes, the header alone needs " + std::to_string(kHeaderSize));
  }
  Reader header(bytes, sizeof(kMagic));
  const std::uint32_t version = header.u32("header");
  const std::uint64_t payload_size = header.u64("header");
  const std::uint32_t checksum = header.u32("header");
  if (version != kModelFormatVersion) {
    return FileStatus::failure(prefix + "unsupported format version " + std::to_string(version) +
                               " (this build reads version " + std::to_string(kModelFormatVersion) +
                               ")");
  }
  const std::uint64_t available = bytes.size() - kHeaderSize;
  if (payload_size > available) {
    return FileStatus::failure(prefix + "truncated: header announces " +
                               std::to_string(payload_size) + " payload bytes, file holds " +
                               std::to_string(available));
  }
  if (payload_size < available) {
    return FileStatus::failure(prefix + std::to_string(available - payload_size) +
                               " unexpected bytes after the payload");
  }
  if (crc32(bytes.data() + kHeaderSize, payload_size) != checksum) {
    return FileStatus::failure(prefix + "checksum mismatch: the file is corrupted");
  }

  Model parsed;
  try {
    Reader in(bytes, kHeaderSize);
    parsed.observation_dim = static_cast<int>(in.u32("dimensions"));
    parsed.action_dim = static_cast<int>(in.u32("dimensions"));
    if (parsed.observation_dim <= 0 ||
        static_cast<std::uint64_t>(parsed.observation_dim) > kMaxDimension ||
        parsed.action_dim <= 0 || static_cast<std::uint64_t>(parsed.action_dim) > kMaxDimension) {
      in.fail("dimensions", "out of range");
    }
    parsed.normalizer.state_mean = in.doubles("normaliser");
    parsed.normalizer.state_scale = in.doubles("normaliser");
    parsed.normalizer.action_center = in.doubles("normaliser");
    parsed.normalizer.action_scale = in.doubles("normaliser");
    parsed.policy_shape = read_shape(in);
    parsed.policy_parameters = in.floats("policy parameters");
    parsed.has_density_models = in.u8("density models") != 0;
    if (parsed.has_density_models) {
      read_vae(in, &parsed.expert_vae_config, &parsed.expert_vae_parameters);
      read_vae(in, &parsed.suboptimal_vae_config, &parsed.suboptimal_vae_parameters);
    }
    parsed.training_config = in.key_values("training config");
    DatasetSummary& summary = parsed.dataset_summary;
    summary.samples = in.i64("dataset summary");
    summary.demonstration_samples = in.i64("dataset summary");
    summary.suboptimal_samples = in.i64("dataset summary");
    summary.episodes = in.i64("dataset summary");
    summary.demonstration_episodes = in.i64("dataset summary");
    summary.has_rewards = in.u8("dataset summary") != 0;
    summary.mean_demonstration_return = in.f64("dataset summary");
    summary.mean_suboptimal_return = in.f64("dataset summary");
    summary.observation_min = in.doubles("dataset summary");
    summary.observation_max = in.doubles("dataset summary");
    summary.action_min = in.doubles("dataset summary");
    summary.action_max = in.doubles("dataset summary");
    const std::uint64_t metric_count = in.u64("metrics");
    if (metric_count > kMaxElements)
      in.fail("metrics", "count out of range");
    for (std::uint64_t i = 0; i < metric_count; ++i) {
      std::string key = in.text("metrics");
      parsed.metrics.emplace_back(std::move(key), in.f64("metrics"));
    }
    parsed.data_spec = in.text("data spec");
    if (!in.at_end())
      in.fail("payload", "trailing bytes after the last section");
  } catch (const Malformed& error) {
    return FileStatus::failure(prefix + error.what());
  }
  if (const std::string non_finite = parsed.check_finite(); !non_finite.empty())
    return FileStatus::failure(prefix + "non-finite values: " + non_finite);
  const std::string inconsistency = parsed.check_consistency();
  if (!inconsistency.empty()) {
    return FileStatus::failure(prefix + "inconsistent dimensions: " + inconsistency);
  }
  *model = std::move(parsed);
  return {};
}

FileStatus save_model(const std::string& path, const Model& model, std::uint32_t* file_crc32) {
  const std::string inconsistency = model.check_consistency();
  if (!inconsistency.empty()) {
    return FileStatus::failure("refusing to write an inconsistent model: " + inconsistency);
  }
  const std::string bytes = serialize_model(model);
  const std::string error = write_file_atomically(path, bytes);
  if (!error.empty())
    return FileStatus::failure(error);
  if (file_crc32 != nullptr)
    *file_crc32 = crc32(bytes.data(), bytes.size());
  return {};
}

FileStatus load_model(const std::string& path, Model* model) {
  std::ifstream file(path, std::ios::binary);
  if (!file)
    return FileStatus::failure(describe_errno("cannot open model file", path));
  std::ostringstream contents;
  contents << file.rdbuf();
  if (file.bad())
    return FileStatus::failure(describe_errno("cannot read model file", path));
  return deserialize_model(contents.str(), path, model);
}

}  // namespace adr_imitation::core
