"""``manage.py export_archive --user NAME -o out.zip CAPTURE_ID ...``: an archive of the
captures the user may read, written here and now (no worker); prints the summary."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from django.contrib.auth import get_user_model
from django.core.management.base import BaseCommand, CommandError

from archive.errors import ServiceError
from exchange.export import build_archive, parse_capture_ids


class Command(BaseCommand):
    help = "Write an archive (zip) of captures and every record under them."

    def add_arguments(self, parser: Any) -> None:
        parser.add_argument("captures", nargs="+", help="capture ids")
        parser.add_argument(
            "--user", required=True, help="export as this user (what they may read)"
        )
        parser.add_argument("-o", "--output", required=True, help="the zip to write")

    def handle(self, *args: Any, **opts: Any) -> None:
        user = get_user_model().objects.filter(username=opts["user"]).first()
        if user is None:
            raise CommandError(f"--user: no user named {opts['user']!r}")
        try:
            ids = parse_capture_ids(opts["captures"])
            summary = build_archive(user, ids, Path(opts["output"]))
        except ServiceError as exc:
            raise CommandError(exc.message) from None
        self.stdout.write(json.dumps(summary))
