"""Frame rates outside what the analysis can take are refused by every reader, naming
where the rate came from; an override brings a file's bad rate back into range.

Before: a rate of 1e9 fps (``--fps``, a CSV's ``# fps`` line) was taken, and the
anti-alias filter and the resampling to 30 fps grew with it until the machine ran out
of memory (23 GB, then the process was killed); a BVH ``Frame Time`` of 3600 s made
200 frames into 21.6 million analysis frames.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from buyofu.errors import MotionFormatError
from buyofu.readers import read_motion
from buyofu.readers.numbers import FPS_MAX, FPS_MIN, check_fps
from tests.core.test_asf_amc import TINY_AMC, write_pair
from tests.core.test_bvh import SIMPLE as SIMPLE_BVH
from tests.core.test_c3d import write_c3d
from tests.core.test_sensor_csv import SIMPLE as SIMPLE_CSV


@pytest.mark.parametrize("fps", [FPS_MIN, 30.0, FPS_MAX])
def test_the_range_includes_its_ends(fps: float) -> None:
    assert check_fps(fps, "f") == fps


@pytest.mark.parametrize("fps", [0.5, 1e4 + 1, 1e9, float("nan"), float("inf"), -30.0, 0.0])
def test_a_rate_outside_the_range_is_refused(fps: float) -> None:
    with pytest.raises(MotionFormatError) as err:
        check_fps(fps, "f.bvh", "--fps")
    assert err.value.file == "f.bvh" and err.value.where == "--fps"


def bvh(tmp_path: Path) -> Path:
    p = tmp_path / "take.bvh"
    p.write_text(SIMPLE_BVH, encoding="utf-8")
    return p


def test_an_override_out_of_range_is_refused_for_every_format(tmp_path: Path) -> None:
    with pytest.raises(MotionFormatError, match="outside the supported 1 to 10000"):
        read_motion(bvh(tmp_path), units="cm", fps=1e9)
    assert read_motion(bvh(tmp_path), units="cm", fps=FPS_MAX).fps == FPS_MAX


def test_a_c3d_rate_out_of_range_is_named_and_an_override_mends_it(tmp_path: Path) -> None:
    pos = np.random.default_rng(1).normal(size=(4, 3, 3)) * 100
    path = write_c3d(tmp_path / "fast.c3d", ["a", "b", "c"], pos, rate=1e9)
    with pytest.raises(MotionFormatError) as err:
        read_motion(path)
    assert err.value.where == "POINT:RATE"
    assert read_motion(path, fps=100.0).fps == 100.0


def test_a_csv_header_rate_out_of_range_is_named_with_its_line(tmp_path: Path) -> None:
    p = tmp_path / "s.csv"
    p.write_text(SIMPLE_CSV.replace("# fps: 30", "# fps: 1e9"), encoding="utf-8")
    with pytest.raises(MotionFormatError) as err:
        read_motion(p)
    assert err.value.where == "line 1: fps"


def test_a_csv_time_column_rate_out_of_range_is_named(tmp_path: Path) -> None:
    p = tmp_path / "t.csv"
    p.write_text("time,a.x,a.y,a.z\n0,1,2,3\n1e-9,1,2,3\n2e-9,1,2,3\n", encoding="utf-8")
    with pytest.raises(MotionFormatError) as err:
        read_motion(p)
    assert err.value.where.startswith("time column")


def test_an_amc_rate_out_of_range_is_named(tmp_path: Path) -> None:
    amc = TINY_AMC.replace(":DEGREES", ":DEGREES\n:SAMPLES-PER-SECOND 1e9")
    asf_path, amc_path = write_pair(tmp_path, amc=amc)
    with pytest.raises(MotionFormatError) as err:
        read_motion(amc_path, asf=asf_path)
    assert err.value.where == ":SAMPLES-PER-SECOND"
    assert read_motion(amc_path, asf=asf_path, fps=60).fps == 60.0
