"""Mutated manifests (issue 27's batch family): whatever a manifest's lines hold, loading it
drops what is not sound (counted), nothing kept can make a later write fail, and a line
rewritten reads back whole. Seeded; no rendering (a real run over bad lines is in
``test_batch_bounds.py``)."""
from __future__ import annotations

import json
import random

from planefx.batch.manifest import HEADER_KEY, Manifest

LINE = {"project": "in/a.json", "output": "a.png", "input_sha256": "ab" * 32,
        "output_sha256": "cd" * 32, "frame_ms": 12.5, "passes": [{"name": "opaque",
        "ran": True, "ms": 1.0, "reason": None}], "problems": [], "error": None,
        "worker": "host:1", "attempts": 1, "options": {"size": None, "samples": 0,
                                                       "disable": []}}
ODD = ["NaN", "-Infinity", "Infinity", "1e999", "-1e999", "9" * 5000, "[" * 3000 + "]" * 3000,
       "{" * 50 + "}" * 50, '"\\ud800"', "null", "[]", "{}", '"' + "x" * 100 + '"', "1e-400"]


def _mutate(rng: random.Random, text: str) -> str:
    kind = rng.randrange(6)
    if kind == 0:  # a value replaced by something odd
        key = rng.choice(list(LINE))
        return text.replace(f'"{key}": ', f'"{key}": {rng.choice(ODD)}, "_{key}": ', 1)
    if kind == 1:  # cut
        return text[:rng.randrange(len(text))]
    if kind == 2:  # bytes flipped
        i = rng.randrange(len(text))
        return text[:i] + rng.choice('\x00\r\x0b{}[]",:\\\u2028') + text[i + 1:]
    if kind == 3:  # a key given twice, the second odd
        return text[:-1] + f', "output": {rng.choice(ODD)}}}'
    if kind == 4:
        return rng.choice(ODD)
    return json.dumps({HEADER_KEY: {"version": rng.choice(ODD)}})[:rng.randrange(10, 40)]


def test_mutated_manifests_load_and_rewrite_cleanly(tmp_path):
    rng = random.Random(27)
    for case in range(300):
        folder = tmp_path / f"c{case}"
        folder.mkdir()
        lines = []
        for i in range(rng.randrange(1, 6)):
            text = json.dumps(dict(LINE, output=f"p{i}.png"))
            lines.append(_mutate(rng, text) if rng.random() < 0.7 else text)
        (folder / "manifest.jsonl").write_bytes("\n".join(lines).encode("utf-8", "replace"))
        m = Manifest.load(folder)
        assert len(m.lines) + m.dropped <= len(lines) + sum(t.count("\r") + t.count("\x0b") +
                                                            t.count("\u2028") for t in lines)
        for output in list(m.lines):
            m.is_current(output, "ab" * 32, LINE["options"], 1 << 20)
        m.header = {"version": "x"}
        m.record(dict(LINE, output="new.png"))  # every kept line is written back
        again = Manifest.load(folder)
        assert again.dropped == 0, (case, lines)
        assert again.lines == m.lines
