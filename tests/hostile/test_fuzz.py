"""The fuzz test (issues 13 and 27): mutated bundled projects and arguments are either
rendered or refused cleanly (one line, exit 2, nothing written), never a traceback, a
warning, a changed project, another file's content, a FIFO or device output replaced, a
plugin that touched the readback's state left running, a moved working directory or an exit
of another kind. A seeded prefix of the mutation stream of :mod:`fuzz`, bounded to about a
minute; and a seeded pick of the exit family, each case in a process of its own."""
from __future__ import annotations

import random
from collections import Counter

import fuzz

CASES, BUDGET_S = 1000, 45.0


def test_mutated_projects_are_rendered_or_refused_cleanly(tmp_path):
    results = fuzz.run(CASES, seed=13, root=tmp_path, budget_s=BUDGET_S)
    kinds = Counter(r.kind for r in results)
    bugs = [f"case {r.case.index} {r.case.what} {r.case.args}: {r.detail}"
            for r in results if r.kind == "bug"]
    assert not bugs, "\n".join(bugs)
    assert len(results) >= 60, "the machine is too slow for a meaningful run"
    assert kinds["refused"] >= len(results) // 2 and kinds["rendered"] >= len(results) // 20


def test_the_mutation_stream_is_reproducible():
    a, b = fuzz.generate(7), fuzz.generate(7)
    assert (a.text, a.args, a.what) == (b.text, b.args, b.what)
    assert fuzz.generate(8).text != a.text


def test_the_exit_family_writes_the_image_or_says_why_not(tmp_path):
    names = random.Random(27).sample(sorted(fuzz.EXITS), 3)
    bugs = [f"{n}: {d}" for n, kind, d in fuzz.run_exit_cases(tmp_path, names) if kind == "bug"]
    assert not bugs, "\n".join(bugs)


def test_the_new_families_are_in_the_mutation_stream():
    cases = [fuzz.generate(i) for i in range(250)]  # (of the 1000 the test above may run)
    assert {c.args[-1] for c in cases if isinstance(c.args[-1], tuple)} == set(fuzz.SPECIAL)
    texts = " ".join(c.text for c in cases)
    assert all(f'"{name}"' in texts for name in ("rowlength", "packbuffer", "readfbo",
                                                  "deletefbo", "release", "chdir"))
    work = {w.split()[1] for c in cases for w in c.what if w.startswith("work ")}
    assert work == set(fuzz.WORK)
    args = " ".join(str(a) for c in cases for a in c.args)
    assert all(f"{name}=" in args for name in ("meshes", "views", "draws", "drawn_triangles",
                                               "transparent", "file_triangles"))
