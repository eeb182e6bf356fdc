"""Shared pytest set-up: the repository first on sys.path, the ``gpu`` marker, the warning filters, ``repo_untouched``.

The package is normally installed editable (``pip install -e ".[test]"``); putting this checkout's root first on
sys.path makes plain ``pytest`` (not only ``python -m pytest``) test this checkout's code even when another checkout
is the one installed.

Warnings: every warning the test run may raise that is known to be harmless is filtered here, each with its reason
(the export's, from ``legged_traverse.utils.known_warnings``, and the tests' own below); any other warning shows in
pytest's summary.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest
import torch

REPO_ROOT = Path(__file__).resolve().parents[1]
if str(REPO_ROOT) not in sys.path:  # lets plain ``pytest`` (not only ``python -m pytest``) import the package
    sys.path.insert(0, str(REPO_ROOT))

from legged_traverse.utils.known_warnings import EXPORT_WARNINGS  # noqa: E402  (after the sys.path line)

# (category, message regex, why): warnings the tests themselves raise, known to be harmless.
TEST_WARNINGS: tuple[tuple[type[Warning], str, str], ...] = (
    (
        DeprecationWarning,
        r"`torch\.jit\.load` is deprecated\.",
        "the tests load the exported policy.pt (TorchScript, the deploy format) to check it runs as PyTorch does",
    ),
)


def pytest_configure(config: pytest.Config) -> None:
    config.addinivalue_line("markers", "gpu: needs a CUDA device (skipped when torch sees none)")
    for category, message, _why in EXPORT_WARNINGS + TEST_WARNINGS:
        assert ":" not in message, message  # pytest splits a filter at its colons
        config.addinivalue_line("filterwarnings", f"ignore:{message}:{category.__name__}")


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    if torch.cuda.is_available():
        return
    skip = pytest.mark.skip(reason="needs a CUDA device (torch.cuda.is_available() is False)")
    for item in items:
        if "gpu" in item.keywords:
            item.add_marker(skip)


# What a run may change inside the repository without writing into it: git's own files, logs/, caches, venvs.
UNWATCHED = {".git", "logs", "__pycache__", ".pytest_cache", ".venv", "build", ".ruff_cache"}


def repo_files() -> dict[str, tuple[int, int]]:
    """Every file of the checkout outside :data:`UNWATCHED`: path -> (mtime_ns, size)."""
    found = {}
    for folder, dirs, files in os.walk(REPO_ROOT):
        dirs[:] = [d for d in dirs if d not in UNWATCHED and not d.startswith(".gpu") and not d.endswith(".egg-info")]
        for name in files:
            path = os.path.join(folder, name)
            st = os.stat(path)
            found[os.path.relpath(path, REPO_ROOT)] = (st.st_mtime_ns, st.st_size)
    return found


@pytest.fixture
def repo_untouched():
    """Fails the test if it created, changed or removed any file of the repository outside logs/ and caches."""
    before = repo_files()
    yield
    after = repo_files()
    changed = sorted(p for p in before.keys() | after.keys() if before.get(p) != after.get(p))
    assert not changed, f"the test wrote into the repository: {changed[:10]}"
