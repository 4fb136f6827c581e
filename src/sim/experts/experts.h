// What the scripted experts share (private to src/sim): small helpers and one factory per
// expert. An expert is one file here plus one line in registry.cpp.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "adr_imitation/sim/behaviour.h"
#include "adr_imitation/sim/environment.h"

namespace adr_imitation::sim::experts {

/// `angle` wrapped to [-pi, pi).
double wrap_angle(double angle);

/// The id of joint `name`, or -1 with `error` set (when still empty) to "expert '<expert>'
/// needs a joint named '<name>'".
int joint_or_fail(const mjModel* m, const char* name, const std::string& expert,
                  std::string& error);

/// For each of the action's actuators its dof and gear (torque on a dof -> ctrl); false when an
/// actuator does not act on a joint.
bool dof_actuators(const Environment& env, std::vector<int>& dof, std::vector<double>& gear);

/// The factories: nullptr with `error` set when the model lacks what the expert needs.
std::unique_ptr<Expert> make_pendulum_swingup(const Environment& env, std::string& error);
std::unique_ptr<Expert> make_cartpole_swingup(const Environment& env, std::string& error);
std::unique_ptr<Expert> make_reacher_jacobian_pd(const Environment& env, std::string& error);
std::unique_ptr<Expert> make_mobile_base_navigation(const Environment& env, std::string& error);

}  // namespace adr_imitation::sim::experts
