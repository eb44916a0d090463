"""Validation of planner parameters against the CLI's schema (`quadplan list --json`, key
"schema": section -> dotted key -> {type, unit, default, min, max, min_exclusive,
max_exclusive, allow_inf, description}). bench and tune check every planner_config /
combo_params / --params entry with it before anything runs, so a typo or an out-of-range value
is one error line (exit 2), not a sweep of failed episodes.
"""

import math

INF_TEXT = (".inf", "inf", "+.inf", ".Inf", ".INF")


def _is_number(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _number(v, allow_inf):
    """v as float, or None if it is not a number of the schema's kind."""
    if isinstance(v, str) and v in INF_TEXT and allow_inf:
        return math.inf
    if not _is_number(v):
        return None
    return float(v)


def range_text(e):
    lo, hi = e.get("min"), e.get("max")
    if lo is not None and hi is not None:
        return (f"{'(' if e.get('min_exclusive') else '['}{lo}, {hi}"
                f"{')' if e.get('max_exclusive') else ']'}")
    if lo is not None:
        return f"{'>' if e.get('min_exclusive') else '>='} {lo}"
    if hi is not None:
        return f"{'<' if e.get('max_exclusive') else '<='} {hi}"
    return "any number"


def in_range(x, e):
    if math.isnan(x):
        return False
    if math.isinf(x):
        return bool(e.get("allow_inf")) and x > 0
    lo, hi = e.get("min"), e.get("max")
    if lo is not None and (x <= lo if e.get("min_exclusive") else x < lo):
        return False
    if hi is not None and (x >= hi if e.get("max_exclusive") else x > hi):
        return False
    return True


def check_value(name, v, e):
    """Raises ValueError if v does not fit schema entry e."""
    t = e.get("type")
    if t == "bool":
        if not isinstance(v, bool):
            raise ValueError(f"{name}: expected true or false, got {v!r}")
        return
    if t == "string":
        if not isinstance(v, str):
            raise ValueError(f"{name}: expected a string, got {v!r}")
        return
    if t in ("int", "number"):
        x = _number(v, e.get("allow_inf"))
        if x is None or (t == "int" and not (isinstance(v, int) or
                                              (isinstance(v, float) and v.is_integer()))):
            raise ValueError(f"{name}: expected {'an integer' if t == 'int' else 'a number'}, "
                             f"got {v!r}")
        if not in_range(x, e):
            raise ValueError(f"{name} must be {range_text(e)} (got {v!r})")
        return
    if t in ("vec3", "list"):
        if not isinstance(v, list) or (t == "vec3" and len(v) != 3):
            raise ValueError(f"{name}: expected a list{' of 3 numbers' if t == 'vec3' else ''}, "
                             f"got {v!r}")
        for x in v:
            f = _number(x, e.get("allow_inf"))
            if f is None or not in_range(f, e):
                raise ValueError(f"{name}: elements must be {range_text(e)} (got {v!r})")


def flatten(d, prefix=""):
    """{"a": {"b": 1}} -> {"a.b": 1} (lists and scalars are leaves)."""
    out = {}
    for k, v in (d or {}).items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(flatten(v, key + "."))
        else:
            out[key] = v
    return out


def validate_config(cfg, schema, where="config"):
    """Checks a nested `plan --config` mapping; raises ValueError naming the first bad key."""
    if cfg is None:
        return
    if not isinstance(cfg, dict):
        raise ValueError(f"{where}: expected a mapping of sections, got {cfg!r}")
    for section, body in cfg.items():
        sec = schema.get(section)
        if sec is None:
            raise ValueError(f"{where}: unknown section '{section}' (known: "
                             f"{', '.join(sorted(schema))})")
        if body is None:
            continue
        if not isinstance(body, dict):
            raise ValueError(f"{where}: section '{section}' must be a mapping")
        for key, v in flatten(body).items():
            e = sec.get(key)
            if e is None:
                raise ValueError(f"{where}: unknown parameter '{section}.{key}' (keys of "
                                 f"{section}: {', '.join(sec)})")
            check_value(f"{where}: {section}.{key}", v, e)


def lookup(schema, dotted):
    """Schema entry of 'section.key.sub' or None."""
    section, _, key = dotted.partition(".")
    return (schema.get(section) or {}).get(key) if key else None


def validate_search_space(specs, schema):
    """tune --params: every name exists, is numeric (or a string/bool for choices) and its
    [low, high] lies inside the allowed range."""
    for s in specs:
        e = lookup(schema, s.name)
        if e is None:
            section = s.name.partition(".")[0]
            known = ", ".join(f"{section}.{k}" for k in (schema.get(section) or {}))
            raise ValueError(f"--params: unknown parameter '{s.name}'" +
                             (f" (known: {known})" if known else
                              f" (sections: {', '.join(sorted(schema))})"))
        if getattr(s, "choices", None):
            for c in s.choices:
                check_value(f"--params {s.name}", c, e)
            continue
        if e.get("type") not in ("int", "number"):
            raise ValueError(f"--params {s.name}: a {e.get('type')} parameter has no numeric "
                             "range; give choices a|b")
        if e.get("type") == "int" and not getattr(s, "integer", False):
            raise ValueError(f"--params {s.name}: integer parameter, add ':int'")
        for x in (s.low, s.high):
            if not in_range(float(x), e):
                raise ValueError(f"--params {s.name}: bound {x} outside the allowed range "
                                 f"{range_text(e)}")


def schema_of(registry):
    """The "schema" of a `list --json` document; ValueError if the CLI gives none."""
    s = (registry or {}).get("schema")
    if not isinstance(s, dict) or not s:
        raise ValueError("the episode executable's `list --json` has no parameter \"schema\"; "
                         "planner parameters cannot be validated (rebuild the CLI)")
    return s


def validate_sweep(sweep, registry, combo_names_must_match=True):
    """planner_config, every combo_params entry and every combination's merged parameters;
    a combo_params name that is not one of the sweep's combinations is a typo (unless
    combo_names_must_match is False: tune reuses a bench sweep for one combination)."""
    combos = sweep.combos(registry)  # unknown combination names first
    schema = schema_of(registry)
    validate_config(sweep.cfg.get("planner_config"), schema, "planner_config")
    for name, params in (sweep.cfg.get("combo_params") or {}).items():
        validate_config(params, schema, f"combo_params.{name}")
    names = {c.name for c in combos}
    for name in sweep.cfg.get("combo_params") or {}:
        if combo_names_must_match and name not in names:
            raise ValueError(f"combo_params.{name}: not a combination of this sweep "
                             f"({', '.join(sorted(names))})")
    for c in combos:
        validate_config(c.params, schema, f"combination {c.name}")
    return combos
