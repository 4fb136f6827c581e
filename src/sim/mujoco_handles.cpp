#include "adr_imitation/sim/mujoco_handles.h"

#include <cstdio>
#include <fstream>
#include <mutex>

namespace adr_imitation::sim {

namespace {
void print_warning(const char* message) {
  std::fprintf(stderr, "mujoco warning: %s\n", message);
}
}  // namespace

ModelPtr load_model(const std::string& mjcf_path, std::string& error) {
  install_mujoco_warning_handler();
  // check existence first: MuJoCo's message for a missing file is cryptic
  if (!std::ifstream(mjcf_path).good()) {
    error = "cannot load MJCF '" + mjcf_path + "': file does not exist or is not readable";
    return nullptr;
  }
  char buffer[1024] = {0};
  ModelPtr model(mj_loadXML(mjcf_path.c_str(), nullptr, buffer, sizeof(buffer)));
  if (!model) {
    error = "cannot load MJCF '" + mjcf_path + "': " + std::string(buffer);
    return nullptr;
  }
  error.clear();
  return model;
}

DataPtr make_data(const mjModel* model) {
  return DataPtr(mj_makeData(model));
}

void install_mujoco_warning_handler() {
  static std::once_flag once;
  std::call_once(once, [] {
    if (!mju_user_warning) {
      mju_user_warning = print_warning;
    }
  });
}

}  // namespace adr_imitation::sim
