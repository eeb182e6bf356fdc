"""Helpers shared by the scripts and the env: command line, configs, runs, devices, maths and host syncs."""
