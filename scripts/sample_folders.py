"""The sample folders, the one place that says which samples exist and what each declares.

A sample is a folder samples/<name>/ holding main.cpp (CMake builds it as the program <name>)
and sample.json, its declaration for everything outside the program:

  {
    "summary": "...",                          # one line, for listings
    "checks": "checks.py",                     # optional: tests/test_samples.py imports it and
                                               #   calls its checks(t) once per backend
    "figures": [{"args": [...],                # optional: runs for the page's pictures
                 "images": {"--out": "book4"},   #   (scripts/figures.py writes img/<name>.png)
                 "program": "<name>_study"}],    #   optional: another program of the sample
    "techniques": ["accum_jitter"]             # optional: other samples' technique libraries
                                               #   it calls (samples/CMakeLists.txt links them)
  }

Stored regression images are not declared here: they are aa_regress's baselines of the scene
folder scenes/ (scenes/<scene>.regress.json names the runs; reference_images/README.md).
sweep.json beside it is the report's declaration (scripts/report.py). AA_SAMPLES_DIR names
another folder of samples (the discovery test uses one made in a temporary folder).
"""

import json
import os
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DECLARATION = "sample.json"
KEYS = {"summary", "checks", "figures", "comment", "techniques"}


class BadDeclaration(Exception):
    """A sample.json that cannot be used; the message names the file and the field."""


def samples_dir():
    return Path(os.environ.get("AA_SAMPLES_DIR") or ROOT / "samples")


def _checked(path, decl):
    if not isinstance(decl, dict):
        raise BadDeclaration(f"{path}: the top level must be an object")
    unknown = sorted(set(decl) - KEYS)
    if "goldens" in unknown:
        raise BadDeclaration(f"{path}: 'goldens' moved to scenes/<scene>.regress.json (aa_regress)")
    if unknown:
        raise BadDeclaration(f"{path}: unknown field '{unknown[0]}'")
    for key in ("figures",):
        entries = decl.get(key, [])
        if not isinstance(entries, list) or not all(
                isinstance(e, dict) and isinstance(e.get("args", []), list) for e in entries):
            raise BadDeclaration(f"{path}: '{key}' must be a list of objects with an 'args' list")
    return decl


def discover(folder=None):
    """{name: declaration} of every sample folder, sorted by name. A declaration gets "dir"."""
    folder = Path(folder) if folder else samples_dir()
    found = {}
    for d in sorted(p for p in folder.iterdir() if p.is_dir()):
        decl_path = d / DECLARATION
        if not (d / "main.cpp").is_file() or not decl_path.is_file():
            continue
        try:
            decl = json.loads(decl_path.read_text())
        except ValueError as e:
            raise BadDeclaration(f"{decl_path}: not JSON: {e}") from None
        found[d.name] = {**_checked(decl_path, decl), "dir": d}
    return found


def names(folder=None):
    return list(discover(folder))
