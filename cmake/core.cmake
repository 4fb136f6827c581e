# Learning core (ROS-free, Eigen only).
