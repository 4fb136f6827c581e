#!/usr/bin/env bash
# The repository's rosdep rule file resolves the `mujoco` key of package.xml to Debian's
# libmujoco-dev. Offline: rosdep reads only that file (and an empty distribution index).
set -euo pipefail
export PATH="/usr/sbin:/usr/bin:/sbin:/bin"
repo="$(cd -P "$(dirname "$0")/../.." && pwd)"
scratch=$(mktemp -d /tmp/adr_rosdep.XXXXXX)
trap 'rm -rf "$scratch"' EXIT
source "$repo/test/scripts/test_helpers.sh"
offline_rosdep_view "$scratch" || exit 1
resolved=$(/usr/bin/python3 /usr/bin/rosdep resolve mujoco --os=debian:bookworm 2>&1)
if ! grep -qx "libmujoco-dev" <<< "$resolved"; then
  echo "rosdep_rule_test: mujoco resolves to: $resolved" >&2
  exit 1
fi
echo "rosdep_rule_test: mujoco -> libmujoco-dev"
