"""JSON Schemas (draft 2020-12) of furnish's files, and validation against them.

``room.schema.json`` is the ``furnish-room`` input (:func:`synthesis.online.export.room_from_json`
checks every room file against it); ``arrangement.schema.json`` is what ``furnish arrange``
writes (a ``furnish-room`` with its objects and the ``arrangement`` report); ``batch-job.schema.json``
is one line of a ``furnish batch`` job file (:func:`synthesis.batch.jobs.read_jobs`). Geometry the
schema cannot say (a floor that crosses itself, an opening off its wall) is checked in code.
"""

from __future__ import annotations

import functools
import json
from importlib import resources

from index.sources import json_path as field_name, nonfinite_path

from ..errors import SynthesisError

__all__ = ["NAMES", "load", "validator", "check", "first_error", "NonFinite"]

#: the schemas shipped, by name
NAMES = ("room", "arrangement", "batch-job")


@functools.cache
def _text(name: str) -> str:
    if name not in NAMES:
        raise SynthesisError(f"unknown schema {name!r}; expected one of {list(NAMES)}")
    return resources.files(__package__).joinpath(f"{name}.schema.json").read_text(encoding="utf-8")


def load(name: str) -> dict:
    """The schema ``name`` (one of :data:`NAMES`) as a dict (a fresh copy)."""
    return json.loads(_text(name))


@functools.cache
def validator(name: str):
    """A ``jsonschema.Draft202012Validator`` of schema ``name``."""
    from jsonschema import Draft202012Validator
    from referencing import Registry, Resource

    # the schemas refer to each other by their "$id" (the arrangement is a furnish-room)
    registry = Registry().with_resources((s["$id"], Resource.from_contents(s)) for s in map(load, NAMES))
    return Draft202012Validator(load(name), registry=registry)


class NonFinite:
    """What a ``NaN``, ``Infinity`` or ``-Infinity`` literal in a JSON file reads as: not a number
    to the schema, so it is refused with the field it stands in (Python's json would read a float)."""

    def __init__(self, text: str):
        self.text = text

    def __repr__(self) -> str:
        return self.text


def _short(value, n: int = 80) -> str:
    text = repr(value)
    return text if len(text) <= n else text[: n - 3] + "..."


def _describe(error, root: dict) -> str:
    """One line of a schema error: the field, what was expected (the schema's own
    ``description``), what was found."""
    path = list(error.absolute_path)
    if error.validator == "required":
        missing = [k for k in error.validator_value if k not in error.instance]
        key = missing[0] if missing else error.validator_value[0]
        what = _resolve(root, error.schema.get("properties", {}).get(key, {})).get("description")
        return (f"{field_name(path)}: " if path else "") + f"missing {key!r}" + (f" ({what})" if what else "")
    if error.validator == "additionalProperties" and error.validator_value is False:
        known = list(error.schema.get("properties", {}))
        unknown = sorted(k for k in error.instance if k not in known)
        return ((f"{field_name(path)}: " if path else "") + f"unknown field {unknown[0]!r}"
                + (f"; expected one of {', '.join(known)}" if known else ""))
    desc = error.schema.get("description")
    if desc is None or error.validator in ("minItems", "maxItems"):
        desc = f"{desc} ({error.message})" if desc else error.message
    if path and isinstance(path[-1], str):
        head = (f"{field_name(path[:-1])}: " if len(path) > 1 else "") + f"{path[-1]!r}"
    else:
        head = field_name(path)
    return f"{head} must be {desc}, found {_short(error.instance)}"


def _resolve(root: dict, node: dict) -> dict:
    """``node``, or what its local ``$ref`` (``#/$defs/...``) names in ``root``."""
    ref = node.get("$ref", "")
    if not ref.startswith("#/"):
        return node
    for part in ref[2:].split("/"):
        root = root.get(part, {})
    return root


def _path_key(error) -> tuple:
    return tuple((0, p, "") if isinstance(p, int) else (1, 0, str(p)) for p in error.absolute_path)


def first_error(name: str, data):
    """The error schema ``name`` finds first in ``data`` (the same on every run: the first by
    field path, indices in order and keys by name, then jsonschema's most relevant there), or
    None when it is valid."""
    from jsonschema.exceptions import best_match

    errors = sorted(validator(name).iter_errors(data), key=_path_key)
    if not errors:
        return None
    first = _path_key(errors[0])
    return best_match([e for e in errors if _path_key(e) == first])


def check(name: str, data, where: str) -> None:
    """Raise :class:`~synthesis.errors.SynthesisError` naming ``where``, the field, what the
    schema expects and what was found, when ``data`` does not follow schema ``name``; or
    when it holds a non-finite number anywhere."""
    error = first_error(name, data)
    if error is not None:
        raise SynthesisError(f"{where}: {_describe(error, validator(name).schema)}")
    bad = nonfinite_path(data)
    if bad is not None:
        raise SynthesisError(f"{where}: {field_name(bad)} must be a finite number, found {_short(_at(data, bad))}")


def _at(data, path):
    for p in path:
        data = data[p]
    return data
