#!/usr/bin/env python3
"""Adding a sample is adding a folder: every consumer of the sample list finds a new one.

A temporary copy of samples/ (links to the real folders) gets a trivial sample folder,
zz_trivial (main.cpp, sample.json with checks and figures); then CMake's discovery
(samples/discover.cmake, as samples/CMakeLists.txt and tests/samples.cmake use it) and the
scripts' (scripts/sample_folders.py, as tests/test_samples.py,
scripts/figures.py and tests/determinism.py use it) must list it with what it declares. The
folder is removed and must be gone from the lists again. Prints one line per check.
"""
import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

NAME = "zz_trivial"
DECLARATION = {"summary": "a trivial sample", "checks": "checks.py",
               "figures": [{"args": [], "images": {"--out": "trivial"}}]}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cmake", required=True)
    ap.add_argument("--source", required=True)
    a = ap.parse_args()
    source = Path(a.source).resolve()
    sys.path.insert(0, str(source / "scripts"))
    import sample_folders
    real = sample_folders.names(source / "samples")
    failed = 0

    def check(name, ok, detail):
        nonlocal failed
        print(f"{'PASS' if ok else 'FAIL'}  {name}: {detail}")
        failed += not ok

    def listings(root):
        env = {**os.environ, "AA_SAMPLES_DIR": str(root)}
        p = subprocess.run([a.cmake, f"-DAA_SAMPLES_ROOT={root}", "-P",
                            str(source / "samples" / "list_samples.cmake")],
                           capture_output=True, text=True)
        cmake = p.stderr.split("\n") if p.returncode == 0 else [f"exit {p.returncode}"]
        tests = subprocess.run([sys.executable, str(source / "tests" / "test_samples.py"),
                                "--help"], capture_output=True, text=True, env=env).stdout
        figures = subprocess.run([sys.executable, str(source / "scripts" / "figures.py"),
                                  "--bin", str(root / "no-bin"), "--only", NAME, "--no-images"],
                                 capture_output=True, text=True, env=env).stderr
        os.environ["AA_SAMPLES_DIR"] = str(root)
        try:
            names = sample_folders.names()
        finally:
            del os.environ["AA_SAMPLES_DIR"]
        return {"cmake": [ln.strip() for ln in cmake if ln.strip()], "tests": tests,
                "figures": figures.strip(), "python": names}

    with tempfile.TemporaryDirectory(prefix="aa-discovery-") as tmp:
        root = Path(tmp) / "samples"
        root.mkdir()
        for n in real:
            (root / n).symlink_to(source / "samples" / n, target_is_directory=True)
        folder = root / NAME
        folder.mkdir()
        (folder / "main.cpp").write_text("int main() { return 0; }\n")
        (folder / "sample.json").write_text(json.dumps(DECLARATION))
        (folder / "checks.py").write_text("def checks(t):\n    pass\n")
        got = listings(root)
        check("cmake builds it and registers its checks", f"{NAME} checks" in got["cmake"]
              and all(any(c.split()[0] == n for c in got["cmake"]) for n in real),
              " | ".join(got["cmake"]))
        check("scripts list it", got["python"] == sorted(real + [NAME]), ", ".join(got["python"]))
        check("test_samples.py offers it", NAME in got["tests"], "--sample choices")
        check("figures.py knows it", f"{NAME} not built" in got["figures"], got["figures"])
        shutil.rmtree(folder)
        gone = listings(root)
        check("removed, it is gone", NAME not in gone["python"] and NAME not in gone["tests"] and
              not any(c.startswith(NAME) for c in gone["cmake"]) and
              "no sample folder" in gone["figures"], ", ".join(gone["python"]))
    print(f"{5 - failed} passed, {failed} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
