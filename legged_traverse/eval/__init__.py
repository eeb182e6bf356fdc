"""Evaluation library under the play, evaluate, trace_obstacle and analysis scripts (Table II, estimator, t-SNE).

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
"""
