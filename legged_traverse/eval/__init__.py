"""Evaluation library shared by the play, evaluate and trace_obstacle scripts.

- :mod:`.loading`: evaluation configs and loading an env with a trained policy;
- :mod:`.rollout`: the stepping loop and play's tracking summary;
- :mod:`.episodes`: how each env's first episode ends;
- :mod:`.success`: success rate per obstacle type and level;
- :mod:`.speed`: the open-ground speed sweep (commanded vs achieved forward speed).
"""
