"""Command-line scripts: train, play, evaluate, benchmark, profiling, sim-to-sim, plots and course views."""
