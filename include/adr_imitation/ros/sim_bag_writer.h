// Writes a rosbag of a task run with a scripted behaviour for N seeded episodes (no roscore):
// the code behind the `collect` tool and the pipeline node.
//
// Topics (simulated time, starting at 1.0 s, monotonic across episodes):
//   /adr/observation     adr_imitation/Observation    one per control step, stamp t
//   /adr/action          adr_imitation/Action         answer to it, stamp t, observation_stamp t
//   /adr/command         std_msgs/Float64MultiArray   the same action (ros_control convention)
//   /joint_states        sensor_msgs/JointState       hinge/slide joints at t
//   /tf                  tf2_msgs/TFMessage           world -> every body at t (unless no tf)
//   /adr/episode_result  adr_imitation/EpisodeResult  at the end of every episode
// The terminal observation of an episode (which no action answers) is not written; the next
// episode starts one control period after the last step of the previous one.
#pragma once

#include <cstdint>
#include <string>

#include "adr_imitation/sim/rollout.h"

namespace adr_imitation::ros_sim {

struct CollectRequest {
  std::string task;                  ///< built-in task name or task YAML path
  std::string behaviour = "expert";  ///< a name of sim::behaviour_names()
  long long episodes = 1;
  std::uint64_t seed = 0;     ///< episode i uses seed + i
  int max_episode_steps = 0;  ///< > 0 overrides the task's
  bool write_tf = true;
  std::string output;  ///< the bag to write
};

struct CollectResult {
  bool ok = false;
  std::string error;  ///< names the task, behaviour or bag when !ok
  std::string task_name;
  sim::EvaluationSummary summary;  ///< per-episode returns and scores, summarised
};

/// Runs the episodes and writes the bag.
CollectResult collect_bag(const CollectRequest& request);

}  // namespace adr_imitation::ros_sim
