// The registry of scripted experts: a task's `expert:` key names one of these. Adding an
// expert is a file beside this one (its factory declared in experts.h) and one line here.
#include "experts.h"

namespace adr_imitation::sim {

namespace {
struct ExpertEntry {
  const char* name;
  std::unique_ptr<Expert> (*make)(const Environment& env, std::string& error);
};
constexpr ExpertEntry kExperts[] = {
    {"pendulum_swingup", &experts::make_pendulum_swingup},
    {"cartpole_swingup", &experts::make_cartpole_swingup},
    {"reacher_jacobian_pd", &experts::make_reacher_jacobian_pd},
    {"mobile_base_navigation", &experts::make_mobile_base_navigation},
};
}  // namespace

const std::vector<std::string>& expert_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const ExpertEntry& entry : kExperts)
      out.push_back(entry.name);
    return out;
  }();
  return names;
}

std::unique_ptr<Expert> make_expert(const Environment& env, std::string& error) {
  const std::string& name = env.spec().expert;
  error.clear();
  if (name.empty()) {
    error = "task '" + env.task_name() + "' names no scripted expert (key 'expert')";
    return nullptr;
  }
  for (const ExpertEntry& entry : kExperts) {
    if (name != entry.name)
      continue;
    std::unique_ptr<Expert> expert = entry.make(env, error);
    if (!expert && error.empty())
      error = "expert '" + name + "' could not be built";
    return expert;
  }
  std::string known;
  for (const std::string& each : expert_names())
    known += (known.empty() ? "" : ", ") + each;
  error = "unknown expert '" + name + "' (known: " + known + ")";
  return nullptr;
}

}  // namespace adr_imitation::sim
