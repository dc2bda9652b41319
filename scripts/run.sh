#!/usr/bin/env bash
# `make run`: the web server and a worker on this machine, until Ctrl-C.
set -euo pipefail
cd "$(dirname "$0")/.."
PORT="${PORT:-8000}"
mkdir -p var
.venv/bin/celery -A workers worker --pool=solo --concurrency=1 --loglevel=WARNING >var/worker.log 2>&1 &
WORKER=$!
trap 'kill $WORKER 2>/dev/null || true' EXIT INT TERM
echo "Buyo-fu Archive: http://127.0.0.1:${PORT}/   login: demo / demo   (API docs: /api/docs/, worker log: var/worker.log)"
.venv/bin/python manage.py runserver "127.0.0.1:${PORT}" --noreload
