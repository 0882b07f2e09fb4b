"""Motion for the robot: its kinematics, joint angles into trajectories it can follow, and the stroke library."""
