#!/usr/bin/env bash
# Shared steps of the shell tests. Source it after a workspace (or install space) is sourced.
#   make_tiny_model DIR   pendulum bags from `collect` (DIR/demo.bag: 2 expert episodes,
#                         DIR/logs.bag: 3 mixture episodes, 100 steps each) and a model trained
#                         on them with the quick preset (DIR/model.adr), all through rosrun;
#                         the tools' output goes to DIR/tools.log. Non-zero when a tool fails.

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
