#!/usr/bin/env python3
"""The teaching pages (samples/*/README.md, samples/README.md, README.md) against their sources.

    python3 tests/test_pages.py [--source DIR]

Checks, each printing what it found:
  code      every marked part of samples/<name>/technique.cpp (between `// [technique]` and
            `// [/technique]`) stands verbatim in a ```cpp block of that sample's page;
  images    every image link of every page names a file that exists, every image in
            samples/*/img/ is shown by a page, and every heatmap (img/diff_*.png) is followed
            by the colour legend within a few lines;
  blocks    `scripts/figures.py --check` regenerates every block that runs no sample (code,
            performance targets from their one stored run) byte for byte;
  legend    the legend's scale and colours in figures.py equal the C++ ones that draw the
            heatmaps (common/app/sample_app.h, common/image/compare.cpp);
  words     each sample page has a `## Study` section and fewer than WORD_LIMIT words before it
            (fenced code not counted: it is the technique's own file);
  study     a flag that only a sample's study program takes (samples/<name>/study.cpp) is
            written with that program's name (`<name>_study`) in the same paragraph;
  voice     no page speaks of what is "not yet" done, of issues, of sessions, or of who tried
            what ("we", "tried once", "by editing main.cpp").
Exit 0 when all pass, 1 otherwise.
"""

import argparse
import re
import subprocess
import sys
from pathlib import Path

# The pages' shape asks that the part before Study reads in about ten minutes: ~1,500 words
# (notes/style.md, "The shape a page can take").
WORD_LIMIT = 1500
# How many lines after a heatmap its legend may come (a caption line sits between them).
LEGEND_WITHIN = 6
LEGEND = "diff_legend.png"
IMAGE_RE = re.compile(r"!\[[^\]]*\]\(([^)\s]+)\)|<img [^>]*src=\"([^\"]+)\"")
FENCE_RE = re.compile(r"^```.*?^```", re.S | re.M)
CPP_RE = re.compile(r"^```cpp\n(.*?)^```", re.S | re.M)
VOICE = [r"\bnot yet\b", r"\bnot done yet\b", r"\bissue\b", r"\bthis session\b", r"\bwas lent\b",
         r"\bwe\b", r"\btried once\b", r"\bby editing\b", r"\btried by hand\b"]
# Flags a study program declares: add_flag("--x" / add_option("--x".
FLAG_RE = re.compile(r"add_(?:flag|option)\(\s*\"(--[a-z0-9-]+)")


def figures_module(root):
    """scripts/figures.py of the tree under test (its marker parsing and legend constants)."""
    sys.path.insert(0, str(root / "scripts"))
    import figures
    return figures


def sample_dirs(root):
    return sorted(p.parent for p in (root / "samples").glob("*/sample.json"))


def pages(root):
    out = [d / "README.md" for d in sample_dirs(root)]
    out += [root / "samples" / "README.md", root / "README.md"]
    return [p for p in out if p.exists()]


def check_code(root):
    bad = []
    for d in sample_dirs(root):
        parts = figures_module(root).technique_lines(d / "technique.cpp")
        page = (d / "README.md").read_text()
        blocks = CPP_RE.findall(page)
        for i, part in enumerate(parts):
            if not any(part in b for b in blocks):
                bad.append(f"{d.name}: marked part {i + 1} of technique.cpp is not in a ```cpp "
                           f"block of README.md (run scripts/figures.py --static)")
        if not parts:  # tests/test_technique_files.py fails a technique without markers
            bad.append(f"{d.name}: technique.cpp has no marked part to compare with the page")
        print(f"code: {d.name}: {len(parts)} marked part(s)")
    return bad


def check_images(root):
    bad, shown = [], set()
    for page in pages(root):
        lines = page.read_text().splitlines()
        for n, line in enumerate(lines):
            for m in IMAGE_RE.finditer(line):
                link = m.group(1) or m.group(2)
                if "://" in link:
                    continue
                target = (page.parent / link).resolve()
                shown.add(target)
                if not target.is_file():
                    bad.append(f"{page.relative_to(root)}:{n + 1}: image {link} does not exist")
                if Path(link).name.startswith("diff_") and Path(link).name != LEGEND:
                    near = "\n".join(lines[n:n + LEGEND_WITHIN + 1])
                    if LEGEND not in near:
                        bad.append(f"{page.relative_to(root)}:{n + 1}: heatmap {link} has no "
                                   f"legend ({LEGEND}) within {LEGEND_WITHIN} lines")
    for img in sorted((root / "samples").glob("*/img/*.png")):
        if img.resolve() not in shown:
            bad.append(f"{img.relative_to(root)}: generated but shown by no page")
    print(f"images: {len(shown)} distinct images linked")
    return bad


def check_blocks(root):
    p = subprocess.run([sys.executable, str(root / "scripts" / "figures.py"), "--check"],
                       capture_output=True, text=True)
    print(f"blocks: figures.py --check exit {p.returncode}")
    return [] if p.returncode == 0 else [p.stderr.strip() or "figures.py --check failed"]


def check_legend(root):
    figures = figures_module(root)
    app = (root / "common" / "app" / "sample_app.h").read_text()
    full = float(re.search(r"kDiffFullScale\s*=\s*([0-9.]+)", app).group(1))
    num, den = re.search(r"kDiffNoiseFloor\s*=\s*([0-9.]+)\s*/\s*([0-9.]+)", app).groups()
    src = (root / "common" / "image" / "compare.cpp").read_text()
    stops = [(float(t), tuple(float(c) for c in (r, g, b))) for t, r, g, b in re.findall(
        r"\{([0-9.]+), \{([0-9.]+)f, ([0-9.]+)f, ([0-9.]+)f\}\}", src)]
    bad = []
    if full != figures.DIFF_FULL_SCALE:
        bad.append(f"legend: full scale {figures.DIFF_FULL_SCALE} in figures.py, {full} in C++")
    if abs(float(num) / float(den) - figures.DIFF_NOISE_FLOOR) > 1e-12:
        bad.append(f"legend: noise floor differs from C++ ({num}/{den})")
    if stops != figures.RAMP_STOPS:
        bad.append(f"legend: ramp stops differ from compare.cpp's {stops}")
    print(f"legend: full scale {full}, noise floor {num}/{den}, {len(stops)} ramp stops")
    return bad


def words_before_study(text):
    head = text.split("\n## Study", 1)[0]
    head = FENCE_RE.sub("", head)
    head = re.sub(r"<!--.*?-->", "", head, flags=re.S)
    return len(head.split())


def check_words(root):
    bad = []
    for d in sample_dirs(root):
        text = (d / "README.md").read_text()
        n = words_before_study(text)
        print(f"words: {d.name}: {n} before ## Study")
        if "\n## Study" not in text:
            bad.append(f"{d.name}/README.md: no '## Study' section")
        elif n >= WORD_LIMIT:
            bad.append(f"{d.name}/README.md: {n} words before ## Study (limit {WORD_LIMIT})")
    return bad


def study_only_flags(d):
    """The flags samples/<name>/study.cpp adds that the sample's own program does not take."""
    study = d / "study.cpp"
    if not study.exists():
        return set()
    own = set()
    for f in ("main.cpp", "program.h"):
        if (d / f).exists():
            own |= set(FLAG_RE.findall((d / f).read_text()))
    return set(FLAG_RE.findall(study.read_text())) - own


def check_study_flags(root):
    bad = []
    for d in sample_dirs(root):
        flags = study_only_flags(d)
        if not flags:
            continue
        text = FENCE_RE.sub("", (d / "README.md").read_text())
        program = f"{d.name}_study"
        uses = 0
        for para in re.split(r"\n\s*\n", text):
            for flag in sorted(flags):
                if re.search(rf"`[^`\n]*{re.escape(flag)}\b[^`\n]*`", para):
                    uses += 1
                    if program not in para:
                        bad.append(f"{d.name}/README.md: `{flag}` (a flag of {program}) in a "
                                   f"paragraph that does not name {program}: "
                                   f"{para.strip()[:70]!r}")
        print(f"study: {d.name}: {len(flags)} study-only flag(s), {uses} paragraph use(s)")
    return bad


def check_voice(root):
    bad = []
    for page in pages(root)[:-1]:  # README.md's own sections belong to the whole suite
        for n, line in enumerate(page.read_text().splitlines()):
            for v in VOICE:
                if re.search(v, line, re.I):
                    bad.append(f"{page.relative_to(root)}:{n + 1}: '{re.search(v, line, re.I).group(0)}'")
    return bad


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--source", default=str(Path(__file__).resolve().parent.parent))
    root = Path(ap.parse_args().source).resolve()
    bad = []
    for check in (check_code, check_images, check_blocks, check_legend, check_words,
                  check_study_flags, check_voice):
        bad += check(root)
    for b in bad:
        print("FAIL:", b)
    print("pages:", "FAIL" if bad else "ok", f"({len(bad)} problems)")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
