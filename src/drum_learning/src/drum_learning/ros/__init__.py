"""ROS at run time: the online node and the simulator worker that plays and records trials."""
