#include "gl/coverage_shader.h"

#include <cstdio>

namespace aa::gl::coverage {

namespace {

std::string constants() {
    char buf[160];
    std::snprintf(buf, sizeof buf,
                  "#define AA_COVERAGE_MAX_VERTICES %d\nconst float AA_FOOTPRINT_HALF = %.9f;\n",
                  kMaxVertices, kFootprintHalfSide);
    return buf;
}

// The fragment side. Pixel-local coordinates throughout: the pixel is [0, 1]^2.
const char* kFunctions = R"(
flat in vec4 f_color;
flat in int f_count;
flat in vec2 f_vertex[AA_COVERAGE_MAX_VERTICES];
flat in vec3 f_disc;

// The integral of clamp(x, 0, 1) dy along the segment a -> b, y restricted to [0, 1]. The
// endpoints are ordered by y first, so the edge walked back gives exactly the negative value.
float aa_edge_term(vec2 a, vec2 b) {
    float sign_ = 1.0;
    if (b.y < a.y) {
        vec2 t = a;
        a = b;
        b = t;
        sign_ = -1.0;
    }
    float y0 = max(a.y, 0.0), y1 = min(b.y, 1.0);
    if (!(y1 > y0)) return 0.0; // also a horizontal edge: nothing to integrate
    float dx = b.x - a.x, dy = b.y - a.y;
    float s = dx / dy; // dy > 0 here
    // Where x crosses 0 and 1 (x is monotone in y), clamped into [y0, y1]. |dx| below 1e-20 dy
    // is a vertical edge (1e-20 px of x), and keeps dy / dx finite.
    float p1 = y0, p2 = y1;
    if (abs(dx) > 1e-20 * dy) {
        float r = dy / dx;
        float t0 = a.y - a.x * r, t1 = a.y + (1.0 - a.x) * r;
        p1 = clamp(min(t0, t1), y0, y1);
        p2 = clamp(max(t0, t1), y0, y1);
    }
    // On each piece clamp(x) is linear (or constant): the midpoint rule is exact.
    float m0 = 0.5 * (y0 + p1), m1 = 0.5 * (p1 + p2), m2 = 0.5 * (p2 + y1);
    float sum = (p1 - y0) * clamp(a.x + (m0 - a.y) * s, 0.0, 1.0) +
                (p2 - p1) * clamp(a.x + (m1 - a.y) * s, 0.0, 1.0) +
                (y1 - p2) * clamp(a.x + (m2 - a.y) * s, 0.0, 1.0);
    return sign_ * sum;
}

// Area of polygon v[0..n) (window coordinates, either orientation) inside the pixel whose
// lower-left corner is `pixel`.
float aa_polygon_area(vec2 pixel, vec2 v[AA_COVERAGE_MAX_VERTICES], int n) {
    float sum = 0.0;
    vec2 prev = v[n - 1] - pixel;
    for (int k = 0; k < AA_COVERAGE_MAX_VERTICES; ++k) {
        if (k >= n) break;
        vec2 cur = v[k] - pixel;
        sum += aa_edge_term(prev, cur);
        prev = cur;
    }
    return clamp(abs(sum), 0.0, 1.0);
}

// asin(z) for z in [0, 1] through atan, which drivers evaluate more closely than asin.
float aa_asin01(float z) {
    return atan(z, sqrt(max(1.0 - z * z, 0.0)));
}

// The integral of sqrt(r^2 - u^2) du over [lo, hi], 0 <= lo <= hi <= r. The difference of the
// two arcsines is taken as one arcsine (asin a - asin b = asin(a sqrt(1-b^2) - b sqrt(1-a^2))
// for a, b in [0, 1]), so a thin slab far from the centre does not cancel two large angles.
float aa_arc_integral(float r, float lo, float hi) {
    float r2 = r * r;
    float hl = sqrt(max(r2 - lo * lo, 0.0)), hh = sqrt(max(r2 - hi * hi, 0.0));
    float angle = aa_asin01(clamp((hi * hl - lo * hh) / r2, 0.0, 1.0));
    return 0.5 * (hi * hh - lo * hl) + 0.5 * r2 * angle;
}

// Area of the disc (centre, radius in window coordinates) inside the pixel whose lower-left
// corner is `pixel`. The cross-section at height cy +- u is [cx - h, cx + h], h = sqrt(r^2 -
// u^2); clamped to [0, 1] its ends change form only where h = |cx| or |1 - cx|, so in u the
// pieces [0, u1], [u1, u2], [u2, r] (each half: above and below the centre) have constant form.
float aa_disc_area(vec2 pixel, vec2 centre, float radius) {
    if (!(radius > 0.0)) return 0.0;
    vec2 c = centre - pixel;
    float r2 = radius * radius;
    // Fast paths: the square's farthest corner inside the disc, or its nearest point outside.
    vec2 far_ = max(abs(c), abs(c - 1.0)), near_ = c - clamp(c, 0.0, 1.0);
    if (dot(far_, far_) <= r2) return 1.0;
    if (dot(near_, near_) >= r2) return 0.0;
    float near_x = min(abs(c.x), abs(1.0 - c.x)), far_x = max(abs(c.x), abs(1.0 - c.x));
    float cut[4] = float[4](0.0, sqrt(max(r2 - far_x * far_x, 0.0)),
                            sqrt(max(r2 - near_x * near_x, 0.0)), radius);
    float sum = 0.0;
    for (int side = 0; side < 2; ++side) {
        // Above the centre y = cy + u, below y = cy - u; y must lie in [0, 1].
        float u_lo = side == 0 ? -c.y : c.y - 1.0;
        float u_hi = side == 0 ? 1.0 - c.y : c.y;
        for (int k = 0; k < 3; ++k) {
            float lo = max(cut[k], u_lo), hi = min(cut[k + 1], u_hi);
            if (!(hi > lo)) continue;
            float len = hi - lo, mid = 0.5 * (lo + hi);
            float h_mid = sqrt(max(r2 - mid * mid, 0.0));
            float arc = aa_arc_integral(radius, lo, hi);
            float right = c.x + h_mid, left = c.x - h_mid;
            float int_right = right >= 1.0 ? len : right <= 0.0 ? 0.0 : c.x * len + arc;
            float int_left = left >= 1.0 ? len : left <= 0.0 ? 0.0 : c.x * len - arc;
            sum += int_right - int_left;
        }
    }
    return clamp(sum, 0.0, 1.0);
}

// The same for the geometry stage's polygons with a fixed number of edges: f_vertex is padded
// with f_vertex[0], so the edges past f_count have no length. No loop, no indexing by a
// variable: what llvmpipe, which runs every branch and gathers every variable index, does
// fastest (measured: the loop form with the disc's branch took 3x as long).
float aa_polygon_area5(vec2 pixel) {
    vec2 a = f_vertex[0] - pixel, b = f_vertex[1] - pixel, c = f_vertex[2] - pixel,
         d = f_vertex[3] - pixel, e = f_vertex[4] - pixel;
    float sum = aa_edge_term(a, b) + aa_edge_term(b, c) + aa_edge_term(c, d) +
                aa_edge_term(d, e) + aa_edge_term(e, a);
    return clamp(abs(sum), 0.0, 1.0);
}
float aa_polygon_area4(vec2 pixel) {
    vec2 a = f_vertex[0] - pixel, b = f_vertex[1] - pixel, c = f_vertex[2] - pixel,
         d = f_vertex[3] - pixel;
    float sum = aa_edge_term(a, b) + aa_edge_term(b, c) + aa_edge_term(c, d) + aa_edge_term(d, a);
    return clamp(abs(sum), 0.0, 1.0);
}

// Signed area of the disc of radius r round the origin inside the triangle (origin, a, b):
// along a -> b, the pieces inside the circle add their triangle with the origin, the pieces
// outside the sector they subtend (positive when a -> b turns counter-clockwise). Summed over
// the edges of a convex counter-clockwise polygon: the area of the disc inside it.
float aa_sector(vec2 x, vec2 y, float r) {
    float c = x.x * y.y - x.y * y.x, d = dot(x, y);
    if (c == 0.0 && d >= 0.0) return 0.0; // no angle (also a zero vector: atan(0, 0))
    return 0.5 * r * r * atan(c, d);
}
float aa_disc_wedge(vec2 a, vec2 b, float r) {
    vec2 d = b - a;
    float A = dot(d, d);
    if (!(A > 0.0)) return 0.0;
    float B = dot(a, d), C = dot(a, a) - r * r, D = B * B - A * C;
    float t0 = 0.0, t1 = 0.0; // the part of a -> b inside the circle, in [0, 1]
    if (D > 0.0) {
        float q = sqrt(D);
        t0 = clamp((-B - q) / A, 0.0, 1.0);
        t1 = clamp((-B + q) / A, 0.0, 1.0);
    }
    vec2 p = a + t0 * d, q = a + t1 * d;
    return aa_sector(a, p, r) + 0.5 * (p.x * q.y - p.y * q.x) + aa_sector(q, b, r);
}

// The wedge of pixel edge a -> b (relative to the disc's centre) clipped to dot(x, n) >= 0.
float aa_clipped_wedge(vec2 a, vec2 b, vec2 n, float r) {
    float da = dot(a, n), db = dot(b, n);
    if (da < 0.0 && db < 0.0) return 0.0;
    vec2 p = da < 0.0 ? a + (b - a) * (da / (da - db)) : a;
    vec2 q = db < 0.0 ? b + (a - b) * (db / (db - da)) : b;
    return aa_disc_wedge(p, q, r);
}

// Area of the half of the disc (pixel-local centre c, radius r) on the side dot(x - c, n) >= 0
// inside the unit pixel: the disc's wedges over the boundary of the pixel clipped to that
// half-plane. That boundary is the clipped pixel edges and a piece of the line through the
// centre, whose wedge is 0 (collinear with the centre), so the four clipped edges are all.
float aa_half_disc_area(vec2 c, vec2 n, float r) {
    vec2 near_ = c - clamp(c, 0.0, 1.0);
    if (dot(near_, near_) >= r * r) return 0.0;
    vec2 p0 = -c, p1 = vec2(1.0, 0.0) - c, p2 = vec2(1.0) - c, p3 = vec2(0.0, 1.0) - c;
    float sum = aa_clipped_wedge(p0, p1, n, r) + aa_clipped_wedge(p1, p2, n, r) +
                aa_clipped_wedge(p2, p3, n, r) + aa_clipped_wedge(p3, p0, n, r);
    return clamp(sum, 0.0, 1.0);
}

// A round-capped line drawn by the line stage with u_line_reach = 1: f_vertex holds the
// rectangle lengthened by the radius r at each end, {a - r u - o, b + r u - o, b + r u + o,
// a - r u + o} with |o| = r. Its area in the pixel is that of the butt rectangle
// {a - o, b - o, b + o, a + o} and of the half-disc beyond each end (disjoint: exact).
float aa_round_capped_line_area(vec2 pixel) {
    vec2 v0 = f_vertex[0] - pixel, v1 = f_vertex[1] - pixel, v2 = f_vertex[2] - pixel,
         v3 = f_vertex[3] - pixel;
    vec2 o = 0.5 * (v3 - v0);
    float r = length(o);
    if (!(r > 0.0) || v1 == v0) return 0.0;
    vec2 u = normalize(v1 - v0);
    vec2 a = v0 + o + r * u, b = 0.5 * (v1 + v2) - r * u;
    float rect = aa_edge_term(a - o, b - o) + aa_edge_term(b - o, b + o) +
                 aa_edge_term(b + o, a + o) + aa_edge_term(a + o, a - o);
    float caps = dot(b - a, u) > 0.0 ? aa_half_disc_area(a, -u, r) + aa_half_disc_area(b, u, r)
                                     : aa_half_disc_area(a, -u, r); // too short to have two
    return clamp(abs(rect) + caps, 0.0, 1.0);
}

// The coverage of this fragment's pixel by the primitive of the shape the geometry stage drew.
float aa_shape_coverage(int shape) {
    vec2 pixel = floor(gl_FragCoord.xy);
    if (shape == 0) return aa_polygon_area5(pixel);
    if (shape == 1) return aa_polygon_area4(pixel);
    if (shape == 3) return aa_round_capped_line_area(pixel);
    return aa_disc_area(pixel, f_disc.xy, f_disc.z);
}

// The coverage of this fragment's pixel by the primitive the geometry stage described.
float aa_fragment_coverage() {
    vec2 pixel = floor(gl_FragCoord.xy);
    if (f_count == 0) return aa_disc_area(pixel, f_disc.xy, f_disc.z);
    return aa_polygon_area(pixel, f_vertex, f_count);
}
)";

// The geometry side, shared by the three input types.
const char* kGeometryCommon = R"(
uniform vec2 u_viewport;
uniform vec2 u_viewport_origin;
in vec4 v_color[];
in float v_param[];
flat out vec4 f_color;
flat out int f_count;
flat out vec2 f_vertex[AA_COVERAGE_MAX_VERTICES];
flat out vec3 f_disc;

// Part::Interior and Part::Band: every primitive at the depth of its rank in the draw (the
// caller's u_rank_base + gl_PrimitiveIDIn, of u_rank_total), so a depth buffer can keep the
// order across passes.
uniform int u_rank_base;
uniform int u_rank_total;
float aa_rank_depth() {
    return -1.0 + 2.0 * float(u_rank_base + gl_PrimitiveIDIn + 1) / float(u_rank_total + 2);
}
invariant gl_Position;

// What every emitted vertex carries (GLSL leaves outputs undefined after EmitVertex).
vec4 g_color;
int g_count;
vec2 g_vertex[AA_COVERAGE_MAX_VERTICES];
vec3 g_disc;

vec2 aa_to_window(vec4 clip) {
    return u_viewport_origin + (clip.xy / clip.w * 0.5 + 0.5) * u_viewport;
}

// The depth is clamped to near..far: the footprint reaches beyond a polygon cut by those
// planes, and GL would clip it there, losing the pixels along the cut.
void aa_emit(vec2 window, float ndc_z) {
    f_color = g_color;
    f_count = g_count;
    for (int k = 0; k < AA_COVERAGE_MAX_VERTICES; ++k)
        f_vertex[k] = g_vertex[k];
    f_disc = g_disc;
    gl_Position = vec4((window - u_viewport_origin) / u_viewport * 2.0 - 1.0,
                       clamp(ndc_z, -1.0, 1.0), 1.0);
    EmitVertex();
}

// The quadrant of a direction (0: angles [0, 90), 1: [90, 180), ...) and the corner of the
// square [-1, 1]^2 farthest along every direction in it.
int aa_quadrant(vec2 n) {
    if (n.x > 0.0 && n.y >= 0.0) return 0;
    if (n.x <= 0.0 && n.y > 0.0) return 1;
    if (n.x < 0.0 && n.y <= 0.0) return 2;
    return 3;
}
vec2 aa_corner(int q) {
    return vec2(q == 0 || q == 3 ? 1.0 : -1.0, q < 2 ? 1.0 : -1.0);
}

// ---- Interior and band: the same footprint in two parts (Part::Interior, Part::Band) ----
// The interior: the centres of the pixels whose square lies wholly inside the triangle, i.e.
// the triangle with each edge moved inward by the square's reach along its normal,
// 0.5 (|u.x| + |u.y|) for the unit normal u, plus AA_INNER_MARGIN (more than the footprint's
// margin times sqrt 2, so each inner vertex lies outside the footprint's square round its
// outer vertex and the band's fans below stay inside the band). Those pixels have coverage 1:
// a flat shader draws them. The band is the footprint minus the interior: per vertex k a fan
// from the inner vertex I_k over the square corners added at vertex k, per edge a trapezoid
// between its outer and inner offsets.
const float AA_INNER_MARGIN = 1.0 / 32.0;

// The inner triangle of g_vertex[0..3) (counter-clockwise), relative to g_vertex[0]; false
// when it is empty (or too thin to be worth drawing apart).
bool aa_inner_triangle(out vec2 inner[3]) {
    if (g_count != 3 || g_color.a < 1.0) return false; // a translucent one hides nothing
    vec2 u[3];
    float c[3];
    for (int k = 0; k < 3; ++k) {
        vec2 a = g_vertex[k] - g_vertex[0], d = g_vertex[(k + 1) % 3] - g_vertex[k];
        float len = length(d);
        if (!(len > 0.0)) return false;
        u[k] = vec2(-d.y, d.x) / len; // inward (counter-clockwise polygon)
        c[k] = dot(u[k], a) + 0.5 * (abs(u[k].x) + abs(u[k].y)) + AA_INNER_MARGIN;
    }
    for (int k = 0; k < 3; ++k) { // I_k: where the inner lines of edges k-1 and k meet
        int j = (k + 2) % 3;
        float det = u[j].x * u[k].y - u[j].y * u[k].x;
        if (!(det > 1e-6)) return false;
        inner[k] = vec2(c[j] * u[k].y - c[k] * u[j].y, u[j].x * c[k] - u[k].x * c[j]) / det;
    }
    for (int k = 0; k < 3; ++k) { // each inner edge runs the way its outer edge does
        vec2 di = inner[(k + 1) % 3] - inner[k], d = g_vertex[(k + 1) % 3] - g_vertex[k];
        if (!(dot(di, d) > 0.0)) return false;
    }
    vec2 e1 = inner[1] - inner[0], e2 = inner[2] - inner[0];
    return e1.x * e2.y - e1.y * e2.x > 1e-3; // px^2 (twice the area)
}

void aa_emit_triangle(vec2 a, vec2 b, vec2 c, float z) {
    aa_emit(a, z);
    aa_emit(b, z);
    aa_emit(c, z);
    EndPrimitive();
}

// Emits the footprint of the convex counter-clockwise polygon g_vertex[0..g_count) with depth
// ndc_z = plane.x * (x - x0) + plane.y * (y - y0) + plane.z, (x0, y0) = g_vertex[0]: the
// Minkowski sum with the square of half-side AA_FOOTPRINT_HALF. At each vertex the square's
// corners are added whose outward directions lie between the normals of the two edges there.
const int kMaxHull = AA_COVERAGE_MAX_VERTICES + 4;
vec2 hull[kMaxHull];
int hull_first[AA_COVERAGE_MAX_VERTICES], hull_count[AA_COVERAGE_MAX_VERTICES];

void aa_emit_polygon_footprint(vec3 plane) {
    int m = 0;
    int n = g_count;
    for (int k = 0; k < AA_COVERAGE_MAX_VERTICES; ++k) {
        if (k >= n) break;
        vec2 prev = g_vertex[(k + n - 1) % n], cur = g_vertex[k], next = g_vertex[(k + 1) % n];
        vec2 d_in = cur - prev, d_out = next - cur;
        int q_in = aa_quadrant(vec2(d_in.y, -d_in.x)), q_out = aa_quadrant(vec2(d_out.y, -d_out.x));
        // A convex corner turns by less than 180 degrees: 0..2 quadrant steps. Three steps mean
        // a turn slightly backwards (a rounding-level reflex vertex): no corner added.
        int steps = (q_out - q_in + 4) % 4;
        if (steps == 3) steps = 0;
        hull_first[k] = m;
        for (int s = 0; s <= steps; ++s)
            if (m < kMaxHull) hull[m++] = cur + AA_FOOTPRINT_HALF * aa_corner((q_in + s) % 4);
        hull_count[k] = m - hull_first[k];
    }
#if AA_PART == 2
    // The band of a triangle with an interior: fans and trapezoids (see aa_inner_triangle).
    vec2 inner[3];
    if (aa_inner_triangle(inner)) {
        for (int k = 0; k < 3; ++k) {
            int kn = (k + 1) % 3;
            vec2 ik = g_vertex[0] + inner[k], in_ = g_vertex[0] + inner[kn];
            for (int j = 0; j + 1 < hull_count[k]; ++j)
                aa_emit_triangle(ik, hull[hull_first[k] + j], hull[hull_first[k] + j + 1],
                                 plane.z);
            vec2 last = hull[hull_first[k] + hull_count[k] - 1], next = hull[hull_first[kn]];
            aa_emit_triangle(last, next, in_, plane.z);
            aa_emit_triangle(last, in_, ik, plane.z);
        }
        return;
    }
#endif
    // A convex polygon as a strip: 0, 1, m-1, 2, m-2, ...
    vec2 origin = g_vertex[0];
    int lo = 1, hi = m - 1;
    aa_emit(hull[0], plane.z);
    for (int k = 1; k < kMaxHull; ++k) {
        if (lo > hi) break;
        int idx = (k % 2 == 1) ? lo++ : hi--;
        vec2 d = hull[idx] - origin;
        aa_emit(hull[idx], plane.z + plane.x * d.x + plane.y * d.y);
    }
    EndPrimitive();
}

// Window polygon w[0..n) with NDC depths z: orients it counter-clockwise, drops repeated
// vertices, and emits its footprint. A polygon of zero area covers nothing: nothing is emitted.
void aa_emit_polygon(vec2 w[AA_COVERAGE_MAX_VERTICES], float z[AA_COVERAGE_MAX_VERTICES], int n) {
    float twice_area = 0.0;
    for (int k = 0; k < AA_COVERAGE_MAX_VERTICES; ++k) {
        if (k >= n) break;
        vec2 a = w[k] - w[0], b = w[(k + 1) % n] - w[0];
        twice_area += a.x * b.y - a.y * b.x;
    }
    if (twice_area == 0.0) return;
    // The depth plane through the vertex triple of largest area.
    vec3 best = vec3(0.0);
    float best_area = 0.0;
    for (int k = 1; k + 1 < AA_COVERAGE_MAX_VERTICES; ++k) {
        if (k + 1 >= n) break;
        vec3 e1 = vec3(w[k] - w[0], z[k] - z[0]), e2 = vec3(w[k + 1] - w[0], z[k + 1] - z[0]);
        vec3 normal = cross(e1, e2);
        if (abs(normal.z) > best_area) {
            best_area = abs(normal.z);
            best = normal;
        }
    }
    g_count = 0;
    for (int k = 0; k < AA_COVERAGE_MAX_VERTICES; ++k) {
        if (k >= n) break;
        int src = twice_area > 0.0 ? k : n - 1 - k;
        if (g_count > 0 && w[src] == g_vertex[g_count - 1]) continue;
        g_vertex[g_count++] = w[src];
    }
    if (g_count > 1 && g_vertex[g_count - 1] == g_vertex[0]) --g_count;
    if (g_count < 3) return;
    for (int k = g_count; k < AA_COVERAGE_MAX_VERTICES; ++k)
        g_vertex[k] = g_vertex[0]; // edges of no length (aa_polygon_area5)
    // Depth relative to the first kept vertex.
    int first = twice_area > 0.0 ? 0 : n - 1;
    vec2 grad = best_area > 0.0 ? -best.xy / best.z : vec2(0.0);
    float z0 = z[first] + dot(grad, g_vertex[0] - w[first]);
#if AA_PART == 0
    aa_emit_polygon_footprint(vec3(grad, z0));
#elif AA_PART == 1
    vec2 inner[3];
    if (aa_inner_triangle(inner)) {
        float z = aa_rank_depth();
        aa_emit_triangle(g_vertex[0] + inner[0], g_vertex[0] + inner[1], g_vertex[0] + inner[2],
                         z);
    }
#else
    aa_emit_polygon_footprint(vec3(0.0, 0.0, aa_rank_depth()));
#endif
}
)";

const char* kTriangleGeometry = R"(
layout(triangles) in;
layout(triangle_strip, max_vertices = AA_MAX_EMIT) out;

// Sutherland-Hodgman against one of the planes w + z >= 0 (near, side = 1) and w - z >= 0
// (far, side = -1), in clip space, as GL clips.
void aa_clip(inout vec4 p[AA_COVERAGE_MAX_VERTICES], inout int n, float side) {
    vec4 out_[AA_COVERAGE_MAX_VERTICES];
    int m = 0;
    for (int k = 0; k < AA_COVERAGE_MAX_VERTICES; ++k) {
        if (k >= n) break;
        vec4 a = p[k], b = p[(k + 1) % n];
        float da = a.w + side * a.z, db = b.w + side * b.z;
        if (da >= 0.0 && m < AA_COVERAGE_MAX_VERTICES) out_[m++] = a;
        if ((da >= 0.0) != (db >= 0.0) && m < AA_COVERAGE_MAX_VERTICES)
            out_[m++] = mix(a, b, da / (da - db));
    }
    p = out_;
    n = m;
}

void main() {
    vec4 p[AA_COVERAGE_MAX_VERTICES];
    for (int k = 0; k < AA_COVERAGE_MAX_VERTICES; ++k)
        p[k] = gl_in[k < 3 ? k : 0].gl_Position;
    int n = 3;
    bool inside = true;
    for (int k = 0; k < 3; ++k)
        inside = inside && abs(p[k].z) <= p[k].w;
    if (!inside) {
        aa_clip(p, n, 1.0);
        aa_clip(p, n, -1.0);
        if (n < 3) return;
    }
    vec2 w[AA_COVERAGE_MAX_VERTICES];
    float z[AA_COVERAGE_MAX_VERTICES];
    for (int k = 0; k < AA_COVERAGE_MAX_VERTICES; ++k) {
        w[k] = k < n ? aa_to_window(p[k]) : vec2(0.0);
        z[k] = k < n ? p[k].z / p[k].w : 0.0;
    }
    g_color = v_color[0];
    g_disc = vec3(0.0);
    aa_emit_polygon(w, z, n);
}
)";

// A line is the width-wide rectangle between the endpoints of the segment clipped to near..far,
// lengthened by u_line_reach half widths at each end (0: butt caps, 1: square caps; its depth
// continues the segment's).
const char* kLineGeometry = R"(
layout(lines) in;
layout(triangle_strip, max_vertices = 9) out;
uniform float u_line_reach;
void main() {
    vec4 p0 = gl_in[0].gl_Position, p1 = gl_in[1].gl_Position;
    if (!aa_clip_near_far(p0, p1)) return;
    vec2 e0 = aa_to_window(p0), e1 = aa_to_window(p1);
    vec2 dir = e1 - e0;
    float len = length(dir);
    if (len == 0.0 || !(v_param[0] > 0.0)) return;
    vec2 o = vec2(-dir.y, dir.x) * (0.5 * v_param[0] / len);
    vec2 w[AA_COVERAGE_MAX_VERTICES];
    float z[AA_COVERAGE_MAX_VERTICES];
    float z0 = p0.z / p0.w, z1 = p1.z / p1.w;
    if (u_line_reach > 0.0) {
        float k = u_line_reach * 0.5 * v_param[0] / len; // the reach as a fraction of the length
        vec2 step = dir * k;
        float dz = (z1 - z0) * k;
        e0 -= step, e1 += step, z0 -= dz, z1 += dz;
    }
    w[0] = e0 - o; w[1] = e1 - o; w[2] = e1 + o; w[3] = e0 + o; w[4] = vec2(0.0);
    z[0] = z0; z[1] = z1; z[2] = z1; z[3] = z0; z[4] = 0.0;
    g_color = v_color[0];
    g_disc = vec3(0.0);
    aa_emit_polygon(w, z, 4);
}
)";

// A point is the disc; its footprint the square of half-side radius + AA_FOOTPRINT_HALF.
const char* kPointGeometry = R"(
layout(points) in;
layout(triangle_strip, max_vertices = 4) out;
void main() {
    if (AA_PART == 1) return; // a disc has no interior part here: all of it is band
    vec4 p = gl_in[0].gl_Position;
    if (p.w <= 0.0 || p.z < -p.w || p.z > p.w) return; // GL culls points outside near/far
    float r = 0.5 * v_param[0];
    if (!(r > 0.0)) return;
    vec2 centre = aa_to_window(p);
    g_color = v_color[0];
    g_count = 0;
    for (int k = 0; k < AA_COVERAGE_MAX_VERTICES; ++k)
        g_vertex[k] = vec2(0.0);
    g_disc = vec3(centre, r);
    float half_side = r + AA_FOOTPRINT_HALF;
    for (int i = 0; i < 4; ++i)
        aa_emit(centre + half_side * vec2((i & 1) == 0 ? -1.0 : 1.0, i < 2 ? -1.0 : 1.0),
                AA_PART == 0 ? p.z / p.w : aa_rank_depth());
    EndPrimitive();
}
)";

const char* kInteriorFragmentMain = R"(
flat in vec4 f_color;
out vec4 frag_color;
void main() { frag_color = f_color; } // coverage 1
)";

const char* kFragmentMain = R"(
out vec4 frag_color;
void main() {
#ifdef AA_SHAPE
    float c = aa_shape_coverage(AA_SHAPE);
#else
    float c = aa_fragment_coverage();
#endif
    if (c <= 0.0) discard;
    frag_color = vec4(f_color.rgb, f_color.a * c);
}
)";

} // namespace

const char* version() {
    return "#version 330\n";
}

const std::string& functions_glsl() {
    static const std::string s = constants() + kFunctions;
    return s;
}

const std::string& geometry_shader(Shape shape) {
    return geometry_shader(shape, Part::Whole);
}

const char* clip_near_far_glsl() {
    return R"(
bool aa_clip_near_far(inout vec4 p0, inout vec4 p1) {
    for (int plane = 0; plane < 2; ++plane) {
        float side = plane == 0 ? 1.0 : -1.0;
        float d0 = p0.w + side * p0.z, d1 = p1.w + side * p1.z;
        if (d0 < 0.0 && d1 < 0.0) return false;
        if (d0 < 0.0) p0 = mix(p0, p1, d0 / (d0 - d1));
        else if (d1 < 0.0) p1 = mix(p1, p0, d1 / (d1 - d0));
    }
    return true;
}
)";
}

const std::string& geometry_shader(Shape shape, Part part) {
    static std::string cache[3][3]; // [part][shape], made on first use (GL is one thread here)
    const int p = int(part), k = int(shape);
    if (cache[p][k].empty()) {
        const char* max_emit = part == Part::Band ? "30" : "9";
        const std::string common = std::string(version()) + constants() + "#define AA_PART " +
                                   std::to_string(p) + "\n#define AA_MAX_EMIT " + max_emit + "\n" +
                                   kGeometryCommon;
        const char* body = shape == Shape::Triangles ? kTriangleGeometry
                           : shape == Shape::Lines   ? kLineGeometry
                                                     : kPointGeometry;
        cache[p][k] = common + (shape == Shape::Lines ? clip_near_far_glsl() : "") + body;
    }
    return cache[p][k];
}

const std::string& fragment_shader(Shape shape) {
    static std::string cache[3];
    std::string& s = cache[int(shape)];
    if (s.empty())
        s = std::string(version()) + "#define AA_SHAPE " + std::to_string(int(shape)) + "\n" +
            functions_glsl() + kFragmentMain;
    return s;
}

const std::string& round_capped_line_fragment_shader() {
    static const std::string s =
        std::string(version()) + "#define AA_SHAPE 3\n" + functions_glsl() + kFragmentMain;
    return s;
}

const std::string& interior_fragment_shader() {
    static const std::string s = std::string(version()) + kInteriorFragmentMain;
    return s;
}

const std::string& fragment_shader() {
    static const std::string s = std::string(version()) + functions_glsl() + kFragmentMain;
    return s;
}

} // namespace aa::gl::coverage
