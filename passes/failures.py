"""One line about an exception, for reports: plugins that failed, renders that broke."""
from __future__ import annotations

import traceback

__all__ = ["describe"]


def describe(e: BaseException, *, prefer: str | None = None) -> str:
    """``Type: message (at file:line)`` on one line: a multi-line message (a GLSL compiler
    log, say) is joined with " / ", and the place is the deepest frame in the file
    ``prefer`` (e.g. a plugin's own module) when there is one, else the deepest frame; for a
    SyntaxError, the file and line of the code that does not parse."""
    if isinstance(e, SyntaxError) and e.filename:  # the code's place, not the compiler's
        lines = [ln.strip() for ln in str(e.msg).splitlines() if ln.strip()]
        return f"{type(e).__name__}: {' / '.join(lines)} (at {e.filename}:{e.lineno})"
    frames = traceback.extract_tb(e.__traceback__)
    mine = [f for f in frames if prefer is not None and f.filename == prefer] or frames[-1:]
    where = f" (at {mine[-1].filename}:{mine[-1].lineno})" if mine else ""
    lines = [ln.strip() for ln in str(e).splitlines() if ln.strip().strip("=")]
    return f"{type(e).__name__}: {' / '.join(lines)}{where}"
