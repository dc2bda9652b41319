"""The pages Django serves (no browser): shells with the catalogue, login, languages."""

from __future__ import annotations

import json
import re
from gettext import GNUTranslations
from pathlib import Path

import pytest
from django.test import Client
from django.utils import translation

from web.messages import MESSAGES

LOCALE = Path(__file__).resolve().parents[2] / "backend" / "web" / "locale" / "ja" / "LC_MESSAGES"


def catalogue_of(html: str) -> dict[str, str]:
    m = re.search(
        r'<script id="buyofu-messages" type="application/json">(.*?)</script>', html, re.S
    )
    assert m, "the page embeds the scripts' catalogue"
    return json.loads(m.group(1))


@pytest.mark.django_db
def test_the_library_is_the_root_page_with_the_import_map():
    r = Client().get("/")
    assert r.status_code == 200
    html = r.content.decode()
    assert '"three": "/static/web/vendor/three/three.module.js"' in html
    assert "web/js/pages/library.js" in html
    assert set(catalogue_of(html)) == set(MESSAGES)


@pytest.mark.django_db
def test_upload_needs_a_login_and_comes_back_after_it(django_user_model):
    django_user_model.objects.create_user("uploader", password="pw-uploader")
    c = Client()
    r = c.get("/upload/")
    assert r.status_code == 302 and r["Location"] == "/accounts/login/?next=/upload/"
    page = c.get(r["Location"])
    assert page.status_code == 200 and b'name="next" value="/upload/"' in page.content
    r = c.post(
        "/accounts/login/", {"username": "uploader", "password": "pw-uploader", "next": "/upload/"}
    )
    assert r.status_code == 302 and r["Location"] == "/upload/"
    assert c.get("/upload/").status_code == 200


@pytest.mark.django_db
def test_a_capture_page_is_a_shell_whatever_the_capture():
    # permissions are the API's: a private or missing capture shows its 404 in the script
    r = Client().get("/captures/00000000-0000-0000-0000-000000000000/")
    assert r.status_code == 200
    assert b'data-capture-id="00000000-0000-0000-0000-000000000000"' in r.content
    assert Client().get("/captures/not-a-uuid/").status_code == 404


@pytest.mark.django_db
def test_japanese_comes_from_the_language_cookie_for_templates_and_scripts():
    c = Client()
    r = c.post("/i18n/setlang/", {"language": "ja", "next": "/"})
    assert r.status_code == 302 and r.cookies["django_language"].value == "ja"
    html = c.get("/").content.decode()
    assert '<html lang="ja">' in html
    assert "ライブラリ" in html and "舞踊符アーカイブ" in html
    cat = catalogue_of(html)
    assert cat["term.symbol"] == "舞踊符"
    assert cat["term.primitive"] == "基本動作"
    assert cat["term.boundary"] == "分割点"
    assert [cat[f"part.{p}"] for p in ("HD", "BD", "RAM", "LAM", "LG")] == [
        "頭部",
        "胴部",
        "右腕",
        "左腕",
        "脚部",
    ]
    en = catalogue_of(Client().get("/").content.decode())
    assert en["term.symbol"] == "Buyo-fu symbol" and en["part.RAM"] == "right arm"


def po_entries(path: Path) -> dict[str, str]:
    """msgid → msgstr of a .po file (enough of the format for ours: no plurals, no contexts)."""
    out: dict[str, str] = {}
    key = None
    cur: dict[str, list[str]] = {}
    for line in path.read_text(encoding="utf-8").splitlines() + [""]:
        if line.startswith(("msgid ", "msgstr ")):
            key, rest = line.split(" ", 1)
            cur[key] = [rest]
        elif line.startswith('"') and key:
            cur[key].append(line)
        elif not line.strip():
            if "msgid" in cur and "msgstr" in cur:
                mid = "".join(json.loads(s) for s in cur["msgid"])
                if mid:
                    out[mid] = "".join(json.loads(s) for s in cur["msgstr"])
            cur, key = {}, None
    return out


def test_the_compiled_catalogue_matches_the_po_file_and_is_complete():
    assert "#, fuzzy" not in (LOCALE / "django.po").read_text(encoding="utf-8")
    po = po_entries(LOCALE / "django.po")
    with open(LOCALE / "django.mo", "rb") as f:
        mo = GNUTranslations(f)
    assert all(po.values()), [k for k, v in po.items() if not v]
    stale = {k: v for k, v in po.items() if mo.gettext(k) != v}
    assert not stale, f"django.mo is stale; run compilemessages in backend/web: {list(stale)[:5]}"
    with translation.override("en"):
        english = [str(v) for v in MESSAGES.values()]
    assert not [m for m in english if m not in po], "run makemessages: new script messages"


@pytest.mark.django_db
def test_a_notation_page_is_a_shell_whatever_the_notation():
    r = Client().get("/notations/00000000-0000-0000-0000-000000000000/")
    assert r.status_code == 200
    assert b'data-notation-id="00000000-0000-0000-0000-000000000000"' in r.content
    assert b"web/js/pages/notation.js" in r.content and b"web/css/notation.css" in r.content
    assert Client().get("/notations/not-a-uuid/").status_code == 404


# --- cap-small: error pages, the favicon, the language menu ---------------------------


@pytest.mark.django_db
@pytest.mark.parametrize(
    ("lang", "heading"), [("en", "Page not found"), ("ja", "ページが見つかりません")]
)
def test_a_missing_page_is_styled_in_the_visitors_language_and_the_api_keeps_json(lang, heading):
    c = Client()
    c.cookies["django_language"] = lang
    r = c.get("/captures/not-a-uuid/")
    html = r.content.decode()
    assert r.status_code == 404 and f'<html lang="{lang}">' in html
    assert heading in html and 'data-status="404"' in html and "web/css/app.css" in html
    api = c.get("/api/no-such-thing/")
    assert api.status_code == 404 and api["Content-Type"] == "application/json"
    assert api.json()["detail"].startswith("no such endpoint or record")


@pytest.mark.parametrize(("lang", "heading"), [("en", "Server error"), ("ja", "サーバーエラー")])
def test_a_server_error_page_is_styled_in_the_visitors_language_and_the_api_keeps_json(
    rf, lang, heading
):
    from archive.errors import server_error

    with translation.override(lang):
        page = server_error(rf.get("/captures/"))
        api = server_error(rf.get("/api/captures/"))
    html = page.content.decode()
    assert page.status_code == 500 and heading in html and 'data-status="500"' in html
    assert api.status_code == 500 and json.loads(api.content)["detail"].startswith("internal error")


@pytest.mark.django_db
def test_every_page_names_the_favicon_and_favicon_ico_leads_to_it():
    html = Client().get("/").content.decode()
    assert '<link rel="icon" href="/static/web/favicon.svg" type="image/svg+xml">' in html
    r = Client().get("/favicon.ico")
    assert r.status_code == 302 and r["Location"] == "/static/web/favicon.svg"
    icon = Client().get(r["Location"])
    assert icon.status_code == 200
    icon.close()


@pytest.mark.django_db
def test_the_language_menu_names_each_language_in_its_own_language():
    c = Client()
    c.cookies["django_language"] = "ja"
    html = c.get("/").content.decode()
    assert '<option value="en" lang="en">English</option>' in html
    assert '<option value="ja" lang="ja" selected>日本語</option>' in html
    assert "英語" not in html


@pytest.mark.django_db
def test_the_api_docs_page_loads_swagger_ui_from_our_static_files():
    html = Client().get("/api/docs/").content.decode()
    sources = re.findall(r'<(?:script|link)[^>]+(?:src|href)="([^"]+)"', html)
    assert any("drf_spectacular_sidecar/swagger-ui-dist/swagger-ui-bundle.js" in s for s in sources)
    assert all(s.startswith(("/", "#")) for s in sources), sources  # nothing from elsewhere
    assert '"validatorUrl": null' in html  # no badge fetched from validator.swagger.io


SERVER_SAID = [  # texts the core, the API and the page send, as they send them
    "expected genre-who-when-what-show-times: six non-empty fields separated by '-', without spaces (got 'bad code!!')",
    "b.eaf: the ELAN file links the media 'other_take.bvh', not this capture's file 'take21.bvh': it may be of another take",
    # how an inferred marker map read each label (the capture page's marker panel)
    "named for no body part (a prop or an unknown marker)",
    "on a limb segment ('upa') that no part point uses",
    "wrist marker: the label gives no side; a side is never guessed",
    "ankle marker: 'f' names a position on the 'ankle' markers (another of them has a position word and no side), not a side; a side is never guessed",
    "body word 'head' (head; no side needed)",
    "body word 'wrist' (wrist), side 'R' (right); the hand point joins the wrist and hand markers",
    "body word 'radius' (wrist), side 'L' (left); no hand markers, so the hand is the wrist",
    "body word 'han' (hand), side 'R' (right)",
    "body word 'wri' (wrist), side 'R' (right)",
    "body word 'elb' (elbow), side 'R' (right)",
    "body word 'sho' (shoulder), side 'R' (right)",
    "body word 'toe' (toe), side 'R' (right)",
    "body word 'hee' (heel), side 'R' (right)",
    "body word 'ank' (ankle), side 'R' (right)",
    "body word 'kne' (knee), side 'R' (right)",
    "body word 'pel' (pelvis), side 'R' (right)",
    "body word 'tru' (trunk), side 'R' (right)",
    "body word 'bwt' (pelvis; no side needed)",
    # the notes of a part's result (the capture page lists them under the lanes)
    "RFIN: 3 gap(s) in its position of at most 0.5 s bridged (boundaries there are listed in filled_boundaries)",
    "root: orientation missing at the start 1.2 s (0.000 to 1.200 s): not bridged, no boundary there",
    "LFIN: position missing at the end 0.8 s (9.000 to 9.800 s): not bridged, no boundary there",
    "LFIN: position missing for 2.5 s (3.000 to 5.500 s): not bridged, no boundary there",
    "rhand: 2 one-frame spike(s) in its position (out and back faster than 25 m/s) taken out and bridged, at 10.00, 12.50 s",
    "rhand: 2 glitch(es) of two or three frames in its position (out and back faster than 25 m/s) taken out and bridged, at 4.00, 8.00 s",
    "rhand: 1 one-frame spike(s) in its orientation (turned out and back faster than 150 rad/s) taken out and bridged, at 10.00 s",
    "the waist has no orientation: positions are relative to the waist origin only",
    "no waist point: positions are taken in the world frame",
    "RFIN has no orientation: no rotation feature (case 4)",
    "2 stretch(es) between long gaps shorter than 0.5 s not segmented",
    "segmented in 3 piece(s) between gaps longer than max_gap_s; thresholds shown are the longest piece's",
    "the take is 0.10 s long, under 0.5 s: too short for the method to find more than a few boundaries, if any",
    "body frame auto: no waist point, world frame",
    "body frame auto: waist_origin (the waist travels 1.52 m > 0.5 m)",
    "body frame auto: world (the waist stays within 0.21 m)",
    "no joint or marker is mapped to head",
    "no joint or marker is mapped to right_foot or left_foot: marker map 'x' has no"
    " right_foot or left_foot point (or none of its markers is in the file); name it",
    "the waist root has no valid sample",
    "rhand (right_hand) has no valid sample",
    "no valid sample",
    "fewer than 2 frames",
    "the run has no boundaries for this part",
    "take.bvh: the same bytes were uploaded before as capture 0b7e",
    "13_29.amc: an AMC motion file needs its ASF skeleton (field 'asf')",
    "86.asf: an ASF file is a skeleton only; upload the AMC motion file, with this ASF in"
    " the field 'asf'",
    "big.bvh: 20 bytes is over the limit of 10 bytes",
    "take.txt: unsupported file type '.txt'; expected one of .amc, .bvh, .c3d, .csv",
    "Authentication credentials were not provided.",
    "You do not have permission to perform this action.",
    "Not found.",
    "network error: Failed to fetch",
    "HTTP 502",
]

# What the readers (buyofu.readers) say, as they say it: their refusals ('FILE: WHERE: MESSAGE',
# from bad files read with `buyofu inspect`) and the assumptions and warnings of their ingest
# reports (the CMU, DFKI and example files, and variants of them). Together with the texts
# above they reach every pattern of SERVER_TEXTS.
READERS_SAID = [
    "BVH has no unit; the rest pose's largest extent, 20 along Y, read as cm",
    "BVH does not say which axis is up; Y up (the BVH convention)",
    "empty.bvh: empty file; expected a BVH starting with HIERARCHY",
    "binary.bvh: byte 4: binary data: not a text file; expected a BVH",
    "latin.bvh: byte 16: not a text file; expected a BVH starting with HIERARCHY",
    "notbvh.bvh: line 1: expected HIERARCHY, got 'hello'",
    "truncated.bvh: line 22: 'Frames: 5' declared but the file holds 3 frames",
    "short_row.bvh: line 20: frame 1 has 3 values; expected 9 channels",
    "long_rows.bvh: line 19: frames have 12 values; the HIERARCHY declares 9 channels",
    "nan.bvh: line 20: value 5 of frame 1 is nan; expected a finite number",
    "word.bvh: line 20: value 5 of frame 1: expected a number, got 'abc'",
    "the file holds 1 more frame after the 2 that 'Frames:' declares; they were not read",
    "the file holds 2 more frames after the 2 that 'Frames:' declares; they were not read",
    "the file holds 1 more line from line 21 on, after the 2 frames that 'Frames:' declares;"
    " they were not read",
    "the file holds 2 more lines from line 21 on, after the 2 frames that 'Frames:' declares; they were not read",
    "zero_frames.bvh: line 17: 0 frames; a capture needs at least one",
    "badft.bvh: line 18: Frame Time must be a positive number of seconds from 0.0001 to 1 (1 to 10000 frames per second), got 0.0",
    "badft2.bvh: line 18: Frame Time: expected a number, got 'abc'",
    "badframes.bvh: line 17: bad frame count 'Frames: many'",
    "nomotion.bvh: line 16: no MOTION section",
    "noframetime.bvh: line 18: expected 'Frames:' and 'Frame Time:', got 'Frame Tme: 0.03'",
    "chan.bvh: line 5: unknown channel 'Wrotation'",
    "chancount.bvh: line 9: CHANNELS declares 4 channels but names 3",
    "chantwice.bvh: line 9: a channel is listed twice",
    "channo.bvh: line 9: CHANNELS needs a count",
    "offset.bvh: line 8: OFFSET needs 3 numbers, got 2",
    "offsetinf.bvh: line 8: OFFSET: expected a finite number, got 'inf'",
    "unclosed.bvh: line 14: HIERARCHY ends with 1 '}' missing: the innermost block still open is joint 'Hips' (opened at line 2)",
    "unclosed2.bvh: line 14: HIERARCHY ends with 4 '}' missing: the innermost block still open is the End Site of 'RightHand' (opened at line 14)",
    "unbalanced.bvh: line 16: unbalanced '}'",
    "twice.bvh: line 6: joint name 'hips' is used twice (first at line 2): joints are told apart by name",
    "unexpected.bvh: line 6: unexpected 'FOO' in HIERARCHY",
    "noroot.bvh: line 1: HIERARCHY has no ROOT",
    "joint_out.bvh: line 2: JOINT outside any ROOT",
    "rootin.bvh: line 6: ROOT inside another joint",
    "endsite.bvh: line 2: End Site outside any joint",
    "brace.bvh: line 2: '{' without ROOT, JOINT or End Site",
    "offout.bvh: line 2: OFFSET outside a joint",
    "nochannels.bvh: HIERARCHY: no joint has CHANNELS",
    "the rest pose is 2e+14 times longer along Z than along Y: if the file is Z up, give up_axis Z (--up Z)",
    "fps 60 given; the file's Frame Time says 30",
    "ok.bvh: fps: fps must be a positive number, got 0.0",
    "ok.bvh: fps: 20000 fps is outside the supported 1 to 10000 frames per second",
    "ok.bvh: units: unknown length unit 'furlong'; expected one of m, cm, mm, in, ft",
    "ok.bvh: up_axis: up axis must be Y or Z, got 'X'",
    "ok.bvh: up_axis: up axis must be Y or Z, got '-Z'; a downward axis is not supported",
    "x.json: marker map not found (give a JSON file or one of the shipped maps: plug_in_gait, plug_in_gait_upper, plug_in_gait_lower, qualisys_sports, qualisys_animation, optitrack_baseline)",
    "ok.bvh: asf: an ASF skeleton applies to AMC files only; give none for this file",
    "2 ROOTs (hips, hips2): each is its own tree",
    "big.bvh: line 19: frame 0: the position of 'chest' is beyond the float32 range (3.4e38); its offsets and position channels add up to more",
    "bigoff.bvh: line 6: OFFSET of 'chest' is beyond the float32 range (3.4e38)",
    "hiermid.bvh: line 8: MOTION needs 'Frames:' and 'Frame Time:'",
    "no POINT:Y_SCREEN; Z up assumed (the C3D convention)",
    "marker map 'plug_in_gait' chosen from the shipped maps (97% of its labels present)",
    "empty.c3d: empty file; expected a C3D file",
    "tiny.c3d: byte 100: file is 100 bytes; a C3D file has a 512-byte header",
    "notc3d.c3d: byte 2: not a C3D file (the header's key byte is not 0x50)",
    "trunc.c3d: byte 4308: file is truncated: the header declares 5 frames (4336 bytes) but the file has 4308 bytes (about 4 whole frames)",
    "trunc_params.c3d: byte 700: file is truncated inside its parameter section (2 blocks of 512 bytes from byte 512; the file has 700 bytes)",
    "no POINT:UNITS; millimetres assumed (the C3D convention)",
    "POINT:Y_SCREEN is '-X'; only +Y and +Z are supported, so Z up is assumed (give up_axis= to override)",
    "POINT:X_SCREEN is '+Y' (across the screen), so Z up",
    "POINT:Y_SCREEN is '-X'; only +Y and +Z are supported",
    "units 'cm' given; the file's POINT:UNITS says 'mm'",
    "no body-part marker map matched the labels and no label names a body part; every marker is its own point (give a marker map to get body points)",
    "no shipped marker map fits; the map was inferred from the labels (18 of 19 markers assigned, 1 unused)",
    "marker 35: label 'LTOE' repeats; named 'LTOE#2'",
    "frames where some markers of a point are missing use the others, offset as at the nearest frame with all of them",
    "map_bad.json: line 1 column 3: invalid JSON in marker map: Expecting property name enclosed in double quotes",
    "map_list.json: a marker map is a JSON object with a 'points' object",
    "map_nopoints.json: points: expected a non-empty object of point name -> list of labels",
    "map_labels.json: point 'head': expected a non-empty list of marker labels (strings)",
    "map_twice.json: point 'head': label 'LFHD' is listed twice",
    "map_share.json: min_label_share: must be a number in (0, 1]",
    "map_name.json: name: 'name' must be a non-empty string",
    "map_desc.json: description: 'description' must be a string",
    "good.c3d: marker map 'map_absent', point 'head': label 'XXXX' is not in the file; available labels: 'LFHD', 'RFHD', 'LBHD', 'RBHD', 'C7', 'T10', 'CLAV', 'STRN' … (35 in all)",
    "map_latin.json: byte 22: marker map is not UTF-8 text",
    "map_pname.json: points: point names must be non-empty strings",
    "map_deep.json: marker map nests too deeply; expected an object of point -> labels",
    "no 'euler_order' key; XYZ (intrinsic) assumed, the format's default. Ascension (MotionStar, Flock of Birds) and Polhemus angles are azimuth, elevation, roll: give 'euler_order: ZYX' with azimuth in rz, elevation in ry, roll in rx",
    "no 'up' key; Y up (the format's default)",
    "empty.csv: empty file; expected a sensor CSV (see sensor_csv.md)",
    "nohead.csv: line 1: no header row; expected a line of column names such as 'frame,head.x,head.y,head.z,head.rx,head.ry,head.rz'",
    "numbers.csv: line 1: no header row: this line holds numbers; the first non-comment line must name the columns (frame,head.x,head.y,head.z,...)",
    "tabs.csv: line 1: columns are separated by tabs; use commas",
    "semi.csv: line 1: columns are separated by semicolons; use commas",
    "colname.csv: line 2, column 2: column 'head': expected 'frame', 'time' or '<sensor>.<axis>' with axis x, y, z, rx, ry or rz",
    "colaxis.csv: line 2, column 2: column 'head.w': expected '<sensor>.<axis>' with axis x, y, z, rx, ry or rz",
    "colrep.csv: line 2, column 5: column 'head.x' repeats column 2",
    "colempty.csv: line 2, column 2: empty column name",
    "nosensor.csv: line 2: no sensor columns; expected '<sensor>.x,<sensor>.y,<sensor>.z'",
    "lacks.csv: line 2: sensor 'head' lacks column(s) head.z",
    "rot.csv: line 2: sensor 'head' has rx but not ry, rz; give all three angles or none",
    "nodata.csv: line 2: no data rows after the header row",
    "rowlen.csv: line 4: row has 3 values; the header names 4 columns",
    "rowslen.csv: line 3: rows have 5 values; the header names 4 columns",
    "unnamed.csv: line 3, column 5: a value under an unnamed column",
    "nofps.csv: line 1: no frame rate: add a '# fps: 30' line before the header row, or a 'time' column",
    "nofps2.csv: line 1: no frame rate: add a '# fps: 30' line before the header row, or a 'time' column with at least two rows",
    "fsp.csv: line 2: no frame rate: add a '# fps: 30' line before the header row, or a 'time' column (the header's 'fsp' is not known; did you mean 'fps'?)",
    "fsp2.csv: line 2: no frame rate: add a '# fps: 30' line before the header row, or a 'time' column with at least two rows (the header's 'fsp' is not known; did you mean 'fps'?)",
    "fpsword.csv: line 1: fps: expected a number, got 'fast'",
    "fpsneg.csv: line 1: fps: expected a positive number, got '-3'",
    "twice.csv: line 2: header key 'fps' given twice",
    "angle.csv: line 2: angle: expected deg or rad, got 'grad'",
    "order.csv: line 2: euler_order: expected a permutation of XYZ (upper case: intrinsic, lower case: extrinsic), got 'XXY'",
    "up.csv: line 2: up: expected Y or Z, got 'X'",
    "no 'units' key; metres (the format's default)",
    "header key 'unit' is not known; did you mean 'units'?",
    "frameint.csv: line 4, column 1: frame: expected a whole number",
    "framedec.csv: line 4, column 1: frame numbers must increase; 1 is followed by 0",
    "framejump.csv: line 5, column 1: frame numbers jump from 1 to 100000; too large a gap to fill",
    "1 frame(s) absent from the frame numbers; filled as missing samples",
    "timeneed.csv: line 3, column 2: time: a time is required on every row",
    "timedec.csv: line 3, column 1: time must increase; 0.1 is followed by 0",
    "fps 66.6667 from the time column (median step)",
    "time steps are irregular (median 0.015 s, from 0.01 to 0.06 s); frames are treated as evenly spaced",
    "the time column gives 100 fps, the header 30; used the header",
    "1 position sample(s) had only some of x, y, z; counted as missing",
    "1 orientation sample(s) had only some of rx, ry, rz; counted as missing",
    "latin.csv: line 2: not UTF-8 text (byte 18)",
    "timeslow.csv: time column (its median step): 0.2 fps is outside the supported 1 to 10000 frames per second",
    "fps 60 given (overrides the header and the time column)",
    "ASF :units length 0.45 read as the Acclaim multiplier to inches: a value v is v / 0.45 inches (scale to metres 0.0564444)",
    "the AMC file stores no frame rate: 120 fps assumed (the CMU database's usual rate; some of its takes are 60 fps): give the rate (fps: --fps on the command line, the frame rate field on the upload page) if the take was captured at another rate",
    "rotations about fixed axes in the listed order (dof, root order, axis): XYZ is Rz Ry Rx, the BVH channel order Z Y X; bone rotation G = G_parent C M C^-1",
    "AMC frames are numbered from 1; the motion's frame 0 is the first frame in the file",
    "the ASF declares no up axis; Y up (the Acclaim/CMU convention)",
    "fps 60 given (AMC files store no frame rate)",
    "empty.amc: empty file; expected an AMC motion file",
    "empty.asf: empty file; expected an ASF skeleton (:bonedata ...)",
    "noframes.amc: line 3: no frames; expected a frame number followed by one line per bone",
    "bone.amc: line 6: unknown bone 'lowback': not in the ASF skeleton a.asf",
    "vals.amc: line 27: bone 'rtibia' has 2 values; the ASF gives it 1 dof",
    "word.amc: line 27: value 1 of bone 'rtibia': expected a number, got 'abc'",
    "nan.amc: line 27: value 1 of bone 'rtibia' is nan; expected a finite number",
    "missing.amc: line 4: frame 1 has no line for bone 'head'; expected one line per bone in every frame",
    "twicebone.amc: line 11: bone 'upperneck' appears twice in frame 1",
    "framedup.amc: line 34: frame number 1 is given twice (also at line 4); expected increasing numbers, each once",
    "framedec.amc: line 34: frame number 0 after 1; expected increasing numbers",
    "framejump.amc: line 64: frame numbers jump from 2 to 300000; too large a gap to fill (expected the frames of one take)",
    "2 frame(s) absent from the AMC frame numbers (1 gap(s)); every frame is placed at its number and the absent ones are missing samples",
    "AMC is not marked :FULLY-SPECIFIED; values read as absolute",
    "AMC has neither :DEGREES nor :RADIANS; the ASF angle unit (deg) is used",
    "sps.amc: line 4: :SAMPLES-PER-SECOND must be positive",
    "before.amc: line 4: values of bone 'root' before the first frame number",
    "junk.amc: line 4: expected ':FULLY-SPECIFIED', ':DEGREES' or a frame number, got 'hello'",
    "junk2.amc: line 35: expected a frame number alone on its line or a bone name, got '3 4'",
    "bin.amc: byte 0: not a text file; expected an Acclaim AMC file",
    "nofull.amc: line 4: frame 1 has no line for bone 'rtibia'; a :FULLY-SPECIFIED file gives every bone with dof in every frame",
    "noroot.asf: no :root section; expected ':root' with its order",
    "nobonedata.asf: no :bonedata section; expected an ASF skeleton with :bonedata",
    "nohier.asf: no :hierarchy section; expected the bone tree",
    "noend.asf: line 24: bone block from line 18 has no 'end'",
    "bonetwice.asf: line 25: bone name 'lhipjoint' used twice",
    "unknowndof.asf: line 31: unknown dof 'rw'; expected some of rx ry rz tx ty tz l",
    "doftwice.asf: line 31: dof lists a degree of freedom twice",
    "noaxis.asf: line 25: bone 'lfemur' has no 'axis'",
    "bone 'lfemur': axis gives no order; XYZ assumed",
    "axisbad.asf: line 30: axis: expected an axis order such as XYZ, got 'XYW'",
    "nolen.asf: line 25: bone block has no 'length'",
    "hierunk.asf: line 315: :hierarchy names 'lfemurx', which is not a bone in :bonedata",
    "hier2p.asf: line 316: bone 'lfemur' has two parents (lhipjoint, rhipjoint)",
    "hiermiss.asf: line 312: bone 'lfemur' is not connected to root in :hierarchy (nor are 3 more)",
    "units.asf: :units: length must be a positive multiplier",
    "angle.asf: :units: angle must be deg or rad, got 'grad'",
    "ASF :units gives no angle unit; degrees assumed",
    "unitsline.asf: line 6: a :units line is 'NAME VALUE', got 'mass'",
    "kw.asf: line 3: expected an ASF keyword (:version, :units, :root, :bonedata), got 'version 1.10'",
    "ASF line 9: section ':comments' ignored",
    "ASF line 15: root key 'color' ignored",
    "ASF line 28: bone key 'color' ignored",
    "rootord.asf: line 13: root order: unknown channel 'rw'; expected TX TY TZ RX RY RZ",
    "rootord2.asf: line 13: root order lists a channel twice",
    "ASF root has a non-zero pre-set position/orientation; applied as a fixed offset of the whole motion (readers of the format disagree here)",
    "begin.asf: line 18: expected 'begin' of a bone, got 'bgin'",
    "hierbegin.asf: line 313: expected 'begin' in :hierarchy, got 'bgin'",
    "hiernoend.asf: line 338: :hierarchy block has no 'end'",
    "bonename.asf: line 27: bone name must be one word",
    "ok.bvh: fps: fps must be a number, got 'fast'",
    "gone.bvh: cannot read file (No such file or directory)",
    "gone.asf: cannot read ASF file (No such file or directory)",
    "rootaxis.asf: line 14: root axis needs one axis order such as XYZ",
    "hier.asf: line 315: a :hierarchy line is 'PARENT CHILD [CHILD ...]'",
    "hier2.asf: line 339: unexpected 'extra' after :hierarchy 'end'",
    "nobones.asf: :bonedata holds no bones",
    "cut.amc: line 64: frame 3 has no line for bone 'lfemur' (the file ends inside this frame); expected one line per bone in every frame",
    "map_point.json: point ' head': point 'head' is listed twice",
    "block0.c3d: byte 1: not a C3D file (parameter section at block 0)",
    "proc.c3d: byte 516: not a C3D file (unknown processor type 0; expected 84, 85 or 86)",
    "sgi.c3d: byte 516: big-endian (MIPS) C3D files are not supported; convert the file to Intel format",
    "noblocks.c3d: byte 515: C3D parameter section has no blocks",
    "cut.c3d: byte 514: file is truncated before its parameter section",
    "zero.c3d: header: the file has zero frames (the header's frames run 5..4)",
    "nodata.c3d: byte 1536: the file has zero frames: no data after the parameter section (the header declares 5)",
    "ptype.c3d: byte 527: C3D parameter 'USED' has an invalid type 3",
    "pdims.c3d: byte 527: C3D parameter 'USED' has 9 dimensions (at most 7)",
    "ptext.c3d: byte 527: C3D parameter 'USED' is text without dimensions",
    "poverlap.c3d: byte 527: C3D parameter record 'USED' overlaps the next one",
    "label 'LFHD' matches 'Sub:LFHD', 'Sub2:LFHD'; used 'Sub:LFHD'",
    "several.c3d: marker map 'map_sev', point 'head': label 'LFHD' matches several markers ('Sub:LFHD', 'Sub2:LFHD'); give the full label",
    "bone 'rtibia' has no values in the AMC; held at 0",
    "fps 30 given (its :SAMPLES-PER-SECOND says 60)",
    "units='cm' given: file values are cm (ASF :units length ignored)",
    "no marker label names a trunk marker (sternum, breastbone, clavicle, chest, back, C7, T10); name the part's markers in a marker map (a JSON file given with `buyofu segment --markers`, or the marker map field of the upload)",
    "no marker label names a head or forehead marker; name the part's markers in a marker map (a JSON file given with `buyofu segment --markers`, or the marker map field of the upload)",
    "no marker label names a right hand, finger or wrist marker; name the part's markers in a marker map (a JSON file given with `buyofu segment --markers`, or the marker map field of the upload)",
    "no marker label names a left hand, finger or wrist marker; name the part's markers in a marker map (a JSON file given with `buyofu segment --markers`, or the marker map field of the upload)",
    "no marker label names an ankle, heel or toe marker with its side; name the part's markers in a marker map (a JSON file given with `buyofu segment --markers`, or the marker map field of the upload)",
    "big.amc: frame 12: the position of 'lfoot' is beyond the float32 range (3.4e38) in metres; the ASF lengths and the AMC translations add up to more",
    "short.c3d: data: file is truncated: the header declares 500 frames, the data hold 20",
    "good.c3d: marker map 'map_none': none of its labels is in the file (the file's labels: 'LFHD', 'RFHD', 'LBHD', 'RBHD', 'C7', 'T10', 'CLAV', 'STRN' … (35 in all)); give the map that fits the file, or none to have one chosen or inferred",
    "take.bvh: markers: a marker map applies to C3D files only; give none for this file",
    "huge.bvh: too large to read",
    "cut.bvh: line 5: unexpected end of file in HIERARCHY",
    "odd.bvh: line 17: motion data unreadable (could not convert string to float: 'x')",
    "zero.c3d: header: the file has zero frames",
    "analog.c3d: POINT:USED: the file has no 3D markers",
    "norate.c3d: POINT:RATE: no valid frame rate in the file",
    "odd.c3d: not a readable C3D file (Could not read the data)",
    "odd.c3d: POINT: unexpected point data shape (2, 5, 10)",
    "odd.c3d: byte 1020: C3D parameter section is truncated",
    "odd.c3d: byte 513: C3D parameter section does not end",
    "odd.c3d: byte 1021: C3D parameter record runs past the end of file",
    "odd.c3d: byte 533: C3D parameter record 'LABELS' is truncated",
    "odd.c3d: byte 527: C3D parameter 'USED' is truncated",
    "odd.c3d: byte 533: C3D parameter record 'RATE' has an invalid description length",
    "points without any of their markers in the file: head, left_hand",
    "POINT:LABELS names 3 of 5 markers; others numbered",
    "POINT:RATE absent or invalid; used the header rate 100",
    "map.json: cannot read marker map (Permission denied)",
    "markers.json: a marker map is UTF-8 JSON text",
    "the labels give no side for the markers 'wrist', 'hand', and a side is never guessed; name the part's markers in a marker map (a JSON file given with `buyofu segment --markers`, or the marker map field of the upload)",
    "odd.csv: line 3: data unreadable (could not convert string to float: 'x')",
    "vals.amc: line 14: bone 'rhipjoint' has no dof in the ASF but has values",
    "odd.amc: line 5: values of 'root' unreadable",
    "axisn.asf: line 30: axis needs 3 angles and an axis order, e.g. '0 0 20 XYZ'",
    "cycle.asf: line 312: :hierarchy has a cycle through 'lfemur'",
    "hiermiss.asf: line 312: bone 'lfemur' is not connected to root in :hierarchy",
]


def server_text(
    text: str, patterns: list[tuple[re.Pattern[str], str]], hits: set[int] | None = None
) -> str:
    """frontend/src/i18n.js `serverText` in Python: the first pattern that matches fills its
    template, each group through the role names or through server_text again. ``hits``
    collects the index of every pattern used."""
    if not text:
        return text
    roles = {k[len("role.") :]: str(v) for k, v in MESSAGES.items() if k.startswith("role.")}

    def group(g: str) -> str:
        words = g.split(" or ")
        if all(w in roles for w in words):
            return str(MESSAGES["word.or"]).join(roles[w] for w in words)
        return server_text(g, patterns, hits)

    for k, (rx, template) in enumerate(patterns):
        m = rx.match(text)
        if m:
            if hits is not None:
                hits.add(k)
            return re.sub(
                r"\{(\d)\}", lambda n, m=m: group(m.group(int(n.group(1))) or ""), template
            )
    return text


def test_each_server_text_pattern_matches_what_the_server_says_and_fills_its_template():
    from web.messages import SERVER_TEXTS

    patterns = [(re.compile(p), str(t)) for p, t in SERVER_TEXTS]
    for text in SERVER_SAID + READERS_SAID:
        hit = next(((rx, t) for rx, t in patterns if rx.match(text)), None)
        assert hit, f"no server text pattern for {text!r}"
    for rx, template in patterns:
        used = {int(n) for n in re.findall(r"\{(\d)\}", template)}
        assert used <= set(range(1, rx.groups + 1)), (rx.pattern, template)
    with translation.override("ja"):
        ja = [str(t) for _, t in SERVER_TEXTS]
    assert all(re.search(r"[\u3040-\u30ff\u4e00-\u9fff]", t) for t in ja), "every one in Japanese"
    # every pattern is reached (none is shadowed by one before it), translating in turn
    hits: set[int] = set()
    for text in SERVER_SAID + READERS_SAID:
        server_text(text, patterns, hits)
    unused = [p for k, (p, _) in enumerate(SERVER_TEXTS) if k not in hits]
    assert not unused, f"patterns no text reaches: {unused}"


def test_a_readers_text_is_japanese_to_its_message_and_the_frames_catch_only_reader_files():
    from web.messages import SERVER_TEXTS

    with translation.override("ja"):
        patterns = [(re.compile(p), str(t)) for p, t in SERVER_TEXTS]

        def ja(text: str) -> str:
            return server_text(text, patterns)

        # the frame, the place and the message, each in Japanese; names and numbers kept
        assert (
            ja("trunc.bvh: line 499: frame 311 has 18 values; expected 96 channels")
            == "trunc.bvh の 499 行目：フレーム 311 の値が 18 個です。チャンネル数と同じ 96 個が必要です"
        )
        assert (
            ja("empty.bvh: empty file; expected a BVH starting with HIERARCHY")
            == "ファイル empty.bvh：空のファイルです。HIERARCHY で始まる BVH が必要です"
        )
        assert (
            ja("word.csv: line 4, column 3: head.y: expected a number, got 'abc'")
            == "word.csv の 4 行目 3 列目：head.y：数値が必要ですが、'abc' でした"
        )
        assert ja("BVH does not say which axis is up; Y up (the BVH convention)") == (
            "BVH は上方向の軸を示していません。Y を上方向としました（BVH の慣例）"
        )
        # a part's note, its word for what is missing translated in turn
        assert ja(
            "LFIN: position missing for 2.5 s (3.000 to 5.500 s): not bridged, no boundary there"
        ) == (
            "LFIN：位置が 2.5 秒（3.000〜5.500 秒）欠けています。補間せず、そこには境界を置きません"
        )
        # a message no pattern knows: the frame in Japanese, the message as it came
        assert ja("x.bvh: line 3: something new") == "x.bvh の 3 行目：something new"
        assert ja("TAKE.C3D: POINT:RATE: something new") == "TAKE.C3D の POINT:RATE：something new"
        assert ja("x.json: something new") == "ファイル x.json：something new"
        # "X: Y" texts that are not a reader's about a motion or map file stay as they are
        for other in ("capture: not a capture id", "take.txt: line 3: odd", "genre: no such genre"):
            assert ja(other) == other
        # every reader's text above has its message translated, not only its frame
        frames = [rx for rx, _ in patterns[-2:]]
        for text in READERS_SAID:
            m = next((f.match(text) for f in frames if f.match(text)), None)
            if m is None:
                continue
            message = m.group(m.re.groups)
            assert ja(message) != message, f"message not translated: {text!r}"
    # in English every reader's text comes back as the reader wrote it
    with translation.override("en"):
        patterns = [(re.compile(p), str(t)) for p, t in SERVER_TEXTS]
        changed = [t for t in READERS_SAID if server_text(t, patterns) != t]
        assert not changed, changed
