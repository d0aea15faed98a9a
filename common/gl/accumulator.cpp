#include "gl/accumulator.h"

#include "core/errors.h"
#include "gl/backends.h"
#include "gl/context.h"
#include "gl/framebuffer.h"
#include "gl/functions.h"
#include "gl/shader.h"

#include <algorithm>
#include <cctype>
#include <map>
#include <optional>
#include <tuple>
#include <utility>
#include <vector>

namespace aa::gl {

namespace {

// The most memory the automatic batch gives its RGBA8 layers.
constexpr double kLayerBudget = 256.0 * 1024 * 1024;
// The largest batch whatever the units: keeps the integer sums' 16-bit lanes exact (below).
constexpr int kMaxBatch = 64;

// A full-screen triangle from gl_VertexID: no vertex buffer needed.
const char* kFullScreenVertex = R"(#version 330
void main() {
    vec2 p = vec2(gl_VertexID == 1 ? 3.0 : -1.0, gl_VertexID == 2 ? 3.0 : -1.0);
    gl_Position = vec4(p, 0.0, 1.0);
}
)";

// Recovers the pass's 8-bit integer v exactly (the unorm-to-float conversion is within far
// less than half a step of v / 255, so round() gives v whatever the driver's conversion), then
// multiplies by scale = fl(w / 255) computed in double on the CPU: one correctly rounded float
// multiply (GLSL requires it), and the blend adds it to the float32 sum with one more rounding.
const char* kAddFragment = R"(#version 330
uniform sampler2D u_pass;
uniform float u_scale;
out vec4 frag_color;
void main() {
    vec4 v = round(texelFetch(u_pass, ivec2(gl_FragCoord.xy), 0) * 255.0);
    frag_color = v * u_scale;
}
)";

// The batched add of `layers` passes (accumulator.h), added to the old sum (texture or image
// unit `layers`) when `with_sum`, else to 0 (the first batch after reset()).
//   per-term (weights differ): each term is the unbatched shader's fl(v * scale), added one at
//     a time in pass order: bit-identical to one blended add per pass.
//   integer (all weights of the batch equal): S = the exact integer sum of the batch's v, then
//     ONE term fl(S * scale). S <= 255 * layers is exact in float, so the batch costs one
//     multiply and one add rounding instead of `layers` of each: within float rounding of the
//     per-term sum, and the per-layer work is two integer adds instead of four float
//     multiplies and four adds.
// `precise` (GLSL 4.00) forbids fusing the multiply and add into an fma or reordering the sum;
// GLSL 3.30 has no such qualifier, so there the driver's contraction rules decide (llvmpipe
// does not fuse: the exactness tests in test_gl_accum.cpp check it).
//
// The image reader views each RGBA8 layer as r32ui (compatible by size, so the bits are the
// texel's bytes, R in the low byte) and splits the word into the integers v; the integer form
// adds the words' R|B and G|A byte pairs as two 16-bit lanes of a uint (255 * kMaxBatch <
// 2^16, so a lane never carries into the next). No
// barrier is needed before the loads: the layers and sums are written by rendering, not by
// image stores, and only shader stores are exempt from GL's ordinary command ordering.
std::string batch_fragment(int layers, bool with_sum, bool integer, AccumReader reader,
                           bool have_precise) {
    const bool image = reader == AccumReader::ImageLoad;
    const std::string n = std::to_string(layers);
    std::string s = image          ? "#version 420\n#define PRECISE precise\n"
                    : have_precise ? "#version 400\n#define PRECISE precise\n"
                                   : "#version 330\n#define PRECISE\n";
    if (image) {
        s += "layout(r32ui, binding = 0) restrict readonly uniform uimage2D u_layer[" + n + "];\n";
        if (with_sum)
            s += "layout(rgba32f, binding = " + n + ") restrict readonly uniform image2D u_sum;\n";
    } else {
        s += "uniform sampler2D u_layer[" + n + "];\n";
        if (with_sum) s += "uniform sampler2D u_sum;\n";
    }
    s += "uniform float u_scale[" + n +
         "];\n"
         "out vec4 frag_color;\n"
         "void main() {\n"
         "    ivec2 p = ivec2(gl_FragCoord.xy);\n";
    if (!with_sum)
        s += "    PRECISE vec4 sum = vec4(0.0);\n";
    else
        s += image ? "    PRECISE vec4 sum = imageLoad(u_sum, p);\n"
                   : "    PRECISE vec4 sum = texelFetch(u_sum, p, 0);\n";
    // Constant indices only: GLSL 3.30 allows no other into sampler arrays.
    auto word = [&](int k) { return "imageLoad(u_layer[" + std::to_string(k) + "], p).r"; };
    auto bytes = [&](int k) {
        return "round(texelFetch(u_layer[" + std::to_string(k) + "], p, 0) * 255.0)";
    };
    if (integer && image) {
        s += "    uint rb = 0u, ga = 0u;\n";
        for (int k = 0; k < layers; ++k)
            s += "    { uint t = " + word(k) +
                 "; rb += t & 0x00ff00ffu; ga += (t >> 8) & 0x00ff00ffu; }\n";
        s += "    uvec4 total = uvec4(rb & 0xffffu, ga & 0xffffu, rb >> 16, ga >> 16);\n"
             "    sum += vec4(total) * u_scale[0];\n";
    } else if (integer) {
        s += "    vec4 total = vec4(0.0);\n"; // sums of integers < 2^24: exact in float
        for (int k = 0; k < layers; ++k)
            s += "    total += " + bytes(k) + ";\n";
        s += "    sum += total * u_scale[0];\n";
    } else {
        for (int k = 0; k < layers; ++k) {
            const std::string v =
                image ? "vec4((uvec4(" + word(k) + ") >> uvec4(0u, 8u, 16u, 24u)) & uvec4(0xffu))"
                      : bytes(k);
            s += "    sum += " + v + " * u_scale[" + std::to_string(k) + "];\n";
        }
    }
    s += "    frag_color = sum;\n}\n";
    return s;
}

// Sets what a full-screen add needs and puts the caller's state back afterwards (the sample
// loop and the scene renderer keep their own state across add()).
class SavedState {
  public:
    SavedState(const Functions& gl, int texture_units) : gl_(gl), units_(texture_units) {
        gl.GetIntegerv(GL_CURRENT_PROGRAM, &program_);
        gl.GetIntegerv(GL_VERTEX_ARRAY_BINDING, &vao_);
        gl.GetIntegerv(GL_ACTIVE_TEXTURE, &active_);
        gl.GetIntegerv(GL_BLEND_SRC_RGB, &src_);
        gl.GetIntegerv(GL_BLEND_DST_RGB, &dst_);
        gl.GetIntegerv(GL_BLEND_SRC_ALPHA, &src_a_);
        gl.GetIntegerv(GL_BLEND_DST_ALPHA, &dst_a_);
        gl.GetIntegerv(GL_BLEND_EQUATION_RGB, &equation_);
        gl.GetBooleanv(GL_COLOR_WRITEMASK, mask_);
        blend_ = gl.IsEnabled(GL_BLEND);
        depth_ = gl.IsEnabled(GL_DEPTH_TEST);
        scissor_ = gl.IsEnabled(GL_SCISSOR_TEST);
        stencil_ = gl.IsEnabled(GL_STENCIL_TEST);
        textures_.resize(std::size_t(units_));
        for (int u = 0; u < units_; ++u) {
            gl.ActiveTexture(GLenum(GL_TEXTURE0 + u));
            gl.GetIntegerv(GL_TEXTURE_BINDING_2D, &textures_[std::size_t(u)]);
        }
        gl.Disable(GL_DEPTH_TEST);
        gl.Disable(GL_SCISSOR_TEST);
        gl.Disable(GL_STENCIL_TEST);
        gl.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    }
    ~SavedState() {
        const Functions& gl = gl_;
        for (int u = 0; u < units_; ++u) {
            gl.ActiveTexture(GLenum(GL_TEXTURE0 + u));
            gl.BindTexture(GL_TEXTURE_2D, GLuint(textures_[std::size_t(u)]));
        }
        gl.ActiveTexture(GLenum(active_));
        gl.BindVertexArray(GLuint(vao_));
        gl.UseProgram(GLuint(program_));
        gl.BlendEquation(GLenum(equation_));
        gl.BlendFuncSeparate(GLenum(src_), GLenum(dst_), GLenum(src_a_), GLenum(dst_a_));
        gl.ColorMask(mask_[0], mask_[1], mask_[2], mask_[3]);
        (blend_ ? gl.Enable : gl.Disable)(GL_BLEND);
        (depth_ ? gl.Enable : gl.Disable)(GL_DEPTH_TEST);
        (scissor_ ? gl.Enable : gl.Disable)(GL_SCISSOR_TEST);
        (stencil_ ? gl.Enable : gl.Disable)(GL_STENCIL_TEST);
    }
    SavedState(const SavedState&) = delete;
    SavedState& operator=(const SavedState&) = delete;

  private:
    const Functions& gl_;
    int units_;
    GLint program_ = 0, vao_ = 0, active_ = GL_TEXTURE0, src_ = GL_ONE, dst_ = GL_ZERO,
          src_a_ = GL_ONE, dst_a_ = GL_ZERO, equation_ = GL_FUNC_ADD;
    GLboolean mask_[4] = {GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE};
    GLboolean blend_ = GL_FALSE, depth_ = GL_FALSE, scissor_ = GL_FALSE, stencil_ = GL_FALSE;
    std::vector<GLint> textures_;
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

// A single-level texture of the given format, NEAREST (texelFetch ignores filtering, but an
// incomplete texture would read as black).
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

// GL 4.2 entry points the image reader needs, which the Functions table lacks (gl/backends.h).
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

} // namespace

// K RGBA8 layers + one shared depth/stencil buffer, two (ping-pong) or one (blend) RGBA32F
// sums, and the add programs, compiled on first use per (layers, with_sum).
struct Accumulator::Batched {
    struct AddProgram {
        std::unique_ptr<Program> program;
        std::vector<GLint> scale; // u_scale[k] locations
    };

    Context& ctx;
    int width, height, k;
    bool blend, integer_sums;
    AccumReader reader;
    ImageFunctions image;
    std::vector<GLuint> layer_tex, layer_fbo;
    GLuint depth_rb = 0;
    GLuint sum_tex[2] = {0, 0}, sum_fbo[2] = {0, 0};
    GLuint vao = 0;
    std::map<std::tuple<int, bool, bool>, AddProgram> programs; // (layers, with_sum, integer)
    std::vector<double> weights; // of the passes waiting in layers 0..pending-1
    int current = 0;             // the sum that holds the passes added so far
    bool has_sum = false;        // false after reset(): the sum targets hold garbage

    Batched(Context& c, int w, int h, int batch, const AccumOptions& o, AccumReader use_reader,
            const ImageFunctions& image_functions)
        : ctx(c), width(w), height(h), k(batch), blend(o.blend), integer_sums(o.integer_sums),
          reader(use_reader), image(image_functions) {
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
            gl.GenVertexArrays(1, &vao);
            ctx.check();
        } catch (...) {
            release();
            throw;
        }
        weights.reserve(std::size_t(k));
    }
    ~Batched() { release(); }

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
            throw Unavailable("batched accumulation: framebuffer incomplete (" +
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
        if (vao) gl.DeleteVertexArrays(1, &vao);
        layer_fbo.clear();
        layer_tex.clear();
        depth_rb = vao = 0;
    }

    // Compiled on first use: a frame of N passes uses at most four (full and remainder batch,
    // with and without the old sum).
    AddProgram& program(int layers, bool with_sum, bool integer) {
        auto& p = programs[{layers, with_sum, integer}];
        if (p.program) return p;
        p.program = std::make_unique<Program>(
            ctx, ShaderSources{
                     kFullScreenVertex, "",
                     batch_fragment(layers, with_sum, integer, reader, ctx.gl_at_least(4, 0))});
        const Functions& gl = ctx.gl();
        GLint previous = 0;
        gl.GetIntegerv(GL_CURRENT_PROGRAM, &previous);
        p.program->use();
        for (int i = 0; i < layers; ++i) {
            // Image units are set by the layout(binding) qualifiers, samplers here.
            if (reader == AccumReader::TexelFetch)
                gl.Uniform1i(p.program->uniform(element("u_layer", i).c_str()), i);
            p.scale.push_back(p.program->uniform(element("u_scale", i).c_str()));
        }
        if (with_sum && reader == AccumReader::TexelFetch)
            gl.Uniform1i(p.program->uniform("u_sum"), layers);
        gl.UseProgram(GLuint(previous));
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

    // Binds layer i and (when read) the old sum for the program's reads.
    void bind_inputs(const Functions& gl, int layers, bool read_sum) {
        if (reader == AccumReader::ImageLoad) {
            for (int i = 0; i < layers; ++i)
                image.BindImageTexture(GLuint(i), layer_tex[std::size_t(i)], 0, GL_FALSE, 0,
                                       GL_READ_ONLY, GL_R32UI);
            if (read_sum)
                image.BindImageTexture(GLuint(layers), sum_tex[current], 0, GL_FALSE, 0,
                                       GL_READ_ONLY, GL_RGBA32F);
            return;
        }
        for (int i = 0; i < layers; ++i) {
            gl.ActiveTexture(GLenum(GL_TEXTURE0 + i));
            gl.BindTexture(GL_TEXTURE_2D, layer_tex[std::size_t(i)]);
        }
        if (read_sum) {
            gl.ActiveTexture(GLenum(GL_TEXTURE0 + layers));
            gl.BindTexture(GL_TEXTURE_2D, sum_tex[current]);
        }
    }

    // One full-screen pass: sum' = sum + the waiting layers' terms (accumulator.h).
    void flush() {
        if (weights.empty()) return;
        ctx.make_current();
        const Functions& gl = ctx.gl();
        const int layers = int(weights.size());
        // Blend: the first batch writes without blending, so the target needs no clear.
        const bool read_sum = has_sum && !blend;
        const int inputs = layers + (read_sum ? 1 : 0);
        const bool integer =
            integer_sums && std::all_of(weights.begin(), weights.end(),
                                        [&](double w) { return w == weights.front(); });
        AddProgram& p = program(layers, read_sum, integer);
        {
            const bool images = reader == AccumReader::ImageLoad;
            SavedState saved(gl, images ? 0 : inputs);
            std::optional<SavedImageUnits> saved_images;
            if (images) saved_images.emplace(image, inputs);
            const int target = blend ? 0 : (has_sum ? 1 - current : current);
            gl.BindFramebuffer(GL_FRAMEBUFFER, sum_fbo[target]);
            gl.Viewport(0, 0, width, height);
            if (blend && has_sum) {
                gl.Enable(GL_BLEND);
                gl.BlendEquation(GL_FUNC_ADD);
                gl.BlendFunc(GL_ONE, GL_ONE);
            } else {
                gl.Disable(GL_BLEND);
            }
            p.program->use();
            for (std::size_t i = 0; i < p.scale.size(); ++i) // fl(w / 255) as the unbatched path
                if (p.scale[i] >= 0) gl.Uniform1f(p.scale[i], float(weights[i] / 255.0));
            bind_inputs(gl, layers, read_sum);
            gl.BindVertexArray(vao);
            gl.DrawArrays(GL_TRIANGLES, 0, 3);
            current = target;
        }
        has_sum = true;
        weights.clear();
        ctx.check();
    }

    Image result() {
        flush();
        if (!has_sum) return Image(width, height); // nothing added since reset(): exactly 0
        ctx.make_current();
        ctx.gl().BindFramebuffer(GL_READ_FRAMEBUFFER, sum_fbo[current]);
        return read_rgba(ctx, 0, 0, width, height, ColorFormat::RGBA32F);
    }

    void reset() {
        weights.clear();
        has_sum = false;
    }
};

AccumPath parse_accum_path(const std::string& name) {
    std::string n;
    for (char c : name)
        n += char(std::tolower(static_cast<unsigned char>(c)));
    if (n == "legacy") return AccumPath::Legacy;
    if (n == "fbo") return AccumPath::FloatFbo;
    throw BadInput("--accum: unknown path '" + name + "' (expected legacy or fbo)");
}

std::string to_string(AccumPath path) {
    return path == AccumPath::Legacy ? "legacy" : "fbo";
}

Accumulator::Accumulator(Context& ctx, AccumPath path, int width, int height, AccumOptions options)
    : ctx_(ctx), path_(path), width_(width), height_(height) {
    ctx.make_current();
    if (path == AccumPath::Legacy) {
        if (ctx.backend() == Backend::EGL)
            throw Unavailable("egl has no accumulation buffer: use --accum fbo");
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
    int batch = options.batch <= 0 ? kDefaultAccumBatch : options.batch;
    AccumReader reader = options.reader;
    ImageFunctions image;
    if (batch > 1) {
        image = ImageFunctions::load(ctx);
        if (reader == AccumReader::Auto)
            reader =
                ctx.is_llvmpipe() && image.ok() ? AccumReader::ImageLoad : AccumReader::TexelFetch;
        if (reader == AccumReader::ImageLoad && !image.ok())
            throw Unavailable("batched accumulation with imageLoad needs GL 4.2 (this context "
                              "has " +
                              ctx.gl_version() + ")");
        // One texture or image unit per layer plus one for the old sum.
        GLint units = 16; // the GL 3.3 minimum of texture units
        if (reader == AccumReader::ImageLoad) {
            GLint fragment = 0, total = 0;
            ctx.gl().GetIntegerv(GL_MAX_FRAGMENT_IMAGE_UNIFORMS, &fragment);
            ctx.gl().GetIntegerv(GL_MAX_IMAGE_UNITS, &total);
            units = std::min(fragment, total);
        } else {
            ctx.gl().GetIntegerv(GL_MAX_TEXTURE_IMAGE_UNITS, &units);
        }
        batch = std::max(1, std::min({batch, int(units) - 1, kMaxBatch}));
        // The automatic batch also keeps the layers within kLayerBudget (a 4096^2 target gets
        // 4 layers of 64 MiB, not 16): memory is fixed, but it should stay modest.
        if (options.batch <= 0) {
            const double layer_bytes = 4.0 * width * height;
            batch = std::max(2, std::min(batch, int(kLayerBudget / layer_bytes)));
        }
    }
    if (batch > 1) {
        const int max_size = max_texture_size(ctx);
        if (width < 1 || height < 1 || width > max_size || height > max_size)
            throw Unavailable("accumulation target " + std::to_string(width) + "x" +
                              std::to_string(height) + ": each side must be 1.." +
                              std::to_string(max_size) + " (GL_MAX_TEXTURE_SIZE)");
        batched_ = std::make_unique<Batched>(ctx, width, height, batch, options, reader, image);
    } else {
        pass_ = std::make_unique<Framebuffer>(
            ctx, FramebufferConfig{width, height, 1, ColorFormat::RGBA8, true, true});
        sum_ = std::make_unique<Framebuffer>(
            ctx, FramebufferConfig{width, height, 1, ColorFormat::RGBA32F, false, false});
        add_program_ =
            std::make_unique<Program>(ctx, ShaderSources{kFullScreenVertex, "", kAddFragment});
        ctx.gl().GenVertexArrays(1, &empty_vao_);
        ctx.check();
    }
    reset();
}

Accumulator::~Accumulator() {
    batched_.reset();
    if (!empty_vao_) return;
    try {
        ctx_.make_current();
        ctx_.gl().DeleteVertexArrays(1, &empty_vao_);
    } catch (...) {
    }
}

int Accumulator::batch() const {
    return batched_ ? batched_->k : 1;
}

bool Accumulator::blend() const {
    return batched_ ? batched_->blend : path_ == AccumPath::FloatFbo;
}

AccumReader Accumulator::reader() const {
    return batched_ ? batched_->reader : AccumReader::TexelFetch;
}

void Accumulator::reset() {
    passes_ = 0;
    if (batched_) {
        batched_->reset(); // nothing to clear: the first batch overwrites the sum
        return;
    }
    ctx_.make_current();
    const Functions& gl = ctx_.gl();
    if (path_ == AccumPath::Legacy) {
        // A cleared buffer plus GL_ACCUM for every pass is the same arithmetic as GL_LOAD for
        // the first pass (0 + trunc(x) = trunc(x)) and needs no first-pass special case.
        ctx_.bind_default_framebuffer();
        gl.ClearAccum(0.f, 0.f, 0.f, 0.f);
        gl.Clear(GL_ACCUM_BUFFER_BIT);
    } else {
        GLfloat clear_value[4] = {0, 0, 0, 0};
        gl.GetFloatv(GL_COLOR_CLEAR_VALUE, clear_value);
        sum_->bind();
        gl.ClearColor(0.f, 0.f, 0.f, 0.f);
        gl.Clear(GL_COLOR_BUFFER_BIT);
        gl.ClearColor(clear_value[0], clear_value[1], clear_value[2], clear_value[3]);
    }
    ctx_.check();
}

void Accumulator::begin_pass() {
    if (batched_)
        batched_->begin_pass();
    else if (path_ == AccumPath::Legacy)
        ctx_.bind_default_framebuffer();
    else
        pass_->bind();
}

void Accumulator::add(double weight) {
    ++passes_;
    if (batched_) {
        batched_->add(weight);
        return;
    }
    ctx_.make_current();
    if (path_ == AccumPath::Legacy) {
        // glAccum reads the read buffer and needs read == draw framebuffer (the default one).
        ctx_.bind_default_framebuffer();
        ctx_.gl().Accum(GL_ACCUM, float(weight));
        ctx_.check();
        return;
    }
    add_unbatched(weight);
}

void Accumulator::add_unbatched(double weight) {
    const Functions& gl = ctx_.gl();
    SavedState saved(gl, 1);
    sum_->bind();
    gl.Enable(GL_BLEND);
    gl.BlendEquation(GL_FUNC_ADD);
    gl.BlendFunc(GL_ONE, GL_ONE);
    add_program_->use();
    gl.Uniform1i(add_program_->uniform("u_pass"), 0);
    gl.Uniform1f(add_program_->uniform("u_scale"), float(weight / 255.0));
    gl.ActiveTexture(GL_TEXTURE0);
    gl.BindTexture(GL_TEXTURE_2D, pass_->color_texture());
    gl.BindVertexArray(empty_vao_);
    gl.DrawArrays(GL_TRIANGLES, 0, 3);
    ctx_.check();
}

void Accumulator::flush() {
    if (batched_) batched_->flush();
}

Image Accumulator::result() {
    if (batched_) return batched_->result();
    if (path_ == AccumPath::FloatFbo) return sum_->read_rgba();
    ctx_.bind_default_framebuffer();
    ctx_.gl().Accum(GL_RETURN, 1.0f);
    ctx_.check();
    return read_rgba(ctx_, 0, 0, width_, height_, ColorFormat::RGBA8);
}

} // namespace aa::gl
