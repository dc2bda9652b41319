"""The upload size limit is enforced while the body streams in, and the web process's
memory does not grow with the file (issue 10, item 8). Real processes: `manage.py
runserver` and a worker on the SQLite default (bench/load_uploads.py's Stack).

Before: Django spooled the whole body to a temporary file and the view compared the size
afterwards (with the temporary folder on a 2 MB tmpfs, a 3 MB upload over a 1 MB limit
answered 500 "No space left on device", not 413), and the web process read the take
itself (a 130 MB BVH: 733 MB peak; bench/upload_memory.py).
"""

from __future__ import annotations

import subprocess

import pytest

from bench.load_uploads import _RUN_OWNER, Stack, Upload, drain, post_upload, sqlite_env
from bench.upload_memory import big_bvh, peak_rss_mb

pytestmark = pytest.mark.slow

LIMIT = 1024**2


@pytest.fixture
def tmpfs(tmp_path):
    folder = tmp_path / "uploads-tmp"
    folder.mkdir()
    proc = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", "size=2m", "tmpfs", str(folder)],
        capture_output=True,
        text=True,
    )
    if proc.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here ({proc.stderr.strip() or proc.returncode})")
    yield folder
    subprocess.run(["umount", str(folder)], check=True)


@pytest.fixture
def limited_stack(tmp_path, tmpfs):
    env = sqlite_env(tmp_path / "var")
    env.update(
        BUYOFU_MAX_UPLOAD_BYTES=str(LIMIT),
        DJANGO_DATA_UPLOAD_MAX_MEMORY_SIZE="65536",
        BUYOFU_UPLOAD_TEMP_DIR=str(tmpfs),
    )
    stack = Stack(env, tmp_path)
    try:
        yield stack.start(n_workers=1), tmpfs
    finally:
        stack.stop()


def count(stack: Stack) -> object:
    return stack.db(
        "import json; from archive.models import Capture, SegmentationRun as R;"
        "print(json.dumps([Capture.objects.count(), R.objects.count()]))"
    )


def test_a_body_over_the_limit_is_refused_413_before_it_is_spooled(limited_stack):
    stack, tmp = limited_stack
    body = b"HIERARCHY\n" + b"0" * (3 * LIMIT)
    a = post_upload(
        stack.port, stack.tokens["loader"], Upload("loader", {"file": ("big.bvh", body)})
    )
    assert a.status == 413, a.body
    assert "BUYOFU_MAX_UPLOAD_BYTES" in a.body["detail"] and a.body["limit"] == LIMIT
    assert list(tmp.iterdir()) == []
    assert count(stack) == [0, 0]


def test_a_file_passing_the_limit_while_it_streams_is_refused_413(limited_stack):
    stack, tmp = limited_stack
    body = b"HIERARCHY\n" + b"0" * (LIMIT + 1000)  # the body is within the allowance
    a = post_upload(
        stack.port, stack.tokens["loader"], Upload("loader", {"file": ("cut.bvh", body)})
    )
    assert a.status == 413, a.body
    assert a.body["detail"].startswith("cut.bvh: over the limit of 1048576 bytes")
    assert list(tmp.iterdir()) == []
    assert count(stack) == [0, 0]


def test_a_file_under_the_limit_is_still_read_and_segmented(limited_stack):
    from buyofu.synthetic import bvh_text, generate

    stack, _ = limited_stack
    data = bvh_text(generate(4.0, 30.0, seed=3))
    assert len(data) < LIMIT
    a = post_upload(
        stack.port, stack.tokens["loader"], Upload("loader", {"file": ("ok.bvh", data)})
    )
    assert a.status == 201, a.body
    rid = a.body["first_run"]["id"]
    _RUN_OWNER[rid] = "loader"
    assert drain(stack, [rid], 120)[rid]["status"] == "succeeded"


def test_the_web_process_does_not_grow_with_a_large_upload(tmp_path):
    """A 40 MB BVH (over BUYOFU_UPLOAD_INLINE_READ_BYTES): the web process's peak resident
    size grows by less than the file's size (it grew by 306 MB for a 38 MB file
    when the web process read the take itself)."""
    path = big_bvh(tmp_path, 40)
    size_mb = path.stat().st_size / 1024**2
    stack = Stack(sqlite_env(tmp_path / "var"), tmp_path)
    try:
        stack.start(n_workers=1)
        assert stack.server is not None
        before = peak_rss_mb(stack.server.pid)
        up = Upload("loader", {"file": (path.name, path.read_bytes())})
        a = post_upload(stack.port, stack.tokens["loader"], up)
        assert a.status == 201, a.body
        assert a.body["capture"]["n_frames"] > 0 and a.body["summary"]["format"] == "bvh"
        rid = a.body["first_run"]["id"]
        _RUN_OWNER[rid] = "loader"
        assert drain(stack, [rid], 600)[rid]["status"] == "succeeded"
        grown = peak_rss_mb(stack.server.pid) - before
        print(f"{size_mb:.0f} MB BVH: the web process's peak grew by {grown:.0f} MB")
        assert grown < size_mb
    finally:
        stack.stop()
