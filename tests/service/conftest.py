"""Service tests: the real database (PostgreSQL under `make test`), the real broker (Redis)
and a real Celery worker process. Personas: owner, another user, anonymous."""

from __future__ import annotations

import os
import re
import time
from pathlib import Path

import pytest
from django.conf import settings
from rest_framework.test import APIClient

from tests.processes import start_worker, stop

REPO = Path(__file__).resolve().parents[2]
SHARED_DATA = REPO.parent / "shared" / "data"


@pytest.fixture(autouse=True)
def _media(settings, tmp_path_factory):
    media = (
        Path(os.environ.get("BUYOFU_MEDIA_ROOT", ""))
        if os.environ.get("BUYOFU_MEDIA_ROOT")
        else None
    )
    settings.MEDIA_ROOT = str(media or tmp_path_factory.mktemp("media"))


@pytest.fixture
def owner(django_user_model):
    return django_user_model.objects.create_user("owner", password="owner-pass")


@pytest.fixture
def other(django_user_model):
    return django_user_model.objects.create_user("other", password="other-pass")


def client_for(user=None) -> APIClient:
    c = APIClient()
    if user is not None:
        c.force_authenticate(user)
    return c


@pytest.fixture
def shared_data() -> Path:
    if not SHARED_DATA.is_dir():
        pytest.skip(f"shared development data not found at {SHARED_DATA}")
    return SHARED_DATA


def uses_real_services() -> bool:
    return settings.DATABASES["default"]["ENGINE"].endswith(
        "postgresql"
    ) and settings.CELERY_BROKER_URL.startswith("redis://")


@pytest.fixture(scope="session")
def worker_process(django_db_setup, django_db_blocker, tmp_path_factory):
    """A real `celery worker` process on the test database and the configured broker."""
    from django.db import connection

    if not uses_real_services():
        pytest.skip(
            "worker tests need PostgreSQL and Redis (DATABASE_URL, CELERY_BROKER_URL); run `make test`"
        )
    db = connection.settings_dict
    url = f"postgres://{db['USER']}:{db['PASSWORD'] or ''}@{db['HOST'] or '127.0.0.1'}:{db['PORT'] or 5432}/{db['NAME']}"
    env = dict(os.environ)
    env.update({"DATABASE_URL": url, "BUYOFU_MEDIA_ROOT": os.environ["BUYOFU_MEDIA_ROOT"]})
    log = tmp_path_factory.mktemp("worker") / "worker.log"
    proc = start_worker(env, log)
    yield proc, log
    stop(proc)


_TASK_LINE = re.compile(r"Task [\w.]+\[([0-9a-f-]+)\] (received|succeeded|failed|raised|retry)")


def wait_worker_idle(log: Path, timeout: float = 60.0) -> bool:
    """Until the session worker has finished every task it received and the queue is
    empty, twice in a row (tasks sent on commit, such as a run's ``describe_run``, may
    still run when a test has seen what it waited for); False after ``timeout``."""
    import redis

    queue = redis.Redis.from_url(settings.CELERY_BROKER_URL)
    deadline = time.monotonic() + timeout
    quiet = 0
    while time.monotonic() < deadline:
        pending: set[str] = set()
        for task_id, what in _TASK_LINE.findall(log.read_text(errors="replace")):
            (pending.add if what == "received" else pending.discard)(task_id)
        quiet = quiet + 1 if not pending and queue.llen("celery") == 0 else 0
        if quiet >= 2:
            return True
        time.sleep(0.2)
    return False


@pytest.fixture(autouse=True)
def _worker_idle_at_the_end(request):
    """A test that used the session worker ends when the worker is idle: its tasks must
    not write while the test database is flushed (a TRUNCATE then deadlocks with them)."""
    yield
    if "worker_process" in request.fixturenames:
        _, log = request.getfixturevalue("worker_process")
        wait_worker_idle(log)


def wait_for_run(client: APIClient, run_id: str, timeout: float = 120.0) -> dict:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        body = client.get(f"/api/runs/{run_id}/").json()
        if body["status"] in ("succeeded", "failed", "canceled"):
            return body
        time.sleep(0.1)
    raise AssertionError(f"run {run_id} did not finish: {body}")
