"""What a mesh file promises, checked against what it holds and against the budgets before
trimesh reads it (SPEC "Limits and trust"): trimesh allocates by the counts a header states,
and fills what the body lacks silently.

- PLY: the header's element counts (``element vertex N``, ``element face M``) against the
  body: an ASCII body must have a line per element, a binary one at least the bytes of its
  fixed-size properties and list counts; a file that promises more is refused as truncated.
  Then ``face`` counts within ``mesh_triangles`` and ``file_triangles`` (a face is at least
  one triangle); so are the other formats' counts below.
- OFF: the counts line against the non-empty lines after it, then the faces against the
  budget.
- OBJ: its ``f`` lines (each at least one triangle) within ``mesh_triangles``.
- STL: a binary file's triangle count (bytes 80..84) within ``mesh_triangles``; an ASCII
  file's ``endfacet`` count likewise (a binary file of the wrong length is trimesh's to
  refuse).

Every count is made on the bytes with ``bytes.count`` and slicing: nothing in proportion to
what the header claims is allocated. :func:`mesh_file_problem` returns the words of the
refusal, or None.
"""
from __future__ import annotations

import re

from planefx.passes.limits import Limits

__all__ = ["mesh_file_problem"]

#: bytes of each PLY scalar type
_PLY_SIZES = {"char": 1, "int8": 1, "uchar": 1, "uint8": 1, "short": 2, "int16": 2,
              "ushort": 2, "uint16": 2, "int": 4, "int32": 4, "uint": 4, "uint32": 4,
              "float": 4, "float32": 4, "double": 8, "float64": 8}
#: the longest header read (a real one is a few hundred bytes)
_MAX_HEADER = 1 << 16
#: the line breaks of :meth:`str.splitlines` (how trimesh cuts an ASCII body into lines)
_BREAKS = (b"\n", b"\r", b"\x0b", b"\x0c", b"\x1c", b"\x1d", b"\x1e", b"\xc2\x85",
           b"\xe2\x80\xa8", b"\xe2\x80\xa9")


def _lines_at_most(body: bytes) -> int:
    """An upper bound on the lines :meth:`str.splitlines` makes of ``body``."""
    return sum(body.count(b) for b in _BREAKS) + 1


def _faces(limits: Limits, n: int, what: str = "faces (at least one triangle each)"
           ) -> str | None:
    for budget in ("mesh_triangles", "file_triangles"):
        if n > getattr(limits, budget):
            return limits.over(budget, f"has {n} {what}")
    return None


def _ply(data: bytes, limits: Limits) -> str | None:
    end = data.find(b"end_header", 0, _MAX_HEADER)
    if not data.startswith(b"ply") or end < 0:
        return None  # not a PLY header we can read: trimesh refuses it
    nl = data.find(b"\n", end)
    body = data[nl + 1:] if nl >= 0 else b""
    elements: list[list] = []  # [name, count, fixed bytes per element]
    binary = False
    for raw in data[:end].decode("latin-1").splitlines():
        words = raw.split()
        if not words:
            continue
        if words[0] == "format" and len(words) > 1:
            binary = words[1].startswith("binary")
        elif words[0] == "element" and len(words) == 3:
            if not words[2].isdigit():
                return None
            elements.append([words[1], int(words[2]), 0])
        elif words[0] == "property" and elements:
            size = _PLY_SIZES.get(words[2] if words[1:2] == ["list"] and len(words) > 2
                                  else words[1] if len(words) > 1 else "")
            if size is None:
                return None  # a type trimesh does not know: its refusal
            elements[-1][2] += size  # a list: its count (at least zero items follow)
    promised = ", ".join(f"{n} {name}" for name, n, _ in elements)
    if binary:
        need = sum(n * size for _, n, size in elements)
        if len(body) < need:
            return (f"is truncated: its header promises {promised} (at least {need} bytes), "
                    f"{len(body)} bytes follow it")
    else:
        need, have = sum(n for _, n, _ in elements if n), _lines_at_most(body)
        if need > have:
            return (f"is truncated: its header promises {promised} (a line each), at most "
                    f"{have} lines follow it")
    return _faces(limits, sum(n for name, n, _ in elements if name == "face"))


_OFF_COUNTS = re.compile(rb"\A\s*C?OFF\s+(\d+)\s+(\d+)")


def _off(data: bytes, limits: Limits) -> str | None:
    m = _OFF_COUNTS.match(data[:_MAX_HEADER])
    if m is None:
        return None
    nv, nf = int(m.group(1)), int(m.group(2))
    have = _lines_at_most(data[m.end():])
    if nv + nf > have:
        return (f"is truncated: its header promises {nv} vertices and {nf} faces (a line "
                f"each), at most {have} lines follow it")
    return _faces(limits, nf)


def _obj(data: bytes, limits: Limits) -> str | None:
    n = data.count(b"\nf ") + data.count(b"\nf\t") + data.startswith((b"f ", b"f\t"))
    return _faces(limits, n)


def _stl(data: bytes, limits: Limits) -> str | None:
    if data[:5].lower() == b"solid" and b"endfacet" in data[:_MAX_HEADER]:
        return _faces(limits, data.count(b"endfacet"), "facets")
    if len(data) >= 84:
        return _faces(limits, int.from_bytes(data[80:84], "little"), "triangles")
    return None


_CHECKS = {"ply": _ply, "off": _off, "obj": _obj, "stl": _stl}


def mesh_file_problem(data: bytes, fmt: str, limits: Limits) -> str | None:
    """Why the bytes ``data`` of a mesh file of format ``fmt`` are refused before trimesh
    reads them (a header promising more than the file holds, a count over the
    ``mesh_triangles`` budget of ``limits``), or None."""
    check = _CHECKS.get(fmt)
    return None if check is None else check(data, limits)
