"""JSON paths for error messages, as SPEC writes them: ``$.objects[1].mesh.radius``."""
from __future__ import annotations

import json
import re

_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


def child(path: str, key: str | int) -> str:
    """The path of ``key`` (an array index or an object key) below ``path``; keys that are not
    identifiers are quoted: ``$["my key"]``."""
    if isinstance(key, int):
        return f"{path}[{key}]"
    return f"{path}.{key}" if _IDENT.match(key) else f"{path}[{json.dumps(key)}]"
