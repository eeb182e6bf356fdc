"""The robots the tasks run: one module each, with the robot's facts and the base env config on it.

* :mod:`legged_traverse.robots.go2`: the Unitree Go2.
"""
