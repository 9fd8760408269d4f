"""``planefx batch``: many projects rendered by a pool of worker processes (``local``) or on
a Dask cluster (``dask``), each worker keeping one renderer; resumable through
``DIR/manifest.jsonl``; optionally checked against golden images.

Modules: :mod:`.jobs` (what to render, input hashes), :mod:`.worker` (one task, in a worker
process), :mod:`.check` (the golden-image comparison), :mod:`.manifest`, the engines
:mod:`.engine_local` and :mod:`.engine_dask`, and :mod:`.run` (the command).
"""
from __future__ import annotations

from .jobs import BadBatchInput
from .run import BatchOptions, run_batch

__all__ = ["BadBatchInput", "BatchOptions", "run_batch"]
