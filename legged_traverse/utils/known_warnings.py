"""The warnings torch prints while exporting a policy that are known to be harmless, each with why, in one place.

:func:`quiet_export` hides exactly these (by message) around ``play``'s export; ``tests/conftest.py`` gives the same
list to pytest. Anything else still shows.
"""

from __future__ import annotations

import contextlib
import logging
import re
import warnings
from typing import Iterator

# (category, the message as a regex anchored at its start, why it is harmless)
EXPORT_WARNINGS: tuple[tuple[type[Warning], str, str], ...] = (
    (
        UserWarning,
        r"The tensor attributes? (self\.gru\._flat_weights\[\d+\](, )?)+ (was|were) assigned during export\. ",
        "nn.GRU re-lists its weights (_flat_weights) in forward; torch.export restores the module after tracing "
        "and warns instead of failing on purpose (pytorch/pytorch#163809): the exported graph is unaffected",
    ),
    (
        FutureWarning,
        re.escape("`isinstance(treespec, LeafSpec)` is deprecated, use `isinstance(treespec, TreeSpec) and"),
        "raised inside torch's own pytree code when torch.export copies a TreeSpec; nothing of this project's",
    ),
    (
        DeprecationWarning,
        re.escape("`torch.jit.script` is deprecated. Please switch to `torch.compile` or `torch.export`."),
        "policy.pt is TorchScript on purpose (legged_gym's deploy format, rsl-rl's export_policy_to_jit); the ONNX "
        "export is the torch.export path",
    ),
)

# (logger, the start of the message, why it is harmless): torch's ONNX exporter logs one line per torchvision op
# it would register when torchvision is absent; the policies use no torchvision op.
EXPORT_LOG_LINES: tuple[tuple[str, str, str], ...] = (
    (
        "torch.onnx._internal.exporter._registration",
        "torchvision is not installed. Skipping torchvision::",
        "the ONNX exporter's registry looks for torchvision's ops; the policies use none",
    ),
)


class _DropMessages(logging.Filter):
    """A logging filter that drops records whose message starts with one of ``prefixes``."""

    def __init__(self, prefixes: tuple[str, ...]) -> None:
        super().__init__()
        self.prefixes = prefixes

    def filter(self, record: logging.LogRecord) -> bool:
        return not record.getMessage().startswith(self.prefixes)


@contextlib.contextmanager
def quiet_export() -> Iterator[None]:
    """Hide the known-harmless export warnings and log lines (:data:`EXPORT_WARNINGS`, :data:`EXPORT_LOG_LINES`)."""
    filters = []
    for name, prefix, _ in EXPORT_LOG_LINES:
        f = _DropMessages((prefix,))
        logging.getLogger(name).addFilter(f)
        filters.append((name, f))
    try:
        with warnings.catch_warnings():
            for category, message, _ in EXPORT_WARNINGS:
                warnings.filterwarnings("ignore", message=message, category=category)
            yield
    finally:
        for name, f in filters:
            logging.getLogger(name).removeFilter(f)
