// The accumulation buffer, both paths, against exact models of their arithmetic.
#include <catch2/catch.hpp>

#include "core/errors.h"
#include "gl/accumulator.h"
#include "gl/backends.h"
#include "gl/context.h"
#include "gl/functions.h"
#include "gl/scene_renderer.h"
#include "scene/builtin.h"
#include "scene/jitter.h"
#include "test_gl_common.h"

#include <algorithm>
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
    CHECK(to_string(AccumPath::FloatFbo) == "fbo");
    CHECK_THROWS_AS(parse_accum_path("float"), BadInput);
}

TEST_CASE("legacy glAccum: OSMesa's 16-bit buffer, or Unavailable on EGL", "[gl][accum]") {
    const int w = 8, h = 4;
    if (backend() == Backend::EGL) {
        auto ctx = make_context(w, h);
        try {
            Accumulator acc(*ctx, AccumPath::Legacy, w, h);
            FAIL("no exception");
        } catch (const Unavailable& e) {
            CHECK(std::string(e.what()) == "egl has no accumulation buffer: use --accum fbo");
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

// The float path's configurations: batch 1 (one layer, one add per pass), 3 (does not divide
// 256), 16 and 0 (the default batch). A context below GL 4.2 throws Unavailable: skipped.
std::unique_ptr<Accumulator> make_float(Context& ctx, int w, int h, AccumOptions o) {
    try {
        return std::make_unique<Accumulator>(ctx, AccumPath::FloatFbo, w, h, o);
    } catch (const Unavailable& e) {
        WARN("skipped: " << e.what());
        return nullptr;
    }
}

TEST_CASE("float FBO accumulation: 256 passes of 1/256 sum exactly as float32 does",
          "[gl][accum]") {
    const int batch = GENERATE(1, 3, 16, 0);
    INFO("batch option " << batch);
    const int w = 6, h = 3;
    auto ctx = make_context(w, h);
    auto made = make_float(*ctx, w, h, AccumOptions{.batch = batch});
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
    const int batch = GENERATE(1, 2, 0);
    INFO("batch option " << batch);
    auto ctx = make_context(4, 4);
    auto made = make_float(*ctx, 4, 4, AccumOptions{.batch = batch});
    if (!made) return;
    Accumulator& acc = *made;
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
    acc.reset();
    CHECK(acc.result().at(2, 2).r == 0.0f);
}

TEST_CASE("batched accumulation: the batch used, reset() and result() in mid-batch",
          "[gl][accum]") {
    const int w = 4, h = 2;
    auto ctx = make_context(w, h);
    if (!ctx->gl_at_least(4, 2)) {
        WARN("skipped: the float path needs GL 4.2, this context has " << ctx->gl_version());
        return;
    }
    SECTION("the default is kDefaultAccumBatch, capped by the image units") {
        GLint fragment_images = 0, images = 0;
        ctx->gl().GetIntegerv(GL_MAX_FRAGMENT_IMAGE_UNIFORMS, &fragment_images);
        ctx->gl().GetIntegerv(GL_MAX_IMAGE_UNITS, &images);
        const int cap = std::min({int(fragment_images), int(images)}) - 1; // one for the sum
        const Accumulator automatic(*ctx, AccumPath::FloatFbo, w, h);
        CHECK(automatic.batch() == std::min(kDefaultAccumBatch, cap));
        const Accumulator many(*ctx, AccumPath::FloatFbo, w, h, {.batch = 1000});
        CHECK(many.batch() == std::min(cap, 64)); // kMaxBatch keeps the 16-bit lanes exact
        const Accumulator one(*ctx, AccumPath::FloatFbo, w, h, {.batch = 1});
        CHECK(one.batch() == 1);
    }
    Accumulator acc(*ctx, AccumPath::FloatFbo, w, h, {.batch = 4});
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
    auto ctx = make_context(4, 4);
    const auto& gl = ctx->gl();
    auto made = make_float(*ctx, 4, 4, AccumOptions{.batch = 3});
    if (!made) return;
    Accumulator& acc = *made;
    GLuint tex = 0;
    gl.GenTextures(1, &tex);
    gl.ActiveTexture(GL_TEXTURE2);
    gl.BindTexture(GL_TEXTURE_2D, tex);
    gl.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, 4, 4, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
    // Image unit 1, which the imageLoad reader uses for layer 1.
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
    gl.ColorMask(GL_TRUE, GL_FALSE, GL_TRUE, GL_TRUE);
    for (int i = 0; i < 4; ++i) { // one batch of 3 issued by add(), one more by result()
        acc.begin_pass();
        acc.add(0.25);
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
        acc.add(0.25);
        gl.Disable(GL_SCISSOR_TEST);
        gl.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    }
    gl.Enable(GL_SCISSOR_TEST);
    gl.ColorMask(GL_TRUE, GL_FALSE, GL_TRUE, GL_TRUE);
    const Image img = acc.result();
    CHECK(img.at(3, 3).g == 1.0f); // 4 x 0.25 x 255/255, each step exact in float
    GLint active = 0, bound = 0, src = 0, dst = 0;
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

TEST_CASE("batched accumulation of a rendered scene equals the unbatched one", "[gl][accum]") {
    // A real scene (depth test, many edges) with 37 jittered passes: 37 is prime, so no batch
    // divides it. Two weightings: all weights different (one negative), which every batch adds
    // term by term, and all equal, which batches sum as integers.
    const bool equal_weights = GENERATE(false, true);
    INFO((equal_weights ? "equal weights" : "different weights"));
    const Scene scene = random_triangles_scene(64, 48, 300, 7, 12.0);
    auto ctx = make_context(scene.width, scene.height);
    SceneRenderer renderer(*ctx, scene);
    const int passes = 37;
    std::vector<std::unique_ptr<Accumulator>> variants;
    for (int batch : {1, 0, 5, 16})
        if (auto acc = make_float(*ctx, scene.width, scene.height, {.batch = batch}))
            variants.push_back(std::move(acc));
    if (variants.empty()) return;
    REQUIRE(variants[0]->batch() == 1);
    double sum_abs_weight = 0;
    for (int k = 0; k < passes; ++k) {
        const glm::dvec2 position((k * 0.618034) - std::floor(k * 0.618034), (k + 0.5) / passes);
        const double weight = equal_weights ? 1.0 / passes
                              : k == 11     ? -0.1
                                            : (1.1 + 0.01 * k) / (passes - 1);
        sum_abs_weight += std::abs(weight);
        const glm::dmat4 projection =
            jittered_projection(scene.projection, shift_for_sample_position(position), scene.width,
                                scene.height)
                .matrix();
        for (auto& acc : variants) {
            acc->begin_pass();
            renderer.clear(scene);
            renderer.draw(projection);
            acc->add(weight);
        }
    }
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
            // The tolerance for batched vs unbatched sums; measured 4.8e-7 (4 ulps of
            // values near 1) on llvmpipe.
            CHECK(worst <= 1e-6);
        }
    }
}
