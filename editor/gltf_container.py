"""The glTF containers: a GLB's header and chunks (:func:`split_glb`), and the bytes a
buffer's or an image's URI names (:func:`uri_bytes`: ``data:`` URIs sized before they are
decoded, files confined to a folder and read within a budget); :func:`glb_bytes` writes a GLB.
"""
from __future__ import annotations

import base64
import binascii
import json
import os
import struct
from urllib.parse import unquote

from planefx.passes.validate import At, InputError, show

from .inputs import InputFileError, mesh_path, read_bounded

__all__ = ["GltfError", "split_glb", "utf8", "uri_bytes", "glb_bytes"]

_GLB_MAGIC, _JSON_CHUNK, _BIN_CHUNK = 0x46546C67, 0x4E4F534A, 0x004E4942
_DATA_PREFIX = "data:"


class GltfError(InputError):
    """A glTF file refused: ``FILE: JSON_PATH: REASON`` (or ``FILE: REASON``)."""



def utf8(raw: bytes, file: str) -> str:
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        raise GltfError(file, None, f"not a glTF file (not UTF-8 JSON: byte {e.start}) and "
                                    f"not a GLB") from None


def split_glb(raw: bytes, file: str) -> tuple[str, bytes | None]:
    """The JSON text and the BIN chunk of a GLB (header and chunk lengths checked)."""
    if len(raw) < 20:
        raise GltfError(file, None, f"a GLB needs a 12-byte header and a JSON chunk, got "
                                    f"{len(raw)} bytes")
    magic, version, length = struct.unpack_from("<III", raw, 0)
    if version != 2:
        raise GltfError(file, None, f"GLB version {version} (planefx reads glTF 2.0)")
    if length != len(raw):
        raise GltfError(file, None, f"the GLB header says {length} bytes, the file has "
                                    f"{len(raw)}")
    chunks, at = [], 12
    while at < len(raw):
        if at + 8 > len(raw):
            raise GltfError(file, None, f"a GLB chunk header at byte {at} is cut off")
        size, ctype = struct.unpack_from("<II", raw, at)
        if at + 8 + size > len(raw):
            raise GltfError(file, None, f"the GLB chunk at byte {at} says {size} bytes, past "
                                        f"the end of the file")
        chunks.append((ctype, raw[at + 8:at + 8 + size]))
        at += 8 + size + (-size % 4)
    if not chunks or chunks[0][0] != _JSON_CHUNK:
        raise GltfError(file, None, "a GLB's first chunk must be JSON")
    binary = next((c for t, c in chunks[1:] if t == _BIN_CHUNK), None)
    return utf8(chunks[0][1], file), binary


def uri_bytes(doc, a: At, uri, budget: str) -> bytes:
    """The bytes a ``data:`` URI or a relative file URI names, sized within ``budget`` of
    ``doc.limits`` before they are decoded or read; files resolve against ``doc.folder`` and
    are confined to ``doc.confine``. ``a`` is where errors point."""
    if not isinstance(uri, str) or not uri:
        a.fail(f"must be a URI (a data: URI or a relative file name), got {show(uri)}")
    limit = getattr(doc.limits, budget)
    if uri.startswith(_DATA_PREFIX):
        head, comma, payload = uri.partition(",")
        if not comma or not head.endswith(";base64"):
            a.fail("a data: URI must be base64 (data:...;base64,...)")
        if len(payload) // 4 * 3 > limit:
            a.fail(doc.limits.over(budget, f"a data: URI of about {len(payload) // 4 * 3} "
                                           f"bytes"))
        try:
            return base64.b64decode(payload, validate=True)
        except (binascii.Error, ValueError):
            a.fail("the data: URI is not valid base64")
    name = unquote(uri)
    if "://" in name or name.startswith("/"):
        a.fail(f"{show(uri)} is not a relative file name (only files beside the glTF are read)")
    try:
        written = os.path.relpath(os.path.join(doc.folder, name), doc.confine)
        return read_bounded(mesh_path(written, doc.confine), budget, doc.limits)
    except InputFileError as e:
        a.fail(f"{show(uri)} {e.reason}" if e.reason.startswith("is outside")
               else f"{show(uri)}: {e.reason}")


def glb_bytes(document: dict, binary: bytes) -> bytes:
    """A GLB of the JSON ``document`` and the BIN chunk ``binary`` (both padded to 4)."""
    text = json.dumps(document, separators=(",", ":"), allow_nan=False).encode()
    text += b" " * (-len(text) % 4)
    binary = binary + b"\0" * (-len(binary) % 4)
    chunks = struct.pack("<II", len(text), _JSON_CHUNK) + text
    if binary:
        chunks += struct.pack("<II", len(binary), _BIN_CHUNK) + binary
    return struct.pack("<III", _GLB_MAGIC, 2, 12 + len(chunks)) + chunks
