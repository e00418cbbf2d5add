"""OmegaConf's type errors of a composed run config, said in one line: the key, the type it takes, an example.

OmegaConf refuses ``sampler.num_knots=abc`` or ``task.noise_sigma=0.1`` itself (the schemas are
typed), but its message names the schema classes and the typing of the field ("Cannot assign float
to Dict[str, Optional[List[float]]] full_key: ... object_type=TaskConfig"). `type_error_line`
reads the key off the error, looks its type up in the RunConfig schema and says it as the other
value checks do::

    sampler.num_knots='abc' must be an integer or null, e.g. sampler.num_knots=4
"""

from __future__ import annotations

import dataclasses
import re
import types
import typing
from typing import Any

_KEY_PART = re.compile(r"([^.\[\]]+)|\[(\d+)\]")


def type_error_line(err: BaseException, schema: type) -> str | None:
    """The one-line message of an OmegaConf type error (``err`` or the error it was raised from,
    as Hydra wraps it) in a config of ``schema`` (config.RunConfig), or None when ``err`` is not
    one about a key of the schema."""
    from omegaconf.errors import ConfigAttributeError, ConfigKeyError, ValidationError

    found = next((e for e in _chain(err) if isinstance(e, (ValidationError, ConfigKeyError, ConfigAttributeError))), None)
    full_key = getattr(found, "full_key", None)
    if not full_key:
        return None
    if isinstance(found, (ConfigKeyError, ConfigAttributeError)):
        if "not in struct" not in str(found):
            return None
        parent, _, name = full_key.rpartition(".")
        return f"{parent or 'the run config'} has no key {name!r}; a key of one's own is added with a plus: +{full_key}=VALUE"
    parts = [name if name else int(index) for name, index in _KEY_PART.findall(full_key)]
    while parts and isinstance(parts[-1], int):  # an element of a list field: name the field
        parts.pop()
    resolved = _field_type(schema, parts)
    if resolved is None:
        return None
    hint, default = resolved
    key = _key_text(parts)
    example = f"{key}={_override_text(default)}" if _is_example(default) else _example_override(key, hint, default)
    takes = f"must be {type_phrase(hint)}, e.g. {example}"
    value = _override_text(getattr(found, "value", None))
    if key == full_key:
        return f"{key}={value} {takes}"
    element = typing.get_args(_unoptional(hint))[:1]
    return f"{full_key}={value} must be {type_phrase(element[0]) if element else 'of another type'}; {key} {takes}"


def _chain(err: BaseException):
    """err, then the errors it was raised from."""
    seen: set[int] = set()
    while err is not None and id(err) not in seen:
        seen.add(id(err))
        yield err
        err = err.__cause__ or err.__context__


def _field_type(schema: type, parts: list[str | int]) -> tuple[Any, Any] | None:
    """(type hint, schema default or None) of the schema's field at a parsed key; None off the schema."""
    hint: Any = schema
    default: Any = None
    for part in parts:
        hint = _unoptional(hint)
        origin, args = typing.get_origin(hint), typing.get_args(hint)
        if isinstance(part, int):
            if origin not in (list, tuple) or not args:
                return None
            hint, default = args[0], None
        elif dataclasses.is_dataclass(hint):
            fields = {f.name: f for f in dataclasses.fields(hint)}
            if part not in fields:
                return None
            hint, default = typing.get_type_hints(hint)[part], _default(fields[part])
        elif origin is dict and len(args) == 2:
            hint, default = args[1], None
        else:
            return None
    return hint, default


def _default(f: dataclasses.Field) -> Any:
    """A schema field's default value (MISSING: '???', OmegaConf's mark of a required value)."""
    return f.default_factory() if f.default_factory is not dataclasses.MISSING else f.default


def _unoptional(hint: Any) -> Any:
    """X of Optional[X] (or X | None); the hint itself otherwise."""
    args = [a for a in typing.get_args(hint) if a is not type(None)]
    union = typing.get_origin(hint) in (typing.Union, types.UnionType)
    return args[0] if union and len(args) == 1 and len(typing.get_args(hint)) == 2 else hint


def value_fits(value: Any, hint: Any) -> bool:
    """Whether a config value has the scalar type a hint names (an int is a float; a bool is
    neither); True for hints of other kinds, which their own checks judge."""
    inner = _unoptional(hint)
    if value is None:
        return inner is not hint
    if inner is float:
        return isinstance(value, (int, float)) and not isinstance(value, bool)
    if inner is int:
        return isinstance(value, int) and not isinstance(value, bool)
    if inner in (bool, str):
        return isinstance(value, inner)
    return True


def override_text(value: Any) -> str:
    """A value as it is written on the command line: true, null, [1,2], 'name'."""
    return _override_text(value)


def type_phrase(hint: Any, plural: bool = False) -> str:
    """A type as a message says it: 'an integer or null', 'a list of numbers'."""
    inner = _unoptional(hint)
    if inner is not hint:
        return f"{type_phrase(inner, plural)} or null"
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if origin in (list, tuple):
        return f"{'lists' if plural else 'a list'} of {type_phrase(args[0], True) if args else 'values'}"
    if origin is dict:
        return f"{'mappings' if plural else 'a mapping'} of names to {type_phrase(args[1], True) if len(args) == 2 else 'values'}"
    if dataclasses.is_dataclass(hint):
        keys = ", ".join(f.name for f in dataclasses.fields(hint))
        return f"{'mappings' if plural else 'a mapping'} with the keys of {hint.__name__} ({keys})"
    names = {int: ("an integer", "integers"), float: ("a number", "numbers"), bool: ("true or false", "true/false values"),
             str: ("a string", "strings")}
    return names.get(hint, ("any value", "values"))[plural]


def _is_example(value: Any) -> bool:
    """A schema default that makes a good example: set, and no null inside."""
    if value is None or value == "???":
        return False
    if isinstance(value, dict):
        return bool(value) and all(_is_example(v) for v in value.values())
    if isinstance(value, (list, tuple)):
        return bool(value) and all(_is_example(v) for v in value)
    return not dataclasses.is_dataclass(value)


def _example_override(key: str, hint: Any, default: Any) -> str:
    """An example override of a field whose default is no example: one entry of a mapping
    (named as the default names one), or a value made from the type."""
    inner = _unoptional(hint)
    if typing.get_origin(inner) is dict:
        name = next(iter(default), "name") if isinstance(default, dict) else "name"
        return f"{key}.{name}={_override_text(_example_value(typing.get_args(inner)[1]))}"
    return f"{key}={_override_text(_example_value(inner))}"


def _example_value(hint: Any) -> Any:
    hint = _unoptional(hint)
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if origin in (list, tuple):
        return ([_example_value(args[0])] * (1 if dataclasses.is_dataclass(args[0]) else 3)) if args else []
    if origin is dict:
        return {"name": _example_value(args[1])} if len(args) == 2 else {}
    if dataclasses.is_dataclass(hint):  # two of its keys, with their defaults
        defaults = {f.name: _default(f) for f in dataclasses.fields(hint)}
        return dict([(name, value) for name, value in defaults.items() if _is_example(value)][:2])
    return {int: 1, float: 0.1, bool: True, str: "name"}.get(hint, 0)


def _override_text(value: Any) -> str:
    """A value as it is written on the command line."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if value is None:
        return "null"
    if isinstance(value, str):
        return repr(value)
    if isinstance(value, (list, tuple)):
        return "[" + ",".join(_override_text(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ",".join(f"{k}:{_override_text(v)}" for k, v in value.items()) + "}"
    return str(value)


def _key_text(parts: list[str | int]) -> str:
    text = ""
    for part in parts:
        text += f"[{part}]" if isinstance(part, int) else (f".{part}" if text else part)
    return text
