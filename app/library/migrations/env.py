"""Alembic environment of the design library (driven by :mod:`app.library.migrate`).

The connection comes from ``config.attributes["connection"]`` when the caller passes one,
else an engine is made from the ``sqlalchemy.url`` option.  On PostgreSQL the migration
takes a transaction-level advisory lock first, so app processes starting together migrate
one after the other (the later ones find the schema at head and do nothing).
"""
from __future__ import annotations

from alembic import context
from sqlalchemy import create_engine, pool, text

from app.library.models import Base

#: the advisory-lock key of the library's migrations (any constant 64-bit number)
PG_LOCK_KEY = 0x57EE_1217

config = context.config
target_metadata = Base.metadata


def _run(connection) -> None:
    context.configure(connection=connection, target_metadata=target_metadata,
                      render_as_batch=connection.dialect.name == "sqlite",
                      version_table="library_alembic_version")
    with context.begin_transaction():
        if connection.dialect.name == "postgresql":
            connection.execute(text("SELECT pg_advisory_xact_lock(:k)"), {"k": PG_LOCK_KEY})
        context.run_migrations()


def run_migrations_online() -> None:
    connection = config.attributes.get("connection")
    if connection is not None:
        _run(connection)
        return
    engine = create_engine(config.get_main_option("sqlalchemy.url"), poolclass=pool.NullPool)
    try:
        with engine.connect() as connection:
            _run(connection)
    finally:
        engine.dispose()


if context.is_offline_mode():
    raise RuntimeError("the design library's migrations run online only (app.library.migrate.upgrade)")
run_migrations_online()
