#include <cmath>

#include "experts.h"

namespace adr_imitation::sim::experts {

double wrap_angle(double angle) {
  angle = std::fmod(angle + M_PI, 2.0 * M_PI);
  if (angle < 0)
    angle += 2.0 * M_PI;
  return angle - M_PI;
}

int joint_or_fail(const mjModel* m, const char* name, const std::string& expert,
                  std::string& error) {
  const int id = mj_name2id(m, mjOBJ_JOINT, name);
  if (id < 0 && error.empty()) {
    error = "expert '" + expert + "' needs a joint named '" + name + "'";
  }
  return id;
}

// Torque on a dof -> ctrl of the action's actuators (motor actuators on joints).
bool dof_actuators(const Environment& env, std::vector<int>& dof, std::vector<double>& gear) {
  const mjModel* m = env.model();
  for (int id : env.actuator_ids()) {
    if (m->actuator_trntype[id] != mjTRN_JOINT)
      return false;
    dof.push_back(m->jnt_dofadr[m->actuator_trnid[2 * id]]);
    gear.push_back(m->actuator_gear[6 * id]);
  }
  return true;
}

}  // namespace adr_imitation::sim::experts
