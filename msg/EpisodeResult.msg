# Published by the simulator (and written to collected bags) at the end of every episode.
Header header
string task
uint32 episode            # index of the episode since the node (or collection) started
uint64 seed               # seed the episode was reset with
float64 episode_return    # undiscounted sum of rewards
uint32 length             # control steps
string termination_reason # "truncated", "unhealthy", "non_finite", "mujoco_warning", "reset"
float64 normalized_score  # 100 * (R - R_random) / (R_expert - R_random), NaN if unknown
uint32 rejected_actions   # NaN/Inf or wrong-length actions dropped during the episode
string behaviour          # what produced the actions ("expert", "random", "policy", ...)
