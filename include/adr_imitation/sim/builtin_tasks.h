// The built-in tasks shipped in tasks/<name>/task.yaml, and the one list of their names that
// every tool, usage text, sweep check and test reads. Adding a task: its folder in tasks/
// (task.yaml + model), its scripted expert (one file in src/sim/experts/ plus a line in its
// registry.cpp), and its name in builtin_task_names().
#pragma once

#include <string>
#include <vector>

namespace adr_imitation::sim {

// The directory holding the built-in tasks: $ADR_TASKS_DIR if set, else share/adr_imitation/tasks
// beside the lib/ folder that holds libadr_sim.so (the install space's copy, or in the devel
// space a link to the package's tasks/).
std::string builtin_tasks_dir();

// Names of the built-in tasks, in the order of the benchmark's tables.
const std::vector<std::string>& builtin_task_names();

// `name_or_path` if it names an existing file, else <tasks dir>/<name>/task.yaml (which may not
// exist; Environment::load reports that).
std::string builtin_task_path(const std::string& name_or_path);

}  // namespace adr_imitation::sim
