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

// Sets what a full-screen add needs and puts the caller's state back afterwards (the sample
// loop and the scene renderer keep their own state across add()).
class SavedState {
  public:
    explicit SavedState(const Functions& gl) : gl_(gl) {
        gl.GetIntegerv(GL_CURRENT_PROGRAM, &program_);
        gl.GetIntegerv(GL_VERTEX_ARRAY_BINDING, &vao_);
        gl.GetBooleanv(GL_COLOR_WRITEMASK, mask_);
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
    GLint program_ = 0, vao_ = 0;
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

// The float path's K: the requested one within what the image units and kMaxBatch allow, and
// the automatic one also within kLayerBudget.
int choose_batch(Context& ctx, int requested, int width, int height) {
    GLint fragment = 0, total = 0;
    ctx.gl().GetIntegerv(GL_MAX_FRAGMENT_IMAGE_UNIFORMS, &fragment);
    ctx.gl().GetIntegerv(GL_MAX_IMAGE_UNITS, &total);
    const int units = std::min(fragment, total);
    int batch = requested <= 0 ? kDefaultAccumBatch : requested;
    batch = std::max(1, std::min({batch, units - 1, kMaxBatch}));
    // A 4096^2 target gets 4 layers of 64 MiB, not 16: memory is fixed, but it should stay
    // modest.
    if (requested <= 0) {
        const double layer_bytes = 4.0 * width * height;
        batch = std::max(2, std::min(batch, int(kLayerBudget / layer_bytes)));
    }
    return batch;
}

} // namespace

// K RGBA8 layers sharing one depth/stencil buffer, two RGBA32F sums (ping-pong: each add reads
// one and writes the other), and the add programs, compiled on first use.
struct Accumulator::Layers {
    struct AddProgram {
        std::unique_ptr<Program> program;
        std::vector<GLint> scale; // u_scale[k] locations
    };

    Context& ctx;
    int width, height, k;
    ImageFunctions image;
    FullscreenPass pass;
    std::vector<GLuint> layer_tex, layer_fbo;
    GLuint depth_rb = 0;
    GLuint sum_tex[2] = {0, 0}, sum_fbo[2] = {0, 0};
    std::map<std::tuple<int, bool, bool>, AddProgram> programs; // (layers, with_sum, integer)
    std::vector<double> weights; // of the passes waiting in layers 0..size-1
    int current = 0;             // the sum that holds the passes added so far
    bool has_sum = false;        // false after reset(): the sum targets hold garbage

    Layers(Context& c, int w, int h, int batch, const ImageFunctions& image_functions)
        : ctx(c), width(w), height(h), k(batch), image(image_functions), pass(c) {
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
            for (int i = 0; i < 2; ++i) {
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

    // One full-screen pass: sum' = sum + the waiting layers' terms.
    void flush() {
        if (weights.empty()) return;
        ctx.make_current();
        const Functions& gl = ctx.gl();
        const int layers = int(weights.size());
        const bool integer = std::all_of(weights.begin(), weights.end(),
                                         [&](double w) { return w == weights.front(); });
        AddProgram& p = program(layers, has_sum, integer);
        {
            SavedState saved(gl);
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
        has_sum = false; // the first add overwrites the sum: nothing to clear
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
    const ImageFunctions image = ImageFunctions::load(ctx);
    if (!image.ok())
        throw Unavailable("float accumulation reads its layers with imageLoad: it needs GL 4.2 "
                          "(this context has " +
                          ctx.gl_version() + ")");
    const int max_size = max_texture_size(ctx);
    if (width < 1 || height < 1 || width > max_size || height > max_size)
        throw Unavailable("accumulation target " + std::to_string(width) + "x" +
                          std::to_string(height) + ": each side must be 1.." +
                          std::to_string(max_size) + " (GL_MAX_TEXTURE_SIZE)");
    layers_ = std::make_unique<Layers>(ctx, width, height,
                                       choose_batch(ctx, options.batch, width, height), image);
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
