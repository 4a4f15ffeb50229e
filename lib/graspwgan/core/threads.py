"""torch's CPU thread count, set for a block of work.

Two reasons to set it rather than take torch's default (one thread per core): results of float
reductions depend on it, so training on a 4-core machine would not reproduce a 2-core run
(`train.<dataset>.threads` fixes it); and tiny batches run faster on one thread than on two
contending ones (the ranker).
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager


@contextmanager
def torch_threads(n: int) -> Iterator[None]:
    """Run the block with torch on `n` threads, then restore the previous count."""
    import torch  # here, not at the top: core is imported by stages that never use torch

    previous = torch.get_num_threads()
    torch.set_num_threads(n)
    try:
        yield
    finally:
        torch.set_num_threads(previous)
