"""Every script's --help: only the flags that script uses, each with its default (or why it has none).

sim2sim keeps its own parser (the deployment check; issue 29's), not listed here."""

from __future__ import annotations

import argparse
import importlib

import pytest

from legged_traverse.utils.cli import HelpFormatter

SCRIPTS = (
    "train",
    "play",
    "evaluate",
    "trace_obstacle",
    "table2",
    "estimator_accuracy",
    "tsne_latent",
    "compare_layouts",
    "regenerate",
    "benchmark",
    "profile_step",
    "show_course",
    "plot_curves",
    "ship_policy",
)
TRAINING_ONLY = ("--resume", "--max_iterations", "--time_limit", "--run_name", "--teacher_run", "--distributed")


def parser_of(name: str) -> argparse.ArgumentParser:
    return importlib.import_module(f"legged_traverse.scripts.{name}").build_parser()


def options(p: argparse.ArgumentParser) -> list[argparse.Action]:
    return [a for a in p._actions if not isinstance(a, argparse._HelpAction)]


@pytest.mark.parametrize("name", SCRIPTS)
def test_every_option_shows_its_default(name):
    p = parser_of(name)
    formatter = HelpFormatter(prog=name)
    for action in options(p):
        text = formatter._get_help_string(action)
        switch = action.nargs == 0  # a store_true flag: off unless given
        positional = not action.option_strings
        assert action.help, f"{name} {action.option_strings}: no help"
        assert switch or positional or "default" in text or "(required)" in text, f"{name} {action.option_strings}"


@pytest.mark.parametrize("name", ["play", "evaluate", "trace_obstacle", "table2", "estimator_accuracy", "tsne_latent"])
def test_scripts_that_run_a_trained_policy_list_no_training_flags(name):
    flags = {s for a in options(parser_of(name)) for s in a.option_strings}
    assert not flags & set(TRAINING_ONLY), flags & set(TRAINING_ONLY)
    assert "--headless" not in flags


def test_train_keeps_legged_gyms_flags():
    flags = {s for a in options(parser_of("train")) for s in a.option_strings}
    legged_gym = {"--task", "--num_envs", "--headless", "--resume", "--load_run", "--checkpoint", "--experiment_name"}
    assert legged_gym | {"--run_name", "--max_iterations", "--seed", "--device", "--time_limit"} <= flags


@pytest.mark.parametrize(
    "name, flag, default",
    [
        ("evaluate", "num_envs", 256),
        ("play", "num_envs", 16),
        ("play", "steps", 250),
        ("trace_obstacle", "num_envs", 16),
    ],
)
def test_the_issues_defaults_show_in_help(name, flag, default, capsys):
    p = parser_of(name)
    with pytest.raises(SystemExit):
        p.parse_args(["--help"])
    text = " ".join(capsys.readouterr().out.split())  # argparse wraps lines
    assert f"--{flag} {flag.upper()}" in text and f"(default: {default})" in text
    required = ["--obstacle", "crack", "--value", "0.3"] if name == "trace_obstacle" else []
    assert getattr(p.parse_args(required), flag) == default


def test_tsne_latent_takes_one_policy_not_a_list():
    flags = {s for a in options(parser_of("tsne_latent")) for s in a.option_strings}
    assert "--policy" in flags and "--policies" not in flags
