"""Evaluation library under the play, evaluate, trace_obstacle and analysis scripts (Table II, estimator, t-SNE).

- :mod:`.protocol`: :class:`EvalProtocol`, what one evaluation runs under (policy, ranges, robots, seed, episode,
  speed, device), which every function below takes and the CLIs build from their arguments;
- :mod:`.loading`: evaluation configs and loading an env with a trained policy;
- :mod:`.rollout`: the stepping loop and play's tracking summary;
- :mod:`.episodes`: how each env's first episode ends;
- :mod:`.success`: success rate per obstacle type and level;
- :mod:`.obstacle_ranges`: a policy's success per obstacle type over the train or test ranges (evaluate, Table II);
- :mod:`.speed`: the open-ground speed sweep (commanded vs achieved forward speed);
- :mod:`.policies`: naming the policies an analysis compares (run folders or shipped names) and their tasks;
- :mod:`.analysis_args`: the options and protocol lines the analysis scripts share;
- :mod:`.table2`: Table II's rows, markdown beside the paper's numbers, CSV and bar chart;
- :mod:`.estimator_metrics`, :mod:`.estimator_accuracy`: precision / recall / F1 of the collision estimate;
- :mod:`.latent`, :mod:`.tsne`: the teacher's p_t and the student's imagined p̂_t, and their t-SNE (Fig. 6);
- :mod:`.report_files`: writing CSV files and figures;
- :mod:`.export`, :mod:`.export_rules`: what play writes beside the exported policy (``policy.json``: joints, the
  PD law, observation layout, the ONNX's inputs and outputs, one control step, the episode rules, the obstacle boxes
  of every test level and Table II's protocol), the contract for a controller outside this framework.

The notebook API, importable from here (each loaded on first use, so importing a submodule stays light):
``EvalProtocol``, ``evaluate_success`` (per obstacle type), ``evaluate_speed_sweep``, ``evaluate_policies`` (Table II's
results), ``policy_accuracy`` (the collision estimator's) and ``student_latents`` (Fig. 6's). See
docs/guides/tasks_and_policies.md.
"""

from __future__ import annotations

import importlib

API = {  # name -> the submodule that defines it
    "EvalProtocol": "protocol",
    "evaluate_success": "obstacle_ranges",
    "evaluate_speed_sweep": "speed",
    "evaluate_policies": "table2",
    "policy_accuracy": "estimator_accuracy",
    "student_latents": "tsne",
}
__all__ = list(API)


def __getattr__(name: str):
    """The notebook API's names, imported from their submodule on first use (PEP 562)."""
    if name not in API:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(importlib.import_module(f"{__name__}.{API[name]}"), name)
