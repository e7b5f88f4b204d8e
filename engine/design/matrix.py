"""Trade-matrix files: the shipped presets (``engine/design/presets/trades``) by name,
or a JSON file by path.  The matrix format is described in `engine.sizing.trade`,
which turns each case into sizing options and runs it.
"""
from __future__ import annotations

from pathlib import Path

from .fields import SpecError
from .files import read_json

PRESET_DIR = Path(__file__).resolve().parent / "presets" / "trades"


def trade_names() -> list[str]:
    """Names of the shipped trade-matrix presets (sorted)."""
    return sorted(p.stem for p in PRESET_DIR.glob("*.json"))


def load_matrix(name_or_path) -> dict:
    """The raw matrix dict of a preset name or a JSON file path."""
    p = Path(name_or_path)
    if not p.suffix and (PRESET_DIR / f"{name_or_path}.json").is_file():
        p = PRESET_DIR / f"{name_or_path}.json"
    if not p.is_file():
        raise SpecError("matrix", str(name_or_path), f"a matrix file or one of the presets {', '.join(trade_names())}")
    return read_json(p)
