"""The design page's inputs <-> wing design files, and the design's files and links.

Pure functions, no Dash (unit-tested in tests/app/test_design_page.py and
tests/app/test_design_sized_skins.py):

* :data:`FIELDS` — the page's numeric inputs: label, unit, bounds, step;
* :func:`values_from_design` — a wing design file -> ``(values, template)``: the input
  values and the *template*, the parts of the design the page has no inputs for
  (materials, load cases, flight condition, twist, support, allowables, notes, ...),
  carried unchanged into every design the page builds;
* :func:`build_design` — ``(values, template)`` -> the wing design file the engine runs;
* :func:`encode_design` / :func:`decode_design` — the shareable link's ``?d=`` token:
  URL-safe base64 (no padding) of the zlib-compressed canonical JSON (compact,
  key-sorted) of the design;
* :func:`read_design_file` — an uploaded file (``dcc.Upload`` contents) -> design dict;
* :func:`check_design` — the gate every outside design (preset, upload, link) passes:
  a simple-planform wing the page can show exactly, valid for the engine;
* :func:`sized_skins`, :func:`locked_keys`, :func:`editable_skins` — *kept skins*
  (below).

Errors: :class:`FormError` names the input (label and unit) of a bad value;
:class:`DesignFileError` explains why a file or link cannot be loaded (the page keeps
the current design).

The inputs describe this family of wings (everything else comes from the template):
one trapezoidal planform (root LE at the origin) with NACA 4-digit (or box) sections
scaled to the t/c inputs; for a built-up wing, spars at chord fractions and streamwise
ribs at span fractions (evenly spaced unless listed), one cap and web size per member
type; skins of up to four layers at phi = 0, +45, -45, 90 from the reference tow path
theta(y) = theta0 + (theta1 - theta0) y / s, the ±45 share split equally, the 90 share
the rest of 100 %, one total thickness per skin varying linearly from root to tip;
upper and lower skins share the layers and may differ in theta0 / theta1.

Kept skins.  Skins the inputs cannot show — thicknesses as Legendre coefficients (the
optimiser's sized designs, ``engine.sizing.problem.SizingProblem.sized_design``), +45 and -45
layers of different thickness, ply shares varying over the span, upper and lower skins
with different layers, layers with their own path or material, other ply angles — are
not rejected: the template keeps them verbatim (``template["sized_skins"]``, see
:func:`sized_skins`) and :func:`build_design` writes them back unchanged, so the saved
file, the link and every rebuilt design carry exactly those skins while the planform,
substructure, flight and analysis inputs stay editable.  The thickness and ply inputs
(:data:`SKIN_THICKNESS_KEYS`) are then unused (the page disables them: :func:`locked_keys`);
the skins' reference paths theta0 / theta1 stay editable unless a layer has its own
path or an angle is outside the inputs' bounds.  :func:`editable_skins` gives the
nearest root/tip form — each layer's thickness at mid-chord (xi = 0) of the root
(eta = -1) and the tip (eta = 1), evaluated from its Legendre series by
``engine.structures.wing.legendre_field``, the ply shares those of their span mean — for the
page's "Replace with editable skins".
"""
from __future__ import annotations

import base64
import binascii
import copy
import json
import math
import re
import zlib
from dataclasses import dataclass
from typing import Any, Mapping

import engine.design
import engine.design.presets
from engine.design import SpecError

__all__ = [
    "Field", "FIELDS", "FIELD", "SLIDER_KEYS", "TEXT_KEYS", "DEFAULT_PRESET", "FormError",
    "DesignFileError", "wing_presets", "preset_options", "default_design", "TOGGLE_KEYS",
    "ALL_KEYS", "format_positions", "canonical_text", "values_from_design", "build_design",
    "ply_percentages", "parse_positions", "encode_design", "decode_design",
    "read_design_file", "check_design", "design_filename", "geometry_of", "section_name",
    "structure_kind", "FLIGHT_KEYS", "CHOICE_KEYS", "FLIGHT_DEFAULTS", "flight_values",
    "build_flight", "SKIN_THICKNESS_KEYS", "ANGLE_KEYS", "sized_skins", "locked_keys",
    "editable_skins", "sized_skins_summary", "replace_sized_skins",
]

DEFAULT_PRESET = "henson-tow-steered-wing"

#: the longest ``?d=`` token and decompressed JSON accepted (a design is ~1-3 kB)
MAX_TOKEN_CHARS = 20_000
MAX_JSON_BYTES = 1_000_000


class FormError(ValueError):
    """An input is empty, malformed or out of its bounds (names the input and unit)."""


class DesignFileError(ValueError):
    """A design file or shared link cannot be loaded (the message says why)."""


@dataclass(frozen=True)
class Field:
    """A numeric input: ``key`` (the element id is ``design-<key>``), label, unit,
    bounds ``lo``..``hi`` (inclusive), slider step and whether it has a slider
    (then the typed entry beside it is ``design-<key>-input``)."""
    key: str
    label: str
    unit: str
    lo: float
    hi: float
    step: float
    integer: bool = False
    slider: bool = True

    @property
    def input_id(self) -> str:
        return f"design-{self.key}-input" if self.slider else f"design-{self.key}"

    @property
    def slider_id(self) -> str:
        return f"design-{self.key}"

    def describe(self) -> str:
        unit = f" ({self.unit})" if self.unit else ""
        return f"{self.label}{unit}"


FIELDS: tuple[Field, ...] = (
    # planform
    Field("semispan", "Semispan", "in", 60, 600, 1),
    Field("chord", "Root chord", "in", 20, 200, 1),
    Field("taper", "Taper ratio (tip / root chord)", "", 0.1, 1.0, 0.01),
    Field("sweep", "Leading-edge sweep", "deg", -10, 50, 0.5),
    Field("tc-root", "t/c at the root", "", 0.04, 0.20, 0.005),
    Field("tc-tip", "t/c at the tip", "", 0.04, 0.20, 0.005),
    # substructure
    Field("nspars", "Spars", "", 1, 12, 1, integer=True),
    Field("nribs", "Ribs", "", 2, 24, 1, integer=True),
    Field("spar-cap-width", "Spar cap width", "in", 0.1, 12, 0.1, slider=False),
    Field("spar-cap-thickness", "Spar cap thickness", "in", 0.01, 2, 0.01, slider=False),
    Field("spar-web-thickness", "Spar web thickness", "in", 0.01, 2, 0.01, slider=False),
    Field("rib-cap-width", "Rib cap width", "in", 0.1, 12, 0.1, slider=False),
    Field("rib-cap-thickness", "Rib cap thickness", "in", 0.01, 2, 0.01, slider=False),
    Field("rib-web-thickness", "Rib web thickness", "in", 0.01, 2, 0.01, slider=False),
    # skins
    Field("upper-theta0", "Upper θ0 (root)", "deg", -80, 80, 1),
    Field("upper-theta1", "Upper θ1 (tip)", "deg", -80, 80, 1),
    Field("lower-theta0", "Lower θ0 (root)", "deg", -80, 80, 1),
    Field("lower-theta1", "Lower θ1 (tip)", "deg", -80, 80, 1),
    Field("p0", "0° plies", "%", 0, 100, 1),
    Field("p45", "±45° plies (split equally)", "%", 0, 100, 1),
    Field("t-root", "Skin thickness at the root", "in", 0.005, 1.0, 0.005),
    Field("t-tip", "Skin thickness at the tip", "in", 0.005, 1.0, 0.005),
    # analysis
    Field("order", "Ritz order (terms per direction)", "", 4, 14, 1, integer=True),
    Field("nmodes", "Modes", "", 1, 20, 1, integer=True, slider=False),
    # flight condition (used when the "Aeroelastic" box is on)
    Field("mach", "Mach number", "", 0, 0.95, 0.01, slider=False),
    Field("altitude", "Altitude (ISA)", "ft", 0, 65000, 100, slider=False),
    Field("density", "Air density", "slug/ft³", 1e-5, 0.003, 1e-5, slider=False),
    Field("load-factor", "Load factor n", "g", -5, 10, 0.1, slider=False),
    Field("weight", "Aircraft weight W", "lb", 1, 2e6, 1, slider=False),
    Field("alpha", "Angle of attack", "deg", -15, 20, 0.1, slider=False),
)
#: the flight condition's numeric inputs
FLIGHT_KEYS = ("mach", "altitude", "density", "load-factor", "weight", "alpha")
#: the flight condition's choices: the atmosphere ("altitude" | "density") and the
#: angle of attack ("trim" | "alpha")
CHOICE_KEYS = ("atmosphere", "flight-mode")
#: defaults of the flight inputs for a design without a flight condition
FLIGHT_DEFAULTS = {"aeroelastic": [], "mach": 0.5, "atmosphere": "altitude", "altitude": 10000,
                   "density": 0.002377, "flight-mode": "alpha", "alpha": 2.0,
                   "load-factor": 1.0, "weight": 10000}
FIELD: dict[str, Field] = {f.key: f for f in FIELDS}
SLIDER_KEYS = tuple(f.key for f in FIELDS if f.slider)
#: text inputs: the design name, the NACA codes and the member position lists
TEXT_KEYS = ("name", "airfoil-root", "airfoil-tip", "spar-positions", "rib-positions")
#: the "lower = upper" toggle (a checklist: ["same"] when on)
TOGGLE_KEYS = ("lower-same", "aeroelastic")
ALL_KEYS = tuple(f.key for f in FIELDS) + TEXT_KEYS + TOGGLE_KEYS + CHOICE_KEYS

PLY_PHIS = (0.0, 45.0, -45.0, 90.0)
#: the inputs that set the skins' layer thicknesses (unused with kept skins)
SKIN_THICKNESS_KEYS = ("p0", "p45", "t-root", "t-tip")
#: the skins' reference paths (editable with kept skins unless the skins forbid it)
ANGLE_KEYS = ("upper-theta0", "upper-theta1", "lower-theta0", "lower-theta1")
_NACA = re.compile(r"^\s*(?:NACA[\s_-]*)?(\d{4})\s*$", re.IGNORECASE)
_ALLOWED_AIRFOIL_KEYS = {"naca", "box", "tc"}


# ------------------------------------------------------------------------ helpers

def _r(v: float, digits: int = 12) -> float | int:
    """``v`` to ``digits`` significant digits (no float noise in the design file);
    whole numbers as int."""
    v = float(f"{float(v):.{digits}g}")
    return int(v) if v.is_integer() and abs(v) < 1e15 else v


def _number(values: Mapping, key: str) -> float | int:
    """The value of numeric input ``key``, checked against its bounds."""
    f = FIELD[key]
    raw = values.get(key)
    where = f.describe()
    if raw is None or (isinstance(raw, str) and not raw.strip()):
        raise FormError(f"{where}: enter a number from {f.lo:g} to {f.hi:g}")
    if isinstance(raw, bool):
        raise FormError(f"{where}: not a number: {raw!r}")
    try:
        v = float(raw)
    except (TypeError, ValueError):
        raise FormError(f"{where}: not a number: {raw!r}") from None
    if not math.isfinite(v):
        raise FormError(f"{where}: must be finite, got {raw!r}")
    if f.integer:
        if v != int(v):
            raise FormError(f"{where}: must be a whole number, got {raw!r}")
        v = int(v)
    tol = 1e-9 * max(1.0, abs(f.hi), abs(f.lo))
    if v < f.lo - tol or v > f.hi + tol:
        raise FormError(f"{where}: {v:g} is outside {f.lo:g} to {f.hi:g}")
    return v if f.integer else _r(v)


def _truthy_toggle(v: Any) -> bool:
    if isinstance(v, (list, tuple, set)):
        return len(v) > 0
    return bool(v)


def ply_percentages(p0: float, p45: float) -> dict[float, float]:
    """{phi: percent} of the four layers from the 0 % and ±45 % inputs: the ±45 share
    split equally, 90 % = 100 - 0 % - ±45 %.  FormError if they exceed 100 %."""
    p0, p45 = float(p0), float(p45)
    p90 = 100.0 - p0 - p45
    if p90 < -1e-9:
        raise FormError(f"Ply percentages: 0° ({p0:g} %) + ±45° ({p45:g} %) exceed 100 %")
    p90 = max(p90, 0.0)
    return {0.0: p0, 45.0: p45 / 2, -45.0: p45 / 2, 90.0: p90}


def parse_positions(text: Any, count: int, what: str) -> list[float] | None:
    """A comma (or space) separated list of fractions in [0, 1]; None for blank (the
    engine's even spacing).  FormError if it is malformed or does not have ``count``
    entries; ``what`` names the input in the message."""
    if text is None or (isinstance(text, str) and not text.strip()):
        return None
    if isinstance(text, (list, tuple)):
        items = list(text)
    else:
        items = [t for t in re.split(r"[,;\s]+", str(text).strip()) if t]
    out = []
    for t in items:
        try:
            v = float(t)
        except (TypeError, ValueError):
            raise FormError(f"{what}: {t!r} is not a number (fractions 0 to 1, comma separated)") from None
        if not math.isfinite(v) or not 0.0 <= v <= 1.0:
            raise FormError(f"{what}: {t} is not a fraction from 0 to 1")
        out.append(_r(v))
    if len(out) != count:
        raise FormError(f"{what}: {len(out)} value(s) for {count}; list {count} fractions or "
                        "clear the field for even spacing")
    if any(b <= a for a, b in zip(out, out[1:])):
        raise FormError(f"{what}: positions must increase strictly, got {text}")
    return out


def format_positions(positions) -> str:
    return ", ".join(f"{float(p):.4g}" for p in positions)


def _airfoil_spec(code: Any, tc: float, where: str):
    """The design-file airfoil of a NACA 4-digit code (or "box") scaled to ``tc``."""
    raw = "" if code is None else str(code).strip()
    if raw.lower() == "box":
        return {"box": tc}
    m = _NACA.match(raw)
    if not m:
        raise FormError(f"{where}: {raw!r} is not a NACA 4-digit code like 2412 (or 'box')")
    digits = m.group(1)
    if int(digits[0]) > 0 and int(digits[1]) == 0:
        raise FormError(f"{where}: NACA {digits} has camber {digits[0]} % but no camber "
                        "position (second digit 0)")
    if int(digits[2:]) > 0 and abs(tc * 100 - int(digits[2:])) < 1e-9:
        return f"NACA{digits}"  # the code's own thickness: no scaling
    return {"naca": digits, "tc": tc}


def section_name(spec) -> str:
    """A short human name of a design-file airfoil spec made by the page."""
    if isinstance(spec, str):
        return spec.upper().replace("NACA", "NACA ")
    if isinstance(spec, Mapping):
        if "box" in spec:
            return f"box, t/c {float(spec['box']):.4g}"
        if "naca" in spec:
            return f"NACA {spec['naca']} scaled to t/c {float(spec['tc']):.4g}"
    return str(spec)


# ---------------------------------------------------------------- flight condition

#: the flight keys the page's inputs set (the rest of a design's flight dict — lattice,
#: coupling, reference values, speed — is carried unchanged from the template)
_PAGE_FLIGHT_KEYS = ("mach", "altitude_ft", "density_slug_ft3", "alpha_deg", "trim")


def flight_values(flight: Mapping | None, aeroelastic: bool) -> dict:
    """The flight inputs of a design's ``flight`` dict (None: the defaults, box off)."""
    values = dict(FLIGHT_DEFAULTS)
    values["aeroelastic"] = ["on"] if aeroelastic and flight is not None else []
    if not flight:
        return values
    values["mach"] = _r(flight.get("mach", values["mach"]))
    if flight.get("density_slug_ft3") is not None:
        values.update(atmosphere="density", density=_r(flight["density_slug_ft3"]))
    else:
        values.update(atmosphere="altitude", altitude=_r(flight.get("altitude_ft", 0)))
    trim = flight.get("trim")
    if isinstance(trim, Mapping):
        values.update({"flight-mode": "trim", "load-factor": _r(trim.get("load_factor", 1.0)),
                       "weight": _r(trim.get("weight_lb", values["weight"]))})
    else:
        values.update({"flight-mode": "alpha", "alpha": _r(flight.get("alpha_deg", values["alpha"]))})
    return values


def build_flight(values: Mapping, template_flight: Mapping | None = None) -> dict:
    """The design's ``flight`` dict from the flight inputs (only the inputs in use are
    checked); the template's other flight keys (``vlm``, ``coupling``, ...) are kept."""
    flight = {k: copy.deepcopy(v) for k, v in (template_flight or {}).items()
              if k not in _PAGE_FLIGHT_KEYS}
    flight["mach"] = _number(values, "mach")
    if values.get("atmosphere") == "density":
        flight["density_slug_ft3"] = _number(values, "density")
    else:
        flight["altitude_ft"] = _number(values, "altitude")
    if values.get("flight-mode") == "trim":
        flight["trim"] = {"load_factor": _number(values, "load-factor"),
                          "weight_lb": _number(values, "weight")}
    else:
        flight["alpha_deg"] = _number(values, "alpha")
    if "vlm" not in flight:
        flight["vlm"] = {"n_chord": 10, "n_span": 40}
    # a value equal to the template's keeps its JSON type (2.0 stays 2.0: the flight dict
    # is hashed as written, so an unchanged preset keeps its hash)
    old = template_flight or {}
    for key in ("mach", "density_slug_ft3", "altitude_ft", "alpha_deg"):
        if key in flight and _same_number(flight[key], old.get(key)):
            flight[key] = old[key]
    if "trim" in flight and isinstance(old.get("trim"), Mapping):
        for key in ("load_factor", "weight_lb"):
            if _same_number(flight["trim"][key], old["trim"].get(key)):
                flight["trim"][key] = old["trim"][key]
    return flight


def _same_number(a, b) -> bool:
    return (isinstance(b, (int, float)) and not isinstance(b, bool)
            and float(a) == float(b))


# ---------------------------------------------------------------- design -> values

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
    it, else why not (a preset using a feature the inputs lack, e.g. a cranked planform)."""
    out = []
    for name in wing_presets():
        try:
            check_design(engine.design.presets.load_design(name))
            out.append((name, None))
        except (DesignFileError, OSError, ValueError) as exc:
            out.append((name, str(exc)))
    return out


def default_design() -> dict:
    """The page's starting design: the engine's tow-steered validation wing."""
    return engine.design.presets.load_design(DEFAULT_PRESET)


def structure_kind(template: Mapping | None) -> str:
    return (template or {}).get("structure_kind", "builtup")


def _screen(design: Any) -> dict:
    """Reject what the page cannot show before the engine reads it (airfoil files are
    never read from an outside design)."""
    if not isinstance(design, Mapping):
        raise DesignFileError(f"a design file is a JSON object; got {type(design).__name__}")
    kind = design.get("kind", "plate")
    if kind != "wing":
        hint = " (open it on the Panel page)" if kind == "plate" else ""
        raise DesignFileError(f"this is a {kind!r} design, not a wing{hint}")
    pf = design.get("planform")
    if not isinstance(pf, Mapping):
        raise DesignFileError("planform: missing or not an object")
    if "segments" in pf:
        raise DesignFileError("cranked planforms (planform.segments) cannot be edited on this "
                              "page yet: it shows one trapezoid")
    specs = []
    if "airfoil" in pf:
        specs.append(("planform.airfoil", pf["airfoil"]))
    if isinstance(pf.get("airfoils"), Mapping):
        specs += [(f"planform.airfoils.{k}", v) for k, v in pf["airfoils"].items()]
    for where, spec in specs:
        if isinstance(spec, str):
            if not _NACA.match(spec):
                raise DesignFileError(f"{where}: {spec!r}; the page takes NACA 4-digit or box sections")
        elif not (isinstance(spec, Mapping) and set(spec) <= _ALLOWED_AIRFOIL_KEYS):
            raise DesignFileError(f"{where}: only NACA 4-digit or box sections can be loaded "
                                  "here (no airfoil files or coordinates)")
    return dict(design)


def _thickness_pair(t: Mapping, where: str) -> tuple[float, float]:
    if t.get("coefficients") is not None:
        raise DesignFileError(f"{where}: thickness given by Legendre coefficients; the page "
                              "takes a root and a tip thickness")
    return float(t["root"]), float(t["tip"])


def _skin_values(skin: Mapping, where: str) -> tuple[dict, tuple]:
    """Percentages and totals of a canonical skin; the layer signature for comparisons."""
    by_phi: dict[float, tuple[float, float]] = {}
    for i, layer in enumerate(skin["layers"]):
        lw = f"{where}.layers[{i}]"
        if layer.get("theta0") is not None or layer.get("material") is not None:
            raise DesignFileError(f"{lw}: a layer with its own path or material; the page's "
                                  "layers follow the skin's path in the skin material")
        phi = _direction(layer.get("phi", 0.0))  # a fibre direction: modulo 180 deg
        if phi not in PLY_PHIS:
            raise DesignFileError(f"{lw}: phi = {phi:g} deg; the page's layers are at 0, +45, -45 "
                                  "and 90 deg from the path")
        if phi in by_phi:
            raise DesignFileError(f"{lw}: a second layer at phi = {phi:g} deg")
        by_phi[phi] = _thickness_pair(layer["thickness"], f"{lw}.thickness")
    root = {p: by_phi.get(p, (0.0, 0.0))[0] for p in PLY_PHIS}
    tip = {p: by_phi.get(p, (0.0, 0.0))[1] for p in PLY_PHIS}
    t_root, t_tip = sum(root.values()), sum(tip.values())
    pct = {p: 100.0 * root[p] / t_root for p in PLY_PHIS}
    for p in PLY_PHIS:
        if abs(100.0 * tip[p] / t_tip - pct[p]) > 1e-6:
            raise DesignFileError(f"{where}: ply percentages differ between root and tip; the "
                                  "page keeps one set of percentages")
    if abs(pct[45.0] - pct[-45.0]) > 1e-6:
        raise DesignFileError(f"{where}: +45 and -45 layers differ in thickness; the page "
                              "splits the ±45 share equally")
    values = {"p0": _r(round(pct[0.0], 4)), "p45": _r(round(pct[45.0] + pct[-45.0], 4)),
              "t-root": _r(t_root, 9), "t-tip": _r(t_tip, 9)}
    signature = tuple((p, round(root[p], 12), round(tip[p], 12)) for p in PLY_PHIS)
    return values, signature


def _member_values(m: Mapping | None, prefix: str, default_count: int):
    from engine.geometry.substructure import Ribs, Spars

    if m is None:
        return {f"n{prefix}s": default_count, f"{prefix}-positions": "",
                f"{prefix}-cap-width": 2.0, f"{prefix}-cap-thickness": 0.2,
                f"{prefix}-web-thickness": 0.2}, None
    count = int(m["count"])
    positions = m.get("positions")
    text = ""
    if positions is not None and count:
        default = (Spars(count) if prefix == "spar" else Ribs(count)).fractions
        if len(default) != len(positions) or any(abs(a - b) > 1e-9 for a, b in zip(default, positions)):
            text = format_positions(positions)
    return {f"n{prefix}s": count, f"{prefix}-positions": text,
            f"{prefix}-cap-width": _r(m["cap"]["width"]),
            f"{prefix}-cap-thickness": _r(m["cap"]["thickness"]),
            f"{prefix}-web-thickness": _r(m["web"]["thickness"])}, m.get("material")


def _section_values(spec, where: str) -> tuple[str, float]:
    """(code or "box", t/c) of a canonical airfoil spec."""
    if isinstance(spec, str):
        m = _NACA.match(spec)
        if m:
            return m.group(1), int(m.group(1)[2:]) / 100.0
    if isinstance(spec, Mapping):
        if "box" in spec and set(spec) <= {"box"}:
            return "box", float(spec["box"])
        if "naca" in spec and set(spec) <= {"naca", "tc"}:
            code = _NACA.match(str(spec["naca"]))
            if code:
                tc = spec.get("tc")
                return code.group(1), float(tc) if tc is not None else int(code.group(1)[2:]) / 100.0
    raise DesignFileError(f"{where}: {spec!r}; the page takes NACA 4-digit or box sections")


def values_from_design(design: Mapping) -> tuple[dict, dict]:
    """``(values, template)`` of a wing design file.

    Raises :class:`DesignFileError` when the design uses something the page cannot
    show (a cranked planform, airfoil files, a solid plate of Legendre thickness, ...)
    and ``engine.design.SpecError`` when it is invalid.  Skins the inputs cannot show
    (Legendre thicknesses, per-layer paths, ply percentages that vary over the span,
    ...) are kept verbatim in ``template["sized_skins"]`` (module docstring, "Kept
    skins"); the thickness inputs then hold :func:`editable_skins`.  The values are not
    checked against the page's bounds (:func:`check_design` does that).
    """
    d = _screen(design)
    canon = engine.design.to_dict(engine.design.from_dict(d))
    pf = canon["planform"]
    if "semispan" not in pf:
        raise DesignFileError("cranked planforms cannot be edited on this page yet")
    code_r, tc_r = _section_values(pf["airfoils"]["root"], "planform.airfoils.root")
    code_t, tc_t = _section_values(pf["airfoils"]["tip"], "planform.airfoils.tip")
    values: dict[str, Any] = {
        "name": canon["name"],
        "semispan": _r(pf["semispan"]), "chord": _r(pf["root_chord"]),
        "taper": _r(round(pf["tip_chord"] / pf["root_chord"], 6)), "sweep": _r(pf["sweep_le_deg"], 9),
        "tc-root": _r(tc_r, 9), "tc-tip": _r(tc_t, 9),
        "airfoil-root": code_r, "airfoil-tip": code_t,
        "order": canon["order"], "nmodes": canon["n_modes"],
    }
    st = canon["structure"]
    kind = st["kind"]
    template: dict[str, Any] = {
        "structure_kind": kind,
        "twist_deg": list(pf.get("twist_deg", [0.0, 0.0])),
        "notes": canon.get("notes") or "",
        "load_cases": canon.get("load_cases", []),
        "analyses": canon.get("analyses", ["modes", "static"]),
        "support": canon.get("support", "clamped"),
        "probes": canon.get("probes", []),
        "quad_order": canon.get("quad_order"),
        "flight": canon.get("flight"),
        "allowables": canon.get("allowables"),
    }
    # defaults for the inputs a kind does not use (kept so switching presets is smooth)
    values.update({"upper-theta0": 0, "upper-theta1": 0, "lower-theta0": 0, "lower-theta1": 0,
                   "lower-same": ["same"], "p0": 50, "p45": 40, "t-root": 0.1, "t-tip": 0.1})
    spar_vals, spar_mat = _member_values(None, "spar", 5)
    rib_vals, rib_mat = _member_values(None, "rib", 10)
    if kind == "solid":
        t_r, t_t = _thickness_pair(st["solid"]["thickness"], "structure.solid.thickness")
        values.update({"t-root": _r(t_r, 9), "t-tip": _r(t_t, 9)})
        template["solid_material"] = st["solid"]["material"]
    else:
        skins = st["skins"]
        template["skin_material"] = skins["material"]
        upper = skins["upper"]
        lower = skins.get("lower", "upper")
        values.update({"upper-theta0": _r(upper["theta0"], 9), "upper-theta1": _r(upper["theta1"], 9)})
        if lower == "upper":
            values.update({"lower-same": ["same"], "lower-theta0": values["upper-theta0"],
                           "lower-theta1": values["upper-theta1"]})
        else:
            values.update({"lower-same": [], "lower-theta0": _r(lower["theta0"], 9),
                           "lower-theta1": _r(lower["theta1"], 9)})
        try:
            skin_vals, sig_u = _skin_values(upper, "structure.skins.upper")
            if lower != "upper":
                _, sig_l = _skin_values(lower, "structure.skins.lower")
                if sig_l != sig_u:
                    raise DesignFileError("structure.skins.lower: its layers differ from the "
                                          "upper skin's; the page's skins share the layers (only "
                                          "θ0, θ1 may differ)")
        except DesignFileError as exc:
            # skins the inputs cannot show: kept verbatim (see "Kept skins" above)
            template["sized_skins"] = _keep_skins(d["structure"]["skins"], skins, str(exc))
            # the (disabled) thickness inputs show the nearest editable skins
            nearest = editable_skins(template)
            skin_vals = {k: nearest[k] for k in SKIN_THICKNESS_KEYS}
        values.update(skin_vals)
        if kind == "core":
            template["core_material"] = st["core"]["material"]
            if st.get("spars") or st.get("ribs"):
                raise DesignFileError("structure: a core-filled wing with spars or ribs; the "
                                      "page's core wings have none")
        else:  # built-up
            if not st.get("ribs"):
                raise DesignFileError("structure.ribs: a built-up wing without ribs; the page's "
                                      "built-up wings have 2 to 24 ribs")
            spar_vals, spar_mat = _member_values(st["spars"], "spar", 5)
            rib_vals, rib_mat = _member_values(st["ribs"], "rib", 10)
    values.update(spar_vals)
    values.update(rib_vals)
    values.update(flight_values(canon.get("flight"), "aeroelastic" in template["analyses"]))
    template["spar_material"] = spar_mat
    template["rib_material"] = rib_mat
    return values, template


# ------------------------------------------------------------------ kept skins

def _json_copy(v: Any) -> Any:
    """A deep copy in plain JSON types (what a dcc.Store gives back)."""
    return json.loads(json.dumps(v, allow_nan=False))


def _keep_skins(raw: Mapping, canon: Mapping, reason: str) -> dict:
    """``template["sized_skins"]`` of skins the inputs cannot show.

    ``raw`` is the design's own ``structure.skins`` (kept verbatim: ``upper`` and, if
    present, ``lower``; the material is the template's ``skin_material``), ``canon`` the
    engine's canonical form of it (``engine.design.to_dict``).  Besides the skins it
    records the canonical reference paths (``angles``), whether the angle inputs may
    change them (``angles_editable``), why the inputs cannot show the skins
    (``reason``) and a one-line description (``summary``).
    """
    kept: dict[str, Any] = {"upper": _json_copy(raw["upper"])}
    if "lower" in raw:
        kept["lower"] = _json_copy(raw["lower"])
    lower = canon.get("lower", "upper")
    angles = {"upper": [float(canon["upper"]["theta0"]), float(canon["upper"]["theta1"])],
              "lower": None if lower == "upper" else [float(lower["theta0"]),
                                                      float(lower["theta1"])]}
    skins = [canon["upper"]] + ([] if lower == "upper" else [lower])
    own_path = any(ly.get("theta0") is not None for sk in skins for ly in sk["layers"])
    in_bounds = all(FIELD[f"upper-{k}"].lo <= a <= FIELD[f"upper-{k}"].hi
                    for pair in angles.values() if pair for k, a in zip(("theta0", "theta1"), pair))
    kept.update({
        "angles": angles,
        "angles_editable": bool(in_bounds and not own_path),
        "angles_note": ("" if in_bounds and not own_path else
                        "a layer has its own fibre path" if own_path else
                        "a reference path angle is outside the inputs' range"),
        "reason": reason,
        "summary": _describe_skins(canon),
        "canonical": _json_copy({"upper": canon["upper"], "lower": lower}),
    })
    return kept


def _describe_skins(canon: Mapping) -> str:
    """A one-line human description of canonical skins."""
    lower = canon.get("lower", "upper")
    parts = []
    pairs = [("upper", canon["upper"]), ("lower", lower)]
    if lower == "upper" or lower == canon["upper"]:
        pairs = [("upper and lower", canon["upper"])]
    for name, sk in pairs:
        phis = ", ".join(f"{float(ly.get('phi', 0)):+g}°".replace("+0°", "0°")
                         for ly in sk["layers"])
        laws = set()
        for ly in sk["layers"]:
            t = ly["thickness"]
            if t.get("coefficients") is not None:
                m = t["coefficients"][0]
                laws.add(f"{len(m)}×{len(m[0])} Legendre coefficients")
            else:
                laws.add("root/tip")
        parts.append(f"{name}: {len(sk['layers'])} layer{'s' if len(sk['layers']) != 1 else ''} "
                     f"({phis}), {' and '.join(sorted(laws))}, "
                     f"θ {float(sk['theta0']):.4g}° → {float(sk['theta1']):.4g}°")
    return "; ".join(parts)


def sized_skins(template: Mapping | None) -> dict | None:
    """The kept skins of a template (None: the inputs set the skins)."""
    kept = (template or {}).get("sized_skins")
    return kept if isinstance(kept, Mapping) and kept.get("upper") is not None else None


def sized_skins_summary(template: Mapping | None) -> str:
    """The kept skins' description (empty without kept skins)."""
    kept = sized_skins(template)
    return "" if kept is None else str(kept.get("summary") or "")


def locked_keys(template: Mapping | None) -> tuple[str, ...]:
    """The inputs the page disables for a template: the thickness and ply inputs with
    kept skins, and the path angles too when the kept skins do not allow editing them."""
    kept = sized_skins(template)
    if kept is None:
        return ()
    return SKIN_THICKNESS_KEYS + (() if kept.get("angles_editable") else ANGLE_KEYS)


def replace_sized_skins(template: Mapping) -> tuple[dict, dict, list[str]]:
    """``(values, template, notes)`` of "Replace with editable skins": the inputs of
    :func:`editable_skins` (thicknesses, ply shares, path angles), the template without
    the kept skins (the inputs set the skins again) and what the conversion lost."""
    values = editable_skins(template)
    notes = values.pop("notes")
    return values, {k: v for k, v in template.items() if k != "sized_skins"}, notes


def _direction(phi: Any) -> float:
    """A fibre direction in (-90, 90] (directions are modulo 180 deg)."""
    phi = float(phi) % 180.0
    return phi - 180.0 if phi > 90.0 else phi + 0.0


def _nearest_ply(phi: float) -> float:
    """The page's layer direction (0, +45, -45, 90) nearest a fibre direction (mod 180°)."""
    def gap(a, b):
        d = (a - b) % 180.0
        return min(d, 180.0 - d)
    return min(PLY_PHIS, key=lambda p: gap(float(phi), p))


def editable_skins(template: Mapping) -> dict:
    """The nearest inputs (``p0``, ``p45``, ``t-root``, ``t-tip`` and the path angles)
    of a template's kept skins, for "Replace with editable skins".

    Each layer's thickness at the root and the tip is the engine's evaluation of its
    thickness law at mid-chord: ``engine.structures.wing.legendre_field(c, 0, -1)`` and
    ``(c, 0, 1)`` with ``c`` the layer's coefficients (of the first segment; a root/tip
    law through ``engine.structures.wing.thickness_coefficients``), negative values taken as 0.
    Layers are summed per page direction (:func:`_nearest_ply`), the upper and an own
    lower skin averaged (the page's skins share the layers).  ``t-root`` / ``t-tip`` are
    the totals, the ply shares those of the span mean (root + tip); everything clipped
    to the inputs' bounds.  The dict also carries ``"notes"``: what the conversion lost.
    """
    import numpy as np

    from engine.structures.wing import legendre_field, thickness_coefficients

    kept = sized_skins(template)
    if kept is None:
        raise ValueError("the template has no kept skins")
    canon = kept["canonical"]
    skins = [canon["upper"]] + ([] if canon.get("lower", "upper") == "upper" else [canon["lower"]])
    root = {p: 0.0 for p in PLY_PHIS}
    tip = {p: 0.0 for p in PLY_PHIS}
    notes = []
    for sk in skins:
        for ly in sk["layers"]:
            t = ly["thickness"]
            if t.get("coefficients") is not None:
                c = np.array(t["coefficients"][0], float)
            else:
                c = thickness_coefficients(float(t["root"]), float(t["tip"]))
            t_r, t_t = (float(v) for v in legendre_field(c, [0.0, 0.0], [-1.0, 1.0]))
            if min(t_r, t_t) < 0:
                notes.append("a negative end thickness taken as 0")
            phi = _direction(ly.get("phi", 0.0))
            p = _nearest_ply(phi)
            if phi not in PLY_PHIS:
                notes.append(f"a {phi:g}° layer counted as {p:+g}°")
            if ly.get("theta0") is not None:
                notes.append("layers with their own path take the skin's path")
            if ly.get("material") is not None:
                notes.append("layers with their own material take the skin material")
            root[p] += max(t_r, 0.0) / len(skins)
            tip[p] += max(t_t, 0.0) / len(skins)
    t_root, t_tip = sum(root.values()), sum(tip.values())
    mean = t_root + t_tip
    if mean <= 0:
        raise ValueError("the kept skins have no thickness at the root or tip")
    pct = {p: 100.0 * (root[p] + tip[p]) / mean for p in PLY_PHIS}
    p0 = round(pct[0.0], 2)
    p45 = min(round(pct[45.0] + pct[-45.0], 2), round(100.0 - p0, 2))

    def clip(key, v):
        f = FIELD[key]
        if v < f.lo or v > f.hi:
            notes.append(f"{f.label.lower()} {v:.4g} {f.unit} clipped to the input's range")
        return _r(min(max(v, f.lo), f.hi), 9)

    values: dict[str, Any] = {"p0": _r(p0), "p45": _r(p45),
                              "t-root": clip("t-root", round(t_root, 6)),
                              "t-tip": clip("t-tip", round(t_tip, 6))}
    angles = kept["angles"]
    values.update({"upper-theta0": clip("upper-theta0", angles["upper"][0]),
                   "upper-theta1": clip("upper-theta1", angles["upper"][1])})
    lower = angles.get("lower") or angles["upper"]
    values.update({"lower-theta0": clip("lower-theta0", lower[0]),
                   "lower-theta1": clip("lower-theta1", lower[1])})
    if abs(pct[45.0] - pct[-45.0]) > 1e-6:
        notes.append("+45 and -45 layers averaged")
    if len(skins) > 1 and skins[0]["layers"] != skins[1]["layers"]:
        notes.append("upper and lower layers averaged")
    values["notes"] = list(dict.fromkeys(notes))
    return values


# ---------------------------------------------------------------- values -> design

_ALUMINIUM = {"E": 10e6, "nu": 0.3, "density": 0.1, "name": "aluminium"}


def _text(values: Mapping, key: str) -> str:
    v = values.get(key)
    return "" if v is None else str(v)


def build_design(values: Mapping, template: Mapping) -> dict:
    """The wing design file of the page's inputs (see the module docstring).

    ``values`` maps the input keys (:data:`ALL_KEYS`) to their values; ``template`` is
    the rest of the design (from :func:`values_from_design`).  Raises
    :class:`FormError` naming the input of a bad value; the engine validates the rest
    (``engine.design.SpecError``).
    """
    template = dict(template or {})
    kind = structure_kind(template)
    n = {k: _number(values, k) for k in ("semispan", "chord", "taper", "sweep", "tc-root", "tc-tip",
                                          "order", "nmodes")}
    name = _text(values, "name").strip() or "wing"
    planform = {
        "semispan": n["semispan"], "root_chord": n["chord"],
        # to 0.001 in: a taper typed to 6 decimals then gives back a tip chord exactly
        "tip_chord": _r(round(n["chord"] * n["taper"], 3)), "sweep_le_deg": n["sweep"],
        "twist_deg": [_r(t) for t in template.get("twist_deg", [0, 0])],
        "airfoils": {
            "root": _airfoil_spec(values.get("airfoil-root"), n["tc-root"], "Root section (NACA)"),
            "tip": _airfoil_spec(values.get("airfoil-tip"), n["tc-tip"], "Tip section (NACA)"),
        },
    }
    structure: dict[str, Any] = {"kind": kind}
    kept = sized_skins(template) if kind != "solid" else None
    if kind == "solid":
        t_root, t_tip = _number(values, "t-root"), _number(values, "t-tip")
        structure["solid"] = {"material": template.get("solid_material") or _ALUMINIUM,
                              "thickness": {"root": t_root, "tip": t_tip}}
    elif kept is not None:
        structure["skins"] = _kept_skins_of(values, template, kept)
    else:
        t_root, t_tip = _number(values, "t-root"), _number(values, "t-tip")
        pct = ply_percentages(_number(values, "p0"), _number(values, "p45"))
        # layer thicknesses to 1e-6 in (far below a ply): percentages typed to 4
        # decimals (33.3333 %) then give back the thicknesses of a design file exactly
        layers = [{"phi": _r(phi), "thickness": {"root": _r(round(t_root * p / 100.0, 6)),
                                                 "tip": _r(round(t_tip * p / 100.0, 6))}}
                  for phi, p in pct.items() if p > 0]
        upper = {"theta0": _number(values, "upper-theta0"),
                 "theta1": _number(values, "upper-theta1"), "layers": layers}
        skins: dict[str, Any] = {"material": template.get("skin_material"), "upper": upper}
        if _truthy_toggle(values.get("lower-same", ["same"])):
            skins["lower"] = "upper"
        else:
            skins["lower"] = {"theta0": _number(values, "lower-theta0"),
                              "theta1": _number(values, "lower-theta1"),
                              "layers": copy.deepcopy(layers)}
        structure["skins"] = skins
    if kind != "solid":
        if kind == "core":
            structure["core"] = {"material": template.get("core_material")}
        if kind == "builtup":
            for prefix, label in (("spar", "Spar"), ("rib", "Rib")):
                count = _number(values, f"n{prefix}s")
                member = {"count": count}
                pos = parse_positions(values.get(f"{prefix}-positions"), count,
                                      f"{label} positions ({'chord' if prefix == 'spar' else 'span'}"
                                      " fractions)")
                if pos is not None:
                    member["positions"] = pos
                member["cap"] = {"width": _number(values, f"{prefix}-cap-width"),
                                 "thickness": _number(values, f"{prefix}-cap-thickness")}
                member["web"] = {"thickness": _number(values, f"{prefix}-web-thickness")}
                member["material"] = template.get(f"{prefix}_material") or _ALUMINIUM
                structure[f"{prefix}s"] = member
    design: dict[str, Any] = {"kind": "wing", "name": name}
    if template.get("notes"):
        design["notes"] = template["notes"]
    design.update({"planform": planform, "structure": structure})
    design["load_cases"] = copy.deepcopy(template.get("load_cases") or [])
    design["analyses"] = [a for a in (template.get("analyses") or ["modes", "static"])
                          if a not in ("aero", "aeroelastic")]
    aeroelastic = _truthy_toggle(values.get("aeroelastic"))
    flight = None
    if aeroelastic or template.get("flight") is not None:
        flight = build_flight(values, template.get("flight"))
    if aeroelastic:
        design["analyses"].insert(0, "aeroelastic")
    if "static" in design["analyses"] and not design["load_cases"]:
        design["analyses"].remove("static")
    design["order"] = n["order"]
    quad = template.get("quad_order")
    if quad is not None and quad >= n["order"] + 1:
        design["quad_order"] = quad
    design["n_modes"] = n["nmodes"]
    if template.get("probes"):
        design["probes"] = copy.deepcopy(template["probes"])
    if template.get("support", "clamped") != "clamped":
        design["support"] = template["support"]
    if flight is not None:
        design["flight"] = flight
    if template.get("allowables") is not None:
        design["allowables"] = copy.deepcopy(template["allowables"])
    return design


def _kept_skins_of(values: Mapping, template: Mapping, kept: Mapping) -> dict:
    """The design's ``structure.skins`` from kept skins: verbatim, but for the reference
    paths when the angle inputs may change them and differ from the kept angles (a skin
    whose angles are unchanged stays exactly as it was)."""
    skins: dict[str, Any] = {"material": template.get("skin_material"),
                             "upper": copy.deepcopy(kept["upper"])}
    if "lower" in kept:
        skins["lower"] = copy.deepcopy(kept["lower"])
    if not kept.get("angles_editable"):
        return skins
    angles = kept.get("angles") or {}
    for name in ("upper", "lower"):
        skin, old = skins.get(name), angles.get(name)
        if not isinstance(skin, dict) or not old:
            continue
        new = [_number(values, f"{name}-theta0"), _number(values, f"{name}-theta1")]
        if any(float(n) != float(_r(o, 9)) for n, o in zip(new, old)):
            skin["theta0"], skin["theta1"] = new
    return skins


def geometry_of(design: Mapping) -> dict:
    """The parts of a design the planform figure draws (planform, members, skin paths):
    the figure is redrawn only when these change."""
    st = design.get("structure", {})
    skins = st.get("skins") or {}

    def path(skin):
        if not isinstance(skin, Mapping):
            return None
        theta0 = skin.get("theta0", 0.0)
        return [theta0, skin.get("theta1", theta0)]

    def member(m):
        return {"count": m.get("count"), "positions": m.get("positions")} if m else None

    return {
        "planform": design.get("planform"),
        "kind": st.get("kind"),
        "spars": member(st.get("spars")),
        "ribs": member(st.get("ribs")),
        "upper": path(skins.get("upper")),
        "lower": path(skins.get("lower")) if skins.get("lower") not in (None, "upper") else None,
    }


# ------------------------------------------------------------ outside designs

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
        design = json.loads(text.decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise DesignFileError(f"the link's design is not valid JSON: {exc}") from None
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
        design = json.loads(text)
    except json.JSONDecodeError as exc:
        raise DesignFileError(f"{label} is not valid JSON: {exc.msg} at line {exc.lineno}, "
                              f"column {exc.colno}") from None
    if not isinstance(design, dict):
        raise DesignFileError(f"{label}: a design file is a JSON object, got "
                              f"{type(design).__name__}")
    return design


def design_filename(design: Mapping) -> str:
    """A file name for a design: its name with unsafe characters replaced, ``.json``."""
    name = str(design.get("name") or "wing")
    stem = re.sub(r"[^A-Za-z0-9._-]+", "-", name).strip("-._")[:80] or "wing"
    return f"{stem}.json"
