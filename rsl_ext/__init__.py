"""Extensions of rsl-rl-lib (subclasses, never a fork): runners, algorithms and models for legged_traverse."""
