"""Sweeps: reading samples/<name>/sweep.json and planning the runs (format: scripts/report.py)."""

import itertools
import json
import math
from pathlib import Path

from report_common import BadSweep, QUICK_KEYS, SWEEP_KEYS, fmt_value, num, safe_name

# ------------------------------------------------------------------------------------------------
# Sweeps


def _check_flag(origin, field, flag):
    if not isinstance(flag, str) or not flag.startswith("--"):
        raise BadSweep(f"{origin}: {field}: expected a flag like \"--samples\", got {flag!r}")


def _check_values(origin, field, values):
    if not isinstance(values, list) or not values:
        raise BadSweep(f"{origin}: {field}: expected a non-empty list")
    for v in values:
        if not isinstance(v, (str, int, float, bool)):
            raise BadSweep(f"{origin}: {field}: values must be strings, numbers or booleans")


def load_sweep(path, quick):
    """Reads and validates one sweep.json; returns its effective form (quick merged in)."""
    origin = str(path)
    try:
        raw = json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, ValueError) as e:
        raise BadSweep(f"{origin}: cannot read JSON: {e}".replace("\n", " "))
    if not isinstance(raw, dict):
        raise BadSweep(f"{origin}: expected a JSON object")
    unknown = sorted(set(raw) - SWEEP_KEYS)
    if unknown:
        raise BadSweep(f"{origin}: unknown key {unknown[0]!r} (known: {', '.join(sorted(SWEEP_KEYS))})")
    s = dict(raw)
    if quick and "quick" in raw:
        q = raw["quick"]
        if not isinstance(q, dict):
            raise BadSweep(f"{origin}: quick: expected an object")
        bad = sorted(set(q) - QUICK_KEYS)
        if bad:
            raise BadSweep(f"{origin}: quick.{bad[0]}: not allowed here")
        for k, v in q.items():
            if k == "axes":
                if not isinstance(v, dict):
                    raise BadSweep(f"{origin}: quick.axes: expected an object")
                merged = dict(raw.get("axes", {}))
                for flag, values in v.items():
                    if flag not in merged:
                        raise BadSweep(f"{origin}: quick.axes.{flag}: not an axis of the full sweep")
                    merged[flag] = values
                s["axes"] = merged
            else:
                s[k] = v
    s.pop("quick", None)
    s.pop("comment", None)

    if not isinstance(s.get("program"), str) or not s["program"]:
        raise BadSweep(f"{origin}: program: expected the binary's name")
    _check_values(origin, "scenes", s.get("scenes"))
    if not all(isinstance(x, str) for x in s["scenes"]):
        raise BadSweep(f"{origin}: scenes: expected names or .json paths")
    axes = s.get("axes", {})
    if not isinstance(axes, dict):
        raise BadSweep(f"{origin}: axes: expected an object of flag -> list of values")
    for flag, values in axes.items():
        _check_flag(origin, "axes", flag)
        _check_values(origin, f"axes.{flag}", values)
    fixed = s.get("fixed", {})
    if not isinstance(fixed, dict):
        raise BadSweep(f"{origin}: fixed: expected an object of flag -> value")
    for flag, v in fixed.items():
        _check_flag(origin, "fixed", flag)
        if flag in axes:
            raise BadSweep(f"{origin}: fixed.{flag}: also an axis")
        _check_values(origin, f"fixed.{flag}", [v])
    for key in ("exclude", "include"):
        entries = s.get(key, [])
        if not isinstance(entries, list) or not all(isinstance(e, dict) for e in entries):
            raise BadSweep(f"{origin}: {key}: expected a list of objects")
        for i, e in enumerate(entries):
            for flag in e:
                if key == "exclude" and flag in ("scene", "backend", "driver"):
                    continue
                if flag not in axes:
                    raise BadSweep(f"{origin}: {key}[{i}].{flag}: not an axis")
    series = s.get("series", list(axes)[1:])
    if not isinstance(series, list) or any(f not in axes for f in series):
        raise BadSweep(f"{origin}: series: expected a list of axes")
    repeat = s.get("repeat", 5)
    if not isinstance(repeat, int) or isinstance(repeat, bool) or not 1 <= repeat <= 1000:
        raise BadSweep(f"{origin}: repeat: expected an integer in [1, 1000]")
    showcase = s.get("showcase", {})
    if not isinstance(showcase, dict):
        raise BadSweep(f"{origin}: showcase: expected an object")

    return {
        "file": origin,
        "dir": str(Path(path).resolve().parent),
        "program": s["program"],
        "title": s.get("title", s["program"]),
        "description": s.get("description", ""),
        "scenes": list(s["scenes"]),
        "axes": {f: list(v) for f, v in axes.items()},
        "fixed": dict(fixed),
        "exclude": list(s.get("exclude", [])),
        "include": list(s.get("include", [])),
        "series": list(series),
        "knob": next(iter(axes), None),
        "repeat": repeat,
        "showcase": showcase,
    }


def load_sweeps(samples_dir, quick):
    files = sorted(Path(samples_dir).glob("*/sweep.json"))
    sweeps = [load_sweep(f, quick) for f in files]
    names = [s["program"] for s in sweeps]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise BadSweep(f"{samples_dir}: program {dup[0]!r} is declared by two sweep.json files")
    return sweeps


def _matches(entry, combo, scene, backend, driver):
    where = {"scene": scene, "backend": backend, "driver": driver}
    for key, want in entry.items():
        have = where[key] if key in where else combo.get(key)
        wants = want if isinstance(want, list) else [want]
        if have not in wants:
            return False
    return True


def combinations(sweep, scene, backend, driver=None):
    """The sweep's combinations (dicts flag -> value, in axis order) for one scene, backend and
    driver."""
    axes = sweep["axes"]
    out = []
    for values in itertools.product(*axes.values()):
        combo = dict(zip(axes, values))
        if not any(_matches(e, combo, scene, backend, driver) for e in sweep["exclude"]):
            out.append(combo)
    for extra in sweep["include"]:
        combo = {f: extra.get(f, vals[0]) for f, vals in axes.items()}
        if combo not in out:
            out.append(combo)
    return out


def _nearest(value, choices):
    if value in choices:
        return value
    if num(value) is not None and all(num(c) is not None for c in choices):
        return min(choices, key=lambda c: (abs(math.log(max(c, 1e-9)) - math.log(max(value, 1e-9))),
                                           choices.index(c)))
    return choices[0]


def showcase_of(sweep, combos_by_scene):
    """(scene, combo) of the showcase run: the declared one, or the closest swept one."""
    want = sweep["showcase"]
    scene = want.get("scene")
    scene = scene if scene in combos_by_scene else sweep["scenes"][0]
    combos = combos_by_scene[scene]
    if not combos:
        return None
    target = {f: _nearest(want.get(f, vals[0]), vals) for f, vals in sweep["axes"].items()}

    def distance(c):  # axes in order of importance: the first decides first
        return [0 if c[f] == target[f] else 1 for f in sweep["axes"]]

    return scene, min(combos, key=distance)


def settings_text(flags):
    return " ".join(f"{f.lstrip('-')}={fmt_value(v)}" for f, v in flags)


def driver_backend_pairs(drivers, backends):
    """[(driver, backend, env, sweep)] in run order. drivers: [{"name", "backends", "env",
    "sweep"}] (report_running's resolve_drivers), or None for the caller's environment on every
    backend ("default")."""
    if not drivers:
        return [("default", b, {}, None) for b in backends]
    return [(d["name"], b, d.get("env", {}), d.get("sweep")) for d in drivers
            for b in d["backends"]]


def plan_runs(sweeps, backends, drivers=None, other_sweeps=None):
    """Every run of the report, in a fixed order: driver, backend, sample, scene, combination.
    other_sweeps: {"quick" or "full": sweeps} for drivers whose "sweep" asks for another mode
    than the report's (--drivers softpipe:egl@quick)."""
    runs = []
    used_names = set()
    for driver, backend, env, mode in driver_backend_pairs(drivers, backends):
        for sw in (other_sweeps or {}).get(mode, sweeps):
            combos_by_scene = {sc: combinations(sw, sc, backend, driver) for sc in sw["scenes"]}
            show = showcase_of(sw, combos_by_scene)
            for scene in sw["scenes"]:
                for combo in combos_by_scene[scene]:
                    flags = list(combo.items()) + list(sw["fixed"].items())
                    settings = settings_text(flags)
                    scene_label = Path(scene).stem if scene.endswith(".json") else scene
                    stem = safe_name(f"{sw['program']}-{driver}-{backend}-{scene_label}-"
                                     + "_".join(f"{f.lstrip('-')}{fmt_value(v)}" for f, v in flags))
                    name, k = stem, 2
                    while name in used_names:
                        name, k = f"{stem}-{k}", k + 1
                    used_names.add(name)
                    runs.append({
                        "index": len(runs) + 1,
                        "sample": sw["program"],
                        "driver": driver,
                        "env": dict(env),  # what the run sets: GALLIUM_DRIVER, or nothing
                        "sweep": mode,  # None: the report's mode; "quick"/"full": the driver's
                        "backend": backend,
                        "scene": scene_label,
                        "scene_arg": scene,
                        "flags": flags,
                        "settings": settings,
                        "repeat": sw["repeat"],
                        "showcase": show == (scene, combo),
                        "image_stem": name,
                    })
    return runs
