"""Batch throughput: ``planefx batch`` with 1 and 2 local workers against a shell loop of
``planefx render``, on the bundled projects x COPIES, in one run; and the per-project fixed
cost (GL context, shader compilation) that keeping a worker's renderer saves.

Throughput: the copies are split into blocks; each block is rendered by the three variants
in an order rotated from block to block (machine-load drift hits all alike), each variant
into a fresh folder (nothing is resumed); projects/s is all projects over each variant's
summed wall time, process start-up, pool start-up and PNG writing included. The shell loop
is ``for f in DIR/*.json; do planefx render "$f" -o OUT/NAME.png; done`` run by bash.

Per project: a loop iteration's share of the loop's time against the batch workers' own
``wall_ms`` (load, render, write) from the manifests, for each worker's first project (its
renderer made then: context, compilation) and for the others (renderer kept).

Fixed cost, in this process at the projects' own size: per bundled project, rounds of
"fresh" (a new :class:`planefx.Renderer`: context, compile, load, render, release) and "warm"
(render it again on a renderer that already rendered it), alternating which goes first. The
difference of medians is what a project costs without reuse on top of its frame. A script,
not a test (timing):

    PYTHONPATH=. .venv/bin/python benchmarks/bench_batch.py [--copies 20] [--blocks 4]
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import planefx  # noqa: E402
from planefx.bundled import projects_dir  # noqa: E402

PLANEFX = [sys.executable, "-m", "planefx"]
LOOP = 'for f in "$1"/*.json; do "${@:3}" render "$f" -o "$2/$(basename "$f" .json).png" ' \
       '>/dev/null || exit 1; done'


def make_blocks(work: Path, copies: int, blocks: int) -> list[Path]:
    """``blocks`` folders holding the bundled projects x ``copies`` between them."""
    bundled = sorted(projects_dir().glob("*.json"))
    folders = [work / f"block{b}" for b in range(blocks)]
    for k in range(copies):
        folder = folders[k % blocks]
        folder.mkdir(exist_ok=True)
        for p in bundled:
            shutil.copy(p, folder / f"{p.stem}_{k:02d}.json")
    return folders


def variants(env) -> dict:
    def loop(src: Path, out: Path):
        subprocess.run(["bash", "-c", LOOP, "loop", src, out, *PLANEFX], check=True, env=env)

    def batch(workers: int):
        def run(src: Path, out: Path):
            subprocess.run([*PLANEFX, "batch", src, "--out", out, "--workers", str(workers)],
                           check=True, env=env, stdout=subprocess.DEVNULL)
        return run
    return {"shell loop of planefx render": loop, "planefx batch --workers 1": batch(1),
            "planefx batch --workers 2": batch(2)}


def throughput(work: Path, copies: int, blocks: int) -> tuple[int, dict, dict]:
    """(projects, projects/s per variant, the batch workers' wall_ms per project:
    ``{"first": [...], "kept": [...]}``, a worker's first project and the others)."""
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    folders = make_blocks(work, copies, blocks)
    runs = variants(env)
    names = list(runs)
    spent = {n: 0.0 for n in names}
    walls: dict[str, list[float]] = {"first": [], "kept": []}
    for b, src in enumerate(folders):
        order = names[b % len(names):] + names[:b % len(names)]
        for n in order:
            out = work / f"out{b}_{names.index(n)}"
            out.mkdir()
            t0 = time.perf_counter()
            runs[n](src, out)
            spent[n] += time.perf_counter() - t0
            print(f"  block {b}: {n}: {time.perf_counter() - t0:.1f} s", file=sys.stderr)
            manifest = out / "manifest.jsonl"
            for line in manifest.read_text().splitlines() if manifest.exists() else []:
                doc = json.loads(line)
                walls["kept" if doc["warm"] else "first"].append(doc["wall_ms"])
    total = sum(len(list(f.glob("*.json"))) for f in folders)
    return total, {n: total / spent[n] for n in names}, walls


def fixed_cost(rounds: int) -> list[tuple[str, float, float, float]]:
    """(project, context ms, first render ms, kept-renderer render ms): medians over
    ``rounds`` of: make a renderer, render the project, render it again, release (one
    renderer alive at a time: the passes draw on the thread's current context)."""
    out = []
    for p in sorted(projects_dir().glob("*.json")):
        make, first, again = [], [], []
        for _ in range(rounds):
            t0 = time.perf_counter()
            r = planefx.Renderer()
            t1 = time.perf_counter()
            r.render(p)
            t2 = time.perf_counter()
            r.render(p)
            t3 = time.perf_counter()
            r.release()
            make.append((t1 - t0) * 1e3)
            first.append((t2 - t1) * 1e3)
            again.append((t3 - t2) * 1e3)
        out.append((p.stem, *map(statistics.median, (make, first, again))))
    return out


def uptime() -> str:
    """How busy the (shared) machine is: ``uptime``'s load averages."""
    return subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--copies", type=int, default=20)
    ap.add_argument("--blocks", type=int, default=4)
    ap.add_argument("--rounds", type=int, default=7, help="fixed cost: rounds per project")
    args = ap.parse_args(argv)
    print(f"uptime before: {uptime()}")
    with tempfile.TemporaryDirectory(prefix="bench_batch_") as tmp:
        n, rates, walls = throughput(Path(tmp), args.copies, args.blocks)
    print(f"uptime after throughput: {uptime()}")
    base = rates["shell loop of planefx render"]
    print(f"\nthroughput, {n} projects (bundled x {args.copies}), {args.blocks} rotated blocks:")
    print("| variant | projects/s | vs shell loop |\n|---|---|---|")
    for name, rate in rates.items():
        print(f"| {name} | {rate:.2f} | {rate / base:.2f}x |")
    print("\nper project, wall time (ms):")
    print("| | median ms | projects |\n|---|---|---|")
    print(f"| `planefx render` in the shell loop (process, context, compile, frame, PNG) "
          f"| {1e3 / base:.0f} | {n} |")
    for key, what in (("first", "a batch worker's first project (imports, context, compile)"),
                      ("kept", "a batch worker's other projects (renderer kept)")):
        print(f"| {what} | {statistics.median(walls[key]):.0f} | {len(walls[key])} |")
    costs = fixed_cost(args.rounds)
    print(f"\nper-project cost in one process, median of {args.rounds} rounds (ms):")
    print("| project | make renderer (context) | first render (compile, load, frame) "
          "| kept renderer's render (load, frame) | fixed cost without reuse |")
    print("|---|---|---|---|---|")
    for name, make, first, again in costs:
        fixed = make + first - again
        print(f"| {name} | {make:.0f} | {first:.0f} | {again:.0f} | {fixed:.0f} |")
    fixed = statistics.median(m + f - a for _, m, f, a in costs)
    print(f"| median | | | | {fixed:.0f} |")
    print(f"uptime after: {uptime()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
