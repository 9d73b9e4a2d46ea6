"""File-safe, unique cloud and light names: each case worked out by hand from the rules."""

from __future__ import annotations

import pytest

from cloudbake.usd.names import file_safe, unique_names


@pytest.mark.parametrize(("name", "safe"), [
    ("cumulus", "cumulus"),
    ("my cloud/1", "my_cloud_1"),   # spaces and separators become _
    ("nuée", "nu_e"),               # ASCII only: inside USD property names too
    ("3d", "_3d"),                  # never a leading digit (an identifier)
    ("CON", "CON_"),                # Windows refuses these names, any case
    ("com1", "com1_"),
    ("console", "console"),         # only the reserved names themselves
    ("", "fallback"),
])
def test_file_safe(name, safe):
    assert file_safe(name, "fallback") == safe


def test_unique_names_ignore_case_and_number_later_duplicates_in_order():
    names = ["Cloud", "cloud", "Cloud", "a b", "a_b"]
    assert unique_names(names, "cloud") == ["Cloud", "cloud_2", "Cloud_3", "a_b", "a_b_2"]


def test_a_name_that_looks_like_a_suffix_is_not_reused():
    assert unique_names(["a", "a", "a_2"], "x") == ["a", "a_2", "a_2_2"]
    assert unique_names(["", ""], "cloud") == ["cloud", "cloud_2"]
