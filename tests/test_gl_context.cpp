// Contexts, errors, framebuffers and the capability probe.
#include <catch2/catch.hpp>

#include "core/errors.h"
#include "gl/caps.h"
#include "gl/context.h"
#include "gl/error.h"
#include "gl/framebuffer.h"
#include "gl/functions.h"
#include "gl/scene_renderer.h"
#include "test_gl_common.h"

#include <nlohmann/json.hpp>

using namespace aa;
using namespace aa::gl;
using aa::gl::test::backend;
using aa::gl::test::byte_of;
using aa::gl::test::make_context;

TEST_CASE("names of backends, colour formats parse and reject", "[gl]") {
    CHECK(parse_backend("osmesa") == Backend::OSMesa);
    CHECK(parse_backend("EGL") == Backend::EGL);
    CHECK(to_string(Backend::OSMesa) == "osmesa");
    CHECK_THROWS_AS(parse_backend("glx"), BadInput);
    CHECK(parse_color_format("rgba16f") == ColorFormat::RGBA16F);
    CHECK_THROWS_AS(parse_color_format("rgb565"), BadInput);
}

TEST_CASE("a context reports its renderer and size", "[gl]") {
    auto ctx = make_context(40, 30);
    CHECK(ctx->backend() == backend());
    CHECK_FALSE(ctx->renderer().empty());
    CHECK_FALSE(ctx->vendor().empty());
    CHECK_FALSE(ctx->device_name().empty());
    CHECK(ctx->gl_at_least(3, 3)); // create_context refuses anything older
    CHECK(ctx->width() == 40);
    CHECK(ctx->height() == 30);
    CHECK_FALSE(ctx->has_accum_buffer()); // not asked for
    INFO(ctx->renderer() << " / " << ctx->gl_version());
    // A compatibility profile was asked for (glAccum, smooth points): the profile mask says so
    // on every driver (Mesa also writes "Compatibility Profile" in GL_VERSION, NVIDIA does not).
    GLint mask = 0;
    ctx->gl().GetIntegerv(GL_CONTEXT_PROFILE_MASK, &mask);
    CHECK((mask & GL_CONTEXT_COMPATIBILITY_PROFILE_BIT) != 0);
}

TEST_CASE("the clear colour reads back exactly from the default framebuffer", "[gl]") {
    auto ctx = make_context(17, 9); // odd sizes: row padding would show up
    ctx->bind_default_framebuffer();
    const auto& gl = ctx->gl();
    // Multiples of 1/255 convert to RGBA8 without rounding ambiguity.
    gl.ClearColor(51 / 255.f, 102 / 255.f, 153 / 255.f, 204 / 255.f);
    gl.Clear(GL_COLOR_BUFFER_BIT);
    Image img = read_rgba(*ctx, 0, 0, 17, 9, ColorFormat::RGBA8);
    REQUIRE(img.width == 17);
    REQUIRE(img.height == 9);
    for (int y = 0; y < 9; ++y)
        for (int x = 0; x < 17; ++x) {
            const glm::vec4 c = img.at(x, y);
            REQUIRE(c.r == 51 / 255.f); // read_rgba promises exactly v / 255
            REQUIRE(c.g == 102 / 255.f);
            REQUIRE(c.b == 153 / 255.f);
            REQUIRE(c.a == 204 / 255.f);
        }
}

TEST_CASE("an FBO round-trips a known image exactly", "[gl]") {
    auto ctx = make_context(8, 8);
    const auto& gl = ctx->gl();
    const int w = 13, h = 7;
    SECTION("RGBA8") {
        Framebuffer fb(*ctx, {.width = w,
                              .height = h,
                              .samples = 1,
                              .color = ColorFormat::RGBA8,
                              .depth = false,
                              .color_texture = true});
        std::vector<std::uint8_t> bytes(std::size_t(w) * h * 4);
        for (std::size_t i = 0; i < bytes.size(); ++i)
            bytes[i] = std::uint8_t((i * 37 + 11) % 256);
        gl.BindTexture(GL_TEXTURE_2D, fb.color_texture());
        gl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
        gl.TexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, bytes.data());
        gl.BindTexture(GL_TEXTURE_2D, 0);
        ctx->check();
        Image img = fb.read_rgba();
        // Uploaded rows go bottom row first, as the Image keeps them.
        for (std::size_t i = 0; i < bytes.size(); ++i)
            REQUIRE(img.rgba[i] == bytes[i] / 255.f);
    }
    SECTION("RGBA32F") {
        Framebuffer fb(*ctx, {.width = w,
                              .height = h,
                              .samples = 1,
                              .color = ColorFormat::RGBA32F,
                              .depth = false,
                              .color_texture = true});
        std::vector<float> values(std::size_t(w) * h * 4);
        for (std::size_t i = 0; i < values.size(); ++i)
            values[i] = float(i) * 0.0371f - 1.5f;
        gl.BindTexture(GL_TEXTURE_2D, fb.color_texture());
        gl.TexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, w, h, GL_RGBA, GL_FLOAT, values.data());
        gl.BindTexture(GL_TEXTURE_2D, 0);
        ctx->check();
        Image img = fb.read_rgba();
        for (std::size_t i = 0; i < values.size(); ++i)
            REQUIRE(img.rgba[i] == values[i]);
    }
    SECTION("multisampled: read_rgba resolves") {
        if (max_samples(*ctx) < 4) { // softpipe: GL_MAX_SAMPLES 1
            WARN("GL_MAX_SAMPLES is " << max_samples(*ctx) << ": no 4x resolve test");
            return;
        }
        Framebuffer fb(
            *ctx,
            {.width = w, .height = h, .samples = 4, .color = ColorFormat::RGBA8, .depth = true});
        CHECK(fb.multisampled());
        fb.bind();
        gl.ClearColor(10 / 255.f, 20 / 255.f, 30 / 255.f, 1.f);
        gl.Clear(GL_COLOR_BUFFER_BIT);
        Image img = fb.read_rgba();
        CHECK(byte_of(img.at(12, 6).r) == 10); // all samples equal: the resolve is exact
        CHECK(byte_of(img.at(0, 0).b) == 30);
    }
}

TEST_CASE("FBO limits are refused with Unavailable", "[gl]") {
    auto ctx = make_context(8, 8);
    const int max_n = max_samples(*ctx);
    const int max_size = max_renderbuffer_size(*ctx);
    CHECK(max_size >= 1024); // GL 3.3 guarantees 1024
    CHECK_THROWS_AS(Framebuffer(*ctx, {8, 8, max_n + 1}), Unavailable);
    CHECK_THROWS_AS(Framebuffer(*ctx, {max_size + 1, 8}), Unavailable);
    CHECK_THROWS_AS(Framebuffer(*ctx, {0, 8}), Unavailable);
}

TEST_CASE("multisample positions are queried, not assumed", "[gl]") {
    auto ctx = make_context(8, 8);
    const int max_n = max_samples(*ctx);
    if (max_n < 4) {
        WARN("GL_MAX_SAMPLES is " << max_n << ": no 4x test");
        return;
    }
    Framebuffer fb(
        *ctx, {.width = 8, .height = 8, .samples = 4, .color = ColorFormat::RGBA8, .depth = false});
    CHECK(fb.samples() >= 4); // GL may give more than requested, never fewer
    const auto pos = sample_positions(fb);
    REQUIRE(int(pos.size()) == fb.samples());
    for (auto p : pos) {
        CHECK(p.x >= 0.f);
        CHECK(p.x < 1.f);
        CHECK(p.y >= 0.f);
        CHECK(p.y < 1.f);
    }
    if (ctx->is_llvmpipe()) {
        // lp_rast.c's lp_sample_pos_4x (Mesa 22.3), also measured here with glGetMultisamplefv.
        const glm::vec2 expected[4] = {
            {.375f, .125f}, {.875f, .375f}, {.125f, .625f}, {.625f, .875f}};
        REQUIRE(pos.size() == 4);
        for (int i = 0; i < 4; ++i) {
            CHECK(pos[i].x == expected[i].x);
            CHECK(pos[i].y == expected[i].y);
        }
        // llvmpipe has 0, 1 and 4 samples only: 2 becomes 4 (measured).
        Framebuffer two(
            *ctx,
            {.width = 8, .height = 8, .samples = 2, .color = ColorFormat::RGBA8, .depth = false});
        CHECK(two.samples() == 4);
    }
}

TEST_CASE("GL errors throw GLError naming the error and the call site", "[gl]") {
    auto ctx = make_context(8, 8);
    const auto& gl = ctx->gl();
    ctx->check();      // nothing pending: no throw
    gl.Enable(0x7FFF); // not a capability
    try {
        ctx->check();
        FAIL("check() did not throw");
    } catch (const GLError& e) {
        CHECK(e.code == GL_INVALID_ENUM);
        CHECK(e.name == "GL_INVALID_ENUM");
        CHECK(std::string(e.what()).find("GL_INVALID_ENUM") != std::string::npos);
        CHECK(e.call_site.find("test_gl_context.cpp") != std::string::npos);
    }
    ctx->check(); // the flag was consumed
    SECTION("an invalid operation, with the driver's debug message where KHR_debug exists") {
        // No accumulation buffer was asked for: glAccum is an invalid operation (GL 4.5 compat
        // spec 17.4.5), on EGL exactly as the samples' legacy path would meet it.
        ctx->bind_default_framebuffer();
        REQUIRE(gl.Accum);
        gl.Accum(GL_ACCUM, 0.5f);
        try {
            ctx->check();
            FAIL("check() did not throw");
        } catch (const GLError& e) {
            CHECK(e.name == "GL_INVALID_OPERATION");
            if (ctx->has_debug_output() && ctx->is_llvmpipe()) {
                // Mesa names the entry point in its message (accum.c: "glAccum(no accum buffer)").
                CHECK(std::string(e.what()).find("glAccum") != std::string::npos);
            }
        }
    }
}

TEST_CASE("the EGL device list and explicit device choice", "[gl]") {
    const auto devices = list_egl_devices();
    for (const auto& d : devices) {
        CHECK_FALSE(d.name.empty());
        CHECK(d.software == (d.extensions.find("EGL_MESA_device_software") != std::string::npos));
    }
    if (backend() != Backend::EGL) return;
    ContextConfig c{Backend::EGL, 8, 8, false, "no-such-device-name"};
    CHECK_THROWS_AS(create_context(c), Unavailable);
    c.device = "999";
    CHECK_THROWS_AS(create_context(c), Unavailable);
    if (!devices.empty()) { // by index, the first device renders
        c.device = std::to_string(devices.front().index);
        auto ctx = create_context(c);
        CHECK(ctx->device_name().find("device 0") != std::string::npos);
    }
}

TEST_CASE("llvmpipe's fill rule for samples exactly on an edge", "[gl]") {
    auto ctx = make_context(64, 64);
    const FillRule fbo = probe_fill_rule(*ctx, DrawTarget::Fbo);
    const FillRule def = probe_fill_rule(*ctx, DrawTarget::DefaultFramebuffer);
    // Any rasterizer must own each on-edge sample exactly once: one of top/bottom, left/right.
    CHECK(fbo.name() != "inconsistent");
    CHECK(def.name() != "inconsistent");
    if (ctx->is_llvmpipe()) {
        // Measured on Mesa 22.3.6 llvmpipe, FBO and OSMesa buffer alike: in GL window coordinates
        // (y up) samples on bottom and left edges are inside (D3D's top-left rule seen in a
        // y-down frame). The reference's GL emulation relies on this.
        CHECK(fbo.name() == "bottom-left");
        CHECK(def.name() == "bottom-left");
    }
}

TEST_CASE("two triangles sharing an edge through pixel centres cover each pixel once", "[gl]") {
    auto ctx = make_context(16, 16);
    Scene s;
    s.width = s.height = 16;
    s.projection = {Projection::Kind::Ortho, 0, 16, 0, 16, -1, 1};
    s.background = {0, 0, 0, 0};
    // The square [2.5, 13.5]^2 split along its diagonal: the diagonal passes through the
    // centres (i + .5, i + .5). Each triangle is drawn alone and coverage is added on the CPU.
    Primitive a, b;
    a.vertices = {{2.5, 2.5, 0}, {13.5, 2.5, 0}, {13.5, 13.5, 0}};
    b.vertices = {{2.5, 2.5, 0}, {13.5, 13.5, 0}, {2.5, 13.5, 0}};
    ctx->bind_default_framebuffer();
    std::vector<int> count(256, 0);
    for (const Primitive& p : {a, b}) {
        Scene one = s;
        one.primitives = {p};
        SceneRenderer single(*ctx, one);
        single.clear();
        single.draw();
        Image img = read_rgba(*ctx, 0, 0, 16, 16, ColorFormat::RGBA8);
        for (int y = 0; y < 16; ++y)
            for (int x = 0; x < 16; ++x)
                count[std::size_t(y * 16 + x)] += img.at(x, y).r > 0;
    }
    // Pixel centres strictly inside the square (columns/rows 3..12) plus, by the fill rule,
    // one of the two outer edges in each direction: every covered pixel exactly once.
    int covered = 0;
    for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 16; ++x) {
            const int n = count[std::size_t(y * 16 + x)];
            INFO("pixel " << x << ", " << y);
            REQUIRE(n <= 1);
            covered += n;
        }
    // 11 x 11 centres lie in the closed square [2.5, 13.5]^2 minus one closed edge per axis:
    // 11 * 11 = 121 (12 x 12 centres, less one row and one column on the excluded edges).
    CHECK(covered == 121);
}

TEST_CASE("the capability probe measures and leaves the context clean", "[gl]") {
    auto ctx = make_context(64, 64, backend() == Backend::OSMesa);
    const Caps caps = probe_caps(*ctx);
    const nlohmann::json j = to_json(caps);
    CHECK(j["renderer"] == ctx->renderer());
    CHECK(j["max_samples"].get<int>() >= 1);
    CHECK(caps.state_restored);
    CHECK_FALSE(to_text(caps).empty());
    CHECK(caps.cpu_vendor != "");
    for (const auto& sc : caps.sample_counts)
        CHECK(sc.actual == int(sc.positions.size()));
    if (caps.max_samples >= 2) {
        CHECK(caps.msaa.fractional());
        CHECK(caps.msaa_after_smooth.fractional()); // the probe did not poison the context
    }
    if (backend() == Backend::OSMesa) {
        CHECK(caps.accum.present);
        CHECK(caps.accum.red_bits == 16); // asked for 16 bits
        CHECK(caps.accum.works);
        CHECK(caps.accum.overflow == "wraps"); // Mesa's accum.c: GLshort sums, no saturation
    } else {
        CHECK_FALSE(caps.accum.present);
        CHECK(caps.accum.error == "GL_INVALID_OPERATION"); // egl_dri2 drops accum configs
    }
    if (ctx->is_llvmpipe()) {
        // Measured facts of Mesa 22.3.6 llvmpipe (see caps.h and the anchors notes).
        CHECK(caps.max_samples == 4);
        CHECK(caps.subpixel_bits == 8);
        CHECK_FALSE(caps.polygon_smooth.fractional()); // no polygon-smooth stage exists
        CHECK(caps.polygon_smooth.enable_accepted);
        CHECK(caps.line_smooth.fractional());
        CHECK_FALSE(caps.point_smooth.fractional()); // round but hard-edged
    }

    // After the probe, a multisampled scene render in the same context still antialiases.
    if (caps.max_samples >= 2) {
        Scene s;
        s.width = s.height = 32;
        s.projection = {Projection::Kind::Ortho, 0, 32, 0, 32, -1, 1};
        Primitive p;
        p.vertices = {{3.3, 2.1, 0}, {28.7, 9.4, 0}, {11.2, 29.6, 0}};
        s.primitives = {p};
        SceneRenderer r(*ctx, s);
        Framebuffer fb(*ctx, {.width = 32,
                              .height = 32,
                              .samples = caps.max_samples,
                              .color = ColorFormat::RGBA8,
                              .depth = true});
        fb.bind();
        r.clear();
        r.draw();
        Image img = fb.read_rgba();
        int partial = 0;
        for (float v : img.rgba)
            partial += v > 0.f && v < 1.f;
        CHECK(partial > 20); // the probe's own triangle has 59 partial pixels at 4x (measured)
    }
}

TEST_CASE("both backends render in one process, switching back and forth", "[.mixed]") {
    if (test::backends().size() < 2) FAIL("run with --backend osmesa,egl");
    std::vector<std::unique_ptr<Context>> ctxs;
    for (Backend b : test::backends()) {
        ContextConfig c;
        c.backend = b, c.width = c.height = 8;
        ctxs.push_back(create_context(c));
    }
    // Each context clears to its own grey; after every switch each must still hold its own.
    for (int round = 0; round < 3; ++round) {
        for (std::size_t i = 0; i < ctxs.size(); ++i) {
            Context& c = *ctxs[i];
            c.bind_default_framebuffer();
            const float v = float(40 * (i + 1) + round) / 255.f;
            c.gl().ClearColor(v, v, v, 1.f);
            c.gl().Clear(GL_COLOR_BUFFER_BIT);
            c.check();
        }
        for (std::size_t i = 0; i < ctxs.size(); ++i) {
            Image img = read_rgba(*ctxs[i], 0, 0, 8, 8, ColorFormat::RGBA8);
            INFO("round " << round << ", " << to_string(ctxs[i]->backend()));
            CHECK(byte_of(img.at(3, 3).r) == int(40 * (i + 1) + round));
        }
    }
    // And a scene drawn in each: a shader pipeline per context, vertex buffers per context.
    Scene s;
    s.width = s.height = 8;
    s.projection = {Projection::Kind::Ortho, 0, 8, 0, 8, -1, 1};
    Primitive p;
    p.vertices = {{0, 0, 0}, {4, 0, 0}, {0, 4, 0}};
    p.color = {1, 0, 0, 1};
    s.primitives = {p};
    std::vector<std::unique_ptr<SceneRenderer>> renderers;
    for (auto& c : ctxs)
        renderers.push_back(std::make_unique<SceneRenderer>(*c, s));
    for (std::size_t i = 0; i < ctxs.size(); ++i) {
        ctxs[i]->bind_default_framebuffer();
        renderers[i]->clear();
        renderers[i]->draw();
    }
    for (std::size_t i = 0; i < ctxs.size(); ++i) {
        Image img = read_rgba(*ctxs[i], 0, 0, 8, 8, ColorFormat::RGBA8);
        INFO(to_string(ctxs[i]->backend()));
        CHECK(img.at(1, 1).r == 1.f);
        CHECK(img.at(6, 6).r == 0.f);
    }
}
