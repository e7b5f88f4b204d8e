"""The engine's version (one place: the package, the results and the cache tags read it)."""

__version__ = "0.1.0"
