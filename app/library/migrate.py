"""The design library's schema migrations (Alembic), driven from Python: no ``alembic.ini``
at the repository root and no ``alembic`` command needed.

:func:`upgrade` brings a database to a revision (the head by default); a
:class:`app.library.store.Library` calls it at its first use, so a new SQLite file or an
empty PostgreSQL database gets the schema, and an older one is migrated.
:func:`current` is the revision a database is at (None: never migrated).  The revisions
live in ``app/library/migrations/versions`` (0001 the first schema, 0002 ``kind`` /
``sizing`` and the creation-time index); the version table is ``library_alembic_version``.

Several processes may start at once on one database: on PostgreSQL the migration holds an
advisory lock (``migrations/env.py``); on SQLite a failed attempt is retried and succeeds
when another process got the schema to the target first.

For a developer (a new revision after a change to :mod:`app.library.models`)::

    python -m app.library.migrate revision -m "what changed"   # autogenerate against a db
    python -m app.library.migrate upgrade [URL]
"""
from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import Any

from sqlalchemy import create_engine, event, inspect, text
from sqlalchemy.engine import Connection, Engine, make_url
from sqlalchemy.exc import DBAPIError
from sqlalchemy.pool import StaticPool

HERE = Path(__file__).resolve().parent
SCRIPT_LOCATION = HERE / "migrations"
VERSION_TABLE = "library_alembic_version"
ATTEMPTS = 5
#: SQLite busy timeout (ms): how long a writer waits for another one
SQLITE_BUSY_MS = 30_000


def make_engine(url: str) -> Engine:
    """An Engine on ``url``; SQLite: the folder created, WAL, busy timeout, foreign keys,
    and transactions begun by this code (``BEGIN``, or ``BEGIN IMMEDIATE`` for writes)."""
    u = make_url(url)
    if u.get_backend_name() != "sqlite":
        return create_engine(url, pool_pre_ping=True, future=True)
    memory = u.database in (None, "", ":memory:")
    if not memory:
        Path(u.database).expanduser().parent.mkdir(parents=True, exist_ok=True)
    kw: dict[str, Any] = {"connect_args": {"timeout": SQLITE_BUSY_MS / 1000, "check_same_thread": False}}
    if memory:
        kw["poolclass"] = StaticPool
    eng = create_engine(url, **kw)

    @event.listens_for(eng, "connect")
    def _on_connect(dbapi_conn, _record):
        dbapi_conn.isolation_level = None          # pysqlite: no implicit BEGIN, ours below
        cur = dbapi_conn.cursor()
        if not memory:
            cur.execute("PRAGMA journal_mode=WAL")
        cur.execute(f"PRAGMA busy_timeout={SQLITE_BUSY_MS}")
        cur.execute("PRAGMA foreign_keys=ON")
        cur.execute("PRAGMA synchronous=NORMAL")
        cur.close()

    @event.listens_for(eng, "begin")
    def _on_begin(conn):
        immediate = conn.get_execution_options().get("sqlite_immediate")
        conn.exec_driver_sql("BEGIN IMMEDIATE" if immediate else "BEGIN")

    return eng


def config(url: str | None = None, connection: Connection | None = None):
    """An Alembic ``Config`` for the library's migrations (no ini file)."""
    from alembic.config import Config

    cfg = Config()
    cfg.set_main_option("script_location", str(SCRIPT_LOCATION))
    if url is not None:
        cfg.set_main_option("sqlalchemy.url", url.replace("%", "%%"))
    if connection is not None:
        cfg.attributes["connection"] = connection
    return cfg


def head() -> str:
    """The newest revision of the library's schema."""
    from alembic.script import ScriptDirectory

    return ScriptDirectory.from_config(config()).get_current_head()


def current(bind: str | Engine) -> str | None:
    """The revision the database at ``bind`` (a URL or an Engine) is at; None when the
    library's tables were never created there."""
    engine = make_engine(bind) if isinstance(bind, str) else bind
    try:
        with engine.connect() as conn:
            if not inspect(conn).has_table(VERSION_TABLE):
                return None
            row = conn.execute(text(f"SELECT version_num FROM {VERSION_TABLE}")).first()
            return row[0] if row else None
    finally:
        if isinstance(bind, str):
            engine.dispose()


def upgrade(url: str | Engine, revision: str = "head") -> str:
    """Migrate the database at ``url`` (a URL or an Engine) to ``revision`` (default: head);
    returns the revision it is at.  Retried a few times when another process migrates the
    same database at the same moment."""
    from alembic import command

    base = make_engine(url) if isinstance(url, str) else url
    engine = base.execution_options(sqlite_immediate=True)
    target = head() if revision == "head" else revision
    try:
        for attempt in range(ATTEMPTS):
            try:
                with engine.begin() as conn:
                    command.upgrade(config(connection=conn), revision)
                break
            except DBAPIError:
                # another process creating the same tables (SQLite has no advisory lock):
                # fine when it got there; else retry after it has finished
                if current(engine) == target:
                    break
                if attempt == ATTEMPTS - 1:
                    raise
                time.sleep(0.2 * (attempt + 1))
        return current(engine)
    finally:
        if isinstance(url, str):
            base.dispose()


def _main(argv: list[str]) -> int:
    from alembic import command

    from app import settings

    if not argv or argv[0] not in {"upgrade", "revision", "current"}:
        print(__doc__)
        return 2
    if argv[0] == "revision":
        message = argv[argv.index("-m") + 1] if "-m" in argv else "schema change"
        url = settings.load().database_url
        command.revision(config(url), message=message, autogenerate=True)
        return 0
    url = argv[1] if len(argv) > 1 else settings.load().database_url
    if argv[0] == "current":
        print(current(url) or "(empty: no library tables)")
        return 0
    print(f"{url}: at {upgrade(url)}")
    return 0


if __name__ == "__main__":
    sys.exit(_main(sys.argv[1:]))
