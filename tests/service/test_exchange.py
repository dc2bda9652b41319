"""Archive exchange: export → import into a second database (record by record), the EAF
with pympi, the MPEG-7 layout, hostile archives refused with nothing changed."""

from __future__ import annotations

import datetime as dt
import hashlib
import io
import json
import os
import re
import stat
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import psycopg
import pytest
from django.conf import settings
from django.db import connection
from psycopg.types.string import TextLoader

from archive.models import Capture, Primitive, SegmentationRun, Tag
from archive.runs import create_manual_run
from buyofu.body import PARTS
from exchange import manifest as mf
from exchange.export import build_archive
from exchange.importer import ArchiveRefused, import_archive, import_eaf
from exchange.mpeg7 import NS, RATE, read_mpeg7, xml_id
from notations.models import Notation, NotationItem
from symbols.models import Symbol, SymbolEvent, SymbolMember
from tests.service.conftest import REPO, uses_real_services
from tests.service.test_api import make_capture, run_now

pytestmark = pytest.mark.django_db


def make_symbols(owner, run: SegmentationRun, visibility: str = "internal") -> list[Symbol]:
    """Two symbols on the run's RAM and LG primitives, with members and history."""
    out = []
    for part, code in (
        ("RAM", "1.6.40-kikuyo-2004-sagari-0001"),
        ("LG", "1.6.40-kikuyo-2004-fumi-0001"),
    ):
        prims = list(Primitive.objects.filter(run=run, part=part).order_by("index")[:3])
        assert prims, part
        sym = Symbol.objects.create(
            owner=owner,
            visibility=visibility,
            part=part,
            code=code,
            title_ja="下がり" if part == "RAM" else "踏み",
            title_en="lowering" if part == "RAM" else "stamp",
            description_ja="説明",
            description_en="a description",
            exemplar=prims[0],
        )
        for p in prims:
            SymbolMember.objects.create(symbol=sym, primitive=p, added_by=owner)
        SymbolEvent.objects.create(
            symbol=sym, symbol_uuid=sym.id, kind="created", actor=owner, data={"code": code}
        )
        SymbolEvent.objects.create(
            symbol=sym,
            symbol_uuid=sym.id,
            kind="renamed",
            actor=owner,
            data={"old": "x", "new": code},
        )
        out.append(sym)
    return out


@pytest.fixture
def world(owner):
    a, run_a = make_capture(
        owner,
        "private",
        seed=21,
        title="藤娘 take 1",
        performer_name="西川 菊代",
        performer_romanized="Kikuyo Nishikawa",
        genre="1.6.40",
        capture_date=dt.date(2004, 5, 6),
        notes="notes ✓",
    )
    a.tags.set([Tag.objects.create(name="kata"), Tag.objects.create(name="藤娘")])
    run_a = run_now(run_a)
    assert run_a.status == "succeeded"
    manual = create_manual_run(a, owner, {"RAM": {"boundaries": [20, 70]}})
    b, run_b = make_capture(owner, "internal", seed=22, title="second")
    run_b = run_now(run_b)
    symbols = make_symbols(owner, run_a)
    notation = make_notation(owner, symbols, run_a)
    return {
        "a": a,
        "b": b,
        "run_a": run_a,
        "manual": manual,
        "run_b": run_b,
        "symbols": symbols,
        "notation": notation,
    }


def make_notation(owner, symbols: list[Symbol], run: SegmentationRun) -> Notation:
    """A score: the legs symbol twice (the second stretched), the arm symbol, a single
    primitive on the head lane."""
    ram, lg = symbols
    head = Primitive.objects.filter(run=run, part="HD").order_by("index").first()
    n = Notation.objects.create(owner=owner, visibility="internal", title="藤娘 score", fps=30.0)
    for part, start, length, sym, prim in (
        ("LG", 0, 30, lg, None),
        ("LG", 30, 45, lg, None),
        ("RAM", 5, 40, ram, None),
        ("HD", 0, 20, None, head),
    ):
        NotationItem.objects.create(
            notation=n, part=part, start=start, length=length, symbol=sym, primitive=prim
        )
    return n


def export(user, captures, tmp_path: Path, name="archive.zip") -> Path:
    path = tmp_path / name
    build_archive(user, [c.id for c in captures], path)
    return path


# --- the zip and its manifest ------------------------------------------------------------


def test_the_archive_holds_the_manifest_the_originals_and_the_derived_files(world, owner, tmp_path):
    path = export(owner, [world["a"], world["b"]], tmp_path)
    with zipfile.ZipFile(path) as zf:
        names = set(zf.namelist())
        manifest = json.loads(zf.read("manifest.json"))
        assert manifest["format"] == "buyofu-archive" and manifest["format_version"] == 1
        assert not mf.schema_errors(manifest)
        a = world["a"]
        rec = next(c for c in manifest["captures"] if c["id"] == str(a.id))
        original = a.files.get(role="main")
        with original.file.open("rb") as f:
            raw = f.read()
        member = rec["files"][0]["path"]
        assert zf.read(member) == raw  # byte for byte
        assert rec["files"][0]["sha256"] == hashlib.sha256(raw).hexdigest()
        assert rec["title"] == "藤娘 take 1" and rec["capture_date"] == "2004-05-06"
        assert rec["chosen_run"] == str(world["run_a"].id)  # the current run, not the manual one
        for suffix in (".eaf", ".mpeg7.xml", ".csv"):
            assert f"captures/{a.id}/take21{suffix}" in names
        listed = {m["path"] for m in manifest["members"]}
        assert listed == names - {"manifest.json"}
        for m in manifest["members"]:
            assert hashlib.sha256(zf.read(m["path"])).hexdigest() == m["sha256"]
    runs = {r["id"]: r for r in manifest["runs"]}
    assert set(runs) == {str(world["run_a"].id), str(world["manual"].id), str(world["run_b"].id)}
    auto = runs[str(world["run_a"].id)]
    assert auto["method"] == world["run_a"].method and auto["params"] == world["run_a"].params
    assert auto["algorithm_version"] == world["run_a"].algorithm_version
    assert auto["result"] == world["run_a"].result
    assert (
        len(manifest["primitives"])
        == Primitive.objects.filter(capture__in=[world["a"], world["b"]]).count()
    )
    syms = {s["code"]: s for s in manifest["symbols"]}
    assert len(syms) == 2 and [
        e["kind"] for e in syms["1.6.40-kikuyo-2004-sagari-0001"]["events"]
    ] == ["created", "renamed"]
    assert len(syms["1.6.40-kikuyo-2004-sagari-0001"]["members"]) == 3
    (score,) = manifest["notations"]
    assert score["id"] == str(world["notation"].id) and score["title"] == "藤娘 score"
    assert [(i["part"], i["start"], i["length"]) for i in score["items"]] == [
        ("HD", 0, 20),
        ("LG", 0, 30),
        ("LG", 30, 45),
        ("RAM", 5, 40),
    ]
    assert score["exports"]["mpeg7"] in names
    # a BVH clip per primitive that belongs to a symbol, reading back as that stretch
    from buyofu.readers import read_motion

    clips = rec["exports"]["clips"]
    assert len(clips) == 6 and rec["exports"]["clips_skipped"] is None
    member_prims = {str(m.primitive_id) for m in SymbolMember.objects.filter(primitive__capture=a)}
    assert {c["primitive"] for c in clips} == member_prims
    full = read_motion(Path(settings.MEDIA_ROOT, a.files.get(role="main").file.name))
    with zipfile.ZipFile(path) as zf:
        for clip in clips:
            p = Primitive.objects.get(pk=clip["primitive"])
            (tmp_path / "clip.bvh").write_bytes(zf.read(clip["path"]))
            back = read_motion(tmp_path / "clip.bvh")
            assert back.n_frames == p.end_frame - p.start_frame
            assert np.allclose(
                back.positions, full.positions[p.start_frame : p.end_frame], atol=1e-4
            )


def test_the_schema_names_every_column_of_every_exported_model():
    defs = mf.schema()["$defs"]
    from archive.models import CaptureFile

    for model, name in (
        (Capture, "capture"),
        (SegmentationRun, "run"),
        (Primitive, "primitive"),
        (Symbol, "symbol"),
        (SymbolEvent, "symbol_event"),
        (Notation, "notation"),
        (NotationItem, "notation_item"),
    ):
        props = set(defs[name]["properties"])
        missing = {f.name for f in mf.plain_fields(model)} - props
        assert not missing, (name, missing)
    assert {f.name for f in CaptureFile._meta.concrete_fields} - {"capture", "file"} <= set(
        defs["capture_file"]["properties"]
    )


def test_the_schema_is_served_by_the_api(client):
    r = client.get("/api/archive-schema/")
    assert r.status_code == 200 and r["Content-Type"].startswith("application/schema+json")
    assert r.json()["properties"]["format"] == {"const": "buyofu-archive"}


def test_an_export_holds_only_what_its_requester_may_read(world, owner, other, tmp_path):
    # other sees the internal capture b, not the private a; the symbols are on a's primitives
    path = export(other, [world["a"], world["b"]], tmp_path)
    with zipfile.ZipFile(path) as zf:
        manifest = json.loads(zf.read("manifest.json"))
        assert not [n for n in zf.namelist() if str(world["a"].id) in n]
    assert [c["id"] for c in manifest["captures"]] == [str(world["b"].id)]
    assert {r["capture"] for r in manifest["runs"]} == {str(world["b"].id)}
    assert manifest["symbols"] == []


def test_a_private_symbol_of_someone_else_is_left_out(world, owner, other, tmp_path):
    b = world["b"]
    prim = Primitive.objects.filter(run=world["run_b"], part="RAM").first()
    theirs = Symbol.objects.create(
        owner=owner, visibility="private", part="RAM", code="secret-code"
    )
    SymbolMember.objects.create(symbol=theirs, primitive=prim)
    path = export(other, [b], tmp_path)
    with zipfile.ZipFile(path) as zf:
        manifest = json.loads(zf.read("manifest.json"))
        eaf = zf.read(f"captures/{b.id}/take22.eaf")
    assert manifest["symbols"] == [] and b"secret-code" not in eaf
    mine = export(owner, [b], tmp_path, "mine.zip")
    with zipfile.ZipFile(mine) as zf:
        assert [s["code"] for s in json.loads(zf.read("manifest.json"))["symbols"]] == [
            "secret-code"
        ]


# --- ELAN and MPEG-7 ---------------------------------------------------------------------


def test_the_eaf_opens_with_pympi_with_one_tier_per_part_and_the_symbol_codes(
    world, owner, tmp_path
):
    import pympi

    a, run = world["a"], world["run_a"]
    path = export(owner, [a], tmp_path)
    with zipfile.ZipFile(path) as zf:
        (tmp_path / "a.eaf").write_bytes(zf.read(f"captures/{a.id}/take21.eaf"))
    eaf = pympi.Elan.Eaf(str(tmp_path / "a.eaf"))
    available = [p for p, pr in run.result["parts"].items() if pr.get("available")]
    assert sorted(eaf.get_tier_names()) == sorted(available)
    ram = sorted(eaf.get_annotation_data_for_tier("RAM"))
    prims = list(Primitive.objects.filter(run=run, part="RAM").order_by("index"))
    assert len(ram) == len(prims)
    for (start, end, value), p in zip(ram, prims, strict=True):
        assert (start, end) == (round(p.start_s * 1000), round(p.end_s * 1000))
        member = SymbolMember.objects.filter(primitive=p).first()
        assert value == (member.symbol.code if member else "")
    assert sum(1 for *_, v in ram if v == "1.6.40-kikuyo-2004-sagari-0001") == 3
    cv = (
        eaf.get_cv_entries("buyofu-symbols")
        if hasattr(eaf, "get_cv_entries")
        else eaf.controlled_vocabularies["buyofu-symbols"][1]
    )
    codes = {values[0][0] for values, _ in cv.values()}
    assert codes == {"1.6.40-kikuyo-2004-sagari-0001", "1.6.40-kikuyo-2004-fumi-0001"}
    lt = eaf.linguistic_types["buyofu-primitive"]
    assert lt["CONTROLLED_VOCABULARY_REF"] == "buyofu-symbols"


def test_an_eaf_corrected_in_elan_imports_as_a_manual_run(world, owner, tmp_path):
    import pympi

    a = world["a"]
    path = export(owner, [a], tmp_path)
    with zipfile.ZipFile(path) as zf:
        (tmp_path / "a.eaf").write_bytes(zf.read(f"captures/{a.id}/take21.eaf"))
    eaf = pympi.Elan.Eaf(str(tmp_path / "a.eaf"))
    # the curator keeps only RAM, with new boundaries at 1.0 s and 2.5 s
    for tier in list(eaf.get_tier_names()):
        eaf.remove_tier(tier)
    eaf.add_tier("RAM", ling="buyofu-primitive")
    end_ms = round(a.duration_s * 1000)
    for s, e in ((0, 1000), (1000, 2500), (2500, end_ms)):
        eaf.add_annotation("RAM", s, e, "")
    pympi.Elan.to_eaf(str(tmp_path / "fixed.eaf"), eaf)
    before = SegmentationRun.objects.count()
    warned: list[str] = []
    run = import_eaf(owner, a, (tmp_path / "fixed.eaf").read_bytes(), "fixed.eaf", warned)
    assert SegmentationRun.objects.count() == before + 1
    assert run.kind == "manual" and run.source == "ELAN fixed.eaf"
    assert run.result["parts"]["RAM"]["boundaries"] == [round(a.fps), round(2.5 * a.fps)]
    assert list(run.result["parts"]) == ["RAM"]
    assert warned == []  # it links this take's file


def test_an_eaf_of_another_take_imports_with_a_warning_naming_both_files(world, owner, tmp_path):
    # an ELAN file exported for take B and imported onto take A said nothing
    a, b = world["a"], world["b"]
    assert a.original_name != b.original_name
    with zipfile.ZipFile(export(owner, [a], tmp_path)) as zf:
        data = zf.read(f"captures/{a.id}/take21.eaf")
    linked = data.replace(
        a.original_name.encode(), b"other_take.bvh"
    )  # as if exported from another take
    warned: list[str] = []
    import_eaf(owner, a, linked, "b.eaf", warned)
    assert warned == [
        f"b.eaf: the ELAN file links the media 'other_take.bvh', not this capture's file"
        f" {a.original_name!r}: it may be of another take"
    ]
    # the same take as ELAN may write it: an absolute URL, escaped, in another case
    name = a.original_name
    url = f"file:///C:/My%20takes/{name.upper().replace(' ', '%20')}".encode()
    same = re.sub(rb'MEDIA_URL="[^"]*"', b'MEDIA_URL="' + url + b'"', data)
    same = re.sub(rb' RELATIVE_MEDIA_URL="[^"]*"', b"", same)
    warned = []
    import_eaf(owner, a, same, "d.eaf", warned)
    assert warned == [], warned
    nolink = re.sub(rb"<MEDIA_DESCRIPTOR[^>]*/>", b"", data)
    warned = []
    import_eaf(owner, a, nolink, "c.eaf", warned)
    assert warned == []  # nothing linked: nothing to say


def test_an_eaf_with_entities_is_refused(world, owner):
    bomb = b'<?xml version="1.0"?><!DOCTYPE x [<!ENTITY a "aaaa">]><ANNOTATION_DOCUMENT>&a;</ANNOTATION_DOCUMENT>'
    with pytest.raises(Exception) as exc:
        import_eaf(owner, world["a"], bomb, "bomb.eaf")
    assert "bomb.eaf" in str(exc.value) and "entities" in str(exc.value)


def test_the_mpeg7_has_the_editors_layout_at_30_fps(world, owner, tmp_path):
    from lxml import etree

    a, run = world["a"], world["run_a"]
    path = export(owner, [a], tmp_path)
    with zipfile.ZipFile(path) as zf:
        data = zf.read(f"captures/{a.id}/take21.mpeg7.xml")
    root = etree.fromstring(data)
    assert root.tag == f"{{{NS}}}Mpeg7"
    xsi = "http://www.w3.org/2001/XMLSchema-instance"
    assert root.get(f"{{{xsi}}}schemaLocation").endswith("Mpeg7-2001.xsd")
    ns = {"m": NS}
    descs = root.findall("m:Description", ns)
    assert [d.get(f"{{{xsi}}}type") for d in descs] == ["MediaDescriptionType", "ContentEntityType"]
    creator = descs[0].find("m:MediaInformation/m:Header/m:Creator", ns)
    assert creator.findtext("m:Role/m:Name", namespaces=ns) == "ContentsDescriptor"
    assert creator.findtext("m:Agent/m:Name/m:FamilyName", namespaces=ns) == "owner"
    settings_ = {
        s.get("name"): s.get("value") for s in creator.findall("m:Instrument/m:Setting", ns)
    }
    assert settings_ == {"rate": "30", "sensors": str(a.n_points)}
    assert creator.findtext("m:Instrument/m:Tool/m:Name", namespaces=ns).startswith(
        "Buyo-fu Archive"
    )
    video = descs[1].find("m:MultimediaContent", ns)
    assert video.get(f"{{{xsi}}}type") == "VideoType"
    creation = video.find("m:Video/m:CreationInformation/m:Creation", ns)
    assert creation.findtext("m:Title", namespaces=ns) == "藤娘 take 1"
    contact = creation.find("m:Creator/m:Agent/m:Contact", ns)
    assert contact.get(f"{{{xsi}}}type") == "PersonType"
    assert contact.findtext("m:Name/m:GivenName", namespaces=ns) == "Kikuyo"
    assert contact.findtext("m:Name/m:FamilyName", namespaces=ns) == "Nishikawa"
    parts = video.findall("m:Video/m:TemporalDecomposition/m:VideoSegment", ns)
    available = [p for p in PARTS if run.result["parts"].get(p, {}).get("available")]
    assert [p.get("id") for p in parts] == available
    ids = [el.get("id") for el in root.iter() if el.get("id")]
    assert len(ids) == len(set(ids))  # unique
    assert all(etree.QName(i).localname == i for i in ids)  # names
    ram = next(p for p in parts if p.get("id") == "RAM")
    segs = ram.findall("m:TemporalDecomposition/m:VideoSegment", ns)
    prims = list(Primitive.objects.filter(run=run, part="RAM").order_by("index"))
    assert len(segs) == len(prims)
    for seg, p in zip(segs, prims, strict=True):
        start = round(p.start_s * RATE)
        assert seg.findtext("m:MediaTime/m:MediaTimePoint", namespaces=ns) == f"{start}F30"
        n = round(p.end_s * RATE) - start
        assert seg.findtext("m:MediaTime/m:MediaDuration", namespaces=ns) == f"PT{n}N30F"
        assert (
            seg.find("m:CreationInformation/m:Creation/m:Abstract/m:FreeTextAnnotation", ns)
            is not None
        )
    # read back: the codes, repeated within the part, come back from the annotation
    back = read_mpeg7(data)
    assert back["rate"] == 30 and back["sensors"] == a.n_points
    codes = [s["code"] for s in back["parts"]["RAM"] if s["code"]]
    assert codes == ["1.6.40-kikuyo-2004-sagari-0001"] * 3
    assert [s["id"] for s in back["parts"]["RAM"][:3]] == [
        "S_1.6.40-kikuyo-2004-sagari-0001",
        "S_1.6.40-kikuyo-2004-sagari-0001-2",
        "S_1.6.40-kikuyo-2004-sagari-0001-3",
    ]
    assert back["parts"]["RAM"][3]["primitive"] == str(prims[3].id)


def test_xml_ids_follow_the_documented_rule():
    taken = {"RAM"}
    assert xml_id("RAM", taken) == "RAM-2"
    assert xml_id("1.6.40-a b", taken) == "S_1.6.40-a_b"
    assert xml_id("kata/舞", taken) == "kata__"
    assert xml_id("", taken) == "_"


# --- a second installation: every field of every record ----------------------------------

TABLES = {
    # table: (key column, columns that differ by design and how they are checked)
    "archive_capture": ("id", {"owner_id": "importer", "motion_file": "file"}),
    "archive_capturefile": ("id", {"file": "file"}),
    "archive_segmentationrun": ("id", {"created_by_id": "importer"}),
    "archive_primitive": ("id", {}),
    "symbols_symbol": ("id", {"owner_id": "importer", "suggestion_id": "null"}),
    "symbols_symbolmember": ("primitive_id", {"id": "auto", "added_by_id": "importer"}),
    "symbols_symbolevent": ("id", {"actor_id": "importer"}),
    "notations_notation": ("id", {"owner_id": "importer"}),
    "notations_notationitem": ("id", {}),
}


def _rows(cur, table: str, key: str) -> dict:
    cur.execute(f"SELECT * FROM {table}")  # noqa: S608 (our table names)
    cols = [d[0] for d in cur.description]
    return {row[cols.index(key)]: dict(zip(cols, row, strict=True)) for row in cur.fetchall()}


def _manage(env: dict, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "manage.py", *args],
        cwd=REPO,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )


@pytest.fixture
def second_installation(tmp_path):
    """Another database and media folder, migrated by `manage.py migrate` in a process of
    its own, with a user `importer`."""
    if not uses_real_services():
        pytest.skip("the second installation is a PostgreSQL database: run with DATABASE_URL")
    db = connection.settings_dict
    name = f"{db['NAME']}_second"
    admin = dict(
        host=db["HOST"] or "127.0.0.1",
        port=db["PORT"] or 5432,
        user=db["USER"],
        password=db["PASSWORD"] or None,
    )
    with psycopg.connect(dbname="postgres", autocommit=True, **admin) as c:
        c.execute(f'DROP DATABASE IF EXISTS "{name}"')
        c.execute(f'CREATE DATABASE "{name}"')
    media = tmp_path / "second-media"
    media.mkdir()
    env = dict(os.environ)
    env.update(
        DATABASE_URL=f"postgres://{db['USER']}:{db['PASSWORD'] or ''}@{admin['host']}:{admin['port']}/{name}",
        BUYOFU_MEDIA_ROOT=str(media),
        BUYOFU_VAR_DIR=str(tmp_path / "second-var"),
    )
    r = _manage(env, "migrate", "--noinput")
    assert r.returncode == 0, r.stderr[-2000:]
    r = _manage(
        env,
        "shell",
        "-c",
        "from django.contrib.auth.models import User; User.objects.create_user('importer')",
    )
    assert r.returncode == 0, r.stderr[-2000:]
    yield env, name, admin, media
    with psycopg.connect(dbname="postgres", autocommit=True, **admin) as c:
        c.execute(f'DROP DATABASE IF EXISTS "{name}" WITH (FORCE)')


@pytest.mark.slow
def test_an_archive_imported_into_a_second_installation_has_every_record_field_for_field(
    world, owner, tmp_path, second_installation
):
    env, name, admin, media = second_installation
    path = export(owner, [world["a"], world["b"]], tmp_path)
    r = _manage(env, "import_archive", str(path), "--user", "importer")
    assert r.returncode == 0, r.stderr[-2000:]
    first = json.loads(r.stdout.strip().splitlines()[-1])
    assert first["added"]["captures"] == 2 and first["added"]["symbols"] == 2
    assert first["added"]["notations"] == 1
    with psycopg.connect(dbname=name, **admin) as there, connection.cursor() as here:
        # JSON columns as PostgreSQL's text of them, as Django's cursor gives them
        there.adapters.register_loader("jsonb", TextLoader)
        tc = there.cursor()
        tc.execute("SELECT id FROM auth_user WHERE username = 'importer'")
        importer_id = tc.fetchone()[0]
        compared = 0
        for table, (key, special) in TABLES.items():
            mine, theirs = _rows(here, table, key), _rows(tc, table, key)
            assert set(theirs) == set(mine), table  # the same records, no more (no new run)
            assert mine, table
            for k, row in mine.items():
                other_row = theirs[k]
                for col, value in row.items():
                    how = special.get(col)
                    if how == "importer":
                        assert other_row[col] == (importer_id if value is not None else None), (
                            table,
                            col,
                        )
                    elif how == "null":
                        assert other_row[col] is None
                    elif how == "file":
                        if value:
                            a = Path(settings.MEDIA_ROOT, value).read_bytes()
                            b = (media / other_row[col]).read_bytes()
                            assert a == b, (table, col)
                    elif how == "auto":
                        continue
                    else:
                        assert other_row[col] == value, (table, k, col, value, other_row[col])
                    compared += 1
        here.execute(
            "SELECT c.id, t.name FROM archive_capture_tags ct JOIN archive_tag t ON t.id = ct.tag_id"
            " JOIN archive_capture c ON c.id = ct.capture_id"
        )
        tags_here = sorted(here.fetchall())
        tc.execute(
            "SELECT c.id, t.name FROM archive_capture_tags ct JOIN archive_tag t ON t.id = ct.tag_id"
            " JOIN archive_capture c ON c.id = ct.capture_id"
        )
        assert sorted(tc.fetchall()) == tags_here and len(tags_here) == 2
        tc.execute("SELECT kind, record_id, users FROM exchange_provenance WHERE kind = 'capture'")
        prov = {row[1]: json.loads(row[2]) for row in tc.fetchall()}
        assert prov == {world["a"].id: {"owner": "owner"}, world["b"].id: {"owner": "owner"}}
    assert compared > 500
    # the same archive twice adds nothing, and says so
    r = _manage(env, "import_archive", str(path), "--user", "importer")
    assert r.returncode == 0, r.stderr[-2000:]
    second = json.loads(r.stdout.strip().splitlines()[-1])
    assert not any(second["added"].values()) and second["message"].startswith("nothing added")
    assert second["existing"]["captures"] == 2


# --- hostile archives --------------------------------------------------------------------


def _snapshot() -> tuple:
    counts = tuple(
        m.objects.count()
        for m in (Capture, SegmentationRun, Primitive, Symbol, SymbolMember, SymbolEvent)
    )
    media = Path(settings.MEDIA_ROOT)
    files = sorted(str(p.relative_to(media)) for p in media.rglob("*") if p.is_file())
    from exchange.models import Provenance

    return counts, Provenance.objects.count(), files


def _rewrite(src: Path, dst: Path, change) -> Path:
    """A copy of the archive with ``change(name, data) -> [(ZipInfo | name, data), ...]``."""
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w", zipfile.ZIP_DEFLATED) as zout:
        for info in zin.infolist():
            for target, data in change(info.filename, zin.read(info)):
                zout.writestr(target, data)
    return dst


def _with_manifest(src: Path, dst: Path, edit) -> Path:
    def change(name, data):
        if name == "manifest.json":
            m = json.loads(data)
            edit(m)
            return [(name, json.dumps(m))]
        return [(name, data)]

    return _rewrite(src, dst, change)


def _hostile(kind: str, good: Path, tmp: Path, world) -> tuple[Path, str, str]:
    """The archive, the member the refusal must name, and words of its reason."""
    dst = tmp / f"{kind}.zip"
    if kind == "dotdot":
        return (
            _rewrite(
                good,
                dst,
                lambda n, d: [(n, d)] + ([("../evil.txt", b"x")] if n == "manifest.json" else []),
            ),
            "../evil.txt",
            "'..'",
        )
    if kind == "absolute":
        return (
            _rewrite(
                good,
                dst,
                lambda n, d: [(n, d)] + ([("/etc/evil", b"x")] if n == "manifest.json" else []),
            ),
            "/etc/evil",
            "absolute",
        )
    if kind == "link":
        info = zipfile.ZipInfo("captures/link")
        info.create_system = 3
        info.external_attr = (stat.S_IFLNK | 0o777) << 16
        return (
            _rewrite(
                good,
                dst,
                lambda n, d: [(n, d)] + ([(info, b"/etc/passwd")] if n == "manifest.json" else []),
            ),
            "captures/link",
            "link",
        )
    if kind == "member_too_large":
        return good, "take21.bvh", "BUYOFU_ARCHIVE_MAX_MEMBER_BYTES"
    if kind == "bomb":
        bomb = tmp / "bomb.zip"
        with zipfile.ZipFile(good) as zin, zipfile.ZipFile(bomb, "w", zipfile.ZIP_DEFLATED) as zout:
            for info in zin.infolist():
                zout.writestr(info.filename, zin.read(info))
            for i in range(4):
                zout.writestr(f"zeros{i}.bin", b"\0" * (8 * 1024**2))  # 8 MiB each, ~8 KiB zipped
        return bomb, "zeros", "decompression bomb"
    if kind == "schema":
        return (
            _with_manifest(good, dst, lambda m: m["captures"][0].__setitem__("fps", "fast")),
            "manifest.json",
            "captures[0].fps",
        )
    if kind == "version":
        return (
            _with_manifest(good, dst, lambda m: m.__setitem__("format_version", 99)),
            "manifest.json",
            "format_version 99",
        )
    if kind == "sha":

        def change(name, data):
            if name.endswith("take21.bvh"):
                return [(name, data.replace(b"MOTION", b"MOTIOM"))]
            return [(name, data)]

        return _rewrite(good, dst, change), "take21.bvh", "SHA-256"
    if kind == "unlisted":
        return (
            _rewrite(
                good,
                dst,
                lambda n, d: [(n, d)] + ([("extra.txt", b"x")] if n == "manifest.json" else []),
            ),
            "extra.txt",
            "not listed in the manifest",
        )
    if kind == "truncated":
        dst.write_bytes(good.read_bytes()[: good.stat().st_size // 2])
        return dst, "truncated.zip", "not a zip archive"
    raise AssertionError(kind)


HOSTILE = [
    "dotdot",
    "absolute",
    "link",
    "member_too_large",
    "bomb",
    "schema",
    "version",
    "sha",
    "unlisted",
    "truncated",
]


@pytest.mark.parametrize("kind", HOSTILE)
def test_a_hostile_archive_is_refused_naming_the_member_and_nothing_changes(
    kind, world, owner, tmp_path, settings
):
    good = export(owner, [world["a"], world["b"]], tmp_path)
    path, member, reason = _hostile(kind, good, tmp_path, world)
    for c in (world["a"], world["b"]):  # so that the archive would add records
        from archive.ingest import delete_capture

        delete_capture(c)
    Symbol.objects.all().delete()
    SymbolEvent.objects.all().delete()
    limits = settings.BUYOFU_ARCHIVE_MAX_MEMBER_BYTES, settings.BUYOFU_ARCHIVE_MAX_TOTAL_BYTES
    if kind == "member_too_large":
        settings.BUYOFU_ARCHIVE_MAX_MEMBER_BYTES = 20_000
    if kind == "bomb":
        settings.BUYOFU_ARCHIVE_MAX_TOTAL_BYTES = 16 * 1024**2
    before = _snapshot()
    with pytest.raises(ArchiveRefused) as exc:
        import_archive(path, owner, name=path.name)
    assert member in str(exc.value) and reason in str(exc.value), str(exc.value)
    assert _snapshot() == before
    settings.BUYOFU_ARCHIVE_MAX_MEMBER_BYTES, settings.BUYOFU_ARCHIVE_MAX_TOTAL_BYTES = limits
    # the good archive itself imports (the refusal was for the change, not the archive)
    out = import_archive(good, owner)
    assert out["added"]["captures"] == 2


def test_a_failure_while_writing_the_records_leaves_no_file_behind(world, owner, tmp_path):
    good = export(owner, [world["a"]], tmp_path)
    from archive.ingest import delete_capture

    delete_capture(world["a"])
    # the owner uploads the same bytes again as another capture: the import must refuse
    with zipfile.ZipFile(good) as zf:
        m = json.loads(zf.read("manifest.json"))
        raw = zf.read(m["captures"][0]["files"][0]["path"])
    from archive.ingest import create_capture

    create_capture(owner, io.BytesIO(raw), "again.bvh")
    before = _snapshot()
    with pytest.raises(ArchiveRefused) as exc:
        import_archive(good, owner)
    assert "the same bytes are your capture" in str(exc.value)
    assert _snapshot() == before


def test_an_archive_imports_with_the_same_ids_and_no_new_run(world, owner, other, tmp_path):
    """In one database: export, delete, import as the owner again."""
    good = export(owner, [world["a"]], tmp_path)
    a_id, run_ids = (
        world["a"].id,
        set(SegmentationRun.objects.filter(capture=world["a"]).values_list("id", flat=True)),
    )
    created = world["a"].created_at
    from archive.ingest import delete_capture

    delete_capture(world["a"])
    out = import_archive(good, other)
    assert out["captures"] == [str(a_id)]
    cap = Capture.objects.get(pk=a_id)
    assert cap.owner == other and cap.created_at == created
    assert set(SegmentationRun.objects.filter(capture=cap).values_list("id", flat=True)) == run_ids
    assert not SegmentationRun.objects.filter(capture=cap, status="queued").exists()


def test_a_marker_only_capture_gets_no_bvh_clips_and_says_why(owner, tmp_path, shared_data):
    from archive.ingest import create_capture

    c3d, markers = shared_data / "dfki" / "subject1_run3.c3d", shared_data / "dfki" / "markers.json"
    with c3d.open("rb") as f, markers.open("rb") as m:
        capture, run = create_capture(owner, f, c3d.name, markers=m, markers_name=markers.name)
    run = run_now(run)
    prim = Primitive.objects.filter(run=run, part="RAM").first()
    sym = Symbol.objects.create(owner=owner, part="RAM", code="1.9-dfki-reach-0001")
    SymbolMember.objects.create(symbol=sym, primitive=prim)
    path = export(owner, [capture], tmp_path)
    with zipfile.ZipFile(path) as zf:
        rec = json.loads(zf.read("manifest.json"))["captures"][0]
        assert not [n for n in zf.namelist() if n.endswith(".bvh")]
        assert f"captures/{capture.id}/subject1_run3.eaf" in zf.namelist()
        assert {f["role"] for f in rec["files"]} == {"main", "markers"}
    assert rec["exports"]["clips"] == []
    # the writer's reason (buyofu.writers.bvh.bvh_refusal): the markers carry no joint rotations
    assert rec["exports"]["clips_skipped"].startswith("no BVH clips: ")
    assert "rotation" in rec["exports"]["clips_skipped"]


def test_a_score_maps_onto_mpeg7_and_carries_its_generated_bvh(world, owner, tmp_path):
    from buyofu.readers import read_motion

    n = world["notation"]
    path = export(owner, [world["a"]], tmp_path)
    with zipfile.ZipFile(path) as zf:
        score = json.loads(zf.read("manifest.json"))["notations"][0]
        back = read_mpeg7(zf.read(score["exports"]["mpeg7"]))
        bvh = score["exports"]["bvh"]
        assert bvh, score["exports"]["bvh_skipped"]
        (tmp_path / "score.bvh").write_bytes(zf.read(bvh))
    assert back["title"] == "藤娘 score" and back["rate"] == RATE
    assert back["sensors"] == world["a"].n_points  # the skeleton the motion is made on
    assert list(back["parts"]) == ["HD", "RAM", "LG"]
    lg = back["parts"]["LG"]
    assert [(s["code"], s["start"], s["length"]) for s in lg] == [
        ("1.6.40-kikuyo-2004-fumi-0001", 0, 30),
        ("1.6.40-kikuyo-2004-fumi-0001", 30, 45),
    ]
    assert back["parts"]["HD"][0]["primitive"] == str(
        NotationItem.objects.get(notation=n, part="HD").primitive_id
    )
    motion = read_motion(tmp_path / "score.bvh")
    assert motion.n_frames == 75  # the legs lane: 30 + 45 frames at 30 fps
