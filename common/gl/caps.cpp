#include "gl/caps.h"

#include "core/errors.h"
#include "gl/context.h"
#include "gl/framebuffer.h"
#include "gl/functions.h"
#include "gl/shader.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace aa::gl {

namespace {

// Probe targets are small: big enough for a slanted primitive with edges in many pixels.
constexpr int kProbeSize = 32;

const char* kProbeVertex = R"(#version 330
in vec2 a_position;
void main() { gl_Position = vec4(a_position, 0.0, 1.0); }
)";
const char* kProbeFragment = R"(#version 330
out vec4 frag_color;
void main() { frag_color = vec4(1.0); }
)";

// Draws white primitives given in window pixels of a size x size target.
class ProbeDrawer {
  public:
    explicit ProbeDrawer(Context& ctx) : ctx_(ctx) {
        const char* attributes[] = {"a_position"};
        program_ = std::make_unique<Program>(ctx, ShaderSources{kProbeVertex, "", kProbeFragment},
                                             attributes, 1);
        const Functions& gl = ctx.gl();
        gl.GenVertexArrays(1, &vao_);
        gl.GenBuffers(1, &vbo_);
        gl.BindVertexArray(vao_);
        gl.BindBuffer(GL_ARRAY_BUFFER, vbo_);
        gl.EnableVertexAttribArray(0);
        gl.VertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 0, nullptr);
        gl.BindVertexArray(0);
        ctx.check();
    }
    ~ProbeDrawer() {
        ctx_.gl().DeleteVertexArrays(1, &vao_);
        ctx_.gl().DeleteBuffers(1, &vbo_);
    }
    void draw(GLenum mode, const std::vector<glm::vec2>& pixels, int size) {
        const Functions& gl = ctx_.gl();
        std::vector<float> ndc;
        for (auto p : pixels)
            ndc.push_back(p.x / size * 2.f - 1.f), ndc.push_back(p.y / size * 2.f - 1.f);
        GLint program = 0;
        gl.GetIntegerv(GL_CURRENT_PROGRAM, &program);
        program_->use();
        gl.BindVertexArray(vao_);
        gl.BindBuffer(GL_ARRAY_BUFFER, vbo_);
        gl.BufferData(GL_ARRAY_BUFFER, GLsizeiptr(ndc.size() * sizeof(float)), ndc.data(),
                      GL_STREAM_DRAW);
        gl.DrawArrays(mode, 0, GLsizei(pixels.size()));
        gl.BindVertexArray(0);
        gl.BindBuffer(GL_ARRAY_BUFFER, 0);
        gl.UseProgram(GLuint(program));
        ctx_.check();
    }

  private:
    Context& ctx_;
    std::unique_ptr<Program> program_;
    GLuint vao_ = 0, vbo_ = 0;
};

// Sets a capability for the guard's lifetime and puts the old value back.
class EnableGuard {
  public:
    EnableGuard(const Functions& gl, GLenum cap, bool on) : gl_(gl), cap_(cap) {
        was_ = gl.IsEnabled(cap);
        on ? gl.Enable(cap) : gl.Disable(cap);
    }
    ~EnableGuard() { was_ ? gl_.Enable(cap_) : gl_.Disable(cap_); }
    EnableGuard(const EnableGuard&) = delete;
    EnableGuard& operator=(const EnableGuard&) = delete;

  private:
    const Functions& gl_;
    GLenum cap_;
    GLboolean was_ = GL_FALSE;
};

// Everything else the probe touches, saved at the start and restored at the end.
struct SavedState {
    explicit SavedState(const Functions& gl) : gl(gl) {
        gl.GetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &draw_fbo);
        gl.GetIntegerv(GL_READ_FRAMEBUFFER_BINDING, &read_fbo);
        gl.GetIntegerv(GL_VIEWPORT, viewport);
        gl.GetFloatv(GL_COLOR_CLEAR_VALUE, clear_color);
        gl.GetFloatv(GL_LINE_WIDTH, &line_width);
        gl.GetFloatv(GL_POINT_SIZE, &point_size);
        gl.GetIntegerv(GL_BLEND_SRC_RGB, &blend[0]);
        gl.GetIntegerv(GL_BLEND_DST_RGB, &blend[1]);
        gl.GetIntegerv(GL_BLEND_SRC_ALPHA, &blend[2]);
        gl.GetIntegerv(GL_BLEND_DST_ALPHA, &blend[3]);
        gl.GetIntegerv(GL_LINE_SMOOTH_HINT, &line_hint);
        gl.GetIntegerv(GL_POLYGON_SMOOTH_HINT, &polygon_hint);
        gl.GetIntegerv(GL_POINT_SMOOTH_HINT, &point_hint);
    }
    ~SavedState() {
        gl.BindFramebuffer(GL_DRAW_FRAMEBUFFER, GLuint(draw_fbo));
        gl.BindFramebuffer(GL_READ_FRAMEBUFFER, GLuint(read_fbo));
        gl.Viewport(viewport[0], viewport[1], viewport[2], viewport[3]);
        gl.ClearColor(clear_color[0], clear_color[1], clear_color[2], clear_color[3]);
        gl.LineWidth(line_width);
        gl.PointSize(point_size);
        gl.BlendFuncSeparate(GLenum(blend[0]), GLenum(blend[1]), GLenum(blend[2]),
                             GLenum(blend[3]));
        gl.Hint(GL_LINE_SMOOTH_HINT, GLenum(line_hint));
        gl.Hint(GL_POLYGON_SMOOTH_HINT, GLenum(polygon_hint));
        gl.Hint(GL_POINT_SMOOTH_HINT, GLenum(point_hint));
    }
    const Functions& gl;
    GLint draw_fbo = 0, read_fbo = 0, viewport[4] = {0, 0, 0, 0};
    GLfloat clear_color[4] = {0, 0, 0, 0}, line_width = 1, point_size = 1;
    GLint blend[4] = {GL_ONE, GL_ZERO, GL_ONE, GL_ZERO};
    GLint line_hint = GL_DONT_CARE, polygon_hint = GL_DONT_CARE, point_hint = GL_DONT_CARE;
};

// The enables the probe may touch: compared before and after to prove it left them alone.
const GLenum kWatchedCaps[] = {GL_POLYGON_SMOOTH, GL_LINE_SMOOTH, GL_POINT_SMOOTH, GL_BLEND,
                               GL_MULTISAMPLE,    GL_DEPTH_TEST,  GL_SCISSOR_TEST};

std::vector<bool> watched_state(const Functions& gl) {
    std::vector<bool> v;
    for (GLenum c : kWatchedCaps)
        v.push_back(gl.IsEnabled(c) == GL_TRUE);
    return v;
}

void count_coverage(const Image& img, CoverageProbe& out) {
    // Red only: the primitive is white. 8-bit targets: partial means 1..254 out of 255.
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) {
            const float v = img.at(x, y).r;
            if (v > 0.f) ++out.covered_pixels;
            if (v > 0.f && v < 1.f) ++out.partial_pixels;
        }
}

// The test primitives: slanted so that most edge pixels are cut at different fractions.
const std::vector<glm::vec2> kTriangle = {{3.3f, 2.1f}, {28.7f, 9.4f}, {11.2f, 29.6f}};
const std::vector<glm::vec2> kLine = {{3.2f, 4.7f}, {28.1f, 20.3f}};
const std::vector<glm::vec2> kPoint = {{16.3f, 15.7f}};

// Draws one primitive with `smooth_cap` enabled and SRC_ALPHA / ONE_MINUS_SRC_ALPHA blending
// over black, in a single-sampled RGBA8 FBO (smooth flags are ignored while multisampling).
CoverageProbe probe_smooth(Context& ctx, ProbeDrawer& drawer, GLenum smooth_cap, GLenum hint,
                           GLenum mode, const std::vector<glm::vec2>& prim) {
    const Functions& gl = ctx.gl();
    CoverageProbe out;
    Framebuffer fb(ctx, {.width = kProbeSize,
                         .height = kProbeSize,
                         .samples = 1,
                         .color = ColorFormat::RGBA8,
                         .depth = false});
    fb.bind();
    gl.ClearColor(0, 0, 0, 0);
    gl.Clear(GL_COLOR_BUFFER_BIT);
    {
        EnableGuard smooth(gl, smooth_cap, true);
        out.enable_accepted = ctx.take_error().empty();
        EnableGuard blend(gl, GL_BLEND, true);
        gl.BlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
        gl.Hint(hint, GL_NICEST);
        gl.LineWidth(1.5f);
        gl.PointSize(7.0f);
        drawer.draw(mode, prim, kProbeSize);
    }
    count_coverage(fb.read_rgba(), out);
    return out;
}

CoverageProbe probe_msaa(Context& ctx, ProbeDrawer& drawer, int samples) {
    CoverageProbe out;
    out.enable_accepted = ctx.gl().IsEnabled(GL_MULTISAMPLE) == GL_TRUE;
    if (samples < 2) return out;
    Framebuffer fb(ctx, {.width = kProbeSize,
                         .height = kProbeSize,
                         .samples = samples,
                         .color = ColorFormat::RGBA8,
                         .depth = false});
    fb.bind();
    ctx.gl().ClearColor(0, 0, 0, 0);
    ctx.gl().Clear(GL_COLOR_BUFFER_BIT);
    drawer.draw(GL_TRIANGLES, kTriangle, kProbeSize);
    count_coverage(fb.read_rgba(), out);
    return out;
}

void probe_accum(Context& ctx, Caps::Accum& out) {
    const Functions& gl = ctx.gl();
    ctx.bind_default_framebuffer();
    GLint bits[4] = {0, 0, 0, 0};
    gl.GetIntegerv(GL_ACCUM_RED_BITS, &bits[0]);
    gl.GetIntegerv(GL_ACCUM_GREEN_BITS, &bits[1]);
    gl.GetIntegerv(GL_ACCUM_BLUE_BITS, &bits[2]);
    gl.GetIntegerv(GL_ACCUM_ALPHA_BITS, &bits[3]);
    if (!ctx.take_error().empty()) bits[0] = bits[1] = bits[2] = bits[3] = 0;
    out.red_bits = bits[0], out.green_bits = bits[1], out.blue_bits = bits[2],
    out.alpha_bits = bits[3];
    out.present = bits[0] > 0;
    if (!gl.Accum) {
        out.error = "glAccum not found";
        return;
    }
    // A grey of 0.5 loaded and returned must come back as itself.
    gl.ClearColor(0.5f, 0.5f, 0.5f, 1.f);
    gl.Clear(GL_COLOR_BUFFER_BIT);
    gl.Accum(GL_LOAD, 1.0f);
    gl.Accum(GL_RETURN, 1.0f);
    out.error = ctx.take_error();
    if (!out.error.empty()) return;
    const float grey = read_rgba(ctx, 0, 0, 1, 1, ColorFormat::RGBA8).at(0, 0).r;
    out.works = std::abs(grey - 128.f / 255.f) <= 1.f / 255.f;
    // 0.75 + 0.75 of white: a 16-bit integer sum above 1.0 wraps in Mesa (returns 0), a
    // saturating implementation returns 1.
    gl.ClearColor(1.f, 1.f, 1.f, 1.f);
    gl.Clear(GL_COLOR_BUFFER_BIT);
    gl.Accum(GL_LOAD, 0.75f);
    gl.Accum(GL_ACCUM, 0.75f);
    gl.Accum(GL_RETURN, 1.0f);
    ctx.check();
    const float sum = read_rgba(ctx, 0, 0, 1, 1, ColorFormat::RGBA8).at(0, 0).r;
    out.overflow = sum == 1.f ? "saturates" : sum < 0.75f ? "wraps" : "other";
}

std::string cpuinfo_field(const std::string& key) {
    std::ifstream in("/proc/cpuinfo");
    std::string line;
    while (std::getline(in, line)) {
        if (line.compare(0, key.size(), key) != 0) continue;
        auto colon = line.find(':');
        if (colon == std::string::npos) continue;
        std::string v = line.substr(colon + 1);
        v.erase(0, v.find_first_not_of(" \t"));
        return v;
    }
    return "unknown";
}

} // namespace

std::string cpu_vendor() {
    return cpuinfo_field("vendor_id");
}
std::string cpu_model() {
    return cpuinfo_field("model name");
}

std::string FillRule::name() const {
    if (bottom_edge_inside == top_edge_inside || left_edge_inside == right_edge_inside)
        return "inconsistent";
    return std::string(top_edge_inside ? "top" : "bottom") + "-" +
           (left_edge_inside ? "left" : "right");
}

namespace {

// The n x n corner of `target` a fill-rule or snapping probe draws into, bound with everything
// that could change a pixel (blending, depth, scissor) off, and put back afterwards. The
// default framebuffer gives at most kProbeSize pixels a side of its lower-left corner.
class ProbeTarget {
  public:
    ProbeTarget(Context& ctx, DrawTarget target)
        : ctx_(ctx), gl_(ctx.gl()), saved_(gl_), no_blend_(gl_, GL_BLEND, false),
          no_depth_(gl_, GL_DEPTH_TEST, false), no_scissor_(gl_, GL_SCISSOR_TEST, false),
          drawer_(ctx) {
        size_ = std::min({kProbeSize, ctx.width(), ctx.height()});
        if (target == DrawTarget::DefaultFramebuffer && size_ >= 3) {
            ctx.bind_default_framebuffer();
        } else {
            fell_back_ = target == DrawTarget::DefaultFramebuffer;
            size_ = kProbeSize;
            fb_ = std::make_unique<Framebuffer>(ctx, FramebufferConfig{.width = kProbeSize,
                                                                       .height = kProbeSize,
                                                                       .samples = 1,
                                                                       .color = ColorFormat::RGBA8,
                                                                       .depth = false});
            fb_->bind();
        }
        gl_.Viewport(0, 0, size_, size_);
    }
    int size() const { return size_; }
    bool fell_back_to_fbo() const { return fell_back_; }
    // Whether pixel (x, y) is lit after drawing `triangles` (window pixels) alone.
    bool covered(const std::vector<glm::vec2>& triangles, int x, int y) {
        gl_.ClearColor(0, 0, 0, 0);
        gl_.Clear(GL_COLOR_BUFFER_BIT);
        drawer_.draw(GL_TRIANGLES, triangles, size_);
        return read_rgba(ctx_, x, y, 1, 1, ColorFormat::RGBA8).at(0, 0).r > 0.5f;
    }

  private:
    Context& ctx_;
    const Functions& gl_;
    SavedState saved_;
    EnableGuard no_blend_, no_depth_, no_scissor_;
    ProbeDrawer drawer_;
    std::unique_ptr<Framebuffer> fb_;
    int size_ = kProbeSize;
    bool fell_back_ = false;
};

} // namespace

FillRule probe_fill_rule(Context& ctx, DrawTarget target) {
    ctx.make_current();
    ProbeTarget probe(ctx, target);
    // Vertices on the centres of pixels lo and hi (lo + 2 <= hi; pixel (i, j) has its centre at
    // (i+.5, j+.5), window coordinates, y up): row lo and column lo centres lie ON the
    // lower-left triangle's bottom and left edges, row hi and column hi centres on the
    // upper-right one's top and right edges. The test pixel mid along each edge lies strictly
    // inside the other two edges (lo < mid < hi and the centres' x + y below the hypotenuse's).
    const int n = probe.size(), lo = (n - 3) / 4, hi = n - 1 - lo, mid = (lo + hi) / 2;
    const float a = float(lo) + 0.5f, b = float(hi) + 0.5f;
    const std::vector<glm::vec2> lower_left = {{a, a}, {b, a}, {a, b}};
    const std::vector<glm::vec2> upper_right = {{b, a}, {b, b}, {a, b}};
    FillRule r;
    r.bottom_edge_inside = probe.covered(lower_left, mid, lo);
    r.left_edge_inside = probe.covered(lower_left, lo, mid);
    r.top_edge_inside = probe.covered(upper_right, mid, hi);
    r.right_edge_inside = probe.covered(upper_right, hi, mid);
    r.fell_back_to_fbo = probe.fell_back_to_fbo();
    ctx.check();
    return r;
}

int probe_snap_bits(Context& ctx, DrawTarget target, const FillRule& rule) {
    if (!rule.consistent()) return -1;
    ctx.make_current();
    ProbeTarget probe(ctx, target);
    // A rectangle over the whole height whose owning vertical edge (left: it starts at the
    // edge and reaches the right border; right: it ends there) lies eps right (left edge) or
    // left (right edge) of the centre of pixel (col, row), i.e. just OUTSIDE that centre.
    // Snapping to 1/2^b moves the edge onto the centre when eps < 2^-b / 2, which with
    // eps = 0.75 / 2^k is k >= b + 1 (never a tie: 0.75 is no power of two). The inner
    // diagonal stays far from the test centre (it lies mid-height, the diagonal mid-width).
    const int n = probe.size(), row = n / 2;
    const bool left = rule.left_edge_inside;
    const int col = left ? n / 4 : n - 1 - n / 4;
    const float centre = float(col) + 0.5f, far = left ? float(n) : 0.0f, top = float(n);
    int first_snapped = 0;
    for (int k = 1; k <= kMaxSnapProbeBits; ++k) {
        const float eps = std::ldexp(0.75f, -k);
        const float edge = left ? centre + eps : centre - eps;
        const std::vector<glm::vec2> rect = {{edge, 0}, {far, 0},   {far, top},
                                             {edge, 0}, {far, top}, {edge, top}};
        const bool covered = probe.covered(rect, col, row);
        if (covered && first_snapped == 0) first_snapped = k;
        if (!covered && first_snapped != 0) return -1; // snapped at a coarser k, not here
    }
    ctx.check();
    if (first_snapped == 0) return 0;
    if (first_snapped == 1) return -1; // moved 3/8 px: no snapping grid does that
    return first_snapped - 1;
}

Caps probe_caps(Context& ctx) {
    ctx.make_current();
    const Functions& gl = ctx.gl();
    Caps c;
    c.backend = to_string(ctx.backend());
    c.device = ctx.device_name();
    c.device_notes = ctx.device_notes();
    c.renderer = ctx.renderer();
    c.version = ctx.gl_version();
    c.vendor = ctx.vendor();
    c.glsl_version = ctx.glsl_version();
    c.cpu_vendor = cpu_vendor();
    c.cpu_model = cpu_model();
    c.debug_output = ctx.has_debug_output();

    const std::vector<bool> before = watched_state(gl);
    {
        SavedState saved(gl);
        c.max_samples = max_samples(ctx);
        c.max_renderbuffer_size = max_renderbuffer_size(ctx);
        c.max_texture_size = max_texture_size(ctx);
        gl.GetIntegerv(GL_SUBPIXEL_BITS, &c.subpixel_bits);
        c.multisample_enabled = gl.IsEnabled(GL_MULTISAMPLE) == GL_TRUE;
        ctx.check();

        for (int n = 1; n <= c.max_samples; ++n) {
            try {
                Framebuffer fb(ctx, {.width = 8,
                                     .height = 8,
                                     .samples = n,
                                     .color = ColorFormat::RGBA8,
                                     .depth = false});
                c.sample_counts.push_back({n, fb.samples(), sample_positions(fb)});
            } catch (const Unavailable&) { // this count is refused: not listed
            }
        }
        probe_accum(ctx, c.accum);

        EnableGuard no_depth(gl, GL_DEPTH_TEST, false);
        EnableGuard no_scissor(gl, GL_SCISSOR_TEST, false);
        // MSAA first, in a clean context.
        {
            ProbeDrawer drawer(ctx);
            c.msaa = probe_msaa(ctx, drawer, c.max_samples);
        }
        // Each smooth probe gets its own program. Mesa 22.3 llvmpipe: after a GL_LINES or
        // GL_POINTS draw with line/point smoothing, multisampled draws with THE SAME program
        // stay aliased (even with the flag disabled again) until that program draws once into
        // a single-sampled target. Measured here as a driver fact, then repaired.
        {
            ProbeDrawer drawer(ctx);
            c.polygon_smooth = probe_smooth(ctx, drawer, GL_POLYGON_SMOOTH, GL_POLYGON_SMOOTH_HINT,
                                            GL_TRIANGLES, kTriangle);
        }
        {
            ProbeDrawer drawer(ctx);
            c.line_smooth =
                probe_smooth(ctx, drawer, GL_LINE_SMOOTH, GL_LINE_SMOOTH_HINT, GL_LINES, kLine);
            if (c.max_samples >= 2) {
                const CoverageProbe same = probe_msaa(ctx, drawer, c.max_samples);
                c.msaa_dies_after_smooth_line = c.msaa.fractional() && !same.fractional();
            }
        }
        {
            ProbeDrawer drawer(ctx);
            c.point_smooth =
                probe_smooth(ctx, drawer, GL_POINT_SMOOTH, GL_POINT_SMOOTH_HINT, GL_POINTS, kPoint);
        }
        // A fresh program after all the smooth probes must multisample as in a clean context.
        {
            ProbeDrawer drawer(ctx);
            c.msaa_after_smooth = probe_msaa(ctx, drawer, c.max_samples);
        }
    }
    c.fill_rule_fbo = probe_fill_rule(ctx, DrawTarget::Fbo);
    c.fill_rule_default = probe_fill_rule(ctx, DrawTarget::DefaultFramebuffer);
    c.snap_bits_fbo = probe_snap_bits(ctx, DrawTarget::Fbo, c.fill_rule_fbo);
    c.snap_bits_default = probe_snap_bits(ctx, DrawTarget::DefaultFramebuffer, c.fill_rule_default);
    c.state_restored = watched_state(gl) == before;
    ctx.check();
    return c;
}

nlohmann::json to_json(const Caps& c) {
    using nlohmann::json;
    auto coverage = [](const CoverageProbe& p) {
        return json{{"enable_accepted", p.enable_accepted},
                    {"covered_pixels", p.covered_pixels},
                    {"partial_pixels", p.partial_pixels},
                    {"fractional", p.fractional()}};
    };
    auto fill = [](const FillRule& r) {
        return json{{"rule", r.name()},
                    {"bottom_edge_inside", r.bottom_edge_inside},
                    {"top_edge_inside", r.top_edge_inside},
                    {"left_edge_inside", r.left_edge_inside},
                    {"right_edge_inside", r.right_edge_inside},
                    {"fell_back_to_fbo", r.fell_back_to_fbo}};
    };
    json counts = json::array();
    for (const auto& s : c.sample_counts) {
        json pos = json::array();
        for (auto p : s.positions)
            pos.push_back({p.x, p.y});
        counts.push_back({{"requested", s.requested}, {"actual", s.actual}, {"positions", pos}});
    }
    return json{
        {"backend", c.backend},
        {"device", c.device},
        {"device_notes", c.device_notes},
        {"renderer", c.renderer},
        {"version", c.version},
        {"vendor", c.vendor},
        {"glsl_version", c.glsl_version},
        {"cpu_vendor", c.cpu_vendor},
        {"cpu_model", c.cpu_model},
        {"debug_output", c.debug_output},
        {"max_samples", c.max_samples},
        {"subpixel_bits", c.subpixel_bits},
        {"snap_bits_fbo", c.snap_bits_fbo},
        {"snap_bits_default_framebuffer", c.snap_bits_default},
        {"max_renderbuffer_size", c.max_renderbuffer_size},
        {"max_texture_size", c.max_texture_size},
        {"multisample_enabled", c.multisample_enabled},
        {"sample_counts", counts},
        {"accum",
         {{"present", c.accum.present},
          {"bits", {c.accum.red_bits, c.accum.green_bits, c.accum.blue_bits, c.accum.alpha_bits}},
          {"error", c.accum.error},
          {"works", c.accum.works},
          {"overflow", c.accum.overflow}}},
        {"polygon_smooth", coverage(c.polygon_smooth)},
        {"line_smooth", coverage(c.line_smooth)},
        {"point_smooth", coverage(c.point_smooth)},
        {"msaa", coverage(c.msaa)},
        {"msaa_after_smooth", coverage(c.msaa_after_smooth)},
        {"msaa_dies_after_smooth_line_same_program", c.msaa_dies_after_smooth_line},
        {"fill_rule_fbo", fill(c.fill_rule_fbo)},
        {"fill_rule_default_framebuffer", fill(c.fill_rule_default)},
        {"state_restored", c.state_restored},
    };
}

std::string to_text(const Caps& c) {
    std::ostringstream s;
    auto yes = [](bool b) { return b ? "yes" : "no"; };
    auto snap = [](int bits) {
        return bits < 0    ? std::string("no model")
               : bits == 0 ? std::string("unsnapped")
                           : std::to_string(bits) + " bits";
    };
    auto coverage = [&](const char* name, const CoverageProbe& p) {
        s << name << (p.fractional() ? "REALLY fractional" : "NOT fractional") << " ("
          << p.partial_pixels << " partial of " << p.covered_pixels << " covered pixels"
          << (p.enable_accepted ? "" : ", enable raised an error") << ")\n";
    };
    s << "backend:            " << c.backend << " (" << c.device << ")\n"
      << (c.device_notes.empty() ? "" : "passed over:        " + c.device_notes + "\n")
      << "renderer:           " << c.renderer << "\n"
      << "version:            " << c.version << " (GLSL " << c.glsl_version << ")\n"
      << "vendor:             " << c.vendor << "\n"
      << "cpu:                " << c.cpu_vendor << " / " << c.cpu_model << "\n"
      << "debug output:       " << yes(c.debug_output) << "\n"
      << "GL_MAX_SAMPLES:     " << c.max_samples << "\n"
      << "GL_SUBPIXEL_BITS:   " << c.subpixel_bits << " (drawn: " << snap(c.snap_bits_fbo)
      << " in an FBO, " << snap(c.snap_bits_default) << " in the default framebuffer)\n"
      << "max renderbuffer:   " << c.max_renderbuffer_size << ", max texture " << c.max_texture_size
      << "\n"
      << "GL_MULTISAMPLE on:  " << yes(c.multisample_enabled) << "\n";
    for (const auto& sc : c.sample_counts) {
        s << "samples " << sc.requested << " -> " << sc.actual << ":";
        for (auto p : sc.positions)
            s << " (" << p.x << ", " << p.y << ")";
        s << "\n";
    }
    s << "accumulation:       ";
    if (c.accum.present)
        s << c.accum.red_bits << "/" << c.accum.green_bits << "/" << c.accum.blue_bits << "/"
          << c.accum.alpha_bits << " bits, glAccum " << (c.accum.works ? "works" : "FAILS")
          << ", sums above 1 " << c.accum.overflow << "\n";
    else
        s << "none (glAccum: " << (c.accum.error.empty() ? "no error" : c.accum.error) << ")\n";
    coverage("GL_POLYGON_SMOOTH:  ", c.polygon_smooth);
    coverage("GL_LINE_SMOOTH:     ", c.line_smooth);
    coverage("GL_POINT_SMOOTH:    ", c.point_smooth);
    coverage("MSAA FBO:           ", c.msaa);
    coverage("MSAA after smooth:  ", c.msaa_after_smooth);
    s << "driver bug: MSAA with a program last used for smooth lines is aliased: "
      << yes(c.msaa_dies_after_smooth_line) << "\n";
    s << "fill rule (FBO):    " << c.fill_rule_fbo.name() << " (GL window coordinates, y up)\n"
      << "fill rule (default):"
      << " " << c.fill_rule_default.name()
      << (c.fill_rule_default.fell_back_to_fbo ? " (window too small: measured in an FBO)" : "")
      << "\n"
      << "state restored:     " << yes(c.state_restored) << "\n";
    return s.str();
}

} // namespace aa::gl
