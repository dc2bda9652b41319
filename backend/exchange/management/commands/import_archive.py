"""``manage.py import_archive --user NAME archive.zip`` (or ``--capture ID take.eaf``):
import here and now (no worker); prints the result, or the refusal with exit status 1."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from django.contrib.auth import get_user_model
from django.core.management.base import BaseCommand, CommandError

from archive.errors import ServiceError
from archive.models import Capture
from exchange.importer import import_archive, import_eaf


class Command(BaseCommand):
    help = "Import an archive (zip), or an ELAN file as a manual run of a capture."

    def add_arguments(self, parser: Any) -> None:
        parser.add_argument("file", help="the archive (.zip) or an ELAN file (.eaf)")
        parser.add_argument("--user", required=True, help="the records' new owner")
        parser.add_argument("--capture", help="for an .eaf: the capture it is a run of")

    def handle(self, *args: Any, **opts: Any) -> None:
        user = get_user_model().objects.filter(username=opts["user"]).first()
        if user is None:
            raise CommandError(f"--user: no user named {opts['user']!r}")
        path = Path(opts["file"])
        try:
            if opts["capture"]:
                capture = Capture.objects.filter(pk=opts["capture"]).first()
                if capture is None:
                    raise CommandError(f"--capture: no capture {opts['capture']}")
                run = import_eaf(user, capture, path.read_bytes(), path.name)
                out: dict[str, Any] = {"run": str(run.id), "message": f"added manual run {run.id}"}
            else:
                out = import_archive(path, user, name=path.name)
        except ServiceError as exc:
            raise CommandError(exc.message) from None
        self.stdout.write(json.dumps(out))
