#!/usr/bin/env python3
"""The shape every technique file keeps (samples/<name>/technique.{h,cpp}):
  - the judge stays out: no header of common/reference/ is included, except reference/brush.h
    in texture_brush, which makes the brush textures the technique draws with (an input, not
    a judgement); so a bug shared by the GL path and the reference cannot cancel out;
  - the part a page shows sits between one `// [technique]` and one `// [/technique]` line;
  - technique.cpp stays short enough to read in one sitting: at most 220 lines (the design's
    "about 200"; the longest measured 200).
Prints one line per file and exits 1 if any fails."""
import argparse
import re
import sys
from pathlib import Path

ALLOWED = {("texture_brush", "reference/brush.h")}
MAX_LINES = 220


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--source", required=True)
    a = ap.parse_args()
    samples = Path(a.source) / "samples"
    failed = checked = 0
    for d in sorted(p for p in samples.iterdir() if (p / "main.cpp").is_file()):
        cpp, h = d / "technique.cpp", d / "technique.h"
        problems = []
        if not cpp.is_file() or not h.is_file():
            problems.append("no technique.h and technique.cpp")
        else:
            for f in (h, cpp):
                for inc in re.findall(r'#include\s+"(reference/[^"]+)"', f.read_text()):
                    if (d.name, inc) not in ALLOWED:
                        problems.append(f"{f.name} includes the judge's {inc}")
            text = cpp.read_text()
            begins = len(re.findall(r"^\s*// \[technique\]\s*$", text, re.M))
            ends = len(re.findall(r"^\s*// \[/technique\]\s*$", text, re.M))
            if begins < 1 or begins != ends:
                problems.append(f"{begins} '// [technique]' and {ends} '// [/technique]' lines")
            n = text.count("\n")
            if n > MAX_LINES:
                problems.append(f"technique.cpp has {n} lines (at most {MAX_LINES})")
        checked += 1
        failed += bool(problems)
        print(f"{'FAIL' if problems else 'PASS'}  {d.name}: "
              + ("; ".join(problems) if problems else "technique files in shape"))
    print(f"{checked - failed} passed, {failed} failed")
    return 1 if failed or not checked else 0


if __name__ == "__main__":
    sys.exit(main())
