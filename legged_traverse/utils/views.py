"""Index selections as views: a slice where the indices are consecutive, so reading them launches no kernel.

Indexing a tensor with an index tensor (``x[:, idx]``) gathers a copy, one kernel per read; indexing it with a slice
gives a view, no kernel, that also follows later writes to ``x``. The joint, link and sensor layouts of a model are
mostly consecutive, so the env reads them through these selectors.
"""

from __future__ import annotations

import torch


def selector(ids, device=None, strided: bool = False) -> slice | torch.Tensor:
    """``slice(a, b)`` if ``ids`` are the consecutive integers ``a .. b-1``, else ``ids`` as a long tensor.

    Args:
        ids: Indices (a list, tuple or 1-d tensor), non-empty for a slice.
        device: Device of the tensor returned when the indices are not consecutive.
        strided: Also a slice ``slice(a, b, step)`` for evenly spaced increasing indices (e.g. one joint of each leg).
            A view follows later writes to the tensor it reads, so take it only where the reader expects that.
    """
    values = [int(i) for i in (ids.tolist() if isinstance(ids, torch.Tensor) else ids)]
    if values and values == list(range(values[0], values[0] + len(values))):
        return slice(values[0], values[0] + len(values))
    step = values[1] - values[0] if len(values) > 1 else 0
    if strided and step > 0 and values == list(range(values[0], values[-1] + 1, step)):
        return slice(values[0], values[-1] + 1, step)
    return torch.tensor(values, dtype=torch.long, device=device)


def vector_rows(data: torch.Tensor, adr, offset: int, width: int) -> torch.Tensor:
    """The ``width`` columns starting ``offset`` after each address in ``adr``: shape (n, len(adr), width).

    A view when the addresses are evenly spaced by at least ``offset + width`` (sensors of one kind and dimension,
    added one after another), else a gathered copy.

    Args:
        data: Per-world rows, e.g. the sensor data. Shape: (n, d).
        adr: Start address of each vector's block (e.g. each sensor's ``sensor_adr``).
        offset: Columns to skip after each address.
        width: Columns per vector.
    """
    adr = [int(a) for a in adr]
    stride = adr[1] - adr[0] if len(adr) > 1 else offset + width
    regular = stride >= offset + width and all(b - a == stride for a, b in zip(adr, adr[1:], strict=False))
    if regular and adr[0] + stride * len(adr) <= data.shape[1]:
        block = data[:, adr[0] : adr[0] + stride * len(adr)]
        return block.unflatten(1, (len(adr), stride))[..., offset : offset + width]
    idx = torch.tensor(adr, device=data.device).unsqueeze(1) + offset + torch.arange(width, device=data.device)
    return data[:, idx]


def scale_columns_(data: torch.Tensor, columns: slice | torch.Tensor, factor: torch.Tensor) -> torch.Tensor:
    """``data[:, columns] *= factor`` in place; returns ``data``.

    With a slice (a :func:`selector` of consecutive indices) that is one kernel on a view; ``*=`` on a subscript
    would add a copy of the view onto itself, and an index tensor needs the gather and the scatter.
    """
    if isinstance(columns, slice):
        data[:, columns].mul_(factor)
    else:
        data[:, columns] *= factor
    return data


def set_block_views(owner, specs: dict[str, tuple[int, torch.dtype]], num_envs: int, device=None) -> list[torch.Tensor]:
    """Set attributes of ``owner`` as zeroed views of one block per dtype, so one kernel writes all of a block's.

    Args:
        owner: The object that gets the attributes.
        specs: Attribute name -> (columns, dtype); 0 columns gives a buffer of shape (num_envs,), else
            (num_envs, columns).
        num_envs: Rows of every buffer.
        device: Torch device of the blocks.

    Returns:
        The blocks, each of shape (num_envs, total columns of its dtype).
    """
    blocks = []
    for dtype in dict.fromkeys(d for _, d in specs.values()):
        names = [name for name, (_, d) in specs.items() if d == dtype]
        widths = [max(specs[name][0], 1) for name in names]
        blocks.append(torch.zeros(num_envs, sum(widths), device=device, dtype=dtype))
        for name, view in zip(names, blocks[-1].split(widths, dim=1), strict=True):
            setattr(owner, name, view if specs[name][0] else view.squeeze(1))
    return blocks
