#!/usr/bin/env bash
# Installs what is missing, builds adr_imitation in a catkin workspace beside the sources
# (<repo>/.ws, git-ignored; ADR_WS overrides it) and sources it.
#   source scripts/setup.sh      # build, then keep the environment in this shell
#   scripts/setup.sh             # just build
# Works with pyenv's python first on PATH: every ROS tool runs under Debian's /usr/bin/python3.
# Extra catkin_make arguments can be given in ADR_CATKIN_ARGS.
adr_setup_main() {
  local repo ws
  repo="$(cd -P "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
  ws="${ADR_WS:-$repo/.ws}"

  # ADR_SKIP_BUILD=1: only source an existing workspace (used by tests that run the scripts)
  if [[ "${ADR_SKIP_BUILD:-0}" != 1 ]]; then
    "$repo/scripts/install_deps.sh" "$@" || return 1
  fi

  # Debian's python must win over pyenv's: the ROS tools need Debian's python3 modules.
  export PATH="/usr/sbin:/usr/bin:/sbin:/bin:$PATH"
  # The package in the workspace is a folder of links to the repository's top-level entries,
  # not one link to the repository: the repository holds the workspace, and rosrun's and
  # roslaunch's `find -L` would report a file-system loop on every call.
  local package="$ws/src/adr_imitation" entry
  [[ -L "$package" ]] && rm "$package"
  mkdir -p "$package"
  for entry in "$repo"/* "$repo"/.clang-format; do
    [[ "$entry" -ef "$ws" ]] && continue
    [[ -e "$package/$(basename "$entry")" ]] || ln -s "$entry" "$package/$(basename "$entry")"
  done
  find "$package" -maxdepth 1 -xtype l -delete  # entries the repository no longer has
  [[ "${ADR_SKIP_BUILD:-0}" == 1 && -f "$ws/devel/setup.bash" ]] || (
    set -e
    cd "$ws"
    # one build at a time per workspace
    exec 9>"$ws/.build.lock"
    flock 9
    catkin_make -DCMAKE_BUILD_TYPE=Release -DPYTHON_EXECUTABLE=/usr/bin/python3 \
      -DPython3_EXECUTABLE=/usr/bin/python3 -DCATKIN_ENABLE_TESTING=ON ${ADR_CATKIN_ARGS:-} \
      -j"$(nproc)" > "$ws/build.log" 2>&1 || { tail -n 60 "$ws/build.log" >&2; exit 1; }
  ) || { echo "setup: build failed (full log: $ws/build.log)" >&2; return 1; }

  # setup.bash reads unset variables, so it fails under `set -u`
  local had_nounset=0
  [[ $- == *u* ]] && had_nounset=1 && set +u
  # shellcheck disable=SC1091
  source "$ws/devel/setup.bash"
  ((had_nounset)) && set -u
  # a single-machine default only: a user's ROS_HOSTNAME or ROS_IP (multi-machine) is kept
  if [[ -z "${ROS_HOSTNAME:-}" && -z "${ROS_IP:-}" ]]; then
    export ROS_HOSTNAME=localhost
  fi
  export ROS_HOME="${ROS_HOME:-$ws/.ros_home}"
  export ADR_WS="$ws" ADR_REPO="$repo"
  adr_offline_rosdep_view "$repo" "$ws"
  echo "setup: built in $ws"
}
# Without a rosdep view (`rosdep init && rosdep update` need the network) every Python ROS tool
# that reads a package manifest (dynparam, declared_nodelets, ...) prints "the rosdep view is
# empty". Where ROS_HOME has no view yet, one is built offline from the package's own rule
# file (an empty distribution index): no network, nothing outside ROS_HOME and the workspace.
# A view of the user's own (`rosdep update`) is left as it is.
adr_offline_rosdep_view() {
  local repo="$1" ws="$2" view="$2/rosdep_view"
  [[ -e "$ROS_HOME/rosdep/sources.cache/index" || ! -x /usr/bin/rosdep ]] && return 0
  mkdir -p "$view/sources"
  echo "yaml file://$repo/rosdep/adr_imitation.yaml" > "$view/sources/50-adr_imitation.list"
  printf '%%YAML 1.1\n---\ndistributions: {}\ntype: index\nversion: 4\n' > "$view/index-v4.yaml"
  ROSDEP_SOURCE_PATH="$view/sources" ROSDISTRO_INDEX_URL="file://$view/index-v4.yaml" \
    /usr/bin/python3 /usr/bin/rosdep update > "$view/update.log" 2>&1 ||
    echo "setup: could not build an offline rosdep view (see $view/update.log)" >&2
}
adr_setup_main "$@"
