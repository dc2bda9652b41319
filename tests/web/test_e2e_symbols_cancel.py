"""End to end: the gallery's Cancel button stops a suggestion while the real worker is
clustering it. The suggestion is over 6,000 synthetic primitives with their shapes
stored (the benchmark's, ``bench/bench_symbols.py``), so the pairwise distances take
seconds after the page shows the clustering under way (progress past 50 %); no sleep
hook in the code. The page says "Canceled.", shows no gallery, and the API agrees: the
job is canceled and stores no result."""

from __future__ import annotations

import pytest

from tests.web.test_e2e import sign_in
from tests.web.test_e2e_symbols import api

pytestmark = pytest.mark.django_db(transaction=True)

BIG = 6000  # six captures of 1,000 RAM primitives (about 6 s of distances here)


def test_the_cancel_button_stops_a_suggestion_while_it_clusters(browser, server, make_user, shot):
    from django.contrib.auth import get_user_model

    from bench.bench_symbols import populate

    make_user("canceler", "canceler-pass-1")
    user = get_user_model().objects.get(username="canceler")
    populate(BIG, BIG // 6, seed=9, user=user)
    ctx = browser.new_context(viewport={"width": 1440, "height": 900})
    page = ctx.new_page()
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    sign_in(page, server, "canceler", "canceler-pass-1", "/symbols/suggest/")
    page.wait_for_selector("body[data-loaded=true]", state="attached")
    page.wait_for_selector("#s-captures input", state="attached")
    page.select_option("#s-part", "RAM")
    page.click("#s-all")
    assert page.locator("#s-captures input:checked").count() == 6
    page.click("#s-start")
    # the page polls; once it shows the clustering past the shapes, press Cancel
    page.wait_for_function(
        "() => document.body.dataset.suggestion === 'running'"
        " && document.getElementById('s-progress').value > 0.5",
        timeout=180_000,
    )
    assert page.is_visible("#s-cancel")
    sid = page.url.split("suggestion=")[1]
    page.click("#s-cancel")
    page.wait_for_selector("body[data-suggestion=canceled]", state="attached", timeout=120_000)
    assert page.inner_text("#s-status") == "Canceled."
    assert page.is_hidden("#s-cancel") and page.is_hidden("#gallery-section")
    assert not page.locator("#s-start").is_disabled()  # ready to ask again
    page.wait_for_function(  # the earlier suggestions' line follows
        "(id) => (document.querySelector(`#s-earlier button[data-suggestion='${id}']`)"
        " || {}).textContent?.includes('canceled')",
        arg=sid,
        timeout=10_000,
    )
    shot(page, "e2e_symbols_canceled")
    status, body = api(page, server, f"/api/suggestions/{sid}/")
    assert status == 200 and body["status"] == "canceled", body
    assert body["result"] is None and body["timings"] == {} and not body["error"]
    assert 0.5 < body["progress"] < 1.0 and body["attempts"] == 1, body
    # the earlier suggestions list it as canceled; reopened, it still says so
    page.reload()
    page.wait_for_selector("body[data-suggestion=canceled]", state="attached", timeout=30_000)
    assert page.inner_text("#s-status") == "Canceled."
    # the earlier list is fetched after the suggestion itself: wait for it, then count
    page.wait_for_selector(f'#s-earlier button[data-suggestion="{sid}"]', timeout=10_000)
    assert page.locator(f'#s-earlier button[data-suggestion="{sid}"]').count() == 1
    assert not errors, errors
