"""The ROS-free library: every algorithm of the paper, importable without ROS."""
