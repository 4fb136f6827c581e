#include "adr_imitation/core/trainer_config.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <map>
#include <sstream>

namespace adr_imitation::core {

// algorithm_name(), parse_algorithm() and uses_density_models() read the registry
// (src/core/training/algorithm_registry.cpp).

TrainerConfig TrainerConfig::reference() {
  TrainerConfig config;
  config.algorithm = Algorithm::kAdr;
  config.weight_mode = WeightMode::kReferenceBatchMean;
  config.adversarial_weight = 1.0;
  config.vae_hidden = {750, 750};
  config.vae_beta = 0.5;
  config.vae_batch_size = 64;
  config.vae_steps = 100000;
  config.policy_batch_size = 64;
  config.policy_steps = 500000;
  config.policy_learning_rate = 1e-4;
  config.reference_weight_samples = 1;
  config.weight_baseline_actions = 0;
  config.weight_support_scale = 0.0;
  config.weight_demonstration_median = false;
  config.weighted_sampling = false;
  config.policy_cosine_decay = false;
  return config;
}

TrainerConfig TrainerConfig::quick() {
  TrainerConfig config;
  config.vae_hidden = {64, 64};
  config.vae_steps = 600;
  config.policy_hidden = {64, 64};
  config.policy_steps = 1500;
  config.vae_batch_size = 128;
  config.policy_batch_size = 128;
  config.stable_weight_samples = 16;
  config.threads = 1;
  return config;
}

bool TrainerConfig::from_preset(const std::string& name, TrainerConfig* config) {
  if (name == "default") {
    *config = product_default();
  } else if (name == "reference") {
    *config = reference();
  } else if (name == "quick") {
    *config = quick();
  } else {
    return false;
  }
  return true;
}

namespace {

std::string join(const std::vector<int>& values) {
  std::ostringstream out;
  for (std::size_t i = 0; i < values.size(); ++i)
    out << (i ? "," : "") << values[i];
  return out.str();
}

std::string format_double(double value) {
  std::ostringstream out;
  out.precision(17);
  out << value;
  return out.str();
}

bool parse_double(const std::string& text, double* value) {
  if (text.empty())
    return false;
  char* end = nullptr;
  errno = 0;
  const double parsed = std::strtod(text.c_str(), &end);
  if (errno != 0 || end != text.c_str() + text.size())
    return false;
  *value = parsed;
  return true;
}

bool parse_int64(const std::string& text, std::int64_t* value) {
  if (text.empty())
    return false;
  char* end = nullptr;
  errno = 0;
  const long long parsed = std::strtoll(text.c_str(), &end, 10);
  if (errno != 0 || end != text.c_str() + text.size())
    return false;
  *value = parsed;
  return true;
}

bool parse_sizes(const std::string& text, std::vector<int>* values) {
  std::vector<int> parsed;
  std::stringstream stream(text);
  std::string item;
  while (std::getline(stream, item, ',')) {
    std::int64_t value = 0;
    if (!parse_int64(item, &value) || value <= 0 || value > 1 << 16)
      return false;
    parsed.push_back(static_cast<int>(value));
  }
  if (parsed.empty())
    return false;
  *values = parsed;
  return true;
}

// one accessor pair per key, in the order of to_key_values()
struct Field {
  const char* key;
  std::function<std::string(const TrainerConfig&)> get;
  std::function<bool(TrainerConfig&, const std::string&)> set;
};

template <typename T>
Field integer_field(const char* key, T TrainerConfig::*member) {
  return {key, [member](const TrainerConfig& c) { return std::to_string(c.*member); },
          [member](TrainerConfig& c, const std::string& text) {
            std::int64_t value = 0;
            if (!parse_int64(text, &value))
              return false;
            c.*member = static_cast<T>(value);
            return true;
          }};
}

Field real_field(const char* key, double TrainerConfig::*member) {
  return {key, [member](const TrainerConfig& c) { return format_double(c.*member); },
          [member](TrainerConfig& c, const std::string& text) {
            return parse_double(text, &(c.*member));
          }};
}

// true/false as YAML 1.1 writes them (true, True, TRUE, yes, on, 1 and their opposites)
Field bool_field(const char* key, bool TrainerConfig::*member) {
  return {key,
          [member](const TrainerConfig& c) { return std::string(c.*member ? "true" : "false"); },
          [member](TrainerConfig& c, const std::string& text) {
            static const char* const yes[] = {"true", "True", "TRUE", "yes", "Yes", "on", "1"};
            static const char* const no[] = {"false", "False", "FALSE", "no", "No", "off", "0"};
            for (const char* word : yes) {
              if (text == word) {
                c.*member = true;
                return true;
              }
            }
            for (const char* word : no) {
              if (text == word) {
                c.*member = false;
                return true;
              }
            }
            return false;
          }};
}

Field sizes_field(const char* key, std::vector<int> TrainerConfig::*member) {
  return {key, [member](const TrainerConfig& c) { return join(c.*member); },
          [member](TrainerConfig& c, const std::string& text) {
            return parse_sizes(text, &(c.*member));
          }};
}

const std::vector<Field>& fields() {
  static const std::vector<Field> all = {
      {"algorithm", [](const TrainerConfig& c) { return std::string(algorithm_name(c.algorithm)); },
       [](TrainerConfig& c, const std::string& t) { return parse_algorithm(t, &c.algorithm); }},
      {"weight_mode",
       [](const TrainerConfig& c) { return std::string(weight_mode_name(c.weight_mode)); },
       [](TrainerConfig& c, const std::string& t) { return parse_weight_mode(t, &c.weight_mode); }},
      {"seed", [](const TrainerConfig& c) { return std::to_string(c.seed); },
       [](TrainerConfig& c, const std::string& t) {
         std::int64_t value = 0;
         if (!parse_int64(t, &value) || value < 0)
           return false;
         c.seed = static_cast<std::uint64_t>(value);
         return true;
       }},
      integer_field("threads", &TrainerConfig::threads),
      sizes_field("vae_hidden", &TrainerConfig::vae_hidden),
      integer_field("vae_latent_dim", &TrainerConfig::vae_latent_dim),
      real_field("vae_beta", &TrainerConfig::vae_beta),
      real_field("vae_learning_rate", &TrainerConfig::vae_learning_rate),
      integer_field("vae_batch_size", &TrainerConfig::vae_batch_size),
      integer_field("vae_steps", &TrainerConfig::vae_steps),
      real_field("vae_log_std_min", &TrainerConfig::vae_log_std_min),
      real_field("vae_log_std_max", &TrainerConfig::vae_log_std_max),
      real_field("adversarial_weight", &TrainerConfig::adversarial_weight),
      integer_field("ade_samples", &TrainerConfig::ade_samples),
      integer_field("reference_weight_samples", &TrainerConfig::reference_weight_samples),
      integer_field("stable_weight_samples", &TrainerConfig::stable_weight_samples),
      integer_field("weight_evaluation_budget", &TrainerConfig::weight_evaluation_budget),
      integer_field("weight_baseline_actions", &TrainerConfig::weight_baseline_actions),
      real_field("weight_lambda", &TrainerConfig::weight_lambda),
      real_field("weight_clip", &TrainerConfig::weight_clip),
      real_field("weight_temperature", &TrainerConfig::weight_temperature),
      real_field("weight_ratio_exponent", &TrainerConfig::weight_ratio_exponent),
      bool_field("weight_demonstration_median", &TrainerConfig::weight_demonstration_median),
      real_field("weight_floor", &TrainerConfig::weight_floor),
      real_field("weight_support_scale", &TrainerConfig::weight_support_scale),
      integer_field("weight_support_segments", &TrainerConfig::weight_support_segments),
      integer_field("weight_support_held_out_episodes",
                    &TrainerConfig::weight_support_held_out_episodes),
      bool_field("weighted_sampling", &TrainerConfig::weighted_sampling),
      sizes_field("policy_hidden", &TrainerConfig::policy_hidden),
      real_field("policy_learning_rate", &TrainerConfig::policy_learning_rate),
      integer_field("policy_batch_size", &TrainerConfig::policy_batch_size),
      integer_field("policy_steps", &TrainerConfig::policy_steps),
      real_field("policy_weight_decay", &TrainerConfig::policy_weight_decay),
      bool_field("policy_cosine_decay", &TrainerConfig::policy_cosine_decay),
      real_field("top_fraction", &TrainerConfig::top_fraction),
      real_field("dwbc_alpha", &TrainerConfig::dwbc_alpha),
      real_field("dwbc_eta", &TrainerConfig::dwbc_eta),
      sizes_field("dwbc_hidden", &TrainerConfig::dwbc_hidden),
      real_field("dwbc_learning_rate", &TrainerConfig::dwbc_learning_rate),
      real_field("demodice_alpha", &TrainerConfig::demodice_alpha),
      real_field("demodice_gamma", &TrainerConfig::demodice_gamma),
      real_field("demodice_gradient_penalty", &TrainerConfig::demodice_gradient_penalty),
      integer_field("demodice_steps", &TrainerConfig::demodice_steps),
      sizes_field("demodice_hidden", &TrainerConfig::demodice_hidden),
      real_field("demodice_learning_rate", &TrainerConfig::demodice_learning_rate),
      real_field("action_margin", &TrainerConfig::action_margin),
      integer_field("progress_interval", &TrainerConfig::progress_interval),
  };
  return all;
}

}  // namespace

KeyValues TrainerConfig::to_key_values() const {
  KeyValues values;
  for (const Field& field : fields())
    values.emplace_back(field.key, field.get(*this));
  return values;
}

std::string TrainerConfig::set(const std::string& key, const std::string& value) {
  for (const Field& field : fields()) {
    if (key != field.key)
      continue;
    TrainerConfig candidate = *this;
    if (!field.set(candidate, value)) {
      return "bad value '" + value + "' for training parameter '" + key + "'";
    }
    *this = candidate;
    return "";
  }
  return "unknown training parameter '" + key + "'";
}

std::string TrainerConfig::apply(const KeyValues& values) {
  for (const auto& [key, value] : values) {
    std::string error = set(key, value);
    if (!error.empty())
      return error;
  }
  return "";
}

std::string TrainerConfig::validate() const {
  std::ostringstream error;
  const auto positive = [&](const char* key, double value) {
    if (error.tellp() == 0 && !(value > 0.0))
      error << key << " must be > 0 (got " << value << ")";
  };
  if (error.tellp() == 0 && threads < 0)
    error << "threads must be >= 0 (0 = the cores available to the process; got " << threads << ")";
  positive("vae_beta", vae_beta);
  positive("vae_learning_rate", vae_learning_rate);
  positive("vae_batch_size", vae_batch_size);
  positive("ade_samples", ade_samples);
  positive("reference_weight_samples", reference_weight_samples);
  positive("stable_weight_samples", stable_weight_samples);
  if (error.tellp() == 0 && weight_evaluation_budget < 0)
    error << "weight_evaluation_budget must be >= 0 (0 = no bound; got " << weight_evaluation_budget
          << ")";
  if (error.tellp() == 0 && !(weight_clip >= 1.0))
    error << "weight_clip must be >= 1 (the bound of weights whose mean is 1; got " << weight_clip
          << ")";
  if (error.tellp() == 0 && !(weight_temperature >= 0.0 && std::isfinite(weight_temperature)))
    error << "weight_temperature must be >= 0 (0 = chosen on held-out demonstrations; got "
          << weight_temperature << ")";
  positive("policy_learning_rate", policy_learning_rate);
  positive("policy_batch_size", policy_batch_size);
  positive("policy_steps", static_cast<double>(policy_steps));
  positive("progress_interval", static_cast<double>(progress_interval));
  if (error.tellp() == 0 && uses_density_models(algorithm)) {
    positive("vae_steps", static_cast<double>(vae_steps));
  }
  if (error.tellp() == 0 && vae_latent_dim < 0)
    error << "vae_latent_dim must be >= 0";
  if (error.tellp() == 0 && weight_baseline_actions < 0)
    error << "weight_baseline_actions must be >= 0";
  if (error.tellp() == 0 && !(weight_ratio_exponent >= 0.0 && weight_ratio_exponent <= 1.0))
    error << "weight_ratio_exponent must be in [0, 1] (got " << weight_ratio_exponent << ")";
  if (error.tellp() == 0 && !(weight_floor >= 0.0))
    error << "weight_floor must be >= 0";
  if (error.tellp() == 0 && !(weight_support_scale >= 0.0))
    error << "weight_support_scale must be >= 0";
  if (error.tellp() == 0 && weight_support_segments < 1)
    error << "weight_support_segments must be >= 1";
  if (error.tellp() == 0 && weight_support_held_out_episodes < 0)
    error << "weight_support_held_out_episodes must be >= 0";
  if (error.tellp() == 0 && !(vae_log_std_min < vae_log_std_max)) {
    error << "vae_log_std_min must be below vae_log_std_max";
  }
  if (error.tellp() == 0 && !(dwbc_eta > 0.0 && dwbc_eta < 1.0))
    error << "dwbc_eta must be in (0, 1) (the demonstrations' share of the data; got " << dwbc_eta
          << ")";
  // the demonstrations' weight alpha - 1 - eta / (d (1 - d)) must stay positive for d in
  // [0.1, 0.9]
  if (error.tellp() == 0 && !(dwbc_alpha > 1.0 + dwbc_eta / 0.09))
    error << "dwbc_alpha must be > 1 + dwbc_eta / 0.09 = " << 1.0 + dwbc_eta / 0.09 << " (got "
          << dwbc_alpha << ")";
  positive("dwbc_learning_rate", dwbc_learning_rate);
  if (error.tellp() == 0 && !(demodice_alpha >= 0.0))
    error << "demodice_alpha must be >= 0 (got " << demodice_alpha << ")";
  if (error.tellp() == 0 && !(demodice_gamma > 0.0 && demodice_gamma < 1.0))
    error << "demodice_gamma must be in (0, 1) (got " << demodice_gamma << ")";
  positive("demodice_learning_rate", demodice_learning_rate);
  if (error.tellp() == 0 && !(demodice_gradient_penalty >= 0.0))
    error << "demodice_gradient_penalty must be >= 0 (got " << demodice_gradient_penalty << ")";
  if (error.tellp() == 0 && algorithm == Algorithm::kDemoDice)
    positive("demodice_steps", static_cast<double>(demodice_steps));
  if (error.tellp() == 0 && adversarial_weight < 0.0)
    error << "adversarial_weight must be >= 0";
  if (error.tellp() == 0 && !(top_fraction > 0.0 && top_fraction <= 1.0)) {
    error << "top_fraction must be in (0, 1] (got " << top_fraction << ")";
  }
  if (error.tellp() == 0 && !(action_margin >= 0.0 && action_margin < 10.0)) {
    error << "action_margin must be in [0, 10) (got " << action_margin << ")";
  }
  if (error.tellp() == 0 && policy_weight_decay < 0.0)
    error << "policy_weight_decay must be >= 0";
  return error.str();
}

std::vector<ConfigDifference> differences_from(const TrainerConfig& config,
                                               const TrainerConfig& defaults) {
  std::vector<ConfigDifference> differences;
  for (const Field& field : fields()) {
    std::string value = field.get(config), reference = field.get(defaults);
    if (value != reference)
      differences.emplace_back(field.key, std::move(value), std::move(reference));
  }
  return differences;
}

}  // namespace adr_imitation::core
