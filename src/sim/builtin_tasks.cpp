#include "adr_imitation/sim/builtin_tasks.h"

#include <cstdlib>
#include <filesystem>

#ifndef ADR_SIM_TASKS_DIR
#error "ADR_SIM_TASKS_DIR must be defined by the build (the package's tasks/ directory)"
#endif

namespace adr_imitation::sim {

std::string builtin_tasks_dir() {
  const char* dir = std::getenv("ADR_TASKS_DIR");
  return dir && *dir ? dir : ADR_SIM_TASKS_DIR;
}

const std::vector<std::string>& builtin_task_names() {
  static const std::vector<std::string> names = {"pendulum", "cartpole", "reacher"};
  return names;
}

std::string builtin_task_path(const std::string& name_or_path) {
  std::error_code error;
  if (std::filesystem::is_regular_file(name_or_path, error))
    return name_or_path;
  return (std::filesystem::path(builtin_tasks_dir()) / name_or_path / "task.yaml").string();
}

}  // namespace adr_imitation::sim
