"""Outside designs on the Design page: the gate every design from outside passes, the
shareable link, uploaded files and saved file names.

* :func:`check_design` — an outside design (preset, upload, link) -> ``(design, values,
  template)``: a simple-planform wing the page can show exactly, valid for the engine;
* :func:`encode_design` / :func:`decode_design` — the shareable link's ``?d=`` token:
  URL-safe base64 (no padding) of the zlib-compressed canonical JSON
  (:func:`canonical_text`: compact, key-sorted) of the design; at most
  :data:`MAX_TOKEN_CHARS` characters, decompressing to at most :data:`MAX_JSON_BYTES`
  bytes;
* :func:`read_design_file` — an uploaded file (``dcc.Upload`` contents) -> design dict;
* :func:`design_filename` — the file name a design is saved under.

Errors are :class:`app.designs.fields.DesignFileError` with a message for the user.
"""
from __future__ import annotations

import base64
import binascii
import json
import re
import zlib
from typing import Any, Mapping

import engine.design
import engine.design.files
from app.designs.builder import build_design
from app.designs.fields import DesignFileError, FormError
from app.designs.form_values import values_from_design
from engine.design import SpecError

__all__ = [
    "MAX_TOKEN_CHARS", "MAX_JSON_BYTES", "check_design", "canonical_text", "encode_design",
    "decode_design", "read_design_file", "design_filename",
]

#: the longest ``?d=`` token and decompressed JSON accepted (a design is ~1-3 kB)
MAX_TOKEN_CHARS = 20_000
MAX_JSON_BYTES = 1_000_000


def check_design(design: Any) -> tuple[dict, dict, dict]:
    """``(design, values, template)`` of an outside design (preset, upload, link).

    The returned design is the one the page builds from the values (equal to the input
    up to the rounding of the percentages; kept skins exactly as given).  Raises :class:`DesignFileError` with a
    message for the user (invalid for the engine, or not representable by the page,
    or outside the page's bounds).
    """
    try:
        values, template = values_from_design(design)
    except SpecError as exc:
        raise DesignFileError(f"invalid design: {exc}") from None
    except (KeyError, TypeError, ValueError) as exc:
        if isinstance(exc, DesignFileError):
            raise
        raise DesignFileError(f"cannot read the design: {exc}") from None
    try:
        built = build_design(values, template)
    except FormError as exc:
        raise DesignFileError(f"outside the page's ranges: {exc}") from None
    try:
        engine.design.from_dict(built)
    except SpecError as exc:
        raise DesignFileError(f"invalid design: {exc}") from None
    return built, values, template


def canonical_text(design: Mapping) -> str:
    """Compact, key-sorted JSON of a design dict (deterministic: the link's payload)."""
    return json.dumps(design, sort_keys=True, separators=(",", ":"), allow_nan=False,
                      ensure_ascii=False)


def encode_design(design: Mapping) -> str:
    """The ``?d=`` token of a design: urlsafe base64 (no padding) of zlib(canonical JSON)."""
    raw = zlib.compress(canonical_text(design).encode("utf-8"), 9)
    return base64.urlsafe_b64encode(raw).decode("ascii").rstrip("=")


def decode_design(token: Any) -> dict:
    """The design dict of a ``?d=`` token; DesignFileError if it is damaged."""
    if not isinstance(token, str) or not token.strip():
        raise DesignFileError("the link carries no design (empty d=)")
    token = token.strip()
    if len(token) > MAX_TOKEN_CHARS:
        raise DesignFileError(f"the link's design is too long ({len(token)} characters)")
    if not re.fullmatch(r"[A-Za-z0-9_-]+={0,2}", token):
        raise DesignFileError("the link's design is damaged (characters outside URL-safe base64)")
    try:
        raw = base64.urlsafe_b64decode(token.rstrip("=") + "=" * (-len(token.rstrip("=")) % 4))
    except (binascii.Error, ValueError):
        raise DesignFileError("the link's design is damaged (not base64)") from None
    try:
        z = zlib.decompressobj()
        text = z.decompress(raw, MAX_JSON_BYTES)
        if z.unconsumed_tail:
            raise DesignFileError("the link's design is too large")
        if not z.eof:
            raise DesignFileError("the link's design is damaged (truncated)")
    except zlib.error:
        raise DesignFileError("the link's design is damaged (not a compressed design; was the "
                              "link cut short?)") from None
    try:
        design = engine.design.files.parse_json(text.decode("utf-8"), "the link's design")
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise DesignFileError(f"the link's design is not valid JSON: {exc}") from None
    except SpecError as exc:
        raise DesignFileError(f"the link's design: {exc}") from None
    if not isinstance(design, dict):
        raise DesignFileError("the link's design is not a JSON object")
    return design


def read_design_file(contents: Any, filename: str | None = None) -> dict:
    """The design dict of an uploaded file: ``dcc.Upload`` contents (a data URL), text
    or bytes.  DesignFileError naming the line and column of bad JSON."""
    label = filename or "the file"
    if contents is None:
        raise DesignFileError(f"{label}: no contents")
    data: bytes
    if isinstance(contents, bytes):
        data = contents
    elif isinstance(contents, str) and contents.startswith("data:"):
        head, _, payload = contents.partition(",")
        try:
            data = base64.b64decode(payload, validate=False) if ";base64" in head else payload.encode()
        except (binascii.Error, ValueError):
            raise DesignFileError(f"{label}: could not decode the upload") from None
    else:
        data = str(contents).encode("utf-8")
    if len(data) > MAX_JSON_BYTES:
        raise DesignFileError(f"{label}: {len(data)} bytes is too large for a design file")
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise DesignFileError(f"{label}: not a text file (a design file is UTF-8 JSON)") from None
    try:
        design = engine.design.files.parse_json(text, label)
    except json.JSONDecodeError as exc:
        raise DesignFileError(f"{label} is not valid JSON: {exc.msg} at line {exc.lineno}, "
                              f"column {exc.colno}") from None
    except SpecError as exc:
        raise DesignFileError(str(exc)) from None
    if not isinstance(design, dict):
        raise DesignFileError(f"{label}: a design file is a JSON object, got "
                              f"{type(design).__name__}")
    return design


def design_filename(design: Mapping) -> str:
    """A file name for a design: its name with unsafe characters replaced, ``.json``."""
    name = str(design.get("name") or "wing")
    stem = re.sub(r"[^A-Za-z0-9._-]+", "-", name).strip("-._")[:80] or "wing"
    return f"{stem}.json"
