#include "gl/scene_renderer.h"

#include "core/errors.h"
#include "gl/context.h"
#include "gl/coverage_shader.h"
#include "gl/functions.h"
#include "gl/shader.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <limits>
#include <utility>

namespace aa::gl {

namespace {

// Per vertex: position relative to the scene centre (3), motion (3), colour (4), and the
// primitive's width or size in pixels (1).
constexpr int kFloatsPerVertex = 11;
const char* const kAttributes[] = {"a_position", "a_motion", "a_color", "a_param"};

// GLSL 4.00 has the `sample` qualifier; with it the disc test runs at every sample position
// of a multisampled target (per-sample shading), so MSAA sees the disc's true coverage.
std::string header(bool per_sample) {
    return per_sample ? "#version 400\n#define SAMPLE sample\n" : "#version 330\n#define SAMPLE\n";
}

const char* kVertexCommon = R"(
uniform mat4 u_mvp;
uniform float u_time;
in vec3 a_position;
in vec3 a_motion;
in vec4 a_color;
in float a_param;
void transform() { gl_Position = u_mvp * vec4(a_position + u_time * a_motion, 1.0); }
)";

// Triangles: flat colour, so a constant colour is never re-interpolated (which could move a
// value across an 8-bit rounding boundary).
const char* kTriangleVertex = R"(
flat out vec4 f_color;
void main() { f_color = a_color; transform(); }
)";

const char* kFlatFragment = R"(
flat in vec4 f_color;
out vec4 frag_color;
void main() { frag_color = f_color; }
)";

const char* kToGeometryVertex = R"(
out vec4 v_color;
out float v_param;
void main() { v_color = a_color; v_param = a_param; transform(); }
)";

// A line is the w-pixel-wide rectangle between the projected endpoints. The offset is computed
// in window pixels (NDC * viewport / 2) and converted back, so the width is exact whatever the
// aspect ratio. Endpoints behind the near plane are clipped first so the divide is safe.
// Square caps (u_line_reach = 1): the rectangle reaches half the width past each end, its depth
// continuing the segment's (as the reference's longer rectangle).
const char* kLineGeometry = R"(
layout(lines) in;
layout(triangle_strip, max_vertices = 4) out;
uniform vec2 u_viewport;
uniform float u_line_reach; // how far past each end, in half widths: 0 butt, 1 square
in vec4 v_color[];
in float v_param[];
flat out vec4 f_color;
void main() {
    vec4 p0 = gl_in[0].gl_Position, p1 = gl_in[1].gl_Position;
    float d0 = p0.z + p0.w, d1 = p1.z + p1.w;
    if (d0 < 0.0 && d1 < 0.0) return;
    if (d0 < 0.0) p0 = mix(p0, p1, d0 / (d0 - d1));
    else if (d1 < 0.0) p1 = mix(p1, p0, d1 / (d1 - d0));
    vec3 n0 = p0.xyz / p0.w, n1 = p1.xyz / p1.w;
    vec2 dir = (n1.xy - n0.xy) * 0.5 * u_viewport;
    float len = length(dir);
    if (len == 0.0) return;
    vec2 offset_px = vec2(-dir.y, dir.x) * (0.5 * v_param[0] / len);
    vec2 o = offset_px * 2.0 / u_viewport;
    f_color = v_color[0];
    if (u_line_reach > 0.0) {
        float k = u_line_reach * 0.5 * v_param[0] / len; // the reach as a fraction of the length
        vec3 step = (n1 - n0) * k;
        n0 -= step;
        n1 += step;
    }
    gl_Position = vec4(n0.xy + o, n0.z, 1.0); EmitVertex();
    gl_Position = vec4(n0.xy - o, n0.z, 1.0); EmitVertex();
    gl_Position = vec4(n1.xy + o, n1.z, 1.0); EmitVertex();
    gl_Position = vec4(n1.xy - o, n1.z, 1.0); EmitVertex();
    EndPrimitive();
}
)";

// A round-capped line: the butt rectangle and a disc of diameter w on each end (as the
// reference's parts). Drawn as one quad, the rectangle lengthened by w/2 + 1 px at each end (so
// its short sides never cut a sample a disc holds), the union tested per sample in the
// fragment stage from the position in the line's own frame: (along, across) in pixels from the
// first end. The depth is the union's as GL would give it drawing the three parts: the nearest
// of the rectangle's (linear along the segment) and each disc's holding the sample (constant,
// the end's depth, as a point has). The segment is clipped to near and far first, so the caps
// sit on the clipped ends (as in the reference).
const char* kRoundLineGeometry = R"(
layout(lines) in;
layout(triangle_strip, max_vertices = 4) out;
uniform vec2 u_viewport;
in vec4 v_color[];
in float v_param[];
flat out vec4 f_color;
flat out vec4 f_capsule; // length, radius (pixels), window depths at the two ends
noperspective SAMPLE out vec2 f_local;
void main() {
    vec4 p0 = gl_in[0].gl_Position, p1 = gl_in[1].gl_Position;
    if (!aa_clip_near_far(p0, p1)) return;
    vec3 n0 = p0.xyz / p0.w, n1 = p1.xyz / p1.w;
    vec2 dir = (n1.xy - n0.xy) * 0.5 * u_viewport;
    float len = length(dir);
    if (len == 0.0) return;
    vec2 along = dir / len, across = vec2(-along.y, along.x);
    float r = 0.5 * v_param[0], reach = r + 1.0;
    for (int i = 0; i < 4; ++i) {
        float s = i < 2 ? -reach : len + reach, t = (i & 1) == 0 ? r : -r;
        f_color = v_color[0];
        f_capsule = vec4(len, r, 0.5 * n0.z + 0.5, 0.5 * n1.z + 0.5);
        f_local = vec2(s, t);
        // Depth comes from the fragment stage; z here only has to stay inside near..far.
        gl_Position = vec4(n0.xy + (along * s + across * t) * 2.0 / u_viewport,
                           clamp(i < 2 ? n0.z : n1.z, -1.0, 1.0), 1.0);
        EmitVertex();
    }
    EndPrimitive();
}
)";

const char* kRoundLineFragment = R"(
flat in vec4 f_color;
flat in vec4 f_capsule;
noperspective SAMPLE in vec2 f_local;
out vec4 frag_color;
void main() {
    float s = f_local.x, t = f_local.y, len = f_capsule.x, r = f_capsule.y;
    float depth = 2.0; // outside every part
    if (s >= 0.0 && s <= len && abs(t) <= r) depth = mix(f_capsule.z, f_capsule.w, s / len);
    // Boundaries count as inside, as the point's disc test.
    if (s * s + t * t <= r * r) depth = min(depth, f_capsule.z);
    if ((s - len) * (s - len) + t * t <= r * r) depth = min(depth, f_capsule.w);
    if (depth > 1.5) discard;
    gl_FragDepth = depth;
    frag_color = f_color;
}
)";

// A point is a square one pixel larger than the disc on every side (so the square's own fill
// rule never cuts a sample the disc contains); the fragment shader keeps the disc. The offset
// from the centre in pixels is interpolated per sample.
const char* kPointGeometry = R"(
layout(points) in;
layout(triangle_strip, max_vertices = 4) out;
uniform vec2 u_viewport;
in vec4 v_color[];
in float v_param[];
flat out vec4 f_color;
flat out float f_radius;
noperspective SAMPLE out vec2 f_offset;
void main() {
    vec4 p = gl_in[0].gl_Position;
    if (p.w <= 0.0 || p.z < -p.w || p.z > p.w) return; // GL culls points outside near/far
    vec3 n = p.xyz / p.w;
    float r = 0.5 * v_param[0];
    float half_side = r + 1.0;
    for (int i = 0; i < 4; ++i) {
        vec2 corner = vec2((i & 1) == 0 ? -half_side : half_side, i < 2 ? -half_side : half_side);
        f_color = v_color[0];
        f_radius = r;
        f_offset = corner;
        gl_Position = vec4(n.xy + corner * 2.0 / u_viewport, n.z, 1.0);
        EmitVertex();
    }
    EndPrimitive();
}
)";

const char* kDiscFragment = R"(
flat in vec4 f_color;
flat in float f_radius;
noperspective SAMPLE in vec2 f_offset;
out vec4 frag_color;
void main() {
    if (dot(f_offset, f_offset) > f_radius * f_radius) discard; // boundary counts as inside
    frag_color = f_color;
}
)";

int vertices_of(PrimitiveType t) {
    return t == PrimitiveType::Triangle ? 3 : t == PrimitiveType::Line ? 2 : 1;
}

GLenum mode_of(PrimitiveType t) {
    return t == PrimitiveType::Triangle ? GL_TRIANGLES
           : t == PrimitiveType::Line   ? GL_LINES
                                        : GL_POINTS;
}

// The view volume and a guard band around it, in clip space: |x| <= gx w, |y| <= gy w,
// |z| <= gz w. Every primitive is clipped to it in double before its vertices become float, so
// a vertex far outside the view (1e10) never reaches float32, nor pulls the recentring point
// away from what is visible. The band must hold everything a draw can show: projections
// shifted by a few pixels (jitter, overdraw's apron) and half the widest line or disc.
// This is not the window transform's near/far clipping (geometry/window.h), and shares no code
// with it on purpose: that cut decides what the reference integrates and is GL's own clip,
// made in eye space; this one only keeps big numbers out of float32, in clip space, a whole
// window beyond the view, and GL still clips what it leaves (its z band is 3 w, outside GL's
// own |z| <= w). A bug here shows as a GL image the reference disagrees with.
struct GuardBand {
    double gx, gy, gz;
};

GuardBand guard_band(const Scene& scene) {
    double reach_px = 0.0; // how far outside the window a primitive's drawn shape may reach
    for (const auto& p : scene.primitives)
        reach_px = std::max(reach_px, 0.5 * (p.type == PrimitiveType::Line ? p.width : p.size));
    const double margin_px = reach_px + kMaxViewShiftPx + 2.0;
    // One whole window more on every side, plus the margin: clipped edges then end far outside
    // what any pixel sees, and the band stays small enough for float (its size in pixels times
    // 2^-24 is the rounding of a clipped vertex: under 1e-3 px even for 16384-pixel windows).
    return {3.0 + 2.0 * margin_px / scene.width, 3.0 + 2.0 * margin_px / scene.height, 3.0};
}

// The six half-spaces of the band as distances (>= 0 inside) of clip-space point c.
std::array<double, 6> band_distances(const glm::dvec4& c, const GuardBand& g) {
    return {g.gx * c.w + c.x, g.gx * c.w - c.x, g.gy * c.w + c.y,
            g.gy * c.w - c.y, g.gz * c.w + c.z, g.gz * c.w - c.z};
}

struct ClipVertex {
    glm::dvec3 v; // object space
    glm::dvec4 c; // clip space (mvp * v), kept in step with v
};

// Sutherland-Hodgman against the band. The cut points are interpolated in object space with the
// parameter found in clip space (clip coordinates are affine in object coordinates), so the
// cut keeps the original edge's line; `closed` is false for a line segment.
std::vector<ClipVertex> clip_to_band(std::vector<ClipVertex> poly, const GuardBand& g,
                                     const glm::dmat4& mvp, bool closed) {
    for (int plane = 0; plane < 6 && !poly.empty(); ++plane) {
        std::vector<ClipVertex> out;
        const std::size_t n = poly.size();
        const std::size_t edges = closed ? n : n - 1;
        auto dist = [&](const ClipVertex& q) { return band_distances(q.c, g)[plane]; };
        if (!closed && dist(poly[0]) >= 0) out.push_back(poly[0]);
        for (std::size_t i = 0; i < edges; ++i) {
            const ClipVertex& a = poly[i];
            const ClipVertex& b = poly[(i + 1) % n];
            const double da = dist(a), db = dist(b);
            if ((da >= 0) != (db >= 0)) {
                // From the inside end, so the cut point's rounding is relative to the kept part.
                const bool a_in = da >= 0;
                const ClipVertex& in = a_in ? a : b;
                const ClipVertex& outside = a_in ? b : a;
                const double din = a_in ? da : db, dout = a_in ? db : da;
                const double t = din / (din - dout);
                ClipVertex cut;
                cut.v = in.v + t * (outside.v - in.v);
                cut.c = mvp * glm::dvec4(cut.v, 1.0);
                out.push_back(cut);
            }
            if (db >= 0) out.push_back(b);
        }
        poly = std::move(out);
        if (!closed && poly.size() < 2) poly.clear();
    }
    return poly;
}

// The pieces to upload of a primitive whose vertices lie at `at` (the file's vertices, or where
// a moving primitive's are at the time drawn): triangles (3 vertices each), one segment or one
// point; nothing when it lies outside the band. A point is culled, never cut: its disc is drawn
// whole (the band's margin holds the widest disc) or not at all.
std::vector<glm::dvec3> clipped_pieces(PrimitiveType type, const std::vector<glm::dvec3>& at,
                                       const glm::dmat4& mvp, const GuardBand& g) {
    std::vector<ClipVertex> poly;
    for (const auto& v : at)
        poly.push_back({v, mvp * glm::dvec4(v, 1.0)});
    const bool inside = std::all_of(poly.begin(), poly.end(), [&](const ClipVertex& q) {
        const auto d = band_distances(q.c, g);
        return std::all_of(d.begin(), d.end(), [](double x) { return x >= 0; });
    });
    if (inside) return at; // the common case: the very vertices given
    std::vector<glm::dvec3> out;
    if (type == PrimitiveType::Point) return out;
    poly = clip_to_band(std::move(poly), g, mvp, type == PrimitiveType::Triangle);
    if (type == PrimitiveType::Line) {
        if (poly.size() == 2) out = {poly[0].v, poly[1].v};
        return out;
    }
    // A fan over the clipped polygon: its inner edges are shared exactly, so the fill rule
    // gives each sample on them to one triangle, as the unclipped triangle would have.
    for (std::size_t i = 1; i + 1 < poly.size(); ++i)
        out.insert(out.end(), {poly[0].v, poly[i].v, poly[i + 1].v});
    return out;
}

// The most vertices clipped_pieces() gives for one primitive: a triangle cut by the six planes
// is a convex polygon of at most 3 + 6 corners, a fan of 7 triangles.
int max_piece_vertices(PrimitiveType t) {
    return t == PrimitiveType::Triangle ? 21 : t == PrimitiveType::Line ? 2 : 1;
}

// How a primitive reaches the buffer.
enum class Upload {
    Never,    // outside the band at every time of the shutter
    Clipped,  // still: clipped once, its pieces uploaded once
    InShader, // translating and inside the band over the whole shutter: uploaded once as filed,
              // the shader adds t * translate (no clip could cut anything at any time)
    PerTime   // turning, or translating across the band's boundary: moved to the draw's time
              // in double and clipped there, as a still primitive, at each new time
};

// A translating primitive's clip coordinates are affine in t, so each of its band distances
// over the shutter lies between those at t = 0 and t = 1: both ends inside every plane means
// inside all the time (the band is convex), both ends beyond one plane means never visible. A
// turning one sweeps arcs, not segments: it is clipped at each time.
Upload how_uploaded(const Primitive& p, const glm::dmat4& mvp, const GuardBand& g) {
    if (!p.moves()) return Upload::Clipped;
    if (p.rotates()) return Upload::PerTime;
    std::array<bool, 6> all_out;
    all_out.fill(true);
    bool all_in = true;
    for (const auto& v : p.vertices)
        for (const glm::dvec3& at : {v, p.at_time(v, 1.0)}) {
            const auto d = band_distances(mvp * glm::dvec4(at, 1.0), g);
            for (int k = 0; k < 6; ++k) {
                all_out[k] = all_out[k] && d[k] < 0;
                all_in = all_in && d[k] >= 0;
            }
        }
    for (bool out : all_out)
        if (out) return Upload::Never;
    return all_in ? Upload::InShader : Upload::PerTime;
}

struct Box {
    glm::dvec3 lo{std::numeric_limits<double>::infinity()};
    glm::dvec3 hi{-std::numeric_limits<double>::infinity()};
    void add(const glm::dvec3& v) { lo = glm::min(lo, v), hi = glm::max(hi, v); }
    bool empty() const { return !(lo.x <= hi.x); }
    glm::dvec3 centre() const { return 0.5 * (lo + hi); }
};

// The vertex records of primitive p at `positions` relative to centre, with `motion` left for
// the shader's v + t * motion (zero unless uploaded InShader).
void append_vertices(std::vector<float>& data, const Primitive& p,
                     const std::vector<glm::dvec3>& positions, const glm::dvec3& motion,
                     const glm::dvec3& centre) {
    const float param = float(p.type == PrimitiveType::Line ? p.width : p.size);
    for (const auto& v : positions) {
        // In double: the big offsets cancel exactly here.
        const glm::dvec3 rel = v - centre;
        const float vertex[kFloatsPerVertex] = {float(rel.x),
                                                float(rel.y),
                                                float(rel.z),
                                                float(motion.x),
                                                float(motion.y),
                                                float(motion.z),
                                                float(p.color.r),
                                                float(p.color.g),
                                                float(p.color.b),
                                                float(p.color.a),
                                                param};
        data.insert(data.end(), vertex, vertex + kFloatsPerVertex);
    }
}

std::vector<glm::dvec3> positions_at(const Primitive& p, double t) {
    std::vector<glm::dvec3> at;
    at.reserve(p.vertices.size());
    for (const auto& v : p.vertices)
        at.push_back(p.at_time(v, t));
    return at;
}

Context& current_or_throw() {
    Context* c = Context::current();
    if (!c) throw Unavailable("SceneRenderer: no current GL context");
    return *c;
}

} // namespace

SceneRenderer::SceneRenderer(const Scene& scene) : SceneRenderer(current_or_throw(), scene) {}

SceneRenderer::SceneRenderer(Context& ctx, const Scene& scene, Shading shading)
    : ctx_(ctx), shading_(shading) {
    scene_ = scene;
    scene_.primitives.clear();
    const glm::dmat4 mvp = scene.projection.matrix() * scene.modelview;
    const GuardBand band = guard_band(scene);
    mvp_ = mvp;
    band_ = {band.gx, band.gy, band.gz};
    struct Kept {
        const Primitive* p;
        std::vector<glm::dvec3> vertices; // clipped pieces, or the file's (InShader)
        bool in_shader;
    };
    std::vector<Kept> kept; // uploaded once
    std::vector<int> order; // file order: >= 0 an index in kept, < 0 -(index in per_time_) - 1
    for (const auto& p : scene.primitives) {
        const int n = vertices_of(p.type);
        if (int(p.vertices.size()) != n)
            throw BadInput("scene '" + scene.name + "': a primitive has " +
                           std::to_string(p.vertices.size()) + " vertices, expected " +
                           std::to_string(n));
        switch (how_uploaded(p, mvp, band)) {
        case Upload::Never:
            break;
        case Upload::Clipped: {
            std::vector<glm::dvec3> part = clipped_pieces(p.type, p.vertices, mvp, band);
            if (part.empty()) break;
            order.push_back(int(kept.size()));
            kept.push_back({&p, std::move(part), false});
            break;
        }
        case Upload::InShader:
            order.push_back(int(kept.size()));
            kept.push_back({&p, p.vertices, true});
            break;
        case Upload::PerTime:
            order.push_back(-int(per_time_.size()) - 1);
            per_time_.push_back({p});
            break;
        }
    }

    // The centre of the box around what is drawn: still primitives' pieces, which after the
    // clip lie in or near the view whatever the coordinates of primitives outside it. Moving
    // ones count only when nothing is still (both ends of an InShader one, and a PerTime one's
    // pieces at t = 0 and 1: inside the band too); with nothing of either, the view's centre.
    Box still, moving;
    for (const Kept& k : kept)
        for (const auto& v : k.vertices) {
            (k.in_shader ? moving : still).add(v);
            if (k.in_shader) moving.add(k.p->at_time(v, 1.0));
        }
    if (still.empty())
        for (const PerTime& q : per_time_)
            for (double t : {0.0, 1.0})
                for (const auto& v :
                     clipped_pieces(q.primitive.type, positions_at(q.primitive, t), mvp, band))
                    moving.add(v);
    if (!still.empty()) {
        centre_ = still.centre();
    } else if (!moving.empty()) {
        centre_ = moving.centre();
    } else {
        const glm::dvec4 c = glm::inverse(mvp) * glm::dvec4(0.0, 0.0, 0.0, 1.0);
        const glm::dvec3 view = glm::dvec3(c) / c.w;
        if (std::isfinite(view.x) && std::isfinite(view.y) && std::isfinite(view.z)) centre_ = view;
    }

    std::vector<float> data;
    data.reserve(kept.size() * 3 * kFloatsPerVertex);
    order_.reserve(order.size());
    int per_time_capacity = 0; // vertices
    for (const int o : order) {
        const Primitive& p =
            o >= 0 ? *kept[std::size_t(o)].p : per_time_[std::size_t(-o - 1)].primitive;
        const LineCap caps = p.type == PrimitiveType::Line ? p.caps : LineCap::Butt;
        if (o < 0) {
            order_.push_back({p.type, caps, 0, 0, -o - 1});
            per_time_capacity += max_piece_vertices(p.type);
            continue;
        }
        const Kept& k = kept[std::size_t(o)];
        const int first = int(data.size() / kFloatsPerVertex);
        append_vertices(data, p, k.vertices, k.in_shader ? p.motion_translate : glm::dvec3(0.0),
                        centre_);
        order_.push_back({p.type, caps, first, int(k.vertices.size()), -1});
    }
    per_time_first_ = int(data.size() / kFloatsPerVertex);
    // The per-time region after the fixed vertices, filled by upload_per_time().
    data.resize(data.size() + std::size_t(per_time_capacity) * kFloatsPerVertex, 0.0f);
    build_runs();
    if (per_time_.empty()) order_ = {}; // the runs never change: nothing to rebuild them from

    const bool round_caps = std::any_of(runs_.begin(), runs_.end(), [](const Run& r) {
        return r.type == PrimitiveType::Line && r.caps == LineCap::Round;
    });
    ctx.make_current();
    per_sample_ = ctx.gl_at_least(4, 0);
    const std::string h = header(per_sample_);
    if (shading_ == Shading::Plain || shading_ == Shading::PlainBlended) {
        triangles_ = std::make_unique<Program>(
            ctx, ShaderSources{h + kVertexCommon + kTriangleVertex, "", h + kFlatFragment},
            kAttributes, 4);
        lines_ = std::make_unique<Program>(ctx,
                                           ShaderSources{h + kVertexCommon + kToGeometryVertex,
                                                         h + kLineGeometry, h + kFlatFragment},
                                           kAttributes, 4);
        points_ = std::make_unique<Program>(ctx,
                                            ShaderSources{h + kVertexCommon + kToGeometryVertex,
                                                          h + kPointGeometry, h + kDiscFragment},
                                            kAttributes, 4);
        if (round_caps)
            round_lines_ = std::make_unique<Program>(
                ctx,
                ShaderSources{h + kVertexCommon + kToGeometryVertex,
                              h + coverage::clip_near_far_glsl() + kRoundLineGeometry,
                              h + kRoundLineFragment},
                kAttributes, 4);
    } else {
        // Every type through its coverage geometry stage (all GLSL 3.30).
        using coverage::Shape;
        const std::string v = std::string(coverage::version()) + "#define SAMPLE\n" +
                              kVertexCommon + kToGeometryVertex;
        const coverage::Part part = shading_ == Shading::CoverageInterior ? coverage::Part::Interior
                                    : shading_ == Shading::CoverageBand   ? coverage::Part::Band
                                                                          : coverage::Part::Whole;
        auto make = [&](Shape shape) {
            const std::string& fragment = part == coverage::Part::Interior
                                              ? coverage::interior_fragment_shader()
                                              : coverage::fragment_shader(shape);
            return std::make_unique<Program>(
                ctx, ShaderSources{v, coverage::geometry_shader(shape, part), fragment},
                kAttributes, 4);
        };
        triangles_ = make(Shape::Triangles);
        lines_ = make(Shape::Lines);
        points_ = make(Shape::Points);
        if (round_caps) // the line stage's longer rectangle, the capsule's area per pixel
            round_lines_ = std::make_unique<Program>(
                ctx,
                ShaderSources{v, coverage::geometry_shader(Shape::Lines, part),
                              part == coverage::Part::Interior
                                  ? coverage::interior_fragment_shader()
                                  : coverage::round_capped_line_fragment_shader()},
                kAttributes, 4);
    }

    const Functions& gl = ctx.gl();
    gl.GenVertexArrays(1, &vao_);
    gl.GenBuffers(1, &vbo_);
    gl.BindVertexArray(vao_);
    gl.BindBuffer(GL_ARRAY_BUFFER, vbo_);
    gl.BufferData(GL_ARRAY_BUFFER, GLsizeiptr(data.size() * sizeof(float)), data.data(),
                  GL_STATIC_DRAW);
    const GLsizei stride = kFloatsPerVertex * sizeof(float);
    const int sizes[4] = {3, 3, 4, 1};
    std::size_t offset = 0;
    for (GLuint a = 0; a < 4; ++a) {
        gl.EnableVertexAttribArray(a);
        gl.VertexAttribPointer(a, sizes[a], GL_FLOAT, GL_FALSE, stride,
                               reinterpret_cast<const void*>(offset * sizeof(float)));
        offset += std::size_t(sizes[a]);
    }
    gl.BindVertexArray(0);
    gl.BindBuffer(GL_ARRAY_BUFFER, 0);
    ctx.check();
}

SceneRenderer::~SceneRenderer() {
    try {
        ctx_.make_current();
        if (vao_) ctx_.gl().DeleteVertexArrays(1, &vao_);
        if (vbo_) ctx_.gl().DeleteBuffers(1, &vbo_);
    } catch (...) {
    }
}

void SceneRenderer::draw(double time) {
    draw(scene_.projection.matrix(), time);
}

void SceneRenderer::draw(const glm::dmat4& projection, double time) {
    ctx_.make_current();
    const Functions& gl = ctx_.gl();
    // The centre translation is folded in while everything is still double; only then float.
    const glm::dmat4 mvp = projection * scene_.modelview * glm::translate(glm::dmat4(1.0), centre_);
    const glm::mat4 mvp_f(mvp);
    GLint viewport[4] = {0, 0, 0, 0};
    gl.GetIntegerv(GL_VIEWPORT, viewport);

    // Set what this draw needs and put it back afterwards, so callers' state survives.
    const GLboolean had_depth = gl.IsEnabled(GL_DEPTH_TEST);
    const GLboolean had_blend = gl.IsEnabled(GL_BLEND);
    GLint depth_func = GL_LESS, program = 0, vao = 0;
    gl.GetIntegerv(GL_DEPTH_FUNC, &depth_func);
    gl.GetIntegerv(GL_CURRENT_PROGRAM, &program);
    gl.GetIntegerv(GL_VERTEX_ARRAY_BINDING, &vao);
    const bool ranked = shading_ == Shading::CoverageInterior || shading_ == Shading::CoverageBand;
    if (ranked) {
        // depth state is the caller's
    } else if (scene_.depth_test) {
        gl.Enable(GL_DEPTH_TEST);
        gl.DepthFunc(GL_LESS);
    } else {
        gl.Disable(GL_DEPTH_TEST);
    }
    if (shading_ == Shading::Plain) gl.Disable(GL_BLEND);
    gl.BindVertexArray(vao_);
    upload_per_time(time);

    for (Program* p : {triangles_.get(), lines_.get(), points_.get(), round_lines_.get()}) {
        if (!p) continue;
        p->use();
        gl.UniformMatrix4fv(p->uniform("u_mvp"), 1, GL_FALSE, glm::value_ptr(mvp_f));
        gl.Uniform1f(p->uniform("u_time"), float(time));
        gl.Uniform2f(p->uniform("u_viewport"), float(viewport[2]), float(viewport[3]));
        gl.Uniform2f(p->uniform("u_viewport_origin"), float(viewport[0]), float(viewport[1]));
    }
    int total = 0; // primitives, as the geometry stages count them (ranks, coverage modes)
    for (const Run& run : runs_)
        total += run.count / vertices_of(run.type);
    Program* in_use = nullptr;
    int drawn = 0;
    for (const Run& run : runs_) {
        Program* p = run.type == PrimitiveType::Triangle ? triangles_.get()
                     : run.type == PrimitiveType::Line
                         ? (run.caps == LineCap::Round ? round_lines_.get() : lines_.get())
                         : points_.get();
        if (p != in_use) p->use(), in_use = p;
        // Square caps, and coverage shading's round caps, draw the longer rectangle (plain
        // shading's round-cap program has no such uniform: -1, ignored).
        if (run.type == PrimitiveType::Line)
            gl.Uniform1f(p->uniform("u_line_reach"), run.caps != LineCap::Butt ? 1.0f : 0.0f);
        if (ranked) {
            gl.Uniform1i(p->uniform("u_rank_base"), drawn);
            gl.Uniform1i(p->uniform("u_rank_total"), total);
        }
        gl.DrawArrays(mode_of(run.type), run.first, run.count);
        drawn += run.count / vertices_of(run.type);
    }

    gl.BindVertexArray(GLuint(vao));
    gl.UseProgram(GLuint(program));
    gl.DepthFunc(GLenum(depth_func));
    (had_depth ? gl.Enable : gl.Disable)(GL_DEPTH_TEST);
    (had_blend ? gl.Enable : gl.Disable)(GL_BLEND);
    ctx_.check();
}

void SceneRenderer::build_runs() {
    runs_.clear();
    for (const Entry& e : order_) {
        const int first = e.per_time < 0 ? e.first : per_time_[std::size_t(e.per_time)].first;
        const int count = e.per_time < 0 ? e.count : per_time_[std::size_t(e.per_time)].count;
        if (count == 0) continue; // clipped away at this time
        Run* last = runs_.empty() ? nullptr : &runs_.back();
        if (last && last->type == e.type && last->caps == e.caps &&
            last->first + last->count == first)
            last->count += count;
        else
            runs_.push_back({e.type, first, count, e.caps});
    }
}

void SceneRenderer::upload_per_time(double time) {
    if (per_time_.empty() || (per_time_uploaded_ && time == uploaded_time_)) return;
    const GuardBand band{band_.x, band_.y, band_.z};
    std::vector<float> data;
    for (PerTime& q : per_time_) {
        // Where the reference puts it at this time (Primitive::at_time, in double), then the
        // same clip as a still primitive's.
        const std::vector<glm::dvec3> pieces =
            clipped_pieces(q.primitive.type, positions_at(q.primitive, time), mvp_, band);
        q.first = per_time_first_ + int(data.size() / kFloatsPerVertex);
        q.count = int(pieces.size());
        append_vertices(data, q.primitive, pieces, glm::dvec3(0.0), centre_);
    }
    if (!data.empty()) {
        const Functions& gl = ctx_.gl();
        gl.BindBuffer(GL_ARRAY_BUFFER, vbo_);
        gl.BufferSubData(GL_ARRAY_BUFFER,
                         GLintptr(per_time_first_) * kFloatsPerVertex * sizeof(float),
                         GLsizeiptr(data.size() * sizeof(float)), data.data());
        gl.BindBuffer(GL_ARRAY_BUFFER, 0);
    }
    build_runs();
    uploaded_time_ = time;
    per_time_uploaded_ = true;
}

void SceneRenderer::clear(const Scene& scene) {
    ctx_.make_current();
    const Functions& gl = ctx_.gl();
    GLboolean depth_mask = GL_TRUE;
    gl.GetBooleanv(GL_DEPTH_WRITEMASK, &depth_mask);
    gl.DepthMask(GL_TRUE);
    gl.ClearColor(float(scene.background.r), float(scene.background.g), float(scene.background.b),
                  float(scene.background.a));
    gl.ClearDepth(1.0);
    gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    gl.DepthMask(depth_mask);
    ctx_.check();
}

} // namespace aa::gl
