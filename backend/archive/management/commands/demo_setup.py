"""Create the demo login (single-machine default only) and load the demo captures: the
synthetic take with planted primitives and a real one, CMU 86_01 at 30 fps
(backend/archive/demo/README.md says where it comes from and its licence)."""

from __future__ import annotations

import gzip
import io
from pathlib import Path
from typing import Any

from django.conf import settings
from django.contrib.auth import get_user_model
from django.core.management.base import BaseCommand, CommandError

from archive.ingest import create_capture
from archive.models import Capture
from buyofu.synthetic import bvh_text, generate

DEMO_NAME = "buyofu_demo.bvh"
CMU_FILE = Path(__file__).resolve().parents[2] / "demo" / "cmu_86_01_30fps.bvh.gz"
CMU_NAME = "cmu_86_01_30fps.bvh"
CMU_LICENCE = (
    "CMU Graphics Lab Motion Capture Database: free for use in research projects; may be"
    " included in commercially-sold products, not resold directly, even converted"
)
CMU_CITATION = (
    "The data used in this project was obtained from mocap.cs.cmu.edu. The database was"
    " created with funding from NSF EIA-0196217. (Subject 86, trial 01; 120 fps reduced"
    " to 30 fps.)"
)


class Command(BaseCommand):
    help = "Create the demo user demo/demo and load the demo captures (synthetic, CMU 86_01)"

    def handle(self, *args: Any, **options: Any) -> None:
        if not settings.BUYOFU_DEMO_LOGIN:
            raise CommandError(
                "BUYOFU_DEMO_LOGIN is not set: the demo login is for the single-machine default only"
            )
        User = get_user_model()
        user, created = User.objects.get_or_create(username="demo")
        if created:
            user.set_password("demo")
            user.save()
        if not Capture.objects.filter(owner=user, original_name=DEMO_NAME).exists():
            f = io.BytesIO(bvh_text(generate(seconds=60, fps=60, seed=2026)))
            create_capture(
                user,
                f,
                DEMO_NAME,
                metadata={
                    "title": "Synthetic demo take (planted primitives)",
                    "visibility": "public",
                    "genre": "0.1",
                    "performer_romanized": "Synthetic performer",
                    "notes": "made by buyofu.synthetic",
                },
                tags=["demo"],
            )
        if not Capture.objects.filter(owner=user, original_name=CMU_NAME).exists():
            with gzip.open(CMU_FILE, "rb") as packed:
                f = io.BytesIO(packed.read())
            create_capture(
                user,
                f,
                CMU_NAME,
                metadata={
                    "title": "CMU 86_01 (30 fps)",
                    "visibility": "public",
                    "performer_romanized": "CMU subject 86",
                    "place": "CMU Graphics Lab, Pittsburgh",
                    "capture_system": "Vicon (CMU Graphics Lab)",
                    "licence": CMU_LICENCE,
                    "citation": CMU_CITATION,
                    "notes": "a sequence of activities: walking, jumping, punching, kicking …;"
                    " converted from ASF/AMC by buyofu.writers.bvh (see backend/archive/demo/)",
                },
                tags=["demo", "cmu"],
            )
        self.stdout.write("demo login: demo / demo")
