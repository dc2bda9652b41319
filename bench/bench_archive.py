"""Archive exchange benchmark (issue 12): the shared takes exported on one installation
and imported into another, as two single-machine installations (SQLite, each its own
BUYOFU_VAR_DIR), with `manage.py export_archive` / `import_archive` (the services the
worker's jobs call, without the broker's round trips).

On installation A: the two CMU BVH takes, the CMU AMC with its ASF, the four DFKI C3D
takes with their marker map are ingested and segmented (paper defaults), three symbols of
four members each are made (86_01 RAM, 13_29.bvh LG, subject1_run1 RAM); the seven are
exported, the zip imported on B, then imported again (nothing added).

Run: `.venv/bin/python bench/bench_archive.py` (about a minute; needs ../shared/data).
Prints a Markdown table and writes bench/out/archive.json. Figures are wall times of the
commands, Django's start-up included (the `start-up` row: `manage.py check`).
"""

from __future__ import annotations

import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
import zipfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
DATA = REPO.parent / "shared" / "data"

SETUP_A = r"""
import io, json
from django.contrib.auth.models import User
from archive.ingest import create_capture
from archive.execution import claim_run, execute_run
from archive.models import Primitive
from symbols.models import Symbol, SymbolMember, SymbolEvent
D = "%(data)s"
u = User.objects.create_user("bench")
takes = [("cmu/86_01.bvh", {}), ("cmu/13_29.bvh", {}), ("cmu/13_29.amc", {"asf": "cmu/13.asf"})]
takes += [(f"dfki/subject1_run{n}.c3d", {"markers": "dfki/markers.json"}) for n in (1, 2, 3, 4)]
ids, runs = [], {}
for name, extra in takes:
    kw = {}
    for key, rel in extra.items():
        kw[key] = open(f"{D}/{rel}", "rb"); kw[key + "_name"] = rel.split("/")[-1]
    with open(f"{D}/{name}", "rb") as f:
        c, r = create_capture(u, f, name.split("/")[-1], **kw)
    assert claim_run(str(r.id), "bench") and execute_run(str(r.id), "bench") == "succeeded"
    ids.append(str(c.id)); runs[name] = r
for name, part, code in (("cmu/86_01.bvh", "RAM", "1.6.40-cmu86-2008-swing-0001"),
                         ("cmu/13_29.bvh", "LG", "1.6.40-cmu13-2008-step-0001"),
                         ("dfki/subject1_run1.c3d", "RAM", "9.1-dfki1-2010-reach-0001")):
    prims = list(Primitive.objects.filter(run=runs[name], part=part).order_by("index")[:4])
    s = Symbol.objects.create(owner=u, part=part, code=code, exemplar=prims[0])
    for p in prims: SymbolMember.objects.create(symbol=s, primitive=p, added_by=u)
    SymbolEvent.objects.create(symbol=s, symbol_uuid=s.id, kind="confirmed", actor=u)
print(json.dumps(ids))
"""


def env_for(var: Path) -> dict[str, str]:
    e = {k: v for k, v in os.environ.items() if k not in ("DATABASE_URL", "CELERY_BROKER_URL")}
    e.update(BUYOFU_VAR_DIR=str(var), BUYOFU_MEDIA_ROOT=str(var / "media"))
    return e


def manage(env: dict[str, str], *args: str) -> tuple[str, float]:
    t0 = time.perf_counter()
    out = subprocess.run(
        [sys.executable, "manage.py", *args], cwd=REPO, env=env, capture_output=True, text=True
    )
    elapsed = time.perf_counter() - t0
    if out.returncode != 0:
        raise SystemExit(f"manage.py {args[0]} failed: {out.stderr[-2000:]}")
    return out.stdout.strip().splitlines()[-1] if out.stdout.strip() else "", elapsed


def main() -> None:
    if not DATA.is_dir():
        raise SystemExit(f"shared data not found at {DATA}")
    out_dir = REPO / "bench" / "out"
    out_dir.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="buyofu-bench-archive-") as tmp:
        a, b = env_for(Path(tmp) / "a"), env_for(Path(tmp) / "b")
        for e in (a, b):
            manage(e, "migrate", "--noinput")
        startup = statistics.median(manage(a, "check")[1] for _ in range(3))
        ids = json.loads(manage(a, "shell", "-c", SETUP_A % {"data": DATA})[0])
        manage(
            b,
            "shell",
            "-c",
            "from django.contrib.auth.models import User; User.objects.create_user('lab2')",
        )
        zpath = Path(tmp) / "archive.zip"
        summary_text, t_export = manage(
            a, "export_archive", "--user", "bench", "-o", str(zpath), *ids
        )
        summary = json.loads(summary_text)
        first_text, t_import = manage(b, "import_archive", str(zpath), "--user", "lab2")
        again_text, t_again = manage(b, "import_archive", str(zpath), "--user", "lab2")
        first, again = json.loads(first_text), json.loads(again_text)
        with zipfile.ZipFile(zpath) as zf:
            unzipped = sum(i.file_size for i in zf.infolist())
            members = len(zf.infolist())
        originals = (
            sum(
                (DATA / rel).stat().st_size
                for rel in ["cmu/86_01.bvh", "cmu/13_29.bvh", "cmu/13_29.amc", "cmu/13.asf"]
                + [f"dfki/subject1_run{n}.c3d" for n in (1, 2, 3, 4)]
            )
            + (DATA / "dfki/markers.json").stat().st_size
        )
        result = {
            "captures": len(ids),
            "originals_bytes": originals,
            "archive_bytes": zpath.stat().st_size,
            "unzipped_bytes": unzipped,
            "members": members,
            "export_summary": summary,
            "export_s": round(t_export, 2),
            "import_s": round(t_import, 2),
            "import_again_s": round(t_again, 2),
            "startup_s": round(startup, 2),
            "first_import": first["added"],
            "again": again["message"],
        }
        shutil.rmtree(Path(tmp) / "a", ignore_errors=True)
    (out_dir / "archive.json").write_text(json.dumps(result, indent=1))
    s = result["export_summary"]
    print("| figure | measured |")
    print("|---|---|")
    print(f"| the seven takes' original files | {originals:,} bytes |")
    print(
        f"| archive | {result['archive_bytes']:,} bytes zipped, {unzipped:,} unzipped, {members} members"
        f" ({s['captures']} captures, {s['runs']} runs, {s['primitives']} primitives, {s['symbols']} symbols) |"
    )
    print(
        f"| `manage.py export_archive` | {t_export:.2f} s ({s['seconds']:.2f} s building the zip) |"
    )
    print(f"| `manage.py import_archive` on the other installation | {t_import:.2f} s |")
    print(f"| the same archive again | {t_again:.2f} s: {again['message']} |")
    print(f"| start-up of a `manage.py` command (`check`, median of 3) | {startup:.2f} s |")


if __name__ == "__main__":
    main()
