"""A reader for Java ``.properties`` files (Sweet Home 3D catalogues).

Implements the format of ``java.util.Properties.load``: ``#``/``!`` comments,
``=``, ``:`` or blank separators, backslash line continuation, ``\\uXXXX`` and
the usual escapes. Catalogues are ISO-8859-1 by specification; UTF-8 is tried
first because some libraries are written that way.
"""

from __future__ import annotations

import re

from .errors import CatalogueError

__all__ = ["parse_properties", "decode_properties"]

_ESCAPES = {"t": "\t", "n": "\n", "r": "\r", "f": "\f"}
_LINES = re.compile(r"\r\n|\r|\n")  # Java's line terminators only (not U+0085, U+2028...)


def _key_end(line: str) -> int:
    """Index of the first unescaped ``=``, ``:`` or whitespace in ``line`` (len if none).

    Walks escape pairs, so ``a\\\\=b`` ends the key after the escaped backslash.
    """
    i, n = 0, len(line)
    while i < n:
        c = line[i]
        if c == "\\":
            i += 2
            continue
        if c in "=: \t\f":
            return i
        i += 1
    return n


def decode_properties(data: bytes) -> str:
    """Decode the bytes of a properties file (UTF-8, else ISO-8859-1)."""
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        return data.decode("latin-1")


def _unescape(text: str, where: str) -> str:
    out = []
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if c != "\\":
            out.append(c)
            i += 1
            continue
        if i + 1 >= n:
            break
        e = text[i + 1]
        if e == "u":
            code = text[i + 2 : i + 6]
            if len(code) < 4 or not all(ch in "0123456789abcdefABCDEF" for ch in code):
                raise CatalogueError(f"{where}: malformed \\u escape {text[i:i + 6]!r}")
            out.append(chr(int(code, 16)))
            i += 6
            continue
        out.append(_ESCAPES.get(e, e))
        i += 2
    return "".join(out)


def parse_properties(text: str | bytes, where: str = "<properties>") -> dict[str, str]:
    """Parse a properties document into a dict (later keys win, as in Java).

    Parameters
    ----------
    text : str or bytes
        The document.
    where : str
        Name used in error messages (the file).
    """
    if isinstance(text, bytes):
        text = decode_properties(text)
    props: dict[str, str] = {}
    lines = _LINES.split(text)
    i = 0
    while i < len(lines):
        line = lines[i].lstrip(" \t\f")
        i += 1
        if not line or line[0] in "#!":
            continue
        # join continuation lines: an odd number of trailing backslashes
        while (len(line) - len(line.rstrip("\\"))) % 2 == 1:
            line = line[:-1]
            if i >= len(lines):
                break
            line += lines[i].lstrip(" \t\f")
            i += 1
        end = _key_end(line)
        if end >= len(line):
            key, value = line, ""
        else:
            key = line[:end]
            rest = line[end:].lstrip(" \t\f")
            if rest[:1] in ("=", ":"):
                rest = rest[1:].lstrip(" \t\f")
            value = rest
        props[_unescape(key, where)] = _unescape(value, where)
    return props
