#!/usr/bin/env python3
"""Hard cases for numerical stability, each with a stated expectation that is tested.

Every case is a scene (written here), a run of a sample or tool, and an assertion on its --json
result or on an image comparison. With --report FILE the results are also written as JSON for
out/report/index.html. Prints one line per case and "N passed, M failed, K skipped".
"""
import argparse
import json
import math
import os
import re
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                                "scripts"))
import aa_worker  # noqa: E402  one --batch worker per program (core/worker.h)
import image_pixels  # noqa: E402  reads PNGs with OpenImageIO

SKIP = 77
STEP = 1.0 / 255  # one 8-bit step
# A frame refused before its work stays small: refusals peaked at 9-186 MiB (measured: llvmpipe
# and softpipe, osmesa and egl; softpipe's 16 x 16 probe context is the 182), while the smallest
# frame refused here takes 1.1-1.6 GB once its context exists (11600^2, measured).
REFUSAL_PEAK_MIB = 512


def tri(a, b, c, color=(1, 1, 1, 1)):
    return {"type": "triangle", "vertices": [list(a), list(b), list(c)], "color": list(color)}


def ortho_scene(w, h, prims, offset=(0.0, 0.0), **extra):
    ox, oy = offset
    s = {"width": w, "height": h, "background": [0, 0, 0, 1],
         "projection": {"ortho": [ox, ox + w, oy, oy + h, -1, 1]}, "primitives": prims}
    s.update(extra)
    return s


def shifted(prims, dx, dy):
    out = []
    for p in prims:
        q = json.loads(json.dumps(p))
        if "vertices" in q:
            q["vertices"] = [[v[0] + dx, v[1] + dy, v[2]] for v in q["vertices"]]
        if "position" in q:
            q["position"] = [q["position"][0] + dx, q["position"][1] + dy, q["position"][2]]
        out.append(q)
    return out


def detail_scene():
    """Slivers, needles, sub-pixel triangles and a fan: the geometry of most hard cases."""
    prims = []
    for k in range(12):  # needles 1e-3 px wide at many angles
        a = math.pi * k / 12
        c, s = math.cos(a), math.sin(a)
        prims.append(tri((32 - 28 * c, 32 - 28 * s, 0), (32 + 28 * c, 32 + 28 * s, 0),
                         (32 + 28 * c - 1e-3 * s, 32 + 28 * s + 1e-3 * c, 0), (1, 0.8, 0.3, 1)))
    for k in range(20):  # sub-pixel triangles, 0.05..1 px
        x, y, d = 4 + 3 * k, 58 - (k % 3) * 2.3, 0.05 * (k + 1)
        prims.append(tri((x, y, 0), (x + d, y, 0), (x, y + d, 0), (0.3, 1, 0.6, 1)))
    prims.append(tri((10, 10, 0), (54, 12, 0), (20, 40, 0), (0.2, 0.4, 1, 1)))
    return prims


class Cases:
    def __init__(self, bindir, tmp, backend):
        self.bin, self.tmp, self.backend = bindir, tmp, backend
        self.results = []

    def scene_file(self, name, scene):
        path = os.path.join(self.tmp, name + ".json")
        with open(path, "w") as f:
            json.dump(scene, f)
        return path

    def sample(self, program, scene_path, args, out=None):
        cmd = [os.path.join(self.bin, program), "--backend", self.backend, "--scene",
               scene_path, "--json", "--repeat", "1"] + args
        if out:
            cmd += ["--out", out]
        p = aa_worker.run(cmd, timeout=300)
        if p.returncode == SKIP:
            return None, p.stderr.strip()
        if p.returncode != 0:
            return {"error": f"exit {p.returncode}: {p.stderr.strip()}"}, ""
        return json.loads(p.stdout.strip().splitlines()[-1]), ""

    def judged_sample(self, case, expectation, program, scene_path, args, out=None):
        """sample()'s result, or None after recording the case as skipped or failed (a SKIP
        from the program, or an exit that is not 0)."""
        res, why = self.sample(program, scene_path, args, out)
        if res is None:
            self.skip(case, expectation, why)
            return None
        if "error" in res:
            self.record(case, expectation, False, res["error"])
            return None
        return res

    def same_images(self, a, b, tol):
        p = aa_worker.run([os.path.join(self.bin, "imgcompare"), a, b, "--fail", str(tol),
                          "--json"])
        j = json.loads(p.stdout.strip().splitlines()[-1]) if p.stdout.strip() else {}
        return p.returncode == 0, j

    def record(self, case, expectation, ok, measured):
        self.results.append({"case": case, "expectation": expectation,
                             "result": "pass" if ok else "fail", "measured": measured,
                             "backend": self.backend})

    def skip(self, case, expectation, why):
        self.results.append({"case": case, "expectation": expectation, "result": "skip",
                             "measured": why, "backend": self.backend})

    def max_error_case(self, case, expectation, scene_path, args, bound):
        """The accumulated image is within `bound` of the exact reference everywhere."""
        res = self.judged_sample(case, expectation, "accum_jitter", scene_path, args)
        if res is None:
            return
        m = res["metrics"]["all"]["max_abs"]
        self.record(case, expectation, m <= bound, f"max {m:.5f}")

    def predicted(self, case, scene_path, args, samples, expectation=None):
        """The accumulated GL image equals the emulation (same positions, weights, fill rule)."""
        expectation = expectation or ("GL accumulation matches the emulation: <= 2/255 on "
                                      ">= 99% of pixels, max <= 2 samples' worth + 2/255")
        res = self.judged_sample(case, expectation, "accum_jitter", scene_path, args)
        if res is None:
            return
        p = res["prediction"]
        # Where GL and the emulation disagree it is on samples that lie within float rounding
        # of an edge (GL snaps float window coordinates, the emulation doubles): each such
        # sample moves a pixel by 1/N, and two may meet in one pixel, on top of the two 8-bit
        # roundings. Such pixels are rare: 99.98-100% of pixels agreed within 2/255 on every
        # pattern and backend measured (samples/accum_jitter/README.md); 99% is the floor.
        bound = 2.0 / samples + 2 * STEP
        ok = p["fraction_within"] >= 0.99 and p["max_abs"] <= bound
        self.record(case, expectation, ok, f"{100 * p['fraction_within']:.2f}% within, "
                                           f"max {p['max_abs']:.4f} (bound {bound:.4f})")
        return res

    def motion_predicted(self, case, scene_path, args, samples):
        """motion_blur's image equals the emulation of the same time samples."""
        exp = ("motion_blur matches the emulation: <= 2/255 on >= 99% of pixels, max <= 2 "
               "samples' worth + 2/255")
        res = self.judged_sample(case, exp, "motion_blur", scene_path, args)
        if res is None:
            return None
        p = res["prediction"]
        bound = 2.0 / samples + 2 * STEP  # as predicted(): two samples near an edge may flip
        ok = p["fraction_within"] >= 0.99 and p["max_abs"] <= bound
        self.record(case, exp, ok, f"{100 * p['fraction_within']:.2f}% within, "
                                   f"max {p['max_abs']:.4f} (bound {bound:.4f})")
        return res

    def motion_cases(self):
        """Motion (samples/motion_blur): turns about far centres, many turns in one shutter,
        motion out of the window, and a turning scene far from the origin."""
        def spokes(hub, radius, n, degrees, translate=(0, 0, 0), colour=(1, 1, 1, 1)):
            out = []
            for k in range(n):
                a, h = 2 * math.pi * k / n, 0.1
                p = tri(hub, (hub[0] + radius * math.cos(a - h), hub[1] + radius * math.sin(a - h),
                              hub[2]),
                        (hub[0] + radius * math.cos(a + h), hub[1] + radius * math.sin(a + h),
                         hub[2]), colour)
                p["motion"] = {"rotate": {"center": list(hub), "degrees": degrees},
                               "translate": list(translate)}
                out.append(p)
            return out

        # A triangle on a circle of radius 1e5 px: 3e-4 degrees move it 0.5 px along the arc.
        # The GL side turns it in double and uploads it relative to its own box: no float32
        # loss even though the centre lies 1e5 px away.
        far = tri((20, 10, 0), (40, 14, 0), (26, 30, 0))
        far["motion"] = {"rotate": {"center": [30, -1e5, 0], "degrees": 3e-4}}
        self.motion_predicted("turning about a centre 1e5 px away", self.scene_file(
            "far_centre", ortho_scene(48, 40, [far])), ["--samples", "16"], 16)
        # Ten and a bit turns in one shutter: at_time is linear in the angle for any angle.
        many = self.scene_file("many_turns", ortho_scene(64, 64, spokes((32, 32, 0), 28, 5,
                                                                         3600 + 30)))
        self.motion_predicted("10 turns in one shutter (64 samples)", many,
                              ["--samples", "64"], 64)
        # Leaving the window: a square slides 1e4 px to the right (out of the guard band, so the
        # renderer moves it to each time drawn and clips it there: culled once it is past).
        sq = [tri((4, 4, 0), (20, 4, 0), (20, 20, 0)), tri((4, 4, 0), (20, 20, 0), (4, 20, 0))]
        for p in sq:
            p["motion"] = {"translate": [1e4, 0, 0]}
        self.motion_predicted("sliding 1e4 px out of the window", self.scene_file(
            "slide_out", ortho_scene(32, 24, sq)), ["--samples", "256"], 256)
        # The same turning, rolling wheel at the origin and offset by 1e5 (view too): float32
        # would lose 1/128 px there; the renderer recentres in double.
        images = {}
        for off in [0.0, 1e5]:
            wheel = spokes((32 + off, 30 + off, 0), 20, 6, -60, (20, 0, 0))
            path = self.scene_file(f"wheel_offset{off:g}", ortho_scene(80, 60, wheel,
                                                                       offset=(off, off)))
            out = os.path.join(self.tmp, f"wheel_offset{off:g}.png")
            images[off] = (out,) + self.sample("motion_blur", path, ["--samples", "16"], out)
        exp = "a turning wheel offset by 1e5: same image as at the origin (<= 1.5/255)"
        if images[0.0][1] is None or images[1e5][1] is None:
            self.skip("turning wheel offset by 1e5", exp, images[0.0][2] or images[1e5][2])
        else:
            ok, j = self.same_images(images[1e5][0], images[0.0][0], 1.5 * STEP)
            self.record("turning wheel offset by 1e5", exp, ok,
                        f"max {j.get('all', {}).get('max_abs', 'n/a')}")

    def far_and_huge(self):
        """Primitives far outside the view: the GL renderer once recentred every vertex
        on the box around all of them, so one vertex at 1e10 cost every other primitive its
        float precision (a blank image, a slanted line drawn flat). It now clips in double to a
        guard band first (common/gl/scene_renderer.h)."""
        base = [tri((6.3, 5.1, 0), (58.2, 9.7, 0), (22.4, 50.6, 0), (0.2, 0.5, 1, 1)),
                tri((40.2, 30.3, 0), (60.7, 58.1, 0), (30.1, 61.2, 0), (1, 0.6, 0.2, 1)),
                {"type": "line", "vertices": [[4.2, 40.3, 0], [60.1, 20.7, 0]], "width": 2.5,
                 "color": [0.9, 1, 0.9, 1]}]
        # All on one side, so the box around every vertex is centred far from the view.
        far = [tri((1e10, 1e10, 0), (1e10 + 1, 1e10, 0), (1e10, 1e10 + 1, 0)),
               {"type": "point", "position": [3e9, 1e10, 0], "size": 4, "color": [1, 1, 1, 1],
                "name": "far point", "comment": ["a primitive may carry these too", 1]},
               {"type": "line", "vertices": [[1e10, 2e10, 0], [2e10, 1e10, 0]], "width": 3,
                "color": [1, 1, 1, 1]}]
        # Under the scene, a triangle whose long edge (slope 1.1, through (32, 20)) crosses the
        # window; its other edges lie 1e10 px away.
        # A moving sliver along x + y = -100, off the window's corner, reaching 1e10 px away on
        # one side only: no single plane of the band culls it; it is clipped at each time drawn
        # (moving_far_cases) and must not pull the recentring point either.
        moving = [dict(tri((-1e3, 1e3 - 100, 0), (1e10, -1e10 - 100, 0), (1e10, -1e10 - 101, 0)),
                       motion={"translate": [1e-3, 0, 0]})]

        def huge(R):
            return [tri((32 - R, 20 - 1.1 * R, 0), (32 + R, 20 + 1.1 * R, 0),
                        (32 + R, 20 - 1.1 * R, 0), (0.5, 0.5, 0.5, 1))]
        # 1e10, and 8e11 near the loader's limit (1e12 window pixels, common/scene/scene.h).
        paths = {k: self.scene_file(f"far_{k}", ortho_scene(64, 64, prims)) for k, prims in
                 [("base", base), ("far", base + far), ("far_first", far + base),
                  ("far_moving", base + moving),
                  ("huge", huge(1e10) + base), ("huge_limit", huge(8e11) + base)]}
        runs = [("accum_jitter", ["--accum", "fbo", "--pattern", "rooks", "--samples", "8"]),
                ("accum_jitter", ["--accum", "legacy", "--pattern", "rooks", "--samples", "8"]),
                ("overdraw", ["--factor", "4"])]
        for program, args in runs:
            label = f"{program} {' '.join(args[:2])}"
            images = {}
            for k in ["base", "far", "far_first", "far_moving"]:
                out = os.path.join(self.tmp, f"far_{k}_{program}_{args[1]}.png")
                res, why = self.sample(program, paths[k], args, out)
                images[k] = (out, res, why)
            for k in ["far", "far_first", "far_moving"]:
                exp = ("primitives at 1e10 outside the view change no byte of the image "
                       + {"far": "(after the visible ones)", "far_first": "(before them)",
                          "far_moving": "(a moving sliver, not culled)"}[k])
                (out, res, why), (base_out, base_res, base_why) = images[k], images["base"]
                case = f"far primitives, {k}: {label}"
                if res is None or base_res is None:
                    self.skip(case, exp, why or base_why)
                    continue
                if "error" in res or "error" in base_res:
                    self.record(case, exp, False, res.get("error") or base_res.get("error"))
                    continue
                with open(out, "rb") as f, open(base_out, "rb") as g:
                    same = f.read() == g.read()
                _, j = self.same_images(out, base_out, 1.0)
                self.record(case, exp, same,
                            "identical bytes" if same else
                            f"differs: max {j.get('all', {}).get('max_abs', 'n/a')}")
            for k, reach in [("huge", "1e10"), ("huge_limit", "8e11")]:
                exp = (f"a triangle with vertices at +-{reach} under the scene matches the "
                       "emulation like any other scene: <= 2/255 on >= 99% of pixels")
                case = f"huge triangle ({reach}) crossing the window: {label}"
                res = self.judged_sample(case, exp, program, paths[k], args)
                if res is None:
                    continue
                p = res["prediction"]
                # The floor of every emulation case here (see predicted()): measured 99.98-100%.
                self.record(case, exp, p["fraction_within"] >= 0.99,
                            f"{100 * p['fraction_within']:.2f}% within, max {p['max_abs']:.4f}")

    def moving_far_cases(self):
        """Moving primitives reaching far outside the view: a triangle with vertices at +-9e9
        moving by translate [1, 0, 0] came out of every sample as a white quarter of the window
        (+-2.7e8 was right, and so was the still triangle): SceneRenderer drew moving
        primitives unclipped, their float32 vertices 9e9 px away. It now moves a primitive to
        the time drawn, in double, and clips it there to the guard band as a still one
        (common/gl/scene_renderer.h). Every sample's --check passes on it; the samples that draw
        t = 0 give the image of the same triangle still."""
        R = 9e9
        # The reporter's triangle: it covers the window (no still primitive sets the centre).
        cover = [tri((-R, -R, 0), (R, -R, 0), (0, R, 0), (1, 1, 1, 1))]
        # A long edge through (32, 20), slope 1.1, crossing the window (the other edges 9e9 px
        # away), under a still triangle and a line: edge pixels for every check to judge.
        edge = [tri((32 - R, 20 - 1.1 * R, 0), (32 + R, 20 + 1.1 * R, 0),
                    (32 + R, 20 - 1.1 * R, 0), (0.5, 0.5, 0.5, 1)),
                tri((6.3, 40.1, 0), (28.2, 44.7, 0), (12.4, 60.6, 0), (0.2, 0.5, 1, 1)),
                {"type": "line", "vertices": [[4.2, 10.3, 0], [60.1, 30.7, 0]], "width": 6,
                 "color": [0.9, 1, 0.9, 1]}]
        # For motion_blur (which blurs the moving edge, so no still image compares): the same
        # edge on a triangle whose other vertices lie 1e3 px away, which was always right.
        near = json.loads(json.dumps(edge))
        near[0]["vertices"] = [[32 - 1e3, 20 - 1.1e3, 0], [32 + 1e3, 20 + 1.1e3, 0],
                               [32 + 1e3, 20 - 1.1e3, 0]]
        paths = {}
        for name, prims in [("cover", cover), ("edge", edge), ("near", near)]:
            for moves in [False, True]:
                q = json.loads(json.dumps(prims))
                if moves:
                    q[0]["motion"] = {"translate": [1, 0, 0]}
                paths[name, moves] = self.scene_file(
                    f"moving_far_{name}_{'moving' if moves else 'still'}", ortho_scene(64, 64, q))
        runs = [("accum_jitter", ["--accum", "fbo", "--pattern", "rooks", "--samples", "8"]),
                ("multisample", []),
                ("polygon_smooth", []),
                ("polygon_smooth", ["--coverage", "shader"]),
                ("overdraw", ["--factor", "4"]),
                ("smooth_lines", ["--coverage", "shader"]),
                ("smooth_lines", ["--coverage", "driver"]),
                ("texture_brush", ["--brush-size", "16"]),
                ("motion_blur", ["--samples", "16"])]
        for program, args in runs:
            label = " ".join([program] + args[:2])
            # texture_brush refuses a scene without strokes to brush (exit 2).
            for name in ["edge"] if program == "texture_brush" else ["cover", "edge"]:
                case = f"+-9e9 triangle moving 1 px ({name}): {label}"
                exp = "--check passes (exit 0)"
                if program != "motion_blur":
                    exp += "; the image of the still triangle (t = 0 drawn), <= 1/255"
                elif name == "edge":
                    exp += "; the image of the edge on a triangle 1e3 px wide, <= 1/16 + 2/255"
                out = os.path.join(self.tmp, f"moving_far_{name}_{program}_{len(self.results)}")
                res = self.judged_sample(case, exp, program, paths[name, True],
                                         args + ["--check"], out + "_moving.png")
                if res is None:
                    continue
                p = res.get("prediction") or {}
                measured = (f"{100 * p.get('fraction_within', 0):.2f}% within the emulation, "
                            if p else "")
                measured += f"max vs reference {res['metrics']['all']['max_abs']:.4f}"
                ok = True
                if program != "motion_blur":
                    still, why = self.sample(program, paths[name, False], args, out + "_still.png")
                    if still is None or "error" in still:
                        self.record(case, exp, False, why or still["error"])
                        continue
                    # The moving triangle at t = 0 is the still one's very vertices, clipped
                    # the same way: only the recentring may differ (the cover scene has no
                    # still primitive), by float rounding far below a pixel.
                    ok, j = self.same_images(out + "_moving.png", out + "_still.png", 1.5 * STEP)
                    measured += f", max vs still {j.get('all', {}).get('max_abs', 'n/a')}"
                elif name == "edge":
                    near_res, why = self.sample(program, paths["near", True], args,
                                                out + "_near.png")
                    if near_res is None or "error" in near_res:
                        self.record(case, exp, False, why or near_res["error"])
                        continue
                    # The cut points of the two lie on the same edge, 1e-6 px apart (double
                    # rounding at 9e9), then round to float alike: a time sample may flip only
                    # where the edge passes that close to a pixel centre, 1/16 of a pixel's
                    # value with two 8-bit roundings. Measured: identical images.
                    ok, j = self.same_images(out + "_moving.png", out + "_near.png",
                                             1 / 16 + 2 * STEP)
                    measured += f", max vs near {j.get('all', {}).get('max_abs', 'n/a')}"
                self.record(case, exp, ok, measured)

    def files_meaning(self):
        """What the written files hold. PNGs hold the framebuffer's values unconverted
        (0.1 is stored as 26) and keep their sRGB tag: a viewer shows them as a gamma-2.2 display
        shows that framebuffer (the book's 10.4). Alpha is 1 unless --keep-alpha (a scene's
        alpha is not blended; a display ignores it). --diff-out has one fixed scale, printed in
        --json."""
        prims = [tri((3.2, 2.9, 0), (29.1, 4.2, 0), (12.3, 28.7, 0), (0.1, 0.5, 0.9, 0.5))]
        path = self.scene_file("half_alpha", ortho_scene(32, 32, prims,
                                                         background=[0.1, 0.1, 0.1, 0.25]))
        inside, outside = (12, 10), (1, 30)  # window pixels: fully covered, background
        runs = [("accum_jitter", ["--accum", "fbo", "--pattern", "rooks", "--samples", "8"]),
                ("accum_jitter", ["--accum", "legacy", "--pattern", "rooks", "--samples", "8"]),
                ("overdraw", ["--factor", "4"])]
        for program, args in runs:
            label = f"{program} {' '.join(args[:2])}"
            files = {flag: os.path.join(self.tmp, f"meaning_{program}_{args[1]}_{flag[2:]}.png")
                     for flag in ["--out", "--ref-out", "--aliased-out", "--diff-out",
                                  "--prediction-out"]}
            extra = [a for flag, f in files.items() if flag != "--out" for a in (flag, f)]
            exp = ("every image file has alpha 255; --out holds the framebuffer unconverted "
                   "(colour 0.1 -> 26, 0.5 -> 128, 0.9 -> 230) with its sRGB tag; --json gives "
                   "diff_scale 0.25")
            case = f"written files: {label}"
            res = self.judged_sample(case, exp, program, path, args + extra, files["--out"])
            if res is None:
                continue
            problems = []
            for flag, f in files.items():
                pixels, space = image_pixels.read_uint8(f)
                h, nc = pixels.shape[0], pixels.shape[2]
                alphas = {int(a) for a in set(pixels[:, :, 3].flat)} if nc == 4 else {255}
                if alphas != {255}:
                    problems.append(f"{flag} alpha {sorted(alphas)[:4]}")
                if flag == "--out":
                    def px(xy):  # window coordinates, y up; the file's rows are top first
                        return tuple(int(v) for v in pixels[h - 1 - xy[1], xy[0], :3])
                    if px(inside) != (26, 128, 230) or px(outside) != (26, 26, 26):
                        problems.append(f"--out pixels {px(inside)}, {px(outside)}")
                    chunks = image_pixels.png_chunk_types(f)
                    if space != "sRGB" or "sRGB" not in chunks:
                        problems.append(f"--out colour space {space!r}, chunks {chunks}")
            if res.get("diff_scale") != 0.25:
                problems.append(f"diff_scale {res.get('diff_scale')}")
            self.record(case, exp, not problems, "; ".join(problems) or "as stated")

            exp = "--keep-alpha writes the framebuffer's alpha: 0.5 -> 128, 0.25 -> 64"
            case = f"--keep-alpha: {label}"
            kept = os.path.join(self.tmp, f"meaning_{program}_{args[1]}_kept.png")
            res, why = self.sample(program, path, args + ["--keep-alpha"], kept)
            if res is None or "error" in res:
                self.record(case, exp, False, why or res["error"])
                continue
            pixels, _ = image_pixels.read_uint8(kept)
            h, nc = pixels.shape[0], pixels.shape[2]
            got = [int(pixels[h - 1 - y, x, 3]) if nc == 4 else 255 for x, y in [inside, outside]]
            self.record(case, exp, got == [128, 64], f"alpha {got[0]}, {got[1]}")

    @staticmethod
    def run_measured(cmd, preexec_fn=None):
        """(exit status, stderr, peak resident MiB) of cmd as a process of its own. The peak
        memory tells whether a refused frame was refused before its work without timing it
        (timings depend on the machine's load: a refusal took 0.05 s on a quiet machine and 3 s
        at load average 8)."""
        with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err:
            p = subprocess.Popen(cmd, stdout=out, stderr=err, stdin=subprocess.DEVNULL,
                                 preexec_fn=preexec_fn)
            # The same 300 s as every other run here: a hung refusal is this case's failure
            # (exit -9 after the kill), not the whole script's.
            deadline = time.monotonic() + 300
            while True:
                pid, status, usage = os.wait4(p.pid, os.WNOHANG)
                if pid:
                    break
                if time.monotonic() > deadline:
                    p.kill()
                    _, status, usage = os.wait4(p.pid, 0)
                    break
                time.sleep(0.02)
            err.seek(0)
            return (os.waitstatus_to_exitcode(status), err.read().decode("utf-8", "replace"),
                    usage.ru_maxrss / 1024.0)

    def huge_frame(self):
        """A 16384^2 scene (inside the loader's limit) that this machine cannot hold: refused
        before any work. It once ran 32 s and took 6.5 GB before failing. The child gets 16 GiB
        of address space (RLIMIT_AS) so that the frame does not fit on any machine; the memory
        estimate (common/app/sample_app.cpp) must see that before creating a context."""
        big = self.scene_file("frame16384", ortho_scene(16384, 16384, [
            tri((1000.2, 900.1, 0), (15000.3, 2000.7, 0), (7000.5, 15000.2, 0))]))

        def limited():
            import resource
            resource.setrlimit(resource.RLIMIT_AS, (16 << 30, 16 << 30))

        runs = [("accum_jitter", ["--accum", "fbo"]), ("accum_jitter", ["--accum", "legacy"]),
                ("overdraw", ["--factor", "1"]), ("overdraw", ["--factor", "4"])]
        for program, args in runs:
            exp = (f"refused (exit 2, or SKIP 77 with its reason) before any work (peak memory "
                   f"<= {REFUSAL_PEAK_MIB} MiB), no output file")
            case = f"16384^2 frame: {program} {' '.join(args)}"
            out = os.path.join(self.tmp, f"frame16384_{program}_{args[1]}.png")
            cmd = [os.path.join(self.bin, program), "--backend", self.backend, "--scene", big,
                   "--out", out] + args
            rc, err, peak = self.run_measured(cmd, preexec_fn=limited)
            ok = rc in (2, SKIP) and peak <= REFUSAL_PEAK_MIB and not os.path.exists(out)
            self.record(case, exp, ok, f"exit {rc}, peak {peak:.0f} MiB: {err.strip()}")

        # Frames that fit in memory but not in the driver, checked on a small context before
        # the real one (which alone took 3.5-6 s and 1.1-1.6 GB at 11600^2): the size limits
        # (4 x 4100 > 16384) and llvmpipe's 2 GiB per texture (an 11600^2 RGBA32F target).
        caps = subprocess.run([os.path.join(self.bin, "aa_caps"), "--backend", self.backend],
                              capture_output=True, text=True, timeout=120).stdout
        limit = re.search(r"max renderbuffer:\s*(\d+)", caps)
        for size, factor, applies, why in [
                (4100, 4, limit and int(limit.group(1)) < 4 * 4100, "GL_MAX_RENDERBUFFER_SIZE"),
                (11600, 1, "llvmpipe" in caps, "llvmpipe's 2 GiB texture limit")]:
            case = f"{size}^2 frame past {why}: overdraw --factor {factor}"
            exp = (f"SKIP (77) naming the limit before any work (peak memory <= "
                   f"{REFUSAL_PEAK_MIB} MiB), no output file")
            if not applies:
                self.skip(case, exp, f"this driver has no such limit at {size}^2")
                continue
            path = self.scene_file(f"frame{size}", ortho_scene(size, size, [
                tri((10.2, 9.1, 0), (size - 5.3, 20.7, 0), (size / 2, size - 3.2, 0))]))
            out = os.path.join(self.tmp, f"frame{size}.png")
            rc, err, peak = self.run_measured([os.path.join(self.bin, "overdraw"), "--backend",
                                               self.backend, "--scene", path, "--factor",
                                               str(factor), "--out", out])
            ok = rc == SKIP and peak <= REFUSAL_PEAK_MIB and not os.path.exists(out)
            self.record(case, exp, ok, f"exit {rc}, peak {peak:.0f} MiB: {err.strip()[:120]}")

    def cli_facts(self):
        """What a new user reads before running anything: --help states every
        default, the usage lines name the program (not its build path), and --json's `scene`
        means the same in a sample and in refrast."""
        helps = {
            "accum_jitter": ["--samples INT:INT in [1, 1024]=8", "=book", "=box", "=auto",
                             "--repeat INT:INT in [1, 1000]=3", "book: 2, 3, 4, 5, 6, 8, 9, 12, 16",
                             "scene 'perspective'"],
            "overdraw": ["--factor INT:INT in [1, 64]=4", "=box", "scene 'wedges'"],
            "pattern_study": ["Usage: pattern_study "],
            "flicker_study": ["Usage: flicker_study "],
        }
        for program, words in helps.items():
            p = subprocess.run([os.path.join(self.bin, program), "--help"], capture_output=True,
                               text=True, timeout=60)
            missing = [w for w in words if w not in p.stdout]
            self.record(f"--help: {program}", "exit 0; the help states " + ", ".join(words),
                        p.returncode == 0 and not missing,
                        f"exit {p.returncode}" + (f", lacks {missing}" if missing else ""))
        prims = [tri((2.5, 2.5, 0), (12.5, 3.5, 0), (6.5, 12.5, 0))]
        for named in [False, True]:
            extra = {"name": "a name"} if named else {}
            path = self.scene_file("named" if named else "unnamed", ortho_scene(16, 16, prims,
                                                                                **extra))
            res, why = self.sample("accum_jitter", path, [])
            exr = os.path.join(self.tmp, "named.exr")
            p = aa_worker.run([os.path.join(self.bin, "refrast"), "--scene", path, "--out", exr,
                              "--json"], timeout=60)
            want = "a name" if named else "unnamed"
            case = f"--json scene field, {'named' if named else 'unnamed'} scene"
            exp = f"accum_jitter and refrast both say '{want}' (the name, else the file's stem)"
            if res is None or "error" in res or p.returncode != 0:
                self.record(case, exp, False, why or res.get("error") or p.stderr.strip())
                continue
            got = (res.get("scene"), json.loads(p.stdout.strip().splitlines()[-1]).get("scene"))
            self.record(case, exp, got == (want, want), f"sample {got[0]!r}, refrast {got[1]!r}")

    def polygon_smooth_cases(self):
        """polygon_smooth's shader path (exact coverage, SRC_ALPHA_SATURATE front to back) on the
        geometry of the hard cases: it must match the saturate model (reference/saturate.h)."""
        exp = "matches the saturate model: <= 2/255 on >= 99% of pixels"
        args = ["--coverage", "shader"]
        detail = self.scene_file("ps_detail", ortho_scene(64, 64, detail_scene()))
        for blend in ["saturate", "over"]:
            res = self.judged_sample(f"polygon_smooth {blend}: slivers, needles, sub-pixel "
                                     "triangles", exp, "polygon_smooth", detail,
                                     args + ["--blend", blend])
            if res:
                p = res["prediction"]
                self.record(f"polygon_smooth {blend}: slivers, needles, sub-pixel triangles",
                            exp, p["fraction_within"] >= 0.99,
                            f"{100 * p['fraction_within']:.2f}% within, max {p['max_abs']:.4f}")
        # Two triangles on pixel corners sharing the diagonal: the diagonal's pixels get two
        # complementary exact coverages, each rounded to 8 bits (half a step), and two blends
        # (half a step each): within 2/255 of the exact image.
        corners = self.scene_file("ps_corners", ortho_scene(32, 32, [
            tri((4, 4, 0), (28, 4, 0), (28, 28, 0)), tri((4, 4, 0), (28, 28, 0), (4, 28, 0))]))
        res = self.judged_sample("polygon_smooth: vertices on pixel corners",
                                 "equals the exact image (max <= 2/255)", "polygon_smooth",
                                 corners, args)
        if res:
            m = res["metrics"]["all"]["max_abs"]
            self.record("polygon_smooth: vertices on pixel corners",
                        "equals the exact image (max <= 2/255)", m <= 2 * STEP + 1e-6,
                        f"max {m:.5f}")
        # 1e5 from the origin: the renderer recentres in double, so the window positions the
        # coverage shader sees are those at the origin, to float rounding (6e-5 px at 64 px).
        images = {}
        for off in [0.0, 1e5]:
            path = self.scene_file(f"ps_offset{off:g}",
                                   ortho_scene(64, 64, shifted(detail_scene(), off, off),
                                               offset=(off, off)))
            out = os.path.join(self.tmp, f"ps_offset{off:g}.png")
            images[off] = (out,) + self.sample("polygon_smooth", path, args, out)
        exp = "offset 1e5: same image as at the origin (<= 1/255)"
        (out, res, why), (base, base_res, base_why) = images[1e5], images[0.0]
        if res is None or base_res is None:
            self.skip("polygon_smooth: coordinates offset by 1e5", exp, why or base_why)
        else:
            ok, j = self.same_images(out, base, 1.5 * STEP)
            self.record("polygon_smooth: coordinates offset by 1e5", exp, ok,
                        f"max {j.get('all', {}).get('max_abs', 'n/a')}")

    def run_all(self):
        detail = self.scene_file("detail", ortho_scene(64, 64, detail_scene()))
        for pattern, n in [("rooks", 16), ("halton", 16), ("book", 9)]:
            self.predicted(f"slivers, needles, sub-pixel triangles ({pattern} {n})", detail,
                           ["--pattern", pattern, "--samples", str(n)], n)

        # Vertices on pixel corners: every pixel is fully in or out, so the exact reference has
        # no edge pixels and jittered passes must give exactly the colour or the background.
        corners = self.scene_file("corners", ortho_scene(32, 32, [
            tri((4, 4, 0), (28, 4, 0), (28, 28, 0)), tri((4, 4, 0), (28, 28, 0), (4, 28, 0))]))
        self.max_error_case("vertices on pixel corners",
                            "output equals the exact reference (max <= 1/255)", corners,
                            ["--pattern", "rooks", "--samples", "8"], STEP)

        # Vertices on pixel centres and on the sample points themselves: ties decided by the
        # fill rule (measured from the driver, not assumed).
        centres = self.scene_file("centres", ortho_scene(32, 32, [
            tri((4.5, 4.5, 0), (27.5, 4.5, 0), (15.5, 27.5, 0)),
            tri((4.5, 4.5, 0), (15.5, 27.5, 0), (2.5, 20.5, 0), (1, 0, 0, 1))]))
        self.predicted("vertices on pixel centres (ties)", centres,
                       ["--pattern", "grid", "--samples", "1"], 1)
        self.predicted("edges through sample points (book 4)", centres,
                       ["--pattern", "book", "--samples", "4"], 4)

        # Shared edges: a fan of same-coloured triangles covering a square: no background may
        # leak through the inner edges (coverage sums to 1 in GL too, by the fill rule).
        fan = []
        c = (16.3, 15.8, 0)
        ring = [(3.1, 3.2), (29.2, 3.7), (28.8, 28.9), (3.4, 29.1)]
        for k in range(4):
            a, b = ring[k], ring[(k + 1) % 4]
            mid = ((a[0] + b[0]) / 2 + 0.31, (a[1] + b[1]) / 2 - 0.17)
            fan.append(tri(c, (a[0], a[1], 0), (mid[0], mid[1], 0), (0.6, 0.6, 0.6, 1)))
            fan.append(tri(c, (mid[0], mid[1], 0), (b[0], b[1], 0), (0.6, 0.6, 0.6, 1)))
        fan_path = self.scene_file("fan", ortho_scene(32, 32, fan))
        res = self.predicted("shared edges of a fan (no leaks)", fan_path,
                             ["--pattern", "halton", "--samples", "16"], 16)
        if res and "metrics" in res:
            m = res["metrics"]["interior"]["max_abs"]
            self.record("shared edges: interior exact", "interior pixels exact (<= 1/255)",
                        m <= STEP, f"interior max {m:.5f}")

        # Coordinates offset by 1e5 and 1e7 (view and vertices): float32 holds 1e7 only to 1 px,
        # so the renderer recentres in double; output must equal the unoffset image.
        base = detail_scene()
        images = {}
        for off in [0.0, 1e5, 1e7]:
            path = self.scene_file(f"offset{off:g}", ortho_scene(64, 64, shifted(base, off, off),
                                                                 offset=(off, off)))
            out = os.path.join(self.tmp, f"offset{off:g}.png")
            res, why = self.sample("accum_jitter", path,
                                   ["--pattern", "rooks", "--samples", "8"], out)
            images[off] = (out, res, why)
        for off in [1e5, 1e7]:
            exp = f"offset {off:g}: same image as at the origin (<= 1/255)"
            out, res, why = images[off]
            if res is None or images[0.0][1] is None:
                self.skip(f"coordinates offset by {off:g}", exp, why or images[0.0][2])
                continue
            ok, j = self.same_images(out, images[0.0][0], 1.5 * STEP)
            self.record(f"coordinates offset by {off:g}", exp, ok,
                        f"max {j.get('all', {}).get('max_abs', 'n/a')}")

        self.far_and_huge()
        self.moving_far_cases()
        self.motion_cases()
        self.polygon_smooth_cases()
        self.files_meaning()
        self.huge_frame()
        self.cli_facts()

        # Near/far ratio 1e6 with frustum jitter, depth-tested.
        deep = {"width": 96, "height": 64, "background": [0, 0, 0, 1], "depth_test": True,
                "projection": {"frustum": [-0.0015, 0.0015, -0.001, 0.001, 1e-3, 1e3]},
                "primitives": [tri((-2, -2, -5), (2, -1.5, -5), (0, 2, -5), (1, 0.5, 0.2, 1)),
                               tri((-300, -300, -900), (300, -250, -900), (0, 300, -900),
                                   (0.2, 0.5, 1, 1)),
                               tri((-1.2, -1, -4), (1.4, -1.2, -6), (0.3, 1.5, -5.5),
                                   (0.3, 1, 0.4, 1))]}
        self.predicted("near/far 1e6, frustum jitter, depth test", self.scene_file("deep", deep),
                       ["--pattern", "rooks", "--samples", "8"], 8)

        # Hundreds of passes: float stays exact; legacy loses at most 1/32767 per pass by
        # truncation (Mesa's accum.c), so 1024 passes may lose 1024/32767 = 0.031 (8/255).
        # (Not the needle scene: a 1e-3 px needle collapses or not under 1/256 snapping depending
        # on float rounding of the jittered vertex, which flips whole samples, not drift.)
        wedges = fan_path
        for accum, passes in [("fbo", 256), ("fbo", 1024), ("legacy", 256), ("legacy", 1024)]:
            # fbo: one sample near an edge may flip (one step); legacy: that plus truncation.
            bound = (1.5 * STEP if accum == "fbo" else passes / 32767 + 1.5 * STEP)
            exp = (f"{accum} {passes} passes: max vs emulation <= {bound:.4f} "
                   + ("(float: no drift)" if accum == "fbo" else "(truncation bound, no wrap)"))
            res = self.judged_sample(f"{accum} {passes} passes", exp, "accum_jitter", wedges,
                                     ["--accum", accum, "--pattern", "jittered",
                                      "--samples", str(passes)])
            if res is None:
                continue
            m = res["prediction"]["max_abs"]
            self.record(f"{accum} {passes} passes", exp, m <= bound, f"max {m:.5f}")

        # Zero-length lines draw nothing; points smaller than a pixel keep their exact area.
        zero = self.scene_file("zero_lines", ortho_scene(24, 24, [
            {"type": "line", "vertices": [[12.3, 12.7, 0], [12.3, 12.7, 0]], "width": 3,
             "color": [1, 1, 1, 1]},
            {"type": "line", "vertices": [[4, 4, 0], [4, 4, 0]], "width": 1,
             "color": [1, 1, 1, 1]}]))
        self.max_error_case("zero-length lines",
                            "nothing drawn (output == background, max <= 1/255)", zero,
                            ["--pattern", "rooks", "--samples", "8"], STEP)
        small = self.scene_file("small_points", ortho_scene(24, 24, [
            {"type": "point", "position": [6.3 + 4 * k, 12.4, 0], "size": 0.2 + 0.2 * k,
             "color": [1, 1, 1, 1]} for k in range(5)]))
        self.predicted("points smaller than a pixel", small,
                       ["--pattern", "jittered", "--samples", "64"], 64)
        # 256 stratified samples estimate an area a with standard error sqrt(a(1-a)/256)
        # <= 0.031; allow 2 sigma plus one 8-bit step.
        self.max_error_case("sub-pixel discs converge",
                            "256 samples within 0.066 of the exact area everywhere", small,
                            ["--pattern", "jittered", "--samples", "256"], 0.066)


        self.smooth_lines_cases()
        self.texture_brush_cases()

    def texture_brush_cases(self):
        """texture_brush: brushes where the quads meet the awkward inputs, judged by
        the sample's own --check against render_composited where the brush matches (edge RMSE
        <= 0.175, each primitive's summed coverage within 3%)."""
        white = [1, 1, 1, 1]

        def scene(w, h, prims, **extra):
            return self.scene_file(f"brush_{len(self.results)}", ortho_scene(w, h, prims, **extra))

        def check(case, path, args, max_bound=None):
            exp = "--check: edge RMSE and summed coverage within the sample's bounds"
            if max_bound is not None:
                exp = f"every pixel within {max_bound:.4f} of render_composited"
            res = self.judged_sample(case, exp, "texture_brush", path,
                                     args + ([] if max_bound is not None else ["--check"]))
            if res is not None:
                c, m = res["check"], res["metrics"]
                ok = (m["all"]["max_abs"] <= max_bound if max_bound is not None
                      else c["pass"] and m["edge"]["pixels"] > 0)
                self.record(case, exp, ok, f"edge rmse {c['edge_rmse']:.5f} (bound "
                                           f"{c['bound']:.4f}) on {m['edge']['pixels']} edge "
                                           f"pixels, worst sum {res.get('worst_sum_error', 0):.4f}, "
                                           f"max {m['all']['max_abs']:.4f}")

        # Through the window, its ends a million pixels away: the guard band cuts it in double
        # so that no cut end's cap reaches the window.
        for caps in ["butt", "round"]:
            far = scene(48, 32, [{"type": "line", "caps": caps,
                                  "vertices": [[-1e6, 16 - 0.3 * (1e6 + 24), 0],
                                               [1e6, 16 + 0.3 * (1e6 - 24), 0]],
                                  "width": 6, "color": white}])
            check(f"brush: a {caps}-capped line from 1e6 px outside crossing the window", far,
                  ["--brush-size", "16"])
        zero = scene(24, 24, [{"type": "line", "vertices": [[12.3, 12.7, 0], [12.3, 12.7, 0]],
                               "width": 6, "caps": "round", "color": white}])
        check("brush: a zero-length line draws nothing (even with round caps)", zero,
              ["--brush-size", "16"], max_bound=STEP)
        # Shorter than their width: two caps cut in the middle, no middle quad.
        short = scene(64, 32, [{"type": "line", "caps": caps, "width": 8,
                                "vertices": [[10.3 + 20 * k, 14.6, 0], [13.1 + 20 * k, 17.2, 0]],
                                "color": white} for k, caps in enumerate(["butt", "square",
                                                                          "round"])])
        check("brush: lines shorter than their width, each cap kind", short,
              ["--brush-size", "16"])
        # Points cut by the window's edges and corners.
        edges = scene(32, 32, [{"type": "point", "position": p, "size": 8, "color": white}
                               for p in [[0.3, 16.2, 0], [31.6, 0.4, 0], [16.1, 31.9, 0],
                                         [-1.5, -1.2, 0]]])
        check("brush: points cut by the window's edges and corners", edges,
              ["--brush-size", "16"])
        hidden = scene(32, 32, [
            tri((2, 2, 0.5), (30, 2, 0.5), (30, 30, 0.5)), tri((2, 2, 0.5), (30, 30, 0.5), (2, 30, 0.5)),
            {"type": "line", "vertices": [[8, 8, 0], [24, 20, 0]], "width": 4, "caps": "round",
             "color": [1, 0, 0, 1]},
            {"type": "point", "position": [16, 24, 0], "size": 6, "color": [0, 1, 0, 1]}],
            depth_test=True)
        check("brush: a line and a point wholly behind an opaque square (depth test)", hidden,
              ["--brush-size", "16"], max_bound=STEP)

    def smooth_lines_cases(self):
        """smooth_lines: lines and points where the driver's smoothing and the
        exact-coverage shader meet the awkward inputs; judged by the sample's own `check`
        against render_composited (driver <= 0.025 edge RMSE, shader <= 2/255)."""
        white = [1, 1, 1, 1]

        def lines(w, h, prims, **extra):
            return self.scene_file(f"smooth_{len(self.results)}", ortho_scene(w, h, prims, **extra))

        def check(case, path, coverage, max_bound=None):
            """The sample's check passes on edge pixels that exist; with max_bound, also no
            pixel off by more (for scenes whose lines are hidden: no edge pixels at all)."""
            exp = f"{coverage}: edge RMSE vs render_composited within the sample's bound"
            if max_bound is not None:
                exp = f"{coverage}: every pixel within {max_bound:.4f} of render_composited"
            res = self.judged_sample(case, exp, "smooth_lines", path,
                                     ["--coverage", coverage, "--check"])
            if res is not None:
                c, m = res["check"], res["metrics"]
                ok = c["pass"] and (m["edge"]["pixels"] > 0 if max_bound is None
                                    else m["all"]["max_abs"] <= max_bound)
                self.record(case, exp, ok, f"edge rmse {c['edge_rmse']:.5f} (bound "
                                           f"{c['bound']:.4f}) on {m['edge']['pixels']} edge "
                                           f"pixels, max {m['all']['max_abs']:.4f}")

        # Through the window (y = 16 + 0.3 (x - 24)), its ends a million pixels away.
        far = lines(48, 32, [{"type": "line",
                              "vertices": [[-1e6, 16 - 0.3 * (1e6 + 24), 0],
                                           [1e6, 16 + 0.3 * (1e6 - 24), 0]],
                              "width": 2, "color": white}])
        for cov in ["driver", "shader"]:
            check(f"smooth {cov}: a line from 1e6 px outside crossing the window", far, cov)
        zero = lines(24, 24, [{"type": "line", "vertices": [[12.3, 12.7, 0], [12.3, 12.7, 0]],
                               "width": 3, "color": white}])
        for cov in ["driver", "shader"]:
            exp = "a zero-length line draws nothing: max <= 1/255 against the background"
            res = self.judged_sample(f"smooth {cov}: zero-length line", exp, "smooth_lines", zero,
                                     ["--coverage", cov])
            if res is not None:
                m = res["metrics"]["all"]["max_abs"]
                self.record(f"smooth {cov}: zero-length line", exp, m <= STEP, f"max {m:.5f}")
        joints = lines(48, 48, [{"type": "line", "vertices": [[6 + 9 * k, 6 + (k % 2) * 30, 0],
                                                              [15 + 9 * k, 6 + ((k + 1) % 2) * 30, 0]],
                                 "width": 3, "color": [1, 0.8, 0.3, 0.6]} for k in range(4)])
        check("smooth shader: polyline joints and colour alpha 0.6 (joints covered twice)",
              joints, "shader")
        check("smooth driver: polyline joints and colour alpha 0.6", joints, "driver")
        # Its upper side crosses the window near y = 30.
        wide = lines(64, 64, [{"type": "line", "vertices": [[-200, -120, 0], [264, -117, 0]],
                               "width": 300, "color": white}], background=[0.1, 0.2, 0.3, 1])
        check("smooth shader: a 300-px line (above GL_SMOOTH_LINE_WIDTH_RANGE)", wide, "shader")
        res, why = self.sample("smooth_lines", wide, ["--coverage", "driver", "--check"])
        self.record("smooth driver: a 300-px line", "SKIP naming the smooth width range",
                    res is None and "smooth ranges" in why, why[-160:] or "ran")
        tiny = lines(24, 24, [{"type": "point", "position": [4.3 + 3 * k, 12.6, 0],
                               "size": 0.1 + 0.3 * k, "color": white} for k in range(6)])
        check("smooth shader: points of 0.1-1.6 px", tiny, "shader")
        hidden = lines(32, 32, [
            tri((2, 2, 0.5), (30, 2, 0.5), (30, 30, 0.5)), tri((2, 2, 0.5), (30, 30, 0.5), (2, 30, 0.5)),
            {"type": "line", "vertices": [[4, 8, 0], [28, 20, 0]], "width": 4, "color": [1, 0, 0, 1]}],
            depth_test=True)
        for cov in ["driver", "shader"]:
            check(f"smooth {cov}: a line wholly behind an opaque square (depth test)", hidden, cov,
                  max_bound=STEP)
        # Line caps: square and round ends, from a hair to wider than the line is
        # long; the shader computes each capped shape's exact area, GL_LINES have no caps.
        capped = lines(64, 48, [
            {"type": "line", "vertices": [[6.3, 6.2, 0], [30.1, 17.7, 0]], "width": 5,
             "caps": "square", "color": white},
            {"type": "line", "vertices": [[36.4, 8.1, 0], [58.2, 22.6, 0]], "width": 0.5,
             "caps": "round", "color": white},
            {"type": "line", "vertices": [[20.2, 30.7, 0], [24.9, 33.1, 0]], "width": 18,
             "caps": "round", "color": [1, 0.5, 0.2, 0.8]},
            {"type": "line", "vertices": [[40.5, 40.5, 0], [56.3, 30.2, 0]], "width": 3,
             "caps": "round", "color": white}])
        check("smooth shader: square and round caps, 0.5-18 px (one shorter than wide)", capped,
              "shader")
        res, why = self.sample("smooth_lines", capped, ["--coverage", "driver", "--check"])
        self.record("smooth driver: capped lines", "SKIP naming the caps GL_LINES lack",
                    res is None and "caps" in why, why[-160:] or "ran")

def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True)
    ap.add_argument("--backend", required=True)
    ap.add_argument("--report", help="also write the results as JSON here")
    ap.add_argument("--only", help="run only this group of cases: a Cases method that takes no "
                                   "arguments (far_and_huge, moving_far_cases, motion_cases, ...)")
    a = ap.parse_args()
    probe = subprocess.run([os.path.join(a.bin, "accum_jitter"), "--backend", a.backend,
                            "--caps", "--json"], capture_output=True, text=True)
    if probe.returncode == SKIP:
        print(f"SKIP: {probe.stderr.strip()}")
        return SKIP
    with tempfile.TemporaryDirectory() as tmp:
        cases = Cases(a.bin, tmp, a.backend)
        getattr(cases, a.only or "run_all")()
    counts = {"pass": 0, "fail": 0, "skip": 0}
    for r in cases.results:
        counts[r["result"]] += 1
        print(f"{r['result'].upper():4}  {r['case']}: {r['measured']}  [{r['expectation']}]")
    if a.report:
        tmpname = a.report + ".tmp"
        with open(tmpname, "w") as f:
            json.dump(cases.results, f, indent=1)
        os.replace(tmpname, a.report)
    print(f"{counts['pass']} passed, {counts['fail']} failed, {counts['skip']} skipped")
    return 1 if counts["fail"] else (0 if counts["pass"] else SKIP)


if __name__ == "__main__":
    sys.exit(main())
