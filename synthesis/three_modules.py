"""three.js for a self-contained page: the installed npm package found, its ES modules inlined.

The page of an arrangement (:mod:`synthesis.html_page`) runs three.js with its
``GLTFLoader`` and ``OrbitControls`` and fetches nothing: each ES module it needs is
read from the npm package ``three`` installed by the set-up (``scripts/bootstrap.sh``
runs ``npm install --prefix .node three@THREE_VERSION``; nothing of it is in this
repository) and written into the page as a ``data:`` URL of an import map.

Where the package is looked for (:func:`three_dir`): the folder ``$FURNISH_THREE``
names, else ``.node/node_modules/three`` in the checkout this package runs from.

A ``data:`` module has no folder, so the relative imports between three's files
(``'./three.core.js'``, ``'../utils/BufferGeometryUtils.js'``) cannot be resolved
from one; :func:`three_modules` follows them from the entry modules and rewrites each
to a bare specifier of the import map (``three/build/three.core.js``,
``three/addons/utils/BufferGeometryUtils.js``).
"""

from __future__ import annotations

import base64
import json
import os
import re
from dataclasses import dataclass
from pathlib import Path

from .errors import PageError

__all__ = ["THREE_VERSION", "ENTRIES", "ThreeModule", "three_dir", "three_modules", "import_map"]

#: the version of the npm package ``three`` the set-up installs and the page is tested with
THREE_VERSION = "0.188.0"

#: the bare specifiers the page's own script imports
ENTRIES = ("three", "three/addons/loaders/GLTFLoader.js", "three/addons/controls/OrbitControls.js")

_INSTALL = (f"install it with scripts/bootstrap.sh (or: npm install --prefix .node three@{THREE_VERSION}), "
            "or set FURNISH_THREE to the folder of an installed npm package 'three'")

#: a static ``import ... from '...'`` / ``export ... from '...'`` / ``import '...'`` at the start of a line
#: (an import list may run over several lines; it holds no ';')
_STATIC = re.compile(r"^[ \t]*(?:(?:import|export)\b[^;'\"]*?\bfrom[ \t]*|import[ \t]*)(['\"])([^'\"\n]+)\1", re.M)


@dataclass(frozen=True)
class ThreeModule:
    """One ES module of the page: its bare ``specifier``, the ``path`` it was read from and
    its ``text`` with every import rewritten to a bare specifier."""

    specifier: str
    path: Path
    text: str


def three_dir() -> Path:
    """The folder of the installed npm package ``three`` (``$FURNISH_THREE``, else
    ``.node/node_modules/three`` of this checkout).

    Raises
    ------
    PageError
        No ``three`` package there (what to install named), or one that is not
        :data:`THREE_VERSION` (the page's script is written against that one).
    """
    env = os.environ.get("FURNISH_THREE")
    root = Path(env) if env else Path(__file__).resolve().parents[1] / ".node" / "node_modules" / "three"
    where = f"FURNISH_THREE={env}" if env else str(root)
    meta = root / "package.json"
    try:
        info = json.loads(meta.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise PageError(f"three.js is needed for an HTML page and was not found at {where} (no package.json); "
                        f"{_INSTALL}") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise PageError(f"{meta}: expected the package.json of the npm package 'three', found it unreadable "
                        f"({str(exc)[:200]}); {_INSTALL}") from None
    if not isinstance(info, dict) or info.get("name") != "three":
        found = info.get("name") if isinstance(info, dict) else type(info).__name__
        raise PageError(f"{meta}: expected the npm package 'three', found {found!r}; {_INSTALL}")
    if info.get("version") != THREE_VERSION:
        raise PageError(f"{meta}: expected three {THREE_VERSION} (the version the page is written for), found "
                        f"{info.get('version')!r}; {_INSTALL}")
    return root


def _file_of(root: Path, specifier: str) -> Path:
    """The file of a bare specifier: ``three`` is the module build; ``three/addons/X`` is
    ``examples/jsm/X``; ``three/X`` is ``X`` in the package."""
    if specifier == "three":
        return root / "build" / "three.module.js"
    if specifier.startswith("three/addons/"):
        return root / "examples" / "jsm" / specifier[len("three/addons/"):]
    if specifier.startswith("three/"):
        return root / specifier[len("three/"):]
    raise PageError(f"three.js module {specifier!r}: expected a specifier of the package 'three'")


def _specifier_of(root: Path, path: Path) -> str:
    """The bare specifier of a file of the package (the inverse of :func:`_file_of`)."""
    rel = path.resolve().relative_to(root.resolve()).as_posix()
    if rel == "build/three.module.js":
        return "three"
    if rel.startswith("examples/jsm/"):
        return "three/addons/" + rel[len("examples/jsm/"):]
    return "three/" + rel


def three_modules(root: Path | None = None, entries=ENTRIES) -> list:
    """Every module the ``entries`` import, directly or not, as :class:`ThreeModule`, the
    entries first, each once, its relative imports rewritten to bare specifiers.

    Raises
    ------
    PageError
        A module missing from the package (its file named), or one importing
        something outside it.
    """
    root = three_dir() if root is None else Path(root)
    done: dict = {}
    todo = list(entries)
    while todo:
        spec = todo.pop(0)
        if spec in done:
            continue
        path = _file_of(root, spec)
        try:
            text = path.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            raise PageError(f"{path}: a module of three.js the page needs ({spec}) could not be read "
                            f"({str(exc)[:200]}); {_INSTALL}") from None

        def rewrite(m, path=path):
            target = m.group(2)
            if target.startswith("."):
                bare = _specifier_of(root, (path.parent / target))
            elif target == "three" or target.startswith("three/"):
                bare = target
            else:
                raise PageError(f"{path}: imports {target!r}, expected only modules of the package 'three'")
            todo.append(bare)
            return m.group(0)[: m.start(2) - m.start(0)] + bare + m.group(0)[m.end(2) - m.start(0):]

        done[spec] = ThreeModule(spec, path, _STATIC.sub(rewrite, text))
    return list(done.values())


def import_map(modules) -> dict:
    """The import map (``{"imports": {specifier: data URL}}``) of :class:`ThreeModule` s,
    each a base64 ``data:text/javascript`` URL."""
    return {"imports": {m.specifier: "data:text/javascript;base64," + base64.b64encode(m.text.encode("utf-8")).decode("ascii")
                        for m in modules}}
