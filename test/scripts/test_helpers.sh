#!/usr/bin/env bash
# Shared steps of the shell tests. Source it after a workspace (or install space) is sourced.
#   make_tiny_model DIR   pendulum bags from `collect` (DIR/demo.bag: 2 expert episodes,
#                         DIR/logs.bag: 3 mixture episodes, 100 steps each) and a model trained
#                         on them with the quick preset (DIR/model.adr), all through rosrun;
#                         the tools' output goes to DIR/tools.log. Non-zero when a tool fails.
#   offline_rosdep_view DIR  a rosdep view built offline from the repository's rule file only
#                         (an empty distribution index), in DIR; exports ROSDEP_SOURCE_PATH,
#                         ROS_HOME and ROSDISTRO_INDEX_URL. What `rosdep init && rosdep update`
#                         leaves on a robot's machine, without the network.

make_tiny_model() {
  local dir="$1"
  (cd "$dir" &&
    rosrun adr_imitation collect --task pendulum --behaviour expert --episodes 2 --seed 0 \
      --max-episode-steps 100 --no-tf --output demo.bag &&
    rosrun adr_imitation collect --task pendulum --behaviour mixture --episodes 3 --seed 50 \
      --max-episode-steps 100 --no-tf --output logs.bag &&
    rosrun adr_imitation adr_train --demo-bags demo.bag --suboptimal-bags logs.bag \
      --preset quick --output model.adr) > "$dir/tools.log" 2>&1
}

offline_rosdep_view() {
  local dir="$1" repo
  repo="$(cd -P "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
  mkdir -p "$dir/sources"
  echo "yaml file://$repo/rosdep/adr_imitation.yaml" > "$dir/sources/50-adr_imitation.list"
  printf '%%YAML 1.1\n---\ndistributions: {}\ntype: index\nversion: 4\n' > "$dir/index-v4.yaml"
  export ROSDEP_SOURCE_PATH="$dir/sources" ROS_HOME="$dir/home"
  export ROSDISTRO_INDEX_URL="file://$dir/index-v4.yaml"
  /usr/bin/python3 /usr/bin/rosdep update > "$dir/update.log" 2>&1 || { cat "$dir/update.log" >&2; return 1; }
}
