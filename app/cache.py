"""Every engine call of the app goes through here: a disk cache of engine results.

The key is ``engine-run/<engine tag>/<design hash>``:

* the design hash is ``engine.design.design_hash(design)`` (a hash of the canonical
  design JSON), so the same design entered twice, by any user or any worker process
  on the host, is solved once;
* the engine tag is the package version plus a digest of the engine's source files
  and presets, so results computed by an older engine are never served after the
  engine changes (old entries are simply never read again and age out of the cache).

The cache is a ``diskcache.Cache`` in ``<STEERWING_CACHE_DIR>/results``; diskcache is
safe across threads and processes (gunicorn workers), unlike a per-process memo
(dash issue #2683).  Failed runs (``SpecError`` or any other exception) are not cached.

Figures built from a result go into the same cache (``cached_figure``), keyed by the
result's design hash, the figure's name and arguments and a tag of the engine and the
figure code, so moving back to a design already seen (or a second user on it) costs
a cache read, not a figure build.

Shared cache (``STEERWING_REDIS_URL`` set, README "Running on several machines"): the
same keys, prefixed ``steerwing:cache:``, in that Redis, so every web worker and Celery
worker on every machine shares one cache (:class:`RedisStore`).  Values are stored as
JSON, not pickle, so that nothing another machine wrote is ever unpickled: engine results
are JSON already, figures are stored as their plotly JSON (numpy arrays as lists) and
read back as plain dicts, which Dash sends unchanged.  Entries expire after
:data:`REDIS_EXPIRE_S` without a store (working designs after :data:`SESSION_KEEP_S`);
bound Redis's memory with ``maxmemory`` and ``maxmemory-policy allkeys-lru``.
Without the URL, the disk cache above, exactly as before.
"""
from __future__ import annotations

import functools
import hashlib
import importlib.metadata
import json
import logging
import os
import threading
from pathlib import Path
from typing import Any, Callable

import diskcache
import redis

import engine
import engine.design

from . import settings as _settings

log = logging.getLogger(__name__)

SIZE_LIMIT_BYTES = 2**30  # 1 GiB; least-recently-stored entries are evicted beyond it

_lock = threading.Lock()
_directory: Path | None = None
_cache: diskcache.Cache | None = None
_cache_pid: int | None = None
_redis_url: str | None = None

#: key prefix of the shared cache in Redis
REDIS_PREFIX = "steerwing:cache:"
#: a shared-cache entry expires this long after it was stored (s): 30 days
REDIS_EXPIRE_S = 30 * 24 * 3600


def _json_default(v: Any):
    """JSON for what ``json`` cannot write: numpy arrays and scalars (``tolist``), plotly
    objects (``to_plotly_json``), dates (ISO text)."""
    for name in ("to_plotly_json", "tolist", "isoformat"):
        fn = getattr(v, name, None)
        if callable(fn):
            return fn()
    raise TypeError(f"{type(v).__name__} is not JSON: the shared cache stores JSON only")


class RedisStore:
    """The shared cache in Redis: ``get(key, default)`` and ``set(key, value, expire)`` of
    ``diskcache.Cache``, values as JSON text (non-finite floats as ``NaN`` / ``Infinity``,
    which Python's json reads back) under :data:`REDIS_PREFIX` + key."""

    def __init__(self, url: str):
        self.url = url
        self.client = redis.Redis.from_url(url, socket_timeout=10, socket_connect_timeout=5,
                                           health_check_interval=30)

    def get(self, key: str, default: Any = None) -> Any:
        raw = self.client.get(REDIS_PREFIX + key)
        return default if raw is None else json.loads(raw)

    def set(self, key: str, value: Any, expire: float | None = None) -> bool:
        text = json.dumps(value, default=_json_default, separators=(",", ":"))
        return bool(self.client.set(REDIS_PREFIX + key, text, ex=int(expire or REDIS_EXPIRE_S)))

    def delete(self, key: str) -> bool:
        return bool(self.client.delete(REDIS_PREFIX + key))

    def __contains__(self, key: str) -> bool:
        return bool(self.client.exists(REDIS_PREFIX + key))

    def close(self) -> None:
        self.client.close()


def configure(directory: str | os.PathLike | None = None) -> Path:
    """Use ``directory`` for the result cache (default: from the settings), or the shared
    Redis cache when the settings have a ``redis_url`` (read now: set the variable first).

    Closes a cache opened before.  Returns the folder in use (the disk cache's).
    """
    global _directory, _cache, _cache_pid, _redis_url
    with _lock:
        if _cache is not None:
            _cache.close()
        _cache, _cache_pid = None, None
        settings = _settings.load()
        _redis_url = settings.redis_url
        _directory = Path(directory) if directory is not None else settings.results_dir
        return _directory


def get_cache() -> diskcache.Cache | RedisStore:
    """The result cache, opened on first use (and again in a forked worker process): the
    disk cache, or the :class:`RedisStore` when :func:`configure` found a Redis URL."""
    global _cache, _cache_pid, _directory, _redis_url
    with _lock:
        if _directory is None:  # not configured: the settings say where
            settings = _settings.load()
            _directory, _redis_url = settings.results_dir, settings.redis_url
        if _redis_url is not None:
            if _cache is None or _cache_pid != os.getpid():  # a socket is not carried across fork()
                _cache, _cache_pid = RedisStore(_redis_url), os.getpid()
            return _cache
        if _cache is None or _cache_pid != os.getpid():
            # A sqlite connection must not be carried across fork(): reopen per process.
            if _directory is None:
                _directory = _settings.load().results_dir
            _directory.mkdir(parents=True, exist_ok=True)
            _cache = diskcache.Cache(str(_directory), size_limit=SIZE_LIMIT_BYTES)
            _cache_pid = os.getpid()
        return _cache


@functools.lru_cache(maxsize=1)
def engine_tag() -> str:
    """``<version>+<digest>`` of the engine: changes whenever its code or presets change."""
    version = getattr(engine, "__version__", None)
    if not version:
        try:
            version = importlib.metadata.version("steerwing")
        except importlib.metadata.PackageNotFoundError:
            version = "0"
    digest = hashlib.sha256()
    for root in (Path(p) for p in engine.__path__):
        files = sorted(
            p for p in root.rglob("*")
            if p.is_file() and p.suffix in {".py", ".json"} and "__pycache__" not in p.parts
        )
        for path in files:
            digest.update(path.relative_to(root).as_posix().encode())
            digest.update(b"\0")
            digest.update(path.read_bytes())
            digest.update(b"\0")
    return f"{version}+{digest.hexdigest()[:16]}"


def cache_key(design: dict) -> str:
    """The cache key of a design; raises ``engine.design.SpecError`` for an invalid one."""
    return f"engine-run/{engine_tag()}/{engine.design.design_hash(design)}"


def _through_cache(key: str, compute: Callable[[], Any]) -> tuple[Any, bool]:
    """``(value, from_cache)``: the cached value of ``key``, or ``compute()`` stored."""
    cache = get_cache()
    missing: Any = object()
    try:
        value = cache.get(key, default=missing)
    except Exception:  # noqa: BLE001 - an unreachable shared cache is a miss, not a failed page
        log.exception("could not read %s from the cache", key)
        value = missing
    if value is not missing:
        return value, True
    value = compute()
    try:
        cache.set(key, value)
    except Exception:  # a full or read-only disk must not cost the user the value
        log.exception("could not store %s in the cache", key)
    return value, False


def run_with_info(design: dict) -> tuple[dict, bool]:
    """``(result, from_cache)``: the engine result of ``design``, computed on a miss."""
    return _through_cache(cache_key(design), lambda: engine.run(design))


def is_cached(design: dict) -> bool:
    """Whether the engine result of ``design`` is in the cache (nothing is computed)."""
    try:
        return cache_key(design) in get_cache()    # the key alone: the result is not read
    except Exception:  # noqa: BLE001 - an invalid design or an unreachable cache: no
        return False


def cached_run(design: dict) -> dict:
    """``engine.run(design)``, through the disk cache."""
    return run_with_info(design)[0]


@functools.lru_cache(maxsize=1)
def figure_tag() -> str:
    """The engine tag plus a digest of the app's figure modules (``figures.py`` and the
    ``wing_figures`` package)."""
    here = Path(__file__).resolve().parent
    digest = hashlib.sha256()
    names = ["figures.py"] + sorted(f"wing_figures/{p.name}" for p in (here / "wing_figures").glob("*.py"))
    for name in names:
        digest.update(name.encode() + b"\0" + (here / name).read_bytes())
    return f"{engine_tag()}+{digest.hexdigest()[:12]}"


def cached_figure(name: str, design_hash: str, args: tuple, build: Callable[[], Any]) -> dict:
    """The figure ``build()`` (a plotly Figure or its dict) as a dict, through the cache
    under ``figure/<tag>/<design hash>/<name>/<args>``; ``build`` runs only on a miss."""
    key = f"figure/{figure_tag()}/{design_hash}/{name}/{json.dumps(list(args), default=str)}"

    def compute():
        fig = build()
        return fig.to_plotly_json() if hasattr(fig, "to_plotly_json") else fig
    return _through_cache(key, compute)[0]


# ------------------------------------------------------------------ the working design
#: the browser-session cookie (:data:`app.settings.SESSION_COOKIE`) names a session's working design
SESSION_COOKIE = _settings.SESSION_COOKIE
valid_session_id = _settings.valid_session_id
#: how long a working design is kept without a visit (s)
SESSION_KEEP_S = 7 * 24 * 3600


def keep_working_design(sid: str, design: dict) -> None:
    """Keep ``design`` as the Design page's working design of the browser session ``sid``."""
    if not valid_session_id(sid):
        return
    try:
        get_cache().set(f"working-design/{sid}", design, expire=SESSION_KEEP_S)
    except Exception:  # noqa: BLE001 - losing the restore point must not cost the solve
        log.exception("could not keep the working design")


def working_design(sid: Any) -> dict | None:
    """The working design the browser session ``sid`` left on the Design page, or None."""
    if not valid_session_id(sid):
        return None
    try:
        d = get_cache().get(f"working-design/{sid}")
    except Exception:  # noqa: BLE001 - an unreachable shared cache: no restore point
        log.exception("could not read the working design")
        return None
    return d if isinstance(d, dict) else None

