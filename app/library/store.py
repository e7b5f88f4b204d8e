"""The design library's API: save, list, search, open and delete named designs.

Every save of a name is a new version (1, 2, ...) with its notes, tags, creation time
(UTC), the design JSON, a results summary (:mod:`app.library.summary`) and, for a result
of the Optimise page (kind ``"sized"``), its sizing options and history::

    lib = Library("sqlite:////tmp/lib.sqlite")      # or default_library()
    e = lib.save("Business jet", design, notes="...", tags=("baseline",))
    lib.list(search="baseline")                       # newest version of each name
    lib.get(e.id, e.version).design

Validation happens before anything is written (:class:`LibraryError`, a ValueError,
with a message for the user): the name (1-:data:`NAME_MAX_CHARS` characters after
stripping), the tags (at most :data:`TAGS_MAX`, each 1-:data:`TAG_MAX_CHARS` characters,
no comma or line break), the notes (at most :data:`NOTES_MAX_CHARS` characters) and the
design: a JSON object of at most :data:`MAX_DESIGN_BYTES` bytes (the Design page's
design-file limit, ``app.designs.files.MAX_JSON_BYTES``), within the bounded JSON reader's
limits (``engine.design.files.parse_json``: nesting, number sizes, no NaN) and a valid wing
design for the engine (``engine.design.from_dict``).  Summaries and sizing records are
bounded too (:data:`MAX_SUMMARY_BYTES`, :data:`MAX_SIZING_BYTES`).

Concurrency: versions are unique per design (a database constraint); two processes saving
the same name at once both land (versions n and n+1): a save that loses the race gets an
IntegrityError and is retried.  SQLite runs in WAL mode with a busy timeout and writes in
``BEGIN IMMEDIATE`` transactions, so writers queue instead of failing.  The schema is
migrated to head at the first use of a Library (:func:`app.library.migrate.upgrade`).

Database errors (unreachable server, read-only file) raise :class:`LibraryUnavailable`
(a RuntimeError) naming the database (password hidden).

Layering: this package sits beside ``app.cache`` and ``app.designs`` and imports neither;
a save without a summary computes it with ``runner`` (``engine.run`` by default) — the
app's pages pass the summary of ``app.cache.cached_run`` (:mod:`app.library_ui`).
"""
from __future__ import annotations

import json
import logging
import os
import random
import threading
import time
from dataclasses import dataclass
from datetime import datetime, timezone
from typing import Any, Callable, Iterable

from sqlalchemy import delete, func, or_, select
from sqlalchemy.engine import Engine, make_url
from sqlalchemy.exc import DBAPIError, IntegrityError, OperationalError, SQLAlchemyError
from sqlalchemy.orm import Session

import engine.design
import engine.design.files
from app import settings as _settings
from app.library import migrate
from app.library.models import NAME_MAX_CHARS, DesignRow, VersionRow
from app.library.summary import summarise
from engine.design import SpecError

__all__ = ["Entry", "Library", "LibraryError", "LibraryUnavailable", "default_library", "configure",
           "validate_design", "MAX_DESIGN_BYTES", "NAME_MAX_CHARS", "NOTES_MAX_CHARS", "TAG_MAX_CHARS",
           "TAGS_MAX", "KINDS"]

log = logging.getLogger(__name__)

#: the largest design JSON accepted (bytes, UTF-8 compact JSON): the design-file limit of
#: the Design page (``app.designs.files.MAX_JSON_BYTES``; a test keeps them equal)
MAX_DESIGN_BYTES = 1_000_000
#: the largest sizing record (options + history of an Optimise run, bytes of JSON)
MAX_SIZING_BYTES = 4_000_000
#: the largest results summary (bytes of JSON)
MAX_SUMMARY_BYTES = 64_000
NOTES_MAX_CHARS = 10_000
TAG_MAX_CHARS = 40
TAGS_MAX = 20
SEARCH_MAX_CHARS = 200
LIST_MAX = 1000
KINDS = ("design", "sized")
#: how often a save that lost a race (IntegrityError, a locked SQLite file) is retried
SAVE_ATTEMPTS = 12


class LibraryError(ValueError):
    """A design, name, tag, note, summary or sizing record the library refuses (nothing is
    written), or a design / version that does not exist; the message is for the user."""


class LibraryUnavailable(RuntimeError):
    """The library's database cannot be used (unreachable, read-only, damaged)."""


@dataclass(frozen=True)
class Entry:
    """One version of a named design.

    ``created`` is timezone-aware UTC; ``summary`` is :func:`app.library.summary.summarise`'s
    dict (units in the key names); ``design`` is None in :meth:`Library.list` and
    :meth:`Library.versions` rows (to keep them light); ``sizing`` is the Optimise run's
    record (``options``, ``history``, ``label``, ...) for kind ``"sized"``, else None.
    """

    id: int
    name: str
    version: int
    notes: str
    tags: tuple[str, ...]
    created: datetime
    summary: dict
    design: dict | None
    sizing: dict | None
    kind: str

    @property
    def ref(self) -> str:
        """``library:<id>:<version>``: how the Compare page names this version."""
        return f"library:{self.id}:{self.version}"


# ------------------------------------------------------------------ validation

def _json_bytes(value: Any, what: str, limit: int) -> str:
    """Compact JSON of ``value`` (strict: no NaN / Infinity) of at most ``limit`` bytes."""
    try:
        text = json.dumps(value, separators=(",", ":"), allow_nan=False, ensure_ascii=False)
    except (TypeError, ValueError) as exc:
        raise LibraryError(f"the {what} is not plain JSON ({exc})") from None
    except RecursionError:
        raise LibraryError(f"the {what} is nested too deeply") from None
    n = len(text.encode("utf-8", "surrogatepass"))
    if n > limit:
        raise LibraryError(f"the {what} is too large: {n:,} bytes of JSON, at most {limit:,}")
    return text


def _reparse(text: str, what: str) -> Any:
    """``text`` back through the bounded JSON reader (nesting, number sizes, UTF-8)."""
    try:
        text.encode("utf-8")
    except UnicodeEncodeError:
        raise LibraryError(f"the {what} has text that is not valid Unicode (a lone surrogate)") from None
    try:
        return engine.design.files.parse_json(text, what)
    except SpecError as exc:
        raise LibraryError(f"the {what}: {exc}") from None
    except ValueError as exc:  # json.JSONDecodeError cannot happen on json.dumps output
        raise LibraryError(f"the {what} is not valid JSON: {exc}") from None


def validate_design(design: Any) -> dict:
    """The design as the library stores it (a copy through the bounded JSON reader), or
    :class:`LibraryError`: not a JSON object, larger than :data:`MAX_DESIGN_BYTES`,
    beyond the reader's limits, not a wing, or invalid for the engine."""
    if not isinstance(design, dict):
        raise LibraryError(f"a design is a JSON object, got {type(design).__name__}")
    clean = _reparse(_json_bytes(design, "design", MAX_DESIGN_BYTES), "design")
    if clean.get("kind") != "wing":
        raise LibraryError(f"the library keeps wing designs (\"kind\": \"wing\"), got kind "
                           f"{str(clean.get('kind'))[:40]!r}")
    try:
        engine.design.from_dict(clean)
    except SpecError as exc:
        raise LibraryError(f"invalid design: {exc}") from None
    except (KeyError, TypeError, ValueError) as exc:
        raise LibraryError(f"cannot read the design: {exc}") from None
    return clean


def _control_free(text: str, what: str, newlines: bool = False) -> None:
    """Refuse control characters (line breaks too, unless ``newlines``) and text that is not
    valid Unicode (a lone surrogate)."""
    try:
        text.encode("utf-8")
    except UnicodeEncodeError:
        raise LibraryError(f"the {what} has text that is not valid Unicode (a lone surrogate)") from None
    bad = [c for c in text if (ord(c) < 32 and not (newlines and c in "\n\r\t")) or ord(c) == 127]
    if bad:
        raise LibraryError(f"the {what} contains a control character ({bad[0]!r})")


def check_name(name: Any) -> str:
    """A design name: text of 1-:data:`NAME_MAX_CHARS` characters after stripping."""
    if not isinstance(name, str):
        raise LibraryError("the design name is text (1-120 characters)")
    name = name.strip()
    if not name:
        raise LibraryError("give the design a name (1-120 characters)")
    if len(name) > NAME_MAX_CHARS:
        raise LibraryError(f"the design name has {len(name)} characters, at most {NAME_MAX_CHARS}")
    _control_free(name, "design name")
    return name


def check_tags(tags: Any) -> tuple[str, ...]:
    """Tags: a comma-separated string or a list of strings; each stripped, 1-
    :data:`TAG_MAX_CHARS` characters, no comma or line break; at most :data:`TAGS_MAX`;
    duplicates (ignoring case) and empty ones dropped."""
    if tags is None:
        return ()
    if isinstance(tags, str):
        tags = tags.split(",")
    if not isinstance(tags, (list, tuple)):
        raise LibraryError("tags are a list of short texts (or comma-separated text)")
    out: list[str] = []
    for t in tags:
        if not isinstance(t, str):
            raise LibraryError(f"a tag is text, got {type(t).__name__}")
        t = t.strip()
        if not t:
            continue
        if "," in t:
            raise LibraryError(f"a tag cannot contain a comma: {t[:40]!r} (commas separate tags)")
        if len(t) > TAG_MAX_CHARS:
            raise LibraryError(f"the tag {t[:40]!r}… has {len(t)} characters, at most {TAG_MAX_CHARS}")
        _control_free(t, "tag")
        if t.lower() not in {o.lower() for o in out}:
            out.append(t)
    if len(out) > TAGS_MAX:
        raise LibraryError(f"{len(out)} tags, at most {TAGS_MAX}")
    return tuple(out)


def check_notes(notes: Any) -> str:
    """Notes: text of at most :data:`NOTES_MAX_CHARS` characters (line breaks allowed)."""
    if notes is None:
        return ""
    if not isinstance(notes, str):
        raise LibraryError("the notes are text")
    notes = notes.strip()
    if len(notes) > NOTES_MAX_CHARS:
        raise LibraryError(f"the notes have {len(notes):,} characters, at most {NOTES_MAX_CHARS:,}")
    _control_free(notes, "notes", newlines=True)
    return notes


def _check_record(value: Any, what: str, limit: int) -> dict:
    if not isinstance(value, dict):
        raise LibraryError(f"the {what} is a JSON object, got {type(value).__name__}")
    return _reparse(_json_bytes(value, what, limit), what)


def _whole(v: Any, what: str) -> int:
    if isinstance(v, bool) or not isinstance(v, int) or not 1 <= v < 2**31:
        raise LibraryError(f"{what} is a whole number from 1, got {str(v)[:40]!r}")
    return v


# ------------------------------------------------------------------ the database

def _utc(dt: datetime) -> datetime:
    """A database timestamp as timezone-aware UTC (SQLite returns naive UTC)."""
    return dt.replace(tzinfo=timezone.utc) if dt.tzinfo is None else dt.astimezone(timezone.utc)


def _tags_text(tags: tuple[str, ...]) -> str:
    return "\n".join(tags)


def _tags_of(text: str | None) -> tuple[str, ...]:
    return tuple(t for t in (text or "").split("\n") if t)


def _like(search: str) -> str:
    """A LIKE pattern (escape ``\\``) matching ``search`` anywhere, case-insensitively."""
    s = search.lower().replace("\\", "\\\\").replace("%", "\\%").replace("_", "\\_")
    return f"%{s}%"


class Library:
    """The design library on the database at ``url`` (None: the settings'
    ``database_url``, i.e. ``STEERWING_DATABASE_URL`` or the SQLite file in the data
    folder).  ``runner`` computes the engine result of a design saved without a summary
    (default ``engine.run``).  Safe to share between threads; a forked process reconnects."""

    def __init__(self, url: str | None = None, runner: Callable[[dict], dict] | None = None):
        self.url = url if url is not None else _settings.load().database_url
        try:
            make_url(self.url)
        except Exception as exc:  # noqa: BLE001 - ArgumentError and friends
            raise LibraryUnavailable(f"STEERWING_DATABASE_URL is not a database URL: {exc}") from None
        self._runner = runner
        self._engine: Engine | None = None
        self._pid: int | None = None
        self._ready = False
        self._lock = threading.Lock()

    # -- plumbing
    @property
    def where(self) -> str:
        """The database URL with any password hidden (for messages)."""
        return make_url(self.url).render_as_string(hide_password=True)

    def _db(self) -> Engine:
        """The Engine, created (and the schema migrated to head) at first use."""
        with self._lock:
            if self._engine is not None and self._pid != os.getpid():
                self._engine.dispose(close=False)   # a forked worker: new connections
                self._engine = None
            if self._engine is None:
                try:
                    self._engine = migrate.make_engine(self.url)
                except OSError as exc:               # the SQLite file's folder cannot be made
                    raise LibraryUnavailable(f"the design library {self.where} cannot be opened: {exc}") from None
                except (SQLAlchemyError, ImportError) as exc:    # e.g. a driver not installed
                    raise LibraryUnavailable(f"the design library {self.where} cannot be opened: {exc}") from None
                self._pid = os.getpid()
            if not self._ready:
                try:
                    migrate.upgrade(self._engine.execution_options(sqlite_immediate=True))
                except SQLAlchemyError as exc:
                    raise self._unavailable(exc) from None
                except OSError as exc:
                    raise LibraryUnavailable(f"the design library {self.where} cannot be opened: {exc}") from None
                self._ready = True
            return self._engine

    def _unavailable(self, exc: Exception) -> LibraryUnavailable:
        log.warning("design library %s: %s", self.where, exc)
        detail = str(getattr(exc, "orig", None) or exc).strip().splitlines()[0][:300]
        return LibraryUnavailable(f"the design library database ({self.where}) cannot be used: {detail}")

    def dispose(self) -> None:
        """Close the connections (a later call opens them again)."""
        with self._lock:
            if self._engine is not None:
                self._engine.dispose()
            self._engine = None

    @staticmethod
    def _entry(d: DesignRow | Any, v: VersionRow | Any, with_design: bool) -> Entry:
        return Entry(id=d.id, name=d.name, version=v.version, notes=v.notes or "", tags=_tags_of(v.tags),
                     created=_utc(v.created), summary=dict(v.summary or {}),
                     design=dict(v.design) if with_design else None,
                     sizing=(dict(v.sizing) if v.sizing is not None else None) if with_design else None,
                     kind=v.kind or "design")

    # -- the API
    def save(self, name: str, design: dict, *, notes: str = "", tags: Iterable[str] | str = (),
             summary: dict | None = None, sizing: dict | None = None) -> Entry:
        """Save ``design`` as the next version of ``name`` (version 1 for a new name) and
        return the saved entry (with its design).  Kind ``"sized"`` when ``sizing`` (the
        Optimise run's options and history) is given, else ``"design"``.  Without a
        ``summary`` it is computed from the engine result of the design.  Everything is
        validated first (:class:`LibraryError`); nothing is written on an error."""
        name = check_name(name)
        if tags is not None and not isinstance(tags, (str, list, tuple)):
            try:
                tags = list(tags)
            except TypeError:
                raise LibraryError("tags are a list of short texts (or comma-separated text)") from None
        tags_t = check_tags(tags)
        notes = check_notes(notes)
        clean = validate_design(design)
        sizing_d = None if sizing is None else _check_record(sizing, "sizing record", MAX_SIZING_BYTES)
        if summary is None:
            summary = self._summary(clean)
        summary_d = _check_record(summary, "results summary", MAX_SUMMARY_BYTES)
        kind = "sized" if sizing_d is not None else "design"
        db = self._db().execution_options(sqlite_immediate=True)
        for attempt in range(SAVE_ATTEMPTS):
            now = datetime.now(timezone.utc)
            try:
                with Session(db, expire_on_commit=False) as s, s.begin():
                    row = s.scalar(select(DesignRow).where(DesignRow.name == name))
                    if row is None:
                        row = DesignRow(name=name, created=now)
                        s.add(row)
                        s.flush()
                    last = s.scalar(select(func.max(VersionRow.version)).where(VersionRow.design_id == row.id))
                    ver = VersionRow(design_id=row.id, version=(last or 0) + 1, notes=notes,
                                     tags=_tags_text(tags_t), created=now, summary=summary_d, design=clean,
                                     kind=kind, sizing=sizing_d)
                    s.add(ver)
                    s.flush()
                    entry = self._entry(row, ver, with_design=True)
                return entry
            except (IntegrityError, OperationalError) as exc:
                # lost a race for the name or the version number (or a locked SQLite file):
                # the other save is committed now, so the next attempt sees it
                if attempt == SAVE_ATTEMPTS - 1 or (isinstance(exc, OperationalError) and not _transient(exc)):
                    raise self._unavailable(exc) from None
                time.sleep(random.uniform(0.01, 0.05) * (attempt + 1))
            except DBAPIError as exc:
                raise self._unavailable(exc) from None
        raise AssertionError("unreachable")  # pragma: no cover

    def _summary(self, design: dict) -> dict:
        run = self._runner
        if run is None:
            import engine as _engine
            run = _engine.run
        try:
            return summarise(run(design))
        except SpecError as exc:
            raise LibraryError(f"invalid design: {exc}") from None
        except Exception as exc:  # noqa: BLE001 - the engine failing on a design is the user's message
            log.exception("engine run for the library summary failed")
            raise LibraryError(f"the engine failed on this design ({type(exc).__name__}: {exc}); "
                               "it was not saved") from None

    def list(self, search: str = "", limit: int = 200) -> list[Entry]:
        """The newest version of each named design, newest first, at most ``limit``
        (1-:data:`LIST_MAX`); ``search`` (at most :data:`SEARCH_MAX_CHARS` characters)
        keeps those whose name, notes or tags contain it, ignoring case.  Entries carry
        no design or sizing record (``None``)."""
        if search is None:
            search = ""
        if not isinstance(search, str) or len(search) > SEARCH_MAX_CHARS:
            raise LibraryError(f"the search is text of at most {SEARCH_MAX_CHARS} characters")
        if isinstance(limit, bool) or not isinstance(limit, int) or not 1 <= limit <= LIST_MAX:
            raise LibraryError(f"the list limit is a whole number from 1 to {LIST_MAX}")
        latest = (select(VersionRow.design_id, func.max(VersionRow.version).label("v"))
                  .group_by(VersionRow.design_id).subquery())
        q = (select(DesignRow.id, DesignRow.name, VersionRow.version, VersionRow.notes, VersionRow.tags,
                    VersionRow.created, VersionRow.summary, VersionRow.kind)
             .join(latest, DesignRow.id == latest.c.design_id)
             .join(VersionRow, (VersionRow.design_id == latest.c.design_id) & (VersionRow.version == latest.c.v)))
        search = search.strip()
        if search:
            pattern = _like(search)
            q = q.where(or_(*(func.lower(col).like(pattern, escape="\\")
                              for col in (DesignRow.name, VersionRow.notes, VersionRow.tags))))
        q = q.order_by(VersionRow.created.desc(), VersionRow.id.desc()).limit(limit)
        try:
            with Session(self._db()) as s:
                rows = s.execute(q).all()
        except SQLAlchemyError as exc:
            raise self._unavailable(exc) from None
        return [Entry(id=r.id, name=r.name, version=r.version, notes=r.notes or "", tags=_tags_of(r.tags),
                      created=_utc(r.created), summary=dict(r.summary or {}), design=None, sizing=None,
                      kind=r.kind or "design") for r in rows]

    def versions(self, design_id: int) -> list[Entry]:
        """Every version of the design ``design_id``, newest first (without designs);
        KeyError when there is no such design."""
        design_id = _whole(design_id, "the design id")
        try:
            with Session(self._db()) as s:
                d = s.get(DesignRow, design_id)
                if d is None:
                    raise KeyError(f"no design with id {design_id} in the library")
                rows = s.scalars(select(VersionRow).where(VersionRow.design_id == design_id)
                                 .order_by(VersionRow.version.desc())).all()
                return [self._entry(d, v, with_design=False) for v in rows]
        except SQLAlchemyError as exc:
            raise self._unavailable(exc) from None

    def get(self, design_id: int, version: int | None = None) -> Entry:
        """Version ``version`` (None: the newest) of the design ``design_id``, with its
        design and sizing record; KeyError when there is no such design or version."""
        design_id = _whole(design_id, "the design id")
        if version is not None:
            version = _whole(version, "the version")
        try:
            with Session(self._db()) as s:
                d = s.get(DesignRow, design_id)
                if d is None:
                    raise KeyError(f"no design with id {design_id} in the library")
                q = select(VersionRow).where(VersionRow.design_id == design_id)
                q = q.where(VersionRow.version == version) if version is not None else \
                    q.order_by(VersionRow.version.desc()).limit(1)
                v = s.scalars(q).first()
                if v is None:
                    raise KeyError(f"the design {d.name!r} has no version {version}" if version is not None
                                   else f"the design {d.name!r} has no versions")
                return self._entry(d, v, with_design=True)
        except SQLAlchemyError as exc:
            raise self._unavailable(exc) from None

    def delete(self, design_id: int) -> None:
        """Delete the design ``design_id`` with all its versions; KeyError when there is no
        such design."""
        design_id = _whole(design_id, "the design id")
        try:
            with Session(self._db().execution_options(sqlite_immediate=True)) as s, s.begin():
                if s.get(DesignRow, design_id) is None:
                    raise KeyError(f"no design with id {design_id} in the library")
                s.execute(delete(VersionRow).where(VersionRow.design_id == design_id))
                s.execute(delete(DesignRow).where(DesignRow.id == design_id))
        except SQLAlchemyError as exc:
            raise self._unavailable(exc) from None

    def count(self) -> int:
        """How many named designs the library holds."""
        try:
            with Session(self._db()) as s:
                return int(s.scalar(select(func.count()).select_from(DesignRow)) or 0)
        except SQLAlchemyError as exc:
            raise self._unavailable(exc) from None


def _transient(exc: OperationalError) -> bool:
    """A write that may succeed when retried: SQLite busy / locked, a PostgreSQL
    serialization failure or deadlock."""
    text = str(exc.orig or exc).lower()
    code = getattr(exc.orig, "sqlstate", None) or getattr(exc.orig, "pgcode", None)
    return "locked" in text or "busy" in text or code in {"40001", "40P01"}


_default: Library | None = None
_default_lock = threading.Lock()


def default_library() -> Library:
    """The process's library, on the settings' database URL (made at the first call;
    :func:`configure` points it elsewhere)."""
    global _default
    with _default_lock:
        if _default is None:
            _default = Library()
        return _default


def configure(url: str | None = None, runner: Callable[[dict], dict] | None = None) -> Library:
    """Point :func:`default_library` at ``url`` (None: the settings' URL, read again) and
    return it; the previous default's connections are closed."""
    global _default
    with _default_lock:
        if _default is not None:
            _default.dispose()
        _default = Library(url, runner=runner)
        return _default
