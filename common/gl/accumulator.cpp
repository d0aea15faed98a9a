#include "gl/accumulator.h"

#include "core/errors.h"
#include "gl/backends.h"
#include "gl/context.h"
#include "gl/framebuffer.h"
#include "gl/fullscreen_pass.h"
#include "gl/functions.h"
#include "gl/shader.h"

#include <algorithm>
#include <cctype>
#include <map>
#include <stdexcept>
#include <tuple>
#include <vector>

namespace aa::gl {

namespace {

// The most memory the automatic batch gives its RGBA8 layers.
constexpr double kLayerBudget = 256.0 * 1024 * 1024;
// The largest batch whatever the units: keeps the integer sums' 16-bit lanes exact (below).
constexpr int kMaxBatch = 64;

// The add of `layers` passes into the old sum (image unit `layers`) when `with_sum`, else into
// 0 (the first batch after reset()). Each RGBA8 layer is read as one r32ui word, its bytes the
// pass's 8-bit values v exactly (no unorm conversion), and scale = fl(w / 255) comes from the
// CPU. Weights that differ: sum += v * scale term by term in pass order. Equal weights: the
// bytes are summed as integers in two 16-bit lanes of a uint (R|B and G|A; 255 * kMaxBatch <
// 2^16, so no lane carries) and added as one term. `precise` keeps the driver from fusing or
// reordering (accumulator.md has the error bounds). No barrier precedes the loads: layers and
// sums are written by rendering, which GL orders; only image stores are exempt.
std::string add_fragment(int layers, bool with_sum, bool integer) {
    const std::string n = std::to_string(layers);
    std::string s = "#version 420\n"
                    "layout(r32ui, binding = 0) restrict readonly uniform uimage2D u_layer[" +
                    n + "];\n";
    if (with_sum)
        s += "layout(rgba32f, binding = " + n + ") restrict readonly uniform image2D u_sum;\n";
    s += "uniform float u_scale[" + n +
         "];\n"
         "out vec4 frag_color;\n"
         "void main() {\n"
         "    ivec2 p = ivec2(gl_FragCoord.xy);\n";
    s += with_sum ? "    precise vec4 sum = imageLoad(u_sum, p);\n"
                  : "    precise vec4 sum = vec4(0.0);\n";
    auto word = [&](int k) { return "imageLoad(u_layer[" + std::to_string(k) + "], p).r"; };
    if (integer) {
        s += "    uint rb = 0u, ga = 0u;\n";
        for (int k = 0; k < layers; ++k)
            s += "    { uint t = " + word(k) +
                 "; rb += t & 0x00ff00ffu; ga += (t >> 8) & 0x00ff00ffu; }\n";
        s += "    uvec4 total = uvec4(rb & 0xffffu, ga & 0xffffu, rb >> 16, ga >> 16);\n"
             "    sum += vec4(total) * u_scale[0];\n";
    } else {
        for (int k = 0; k < layers; ++k)
            s += "    sum += vec4((uvec4(" + word(k) +
                 ") >> uvec4(0u, 8u, 16u, 24u)) & uvec4(0xffu)) * u_scale[" + std::to_string(k) +
                 "];\n";
    }
    s += "    frag_color = sum;\n}\n";
    return s;
}

// FloatBlend's add, GLSL 3.30 with GL 3.0 features only. The fragment writes one term and the
// blending unit adds it to the RGBA32F sum (GL_ONE, GL_ONE): sum' = fl(sum + term), a float add
// the shader compiler cannot fuse with the term's multiply, so no `precise` (GLSL 4.00) is
// needed for FloatFbo's roundings. Each RGBA8 layer is read with texelFetch as v / 255 and
// turned back into its byte v exactly: v / 255 is off by far less than half of 1/255.
//   `layers` > 0, equal weights: term = fl(S * scale), S the exact integer sum of the layers'
//     bytes (FloatFbo's integer batch).
//   `layers` == 0, one term of a batch whose weights differ: term = fl(v * scale) of the layer
//     on texture unit 0; one draw per pass, in pass order (FloatFbo's term-by-term sum).
std::string blend_fragment(int layers) {
    const bool integer = layers > 0;
    const std::string n = std::to_string(layers);
    std::string s = "#version 330\n";
    s += integer ? "uniform sampler2D u_layer[" + n + "];\n" : "uniform sampler2D u_layer;\n";
    s += "uniform float u_scale;\n"
         "out vec4 frag_color;\n"
         "uvec4 bytes(vec4 c) { return uvec4(c * 255.0 + 0.5); }\n"
         "void main() {\n"
         "    ivec2 p = ivec2(gl_FragCoord.xy);\n";
    if (integer) {
        s += "    uvec4 total = uvec4(0u);\n";
        for (int k = 0; k < layers; ++k)
            s += "    total += bytes(texelFetch(u_layer[" + std::to_string(k) + "], p, 0));\n";
    } else {
        s += "    uvec4 total = bytes(texelFetch(u_layer, p, 0));\n";
    }
    s += "    frag_color = vec4(total) * u_scale;\n}\n";
    return s;
}

// Sets what a full-screen add needs and puts the caller's state back afterwards (the sample
// loop and the scene renderer keep their own state across add()).
class SavedState {
  public:
    SavedState(const Functions& gl, PFNGLBLENDEQUATIONSEPARATEPROC blend_equation_separate)
        : gl_(gl), blend_equation_separate_(blend_equation_separate) {
        gl.GetIntegerv(GL_CURRENT_PROGRAM, &program_);
        gl.GetIntegerv(GL_VERTEX_ARRAY_BINDING, &vao_);
        gl.GetBooleanv(GL_COLOR_WRITEMASK, mask_);
        gl.GetIntegerv(GL_BLEND_SRC_RGB, &blend_func_[0]);
        gl.GetIntegerv(GL_BLEND_DST_RGB, &blend_func_[1]);
        gl.GetIntegerv(GL_BLEND_SRC_ALPHA, &blend_func_[2]);
        gl.GetIntegerv(GL_BLEND_DST_ALPHA, &blend_func_[3]);
        gl.GetIntegerv(GL_BLEND_EQUATION_RGB, &blend_equation_[0]);
        gl.GetIntegerv(GL_BLEND_EQUATION_ALPHA, &blend_equation_[1]);
        blend_ = gl.IsEnabled(GL_BLEND);
        depth_ = gl.IsEnabled(GL_DEPTH_TEST);
        scissor_ = gl.IsEnabled(GL_SCISSOR_TEST);
        stencil_ = gl.IsEnabled(GL_STENCIL_TEST);
        gl.Disable(GL_BLEND);
        gl.Disable(GL_DEPTH_TEST);
        gl.Disable(GL_SCISSOR_TEST);
        gl.Disable(GL_STENCIL_TEST);
        gl.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    }
    ~SavedState() {
        const Functions& gl = gl_;
        gl.BindVertexArray(GLuint(vao_));
        gl.UseProgram(GLuint(program_));
        gl.ColorMask(mask_[0], mask_[1], mask_[2], mask_[3]);
        gl.BlendFuncSeparate(GLenum(blend_func_[0]), GLenum(blend_func_[1]), GLenum(blend_func_[2]),
                             GLenum(blend_func_[3]));
        if (blend_equation_[0] == blend_equation_[1])
            gl.BlendEquation(GLenum(blend_equation_[0]));
        else if (blend_equation_separate_)
            blend_equation_separate_(GLenum(blend_equation_[0]), GLenum(blend_equation_[1]));
        auto set = [&](GLenum cap, GLboolean on) { on ? gl.Enable(cap) : gl.Disable(cap); };
        set(GL_BLEND, blend_);
        set(GL_DEPTH_TEST, depth_);
        set(GL_SCISSOR_TEST, scissor_);
        set(GL_STENCIL_TEST, stencil_);
    }
    SavedState(const SavedState&) = delete;
    SavedState& operator=(const SavedState&) = delete;

  private:
    const Functions& gl_;
    PFNGLBLENDEQUATIONSEPARATEPROC blend_equation_separate_;
    GLint program_ = 0, vao_ = 0;
    GLint blend_func_[4] = {GL_ONE, GL_ZERO, GL_ONE, GL_ZERO};
    GLint blend_equation_[2] = {GL_FUNC_ADD, GL_FUNC_ADD};
    GLboolean mask_[4] = {GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE};
    GLboolean blend_ = GL_FALSE, depth_ = GL_FALSE, scissor_ = GL_FALSE, stencil_ = GL_FALSE;
};

// "name[i]", the name GetUniformLocation takes for an array element (appended piecewise:
// GCC 12 warns falsely (-Wrestrict) about `"literal" + std::string` here).
std::string element(const char* name, int i) {
    std::string s = name;
    s += '[';
    s += std::to_string(i);
    s += ']';
    return s;
}

// A single-level texture of the given format (a texture without its mip levels would be
// incomplete, and an incomplete texture cannot be bound as an image).
GLuint make_texture(const Functions& gl, GLenum internal, GLenum type, int w, int h) {
    GLuint t = 0;
    gl.GenTextures(1, &t);
    gl.BindTexture(GL_TEXTURE_2D, t);
    gl.TexImage2D(GL_TEXTURE_2D, 0, GLint(internal), w, h, 0, GL_RGBA, type, nullptr);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, 0);
    gl.BindTexture(GL_TEXTURE_2D, 0);
    return t;
}

// GL 4.2 entry points the add needs, which the Functions table lacks (gl/backends.h).
struct ImageFunctions {
    PFNGLBINDIMAGETEXTUREPROC BindImageTexture = nullptr;
    PFNGLGETINTEGERI_VPROC GetIntegeri_v = nullptr;

    // Empty (ok() false) below GL 4.2 or when the backend lacks them.
    static ImageFunctions load(const Context& ctx) {
        ImageFunctions f;
        if (!ctx.gl_at_least(4, 2)) return f;
        f.BindImageTexture = reinterpret_cast<PFNGLBINDIMAGETEXTUREPROC>(
            detail::proc_address(ctx.backend(), "glBindImageTexture"));
        f.GetIntegeri_v = reinterpret_cast<PFNGLGETINTEGERI_VPROC>(
            detail::proc_address(ctx.backend(), "glGetIntegeri_v"));
        return f;
    }
    bool ok() const { return BindImageTexture && GetIntegeri_v; }
};

// The image units an add binds, saved and put back (the caller may use image units too).
class SavedImageUnits {
  public:
    SavedImageUnits(const ImageFunctions& f, int units) : f_(f) {
        for (int u = 0; u < units; ++u) {
            Binding b;
            f.GetIntegeri_v(GL_IMAGE_BINDING_NAME, GLuint(u), &b.name);
            f.GetIntegeri_v(GL_IMAGE_BINDING_LEVEL, GLuint(u), &b.level);
            f.GetIntegeri_v(GL_IMAGE_BINDING_LAYERED, GLuint(u), &b.layered);
            f.GetIntegeri_v(GL_IMAGE_BINDING_LAYER, GLuint(u), &b.layer);
            f.GetIntegeri_v(GL_IMAGE_BINDING_ACCESS, GLuint(u), &b.access);
            f.GetIntegeri_v(GL_IMAGE_BINDING_FORMAT, GLuint(u), &b.format);
            saved_.push_back(b);
        }
    }
    ~SavedImageUnits() {
        for (std::size_t u = 0; u < saved_.size(); ++u) {
            const Binding& b = saved_[u];
            f_.BindImageTexture(GLuint(u), GLuint(b.name), b.level, GLboolean(b.layered != 0),
                                b.layer, GLenum(b.access), GLenum(b.format));
        }
    }
    SavedImageUnits(const SavedImageUnits&) = delete;
    SavedImageUnits& operator=(const SavedImageUnits&) = delete;

  private:
    struct Binding {
        GLint name = 0, level = 0, layered = 0, layer = 0, access = GL_READ_ONLY, format = GL_R8;
    };
    const ImageFunctions& f_;
    std::vector<Binding> saved_;
};

// GL 2.0 / 3.0 entry points the float paths need beyond the Functions table (colour clamping,
// the blend equation put back).
struct ColourFunctions {
    PFNGLCLAMPCOLORPROC ClampColor = nullptr;
    PFNGLBLENDEQUATIONSEPARATEPROC BlendEquationSeparate = nullptr;
    // Whether GL_CLAMP_FRAGMENT_COLOR exists (ARB_color_buffer_float; compatibility profile).
    bool fragment_clamp = false;

    static ColourFunctions load(Context& ctx) {
        ColourFunctions f;
        f.ClampColor = reinterpret_cast<PFNGLCLAMPCOLORPROC>(
            detail::proc_address(ctx.backend(), "glClampColor"));
        f.BlendEquationSeparate = reinterpret_cast<PFNGLBLENDEQUATIONSEPARATEPROC>(
            detail::proc_address(ctx.backend(), "glBlendEquationSeparate"));
        GLint mask = 0;
        ctx.gl().GetIntegerv(GL_CONTEXT_PROFILE_MASK, &mask);
        f.fragment_clamp = (mask & GL_CONTEXT_CORE_PROFILE_BIT) == 0;
        return f;
    }
};

constexpr GLenum kClampFragmentColor = 0x891B; // GL_CLAMP_FRAGMENT_COLOR (compatibility only)

// One colour-clamp state (GL_CLAMP_READ_COLOR or GL_CLAMP_FRAGMENT_COLOR) turned off and put
// back. Their default, GL_FIXED_ONLY, already leaves float targets unclamped; a caller that set
// GL_TRUE would clamp the sums to [0, 1] and the negative terms to 0.
class ClampOff {
  public:
    ClampOff(const Functions& gl, PFNGLCLAMPCOLORPROC clamp, GLenum target)
        : clamp_(clamp), target_(target) {
        if (!clamp_) return;
        gl.GetIntegerv(target, &saved_);
        clamp_(target, GL_FALSE);
    }
    ~ClampOff() {
        if (clamp_) clamp_(target_, GLenum(saved_));
    }
    ClampOff(const ClampOff&) = delete;
    ClampOff& operator=(const ClampOff&) = delete;

  private:
    PFNGLCLAMPCOLORPROC clamp_;
    GLenum target_;
    GLint saved_ = GL_FIXED_ONLY;
};

// The 2D textures bound to units 0..units-1 and the active unit, saved and put back.
class SavedTextureUnits {
  public:
    SavedTextureUnits(const Functions& gl, int units) : gl_(gl) {
        gl.GetIntegerv(GL_ACTIVE_TEXTURE, &active_);
        for (int u = 0; u < units; ++u) {
            GLint t = 0;
            gl.ActiveTexture(GLenum(GL_TEXTURE0 + u));
            gl.GetIntegerv(GL_TEXTURE_BINDING_2D, &t);
            saved_.push_back(t);
        }
    }
    ~SavedTextureUnits() {
        for (std::size_t u = 0; u < saved_.size(); ++u) {
            gl_.ActiveTexture(GLenum(GL_TEXTURE0 + u));
            gl_.BindTexture(GL_TEXTURE_2D, GLuint(saved_[u]));
        }
        gl_.ActiveTexture(GLenum(active_));
    }
    SavedTextureUnits(const SavedTextureUnits&) = delete;
    SavedTextureUnits& operator=(const SavedTextureUnits&) = delete;

  private:
    const Functions& gl_;
    GLint active_ = GL_TEXTURE0;
    std::vector<GLint> saved_;
};

// The units the add's shader can read its layers from: FloatFbo, the fragment image units less
// one for the old sum; FloatBlend, the fragment texture units.
int reader_units(Context& ctx, AccumPath path) {
    const Functions& gl = ctx.gl();
    if (path == AccumPath::FloatBlend) {
        GLint textures = 0;
        gl.GetIntegerv(GL_MAX_TEXTURE_IMAGE_UNITS, &textures);
        return int(textures);
    }
    GLint fragment = 0, total = 0;
    gl.GetIntegerv(GL_MAX_FRAGMENT_IMAGE_UNIFORMS, &fragment);
    gl.GetIntegerv(GL_MAX_IMAGE_UNITS, &total);
    return std::min(fragment, total) - 1;
}

// A float path's K: the requested one within what the reader's units and kMaxBatch allow, and
// the automatic one also within kLayerBudget.
int choose_batch(Context& ctx, AccumPath path, int requested, int width, int height) {
    int batch = requested <= 0 ? kDefaultAccumBatch : requested;
    batch = std::max(1, std::min({batch, reader_units(ctx, path), kMaxBatch}));
    // A 4096^2 target gets 4 layers of 64 MiB, not 16: memory is fixed, but it should stay
    // modest.
    if (requested <= 0) {
        const double layer_bytes = 4.0 * width * height;
        batch = std::max(2, std::min(batch, int(kLayerBudget / layer_bytes)));
    }
    return batch;
}

} // namespace

// K RGBA8 layers sharing one depth/stencil buffer, the RGBA32F sum(s) and the add programs,
// compiled on first use. FloatFbo keeps two sums (ping-pong: each add reads one with imageLoad
// and writes the other); FloatBlend one, which the blending unit reads and writes.
struct Accumulator::Layers {
    struct AddProgram {
        std::unique_ptr<Program> program;
        std::vector<GLint> scale; // u_scale[k] locations
    };

    Context& ctx;
    int width, height, k;
    bool blend;           // FloatBlend, else FloatFbo
    ImageFunctions image; // FloatFbo only
    ColourFunctions colour_functions;
    FullscreenPass pass;
    std::vector<GLuint> layer_tex, layer_fbo;
    GLuint depth_rb = 0;
    GLuint sum_tex[2] = {0, 0}, sum_fbo[2] = {0, 0};
    // FloatFbo: (layers, with_sum, integer); FloatBlend: (blend_fragment's layers, false, false).
    std::map<std::tuple<int, bool, bool>, AddProgram> programs;
    std::vector<double> weights; // of the passes waiting in layers 0..size-1
    int current = 0;             // the sum that holds the passes added so far
    bool has_sum = false;        // false after reset(): the sum targets hold garbage

    Layers(Context& c, int w, int h, int batch, bool blend_path,
           const ImageFunctions& image_functions)
        : ctx(c), width(w), height(h), k(batch), blend(blend_path), image(image_functions),
          colour_functions(ColourFunctions::load(c)), pass(c) {
        const Functions& gl = ctx.gl();
        try {
            gl.GenRenderbuffers(1, &depth_rb);
            gl.BindRenderbuffer(GL_RENDERBUFFER, depth_rb);
            gl.RenderbufferStorageMultisample(GL_RENDERBUFFER, 0, GL_DEPTH24_STENCIL8, w, h);
            gl.BindRenderbuffer(GL_RENDERBUFFER, 0);
            for (int i = 0; i < k; ++i) {
                layer_tex.push_back(make_texture(gl, GL_RGBA8, GL_UNSIGNED_BYTE, w, h));
                layer_fbo.push_back(make_fbo(layer_tex.back(), true));
            }
            for (int i = 0; i < (blend ? 1 : 2); ++i) {
                sum_tex[i] = make_texture(gl, GL_RGBA32F, GL_FLOAT, w, h);
                sum_fbo[i] = make_fbo(sum_tex[i], false);
            }
            ctx.check();
        } catch (...) {
            release();
            throw;
        }
        weights.reserve(std::size_t(k));
    }
    ~Layers() { release(); }
    Layers(const Layers&) = delete;
    Layers& operator=(const Layers&) = delete;

    GLuint make_fbo(GLuint texture, bool with_depth) {
        const Functions& gl = ctx.gl();
        GLuint fbo = 0;
        gl.GenFramebuffers(1, &fbo);
        gl.BindFramebuffer(GL_FRAMEBUFFER, fbo);
        gl.FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, texture, 0);
        if (with_depth)
            gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER,
                                       depth_rb);
        const GLenum status = gl.CheckFramebufferStatus(GL_FRAMEBUFFER);
        gl.BindFramebuffer(GL_FRAMEBUFFER, ctx.default_framebuffer());
        if (status != GL_FRAMEBUFFER_COMPLETE) {
            gl.DeleteFramebuffers(1, &fbo);
            throw Unavailable("float accumulation: framebuffer incomplete (" +
                              framebuffer_status_name(status) + ")");
        }
        return fbo;
    }

    void release() noexcept {
        try {
            ctx.make_current();
        } catch (...) {
            return; // the context is gone, and its objects with it
        }
        const Functions& gl = ctx.gl();
        GLint bound = 0;
        gl.GetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &bound);
        bool ours = false;
        for (GLuint f : layer_fbo)
            ours = ours || GLint(f) == bound;
        for (GLuint f : sum_fbo)
            ours = ours || (f && GLint(f) == bound);
        if (ours) gl.BindFramebuffer(GL_FRAMEBUFFER, ctx.default_framebuffer());
        programs.clear();
        if (!layer_fbo.empty()) gl.DeleteFramebuffers(GLsizei(layer_fbo.size()), layer_fbo.data());
        if (!layer_tex.empty()) gl.DeleteTextures(GLsizei(layer_tex.size()), layer_tex.data());
        for (int i = 0; i < 2; ++i) {
            if (sum_fbo[i]) gl.DeleteFramebuffers(1, &sum_fbo[i]);
            if (sum_tex[i]) gl.DeleteTextures(1, &sum_tex[i]);
            sum_fbo[i] = sum_tex[i] = 0;
        }
        if (depth_rb) gl.DeleteRenderbuffers(1, &depth_rb);
        layer_fbo.clear();
        layer_tex.clear();
        depth_rb = 0;
    }

    // A frame of N passes uses at most four (full and remainder batch, with and without the
    // old sum); image units are set by the layout(binding) qualifiers.
    AddProgram& program(int layers, bool with_sum, bool integer) {
        auto& p = programs[{layers, with_sum, integer}];
        if (p.program) return p;
        p.program =
            std::make_unique<Program>(ctx, ShaderSources{FullscreenPass::vertex_shader(), "",
                                                         add_fragment(layers, with_sum, integer)});
        for (int i = 0; i < layers; ++i)
            p.scale.push_back(p.program->uniform(element("u_scale", i).c_str()));
        ctx.check();
        return p;
    }

    // FloatBlend's programs: blend_fragment(layers), its samplers on units 0..layers-1 (GLSL
    // 3.30 has no layout(binding)); scale[0] is u_scale's location.
    AddProgram& blend_program(int layers) {
        auto& p = programs[{layers, false, false}];
        if (p.program) return p;
        p.program = std::make_unique<Program>(
            ctx, ShaderSources{FullscreenPass::vertex_shader(), "", blend_fragment(layers)});
        if (layers > 0)
            for (int i = 0; i < layers; ++i)
                p.program->set(element("u_layer", i).c_str(), i);
        else
            p.program->set("u_layer", 0);
        p.scale.push_back(p.program->uniform("u_scale"));
        ctx.check();
        return p;
    }

    void begin_pass() {
        ctx.make_current();
        const int layer = std::min(int(weights.size()), k - 1);
        ctx.gl().BindFramebuffer(GL_FRAMEBUFFER, layer_fbo[std::size_t(layer)]);
        ctx.gl().Viewport(0, 0, width, height);
        ctx.check();
    }

    void add(double weight) {
        weights.push_back(weight);
        if (int(weights.size()) == k) flush();
    }

    // sum' = sum + the waiting layers' terms: FloatFbo in one full-screen pass, FloatBlend in
    // one (equal weights) or one per layer (weights that differ).
    void flush() {
        if (weights.empty()) return;
        ctx.make_current();
        const bool integer = std::all_of(weights.begin(), weights.end(),
                                         [&](double w) { return w == weights.front(); });
        if (blend)
            flush_blend(integer);
        else
            flush_image(integer);
        has_sum = true;
        weights.clear();
        ctx.check();
    }

    // glClampColor where GL_CLAMP_FRAGMENT_COLOR exists: compatibility contexts clamp fragment
    // colours where it says so, a float target's too when a caller set GL_TRUE.
    PFNGLCLAMPCOLORPROC fragment_clamp() const {
        return colour_functions.fragment_clamp ? colour_functions.ClampColor : nullptr;
    }

    void flush_image(bool integer) {
        const Functions& gl = ctx.gl();
        const int layers = int(weights.size());
        AddProgram& p = program(layers, has_sum, integer);
        {
            SavedState saved(gl, colour_functions.BlendEquationSeparate);
            const ClampOff no_clamp(gl, fragment_clamp(), kClampFragmentColor);
            SavedImageUnits saved_images(image, layers + (has_sum ? 1 : 0));
            const int target = has_sum ? 1 - current : current;
            gl.BindFramebuffer(GL_FRAMEBUFFER, sum_fbo[target]);
            gl.Viewport(0, 0, width, height);
            p.program->use();
            for (std::size_t i = 0; i < p.scale.size(); ++i) // fl(w / 255), rounded once
                if (p.scale[i] >= 0) gl.Uniform1f(p.scale[i], float(weights[i] / 255.0));
            for (int i = 0; i < layers; ++i)
                image.BindImageTexture(GLuint(i), layer_tex[std::size_t(i)], 0, GL_FALSE, 0,
                                       GL_READ_ONLY, GL_R32UI);
            if (has_sum)
                image.BindImageTexture(GLuint(layers), sum_tex[current], 0, GL_FALSE, 0,
                                       GL_READ_ONLY, GL_RGBA32F);
            pass.draw();
            current = target;
        }
    }

    // The sum's one target, blended GL_ONE + GL_ONE: each draw adds its term with one float
    // add, as FloatFbo's shader does. The first draw after reset() writes without blending
    // (FloatFbo's first add reads no sum either), so reset() clears nothing.
    void flush_blend(bool integer) {
        const Functions& gl = ctx.gl();
        const int layers = int(weights.size());
        SavedState saved(gl, colour_functions.BlendEquationSeparate);
        SavedTextureUnits saved_textures(gl, integer ? layers : 1);
        AddProgram& p = blend_program(integer ? layers : 0); // after `saved`: it may use()
        const ClampOff no_clamp(gl, fragment_clamp(), kClampFragmentColor);
        gl.BindFramebuffer(GL_FRAMEBUFFER, sum_fbo[0]);
        gl.Viewport(0, 0, width, height);
        gl.BlendFunc(GL_ONE, GL_ONE);
        gl.BlendEquation(GL_FUNC_ADD);
        p.program->use();
        auto blending = [&](bool on) { on ? gl.Enable(GL_BLEND) : gl.Disable(GL_BLEND); };
        if (integer) {
            gl.Uniform1f(p.scale[0], float(weights.front() / 255.0)); // fl(w / 255), once
            for (int i = 0; i < layers; ++i) {
                gl.ActiveTexture(GLenum(GL_TEXTURE0 + i));
                gl.BindTexture(GL_TEXTURE_2D, layer_tex[std::size_t(i)]);
            }
            blending(has_sum);
            pass.draw();
            return;
        }
        gl.ActiveTexture(GL_TEXTURE0);
        for (int i = 0; i < layers; ++i) { // in pass order: the sum's roundings are FloatFbo's
            gl.BindTexture(GL_TEXTURE_2D, layer_tex[std::size_t(i)]);
            gl.Uniform1f(p.scale[0], float(weights[std::size_t(i)] / 255.0));
            blending(has_sum || i > 0);
            pass.draw();
        }
    }

    Image result() {
        flush();
        if (!has_sum) return Image(width, height); // nothing added since reset(): exactly 0
        ctx.make_current();
        ctx.gl().BindFramebuffer(GL_READ_FRAMEBUFFER, sum_fbo[current]);
        // GL_CLAMP_READ_COLOR (GL 3.0) would clamp the read-back to [0, 1] if a caller set it.
        const ClampOff no_clamp(ctx.gl(), colour_functions.ClampColor, GL_CLAMP_READ_COLOR);
        return read_rgba(ctx, 0, 0, width, height, ColorFormat::RGBA32F);
    }

    void reset() {
        weights.clear();
        has_sum = false; // the first add overwrites the sum: nothing to clear
    }
};

const std::vector<std::string>& accum_path_names() {
    static const std::vector<std::string> names = {"legacy", "fbo", "fbo-blend", "auto"};
    return names;
}

AccumPath parse_accum_path(const std::string& name) {
    std::string n;
    for (char c : name)
        n += char(std::tolower(static_cast<unsigned char>(c)));
    if (n == "legacy") return AccumPath::Legacy;
    if (n == "fbo") return AccumPath::FloatFbo;
    if (n == "fbo-blend") return AccumPath::FloatBlend;
    if (n == "auto") return AccumPath::Auto;
    throw BadInput("--accum: unknown path '" + name +
                   "' (expected legacy, fbo, fbo-blend or auto)");
}

std::string to_string(AccumPath path) {
    switch (path) {
    case AccumPath::Legacy:
        return "legacy";
    case AccumPath::FloatFbo:
        return "fbo";
    case AccumPath::FloatBlend:
        return "fbo-blend";
    case AccumPath::Auto:
        break;
    }
    return "auto";
}

AccumPath resolve_accum_path(Context& ctx, AccumPath path, int width, int height) {
    if (path != AccumPath::Auto) return path;
    ctx.make_current();
    // The book's own buffer where the caller created the context with one (of the target's
    // size: it belongs to the window-system framebuffer).
    if (ctx.has_accum_buffer() && width == ctx.width() && height == ctx.height() &&
        ctx.gl().Accum && ctx.gl().ClearAccum)
        return AccumPath::Legacy;
    if (ImageFunctions::load(ctx).ok()) return AccumPath::FloatFbo;
    return AccumPath::FloatBlend;
}

Accumulator::Accumulator(Context& ctx, AccumPath path, int width, int height, AccumOptions options)
    : ctx_(ctx), path_(resolve_accum_path(ctx, path, width, height)), width_(width),
      height_(height) {
    ctx.make_current();
    if (path_ == AccumPath::Legacy) {
        if (ctx.backend() == Backend::EGL)
            throw Unavailable("egl has no accumulation buffer: use --accum auto");
        if (!ctx.has_accum_buffer())
            throw Unavailable("osmesa context has no accumulation buffer (create it with "
                              "ContextConfig::accum_buffer = true)");
        // The accumulation buffer belongs to the window-system framebuffer: same size.
        if (width != ctx.width() || height != ctx.height())
            throw Unavailable("legacy accumulation: " + std::to_string(width) + "x" +
                              std::to_string(height) + " differs from the context's " +
                              std::to_string(ctx.width()) + "x" + std::to_string(ctx.height()));
        if (!ctx.gl().Accum || !ctx.gl().ClearAccum)
            throw Unavailable("osmesa: glAccum is missing");
        reset();
        return;
    }
    const bool blend = path_ == AccumPath::FloatBlend;
    const ImageFunctions image = ImageFunctions::load(ctx);
    if (!blend && !image.ok())
        throw Unavailable("float accumulation reads its layers with imageLoad: it needs GL 4.2 "
                          "(this context has " +
                          ctx.gl_version() + "; --accum fbo-blend needs GL 3.0)");
    // Float colour attachments, texelFetch and unsigned integers in shaders: GL 3.0. (Every
    // context of this library has 3.3; the check keeps the path's stated need honest.)
    if (blend && !ctx.gl_at_least(3, 0))
        throw Unavailable("blended float accumulation needs GL 3.0 (this context has " +
                          ctx.gl_version() + ")");
    const int max_size = max_texture_size(ctx);
    if (width < 1 || height < 1 || width > max_size || height > max_size)
        throw Unavailable("accumulation target " + std::to_string(width) + "x" +
                          std::to_string(height) + ": each side must be 1.." +
                          std::to_string(max_size) + " (GL_MAX_TEXTURE_SIZE)");
    layers_ = std::make_unique<Layers>(
        ctx, width, height, choose_batch(ctx, path_, options.batch, width, height), blend, image);
    reset();
}

Accumulator::~Accumulator() = default;

int Accumulator::batch() const {
    return layers_ ? layers_->k : 1;
}

void Accumulator::reset() {
    passes_ = 0;
    if (layers_) {
        layers_->reset();
        return;
    }
    // A cleared buffer plus GL_ACCUM for every pass is the same arithmetic as GL_LOAD for the
    // first pass (0 + trunc(x) = trunc(x)) and needs no first-pass special case.
    ctx_.make_current();
    ctx_.bind_default_framebuffer();
    ctx_.gl().ClearAccum(0.f, 0.f, 0.f, 0.f);
    ctx_.gl().Clear(GL_ACCUM_BUFFER_BIT);
    ctx_.check();
}

void Accumulator::begin_pass() {
    if (layers_)
        layers_->begin_pass();
    else
        ctx_.bind_default_framebuffer();
}

void Accumulator::add(double weight) {
    ++passes_;
    if (layers_) {
        layers_->add(weight);
        return;
    }
    // glAccum reads the read buffer and needs read == draw framebuffer (the default one).
    ctx_.make_current();
    ctx_.bind_default_framebuffer();
    ctx_.gl().Accum(GL_ACCUM, float(weight));
    ctx_.check();
}

void Accumulator::load(double weight) {
    if (layers_) {
        // The pass lies in the layer after the waiting ones; dropping them would leave it
        // unread. Loading a frame's first pass (nothing waiting) is what the book does.
        if (!layers_->weights.empty())
            throw std::logic_error("Accumulator::load: passes are waiting (load the first pass)");
        reset();
        add(weight);
        return;
    }
    passes_ = 1;
    ctx_.make_current();
    ctx_.bind_default_framebuffer();
    ctx_.gl().Accum(GL_LOAD, float(weight));
    ctx_.check();
}

void Accumulator::flush() {
    if (layers_) layers_->flush();
}

Image Accumulator::result() {
    if (layers_) return layers_->result();
    ctx_.bind_default_framebuffer();
    ctx_.gl().Accum(GL_RETURN, 1.0f);
    ctx_.check();
    return read_rgba(ctx_, 0, 0, width_, height_, ColorFormat::RGBA8);
}

} // namespace aa::gl
