"""The one file reader: every way a user's file can be wrong is one InputError naming it."""

from __future__ import annotations

import os

import pytest

from airis.core.io import data_path, parse_errors, read_bytes, read_text
from airis.errors import AirisError, InputError


def test_reads_utf8_text_without_bom(tmp_path):
    f = tmp_path / "a.yaml"
    f.write_bytes("\ufeffbounds: [0, 1]\n".encode())
    assert read_text(f) == "bounds: [0, 1]\n"


@pytest.mark.parametrize(
    ("content", "message"),
    [
        (b"", "empty"),
        (b"  \n\t\n", "white space"),
        (b"abc\x00def", "binary"),
        (b"caf\xe9", "UTF-8"),
    ],
)
def test_bad_text_names_the_file(tmp_path, content, message):
    f = tmp_path / "bad.txt"
    f.write_bytes(content)
    with pytest.raises(InputError, match=message) as err:
        read_text(f)
    assert err.value.path == f and str(f) in str(err.value)


def test_empty_allowed_when_asked(tmp_path):
    f = tmp_path / "e.tum"
    f.write_bytes(b"")
    assert read_text(f, allow_empty=True) == ""
    assert read_bytes(f, allow_empty=True) == b""


def test_missing_folder_and_device(tmp_path):
    with pytest.raises(InputError, match="not found"):
        read_bytes(tmp_path / "nope.stl")
    with pytest.raises(InputError, match="directory"):
        read_bytes(tmp_path)
    with pytest.raises(InputError, match="regular file"):
        read_bytes("/dev/zero")  # would never end


@pytest.mark.skipif(os.geteuid() == 0, reason="root reads any file")
def test_unreadable_file(tmp_path):
    f = tmp_path / "secret.yaml"
    f.write_text("a: 1")
    f.chmod(0)
    with pytest.raises(InputError, match="permission"):
        read_text(f)


def test_parse_errors_turns_foreign_errors_into_one_line(tmp_path):
    import yaml

    f = tmp_path / "m.yaml"
    with pytest.raises(InputError, match="malformed YAML") as err, parse_errors(f, "YAML"):
        yaml.safe_load("a: [1, 2\nb: {")
    assert "\n" not in str(err.value) and str(f) in str(err.value)
    with pytest.raises(AirisError, match="kept"), parse_errors(f, "YAML"):
        raise AirisError("kept as it is")


def test_data_path_finds_shipped_files():
    assert data_path("planning", "map1.yaml").is_file()
    assert data_path("robots", "ur.srdf").is_file()
