"""GLSL programs from ``.glsl`` files, with compile errors at the file's own lines.

:func:`load_program` compiles one source holding both stages behind ``VERTEX_SHADER`` /
``FRAGMENT_SHADER`` defines (cf. moderngl-window's single-file programs); it prepends a
``#version`` and the defines, then a ``#line`` directive, so the compiler counts the source's
own lines again. A :class:`GlslSource` (a ``str``) remembers which file and line each of its
lines came from, also when sources are concatenated (``"#define main lit_main\\n" + LIT +
glsl_file(peel)``), so a compile error names the ``.glsl`` file and its line:
``/.../fog.glsl:27:12: error: `nope' undeclared (fragment stage)`` (:class:`GlslError`).

``#line N`` makes the next line N from GLSL 3.30 on, N + 1 before (checked on Mesa).
"""
from __future__ import annotations

import re
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import moderngl

__all__ = ["GlslSource", "GlslError", "glsl_file", "load_program", "compile_program"]

DEFAULT_VERSION = "#version 330 core"
#: a diagnostic of Mesa ("0:12(5): error: ...") or of NVIDIA-style drivers ("0(12) : error ...")
_DIAGNOSTIC = (re.compile(r"^\s*\d+:(\d+)\((\d+)\):\s*(.*)$"),
               re.compile(r"^\s*\d+\((\d+)\)\s*:\s*()(.*)$"))


class GlslSource(str):
    """GLSL text that knows, per line, the ``(file, line)`` it came from; ``+`` with another
    source or a plain ``str`` (whose lines come from ``"<string>"``) keeps that."""

    origins: tuple[tuple[str, int], ...]

    def __new__(cls, text: str, origins=None, *, name: str = "<string>"):
        s = super().__new__(cls, text)
        n = text.count("\n") + 1
        s.origins = tuple(origins) if origins is not None else tuple(
            (name, i + 1) for i in range(n))
        if len(s.origins) != n:
            raise ValueError(f"{len(s.origins)} origins for {n} lines")
        return s

    @staticmethod
    def of(text: str) -> "GlslSource":
        return text if isinstance(text, GlslSource) else GlslSource(text)

    def __add__(self, other: str) -> "GlslSource":
        if not isinstance(other, str):
            return NotImplemented
        b = GlslSource.of(other)
        # the last line of self and the first of other become one line
        joined = self.origins[-1] if self.rpartition("\n")[2] else b.origins[0]
        return GlslSource(str.__add__(self, b), (*self.origins[:-1], joined, *b.origins[1:]))

    def __radd__(self, other: str) -> "GlslSource":
        if not isinstance(other, str):
            return NotImplemented
        return GlslSource.of(other) + self

    def origin(self, index: int) -> tuple[str, int] | None:
        """``(file, line)`` of 0-based line ``index``, None outside the text."""
        return self.origins[index] if 0 <= index < len(self.origins) else None

    @property
    def files(self) -> list[str]:
        """The files the text comes from, in order of appearance."""
        return list(dict.fromkeys(name for name, _ in self.origins))


def glsl_file(path: str | Path) -> GlslSource:
    """The text of ``path`` as a :class:`GlslSource` naming it."""
    path = Path(path)
    return GlslSource(path.read_text(), name=str(path))


class GlslError(RuntimeError):
    """A program did not compile or link; each line of the message is one diagnostic,
    ``FILE:LINE:COLUMN: message (STAGE stage)``, or ``FILE: link error: message``."""


def _split(source: GlslSource) -> tuple[str, str, int]:
    """``(version line, body, index of the body's first line in source)``."""
    if source.startswith("#version"):
        head, _, body = source.partition("\n")
        return head, body, 1
    return DEFAULT_VERSION, str(source), 0


def _line_directive(version: str) -> str:
    """The ``#line`` making the next line 1 (GLSL < 3.30 counts from N + 1)."""
    m = re.match(r"#version\s+(\d+)", version)
    return "#line 1" if m is None or int(m.group(1)) >= 330 else "#line 0"


def _stage(source: GlslSource, define: str, extra: str) -> tuple[str, int]:
    """The text of one stage and the index in ``source`` of the line the compiler calls 1."""
    version, body, start = _split(source)
    return f"{version}\n#define {define}\n{extra}{_line_directive(version)}\n{body}", start


def compile_program(ctx: "moderngl.Context", vertex: str, fragment: str) -> "moderngl.Program":
    """A program from a vertex and a fragment stage, each a whole source (its own
    ``#version``, or 3.30 core): :class:`GlslError` at the sources' own lines."""
    vs, fs = GlslSource.of(vertex), GlslSource.of(fragment)
    v_text, v_start = _stage(vs, "VERTEX_SHADER", "")
    f_text, f_start = _stage(fs, "FRAGMENT_SHADER", "")
    return _program(ctx, (v_text, vs, v_start), (f_text, fs, f_start))


def load_program(ctx: "moderngl.Context", source: str, *, defines: tuple[str, ...] = (),
                 fragment_defines: tuple[str, ...] = ()) -> "moderngl.Program":
    """A program from one source holding both stages behind VERTEX_SHADER / FRAGMENT_SHADER
    defines; ``defines`` are defined in both stages, ``fragment_defines`` in the fragment
    stage only. A compile error is a :class:`GlslError` at the source's own lines (its files'
    when ``source`` is a :class:`GlslSource`)."""
    src = GlslSource.of(source)
    both = "".join(f"#define {d}\n" for d in defines)
    extra = "".join(f"#define {d}\n" for d in fragment_defines)
    v_text, start = _stage(src, "VERTEX_SHADER", both)
    f_text, _ = _stage(src, "FRAGMENT_SHADER", both + extra)
    return _program(ctx, (v_text, src, start), (f_text, src, start))


def _program(ctx, vertex, fragment):
    import moderngl
    try:
        return ctx.program(vertex_shader=vertex[0], fragment_shader=fragment[0])
    except moderngl.Error as e:
        raise GlslError(explain(str(e), vertex=vertex[1:], fragment=fragment[1:])) from None


def explain(log: str, *, vertex: tuple[GlslSource, int], fragment: tuple[GlslSource, int]) -> str:
    """moderngl's compiler ``log`` with each diagnostic moved to its source's file and line:
    ``vertex`` / ``fragment`` are ``(source, index of the line the compiler calls 1)``."""
    stage, out = None, []
    for raw in log.splitlines():
        line = raw.strip()
        low = line.lower()
        if not line or set(line) == {"="} or low.startswith(("glsl compiler failed",
                                                             "glsl linker failed")):
            continue
        if low in ("vertex_shader", "fragment_shader"):
            stage = low.partition("_")[0]
            continue
        if low == "program":
            stage = "link"
            continue
        if stage in ("vertex", "fragment"):
            src, start = vertex if stage == "vertex" else fragment
            for pattern in _DIAGNOSTIC:
                m = pattern.match(line)
                if m is not None:
                    where = src.origin(int(m.group(1)) - 1 + start)
                    if where is not None:
                        col = f":{m.group(2)}" if m.group(2) else ""
                        line = f"{where[0]}:{where[1]}{col}: {m.group(3)}"
                    break
            out.append(f"{line} ({stage} stage)")
        else:
            files = ", ".join(dict.fromkeys((*vertex[0].files, *fragment[0].files)))
            out.append(f"{files}: link error: {line}")
    return "\n".join(out) or log.strip()
