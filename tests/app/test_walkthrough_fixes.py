"""Walkthrough bugs of issue 16 that need no browser to show: stale notes on an edited design,
the sized design's name, the lift warning listed twice, the solid plate's "no load cases",
and Home's "Coming next" listing pages that exist."""
from __future__ import annotations

import engine
import engine.design
import engine.design.presets
from app import design_views
from app.designs import builder, files
from app.wing_figures import margins


def test_an_edited_design_does_not_pass_off_the_presets_notes_as_its_own():
    jet = engine.design.presets.load_design("business-jet")
    built, values, template = files.check_design(jet)
    assert built["notes"] == jet["notes"]                             # unchanged: the preset's own
    edited = builder.build_design(dict(values, semispan=457), template)
    assert edited["notes"].startswith(builder.EDITED_NOTE) and jet["name"] in edited["notes"]
    assert "Semispan 240 in" in edited["notes"]                        # kept, as the source's
    engine.design.from_dict(edited)


def test_a_sized_design_says_it_is_sized_and_from_what():
    from engine.sizing import SizingOptions, SizingProblem
    from engine.sizing.variables import SIZED_NOTE

    d = engine.design.presets.load_design("business-jet")
    d["order"] = 4
    p = SizingProblem(d, SizingOptions(family="UD", n_layers=1, nt=(1, 1), check_points=(2, 2), buckling=False))
    sized = p.sized_design(p.initial_x())
    assert sized["name"] == d["name"] + " (sized)" and sized["notes"].startswith(SIZED_NOTE)
    again = SizingProblem(sized, SizingOptions(family="UD", n_layers=1, nt=(1, 1), check_points=(2, 2),
                                               buckling=False))
    twice = again.sized_design(again.initial_x())
    assert twice["name"] == sized["name"] and twice["notes"].count(SIZED_NOTE) == 1


def test_the_lift_caption_does_not_repeat_the_caution_box():
    r = engine.run(engine.design.presets.load_design("business-jet"))
    assert any("trim: alpha" in w for w in r["warnings"])
    text = str(design_views.lift_caption(r))
    assert "trim: alpha" not in text


def test_a_solid_plate_says_why_it_has_no_margins():
    r = engine.run(engine.design.presets.load_design("henson-trapezoidal-plate"))
    assert r["static"]["cases"] and "margins" not in r
    assert "solid plate" in margins.no_margins_text(r)


def test_home_lists_only_what_does_not_exist_yet(dash_app):
    from app.pages import home

    names = [n for n, _ in home.PLANNED]
    assert not {"Design", "Optimise", "Trades", "Verify", "Design library", "Library", "Compare",
                "Scale-out"} & set(names)
