from rsl_ext.runners.on_policy_runner import CheckpointError, LeggedOnPolicyRunner

__all__ = ["CheckpointError", "LeggedOnPolicyRunner"]
