"""`cloudbake view`'s library side without a browser: the page's URL and the checks before any
server (the page itself: tests/test_view_page.py, marked slow)."""

from __future__ import annotations

from urllib.parse import parse_qs, urlsplit

import pytest

from cloudbake.errors import CloudbakeError
from cloudbake.view.app import prepare, view_query
from tests.view_page import tiny_bake


def test_the_query_carries_each_given_value_as_floats_main_js_parses():
    query = view_query(eye=(0, 1000, 4000), target=(0.5, 2, -3), fov=45, sun=(120, 30), still=1)
    assert query.startswith("?") and "," in query  # commas left readable, not %2C
    params = {k: v[0] for k, v in parse_qs(urlsplit(query).query).items()}
    assert params == {"eye": "0.0,1000.0,4000.0", "target": "0.5,2.0,-3.0", "sun": "120.0,30.0",
                      "fov": "45.0", "still": "1"}


def test_no_view_given_is_an_empty_query():
    assert view_query() == "?"


@pytest.fixture(scope="module")
def bake(tmp_path_factory):
    return tiny_bake(tmp_path_factory.mktemp("app"))


def test_prepare_routes_the_page_three_js_and_the_bake(bake):
    try:
        table = prepare(bake)
    except CloudbakeError as error:  # three.js is installed by tools/browser.sh
        pytest.skip(str(error))
    assert any(route.endswith("atlas.json") for route in table)
    assert any(route.endswith("atlas.png") for route in table)


def test_a_sun_for_a_bake_without_maps_is_refused_before_any_server(bake):
    with pytest.raises(CloudbakeError, match="no six-way maps, so --sun has nothing to relight"):
        prepare(bake, sun=(90.0, 30.0))
