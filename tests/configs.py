"""Test configs made by parsing a TOML file, changing settings by name, and writing a copy."""

import json
import math
import tomllib
from datetime import datetime
from pathlib import Path
from typing import Any

from tasks.config import Config, load_config


def _value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float) and not math.isfinite(value):
        return "nan" if math.isnan(value) else ("inf" if value > 0 else "-inf")
    if isinstance(value, int | float):
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, datetime):
        return value.isoformat()
    if isinstance(value, list):
        return "[" + ", ".join(_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{json.dumps(k)} = {_value(v)}" for k, v in value.items()) + " }"
    raise TypeError(f"cannot write {type(value).__name__} as TOML")


def _table(name: str, table: dict) -> list[str]:
    """`[name]` and its settings; a setting that holds tables becomes its own `[name.key]`."""
    nested = [k for k, v in table.items() if isinstance(v, dict) and _has_tables(v)]
    lines = [f"[{name}]"] if name else []
    lines += [f"{json.dumps(k)} = {_value(v)}" for k, v in table.items() if k not in nested]
    for key in nested:
        lines += ["", *_table(f"{name}.{json.dumps(key)}" if name else json.dumps(key), table[key])]
    return lines


def _has_tables(table: dict) -> bool:
    return any(isinstance(v, dict) for v in table.values())


def to_toml(settings: dict[str, Any]) -> str:
    """A TOML document of `settings` (top-level tables, scalars, lists and inline tables)."""
    top = {k: v for k, v in settings.items() if not isinstance(v, dict)}
    lines = [f"{json.dumps(k)} = {_value(v)}" for k, v in top.items()]
    for name, table in settings.items():
        if isinstance(table, dict):
            lines += ["", *_table(json.dumps(name), table)]
    return "\n".join(lines).lstrip() + "\n"


def _merge(base: dict, changes: dict) -> dict:
    merged = dict(base)
    for key, value in changes.items():
        if isinstance(value, dict) and isinstance(base.get(key), dict):
            merged[key] = _merge(base[key], value)
        else:
            merged[key] = value
    return merged


def edited_config(base: Path, out: Path, changes: dict[str, dict[str, Any]]) -> Config:
    """Write `base` with `changes` ({section: {setting: value}}) to `out`; returns it, validated.

    Every changed setting is read back from the written file, so a change that did not take
    (a misspelt name, a setting the file's model ignores) fails here instead of passing unseen.
    """
    merged = _merge(tomllib.loads(base.read_text()), changes)
    out.write_text(to_toml(merged))
    config = load_config(out)
    for section, values in changes.items():
        for key, value in values.items():
            got = getattr(getattr(config, section), key)
            got = got.model_dump(mode="python") if hasattr(got, "model_dump") else got
            assert got == value, f"{out}: {section}.{key} reads back as {got!r}, not {value!r}"
    return config
