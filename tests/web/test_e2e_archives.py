"""The archives page in headless Chromium: export a capture (progress, then the download
link), download the zip, import it again (nothing added, and the page says so); the
screenshots in English and Japanese at both sizes (docs/img/ui_archives_*)."""

from __future__ import annotations

import json
import zipfile

import pytest

from buyofu.synthetic import bvh_text, generate
from tests.web.test_e2e import sign_in

pytestmark = pytest.mark.django_db(transaction=True)

SIZES = [(1440, 900), (1280, 720)]


def test_export_download_and_import_on_the_archives_page(
    browser, server, make_user, shot, tmp_path
):
    make_user("archivist", "archivist-pass-1")
    ctx = browser.new_context(viewport={"width": 1440, "height": 900}, accept_downloads=True)
    page = ctx.new_page()
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    sign_in(page, server, "archivist", "archivist-pass-1", "/archives/")
    assert page.url == f"{server}/archives/"
    token = next(c["value"] for c in ctx.cookies() if c["name"] == "csrftoken")
    r = page.request.post(
        f"{server}/api/captures/",
        headers={"X-CSRFToken": token, "Referer": f"{server}/archives/"},
        multipart={
            "file": {
                "name": "fuji.bvh",
                "mimeType": "text/plain",
                "buffer": bvh_text(generate(seconds=8, fps=60, seed=3)),
            },
            "title": "藤娘 rehearsal",
        },
    )
    assert r.status == 201, r.text()
    cid, run = r.json()["capture"]["id"], r.json()["first_run"]["id"]
    for _ in range(600):
        if page.request.get(f"{server}/api/runs/{run}/").json()["status"] == "succeeded":
            break
        page.wait_for_timeout(100)
    page.reload()
    page.wait_for_selector(f"#x-{cid}", state="attached")

    # nothing chosen: the page says what to do
    page.click("#export-send")
    assert page.text_content("#export-error") == "Select at least one capture."
    page.check(f"#x-{cid}")
    page.click("#export-send")
    page.wait_for_selector("#export-form[data-done]", state="attached", timeout=60_000)
    assert page.get_attribute("#export-form", "data-done") == "succeeded"
    assert page.evaluate("document.getElementById('export-progress').value") == 1
    assert page.text_content("#export-status").startswith("Done:")
    with page.expect_download() as dl:
        page.click("#export-link")
    path = tmp_path / "archive.zip"
    dl.value.save_as(path)
    with zipfile.ZipFile(path) as zf:
        assert [c["id"] for c in json.loads(zf.read("manifest.json"))["captures"]] == [cid]

    # an ELAN file without its capture is refused in the page
    eaf = tmp_path / "fuji.eaf"
    with zipfile.ZipFile(path) as zf:
        eaf.write_bytes(zf.read(f"captures/{cid}/fuji.eaf"))
    page.set_input_files("#import-file", str(eaf))
    page.click("#import-send")
    assert (
        page.text_content("#import-error")
        == "An ELAN file imports as a manual run: choose its capture."
    )

    page.set_input_files("#import-file", str(path))
    page.click("#import-send")
    page.wait_for_selector("#import-form[data-done]", state="attached", timeout=60_000)
    assert page.get_attribute("#import-form", "data-done") == "succeeded"
    assert (
        page.text_content("#import-status")
        == "Done: nothing added, every record of the archive is here already."
    )
    # an ELAN file of another take (its media link says so) imports onto this one, warned
    other = tmp_path / "other.eaf"
    other.write_bytes(eaf.read_bytes().replace(b"fuji.bvh", b"another_take.bvh"))
    page.set_input_files("#import-file", str(other))
    page.select_option("#import-capture", cid)
    page.click("#import-send")
    page.wait_for_function(
        "() => document.getElementById('import-status').textContent.includes('manual run')",
        timeout=60_000,
    )
    page.wait_for_selector("#import-warnings:not([hidden])")
    assert page.locator("#import-warnings li").all_inner_texts() == [
        "other.eaf: the ELAN file links the media 'another_take.bvh', not this capture's file"
        " 'fuji.bvh': it may be of another take"
    ]
    page.wait_for_function("() => document.querySelectorAll('#jobs li').length === 3")
    listed = [x for x in page.locator("#jobs li").all_inner_texts() if "other.eaf" in x]
    assert len(listed) == 1 and "⚠ other.eaf: the ELAN file links" in listed[0], listed
    for w, h in SIZES:
        page.set_viewport_size({"width": w, "height": h})
        page.locator("#import-warnings").scroll_into_view_if_needed()
        shot(page, f"ui_archives_import_warning_{w}_en", full_page=False)
    ctx.add_cookies([{"name": "django_language", "value": "ja", "url": server}])
    page.reload()
    page.wait_for_selector("html[lang=ja]", state="attached")
    # the file picker speaks the page's language (the browser's own said "Choose File")
    pick = page.locator("#import .file-pick")
    assert pick.locator(".file-button").inner_text() == "ファイルを選択"
    assert pick.locator(".file-name").inner_text() == "ファイル未選択"
    page.set_input_files("#import-file", str(other))
    assert pick.locator(".file-name").inner_text() == "other.eaf"
    page.select_option("#import-capture", cid)
    page.click("#import-send")
    page.wait_for_selector("#import-warnings:not([hidden])", timeout=60_000)
    said = page.locator("#import-warnings li").inner_text()
    assert "別のテイクのものかもしれません" in said and "another_take.bvh" in said, said
    for w, h in SIZES:
        page.set_viewport_size({"width": w, "height": h})
        page.locator("#import-warnings").scroll_into_view_if_needed()
        shot(page, f"ui_archives_import_warning_{w}_ja", full_page=False)
    ctx.add_cookies([{"name": "django_language", "value": "en", "url": server}])
    assert not errors, errors

    for lang in ("en", "ja"):
        ctx.add_cookies([{"name": "django_language", "value": lang, "url": server}])
        for w, h in SIZES:
            page.set_viewport_size({"width": w, "height": h})
            page.reload()
            page.wait_for_selector(f"html[lang={lang}]", state="attached")
            page.wait_for_selector(f"#x-{cid}", state="attached")
            page.wait_for_selector("#jobs li a", state="attached")
            page.check(f"#x-{cid}")
            page.wait_for_timeout(300)
            shot(page, f"ui_archives_{w}_{lang}")
    assert page.text_content("#export-h") == "書き出し"
    ctx.close()
