"""The fuzz test (issue 13): mutated bundled projects and arguments are either rendered or
refused cleanly (one line, exit 2, nothing written), never a traceback, a warning, a changed
project, another file's content or an exit of another kind. A seeded prefix of the mutation
stream of :mod:`fuzz`, bounded to about a minute."""
from __future__ import annotations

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
