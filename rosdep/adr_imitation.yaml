# rosdep rules for the system keys of package.xml, mapped to Debian's packages. The ROS
# distribution's rules know most of them, but its `mujoco` key only knows the pip package, and
# the offline view that scripts/setup.sh builds (no network: no distribution rules) reads only
# this file, so every system key of package.xml is here. Use with the network:
#   echo "yaml file://$PWD/rosdep/adr_imitation.yaml" > /etc/ros/rosdep/sources.list.d/50-adr_imitation.list
#   rosdep update && rosdep install --from-paths . --ignore-src
mujoco:
  debian:
    bookworm: [libmujoco-dev]
eigen:
  debian:
    bookworm: [libeigen3-dev]
yaml-cpp:
  debian:
    bookworm: [libyaml-cpp-dev]
gtest:
  debian:
    bookworm: [libgtest-dev]
