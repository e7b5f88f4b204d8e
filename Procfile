web: gunicorn --workers ${WEB_CONCURRENCY:-3} --threads 2 --timeout 120 --limit-request-line 4094 --limit-request-fields 100 --limit-request-field_size 8190 --bind 0.0.0.0:${PORT:-8050} app.main:server
worker: celery -A app.worker worker --concurrency ${STEERWING_WORKER_CONCURRENCY:-3} --loglevel INFO -n ${STEERWING_WORKER_NAME:-worker}@%h
