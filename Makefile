# The README's commands. `make test` is what CI runs (.ci/run).
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: setup test lint services frontend browser nginx accuracy symbols bench bench-transcribe bench-service bench-symbols load fuzz run clean

# The suite's real services (PostgreSQL, Redis); a throw-away media folder per run.
TEST_ENV = DATABASE_URL=postgres://$${PGUSER:-postgres}@127.0.0.1:5432/buyofu_ci \
	CELERY_BROKER_URL=redis://127.0.0.1:6379/15 \
	BUYOFU_VAR_DIR=$(CURDIR)/var/test BUYOFU_MEDIA_ROOT=$(CURDIR)/var/test/media

setup: $(STAMP)

$(STAMP): pyproject.toml constraints.txt
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -c constraints.txt -e '.[dev]'
	# the package's bytecode, as a wheel install writes it (an editable install does not;
	# with PYTHONDONTWRITEBYTECODE=1 every start would compile it: ~0.05 s of the CLI)
	$(BIN)/python -m compileall -q backend/buyofu
	touch $(STAMP)

lint: setup
	$(BIN)/ruff check backend tests bench workers manage.py
	$(BIN)/ruff format --check backend tests bench workers manage.py
	$(BIN)/mypy
	$(BIN)/lint-imports

services:
	bash scripts/services.sh

# Front end: pinned npm packages, the static build Django serves, node unit tests, eslint.
frontend: frontend/node_modules/.installed
	cd frontend && npm run build --silent
	cd frontend && node --test test/
	cd frontend && npx eslint src test scripts eslint.config.js

frontend/node_modules/.installed: frontend/package-lock.json
	cd frontend && npm ci --no-audit --no-fund --loglevel=error
	touch $@

# Debian's Chromium (no browser download works here) and CJK fonts for the e2e tests.
browser:
	@command -v chromium >/dev/null && fc-list | grep -qi "noto.*cjk" || { \
	  [ "$$(id -u)" = 0 ] || { echo "browser: chromium or CJK fonts missing; install chromium fonts-noto-cjk" >&2; exit 1; }; \
	  apt-get update -qq >/dev/null && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium fonts-noto-cjk >/dev/null; }

# Debian's nginx for the deployment test (tests/deploy starts its own on spare ports).
# Without root it only warns, and that test skips saying why.
nginx:
	@command -v nginx >/dev/null || [ -x /usr/sbin/nginx ] || { \
	  if [ "$$(id -u)" = 0 ]; then \
	    apt-get update -qq >/dev/null && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq nginx >/dev/null; \
	  else echo "nginx: not installed and not root; tests/deploy will skip (apt-get install nginx)" >&2; fi; }

test: setup lint services frontend browser nginx
	rm -rf var/test && mkdir -p var/test/media
	$(TEST_ENV) $(BIN)/pytest

# The single-machine default: SQLite, files under ./var, a worker on the filesystem broker.
run: setup frontend/node_modules/.installed
	cd frontend && npm run build --silent
	BUYOFU_DEMO_LOGIN=true $(BIN)/python manage.py migrate --noinput
	BUYOFU_DEMO_LOGIN=true $(BIN)/python manage.py demo_setup
	BUYOFU_DEMO_LOGIN=true bash scripts/run.sh

# Regenerates docs/accuracy.md and its figures from ../shared/data (its folder layout is
# known to bench/accuracy.py, not to the core).
accuracy: setup
	$(BIN)/python bench/accuracy.py --data ../shared/data --out docs/accuracy.md
	$(BIN)/python bench/tune_speedvalley2026.py --data ../shared/data --markdown docs/accuracy.md

# Regenerates the figures of docs/symbols.md (suggested symbols on the DFKI takes, chosen
# by leave-one-run-out) from ../shared/data.
symbols: setup
	$(BIN)/python bench/symbols.py --data ../shared/data --out docs/symbols.md

# The long fuzz job (make test runs a short one): 10,000 inputs per format from
# ../shared/data and the synthetic takes; results go to docs/reliability.md by hand.
fuzz: setup
	$(BIN)/python -m tests.fuzz.run --examples 10000

# Transcription on the DFKI takes, leave-one-run-out: the table in docs/scores.md.
bench-transcribe: setup
	$(BIN)/python bench/transcribe_dfki.py --data ../shared/data --markdown docs/scores.md

# Speed benchmarks (not part of make test); results go to docs/benchmarks.md by hand.
# `make bench BENCH_ARGS=--whole-process-only` runs only buyofu against the naive peer.
bench: setup
	$(BIN)/python bench/bench_core.py $(BENCH_ARGS)

# Service benchmarks against PostgreSQL, Redis, gunicorn and a worker (docs/benchmarks.md).
bench-service: setup services
	$(BIN)/python bench/bench_service.py

# Symbols at archive scale: 100,000 primitives, the similar index, a 10,000-primitive
# suggestion in a worker (docs/benchmarks.md).
bench-symbols: setup services
	$(BIN)/python bench/bench_symbols.py

# Load (docs/reliability.md): 50 concurrent uploads of the shared files with two workers on
# PostgreSQL + Redis, and 16 on the SQLite default; prints the statuses and drain times.
load: setup services
	$(BIN)/python bench/load_uploads.py

clean:
	rm -rf $(VENV) .pytest_cache .mypy_cache .ruff_cache
