# steerwing — the two commands a fresh machine needs: `make run` and `make test`.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
HOST   ?= 127.0.0.1
PORT   ?= 8050

.PHONY: run test lint bench bench-workers venv sysdeps clean

$(PY):
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip

$(STAMP): pyproject.toml | $(PY)
	$(PY) -m pip install --quiet -e '.[test]'
	touch $(STAMP)

venv: $(STAMP)

# System packages the test suite needs: headless Chromium + driver (browser tests),
# CalculiX (finite-element verification), redis-server (Celery scale-out tests) and
# PostgreSQL (design-library tests; the fixtures start each server on loopback). Installed with apt when missing and
# when we are root; otherwise the tests that need them skip with a reason.
sysdeps:
	@need=""; \
	command -v chromium >/dev/null 2>&1 || need="$$need chromium"; \
	command -v chromedriver >/dev/null 2>&1 || need="$$need chromium-driver"; \
	command -v ccx >/dev/null 2>&1 || need="$$need calculix-ccx"; \
	command -v redis-server >/dev/null 2>&1 || need="$$need redis-server"; \
	{ command -v initdb >/dev/null 2>&1 || ls /usr/lib/postgresql/*/bin/initdb >/dev/null 2>&1; } || need="$$need postgresql"; \
	if [ -n "$$need" ]; then \
	  if [ "$$(id -u)" = "0" ] && command -v apt-get >/dev/null 2>&1; then \
	    echo "installing system packages:$$need"; \
	    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$need >/dev/null; \
	  else \
	    echo "warning: missing$$need and cannot apt-get install (not root); dependent tests will skip"; \
	  fi; \
	fi

run: $(STAMP)
	STEERWING_HOST=$(HOST) STEERWING_PORT=$(PORT) $(PY) -m app

# The house rules: ruff (pyflakes, pycodestyle errors, import order) and the import
# contracts of pyproject.toml (engine layers, no web stack in the engine, app layers).
lint: $(STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/lint-imports

test: $(STAMP) sysdeps lint
	$(PY) -m pytest -q

bench: $(STAMP)
	$(PY) -m bench --optimize --fe

# The scale-out benchmark (issue 18): Table 6-3 on one and on two Celery workers and the
# per-task overhead; starts its own redis-server and workers.  `make bench --workers`
# cannot be written (make reads --workers as its own option), hence a target of its own;
# `python -m bench --workers [--broker URL]` is the same.
bench-workers: $(STAMP)
	$(PY) -m bench --workers

clean:
	rm -rf $(VENV) .pytest_cache build *.egg-info
