// The accumulation buffer, every path, against exact models of their arithmetic, and the two
// float paths against each other (the same bits).
#include <catch2/catch.hpp>

#include "accum_jitter/technique.h"
#include "core/errors.h"
#include "gl/accumulator.h"
#include "gl/backends.h"
#include "gl/context.h"
#include "gl/functions.h"
#include "gl/scene_renderer.h"
#include "scene/builtin.h"
#include "test_gl_common.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <vector>

using namespace aa;
using namespace aa::gl;
using aa::gl::test::backend;
using aa::gl::test::byte_of;
using aa::gl::test::make_context;

namespace {

// Fills the pass target: the left half with colour `left`, the right half with `right`
// (8-bit values), via scissored clears so the pass holds exactly these bytes.
void fill_pass(Context& ctx, int w, int h, glm::ivec4 left, glm::ivec4 right) {
    const auto& gl = ctx.gl();
    gl.Enable(GL_SCISSOR_TEST);
    for (int half = 0; half < 2; ++half) {
        const glm::ivec4 c = half ? right : left;
        gl.Scissor(half ? w / 2 : 0, 0, half ? w - w / 2 : w / 2, h);
        gl.ClearColor(c.r / 255.f, c.g / 255.f, c.b / 255.f, c.a / 255.f);
        gl.Clear(GL_COLOR_BUFFER_BIT);
    }
    gl.Disable(GL_SCISSOR_TEST);
    ctx.check();
}

// Mesa 22.3 src/mesa/main/accum.c with an RGBA8 colour buffer, one channel:
//   GL_ACCUM: acc += (GLshort)(c * (w * 32767.0f)),  c = v * (1.0f / 255) (format unpack)
//   GL_RETURN: byte = round_half_even(clamp(acc * (1.0f / 32767), 0, 1) * 255)
// GLshort arithmetic wraps modulo 2^16 (the += converts an int back to short).
struct LegacyModel {
    std::int16_t acc = 0;
    void add(int v, float w) {
        const float c = float(v) * (1.0f / 255.0f);
        const auto incr = static_cast<std::int16_t>(c * (w * 32767.0f)); // truncates toward 0
        acc = static_cast<std::int16_t>(acc + incr);                     // wraps
    }
    int result() const {
        float r = float(acc) * (1.0f / 32767.0f);
        r = r < 0.f ? 0.f : (r > 1.f ? 1.f : r);
        return int(std::nearbyint(r * 255.0f)); // default rounding mode: half to even
    }
};

glm::ivec4 colour_a(int k) {
    return {k % 256, (3 * k + 7) % 256, 255 - k % 256, (k * k) % 256};
}
glm::ivec4 colour_b(int k) {
    return {(5 * k + 1) % 256, 255, k % 2 ? 0 : 129, 77};
}

} // namespace

TEST_CASE("accum path names parse", "[gl][accum]") {
    CHECK(parse_accum_path("legacy") == AccumPath::Legacy);
    CHECK(parse_accum_path("FBO") == AccumPath::FloatFbo);
    CHECK(parse_accum_path("fbo-blend") == AccumPath::FloatBlend);
    CHECK(parse_accum_path("Auto") == AccumPath::Auto);
    CHECK(to_string(AccumPath::FloatFbo) == "fbo");
    CHECK(to_string(AccumPath::FloatBlend) == "fbo-blend");
    for (const std::string& name : accum_path_names())
        CHECK(to_string(parse_accum_path(name)) == name);
    CHECK_THROWS_AS(parse_accum_path("float"), BadInput);
    CHECK_THROWS_AS(parse_accum_path("blend"), BadInput);
}

TEST_CASE("auto accumulation takes the ladder's first path the context has", "[gl][accum]") {
    const int w = 8, h = 4;
    auto ctx = make_context(w, h);
    // imageLoad where GL 4.2 gives it (llvmpipe), else the GL 3.0 blend (softpipe's 3.3).
    const AccumPath float_path =
        ctx->gl_at_least(4, 2) ? AccumPath::FloatFbo : AccumPath::FloatBlend;
    CHECK(resolve_accum_path(*ctx, AccumPath::Auto, w, h) == float_path);
    const Accumulator automatic(*ctx, AccumPath::Auto, w, h);
    CHECK(automatic.path() == float_path);
    CHECK(automatic.batch() > 1);
    // A concrete path is kept as asked, whether or not the context can run it.
    CHECK(resolve_accum_path(*ctx, AccumPath::FloatFbo, w, h) == AccumPath::FloatFbo);
    CHECK(resolve_accum_path(*ctx, AccumPath::Legacy, w, h) == AccumPath::Legacy);
    if (backend() == Backend::OSMesa) {
        // A context made with the book's buffer gets glAccum, for a target of its size only.
        auto with_buffer = make_context(w, h, true);
        REQUIRE(with_buffer->has_accum_buffer());
        CHECK(Accumulator(*with_buffer, AccumPath::Auto, w, h).path() == AccumPath::Legacy);
        CHECK(resolve_accum_path(*with_buffer, AccumPath::Auto, w, h + 1) == float_path);
    }
}

TEST_CASE("legacy glAccum: OSMesa's 16-bit buffer, or Unavailable on EGL", "[gl][accum]") {
    const int w = 8, h = 4;
    if (backend() == Backend::EGL) {
        auto ctx = make_context(w, h);
        try {
            Accumulator acc(*ctx, AccumPath::Legacy, w, h);
            FAIL("no exception");
        } catch (const Unavailable& e) {
            CHECK(std::string(e.what()) == "egl has no accumulation buffer: use --accum auto");
        }
        return;
    }
    SECTION("a context without the buffer is refused") {
        auto ctx = make_context(w, h, false);
        CHECK_THROWS_AS(Accumulator(*ctx, AccumPath::Legacy, w, h), Unavailable);
    }
    auto ctx = make_context(w, h, true);
    REQUIRE(ctx->has_accum_buffer());
    Accumulator acc(*ctx, AccumPath::Legacy, w, h);
    auto white_passes = [&](int n, double weight) {
        acc.reset();
        for (int i = 0; i < n; ++i) {
            acc.begin_pass();
            fill_pass(*ctx, w, h, {255, 255, 255, 255}, {255, 255, 255, 255});
            acc.add(weight);
        }
        return acc.result();
    };
    SECTION("4 passes of 0.25 white give 1.0") {
        const Image img = white_passes(4, 0.25);
        // 4 * trunc(0.25 * 32767) = 32764 -> 0.99991 -> 255: within the brief's 1/255 and
        // in fact exact (model above).
        CHECK(std::abs(img.at(0, 0).r - 1.f) <= 1.f / 255.f);
        CHECK(byte_of(img.at(w - 1, h - 1).g) == 255);
        CHECK(acc.passes() == 4);
    }
    SECTION("sums above 1.0 WRAP: 5 passes of 0.25 white return black") {
        // 5 * 8191 = 40955 > 32767: the GLshort wraps to -24581, which returns as 0. A
        // saturating accumulation buffer would give 1.0. The book's samples must keep the
        // weights' sum <= 1 on this path.
        const Image img = white_passes(5, 0.25);
        CHECK(byte_of(img.at(0, 0).r) == 0);
        LegacyModel m;
        for (int i = 0; i < 5; ++i)
            m.add(255, 0.25f);
        CHECK(m.result() == 0);
    }
    SECTION("the arithmetic matches the model of accum.c exactly") {
        acc.reset();
        LegacyModel model[2][4];
        const int passes = 8;
        for (int k = 0; k < passes; ++k) {
            const float weight = 1.0f / passes;
            acc.begin_pass();
            const glm::ivec4 a = colour_a(k * 31), b = colour_b(k * 31);
            fill_pass(*ctx, w, h, a, b);
            acc.add(weight);
            for (int c = 0; c < 4; ++c)
                model[0][c].add(a[c], weight), model[1][c].add(b[c], weight);
        }
        const Image img = acc.result();
        for (int half = 0; half < 2; ++half)
            for (int c = 0; c < 4; ++c) {
                INFO("half " << half << " channel " << c);
                CHECK(byte_of(img.at(half ? w - 1 : 0, 1)[c]) == model[half][c].result());
            }
    }
}

// A float path's accumulator, or nullptr where the context lacks the path (FloatFbo below GL
// 4.2, e.g. softpipe): that configuration is skipped with a warning.
std::unique_ptr<Accumulator> make_float(Context& ctx, int w, int h, AccumOptions o,
                                        AccumPath path = AccumPath::FloatFbo) {
    try {
        return std::make_unique<Accumulator>(ctx, path, w, h, o);
    } catch (const Unavailable& e) {
        WARN("skipped " << to_string(path) << ": " << e.what());
        return nullptr;
    }
}

// The float paths every float test runs on.
AccumPath float_path_generator() {
    return GENERATE(AccumPath::FloatFbo, AccumPath::FloatBlend);
}

// The float paths' configurations: batch 1 (one layer, one add per pass), 3 (does not divide
// 256), 16 and 0 (the default batch).
TEST_CASE("float FBO accumulation: 256 passes of 1/256 sum exactly as float32 does",
          "[gl][accum]") {
    const AccumPath path = float_path_generator();
    const int batch = GENERATE(1, 3, 16, 0);
    INFO(to_string(path) << ", batch option " << batch);
    const int w = 6, h = 3;
    auto ctx = make_context(w, h);
    auto made = make_float(*ctx, w, h, AccumOptions{.batch = batch}, path);
    if (!made) return;
    Accumulator& acc = *made;
    const int passes = 256;
    const double weight = 1.0 / passes;
    // The documented arithmetic (accumulator.h), per channel, scale = fl(w / 255):
    //   equal weights in batches of K: sum = fl(sum + fl(S * scale)), S = the batch's exact
    //   integer sum of v (3 does not divide 256: the last batch has 1 pass); K = 1 is one
    //   term per pass.
    const float scale = float(weight / 255.0);
    const int group = acc.batch();
    float expected[2][4] = {};
    int pending[2][4] = {};
    for (int k = 0; k < passes; ++k) {
        acc.begin_pass();
        const glm::ivec4 a = colour_a(k), b = colour_b(k);
        fill_pass(*ctx, w, h, a, b);
        acc.add(weight);
        for (int c = 0; c < 4; ++c)
            pending[0][c] += a[c], pending[1][c] += b[c];
        if ((k + 1) % group == 0 || k + 1 == passes)
            for (int half = 0; half < 2; ++half)
                for (int c = 0; c < 4; ++c) {
                    expected[half][c] = expected[half][c] + float(pending[half][c]) * scale;
                    pending[half][c] = 0;
                }
    }
    CHECK(acc.passes() == passes);
    const Image img = acc.result();
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 4; ++c) {
                INFO("pixel " << x << ", " << y << " channel " << c);
                REQUIRE(img.at(x, y)[c] == expected[x >= w / 2][c]);
            }
}

TEST_CASE("float FBO accumulation neither clamps nor wraps, and takes negative weights",
          "[gl][accum]") {
    const AccumPath path = float_path_generator();
    const int batch = GENERATE(1, 2, 0);
    // The caller's colour clamping on (compatibility contexts: GL_CLAMP_FRAGMENT_COLOR and
    // GL_CLAMP_READ_COLOR = GL_TRUE clamp float colours to [0, 1]): the paths turn it off.
    const bool caller_clamps = GENERATE(false, true);
    INFO(to_string(path) << ", batch option " << batch << (caller_clamps ? ", clamping on" : ""));
    auto ctx = make_context(4, 4);
    auto made = make_float(*ctx, 4, 4, AccumOptions{.batch = batch}, path);
    if (!made) return;
    Accumulator& acc = *made;
    const auto clamp_color = reinterpret_cast<PFNGLCLAMPCOLORPROC>(
        aa::gl::detail::proc_address(ctx->backend(), "glClampColor"));
    constexpr GLenum kClampFragment = 0x891B; // GL_CLAMP_FRAGMENT_COLOR, compatibility only
    if (caller_clamps) {
        REQUIRE(clamp_color);
        clamp_color(kClampFragment, GL_TRUE);
        clamp_color(GL_CLAMP_READ_COLOR, GL_TRUE);
        ctx->check();
    }
    for (int i = 0; i < 2; ++i) {
        acc.begin_pass();
        fill_pass(*ctx, 4, 4, {255, 255, 255, 255}, {255, 255, 255, 255});
        acc.add(1.0);
    }
    CHECK(acc.result().at(1, 1).r == 2.0f); // 1 + 1, exact in float
    acc.begin_pass();
    fill_pass(*ctx, 4, 4, {255, 255, 255, 255}, {0, 0, 0, 0});
    acc.add(-1.5);
    const Image img = acc.result();
    CHECK(img.at(0, 0).r == 0.5f);
    CHECK(img.at(3, 0).r == 2.0f);
    // A sum that stays negative: -0.5 of white first (the first add after reset), then 0.25.
    acc.reset();
    acc.begin_pass();
    fill_pass(*ctx, 4, 4, {255, 255, 255, 255}, {51, 51, 51, 51});
    acc.add(-0.5);
    acc.begin_pass();
    fill_pass(*ctx, 4, 4, {255, 255, 255, 255}, {255, 255, 255, 255});
    acc.add(0.25);
    const Image negative = acc.result();
    // Weights that differ: term by term, term = fl(v * fl(w / 255)), in float (accumulator.md).
    auto term = [](int v, double w) { return float(v) * float(w / 255.0); };
    CHECK(negative.at(0, 0).g == term(255, -0.5) + term(255, 0.25));
    CHECK(negative.at(0, 0).g < -0.2f);
    CHECK(negative.at(3, 3).g == term(51, -0.5) + term(255, 0.25));
    acc.reset();
    CHECK(acc.result().at(2, 2).r == 0.0f);
    if (caller_clamps) {
        GLint fragment = 0, read = 0;
        ctx->gl().GetIntegerv(kClampFragment, &fragment);
        ctx->gl().GetIntegerv(GL_CLAMP_READ_COLOR, &read);
        CHECK(fragment == GL_TRUE); // put back
        CHECK(read == GL_TRUE);
        clamp_color(kClampFragment, GL_FIXED_ONLY);
        clamp_color(GL_CLAMP_READ_COLOR, GL_FIXED_ONLY);
        ctx->check();
    }
}

TEST_CASE("batched accumulation: the batch used, reset() and result() in mid-batch",
          "[gl][accum]") {
    const AccumPath path = float_path_generator();
    INFO(to_string(path));
    const int w = 4, h = 2;
    auto ctx = make_context(w, h);
    if (path == AccumPath::FloatFbo && !ctx->gl_at_least(4, 2)) {
        WARN("skipped: the imageLoad path needs GL 4.2, this context has " << ctx->gl_version());
        return;
    }
    SECTION("the default is kDefaultAccumBatch, capped by the reader's units") {
        int cap = 0;
        if (path == AccumPath::FloatFbo) {
            GLint fragment_images = 0, images = 0;
            ctx->gl().GetIntegerv(GL_MAX_FRAGMENT_IMAGE_UNIFORMS, &fragment_images);
            ctx->gl().GetIntegerv(GL_MAX_IMAGE_UNITS, &images);
            cap = std::min({int(fragment_images), int(images)}) - 1; // one for the sum
        } else {
            GLint textures = 0; // texelFetch reads each layer on its own unit
            ctx->gl().GetIntegerv(GL_MAX_TEXTURE_IMAGE_UNITS, &textures);
            cap = int(textures);
        }
        const Accumulator automatic(*ctx, path, w, h);
        CHECK(automatic.batch() == std::min(kDefaultAccumBatch, cap));
        const Accumulator many(*ctx, path, w, h, {.batch = 1000});
        CHECK(many.batch() == std::min(cap, 64)); // kMaxBatch keeps the 16-bit lanes exact
        const Accumulator one(*ctx, path, w, h, {.batch = 1});
        CHECK(one.batch() == 1);
    }
    Accumulator acc(*ctx, path, w, h, {.batch = 4});
    REQUIRE(acc.batch() == 4);
    auto add_value = [&](int v, double weight) {
        acc.begin_pass();
        fill_pass(*ctx, w, h, {v, v, v, v}, {v, v, v, v});
        acc.add(weight);
    };
    SECTION("nothing added reads as exactly 0") {
        CHECK(acc.result().at(0, 0).r == 0.0f);
        add_value(255, 1.0);
        acc.reset();
        CHECK(acc.result().at(1, 1).g == 0.0f);
        CHECK(acc.passes() == 0);
    }
    SECTION("reset() drops the passes waiting in the layers") {
        for (int i = 0; i < 6; ++i) // one full batch of 4 issued, 2 waiting
            add_value(255, 1.0);
        acc.reset();
        for (int i = 0; i < 3; ++i)
            add_value(51, 1.0); // 51 = 0.2 * 255
        CHECK(acc.passes() == 3);
        const float s = float(1.0 / 255.0);
        const float expected = float(3 * 51) * s; // equal weights: one integer batch sum
        CHECK(acc.result().at(0, 0).r == expected);
    }
    SECTION("result() in mid-batch, then more passes: the same as one run") {
        // Layers are reused after a mid-batch flush: the later passes must not see the
        // earlier ones again.
        const int values[7] = {255, 3, 128, 7, 200, 1, 99};
        float expected = 0.f;
        for (int i = 0; i < 7; ++i) {
            const double weight = 0.25 * (i + 1);
            add_value(values[i], weight);
            expected = expected + float(values[i]) * float(weight / 255.0);
            if (i == 1 || i == 2) CHECK(acc.result().at(3, 1).b == expected);
        }
        CHECK(acc.result().at(3, 1).b == expected);
        CHECK(acc.result().at(3, 1).b == expected); // result() twice adds nothing twice
    }
}

TEST_CASE("batched accumulation restores the caller's GL state", "[gl][accum]") {
    const AccumPath path = float_path_generator();
    // The blend path adds equal weights in one draw, weights that differ in one per layer.
    const bool equal_weights = GENERATE(true, false);
    INFO(to_string(path) << (equal_weights ? ", equal weights" : ", weights that differ"));
    auto ctx = make_context(4, 4);
    const auto& gl = ctx->gl();
    auto made = make_float(*ctx, 4, 4, AccumOptions{.batch = 3}, path);
    if (!made) return;
    Accumulator& acc = *made;
    GLuint tex = 0;
    gl.GenTextures(1, &tex);
    gl.ActiveTexture(GL_TEXTURE2);
    gl.BindTexture(GL_TEXTURE_2D, tex);
    gl.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, 4, 4, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
    // Texture unit 2 and image unit 1, which the readers use for layers 2 and 1.
    auto bind_image = reinterpret_cast<PFNGLBINDIMAGETEXTUREPROC>(
        aa::gl::detail::proc_address(ctx->backend(), "glBindImageTexture"));
    auto get_indexed = reinterpret_cast<PFNGLGETINTEGERI_VPROC>(
        aa::gl::detail::proc_address(ctx->backend(), "glGetIntegeri_v"));
    const bool images = ctx->gl_at_least(4, 2) && bind_image && get_indexed;
    if (images) bind_image(1, tex, 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RGBA8);
    gl.ActiveTexture(GL_TEXTURE1);
    gl.Enable(GL_SCISSOR_TEST);
    gl.Scissor(0, 0, 1, 1);
    gl.Enable(GL_BLEND);
    gl.BlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    auto blend_equation_separate = reinterpret_cast<PFNGLBLENDEQUATIONSEPARATEPROC>(
        aa::gl::detail::proc_address(ctx->backend(), "glBlendEquationSeparate"));
    REQUIRE(blend_equation_separate);
    blend_equation_separate(GL_FUNC_REVERSE_SUBTRACT, GL_MAX);
    gl.ColorMask(GL_TRUE, GL_FALSE, GL_TRUE, GL_TRUE);
    // Weights whose passes sum to 1 either way: 4 x 0.25, or 0.25 + 0.5 + 0.125 + 0.125.
    const double weights[2][4] = {{0.25, 0.25, 0.25, 0.25}, {0.25, 0.5, 0.125, 0.125}};
    const double* w = weights[equal_weights ? 0 : 1];
    for (int i = 0; i < 4; ++i) { // one batch of 3 issued by add(), one more by result()
        acc.begin_pass();
        acc.add(w[i]);
    }
    // The full-screen add ignored scissor and mask: every pixel and channel was written.
    gl.Disable(GL_SCISSOR_TEST);
    gl.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    acc.reset();
    for (int i = 0; i < 4; ++i) {
        acc.begin_pass();
        fill_pass(*ctx, 4, 4, {255, 255, 255, 255}, {255, 255, 255, 255});
        gl.Enable(GL_SCISSOR_TEST);
        gl.ColorMask(GL_TRUE, GL_FALSE, GL_TRUE, GL_TRUE);
        acc.add(w[i]);
        gl.Disable(GL_SCISSOR_TEST);
        gl.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    }
    gl.Enable(GL_SCISSOR_TEST);
    gl.ColorMask(GL_TRUE, GL_FALSE, GL_TRUE, GL_TRUE);
    const Image img = acc.result();
    CHECK(img.at(3, 3).g == 1.0f); // 4 x 0.25 x 255/255, each step exact in float
    GLint active = 0, bound = 0, src = 0, dst = 0, equation_rgb = 0, equation_alpha = 0;
    gl.GetIntegerv(GL_BLEND_EQUATION_RGB, &equation_rgb);
    gl.GetIntegerv(GL_BLEND_EQUATION_ALPHA, &equation_alpha);
    CHECK(equation_rgb == GL_FUNC_REVERSE_SUBTRACT);
    CHECK(equation_alpha == GL_MAX);
    blend_equation_separate(GL_FUNC_ADD, GL_FUNC_ADD);
    GLboolean mask[4] = {};
    gl.GetIntegerv(GL_ACTIVE_TEXTURE, &active);
    gl.ActiveTexture(GL_TEXTURE2);
    gl.GetIntegerv(GL_TEXTURE_BINDING_2D, &bound);
    gl.GetIntegerv(GL_BLEND_SRC_RGB, &src);
    gl.GetIntegerv(GL_BLEND_DST_RGB, &dst);
    gl.GetBooleanv(GL_COLOR_WRITEMASK, mask);
    CHECK(active == GL_TEXTURE1);
    CHECK(GLuint(bound) == tex);
    if (images) {
        GLint name = 0, access = 0, format = 0;
        get_indexed(GL_IMAGE_BINDING_NAME, 1, &name);
        get_indexed(GL_IMAGE_BINDING_ACCESS, 1, &access);
        get_indexed(GL_IMAGE_BINDING_FORMAT, 1, &format);
        CHECK(GLuint(name) == tex);
        CHECK(access == GL_WRITE_ONLY);
        CHECK(format == GL_RGBA8);
        bind_image(1, 0, 0, GL_FALSE, 0, GL_READ_ONLY, GL_RGBA8);
    }
    CHECK(gl.IsEnabled(GL_SCISSOR_TEST));
    CHECK(gl.IsEnabled(GL_BLEND));
    CHECK(src == GL_SRC_ALPHA);
    CHECK(dst == GL_ONE_MINUS_SRC_ALPHA);
    CHECK(mask[1] == GL_FALSE);
    CHECK(mask[0] == GL_TRUE);
    gl.Disable(GL_SCISSOR_TEST);
    gl.Disable(GL_BLEND);
    gl.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    gl.DeleteTextures(1, &tex);
    ctx->check();
}

namespace {

// 37 jittered passes of a real scene (depth test, many edges), added into each accumulator by
// accum_jitter's loop: 37 is prime, so no batch divides it. Two weightings: all weights
// different (one negative, and with `negative_first` the first too), which every batch adds
// term by term, and all equal, which batches sum as integers. Returns sum |w|.
double accumulate_scene(Context& ctx, const Scene& scene,
                        std::vector<std::unique_ptr<Accumulator>>& accumulators, bool equal_weights,
                        bool negative_first = false) {
    SceneRenderer renderer(ctx, scene);
    const int passes = 37;
    double sum_abs_weight = 0;
    std::vector<WeightedSample> samples;
    for (int k = 0; k < passes; ++k) {
        const glm::dvec2 position((k * 0.618034) - std::floor(k * 0.618034), (k + 0.5) / passes);
        const double weight = equal_weights                ? 1.0 / passes
                              : k == 11                    ? -0.1
                              : (k == 0 && negative_first) ? -0.3
                                                           : (1.1 + 0.01 * k) / (passes - 1);
        sum_abs_weight += std::abs(weight);
        samples.push_back({position, weight, 0.0});
    }
    for (auto& acc : accumulators)
        accum_jitter::accumulate_jittered(*acc, scene, samples,
                                          [&](const glm::dmat4& jittered, const WeightedSample&) {
                                              renderer.clear(scene);
                                              renderer.draw(jittered);
                                          });
    return sum_abs_weight;
}

// Bit patterns of the image's floats: "the same bits" compares these (== would let -0 be 0).
std::vector<std::uint32_t> bits_of(const Image& img) {
    std::vector<std::uint32_t> out;
    out.reserve(img.rgba.size());
    for (float c : img.rgba)
        out.push_back(std::bit_cast<std::uint32_t>(c));
    return out;
}

} // namespace

TEST_CASE("batched accumulation of a rendered scene equals the unbatched one", "[gl][accum]") {
    const AccumPath path = float_path_generator();
    const bool equal_weights = GENERATE(false, true);
    INFO(to_string(path) << (equal_weights ? ", equal weights" : ", different weights"));
    const Scene scene = random_triangles_scene(64, 48, 300, 7, 12.0);
    auto ctx = make_context(scene.width, scene.height);
    const int passes = 37;
    std::vector<std::unique_ptr<Accumulator>> variants;
    for (int batch : {1, 0, 5, 16})
        if (auto acc = make_float(*ctx, scene.width, scene.height, {.batch = batch}, path))
            variants.push_back(std::move(acc));
    if (variants.empty()) return;
    REQUIRE(variants[0]->batch() == 1);
    const double sum_abs_weight = accumulate_scene(*ctx, scene, variants, equal_weights);
    const Image reference = variants[0]->result();
    float mean = 0;
    for (float c : reference.rgba)
        mean += c;
    CHECK(mean / float(reference.rgba.size()) > 0.05f); // the scene really drew something
    for (std::size_t i = 1; i < variants.size(); ++i) {
        INFO("batch " << variants[i]->batch());
        const Image img = variants[i]->result();
        REQUIRE(img.rgba.size() == reference.rgba.size());
        float worst = 0;
        for (std::size_t j = 0; j < img.rgba.size(); ++j)
            worst = std::max(worst, std::abs(img.rgba[j] - reference.rgba[j]));
        if (!equal_weights) {
            CHECK(worst == 0.0f); // the same additions in the same order (accumulator.md)
        } else {
            // Each path rounds at most twice per pass (term and sum); every rounding is at
            // most 2^-24 of a partial sum, which is at most sum |w| (values <= 1), so they
            // differ by at most 2 * (passes + passes) * 2^-24 * sum |w| (about 4.4e-6 here).
            const double bound = 2.0 * (passes + passes) * std::ldexp(1.0, -24) * sum_abs_weight;
            CHECK(worst <= bound);
            // The required tolerance for batched vs unbatched sums; measured 4.8e-7 (4 ulps of
            // values near 1) on llvmpipe.
            CHECK(worst <= 1e-6);
        }
    }
}

TEST_CASE("the GL 3.0 blend path gives the imageLoad path's bits", "[gl][accum]") {
    // The same passes and weights into FloatFbo and FloatBlend with the same batch: both round
    // the same float operations in the same order (accumulator.md), so the sums must agree bit
    // for bit, batch by batch and for both weightings. Needs GL 4.2 for the imageLoad side
    // (llvmpipe); on softpipe the blend path is checked against the models above alone.
    const bool equal_weights = GENERATE(false, true);
    const bool negative_first = GENERATE(false, true); // a first term of -0 where v = 0
    const int batch = GENERATE(1, 5, 16, 0);
    INFO((equal_weights ? "equal weights" : "different weights")
         << (negative_first ? ", the first weight negative" : "") << ", batch option " << batch);
    if (equal_weights && negative_first) return; // equal weights have no negative one
    const Scene scene = random_triangles_scene(64, 48, 300, 7, 12.0);
    auto ctx = make_context(scene.width, scene.height);
    std::vector<std::unique_ptr<Accumulator>> both;
    both.push_back(
        make_float(*ctx, scene.width, scene.height, {.batch = batch}, AccumPath::FloatFbo));
    if (!both.back()) return;
    both.push_back(
        make_float(*ctx, scene.width, scene.height, {.batch = batch}, AccumPath::FloatBlend));
    REQUIRE(both.back());
    REQUIRE(both[0]->batch() == both[1]->batch()); // the same batch boundaries
    accumulate_scene(*ctx, scene, both, equal_weights, negative_first);
    const Image image_load = both[0]->result(), blend = both[1]->result();
    float mean = 0;
    for (float c : blend.rgba)
        mean += c;
    CHECK(mean / float(blend.rgba.size()) > 0.05f); // the scene really drew something
    const std::vector<std::uint32_t> a = bits_of(image_load), b = bits_of(blend);
    REQUIRE(a.size() == b.size());
    std::size_t differ = 0, first = a.size();
    for (std::size_t i = 0; i < a.size(); ++i)
        if (a[i] != b[i]) {
            ++differ;
            first = std::min(first, i);
        }
    INFO("first difference at float " << first << ": "
                                      << image_load.rgba[std::min(first, a.size() - 1)] << " vs "
                                      << blend.rgba[std::min(first, a.size() - 1)]);
    CHECK(differ == 0);
}
