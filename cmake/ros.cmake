# ROS adapters, nodes and tools.
