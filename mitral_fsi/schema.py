"""Typed conversion of plain YAML data into frozen dataclasses, with one clear error per bad input.

The scene schema (``config.py``) is a tree of frozen dataclasses. This module turns the dict that YAML gives
into that tree and rejects, before anything is meshed or solved:

- unknown keys (with a did-you-mean suggestion), missing required keys,
- wrong types (a string where a number is expected, a bool where an int is expected, ...),
- values outside a field's range, declared in the field's metadata: ``field(metadata=rng(gt=0, unit="Pa"))``,
- values of a ``Literal`` field that are not among the allowed ones.

Every error names the key path (``fluid.boundary_conditions[1].kind``) and what is allowed, on one printable
line whatever the input holds (values are shown shortened, unprintable characters escaped).

Supported annotations: ``float``, ``int``, ``str``, ``bool``, ``Literal[...]``, ``X | None``,
``tuple[X, ...]`` (from YAML lists), ``tuple[X, Y]`` (fixed length), ``dict[str, X]``, nested dataclasses,
and unions of dataclasses that each have a ``kind: Literal["name"]`` field (tagged unions: the ``kind`` key
picks the dataclass).
"""
from __future__ import annotations

import dataclasses
import difflib
import math
import reprlib
import types
from typing import Any, Literal, Union, get_args, get_origin, get_type_hints


class ConfigError(ValueError):
    """A scene file that cannot be run: the message names the key path and what is allowed."""

    def __init__(self, path: str, message: str):
        self.path = one_line(path)
        self.message = one_line(message)
        super().__init__(f"{self.path}: {self.message}" if self.path else self.message)


def one_line(text: Any) -> str:
    """``text`` as one printable line: line breaks, control characters and lone surrogates (a YAML "\\ud800"
    escape) as their escapes, so the message prints on any terminal and stays one line."""
    return "".join(c if c.isprintable() else c.encode("unicode_escape").decode("ascii") for c in str(text))


_SHORT = reprlib.Repr(maxlevel=2, maxtuple=5, maxlist=5, maxdict=4, maxset=5, maxstring=60, maxlong=40, maxother=60)


def shown(value: Any) -> str:
    """A bounded repr of a value for a message: a YAML alias bomb, a 1 MB string or a 4000-digit integer
    must not become a hang or a huge line."""
    try:
        return _SHORT.repr(value)
    except Exception:  # noqa: BLE001 - an int past Python's int-to-str limit (YAML reads 0xfff... of 4000 digits)
        if isinstance(value, int):
            return f"<an integer of {math.floor(abs(value).bit_length() * math.log10(2)) + 1} digits>"
        return f"<{type(value).__name__}>"


def _hint(value: Any, allowed) -> str:
    """' (did you mean ...?)' for a misspelt string, else ''."""
    if not isinstance(value, str):
        return ""
    close = difflib.get_close_matches(value, [str(a) for a in allowed], n=1)
    return f" (did you mean {close[0]!r}?)" if close else ""


def rng(*, gt: float | None = None, ge: float | None = None, lt: float | None = None,
        le: float | None = None, unit: str = "", doc: str = "") -> dict:
    """Field metadata: the allowed range of a number and its unit (shown in error messages)."""
    return {"range": (gt, ge, lt, le), "unit": unit, "doc": doc}


def _describe_range(meta: dict) -> str:
    gt, ge, lt, le = meta["range"]
    parts = []
    if gt is not None:
        parts.append(f"> {gt:g}")
    if ge is not None:
        parts.append(f">= {ge:g}")
    if lt is not None:
        parts.append(f"< {lt:g}")
    if le is not None:
        parts.append(f"<= {le:g}")
    unit = f" [{meta['unit']}]" if meta.get("unit") else ""
    return " and ".join(parts) + unit


def _check_range(value: float, meta: dict, path: str) -> None:
    gt, ge, lt, le = meta["range"]
    bad = ((gt is not None and not value > gt) or (ge is not None and not value >= ge)
           or (lt is not None and not value < lt) or (le is not None and not value <= le))
    if bad:
        raise ConfigError(path, f"{shown(value)} is out of range; allowed: {_describe_range(meta)}"
                          + (f" ({meta['doc']})" if meta.get("doc") else ""))


def _type_name(tp: Any) -> str:
    if tp is float:
        return "a number"
    if tp is int:
        return "an integer"
    if tp is str:
        return "a string"
    if tp is bool:
        return "true or false"
    if dataclasses.is_dataclass(tp):
        return f"a mapping ({tp.__name__})"
    origin = get_origin(tp)
    if origin is Literal:
        return "one of " + ", ".join(repr(a) for a in get_args(tp))
    if origin is tuple:
        return "a list"
    if origin is dict:
        return "a mapping"
    return str(tp)


def _is_union(tp: Any) -> bool:
    return get_origin(tp) in (Union, types.UnionType)


def kind_of(cls: type) -> str:
    """The ``kind`` tag of a dataclass that belongs to a tagged union."""
    hint = get_type_hints(cls)["kind"]
    (tag,) = get_args(hint)
    return tag


def convert(tp: Any, value: Any, path: str, meta: dict | None = None) -> Any:
    """``value`` (plain YAML data) converted to type ``tp``; raises ConfigError naming ``path``."""
    meta = meta or {}
    if _is_union(tp):
        options = [a for a in get_args(tp) if a is not type(None)]
        if value is None:
            if type(None) in get_args(tp):
                return None
            raise ConfigError(path, f"a value is required; expected {_type_name(options[0])}")
        if len(options) == 1:
            return convert(options[0], value, path, meta)
        if all(dataclasses.is_dataclass(o) for o in options):
            return _convert_tagged(options, value, path)
        closest = None
        for option in options:  # scalar unions such as float | str: first that fits
            try:
                return convert(option, value, path, meta)
            except ConfigError as err:
                # the refusal of the option of the value's own type says why (nan: not finite, not just "not a
                # number or a string")
                if closest is None and option in (float, int, str) and _same_kind(option, value):
                    closest = err
        if closest is not None:
            raise closest
        raise ConfigError(path, f"{shown(value)} is not " + " or ".join(_type_name(o) for o in options))
    if dataclasses.is_dataclass(tp):
        return from_mapping(tp, value, path)
    origin = get_origin(tp)
    if origin is Literal:
        allowed = get_args(tp)
        if value not in allowed:
            raise ConfigError(path, f"{shown(value)} is not allowed; allowed: {', '.join(repr(a) for a in allowed)}"
                              + _hint(value, allowed))
        return value
    if origin is tuple:
        args = get_args(tp)
        if not isinstance(value, (list, tuple)):
            raise ConfigError(path, f"expected a list, got {shown(value)}")
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(convert(args[0], v, f"{path}[{i}]", meta) for i, v in enumerate(value))
        if len(value) != len(args):
            raise ConfigError(path, f"expected a list of {len(args)} values, got {len(value)}")
        return tuple(convert(a, v, f"{path}[{i}]", meta) for i, (a, v) in enumerate(zip(args, value)))
    if origin is dict:
        key_type, value_type = get_args(tp)
        if not isinstance(value, dict):
            raise ConfigError(path, f"expected a mapping, got {shown(value)}")
        return {convert(key_type, k, f"{path}", {}): convert(value_type, v, f"{path}.{k}", meta)
                for k, v in value.items()}
    if tp is Any:
        return value
    if tp is bool:
        if not isinstance(value, bool):
            raise ConfigError(path, f"expected true or false, got {shown(value)}")
        return value
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(path, f"expected an integer, got {shown(value)}")
        if "range" in meta:
            _check_range(value, meta, path)
        return value
    if tp is float:
        unit = f" [{meta['unit']}]" if meta.get("unit") else ""
        if isinstance(value, bool) or not isinstance(value, (int, float, str)):
            raise ConfigError(path, f"expected a number{unit}, got {shown(value)}")
        try:
            value = float(value)  # YAML reads 1e5 (no dot) as a string: accept numeric strings, reject the rest
        except ValueError:
            raise ConfigError(path, f"expected a number{unit}, got {shown(value)}") from None
        except OverflowError:  # an integer literal beyond the float range (10**400)
            raise ConfigError(path, f"{shown(value)} is too large; a number must be finite "
                              f"(at most {1.7976931348623157e308:g})") from None
        if not math.isfinite(value):
            raise ConfigError(path, f"{value!r} is not a finite number")
        if "range" in meta:
            _check_range(value, meta, path)
        return value
    if tp is str:
        if not isinstance(value, str):
            raise ConfigError(path, f"expected a string, got {shown(value)}")
        try:
            value.encode("utf-8")
        except UnicodeEncodeError:  # a YAML "\ud800" escape: a lone surrogate is no text (it cannot be printed)
            raise ConfigError(path, f"{shown(value)} is not valid text: it holds a lone surrogate "
                              "(an unpaired \\ud800-\\udfff escape)") from None
        return value
    raise TypeError(f"schema type {tp!r} at {path} is not supported")  # a bug in the schema, not in the input


def _same_kind(option: type, value: Any) -> bool:
    """``value`` is a Python value of the schema type ``option``: a str for str, an int for int, an int or a
    float for float (bools are not numbers)."""
    python_types = {str: (str,), int: (int,), float: (int, float)}[option]
    return isinstance(value, python_types) and not isinstance(value, bool)


def _convert_tagged(options: list[type], value: Any, path: str) -> Any:
    kinds = {kind_of(o): o for o in options}
    if not isinstance(value, dict):
        raise ConfigError(path, f"expected a mapping with a 'kind' key (one of {', '.join(kinds)})")
    if "kind" not in value:
        raise ConfigError(f"{path}.kind", f"missing; allowed: {', '.join(kinds)}")
    kind = value["kind"]
    if not isinstance(kind, str) or kind not in kinds:
        raise ConfigError(f"{path}.kind", f"{shown(kind)} is not allowed; allowed: {', '.join(kinds)}"
                          + _hint(kind, kinds))
    return from_mapping(kinds[kind], value, path)


def from_mapping(cls: type, data: Any, path: str = "") -> Any:
    """An instance of dataclass ``cls`` from the mapping ``data`` (validated field by field)."""
    prefix = f"{path}." if path else ""
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ConfigError(path, f"expected a mapping ({cls.__name__}), got {shown(data)}")
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
    for key in data:
        if key not in fields:
            # the key is repeated in the message: the path alone does not show an empty or a non-string key
            raise ConfigError(f"{prefix}{key}", f"unknown key {shown(key)}" + _hint(key, fields)
                              + f"; allowed keys: {', '.join(fields)}")
    hints = get_type_hints(cls)
    dynamic = getattr(cls, "__dynamic_types__", {})
    values: dict[str, Any] = {}
    for name, f in fields.items():
        if name not in data:
            if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
                raise ConfigError(f"{prefix}{name}", f"required key is missing; expected {_type_name(hints[name])}")
            continue
        # a field whose type depends on a sibling (e.g. mesh.parameters on mesh.builder)
        tp = dynamic[name](values) if name in dynamic else hints[name]
        values[name] = convert(tp, data[name], f"{prefix}{name}", dict(f.metadata))
    try:
        obj = cls(**values)
    except ConfigError as err:  # cross-field checks in __post_init__ name their own key
        raise ConfigError(f"{prefix}{err.path}" if err.path else path, err.message) from None
    except (ValueError, ArithmeticError) as err:
        # a dataclass outside this package (a mesh builder's Parameters) refusing values, or its geometry
        # overflowing on huge ones: its message need not name the key, so list the keys the scene sets here
        given = ", ".join(f"{k}={shown(v)}" for k, v in data.items())
        rest = "; the others at their defaults" if len(data) < len(fields) else ""
        message = str(err) or type(err).__name__
        raise ConfigError(path, message + (f" (set here: {given}{rest})" if given else "")) from None
    except (RecursionError, MemoryError):
        # Python's parser and AST walkers recurse: an expression string of a few hundred terms (x+x+...+x) in a
        # __post_init__ check (expressions.parse_expression) overflows them. It is the longest string here.
        where, text = max(_strings(values), key=lambda item: len(item[1]), default=("", ""))
        raise ConfigError(f"{prefix}{where}" if where else path,
                          f"{shown(text)} ({len(text)} characters) is nested too deeply to be parsed") from None
    return obj


def _strings(values: dict[str, Any]):
    """(key, string) for every string value of a converted mapping, also inside lists (key[i])."""
    for name, value in values.items():
        if isinstance(value, str):
            yield name, value
        elif isinstance(value, tuple):
            yield from ((f"{name}[{i}]", v) for i, v in enumerate(value) if isinstance(v, str))


def set_by_path(data: dict, dotted: str, value: Any) -> None:
    """Override one key of plain YAML data in place: ``time.dt`` or ``fluid.boundary_conditions.0.kind``."""
    keys = dotted.split(".")
    node: Any = data
    for i, key in enumerate(keys[:-1]):
        here = ".".join(keys[: i + 1])
        if isinstance(node, list):
            if not key.isdigit() or int(key) >= len(node):
                raise ConfigError(here, f"not an index of a list of {len(node)} items")
            node = node[int(key)]
        elif isinstance(node, dict):
            if node.get(key) is None:  # absent, or present as an empty YAML key
                node[key] = {}
            node = node[key]
        else:
            raise ConfigError(here, "is not a mapping, so it has no keys to set")
    last = keys[-1]
    if isinstance(node, list):
        if not last.isdigit() or int(last) >= len(node):
            raise ConfigError(dotted, f"not an index of a list of {len(node)} items")
        node[int(last)] = value
    elif isinstance(node, dict):
        node[last] = value
    else:
        raise ConfigError(dotted, "the parent is not a mapping")


