"""onnx_module: the module rsl-rl exports, whichever rsl-rl-lib 5.5 release is installed (5.5.1's MLPModel.as_onnx
requires ``verbose``, 5.5.2's takes no argument and its runner calls it with none)."""

from __future__ import annotations

import inspect

import torch

from legged_traverse.eval.export import onnx_module
from rsl_ext.models.student import StudentModel
from rsl_ext.models.teacher import TeacherModel


class _NeedsVerbose:
    def as_onnx(self, verbose: bool) -> torch.nn.Module:
        assert verbose is False
        return torch.nn.Identity()


class _TakesNothing:
    def as_onnx(self) -> torch.nn.Module:
        return torch.nn.Linear(2, 2)


def test_both_signatures_give_their_module():
    assert isinstance(onnx_module(_NeedsVerbose()), torch.nn.Identity)
    assert isinstance(onnx_module(_TakesNothing()), torch.nn.Linear)


def test_the_project_models_export_under_either_release():
    for cls in (TeacherModel, StudentModel):
        params = inspect.signature(cls.as_onnx).parameters.values()
        required = [p.name for p in params if p.name != "self" and p.default is inspect.Parameter.empty]
        assert required == [], f"{cls.__name__}.as_onnx requires {required}: rsl-rl-lib 5.5.2 calls it with none"
