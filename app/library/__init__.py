"""The design library: named wing designs with versions, notes, tags, creation time and a
results summary, kept in a real database through SQLAlchemy.

* :mod:`app.library.store` — the API (:class:`~app.library.store.Library`,
  :class:`~app.library.store.Entry`, :func:`~app.library.store.default_library`);
* :mod:`app.library.models` — the SQLAlchemy 2.0 declarative tables;
* :mod:`app.library.migrate` — the Alembic migrations, run programmatically
  (:func:`~app.library.migrate.upgrade` to head at the first use of a Library);
* :mod:`app.library.summary` — the small results summary of an engine result (weights in
  lb, frequencies in Hz, governing margin, tip deflection in in, flutter speed in ft/s).

The database is a SQLite file by default (``<STEERWING_DATA_DIR>/library.sqlite``) or any
URL in ``STEERWING_DATABASE_URL`` (PostgreSQL: ``postgresql+psycopg://user@host/db``).
"""
