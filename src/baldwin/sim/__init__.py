"""The simulator: foot-bot kinematics, range-and-bearing sensing, scenario worlds and lifetime kernels."""
