"""``planefx bench``: run time against error (see :mod:`.run` and docs/bench.md)."""
