"""Fixtures shared by tests/engine and tests/app: the real Redis and Celery workers of the
scale-out tests (:mod:`tests.redis_fixture`)."""
from tests.redis_fixture import celery_cluster, redis_url, two_workers  # noqa: F401  (fixtures)
