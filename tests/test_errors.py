"""The user-error type: its one-line message names the file and prim, and its exit code."""

from __future__ import annotations

import pytest

from cloudbake.errors import CannotCompare, CloudbakeError


def test_the_message_names_the_file_then_the_prim():
    error = CloudbakeError("widths has 3 entries, points 4", file="in.usda", prim="/World/Puff")
    assert str(error) == "in.usda: /World/Puff: widths has 3 entries, points 4"
    assert (error.message, error.file, error.prim) == ("widths has 3 entries, points 4",
                                                        "in.usda", "/World/Puff")


@pytest.mark.parametrize(("file", "prim", "text"), [
    ("in.usda", None, "in.usda: bad"),
    (None, "/P", "/P: bad"),
    (None, None, "bad"),
])
def test_missing_parts_are_left_out(file, prim, text):
    assert str(CloudbakeError("bad", file=file, prim=prim)) == text


def test_exit_codes_tell_a_failed_comparison_from_one_that_could_not_run():
    assert CloudbakeError("x").exit_code == 1
    error = CannotCompare("cannot make the --diff folder", file="/nope")
    assert isinstance(error, CloudbakeError) and error.exit_code == 3
    with pytest.raises(CloudbakeError, match=r"^/nope: cannot make"):
        raise error
