#!/usr/bin/env bash
# The repository's rosdep rule file resolves the system keys of package.xml (mujoco, eigen,
# yaml-cpp, gtest) to Debian's packages. Offline: rosdep reads only that file (and an empty
# distribution index), as in the view scripts/setup.sh builds.
set -euo pipefail
export PATH="/usr/sbin:/usr/bin:/sbin:/bin"
repo="$(cd -P "$(dirname "$0")/../.." && pwd)"
scratch=$(mktemp -d /tmp/adr_rosdep.XXXXXX)
trap 'rm -rf "$scratch"' EXIT
source "$repo/test/scripts/test_helpers.sh"
offline_rosdep_view "$scratch" || exit 1
# every system key of package.xml (a key the view does not know makes catkin_lint fail once
# scripts/setup.sh has built the view)
failures=0
for rule in mujoco:libmujoco-dev eigen:libeigen3-dev yaml-cpp:libyaml-cpp-dev gtest:libgtest-dev; do
  key=${rule%%:*} package=${rule#*:}
  resolved=$(/usr/bin/python3 /usr/bin/rosdep resolve "$key" --os=debian:bookworm 2>&1)
  if ! grep -qx "$package" <<< "$resolved"; then
    echo "rosdep_rule_test: $key resolves to: $resolved" >&2
    failures=$((failures + 1))
  fi
done
((failures == 0)) || exit 1
echo "rosdep_rule_test: mujoco, eigen, yaml-cpp and gtest resolve to their Debian packages"
