"""The design library's store (issue 17) on the real databases: a SQLite file and a
PostgreSQL server the fixture starts (``tests/app/pg_fixture.py``).

What is checked: save / list / search / versions / get / delete and the results summary
against the engine's own result; malformed and oversized designs (and bad names, tags,
notes) are refused with a LibraryError and nothing reaches the database; saved designs
survive a restart (written by one process, read by another); two processes saving the
same name at once both land, as consecutive versions; the Alembic migrations take an
empty database to head, and a database at 0001 with rows in it to head with the rows
still there and readable.
"""
from __future__ import annotations

import json
import multiprocessing
import subprocess
import sys
from datetime import datetime, timedelta, timezone
from pathlib import Path

import pytest
import sqlalchemy as sa

import engine
import engine.design.presets
from app.library import migrate
from app.library.store import MAX_DESIGN_BYTES, Library, LibraryError
from app.library.summary import summarise

from .pg_fixture import fresh_pg_url, pg_url  # noqa: F401  (fixtures)

REPO = Path(__file__).resolve().parents[2]
PRESET = "henson-tow-steered-wing"


@pytest.fixture(scope="module")
def henson():
    """(design, engine result) of the Henson tow-steered wing preset."""
    d = engine.design.presets.load_design(PRESET)
    return d, engine.run(d)


@pytest.fixture(params=["sqlite", pytest.param("postgres", marks=pytest.mark.postgres)])
def url(request, tmp_path):
    """A fresh, empty database: a SQLite file, or a new database on the PostgreSQL server."""
    if request.param == "sqlite":
        return f"sqlite:///{tmp_path / 'sub' / 'library.sqlite'}"
    return request.getfixturevalue("fresh_pg_url")


def _rows(url: str) -> tuple[int, int]:
    """(named designs, versions) actually in the database's tables."""
    eng = sa.create_engine(url)
    try:
        with eng.connect() as c:
            return (c.execute(sa.text("SELECT count(*) FROM library_designs")).scalar_one(),
                    c.execute(sa.text("SELECT count(*) FROM library_versions")).scalar_one())
    finally:
        eng.dispose()


def test_save_list_search_versions_get_delete(url, henson):
    design, result = henson
    summary = summarise(result)
    lib = Library(url)
    t0 = datetime.now(timezone.utc)
    a1 = lib.save("  Business jet  ", design, notes="Baseline from the preset", tags="baseline, Jet",
                  summary=summary)
    a2 = lib.save("Business jet", design, notes="thicker spars", tags=["jet"], summary=summary)
    b1 = lib.save("Henson steered", design, notes="", tags=(), summary=summary)
    # names are stripped; each save of a name is its next version; created is aware UTC
    assert (a1.name, a1.version, a2.version, b1.version) == ("Business jet", 1, 2, 1)
    assert a1.id == a2.id != b1.id
    assert a1.created.tzinfo is not None and t0 - timedelta(seconds=5) <= a1.created <= a2.created
    assert a1.tags == ("baseline", "Jet") and a1.kind == "design" and a1.sizing is None
    # list: the newest version of each name, newest first, without the design
    rows = lib.list()
    assert [(e.name, e.version) for e in rows] == [("Henson steered", 1), ("Business jet", 2)]
    assert all(e.design is None for e in rows)
    assert rows[1].summary["weights_lb"]["total"] == pytest.approx(result["weight"]["total"])
    assert rows[1].created.utcoffset() == timedelta(0)
    # search: name, notes, tags of the newest version, ignoring case; LIKE wildcards are literal
    assert [e.name for e in lib.list("BUSINESS")] == ["Business jet"]
    assert [e.name for e in lib.list("Thicker")] == ["Business jet"]
    assert [e.name for e in lib.list("JET")] == ["Business jet"]
    assert lib.list("baseline") == []            # only version 1 had that tag
    assert lib.list("%") == [] and lib.list("_") == []
    assert [e.name for e in lib.list("steer")] == ["Henson steered"]
    assert len(lib.list(limit=1)) == 1
    # versions newest first; get a version with its design; missing ones are KeyError
    assert [v.version for v in lib.versions(a1.id)] == [2, 1]
    got = lib.get(a1.id, 1)
    assert got.design == design and got.notes == "Baseline from the preset"
    assert lib.get(a1.id).version == 2
    with pytest.raises(KeyError):
        lib.get(a1.id, 3)
    with pytest.raises(KeyError):
        lib.get(10_000)
    lib.delete(a1.id)
    assert [e.name for e in lib.list()] == ["Henson steered"]
    with pytest.raises(KeyError):
        lib.versions(a1.id)
    assert _rows(url) == (1, 1)          # every version of the deleted design went
    lib.dispose()


def test_a_sized_result_keeps_its_sizing_record(url, henson):
    design, result = henson
    sizing = {"options": {"family": "UD", "n_layers": 1, "t_max_in": 0.5}, "label": "Result of henson",
              "history": [{"iteration": 1, "weight_lb": 150.0}, {"iteration": 2, "weight_lb": 140.5}]}
    lib = Library(url)
    e = lib.save("Sized Henson", design, sizing=sizing, summary=summarise(result))
    assert e.kind == "sized"
    got = lib.get(e.id, e.version)
    assert got.kind == "sized" and got.sizing == sizing
    assert lib.list()[0].kind == "sized" and lib.list()[0].sizing is None
    lib.dispose()


def test_the_summary_is_computed_from_the_engine_result_when_not_given(tmp_path, henson):
    design, result = henson
    lib = Library(f"sqlite:///{tmp_path / 'l.sqlite'}")
    s = lib.save("Henson", design).summary
    assert s["weights_lb"]["total"] == pytest.approx(result["weight"]["total"])
    assert s["weights_lb"]["spars"] == pytest.approx(result["weight"]["spars"])
    assert s["frequencies_hz"] == pytest.approx(result["modes"]["frequencies_hz"][:6])
    assert s["mode_labels"][0] == result["modes"]["labels"][0]
    g = result["margins"]["governing"]
    assert s["governing"]["margin"] == pytest.approx(g["margin"]) and s["governing"]["kind"] == g["kind"]
    tips = [w for c in result["static"]["cases"] for w in (c["tip"]["w_le"], c["tip"]["w_te"])]
    assert abs(s["tip_deflection_in"]) == pytest.approx(max(abs(w) for w in tips))
    assert s["flutter_speed_ft_s"] is None           # this design has no flutter sweep
    json.dumps(s, allow_nan=False)                    # strict JSON
    agard = engine.design.presets.load_design("agard-445.6")
    fl = lib.save("AGARD 445.6", agard).summary
    assert fl["flutter_speed_ft_s"] == pytest.approx(engine.run(agard)["flutter"]["speed_ft_s"])
    lib.dispose()


def _bad_designs(design: dict) -> dict[str, object]:
    deep: dict = {}
    node = deep
    for _ in range(100):
        node["a"] = {}
        node = node["a"]
    return {
        "oversized": {**design, "notes": "x" * (MAX_DESIGN_BYTES + 10)},
        "not an object": [design],
        "not a wing": {**design, "kind": "plate"},
        "no planform": {k: v for k, v in design.items() if k != "planform"},
        "negative span": {**design, "planform": {**design["planform"], "semispan": -1.0}},
        "NaN": {**design, "order": float("nan")},
        "nested too deep": {**design, "extra": deep},
        "not JSON": {**design, "order": object()},
        "lone surrogate": {**design, "name": "wing \udfff"},
    }


def test_malformed_or_oversized_designs_never_reach_the_database(url, henson):
    design, result = henson
    lib = Library(url)
    summary = summarise(result)
    for what, bad in _bad_designs(design).items():
        with pytest.raises(LibraryError) as err:
            lib.save("Bad", bad, summary=summary)
        assert str(err.value), what
    assert "too large" in _message(lib, _bad_designs(design)["oversized"], summary)
    bad_fields = [dict(name=""), dict(name="   "), dict(name="n" * 121), dict(name="a\x00b"), dict(name=5),
                  dict(tags="a" * 41), dict(tags=["x"] * 1 + [f"t{i}" for i in range(25)]), dict(tags=[3]),
                  dict(notes="n" * 10_001), dict(summary={"x": float("inf")}),
                  dict(name="lone \udfff surrogate"), dict(tags=["x\ud800"]), dict(notes="\udfff"),
                  dict(sizing={"history": "h" * 4_000_001})]
    for extra in bad_fields:
        kw = {"name": "Fine", "summary": summary, **extra}
        name = kw.pop("name")
        with pytest.raises(LibraryError):
            lib.save(name, design, **kw)
    assert lib.list() == [] and _rows(url) == (0, 0)
    assert lib.save("n" * 120, design, summary=summary).name == "n" * 120   # the limit itself is fine
    lib.dispose()


def _message(lib, design, summary) -> str:
    try:
        lib.save("Bad", design, summary=summary)
    except LibraryError as exc:
        return str(exc)
    raise AssertionError("saved")


def test_the_size_limit_is_the_design_pages(henson):
    from app.designs.files import MAX_JSON_BYTES

    assert MAX_DESIGN_BYTES == MAX_JSON_BYTES


_SAVE_SCRIPT = """
import json, sys
import engine.design.presets
from app.library.store import Library
lib = Library(sys.argv[1])
d = engine.design.presets.load_design(sys.argv[2])
e = lib.save(sys.argv[3], d, notes="saved by process 1", tags="restart")
print(json.dumps({"id": e.id, "version": e.version}))
"""
_READ_SCRIPT = """
import json, sys
from app.library.store import Library
lib = Library(sys.argv[1])
rows = lib.list("restart")
e = lib.get(rows[0].id, rows[0].version)
print(json.dumps({"names": [r.name for r in rows], "design_name": e.design["name"],
                  "total_lb": e.summary["weights_lb"]["total"], "notes": e.notes}))
"""


def _python(script: str, *args: str) -> dict:
    r = subprocess.run([sys.executable, "-c", script, *args], capture_output=True, text=True, cwd=REPO,
                       timeout=120)
    assert r.returncode == 0, r.stderr[-3000:]
    return json.loads(r.stdout.strip().splitlines()[-1])


def test_saved_designs_survive_a_restart(url, henson):
    design, result = henson
    saved = _python(_SAVE_SCRIPT, url, PRESET, "Kept across restarts")
    assert saved["version"] == 1
    read = _python(_READ_SCRIPT, url)              # another process, the database opened anew
    assert read["names"] == ["Kept across restarts"]
    assert read["design_name"] == design["name"] and read["notes"] == "saved by process 1"
    assert read["total_lb"] == pytest.approx(result["weight"]["total"])


N_SAVES = 6


def _save_many(url: str, design: dict, summary: dict, barrier, out) -> None:
    """A worker process: wait for the other one, then save the same name N_SAVES times."""
    lib = Library(url)
    barrier.wait(timeout=60)
    versions = [lib.save("Contended", design, summary=summary, notes=f"pid {multiprocessing.current_process().pid}")
                .version for _ in range(N_SAVES)]
    out.put(versions)
    lib.dispose()


def test_two_processes_saving_at_once_lose_neither(url, henson):
    design, result = henson
    ctx = multiprocessing.get_context("spawn")
    barrier, out = ctx.Barrier(2), ctx.Queue()
    procs = [ctx.Process(target=_save_many, args=(url, design, summarise(result), barrier, out)) for _ in range(2)]
    for p in procs:
        p.start()
    got = [out.get(timeout=120) for _ in procs]
    for p in procs:
        p.join(timeout=30)
        assert p.exitcode == 0
    # every save landed, each as its own version: 1 .. 2 N, none lost, none twice
    assert sorted(got[0] + got[1]) == list(range(1, 2 * N_SAVES + 1))
    lib = Library(url)
    e = lib.list()[0]
    assert (e.name, e.version) == ("Contended", 2 * N_SAVES)
    assert [v.version for v in lib.versions(e.id)] == list(range(2 * N_SAVES, 0, -1))
    assert _rows(url) == (1, 2 * N_SAVES)
    lib.dispose()


def test_migration_from_an_empty_database(url):
    assert migrate.current(url) is None
    assert migrate.upgrade(url) == migrate.head() == "0002"
    eng = sa.create_engine(url)
    try:
        cols = {c["name"] for c in sa.inspect(eng).get_columns("library_versions")}
        idx = {i["name"] for i in sa.inspect(eng).get_indexes("library_versions")}
    finally:
        eng.dispose()
    assert {"kind", "sizing", "design", "summary", "tags", "notes", "created", "version"} <= cols
    assert "ix_library_versions_created" in idx
    assert migrate.upgrade(url) == "0002"        # at head: nothing to do


def test_migration_from_the_previous_schema_keeps_the_rows(url, henson):
    design, result = henson
    assert migrate.upgrade(url, "0001") == "0001"
    eng = sa.create_engine(url)
    created = datetime(2026, 1, 2, 3, 4, 5, tzinfo=timezone.utc)
    try:
        cols = {c["name"] for c in sa.inspect(eng).get_columns("library_versions")}
        assert "kind" not in cols and "sizing" not in cols           # really the 0001 schema
        meta = sa.MetaData()
        designs = sa.Table("library_designs", meta, autoload_with=eng)
        versions = sa.Table("library_versions", meta, autoload_with=eng)
        with eng.begin() as c:
            did = c.execute(designs.insert().values(name="Old wing", created=created)).inserted_primary_key[0]
            c.execute(versions.insert().values(design_id=did, version=1, notes="saved under 0001",
                                               tags="legacy", created=created, summary=summarise(result),
                                               design=design))
    finally:
        eng.dispose()
    lib = Library(url)                       # its first use migrates to head
    rows = lib.list()
    assert migrate.current(url) == "0002"
    assert [(e.name, e.version, e.kind, e.tags) for e in rows] == [("Old wing", 1, "design", ("legacy",))]
    old = lib.get(rows[0].id, 1)
    assert old.design == design and old.sizing is None and old.notes == "saved under 0001"
    assert old.created == created
    assert lib.save("Old wing", design, summary=old.summary).version == 2
    lib.dispose()


def test_the_default_url_comes_from_the_settings(tmp_path, monkeypatch):
    url = f"sqlite:///{tmp_path / 'from-env.sqlite'}"
    monkeypatch.setenv("STEERWING_DATABASE_URL", url)
    assert Library().url == url
    monkeypatch.delenv("STEERWING_DATABASE_URL")
    monkeypatch.setenv("STEERWING_DATA_DIR", str(tmp_path / "data"))
    assert Library().url == f"sqlite:///{tmp_path / 'data' / 'library.sqlite'}"


def test_the_migration_command_line(tmp_path):
    url = f"sqlite:///{tmp_path / 'cli.sqlite'}"
    run = [sys.executable, "-m", "app.library.migrate"]
    r = subprocess.run([*run, "current", url], capture_output=True, text=True, cwd=REPO, timeout=60)
    assert r.returncode == 0 and "empty" in r.stdout
    r = subprocess.run([*run, "upgrade", url], capture_output=True, text=True, cwd=REPO, timeout=60)
    assert r.returncode == 0 and r.stdout.strip().endswith("at 0002"), r.stderr
