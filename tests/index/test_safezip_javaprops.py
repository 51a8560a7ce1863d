"""SafeZip (unsafe names, damaged archives) and the Java properties reader (edge cases)."""

from __future__ import annotations

import zipfile

import pytest

from index.errors import ArchiveError, CatalogueError
from index.javaprops import parse_properties
from index.safezip import SafeZip, safe_member_name


def _zip(path, members: dict, compression=zipfile.ZIP_DEFLATED):
    with zipfile.ZipFile(path, "w", compression) as z:
        for name, data in members.items():
            z.writestr(zipfile.ZipInfo(name), data, compress_type=compression)
    return path


# ---------------------------------------------------------------- SafeZip

@pytest.mark.parametrize("name, expected", [
    ("a/./b/../c.obj", "a/c.obj"),
    ("/scopia/bed1/bed1.obj", "scopia/bed1/bed1.obj"),
    ("dir\\model.obj", "dir/model.obj"),
    ("plain.obj", "plain.obj"),
])
def test_safe_member_name_normalises(name, expected):
    assert safe_member_name(name) == expected


@pytest.mark.parametrize("name", ["../evil.obj", "a/../../evil.obj", "/../evil.obj", "..", "C:/evil.obj", "..\\evil.obj"])
def test_safe_member_name_refuses_escapes(name):
    with pytest.raises(ArchiveError, match="escape"):
        safe_member_name(name)


def test_safezip_reads_members_and_refuses_evil_entry(tmp_path):
    path = _zip(tmp_path / "a.zip", {"models/box.obj": b"v 0 0 0\n", "../evil.obj": b"evil", "/abs.txt": b"abs"})
    z = SafeZip(path)
    assert z.read("models/box.obj") == b"v 0 0 0\n"
    assert z.read("/models/box.obj") == b"v 0 0 0\n"  # catalogues write a leading slash
    assert z.read("abs.txt") == b"abs"
    assert z.unsafe == ["../evil.obj"]
    assert "../evil.obj" not in z.names() and "evil.obj" not in z.names()
    assert "../evil.obj" not in z
    with pytest.raises(ArchiveError, match="escape"):
        z.read("../evil.obj")
    with pytest.raises(ArchiveError, match="no entry"):
        z.read("models/other.obj")


def test_safezip_truncated_nonzip_missing(tmp_path):
    good = _zip(tmp_path / "good.zip", {"a.txt": b"x" * 5000})
    truncated = tmp_path / "truncated.zip"
    data = good.read_bytes()
    truncated.write_bytes(data[: len(data) // 2])
    with pytest.raises(ArchiveError, match="truncated.zip"):
        SafeZip(truncated)
    text = tmp_path / "notazip.sh3f"
    text.write_text("this is not a zip\n")
    with pytest.raises(ArchiveError, match="notazip.sh3f"):
        SafeZip(text)
    with pytest.raises(ArchiveError, match="no such file"):
        SafeZip(tmp_path / "missing.zip")


def test_safezip_damaged_member(tmp_path):
    path = _zip(tmp_path / "d.zip", {"m.obj": ("v 1 2 3\n" * 2000).encode()})
    with zipfile.ZipFile(path) as z:
        info = z.getinfo("m.obj")
    raw = bytearray(path.read_bytes())
    start = info.header_offset + 30 + len(info.filename.encode()) + len(info.extra)
    for k in range(start + 5, start + min(info.compress_size, 60)):
        raw[k] ^= 0xFF
    path.write_bytes(bytes(raw))
    with pytest.raises(ArchiveError, match="damaged"):
        SafeZip(path).read("m.obj")


# ---------------------------------------------------------------- properties

def test_separators_and_whitespace():
    props = parse_properties("a=1\nb:2\nc 3\nd   =   4\ne\t:\tfive  \nf\ng=\nh = = 6\n")
    assert props == {"a": "1", "b": "2", "c": "3", "d": "4", "e": "five  ", "f": "", "g": "", "h": "= 6"}


def test_comments():
    text = "# comment\n! also a comment\n   # indented comment\n\\#notcomment = 1\nk = v # not a comment\n"
    assert parse_properties(text) == {"#notcomment": "1", "k": "v # not a comment"}


def test_comment_line_ending_in_backslash_does_not_continue():
    assert parse_properties("# comment \\\nx=1\n! c\\\ny=2") == {"x": "1", "y": "2"}


def test_continuations():
    text = "a = first \\\n      second \\\n\tthird\nb = x\\\n\nc = 3\nd = ends with backslash\\\\\ne = y\\"
    assert parse_properties(text) == {
        "a": "first second third",
        "b": "x",
        "c": "3",
        "d": "ends with backslash\\",
        "e": "y",
    }


def test_continuation_joins_a_line_that_looks_like_a_comment():
    assert parse_properties("a = b\\\n# still value\n") == {"a": "b# still value"}


def test_escapes():
    text = "name = Chair \\u00e9l\\u00E9gant\nk\\=x = v\nmy\\ key = v2\nk\\:y:z\ntabs = a\\tb\\nc\\\\d\\qe\nback\\\\=slash\n"
    props = parse_properties(text)
    assert props["name"] == "Chair élégant"
    assert props["k=x"] == "v"
    assert props["my key"] == "v2"
    assert props["k:y"] == "z"
    assert props["tabs"] == "a\tb\nc\\dqe"
    assert props["back\\"] == "slash"  # an escaped backslash does not escape the separator


def test_line_terminators_are_java_ones_only():
    props = parse_properties("a=1\r\nb=2\rc=3\nd=x\x85y\u2028z")
    assert props == {"a": "1", "b": "2", "c": "3", "d": "x\x85y\u2028z"}


def test_later_keys_win():
    assert parse_properties("a=1\na=2\n") == {"a": "2"}


def test_bytes_utf8_and_latin1():
    assert parse_properties("n = caf\u00e9".encode("utf-8")) == {"n": "café"}
    assert parse_properties("n = caf\u00e9".encode("latin-1")) == {"n": "café"}


def test_malformed_unicode_escape_names_the_file():
    with pytest.raises(CatalogueError, match=r"cat\.properties.*\\u"):
        parse_properties("n = bad \\u00zz escape", where="cat.properties")
