"""Runtime settings of the steerwing app, read from the environment.

=====================  ===========================================  =================
variable               meaning                                      default
=====================  ===========================================  =================
STEERWING_CACHE_DIR    folder of the result cache and of the        ``$XDG_CACHE_HOME/steerwing``
                       background-callback cache                    (``~/.cache/steerwing``)
STEERWING_HOST         interface ``python -m app`` binds            ``127.0.0.1``
STEERWING_PORT         port ``python -m app`` listens on            ``8050``
STEERWING_DEBUG        Dash debug mode (1/true/yes/on)              off
STEERWING_MAX_REQUEST  largest request body the server reads         ``4194304`` (4 MiB)
                       (bytes; larger ones are refused with 413
                       before they are read)
STEERWING_DATA_DIR     folder of the files the app keeps (the       ``$XDG_DATA_HOME/steerwing``
                       design library's SQLite file)                (``~/.local/share/steerwing``)
STEERWING_DATABASE_URL SQLAlchemy URL of the design library         ``sqlite:///<data dir>/library.sqlite``
                       (``postgresql+psycopg://user@host/db``)
STEERWING_REDIS_URL    Redis URL; when set, background jobs run on   unset (embedded: diskcache
                       Celery workers and the cache is shared        and local processes)
                       through Redis (``redis://host:6379/0``)
STEERWING_VISIBILITY_  seconds before a dead worker's unacknowledged ``300`` (read by
TIMEOUT                task is redelivered                          :mod:`engine.cluster`)
=====================  ===========================================  =================

Settings are read when :func:`load` is called (``app.main`` calls it once at import),
so set the variables before importing ``app.main``.
"""
from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

_TRUE = {"1", "true", "yes", "on"}
_FALSE = {"", "0", "false", "no", "off"}


#: the browser-session cookie: a random hex id naming the session's working design and jobs
SESSION_COOKIE = "steerwing_session"


def valid_session_id(sid) -> bool:
    """A cookie value this app wrote: 32 lowercase hex digits (anything else is ignored)."""
    return isinstance(sid, str) and len(sid) == 32 and all(c in "0123456789abcdef" for c in sid)


def default_cache_dir() -> Path:
    """The per-user cache folder: ``$XDG_CACHE_HOME/steerwing`` or ``~/.cache/steerwing``."""
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "steerwing"


def default_data_dir() -> Path:
    """The per-user data folder: ``$XDG_DATA_HOME/steerwing`` or ``~/.local/share/steerwing``."""
    base = os.environ.get("XDG_DATA_HOME") or os.path.join(os.path.expanduser("~"), ".local", "share")
    return Path(base) / "steerwing"


def _flag(name: str, default: bool = False) -> bool:
    raw = os.environ.get(name)
    if raw is None:
        return default
    value = raw.strip().lower()
    if value in _TRUE:
        return True
    if value in _FALSE:
        return False
    raise ValueError(f"{name}={raw!r}: expected one of 1/0, true/false, yes/no, on/off")


def _whole(name: str, default: int, lo: int, hi: int, what: str) -> int:
    """The whole number in environment variable `name` (`default` when unset or blank),
    a ValueError naming the variable when it is not one or lies outside lo..hi."""
    raw = os.environ.get(name)
    if raw is None or not raw.strip():
        return default
    try:
        n = int(raw)
    except ValueError:
        raise ValueError(f"{name}={raw!r}: expected {what}") from None
    if not lo <= n <= hi:
        raise ValueError(f"{name}={raw!r}: {what} is between {lo} and {hi}")
    return n


def _port(name: str, default: int) -> int:
    return _whole(name, default, 1, 65535, "an integer port number")


@dataclass(frozen=True)
class Settings:
    cache_dir: Path
    host: str = "127.0.0.1"
    port: int = 8050
    debug: bool = False
    max_request_bytes: int = 4 * 2**20
    data_dir: Path | None = None
    database_url: str = ""
    redis_url: str | None = None

    @property
    def results_dir(self) -> Path:
        """diskcache folder of engine results (shared by all workers on the host)."""
        return self.cache_dir / "results"

    @property
    def callbacks_dir(self) -> Path:
        """diskcache folder of the background-callback manager."""
        return self.cache_dir / "callbacks"

    @property
    def jobs_dir(self) -> Path:
        """folder of the background jobs' records (state, progress, result) per session."""
        return self.cache_dir / "jobs"


def load() -> Settings:
    """Read the settings from the environment (see the module docstring)."""
    raw_dir = os.environ.get("STEERWING_CACHE_DIR", "").strip()
    cache_dir = Path(raw_dir).expanduser() if raw_dir else default_cache_dir()
    raw_data = os.environ.get("STEERWING_DATA_DIR", "").strip()
    data_dir = Path(raw_data).expanduser() if raw_data else default_data_dir()
    database_url = (os.environ.get("STEERWING_DATABASE_URL", "").strip()
                    or f"sqlite:///{data_dir / 'library.sqlite'}")
    redis_url = os.environ.get("STEERWING_REDIS_URL", "").strip() or None
    return Settings(
        cache_dir=cache_dir,
        host=os.environ.get("STEERWING_HOST", "").strip() or "127.0.0.1",
        port=_port("STEERWING_PORT", 8050),
        debug=_flag("STEERWING_DEBUG", False),
        max_request_bytes=_bytes("STEERWING_MAX_REQUEST", 4 * 2**20),
        data_dir=data_dir,
        database_url=database_url,
        redis_url=redis_url,
    )


def _bytes(name: str, default: int) -> int:
    return _whole(name, default, 2**16, 2**31, "a whole number of bytes")
