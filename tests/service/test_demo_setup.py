"""`manage.py demo_setup` (run by `make run`): the demo login, the synthetic take and the
real one shipped in backend/archive/demo/ (CMU 86_01 at 30 fps), loaded once."""

from __future__ import annotations

import gzip

import numpy as np
import pytest
from django.core.management import call_command

from archive.management.commands.demo_setup import CMU_FILE, CMU_NAME, DEMO_NAME
from archive.models import Capture
from buyofu.readers import read_motion

pytestmark = pytest.mark.django_db


def test_demo_setup_loads_the_synthetic_and_the_cmu_take_once(settings):
    settings.BUYOFU_DEMO_LOGIN = True
    call_command("demo_setup")
    call_command("demo_setup")  # a second run adds nothing
    names = sorted(Capture.objects.values_list("original_name", flat=True))
    assert names == sorted([DEMO_NAME, CMU_NAME])
    cmu = Capture.objects.get(original_name=CMU_NAME)
    assert cmu.format == "bvh" and cmu.fps == pytest.approx(30.0)
    assert cmu.n_frames == 1145 and cmu.visibility == "public"
    assert "rhumerus" in cmu.skeleton["names"]
    assert "mocap.cs.cmu.edu" in cmu.citation and cmu.licence
    assert cmu.runs.count() == 1  # its first run, queued like an upload's


def test_the_shipped_demo_take_is_the_shared_original_at_a_quarter_of_the_frames(
    shared_data, tmp_path
):
    original = read_motion(shared_data / "cmu" / "86_01.amc", asf=shared_data / "cmu" / "86.asf")
    path = tmp_path / "demo.bvh"
    path.write_bytes(gzip.decompress(CMU_FILE.read_bytes()))
    demo = read_motion(path)
    assert demo.fps == pytest.approx(original.fps / 4)
    assert demo.n_frames == len(range(0, original.n_frames, 4))
    idx = [original.names.index(n) for n in demo.names]
    diff = np.abs(demo.positions - original.positions[::4][:, idx])
    assert np.nanmax(diff) < 0.001  # metres: the written take is the original within 1 mm
