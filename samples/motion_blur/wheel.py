"""Temporal aliasing of a spoked wheel (book 10.7): the scene, the aliasing formula, and the
apparent rotation per frame measured from rendered frames. Used by checks.py and by
scripts/figures.py's motion_blur blocks. Images are numpy arrays (rows top first, RGB[A])."""
import json
import math

SIZE = 72            # window, pixels
HUB = (36.0, 36.0)   # y up
RADIUS = 30.0
SPOKES = 6           # the wheel looks the same after 360 / 6 = 60 degrees: the "period"
PERIOD = 360.0 / SPOKES
SPOKE_HALF_WIDTH = 1.5  # px


def scene(degrees_per_frame, name="wheel"):
    """A wheel of SPOKES spokes (thin quads from hub to rim) turning degrees_per_frame about its
    hub over each frame interval (the scene's shutter [0, 1] = one frame interval)."""
    prims = []
    rot = {"rotate": {"center": [HUB[0], HUB[1], 0], "axis": [0, 0, 1],
                      "degrees": degrees_per_frame}}
    for k in range(SPOKES):
        a = math.radians(k * PERIOD)
        d = (math.cos(a), math.sin(a))
        n = (-d[1] * SPOKE_HALF_WIDTH, d[0] * SPOKE_HALF_WIDTH)
        p0 = [HUB[0] + n[0], HUB[1] + n[1], 0]
        p1 = [HUB[0] - n[0], HUB[1] - n[1], 0]
        q0 = [HUB[0] + RADIUS * d[0] + n[0], HUB[1] + RADIUS * d[1] + n[1], 0]
        q1 = [HUB[0] + RADIUS * d[0] - n[0], HUB[1] + RADIUS * d[1] - n[1], 0]
        # The first spoke red, so that a person can follow it in the strip of frames.
        colour = [1, 0.25, 0.2, 1] if k == 0 else [1, 1, 1, 1]
        for tri in ([p1, q1, q0], [p1, q0, p0]):
            prims.append({"type": "triangle", "vertices": tri, "color": colour, "motion": rot})
    return {"name": name, "width": SIZE, "height": SIZE, "background": [0, 0, 0, 1],
            "projection": {"ortho": [0, SIZE, 0, SIZE, -1, 1]}, "primitives": prims,
            "comment": f"{SPOKES} spokes turning {degrees_per_frame} degrees per frame interval"}


def write_scene(path, degrees_per_frame):
    with open(path, "w") as f:
        json.dump(scene(degrees_per_frame), f)


def aliased(degrees_per_frame):
    """The rotation per frame the eye sees: the true one folded into (-PERIOD/2, PERIOD/2],
    the wheel's symmetry making any multiple of PERIOD invisible (the sampling theorem in
    time: frames sample the spoke pattern's angle at one frame per interval)."""
    r = math.fmod(degrees_per_frame, PERIOD)
    if r > PERIOD / 2:
        r -= PERIOD
    elif r <= -PERIOD / 2:
        r += PERIOD
    return r


BINS = 1440  # quarter-degree bins around the ring


def profile(image):
    """Brightness around the ring between 0.35 and 0.85 of the radius (mean over 11 radii,
    bilinear), one value per quarter degree, counter-clockwise from +x."""
    import numpy as np
    lum = image[:, :, :3].mean(axis=2)
    h, w = lum.shape
    ang = np.radians(np.arange(BINS) * 360.0 / BINS)
    out = np.zeros(BINS)
    for r in np.linspace(0.35 * RADIUS, 0.85 * RADIUS, 11):
        x = HUB[0] + r * np.cos(ang) - 0.5          # column, pixel centres at integers
        y = (h - (HUB[1] + r * np.sin(ang))) - 0.5  # row, top first
        x0, y0 = np.floor(x).astype(int), np.floor(y).astype(int)
        fx, fy = x - x0, y - y0
        out += ((1 - fx) * (1 - fy) * lum[y0, x0] + fx * (1 - fy) * lum[y0, x0 + 1] +
                (1 - fx) * fy * lum[y0 + 1, x0] + fx * fy * lum[y0 + 1, x0 + 1])
    return out / 11


def apparent_rotation(a, b):
    """The rotation (degrees, counter-clockwise positive) that best carries profile a onto
    profile b: the peak of their circular cross-correlation nearest zero shift (the wheel's
    symmetry repeats it every PERIOD), refined by a parabola through the peak's neighbours."""
    import numpy as np
    fa, fb = np.fft.rfft(a - a.mean()), np.fft.rfft(b - b.mean())
    corr = np.fft.irfft(np.conj(fa) * fb, n=BINS)  # corr[s] = sum a[i] b[i + s]
    half = int(round(PERIOD / 2 * BINS / 360))
    shifts = np.arange(-half + 1, half + 1)
    k = shifts[np.argmax(corr[shifts % BINS])]
    c0, cm, cp = corr[k % BINS], corr[(k - 1) % BINS], corr[(k + 1) % BINS]
    den = cm - 2 * c0 + cp
    frac = 0.5 * (cm - cp) / den if den != 0 else 0.0
    return (k + frac) * 360.0 / BINS


def modulation(p):
    """How much of the spoke pattern a frame still shows: (max - min) / (max + min) of the
    ring profile; 1 for sharp spokes on black, 0 for a uniform blur."""
    return float((p.max() - p.min()) / (p.max() + p.min()))


def fundamental(p):
    """The spoke pattern's fundamental around the ring (SPOKES cycles per turn) as a complex
    amplitude: its magnitude is how strongly the spokes show, its phase where they are."""
    import numpy as np
    return complex(np.fft.rfft(p)[SPOKES]) / len(p)


def phase_rotation(a, b):
    """The rotation (degrees) carrying the fundamental of profile a onto that of b, folded
    into (-PERIOD/2, PERIOD/2]: what an eye following the spokes sees between two frames."""
    fa, fb = fundamental(a), fundamental(b)
    # A rotation by r degrees delays the pattern: its fundamental turns by -SPOKES r.
    d = -math.degrees(math.atan2((fb * fa.conjugate()).imag, (fb * fa.conjugate()).real))
    return aliased(d / SPOKES)


def blur_gain(degrees_per_frame, samples, shutter=1.0):
    """What N equal time samples over the shutter keep of the fundamental: the average of N
    copies turned by (k + 0.5) / N of the frame's sweep, |sin(N x) / (N sin x)| with
    x = pi SPOKES sweep / (360 N); the continuous limit is |sinc(sweep / PERIOD)|."""
    x = math.pi * SPOKES * degrees_per_frame * shutter / (360.0 * samples)
    if abs(math.sin(x)) < 1e-15:
        return 1.0
    return abs(math.sin(samples * x) / (samples * math.sin(x)))
