# The README's commands. `make test` is what CI runs (.ci/run).
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: setup test lint services accuracy bench run clean

# The suite's real services (PostgreSQL, Redis); a throw-away media folder per run.
TEST_ENV = DATABASE_URL=postgres://$${PGUSER:-postgres}@127.0.0.1:5432/buyofu_ci \
	CELERY_BROKER_URL=redis://127.0.0.1:6379/15 \
	BUYOFU_VAR_DIR=$(CURDIR)/var/test BUYOFU_MEDIA_ROOT=$(CURDIR)/var/test/media

setup: $(STAMP)

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[dev]'
	touch $(STAMP)

lint: setup
	$(BIN)/ruff check backend tests bench workers manage.py
	$(BIN)/ruff format --check backend tests bench workers manage.py
	$(BIN)/mypy
	$(BIN)/lint-imports

services:
	bash scripts/services.sh

test: setup lint services
	rm -rf var/test && mkdir -p var/test/media
	$(TEST_ENV) $(BIN)/pytest

# The single-machine default: SQLite, files under ./var, a worker on the filesystem broker.
run: setup
	BUYOFU_DEMO_LOGIN=true $(BIN)/python manage.py migrate --noinput
	BUYOFU_DEMO_LOGIN=true $(BIN)/python manage.py demo_setup
	BUYOFU_DEMO_LOGIN=true bash scripts/run.sh

# Regenerates docs/accuracy.md and its figures from ../shared/data.
accuracy: setup
	$(BIN)/buyofu report-accuracy --data ../shared/data --out docs/accuracy.md
	$(BIN)/python bench/tune_speedvalley2026.py --data ../shared/data --markdown docs/accuracy.md

# Speed benchmarks (not part of make test); results go to docs/benchmarks.md by hand.
bench: setup
	$(BIN)/python bench/bench_core.py

clean:
	rm -rf $(VENV) .pytest_cache .mypy_cache .ruff_cache
