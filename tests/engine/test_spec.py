"""engine.design: the design file (validation, canonical form, hash) and laminate presets."""
from __future__ import annotations

import copy
import json
import math

import pytest

from engine import design as spec
from engine.design import MISSING, PlateDesign, SpecError
from engine.design.presets import laminates


def base() -> dict:
    """The README's example panel, fully specified."""
    return {
        "kind": "plate", "name": "VAT1 square SSSS",
        "corners": [[-5, -5], [5, -5], [5, 5], [-5, 5]],
        "material": {"E1": 22.15e6, "E2": 1.38e6, "G12": 0.86e6, "nu12": 0.321,
                     "G13": 0.86e6, "G23": 0.49e6, "density": 0.058},
        "plies": [{"angle": 0, "thickness": 0.0053},
                  {"phi": 0, "T0": -45, "T1": 45, "thickness": 0.0053}],
        "bc": "SSSS",
        "loads": {"Nx": -100, "Ny": 0, "Nxy": 0, "pressure": 0,
                  "point_loads": [{"x": 0, "y": 0, "fz": -1.0}]},
        "analyses": ["buckling", "modes", "static"],
        "order": 10, "n_modes": 10, "n_buckling": 5,
        "probes": [[0, 0], [2.5, 0]],
        "inplane": None, "quad_order": None,
    }


def minimal() -> dict:
    """Only the required keys (plus a load so the default 'buckling' has something to buckle)."""
    d = base()
    return {"name": d["name"], "corners": d["corners"], "material": d["material"],
            "plies": d["plies"], "loads": {"Nx": -100}}


def setp(d: dict, path: str, value):
    """Set d at a dotted/indexed path like 'plies[1].T0' (value MISSING deletes)."""
    tokens = []
    for part in path.split("."):
        name, *idx = part.replace("]", "").split("[")
        tokens.append(name)
        tokens += [int(i) for i in idx]
    node = d
    for t in tokens[:-1]:
        node = node[t]
    if value is MISSING:
        del node[tokens[-1]]
    else:
        node[tokens[-1]] = value
    return d


def error(d: dict) -> SpecError:
    with pytest.raises(SpecError) as info:
        spec.from_dict(d)
    return info.value


def with_(path, value, d=None):
    return setp(copy.deepcopy(base() if d is None else d), path, value)


# -- round trip, canonical form, hash -----------------------------------------

def test_round_trip_dict_dataclass_dict():
    design = spec.from_dict(base())
    assert isinstance(design, PlateDesign)
    d = spec.to_dict(design)
    assert spec.from_dict(d) == design
    assert spec.to_dict(spec.from_dict(d)) == d
    json.dumps(d, allow_nan=False)  # JSON-ready


def test_to_dict_has_every_field_floats_and_lists():
    d = spec.to_dict(spec.from_dict(base()))
    assert set(d) == {"kind", "name", "corners", "material", "plies", "bc", "loads", "analyses",
                      "order", "n_modes", "n_buckling", "probes", "inplane", "quad_order"}
    assert d["corners"] == [[-5.0, -5.0], [5.0, -5.0], [5.0, 5.0], [-5.0, 5.0]]
    assert all(type(c) is float for xy in d["corners"] for c in xy)
    assert type(d["loads"]["Nx"]) is float and type(d["plies"][0]["angle"]) is float
    assert type(d["order"]) is int
    assert set(d["plies"][0]) == {"thickness", "angle", "phi", "T0", "T1", "d", "material"}
    assert d["plies"][1]["phi"] == 0.0 and d["plies"][1]["angle"] is None
    assert isinstance(d["probes"][0], list)


def test_dataclasses_are_frozen_with_tuples():
    design = spec.from_dict(base())
    with pytest.raises(Exception):
        design.order = 3  # type: ignore[misc]
    assert isinstance(design.corners, tuple) and isinstance(design.corners[0], tuple)
    assert isinstance(design.plies, tuple) and isinstance(design.loads.point_loads, tuple)


def test_hash_ignores_key_order_int_float_and_defaults():
    d = base()
    h = spec.design_hash(d)
    reordered = json.loads(json.dumps(dict(reversed(list(d.items())))))
    assert spec.design_hash(reordered) == h
    floats = with_("order", 10.0, with_("loads.Nx", -100.0, with_("material.E1", 22150000)))
    assert spec.design_hash(floats) == h
    # defaults omitted vs given: bc, order, n_modes, n_buckling, inplane, quad_order, phi, kind
    full = base()
    full["loads"] = {"Nx": -100.0, "Ny": 0, "Nxy": 0, "pressure": 0, "point_loads": []}
    full["probes"] = []
    short = minimal()
    assert spec.design_hash(short) == spec.design_hash(full)
    # phi omitted on a steered ply == phi 0; "bc" case-insensitive; analyses order
    alt = with_("plies[1].phi", MISSING, with_("bc", "ssss", with_("analyses", ["static", "modes", "buckling"])))
    assert spec.design_hash(alt) == h
    # a dataclass hashes as its dict
    assert spec.design_hash(spec.from_dict(d)) == h
    assert spec.canonical_json(d) == spec.canonical_json(spec.from_dict(d))


def test_hash_changes_when_a_value_changes():
    h = spec.design_hash(base())
    for path, value in [("material.E1", 22.2e6), ("plies[1].T1", 44), ("loads.Nx", -101),
                        ("bc", "CCCC"), ("order", 11), ("corners[2]", [5, 6])]:
        assert spec.design_hash(with_(path, value)) != h, path


def test_canonical_json_is_compact_and_sorted():
    text = spec.canonical_json(base())
    assert " " not in text.replace("VAT1 square SSSS", "")
    assert text.startswith('{"analyses":')
    assert len(spec.design_hash(base())) == 64


def test_ply_material_equal_to_design_material_is_normalised():
    d = with_("plies[0].material", base()["material"])
    assert spec.from_dict(d).plies[0].material is None
    assert spec.design_hash(d) == spec.design_hash(base())
    other = dict(base()["material"], E1=20e6)
    assert spec.from_dict(with_("plies[0].material", other)).plies[0].material.E1 == 20e6


# -- presets ---------------------------------------------------------------------

def test_vat1_preset_expands_to_eight_plies():
    d = with_("plies", MISSING)
    d["laminate"] = {"preset": "VAT1"}
    plies = spec.from_dict(d).plies
    A, B = (-45.0, 45.0), (45.0, -45.0)
    assert [(p.T0, p.T1) for p in plies] == [A, B, A, B, B, A, B, A]
    assert all(p.phi == 0.0 and p.steered and p.thickness == 0.0053 for p in plies)
    # to_dict writes the expanded plies: the hash is of the physics
    explicit = with_("plies", [{"phi": 0, "T0": t0, "T1": t1, "thickness": 0.0053}
                               for t0, t1 in [A, B, A, B, B, A, B, A]])
    assert spec.design_hash(d) == spec.design_hash(explicit)
    assert "laminate" not in spec.to_dict(spec.from_dict(d))


@pytest.mark.parametrize("name, angles", [
    ("QI", [0, 45, -45, 90, 90, -45, 45, 0]),
    ("AP", [45, -45, 45, -45, -45, 45, -45, 45]),
    ("UD", [0] * 8),
])
def test_straight_presets(name, angles):
    assert [p["angle"] for p in laminates.LAMINATES[name]] == angles


def test_vat2_vat3_presets_and_thickness_override():
    v2, v3 = laminates.LAMINATES["VAT2"], laminates.LAMINATES["VAT3"]
    assert [(p["T0"], p["T1"]) for p in v2][:4] == [(0, 45), (0, -45)] * 2
    assert [p["phi"] for p in v3] == [90] * 8 and [p["phi"] for p in v2] == [0] * 8
    d = with_("plies", MISSING)
    d["laminate"] = {"preset": "qi", "ply_thickness": 0.01}
    plies = spec.from_dict(d).plies
    assert len(plies) == 8 and all(p.thickness == 0.01 for p in plies)
    assert laminates.LAMINATES["QI"][0]["thickness"] == 0.0053  # presets not mutated


def test_unknown_preset_lists_names():
    d = with_("plies", MISSING)
    d["laminate"] = {"preset": "VAT9"}
    e = error(d)
    assert e.path == "laminate.preset" and "'VAT9'" in str(e)
    assert all(n in str(e) for n in ("QI", "AP", "UD", "VAT1", "VAT2", "VAT3"))


def test_plies_and_laminate_both_or_neither():
    d = base()
    d["laminate"] = {"preset": "QI"}
    assert error(d).path == "laminate"
    e = error(with_("plies", MISSING))
    assert e.path == "plies" and e.value is MISSING and "laminate" in str(e)


# -- validation: one test per rule --------------------------------------------------

def assert_error(d, path, value_text, *words):
    e = error(d)
    msg = str(e)
    assert e.path == path, msg
    assert msg.startswith(f"{path}: got "), msg
    assert value_text in msg, msg
    for w in words:
        assert w in msg, msg
    return e


@pytest.mark.parametrize("path, key, suggestion", [
    ("", "nmodes", "n_modes"),
    ("material.", "e1", "E1"),
    ("plies[1].", "T2", "T1"),
    ("loads.", "Nxyy", "Nxy"),
    ("loads.point_loads[0].", "Fz", "fz"),
])
def test_unknown_keys_at_every_level_suggest_closest(path, key, suggestion):
    d = base()
    setp(d, path + key, 7)
    if key == "e1":
        del d["material"]["E1"]
    assert_error(d, path + key, "7", "unknown key", f"did you mean {suggestion!r}")


def test_unknown_laminate_key():
    d = with_("plies", MISSING)
    d["laminate"] = {"preset": "QI", "thickness": 0.005}
    assert_error(d, "laminate.thickness", "0.005", "ply_thickness")


@pytest.mark.parametrize("path", ["name", "corners", "material", "material.G23",
                                  "plies[0].thickness", "loads.point_loads[0].fz"])
def test_missing_required_keys(path):
    assert_error(with_(path, MISSING), path, "<missing>", "required")


@pytest.mark.parametrize("path, value", [
    ("material.E1", True), ("material.E1", "22e6"), ("plies[0].angle", [0]),
    ("loads.Nx", False), ("order", True), ("corners[1][0]", None), ("name", 5),
    ("bc", 1234), ("probes", "0,0"), ("analyses", "static"),
])
def test_wrong_types(path, value):
    assert_error(with_(path, value), path, repr(value))


@pytest.mark.parametrize("path", ["material.E2", "plies[1].T0", "loads.pressure", "probes[1][1]",
                                  "loads.point_loads[0].fz", "corners[0][0]"])
@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_non_finite_numbers(path, value):
    assert_error(with_(path, value), path, repr(value), "finite")


@pytest.mark.parametrize("path", ["material.E1", "material.E2", "material.G12", "material.G13",
                                  "material.G23", "material.density", "plies[0].thickness",
                                  "plies[1].d"])
@pytest.mark.parametrize("value", [0, -1.5])
def test_non_positive(path, value):
    assert_error(with_(path, value), path, repr(value), "> 0")


def test_ply_material_is_validated_with_its_path():
    bad = dict(base()["material"], G12=-1)
    assert_error(with_("plies[1].material", bad), "plies[1].material.G12", "-1", "> 0")


def test_impossible_poisson_ratio_reports_nu21():
    # sqrt(E1/E2) = sqrt(22.15/1.38) = 4.006
    e = assert_error(with_("material.nu12", 4.1), "material.nu12", "4.1", "sqrt(E1/E2) = 4.00",
                     "nu21 = nu12*E2/E1 = 0.255")
    assert e.value == 4.1
    assert_error(with_("material.nu12", -4.1), "material.nu12", "-4.1")
    spec.from_dict(with_("material.nu12", -0.3))  # negative but admissible


def test_ply_both_straight_and_steered():
    assert_error(with_("plies[1].angle", 30), "plies[1]", "'T0': -45", "not both", "'angle'")


def test_ply_neither_straight_nor_steered():
    assert_error(with_("plies[0].angle", MISSING), "plies[0]", "{'thickness': 0.0053}", "neither")


def test_steered_ply_needs_T0_and_T1():
    assert_error(with_("plies[1].T1", MISSING), "plies[1].T1", "<missing>", "T0 and T1")


def test_steered_ply_defaults_and_d():
    design = spec.from_dict(with_("plies[1].d", 2.5, with_("plies[1].phi", MISSING)))
    assert design.plies[1].phi == 0.0 and design.plies[1].d == 2.5


@pytest.mark.parametrize("corners, text", [
    ([[0, 0], [1, 0], [1, 1]], "got 3"),
    ([[0, 0], [1, 0], [1, 1], [0, 1], [0, 0.5]], "got 5"),
    ([[0, 0], [1, 0], [1, 1], [0]], "pair [x, y]"),
])
def test_corners_count_and_pairs(corners, text):
    e = error(with_("corners", corners, minimal()))
    assert e.path.startswith("corners") and text in str(e)


def test_corners_clockwise_suggests_reversal():
    cw = [[-5, -5], [-5, 5], [5, 5], [5, -5]]
    assert_error(with_("corners", cw), "corners", "[[-5, -5], [-5, 5]", "clockwise",
                 "signed area -100", "reverse", "[[-5.0, -5.0], [5.0, -5.0], [5.0, 5.0], [-5.0, 5.0]]")


def test_corners_repeated():
    assert_error(with_("corners", [[0, 0], [1, 0], [1, 0], [0, 1]]), "corners", "[[0, 0]",
                 "coincide", "corners[1] and corners[2]")


def test_corners_three_collinear():
    assert_error(with_("corners", [[-5, -5], [0, -5], [5, -5], [-5, 5]], minimal()),
                 "corners", "[[-5, -5], [0, -5]", "collinear")


def test_corners_bow_tie():
    assert_error(with_("corners", [[-5, -5], [5, 5], [5, -5], [-5, 5]]), "corners",
                 "[[-5, -5], [5, 5]", "edges 1 and 3 cross", "bow-tie")
    assert_error(with_("corners", [[-5, -5], [5, -5], [-5, 5], [5, 5]]), "corners",
                 "[[-5, -5], [5, -5]", "edges 2 and 4 cross")


def test_corners_non_convex():
    dart = [[-5, -5], [5, -5], [0, -4], [-5, 5]]
    assert_error(with_("corners", dart, minimal()), "corners", "[0, -4]",
                 "convex", "corners[2]", "not invertible")


def test_corners_tiny_area_relative_to_size():
    sliver = [[0, 0], [1e6, 0], [1e6, 1e-6], [0, 1e-6]]  # sides fine, area tiny vs size
    e = error(with_("corners", sliver, minimal()))
    assert e.path == "corners"


def test_general_convex_quad_accepted():
    d = with_("corners", [[0, 0], [10, 1], [9, 8], [-1, 6]], minimal())
    d["probes"] = [[4, 4]]
    assert spec.from_dict(d).corners[1] == (10.0, 1.0)


@pytest.mark.parametrize("bc, text", [("SSS", "got 3 letters"), ("SSSSS", "got 5 letters"),
                                      ("SSXS", "'X' is not one of them"), ("", "got 0 letters")])
def test_bc(bc, text):
    assert_error(with_("bc", bc), "bc", repr(bc), "S, C or F", text)


def test_bc_and_inplane_stored_upper_case():
    design = spec.from_dict(with_("bc", "cfsc", with_("inplane", "txtx")))
    assert design.bc == "CFSC" and design.inplane == "TXTX"


@pytest.mark.parametrize("value, text", [("TTT", "got 3 letters"), ("TTSS", "'S' is not one")])
def test_inplane(value, text):
    assert_error(with_("inplane", value), "inplane", repr(value), "T or X", text)


@pytest.mark.parametrize("value, path, text", [
    ([], "analyses", "non-empty"),
    (["static", "static"], "analyses[1]", "listed twice"),
    (["statics"], "analyses[0]", "did you mean 'static'"),
])
def test_analyses(value, path, text):
    assert_error(with_("analyses", value), path, "static" if value else "[]", text)


@pytest.mark.parametrize("key, bad, lo, hi", [
    ("order", 1, 2, 30), ("order", 31, 2, 30), ("order", 10.5, 2, 30),
    ("n_modes", 0, 1, 100), ("n_modes", 101, 1, 100),
    ("n_buckling", 0, 1, 50), ("n_buckling", 51, 1, 50),
])
def test_integer_ranges(key, bad, lo, hi):
    assert_error(with_(key, bad), key, repr(bad), f"an integer from {lo} to {hi}")


def test_quad_order():
    assert_error(with_("quad_order", 10), "quad_order", "10", "from 11 to 80")
    assert_error(with_("quad_order", 81), "quad_order", "81", "from 11 to 80")
    assert spec.from_dict(with_("quad_order", 20)).quad_order == 20


def test_probes_outside_panel():
    assert_error(with_("probes[1]", [7, 0]), "probes[1]", "[7, 0]", "inside the panel",
                 "2 in outside edge 2")
    assert_error(with_("probes[0]", [1, 2, 3]), "probes[0]", "[1, 2, 3]", "pair [x, y]")
    spec.from_dict(with_("probes[1]", [5, 5]))  # on a corner: inside with tolerance
    spec.from_dict(with_("probes[1]", [5 + 1e-9, 0]))


def test_point_load_outside_panel():
    assert_error(with_("loads.point_loads[0].y", -6), "loads.point_loads[0]", "'y': -6",
                 "inside the panel", "edge 1")


def test_buckling_needs_an_inplane_load():
    d = with_("loads.Nx", 0)
    assert_error(d, "loads", "'Nx': 0", "nothing to buckle", "Nx, Ny, Nxy")
    spec.from_dict(with_("analyses", ["static", "modes"], d))  # fine without buckling
    e = error({k: v for k, v in minimal().items() if k != "loads"})
    assert e.path == "loads" and e.value is MISSING


def test_unknown_kind_lists_known():
    assert_error(with_("kind", "fuselage"), "kind", "'fuselage'", "'plate'", "'wing'")
    assert spec.kinds() == ["plate", "wing"]


def test_not_an_object():
    e = error([1, 2])  # type: ignore[arg-type]
    assert e.path == "design"


def test_integral_float_for_int_fields():
    assert spec.from_dict(with_("n_modes", 4.0)).n_modes == 4


def test_long_values_are_shortened_in_messages():
    d = with_("probes", [[0, 0]] * 200 + [[99, 99]])
    msg = str(error(d))
    assert len(msg) < 400 and msg.startswith("probes[200]: got [99, 99]")


# -- files -------------------------------------------------------------------------

def test_load_and_save(tmp_path):
    p = tmp_path / "panel.json"
    p.write_text(json.dumps(base()))
    design = spec.load(p)
    out = tmp_path / "again.json"
    spec.save(design, out)
    assert spec.load(out) == design


def test_load_bad_json_names_line_and_column(tmp_path):
    p = tmp_path / "bad.json"
    p.write_text('{\n  "name": "x",\n  "order": 10\n  "n_modes": 2\n}\n')
    with pytest.raises(SpecError) as info:
        spec.load(p)
    msg = str(info.value)
    assert info.value.path.endswith("bad.json:4:3")
    assert "line 4, column 3" in msg and "Expecting ','" in msg


def test_load_missing_file_is_oserror(tmp_path):
    with pytest.raises(FileNotFoundError):
        spec.load(tmp_path / "nope.json")
