#!/usr/bin/env python3
"""Every program of the suite on bad input: a table of cases, one program call each.

The rule every program must keep (notes/HELPERS.md, common/core/errors.h):
  * exit status 2;
  * stderr is exactly ONE line of UTF-8 text without control characters, and it names the
    problem: each case lists words (the flag, the field, the file) that must appear in it,
    compared case-insensitively;
  * no output is created: each case runs in a fresh empty folder (its working directory, where
    every output path of the case points), which must still be empty afterwards, temporaries
    included; the shared input fixtures must be unchanged too.

Cases whose program is not built are skipped (exit 77 if any is, so CTest shows SKIP, never a
pass). A case marked "may_skip" needs a GL backend to reach the bad input; if the program says
SKIP (exit 77) there, the case is skipped, not failed. The read-only-folder case is not
applicable when running as root (CI does: root ignores write bits); it is reported as such, and
the unwritable-path cases under a regular file (/etc/passwd/x.png) cover root too.

Usage: bad_input.py --bin BUILD/bin [--only REGEX] [--keep] [--list]
Prints one line per case and a closing "N passed, M failed" line; exits 1 on any failure.
"""
import argparse
import json
import os
import re
import shutil
import stat
import struct
import subprocess
import sys
import tempfile
import zlib

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                                "scripts"))
import aa_worker  # noqa: E402  one worker process per program (core/worker.h)

SKIP = 77
BAD_INPUT = 2
# Per call: the slowest cases read a 55 MB scene of 10^6 + 1 primitives (about 3 s of CPU,
# measured in test_scene) before refusing it; allow for a loaded 2-core machine.
TIMEOUT_S = 180
# Lines the GL drivers (Mesa's loader, libEGL) may print on their own; they are not the
# program's message, so they do not count against the one-line rule.
DRIVER_NOISE = re.compile(r"^(libEGL warning|MESA-LOADER|MESA: |ATTENTION: |pci id for fd)")


# ---------------------------------------------------------------------------------------------
# Fixtures: the inputs the cases read. Written once per run into FX; no case may change them.

def png_bytes(width, height, rgba=(255, 0, 0, 255)):
    """A valid 8-bit RGBA PNG of one colour (no imaging library needed)."""
    def chunk(kind, data):
        body = kind + data
        return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body))
    row = b"\x00" + bytes(rgba) * width
    return (b"\x89PNG\r\n\x1a\n" +
            chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 6, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(row * height)) + chunk(b"IEND", b""))


def scene(**over):
    s = {"width": 16, "height": 16, "projection": {"ortho": [0, 16, 0, 16, -1, 1]},
         "primitives": [{"type": "triangle", "vertices": [[1, 1, 0], [15, 3, 0], [6, 14, 0]],
                         "color": [1, 1, 1, 1]}]}
    s.update(over)
    return json.dumps(s)


MOVING = {"type": "triangle", "vertices": [[1, 1, 0], [15, 3, 0], [6, 14, 0]],
          "color": [1, 1, 1, 1]}


def big_scene(n):
    p = '{"type":"point","position":[1,1,0],"color":[1,1,1,1]}'
    return ('{"width":16,"height":16,"projection":{"ortho":[0,16,0,16,-1,1]},"primitives":[' +
            ",".join([p] * n) + "]}")


def write_fixtures(fx):
    files = {
        "good.json": scene(),
        "malformed.json": '{"width": 16, "height": 16, "projection": {"ortho": [0, 16',
        "wrong_type.json": scene(width="16"),
        "inf.json": scene().replace("[15, 3, 0]", "[15, 1e999, 0]"),
        "nan_string.json": scene(background=[0, "NaN", 0, 1]),
        "empty.json": "",
        "size0.json": scene(width=0),
        "size_neg.json": scene(height=-1),
        "size_huge.json": scene(width=16385),
        # 1e13 px from the view: past kMaxCoordinatePx (common/scene/scene.h), where double
        # rounding in clipping reaches a visible part of a pixel.
        "too_far.json": scene(primitives=[{"type": "triangle", "vertices": [
            [1, 1, 0], [1e13, 3, 0], [6, 14, 0]], "color": [1, 1, 1, 1]}]),
        "unknown_type.json": scene(primitives=[{"type": "quad", "color": [1, 1, 1, 1]}]),
        "unknown_field.json": scene(colour=[1, 1, 1, 1]),
        "deep.json": scene(comment=json.loads("[" * 100 + "]" * 100)),
        # 10^6 + 1: one more than kMaxPrimitives (common/scene/scene.h).
        "too_many.json": big_scene(1000001),
        # Motion fields (samples/motion_blur): wrong types, a non-finite angle, a zero axis.
        "motion_rotate_text.json": scene(primitives=[dict(MOVING, motion={"rotate": {
            "center": [8, 8, 0], "degrees": "ninety"}})]),
        "motion_rotate_inf.json": scene(primitives=[dict(MOVING, motion={"rotate": {
            "center": [8, 8, 0], "degrees": 90}})]).replace('"degrees": 90', '"degrees": 1e999'),
        "motion_axis_zero.json": scene(primitives=[dict(MOVING, motion={"rotate": {
            "center": [8, 8, 0], "axis": [0, 0, 0], "degrees": 90}})]),
        "motion_translate_text.json": scene(primitives=[dict(MOVING, motion={
            "translate": "right"})]),
        "motion_empty.json": scene(primitives=[dict(MOVING, motion={})]),
        "pattern_malformed.json": "[[0.5, 0.5], [0.2",
        "pattern_inf.json": "[[0.5, 0.5], [0.25, 1e999]]",
        # Deep enough to overflow the stack of any recursive reader or printer.
        "pattern_deep.json": "[" + "[" * 200000 + "]" * 200000 + "]",
        "a.png": png_bytes(16, 16),
        "b.png": png_bytes(16, 16, (250, 0, 0, 255)),
        "small.png": png_bytes(8, 8),
        "mask8.png": png_bytes(8, 8, (255, 255, 255, 255)),
        "notpng.png": "this is not an image\n",
        "empty.png": "",
    }
    for name, data in files.items():
        mode = "wb" if isinstance(data, bytes) else "w"
        with open(os.path.join(fx, name), mode) as f:
            f.write(data)
    with open(os.path.join(fx, "not_utf8.json"), "wb") as f:
        f.write(scene(name="NAME").replace("NAME", "\udcff").encode("utf-8", "surrogateescape"))
    with open(os.path.join(fx, "pattern_not_utf8.json"), "wb") as f:
        f.write(b'[[0.5, 0.5], {"position": [0.2, 0.3], "w\xffeight": 1}]')
    a = png_bytes(16, 16)
    with open(os.path.join(fx, "truncated.png"), "wb") as f:
        f.write(a[: len(a) // 2])
    os.mkdir(os.path.join(fx, "folder.json"))  # a folder where a scene file is expected
    os.mkdir(os.path.join(fx, "folder.png"))


# ---------------------------------------------------------------------------------------------
# The table. args: {fx} = fixtures folder, {out} = the case's own empty folder (its cwd).
# words: all must appear in the stderr line (case-insensitive).

SAMPLE_COMMON = [  # (name suffix, args, words) run for every sample
    ("unknown flag", ["--bogus"], ["--bogus"]),
    ("extra positional", ["stray"], ["stray"]),
    ("flag without value", ["--repeat"], ["--repeat"]),
    ("repeat 0", ["--repeat", "0"], ["--repeat"]),
    ("repeat not a number", ["--repeat", "many"], ["--repeat", "many", "not an integer"]),
    ("repeat 1.5", ["--repeat", "1.5"], ["--repeat", "not an integer"]),
    ("threads negative", ["--threads", "-1"], ["--threads"]),
    ("threads huge", ["--threads", "100000"], ["--threads"]),
    ("unknown backend", ["--backend", "vulkan"], ["--backend"]),
    ("unknown builtin", ["--builtin", "teapot"], ["--builtin"]),
    ("scene and builtin", ["--scene", "{fx}/good.json", "--builtin", "edge"], ["--builtin"]),
    ("scene missing", ["--scene", "{fx}/missing.json"], ["missing.json"]),
    ("scene folder", ["--scene", "{fx}/folder.json"], ["folder.json"]),
    ("scene malformed", ["--scene", "{fx}/malformed.json"], ["malformed.json", "malformed"]),
    ("scene wrong type", ["--scene", "{fx}/wrong_type.json"], ["wrong_type.json", "width"]),
    ("scene 1e999", ["--scene", "{fx}/inf.json"], ["inf.json", "vertices"]),
    ("scene NaN string", ["--scene", "{fx}/nan_string.json"], ["background[1]"]),
    ("scene empty", ["--scene", "{fx}/empty.json"], ["empty.json", "empty"]),
    ("scene width 0", ["--scene", "{fx}/size0.json"], ["width"]),
    ("scene height -1", ["--scene", "{fx}/size_neg.json"], ["height"]),
    ("scene width 16385", ["--scene", "{fx}/size_huge.json"], ["width", "16385"]),
    ("scene vertex 1e13 px away", ["--scene", "{fx}/too_far.json"],
     ["too_far.json", "primitives[0].vertices[1]", "pixels"]),
    ("scene unknown primitive", ["--scene", "{fx}/unknown_type.json"], ["type", "quad"]),
    ("scene unknown field", ["--scene", "{fx}/unknown_field.json"], ["colour"]),
    ("scene 100 levels deep", ["--scene", "{fx}/deep.json"], ["comment", "nesting"]),
    ("scene 10^6+1 primitives", ["--scene", "{fx}/too_many.json"], ["primitives", "1000000"]),
    ("scene not UTF-8", ["--scene", "{fx}/not_utf8.json"], ["name", "UTF-8"]),
    ("out unknown extension", ["--out", "x.bmp"], [".bmp"]),
    ("out no extension", ["--out", "image"], ["image"]),
    ("out missing folder", ["--out", "nofolder/x.png"], ["nofolder"]),
    ("out under a regular file", ["--out", "/etc/passwd/x.png"], ["/etc/passwd"]),
    ("out is a folder", ["--out", "{fx}/folder.png"], ["folder.png"]),
    ("ref-out unknown extension", ["--ref-out", "r.jpg"], [".jpg"]),
    ("diff-out missing folder", ["--diff-out", "nofolder/d.png"], ["nofolder"]),
    ("aliased-out unknown extension", ["--aliased-out", "a.tiff"], [".tiff"]),
    # Outputs are all or nothing: /proc takes no new file (even as root, which
    # passes access(W_OK) there), so z.png and r.png must not be written either.
    ("outputs all or nothing", ["--out", "z.png", "--ref-out", "r.png", "--diff-out",
                                "/proc/d.png"], ["/proc/d.png"]),
    ("two outputs one file", ["--out", "x.png", "--ref-out", "./x.png"],
     ["--out", "--ref-out", "./x.png"]),
    ("diff-out under a regular file", ["--diff-out", "{fx}/a.png/d.png"],
     ["{fx}/a.png/d.png", "is not a folder"]),
    # Good --out, bad scene: nothing may be written, not even the (valid) --out file.
    ("good out, bad scene", ["--out", "ok.png", "--scene", "{fx}/inf.json"], ["inf.json"]),
    ("read-only folder", ["--out", "ro/x.png"], ["ro"], "nonroot"),
]


def sample_cases(sample):
    cases = []
    for entry in SAMPLE_COMMON:
        suffix, args, words = entry[:3]
        cases.append(dict(prog=sample, name=suffix, args=args, words=words,
                          nonroot=len(entry) > 3))
    return cases


CASES = sample_cases("accum_jitter") + [
    dict(prog="accum_jitter", name="samples 0", args=["--samples", "0"], words=["--samples"]),
    dict(prog="accum_jitter", name="samples 1025", args=["--samples", "1025"], words=["--samples"]),
    dict(prog="accum_jitter", name="samples 100000", args=["--samples", "100000"],
         words=["--samples"]),
    dict(prog="accum_jitter", name="samples -1", args=["--samples", "-1"], words=["--samples"]),
    dict(prog="accum_jitter", name="samples 1.5", args=["--samples", "1.5"], words=["--samples"]),
    dict(prog="accum_jitter", name="samples text", args=["--samples", "eight"],
         words=["--samples"]),
    dict(prog="accum_jitter", name="samples 2^32+8", args=["--samples", "4294967304"],
         words=["--samples"]),
    # --samples is checked against the chosen pattern's sets, as its help lists them.
    dict(prog="accum_jitter", name="samples 17, pattern book", args=["--samples", "17"],
         words=["--samples", "17", "book", "2, 3, 4"]),
    dict(prog="accum_jitter", name="samples 7, pattern d3d",
         args=["--samples", "7", "--pattern", "d3d"], words=["--samples", "d3d", "1, 2, 4, 8"]),
    dict(prog="accum_jitter", name="unknown pattern", args=["--pattern", "zigzag"],
         words=["zigzag"]),
    dict(prog="accum_jitter", name="unknown filter", args=["--filter", "lanczos"],
         words=["--filter"]),
    dict(prog="accum_jitter", name="unknown accum", args=["--accum", "gpu"], words=["--accum"]),
] + sample_cases("overdraw") + [
    dict(prog="overdraw", name="factor 0", args=["--factor", "0"], words=["--factor"]),
    dict(prog="overdraw", name="factor -2", args=["--factor", "-2"], words=["--factor"]),
    dict(prog="overdraw", name="factor 65", args=["--factor", "65"], words=["--factor"]),
    dict(prog="overdraw", name="factor text", args=["--factor", "four"], words=["--factor"]),
    dict(prog="overdraw", name="unknown filter", args=["--filter", "mitchell"],
         words=["--filter"]),
] + sample_cases("multisample") + [
    dict(prog="multisample", name="samples 0", args=["--samples", "0"], words=["--samples"]),
    dict(prog="multisample", name="samples -4", args=["--samples", "-4"], words=["--samples"]),
    dict(prog="multisample", name="samples 257", args=["--samples", "257"], words=["--samples"]),
    dict(prog="multisample", name="samples 2.5", args=["--samples", "2.5"], words=["--samples"]),
    dict(prog="multisample", name="samples text", args=["--samples", "four"],
         words=["--samples"]),
    dict(prog="multisample", name="samples 2^32+4", args=["--samples", "4294967300"],
         words=["--samples"]),
    dict(prog="multisample", name="unknown resolve", args=["--resolve", "lanczos"],
         words=["--resolve"]),
    # A shader resolve reads the samples of a multisampled target: one sample asks for none.
    dict(prog="multisample", name="shader resolve of 1 sample",
         args=["--resolve", "tent", "--samples", "1"], words=["--resolve", "--samples"]),
    dict(prog="multisample", name="passes 0", args=["--passes", "0"], words=["--passes"]),
    dict(prog="multisample", name="passes 17", args=["--passes", "17"], words=["--passes"]),
    dict(prog="multisample", name="sample mask 0", args=["--sample-mask", "0"],
         words=["--sample-mask"]),
    dict(prog="multisample", name="sample coverage 1.5", args=["--sample-coverage", "1.5"],
         words=["--sample-coverage"]),
    # Nothing predicts which samples a coverage value covers: --check with it is refused.
    dict(prog="multisample", name="check with sample coverage",
         args=["--sample-coverage", "0.5", "--check"], words=["--check", "--sample-coverage"]),
    dict(prog="multisample", name="sample mask of 1 sample",
         args=["--sample-mask", "1", "--samples", "1"], words=["--sample-mask", "--samples"]),
    dict(prog="multisample", name="grating with passes", args=["--grating", "1.3", "--passes", "2"],
         words=["--grating"]),
    dict(prog="multisample", name="grating period 0", args=["--grating", "0"], words=["--grating"]),
    dict(prog="multisample", name="shader sample mask without sprite",
         args=["--shader-sample-mask", "3"], words=["--shader-sample-mask", "--sprite"]),
    dict(prog="multisample", name="sprite with passes", args=["--sprite", "--passes", "2"],
         words=["--sprite"]),
    # Accumulated passes are resolved by blit: a shader resolve with them is refused.
    dict(prog="multisample", name="passes with shader resolve",
         args=["--passes", "2", "--resolve", "box"], words=["--passes", "--resolve"]),
] + sample_cases("motion_blur") + [
    dict(prog="motion_blur", name="samples 0", args=["--samples", "0"], words=["--samples"]),
    dict(prog="motion_blur", name="samples -8", args=["--samples", "-8"], words=["--samples"]),
    dict(prog="motion_blur", name="samples text", args=["--samples", "many"],
         words=["--samples"]),
    dict(prog="motion_blur", name="weights sum to zero", args=["--time-weights", "1,-1"],
         words=["--time-weights", "negative"]),
    dict(prog="motion_blur", name="weight negative", args=["--time-weights", "1,-0.5"],
         words=["--time-weights", "weight 2 is negative"]),
    dict(prog="motion_blur", name="weights all negative", args=["--time-weights", "-1,-1"],
         words=["--time-weights", "negative"]),
    dict(prog="motion_blur", name="weights all zero", args=["--time-weights", "0,0,0"],
         words=["--time-weights", "zero"]),
    dict(prog="motion_blur", name="weights not finite", args=["--time-weights", "1,inf"],
         words=["--time-weights", "finite"]),
    dict(prog="motion_blur", name="weights unknown", args=["--time-weights", "faster"],
         words=["--time-weights", "faster"]),
    dict(prog="motion_blur", name="unknown static-opt", args=["--static-opt", "cache"],
         words=["--static-opt"]),
    dict(prog="motion_blur", name="pattern with static-opt",
         args=["--pattern", "rooks", "--static-opt", "accum"], words=["--pattern", "--static-opt"]),
    dict(prog="motion_blur", name="samples 7, pattern book",
         args=["--samples", "7", "--pattern", "book"], words=["--samples", "book"]),
    dict(prog="motion_blur", name="shutter slabs 0", args=["--shutter-slabs", "0"],
         words=["--shutter-slabs"]),
    dict(prog="motion_blur", name="rotate degrees text",
         args=["--scene", "{fx}/motion_rotate_text.json"], words=["motion.rotate.degrees"]),
    dict(prog="motion_blur", name="rotate degrees 1e999",
         args=["--scene", "{fx}/motion_rotate_inf.json"], words=["motion.rotate.degrees"]),
    dict(prog="motion_blur", name="rotate axis zero",
         args=["--scene", "{fx}/motion_axis_zero.json"], words=["motion.rotate.axis", "zero"]),
    dict(prog="motion_blur", name="translate text",
         args=["--scene", "{fx}/motion_translate_text.json"], words=["motion.translate"]),
    dict(prog="motion_blur", name="motion empty", args=["--scene", "{fx}/motion_empty.json"],
         words=["motion", "translate", "rotate"]),
] + sample_cases("polygon_smooth") + [
    dict(prog="polygon_smooth", name="check with msaa coverage",
         args=["--coverage", "msaa", "--check"], words=["--check", "msaa"]),
    dict(prog="polygon_smooth", name="unknown blend", args=["--blend", "add"],
         words=["--blend"]),
    dict(prog="polygon_smooth", name="unknown coverage", args=["--coverage", "ssaa"],
         words=["--coverage"]),
    # A depth-tested scene no front-to-back order exists for (three sticks each over the next).
    dict(prog="polygon_smooth", name="cyclic overlap",
         args=["--scene", os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(
             __file__))), "samples", "polygon_smooth", "cyclic.json"), "--out", "x.png"],
         words=["cyclic overlap", "primitives[0]"]),
] + sample_cases("texture_brush") + [
    dict(prog="texture_brush", name="brush size not a power of two",
         args=["--brush-size", "48"], words=["--brush-size", "48", "power of two"]),
    dict(prog="texture_brush", name="brush size above the CPU-made maximum",
         args=["--brush-size", "1048576"], words=["--brush-size", "4096"]),
    dict(prog="texture_brush", name="brush size 1", args=["--brush-size", "1"],
         words=["--brush-size"]),
    dict(prog="texture_brush", name="brush size text", args=["--brush-size", "big"],
         words=["--brush-size"]),
    dict(prog="texture_brush", name="unknown brush", args=["--brush", "comet"],
         words=["--brush", "comet"]),
    dict(prog="texture_brush", name="unknown texture filter",
         args=["--texture-filter", "anisotropic"], words=["--texture-filter"]),
    dict(prog="texture_brush", name="trilinear without mipmaps",
         args=["--texture-filter", "trilinear", "--mipmaps", "off"],
         words=["trilinear", "--mipmaps"]),
    dict(prog="texture_brush", name="unknown blend", args=["--blend", "screen"],
         words=["--blend"]),
    dict(prog="texture_brush", name="check outside the matched sizes",
         args=["--check", "--brush-size", "256", "--layout", "grid"],
         words=["--check", "texels"]),
    dict(prog="texture_brush", name="screen size 0", args=["--screen-size", "0"],
         words=["--screen-size"]),
    dict(prog="texture_brush", name="screen size too large",
         args=["--layout", "sizes", "--screen-size", "512"], words=["--screen-size", "128"]),
    dict(prog="texture_brush", name="screen size without the sizes layout",
         args=["--screen-size", "8"], words=["--screen-size", "--layout sizes"]),
    dict(prog="texture_brush", name="sizes layout too large at the matched size",
         args=["--layout", "sizes", "--brush-size", "512", "--mipmaps", "off",
               "--texture-filter", "linear"], words=["--brush-size 512", "window"]),
    dict(prog="texture_brush", name="supersample 3", args=["--supersample", "3"],
         words=["--supersample"]),
] + [
    # NaN passes a CLI::Range (it is neither below nor above one); every float flag is checked
    # to be finite before parsing (app/tool_main.h, require_finite_floats). The flags of the
    # report; float_flag_cases() below adds every float flag of every program from its --help.
    dict(prog="multisample", name="grating nan", args=["--grating", "nan"],
         words=["--grating", "'nan'", "finite"]),
    dict(prog="multisample", name="sample coverage nan", args=["--sample-coverage", "nan"],
         words=["--sample-coverage", "finite"]),
    dict(prog="smooth_lines_study", name="display gamma nan", args=["--display-gamma", "nan"],
         words=["--display-gamma", "finite"]),
    dict(prog="texture_brush", name="screen size nan",
         args=["--layout", "sizes", "--screen-size", "nan"], words=["--screen-size", "finite"]),
    dict(prog="motion_blur", name="weights with a nan", args=["--time-weights", "1,0.5,nan"],
         words=["--time-weights", "finite"]),
    dict(prog="refrast", name="time nan",
         args=["--scene", "{fx}/good.json", "--out", "r.exr", "--time", "nan"],
         words=["--time", "finite"]),
    dict(prog="imgcompare", name="failpercent nan",
         args=["{fx}/a.png", "{fx}/b.png", "--failpercent", "nan"],
         words=["--failpercent", "finite"]),
] + [dict(prog="refrast", **c) for c in [
    dict(name="no arguments", args=[], words=["--scene"]),
    dict(name="missing --out", args=["--scene", "{fx}/good.json"], words=["--out"]),
    dict(name="unknown flag", args=["--scene", "{fx}/good.json", "--out", "r.exr", "--bogus"],
         words=["--bogus"]),
    dict(name="unknown mode", args=["--scene", "{fx}/good.json", "--out", "r.exr", "--mode",
                                    "magic"], words=["--mode"]),
    dict(name="unknown filter", args=["--scene", "{fx}/good.json", "--out", "r.exr", "--mode",
                                      "filtered", "--filter", "lanczos"], words=["--filter"]),
    dict(name="threads negative", args=["--scene", "{fx}/good.json", "--out", "r.exr",
                                        "--threads", "-2"], words=["--threads"]),
    dict(name="threads text", args=["--scene", "{fx}/good.json", "--out", "r.exr", "--threads",
                                    "all"], words=["--threads"]),
    dict(name="time 2", args=["--scene", "{fx}/good.json", "--out", "r.exr", "--time", "2"],
         words=["--time"]),
    dict(name="out unknown extension", args=["--scene", "{fx}/good.json", "--out", "r.bmp"],
         words=[".bmp"]),
    dict(name="out missing folder", args=["--scene", "{fx}/good.json", "--out", "no/r.exr"],
         words=["no/r.exr"]),
    dict(name="out under a regular file", args=["--scene", "{fx}/good.json", "--out",
                                                "/etc/passwd/r.exr"], words=["/etc/passwd"]),
    dict(name="read-only folder", args=["--scene", "{fx}/good.json", "--out", "ro/r.exr"],
         words=["ro"], nonroot=True),
    dict(name="edge mask not png", args=["--scene", "{fx}/good.json", "--out", "r.exr",
                                         "--edge-mask-out", "m.exr"], words=["--edge-mask-out"]),
    dict(name="edge mask unwritable", args=["--scene", "{fx}/good.json", "--out", "r.exr",
                                            "--edge-mask-out", "/etc/passwd/m.png"],
         words=["/etc/passwd"]),
    dict(name="emulate without samples", args=["--scene", "{fx}/good.json", "--out", "r.exr",
                                               "--mode", "emulate"], words=["--samples-grid"]),
    dict(name="samples grid 33", args=["--scene", "{fx}/good.json", "--out", "r.exr", "--mode",
                                       "emulate", "--samples-grid", "33"],
         words=["--samples-grid"]),
    dict(name="pattern file malformed", args=["--scene", "{fx}/good.json", "--out", "r.exr",
                                              "--mode", "emulate", "--pattern-file",
                                              "{fx}/pattern_malformed.json"],
         words=["pattern_malformed.json"]),
] + [dict(name="pattern file " + c[0], args=["--scene", "{fx}/good.json", "--out", "r.exr",
                                             "--mode", "emulate", "--pattern-file", "{fx}/" + c[1]],
          words=[c[1]]) for c in [
    ("1e999", "pattern_inf.json"),
    ("not UTF-8", "pattern_not_utf8.json"),
    ("200000 levels deep", "pattern_deep.json"),
]]] + [dict(prog="refrast", name=c[0], args=["--scene", "{fx}/" + c[1], "--out", "r.exr"],
           words=c[2]) for c in [
    ("scene missing", "missing.json", ["missing.json"]),
    ("scene folder", "folder.json", ["folder.json"]),
    ("scene malformed", "malformed.json", ["malformed"]),
    ("scene wrong type", "wrong_type.json", ["width"]),
    ("scene 1e999", "inf.json", ["vertices"]),
    ("scene empty", "empty.json", ["empty"]),
    ("scene width 0", "size0.json", ["width"]),
    ("scene width 16385", "size_huge.json", ["width"]),
    ("scene vertex 1e13 px away", "too_far.json", ["primitives[0].vertices[1]"]),
    ("scene unknown primitive", "unknown_type.json", ["quad"]),
    ("scene 100 levels deep", "deep.json", ["nesting"]),
    ("scene 10^6+1 primitives", "too_many.json", ["primitives"]),
    ("scene not UTF-8", "not_utf8.json", ["UTF-8"]),
]] + [dict(prog="imgcompare", **c) for c in [
    dict(name="no arguments", args=[], words=["TEST"]),
    dict(name="one image", args=["{fx}/a.png"], words=["REF"]),
    dict(name="unknown flag", args=["{fx}/a.png", "{fx}/b.png", "--bogus"], words=["--bogus"]),
    dict(name="missing image", args=["{fx}/a.png", "{fx}/nothere.png"], words=["nothere.png"]),
    dict(name="folder as image", args=["{fx}/folder.png", "{fx}/a.png"], words=["folder.png"]),
    dict(name="truncated PNG", args=["{fx}/truncated.png", "{fx}/a.png"],
         words=["truncated.png"]),
    dict(name="not a PNG", args=["{fx}/a.png", "{fx}/notpng.png"], words=["notpng.png"]),
    dict(name="empty PNG", args=["{fx}/empty.png", "{fx}/a.png"], words=["empty.png"]),
    dict(name="mismatched sizes", args=["{fx}/a.png", "{fx}/small.png"], words=["size"]),
    dict(name="mismatched sizes with diff", args=["{fx}/a.png", "{fx}/small.png", "--diff",
                                                  "d.png"], words=["size"]),
    dict(name="edge mask wrong size", args=["{fx}/a.png", "{fx}/b.png", "--edge-mask",
                                            "{fx}/mask8.png"], words=["mask8.png"]),
    dict(name="edge mask missing", args=["{fx}/a.png", "{fx}/b.png", "--edge-mask",
                                         "{fx}/nomask.png"], words=["nomask.png"]),
    dict(name="fail not a number", args=["{fx}/a.png", "{fx}/b.png", "--fail", "small"],
         words=["--fail"]),
    dict(name="fail negative", args=["{fx}/a.png", "{fx}/b.png", "--fail", "-1"],
         words=["--fail"]),
    dict(name="fail NaN", args=["{fx}/a.png", "{fx}/b.png", "--fail", "nan"], words=["--fail"]),
    # A fraction with a zero denominator is infinite, which would pass every pair of images.
    dict(name="fail 2/0", args=["{fx}/a.png", "{fx}/b.png", "--fail", "2/0"],
         words=["--fail", "2/0", "finite"]),
    dict(name="fail inf", args=["{fx}/a.png", "{fx}/b.png", "--fail", "inf"],
         words=["--fail", "finite"]),
    dict(name="fail 1e999", args=["{fx}/a.png", "{fx}/b.png", "--fail", "1e999"],
         words=["--fail"]),
    dict(name="fail -1/255", args=["{fx}/a.png", "{fx}/b.png", "--fail", "-1/255"],
         words=["--fail"]),
    dict(name="warn 1/0", args=["{fx}/a.png", "{fx}/b.png", "--warn", "1/0"],
         words=["--warn", "finite"]),
    dict(name="hardfail 1/0", args=["{fx}/a.png", "{fx}/b.png", "--hardfail", "1/0"],
         words=["--hardfail", "finite"]),
    dict(name="failpercent 101", args=["{fx}/a.png", "{fx}/b.png", "--failpercent", "101"],
         words=["--failpercent"]),
    dict(name="failpercent negative", args=["{fx}/a.png", "{fx}/b.png", "--failpercent", "-5"],
         words=["--failpercent"]),
    dict(name="failpercent text", args=["{fx}/a.png", "{fx}/b.png", "--failpercent", "some"],
         words=["--failpercent"]),
    dict(name="diff unknown extension", args=["{fx}/a.png", "{fx}/b.png", "--diff", "d.bmp"],
         words=[".bmp"]),
    dict(name="diff missing folder", args=["{fx}/a.png", "{fx}/b.png", "--diff", "no/d.png"],
         words=["no/d.png"]),
    dict(name="diff under a regular file", args=["{fx}/a.png", "{fx}/b.png", "--diff",
                                                 "/etc/passwd/d.png"], words=["/etc/passwd"]),
    dict(name="diff read-only folder", args=["{fx}/a.png", "{fx}/b.png", "--diff", "ro/d.png"],
         words=["ro"], nonroot=True),
]] + [dict(prog="pattern_study", **c) for c in [
    dict(name="no arguments", args=[], words=["--out"]),
    dict(name="unknown flag", args=["--out", "study", "--bogus"], words=["--bogus"]),
    dict(name="max-count 0", args=["--out", "study", "--max-count", "0"], words=["--max-count"]),
    dict(name="max-count 1025", args=["--out", "study", "--max-count", "1025"],
         words=["--max-count"]),
    dict(name="max-count text", args=["--out", "study", "--max-count", "all"],
         words=["--max-count"]),
    dict(name="seeds 0", args=["--out", "study", "--seeds", "0"], words=["--seeds"]),
    dict(name="restarts 0", args=["--out", "study", "--restarts", "0"], words=["--restarts"]),
    dict(name="out under a regular file", args=["--out", "/etc/passwd/study"],
         words=["/etc/passwd"]),
    dict(name="out is a file", args=["--out", "{fx}/a.png"], words=["a.png"]),
    dict(name="out read-only folder", args=["--out", "ro/study"], words=["ro"], nonroot=True),
]] + [dict(prog="aa_caps", **c) for c in [
    dict(name="unknown flag", args=["--bogus"], words=["--bogus"]),
    dict(name="unknown backend", args=["--backend", "vulkan"], words=["vulkan"]),
    dict(name="extra positional", args=["stray"], words=["stray"]),
    dict(name="backend without value", args=["--backend"], words=["--backend"]),
]]


# Every float flag of every program, found in its --help (CLI11 shows a float's type as FLOAT),
# given "nan", "inf" and "-1e999": exit 2 naming the flag. A flag added later is covered without
# a new row. BASE_ARGS: what a program needs besides the flag (CLI11 checks the flag's value
# before it asks for required arguments, but a case should fail for the flag alone).
FLOAT_FLAG_PROGRAMS = ["accum_jitter", "overdraw", "multisample", "motion_blur", "polygon_smooth",
                       "smooth_lines", "smooth_lines_study", "texture_brush", "refrast", "imgcompare", "pattern_study",
                       "flicker_study", "perf_targets", "aa_caps", "aa_scenes", "aa_regress"]
BASE_ARGS = {"refrast": ["--scene", "{fx}/good.json", "--out", "r.exr"],
             "imgcompare": ["{fx}/a.png", "{fx}/b.png"]}
HELP_FLOAT = re.compile(r"^\s+(?:-\w,)?(--[\w-]+)(?:,-\w)?\s+\[?(\S*FLOAT\S*)")


def float_flag_cases(bindir):
    """The generated cases, and the programs whose --help could not be read."""
    cases, unread = [], []
    for prog in FLOAT_FLAG_PROGRAMS:
        binary = os.path.join(bindir, prog)
        if not os.access(binary, os.X_OK):
            continue
        try:
            p = subprocess.run([binary, "--help"], capture_output=True, text=True, timeout=60)
        except subprocess.TimeoutExpired:
            p = None
        if p is None or p.returncode != 0:
            unread.append(prog)
            continue
        flags = sorted({m.group(1) for m in map(HELP_FLOAT.match, p.stdout.splitlines()) if m})
        for flag in flags:
            for value in ["nan", "inf", "-1e999"]:
                cases.append(dict(prog=prog, name=f"float flag {flag} {value}",
                                  args=BASE_ARGS.get(prog, []) + [flag, value],
                                  words=[flag, f"'{value}'", "finite"], nonroot=False))
    return cases, unread


# ---------------------------------------------------------------------------------------------

def listing(folder):
    """Every path under folder (hidden files included), relative."""
    out = set()
    for root, dirs, files in os.walk(folder):
        for n in dirs + files:
            out.add(os.path.relpath(os.path.join(root, n), folder))
    return out


def check_case(case, bindir, fx, work, index):
    """Runs one case; returns (status, detail) with status PASS, FAIL, SKIP or N/A."""
    binary = os.path.join(bindir, case["prog"])
    if not os.access(binary, os.X_OK):
        return "SKIP", f"{case['prog']} is not built"
    if case.get("nonroot") and os.geteuid() == 0:
        return "N/A", "running as root, which ignores write bits (covered by /etc/passwd/x)"
    cwd = os.path.join(work, f"case{index:03d}")
    os.mkdir(cwd)
    if case.get("nonroot"):
        os.mkdir(os.path.join(cwd, "ro"))
        os.chmod(os.path.join(cwd, "ro"), stat.S_IRUSR | stat.S_IXUSR)
    before = listing(cwd)
    fx_before = listing(fx)
    args = [a.format(fx=fx, out=cwd) for a in case["args"]]
    try:
        p = aa_worker.run([binary] + args, cwd=cwd, timeout=TIMEOUT_S, text=False)
    except subprocess.TimeoutExpired:
        return "FAIL", f"no answer within {TIMEOUT_S} s"
    err = p.stderr.decode("utf-8", "replace")
    lines = [l for l in err.splitlines() if not DRIVER_NOISE.match(l)]
    problems = []
    if p.returncode == SKIP and case.get("may_skip"):
        return "SKIP", "backend unavailable: " + err.strip()[:160]
    if p.returncode != BAD_INPUT:
        problems.append(f"exit {p.returncode}, expected {BAD_INPUT}")
    if len(lines) != 1:
        problems.append(f"stderr has {len(lines)} lines, expected 1")
    elif not lines[0].strip():
        problems.append("stderr line is blank")
    if any(ord(c) < 0x20 and c not in "\n" for c in err):
        problems.append("stderr holds control characters")
    try:  # raw bytes copied from a hostile file garble terminals and logs
        p.stderr.decode("utf-8")
    except UnicodeDecodeError as e:
        problems.append(f"stderr is not UTF-8 (byte {e.start})")
    low = err.lower()
    missing = [w for w in case["words"] if w.format(fx=fx, out=cwd).lower() not in low]
    if missing:
        problems.append("stderr does not name " + ", ".join(repr(w) for w in missing))
    created = sorted(listing(cwd) - before)
    if created:
        problems.append("created " + ", ".join(created))
    fx_changed = sorted(listing(fx) ^ fx_before)
    if fx_changed:
        problems.append("changed the fixtures: " + ", ".join(fx_changed))
    if case.get("nonroot"):
        os.chmod(os.path.join(cwd, "ro"), stat.S_IRWXU)
    shown = err.strip().replace("\n", " | ")
    if len(shown) > 240:
        shown = shown[:237] + "..."
    if problems:
        return "FAIL", "; ".join(problems) + f" [stderr: {shown!r}]"
    return "PASS", shown


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bin", required=True, help="folder of the built programs")
    ap.add_argument("--only", help="run only cases whose 'program: name' matches this regex")
    ap.add_argument("--keep", action="store_true", help="keep the work folder")
    ap.add_argument("--list", action="store_true", help="list the cases and exit")
    opt = ap.parse_args()
    opt.bin = os.path.abspath(opt.bin)  # the cases run in their own working folders

    generated, unread = float_flag_cases(opt.bin)
    cases = [c for c in CASES + generated
             if not opt.only or re.search(opt.only, f"{c['prog']}: {c['name']}")]
    if opt.list:
        for c in cases:
            print(f"{c['prog']}: {c['name']}: {' '.join(c['args'])}")
        print(f"{len(cases)} cases")
        return 0

    work = tempfile.mkdtemp(prefix="aa_bad_input.")
    fx = os.path.join(work, "fixtures")
    os.mkdir(fx)
    write_fixtures(fx)
    counts = {"PASS": 0, "FAIL": 0, "SKIP": 0, "N/A": 0}
    missing_programs = set()
    try:
        for i, case in enumerate(cases):
            status, detail = check_case(case, opt.bin, fx, work, i)
            counts[status] += 1
            if status == "SKIP" and detail.endswith("is not built"):
                missing_programs.add(case["prog"])
            print(f"{status:4}  {case['prog']}: {case['name']}: {detail}", flush=True)
    finally:
        if opt.keep:
            print(f"work folder kept: {work}")
        else:
            shutil.rmtree(work, ignore_errors=True)

    for prog in unread:  # a program whose float flags cannot be listed is not checked
        counts["FAIL"] += 1
        print(f"FAIL  {prog}: --help did not answer with exit 0: its float flags are unchecked")
    extra = ""
    if counts["SKIP"]:
        extra += f", {counts['SKIP']} skipped"
    if counts["N/A"]:
        extra += f", {counts['N/A']} not applicable as root"
    print(f"{counts['PASS']} passed, {counts['FAIL']} failed{extra}")
    if counts["FAIL"]:
        return 1
    if missing_programs:
        print("SKIP: not built: " + ", ".join(sorted(missing_programs)))
        return SKIP
    return 0


if __name__ == "__main__":
    sys.exit(main())
