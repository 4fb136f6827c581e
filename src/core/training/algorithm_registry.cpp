// The registry's table, built from core/trainer_algorithms.h, and the name look-ups every list
// of algorithms reads.
#include <string>
#include <vector>

#include "adr_imitation/core/trainer_config.h"
#include "training_run.h"

namespace adr_imitation::core {
namespace {

struct AlgorithmEntry {
  Algorithm algorithm;
  const char* name;
  const training::TrainingAlgorithm& (*instance)();
};

constexpr AlgorithmEntry kAlgorithms[] = {
#define ADR_TRAINER_ALGORITHM(enumerator, name, instance) \
  {Algorithm::enumerator, name, &training::instance},
#include "adr_imitation/core/trainer_algorithms.h"
#undef ADR_TRAINER_ALGORITHM
};

const AlgorithmEntry* find_entry(Algorithm algorithm) {
  for (const AlgorithmEntry& entry : kAlgorithms) {
    if (entry.algorithm == algorithm)
      return &entry;
  }
  return nullptr;
}

}  // namespace

const char* algorithm_name(Algorithm algorithm) {
  const AlgorithmEntry* entry = find_entry(algorithm);
  return entry != nullptr ? entry->name : "unknown";
}

bool parse_algorithm(const std::string& name, Algorithm* algorithm) {
  for (const AlgorithmEntry& entry : kAlgorithms) {
    if (name == entry.name) {
      *algorithm = entry.algorithm;
      return true;
    }
  }
  return false;
}

const std::vector<std::string>& algorithm_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const AlgorithmEntry& entry : kAlgorithms)
      out.push_back(entry.name);
    return out;
  }();
  return names;
}

bool uses_density_models(Algorithm algorithm) {
  const training::TrainingAlgorithm* instance = training::find_training_algorithm(algorithm);
  return instance != nullptr && instance->needs_density_models();
}

namespace training {

const TrainingAlgorithm* find_training_algorithm(Algorithm algorithm) {
  const AlgorithmEntry* entry = find_entry(algorithm);
  return entry != nullptr ? &entry->instance() : nullptr;
}

}  // namespace training
}  // namespace adr_imitation::core
