"""End-to-end fixtures: a real `runserver` and a real Celery worker on the test database,
and headless Debian Chromium driven by Playwright's sync API (no browser download).

Under `make test` (PostgreSQL, Redis) the server and the worker use pytest-django's test
database and the suite's broker; with the single-machine default (SQLite) they get a
throw-away SQLite file and filesystem broker of their own, migrated by a subprocess.
"""

from __future__ import annotations

import os
import shutil
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest
from django.conf import settings

from tests.processes import CHROMIUM, CHROMIUM_ARGS, start_worker, stop

REPO = Path(__file__).resolve().parents[2]
STATIC = REPO / "backend" / "web" / "static" / "web"
ARTIFACTS = REPO / "var" / "test" / "artifacts"
DOCS_IMG = REPO / "docs" / "img"


def _skip_unless_runnable() -> None:
    if not CHROMIUM.exists():
        pytest.skip(f"{CHROMIUM} is absent: apt-get install -y chromium fonts-noto-cjk")
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        pytest.skip("the playwright package is not installed (pip install -e '.[dev]')")
    missing = [
        p
        for p in ("vendor/three/three.module.js", "vendor/plotly/plotly.min.js", "js/hub.js")
        if not (STATIC / p).exists()
    ]
    if missing:
        pytest.skip(f"front end not built ({missing[0]}): cd frontend && npm ci && npm run build")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _uses_postgres() -> bool:
    return settings.DATABASES["default"]["ENGINE"].endswith("postgresql")


@pytest.fixture(scope="session")
def e2e_env(django_db_setup, django_db_blocker, tmp_path_factory):
    """Environment for the subprocesses: the test database, a broker, a media folder."""
    _skip_unless_runnable()
    env = dict(os.environ)
    env.pop("DJANGO_DEBUG", None)
    base = tmp_path_factory.mktemp("e2e")
    media = os.environ.get("BUYOFU_MEDIA_ROOT") or str(base / "media")
    env["BUYOFU_MEDIA_ROOT"] = media
    if _uses_postgres():
        from django.db import connection

        db = connection.settings_dict
        env["DATABASE_URL"] = (
            f"postgres://{db['USER']}:{db['PASSWORD'] or ''}@{db['HOST'] or '127.0.0.1'}"
            f":{db['PORT'] or 5432}/{db['NAME']}"
        )
        if not settings.CELERY_BROKER_URL.startswith("redis://"):
            pytest.skip("PostgreSQL without Redis: set CELERY_BROKER_URL as `make test` does")
    else:
        # pytest-django's SQLite test database is in memory: give the subprocesses a file
        env.pop("DATABASE_URL", None)
        env.pop("CELERY_BROKER_URL", None)
        env["BUYOFU_VAR_DIR"] = str(base / "var")
        subprocess.run(
            [sys.executable, "manage.py", "migrate", "--noinput", "-v0"],
            cwd=REPO,
            env=env,
            check=True,
        )
    return env


@pytest.fixture(scope="session")
def worker(e2e_env, tmp_path_factory):
    log = tmp_path_factory.mktemp("e2e-worker") / "worker.log"
    proc = start_worker(e2e_env, log)
    proc.log = log  # for _worker_idle_at_the_end
    yield proc
    stop(proc)


@pytest.fixture(autouse=True)
def _worker_idle_at_the_end(request):
    """A browser test ends when the session worker is idle: a task of its (a run, its
    describe_run) writing while the test database is flushed deadlocked the TRUNCATE
    (seen once, at the teardown of a test whose take's run was still being described)."""
    yield
    if "server" in request.fixturenames or "worker" in request.fixturenames:
        from tests.service.conftest import wait_worker_idle

        wait_worker_idle(request.getfixturevalue("worker").log)


@pytest.fixture(scope="session")
def server(e2e_env, worker, tmp_path_factory):
    """The base URL of a running `manage.py runserver` on a free port."""
    port = _free_port()
    log = tmp_path_factory.mktemp("e2e-server") / "server.log"
    with open(log, "wb") as out:
        proc = subprocess.Popen(
            [sys.executable, "manage.py", "runserver", f"127.0.0.1:{port}", "--noreload"],
            cwd=REPO,
            env=e2e_env,
            stdout=out,
            stderr=subprocess.STDOUT,
            start_new_session=True,
        )
    url = f"http://127.0.0.1:{port}"
    deadline = time.monotonic() + 30
    while True:
        try:
            with urllib.request.urlopen(url + "/accounts/login/", timeout=2):
                break
        except OSError:
            if proc.poll() is not None or time.monotonic() > deadline:
                stop(proc)
                raise RuntimeError(f"server did not start: {log.read_text()[-2000:]}") from None
            time.sleep(0.2)
    yield url
    stop(proc)


@pytest.fixture
def make_user(e2e_env):
    """Create a user in the server's database (a subprocess: SQLite's test DB is in memory)."""

    def make(username: str, password: str) -> None:
        code = (
            "from django.contrib.auth import get_user_model as g;"
            f"g().objects.create_user({username!r}, password={password!r})"
        )
        subprocess.run(
            [sys.executable, "manage.py", "shell", "-c", code], cwd=REPO, env=e2e_env, check=True
        )

    return make


@pytest.fixture(scope="module")
def browser():
    """Debian's Chromium. Playwright's sync API keeps an event loop in this thread, so
    Django's async-safety check would refuse the test database's set-up and flush while
    it is open: allowed for this module only (the ORM is still called synchronously)."""
    _skip_unless_runnable()
    from playwright.sync_api import sync_playwright

    before = os.environ.get("DJANGO_ALLOW_ASYNC_UNSAFE")
    os.environ["DJANGO_ALLOW_ASYNC_UNSAFE"] = "true"
    try:
        with sync_playwright() as p:
            b = p.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS)
            yield b
            b.close()
    finally:
        if before is None:
            os.environ.pop("DJANGO_ALLOW_ASYNC_UNSAFE", None)
        else:
            os.environ["DJANGO_ALLOW_ASYNC_UNSAFE"] = before


@pytest.fixture
def shot():
    """Save a screenshot under var/test/artifacts/ (and docs/img/ with BUYOFU_DOCS_SCREENSHOTS=1)."""
    ARTIFACTS.mkdir(parents=True, exist_ok=True)

    def take(page, name: str, **kw) -> Path:
        path = ARTIFACTS / f"{name}.png"
        page.screenshot(path=str(path), **kw)
        if os.environ.get("BUYOFU_DOCS_SCREENSHOTS") == "1":
            DOCS_IMG.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(path, DOCS_IMG / f"{name}.png")
        return path

    return take


SHARED_DFKI = REPO.parent / "shared" / "data" / "dfki"
