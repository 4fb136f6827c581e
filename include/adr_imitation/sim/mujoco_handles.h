// RAII ownership of MuJoCo's C handles (mjModel, mjData) and model loading with a readable error.
#pragma once

#include <mujoco/mujoco.h>

#include <memory>
#include <string>

namespace adr_imitation::sim {

struct ModelDeleter {
  void operator()(mjModel* model) const { mj_deleteModel(model); }
};
struct DataDeleter {
  void operator()(mjData* data) const { mj_deleteData(data); }
};
using ModelPtr = std::unique_ptr<mjModel, ModelDeleter>;
using DataPtr = std::unique_ptr<mjData, DataDeleter>;

// Loads an MJCF file. On failure returns nullptr and sets `error` to a message that names the
// file and carries MuJoCo's own message, e.g.
//   "cannot load MJCF 'a.xml': XML Error: Error=XML_ERROR_FILE_NOT_FOUND ...".
ModelPtr load_model(const std::string& mjcf_path, std::string& error);

// Allocates an mjData for `model` (never null for a valid model).
DataPtr make_data(const mjModel* model);

// Installs (once per process, only if the user has not installed one) a MuJoCo warning handler
// that prints "mujoco warning: ..." to stderr instead of writing MUJOCO_LOG.TXT into the
// working directory. Numeric faults are still counted in mjData::warning and reported by the
// Environment as the "mujoco_warning" termination.
void install_mujoco_warning_handler();

}  // namespace adr_imitation::sim
