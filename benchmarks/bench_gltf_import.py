"""glTF import speed and memory, measured: a scene of 200 nodes and 1,000,000 triangles (200
distinct indexed grid meshes of 5,000 triangles, each node with its own transform) must import
in under 10 s (read, checked, flattened, every mesh written into ``meshes/``) and stay under the
memory budget (about a gigabyte: docs/limits.md). The import runs in a fresh process, whose
peak resident set (``ru_maxrss``, the interpreter and numpy included) is the memory figure;
then the project is loaded back (every mesh file read and checked) and timed too. A script, not a test (timing):

    PYTHONPATH=. .venv/bin/python benchmarks/bench_gltf_import.py [--nodes N] [--triangles T]

Exit code 0 when the import takes under 10 s and its peak stays under 1 GiB, 1 otherwise.
"""
from __future__ import annotations

import argparse
import resource
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from planefx.editor.gltf_import import import_gltf  # noqa: E402
from planefx.editor.gltf_write import GlbBuilder  # noqa: E402
from planefx.editor.project import load_project  # noqa: E402

SECONDS, PEAK_BYTES = 10.0, 1 << 30


def grid(n: int, seed: int):
    """An indexed (n x n) quad grid, 2 n² triangles, as (positions, normals, uvs, indices)."""
    rng = np.random.default_rng(seed)
    u, v = np.meshgrid(np.linspace(0, 1, n + 1), np.linspace(0, 1, n + 1))
    h = 0.05 * rng.standard_normal(u.shape)
    p = np.stack([u.ravel(), h.ravel(), v.ravel()], axis=1)
    normals = np.tile([0.0, 1.0, 0.0], (len(p), 1))
    uvs = np.stack([u.ravel(), v.ravel()], axis=1)
    i = np.arange(n)[:, None] * (n + 1) + np.arange(n)[None, :]
    a, b, c, d = i, i + 1, i + n + 1, i + n + 2
    idx = np.stack([a, c, b, b, c, d], axis=-1).reshape(-1)
    return p, normals, uvs, idx.astype(np.uint32)


def scene(nodes: int, triangles: int) -> bytes:
    b = GlbBuilder()
    n = max(1, int(round((triangles / nodes / 2) ** 0.5)))
    for k in range(nodes):
        p, nrm, uv, idx = grid(n, k)
        view = b.view(idx.tobytes(), 34963)
        ia = b.add("accessors", {"bufferView": view, "componentType": 5125, "count": len(idx),
                                 "type": "SCALAR"})
        attrs = {"POSITION": b.floats(p, bounds=True), "NORMAL": b.floats(nrm),
                 "TEXCOORD_0": b.floats(uv)}
        mesh = b.add("meshes", {"primitives": [{"attributes": attrs, "indices": ia}]})
        b.add("nodes", {"name": f"tile{k}", "mesh": mesh,
                        "translation": [k % 20 * 1.1, 0.0, k // 20 * 1.1],
                        "rotation": [0.0, np.sin(k / 10), 0.0, np.cos(k / 10)]})
    b.add("scenes", {"nodes": list(range(nodes))})
    b.doc["scene"] = 0
    return b.glb(), nodes * 2 * n * n


def _import(src: str, project: str, queue) -> None:
    """In a fresh process: import, write, and report (seconds, peak resident bytes)."""
    t0 = time.perf_counter()
    out = import_gltf(Path(src), Path(project))
    out.write()
    seconds = time.perf_counter() - t0
    queue.put((seconds, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024))


def main(argv=None) -> int:
    import multiprocessing as mp
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--nodes", type=int, default=200)
    ap.add_argument("--triangles", type=int, default=1_000_000)
    args = ap.parse_args(argv)
    data, tris = scene(args.nodes, args.triangles)
    with tempfile.TemporaryDirectory() as tmp:
        src = Path(tmp) / "big.glb"
        src.write_bytes(data)
        size = len(data)
        del data
        ctx = mp.get_context("spawn")
        queue = ctx.Queue()
        child = ctx.Process(target=_import, args=(str(src), str(Path(tmp) / "big.json"), queue))
        child.start()
        seconds, peak = queue.get()
        child.join()
        t1 = time.perf_counter()
        project = load_project(Path(tmp) / "big.json")
        load_s = time.perf_counter() - t1
    print(f"{args.nodes} nodes, {tris} triangles ({size} bytes of GLB)")
    print(f"  import {seconds:.2f} s (limit {SECONDS:g} s, ratio {seconds / SECONDS:.2f}), "
          f"peak resident {peak / 2**20:.0f} MiB for the whole importing process (limit "
          f"{PEAK_BYTES / 2**20:.0f} MiB)")
    print(f"  load the project back: {load_s:.2f} s, {len(project.objects)} objects")
    return 0 if seconds < SECONDS and peak < PEAK_BYTES else 1


if __name__ == "__main__":
    sys.exit(main())
