#include "adr_imitation/sim/builtin_tasks.h"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>

namespace adr_imitation::sim {

std::string builtin_tasks_dir() {
  const char* dir = std::getenv("ADR_TASKS_DIR");
  if (dir && *dir)
    return dir;
  // found from where this library is: <prefix>/lib/libadr_sim.so next to
  // <prefix>/share/adr_imitation/tasks, in an install space and in the devel space (where the
  // build links share/adr_imitation/tasks to the package's tasks/)
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&builtin_tasks_dir), &info) != 0 && info.dli_fname) {
    std::error_code error;
    const std::filesystem::path library = std::filesystem::canonical(info.dli_fname, error);
    if (!error)
      return (library.parent_path().parent_path() / "share" / "adr_imitation" / "tasks").string();
  }
  return "tasks";
}

const std::vector<std::string>& builtin_task_names() {
  static const std::vector<std::string> names = {"pendulum", "cartpole", "reacher", "mobile_base",
                                                 "arm"};
  return names;
}

std::string builtin_task_path(const std::string& name_or_path) {
  std::error_code error;
  if (std::filesystem::is_regular_file(name_or_path, error))
    return name_or_path;
  return (std::filesystem::path(builtin_tasks_dir()) / name_or_path / "task.yaml").string();
}

}  // namespace adr_imitation::sim
