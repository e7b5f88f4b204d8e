"""The engine's wing presets on the Design page: their names (:func:`wing_presets`),
which of them the page can show (:func:`preset_options`: each passes
:func:`app.designs.files.check_design` or says why not) and the page's starting design
(:data:`DEFAULT_PRESET`, :func:`default_design`)."""
from __future__ import annotations

import functools

import engine.design.presets
from app.designs.fields import DesignFileError
from app.designs.files import check_design

__all__ = ["DEFAULT_PRESET", "wing_presets", "preset_options", "default_design"]

DEFAULT_PRESET = "henson-tow-steered-wing"


def wing_presets() -> list[str]:
    """Names of the engine's wing design presets (sorted)."""
    out = []
    for name in engine.design.presets.design_names():
        try:
            if engine.design.presets.load_design(name).get("kind") == "wing":
                out.append(name)
        except (OSError, ValueError):
            continue
    return out


def preset_options() -> list[tuple[str, str | None]]:
    """``(name, reason)`` of every wing preset: ``reason`` is None when the page can show
    it, else why not (a preset using a feature the inputs lack, e.g. a cranked planform).
    The presets are files of the installed engine: checked once per process."""
    return list(_preset_options())


@functools.lru_cache(maxsize=1)
def _preset_options() -> tuple[tuple[str, str | None], ...]:
    out = []
    for name in wing_presets():
        try:
            check_design(engine.design.presets.load_design(name))
            out.append((name, None))
        except (DesignFileError, OSError, ValueError) as exc:
            out.append((name, str(exc)))
    return tuple(out)


def default_design() -> dict:
    """The page's starting design: the engine's tow-steered validation wing."""
    return engine.design.presets.load_design(DEFAULT_PRESET)
