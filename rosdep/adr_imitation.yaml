# rosdep rules for the keys of package.xml that the ROS distribution's rules do not map to
# Debian's packages (its `mujoco` key only knows the pip package). Use:
#   echo "yaml file://$PWD/rosdep/adr_imitation.yaml" > /etc/ros/rosdep/sources.list.d/50-adr_imitation.list
#   rosdep update && rosdep install --from-paths . --ignore-src
mujoco:
  debian:
    bookworm: [libmujoco-dev]
