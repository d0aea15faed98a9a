#include "app/sample_app.h"

#include "app/tool_main.h"
#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/json_text.h"
#include "core/memory.h"
#include "gl/caps.h"
#include "gl/framebuffer.h"
#include "gl/functions.h"
#include "gl/scene_renderer.h"
#include "image/compare.h"
#include "scene/builtin.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string_view>
#include <utility>

namespace aa {

SampleApp::SampleApp(std::string name, std::string description)
    : name_(std::move(name)), cli_(std::move(description), name_) {
    cli_.add_option("--backend", opt_.backend, "GL backend: osmesa or egl")
        ->check(CLI::IsMember({"osmesa", "egl"}));
    cli_.add_option("--device", opt_.device, "EGL device: index or name substring");
    cli_.add_option("--scene", opt_.scene_file, "scene file (JSON; see README)");
    cli_.add_option("--builtin", opt_.builtin, "built-in scene instead of the default")
        ->check(CLI::IsMember(builtin_scene_names()));
    cli_.add_option("--out", opt_.out, "output image (.png or .exr)");
    cli_.add_option("--ref-out", opt_.ref_out, "write the reference image (.png or .exr)");
    cli_.add_option("--diff-out", opt_.diff_out,
                    "write a heatmap of |out - reference| (fixed scale: white at 0.25, black at "
                    "or under half an 8-bit step)");
    cli_.add_option("--aliased-out", opt_.aliased_out, "write the one-sample (aliased) image");
    cli_.add_option("--prediction-out", opt_.prediction_out,
                    "write the emulation's prediction of the GL image");
    cli_.add_flag("--keep-alpha", opt_.keep_alpha,
                  "write the framebuffer's alpha into the images (default: alpha 1, the RGB a "
                  "display shows)");
    cli_.add_flag("--json", opt_.json, "print one line of JSON");
    cli_.add_flag("--caps", opt_.caps, "print the capability probe of the backend and exit");
    cli_.add_flag("--check", opt_.check, "exit 1 if GL output misses the predicted image");
    cli_.add_option("--repeat", opt_.repeat, "timed frames (median reported)")
        ->capture_default_str()
        ->check(IntegerIn(1, 1000));
    cli_.add_option("--threads", opt_.threads, "reference threads (0 = all cores)")
        ->capture_default_str()
        ->check(IntegerIn(0, 256));
    cli_.get_formatter()->column_width(28);
}

gl::Backend SampleApp::backend() const {
    if (!opt_.backend.empty()) return gl::parse_backend(opt_.backend);
    // OSMesa where it is built: the only backend with the book's accumulation buffer.
    return gl::backend_compiled_in(gl::Backend::OSMesa) ? gl::Backend::OSMesa : gl::Backend::EGL;
}

std::optional<ref::EmulateOptions>
SampleApp::emulation(gl::Context& ctx, gl::DrawTarget passes_target, ref::Geometry geometry) const {
    // Both facts measured by drawing into the target the passes use: the rule may differ
    // between an FBO and the window (softpipe), and GL_SUBPIXEL_BITS may not be what the
    // rasterizer does (softpipe reports 4 and snaps nothing).
    const gl::FillRule rule = gl::probe_fill_rule(ctx, passes_target);
    const int snap_bits = gl::probe_snap_bits(ctx, passes_target, rule);
    std::string why;
    if (!rule.consistent())
        why = "the driver's rule for samples on edges is '" + rule.name() + "'";
    else if (snap_bits < 0)
        why = "the driver's vertex snapping follows no 1/2^b pixel grid";
    if (!why.empty()) {
        // --check promises a verdict: without a model there is none, so the run is skipped
        // (exit 77, "SKIP: <sample>: cannot predict: ..."). Without --check the image is
        // still worth having.
        if (opt_.check) throw Unavailable("cannot predict: " + why);
        std::fprintf(stderr, "%s: cannot predict: %s: no emulation prediction\n", name_.c_str(),
                     why.c_str());
        return std::nullopt;
    }
    ref::EmulateOptions eo;
    eo.fill_rule =
        rule.top_edge_inside
            ? (rule.left_edge_inside ? ref::FillRule::TopLeft : ref::FillRule::TopRight)
            : (rule.left_edge_inside ? ref::FillRule::BottomLeft : ref::FillRule::BottomRight);
    eo.subpixel_bits = snap_bits; // 0: unsnapped
    eo.geometry = geometry;
    eo.pass_quantization_bits = 8; // every pass or sample lands in an RGBA8 colour buffer
    eo.threads = opt_.threads;
    return eo;
}

Scene SampleApp::scene(const std::function<Scene()>& sample_default) const {
    if (!opt_.scene_file.empty()) return load_scene(opt_.scene_file);
    if (!opt_.builtin.empty()) return builtin_scene(opt_.builtin);
    return sample_default();
}

std::unique_ptr<gl::Context> SampleApp::context(const Scene& scene, const FrameNeeds& needs,
                                                bool accum_buffer) const {
    require_memory(scene, needs);
    {
        // The driver's limits on a small context, dropped before the frame's own.
        gl::ContextConfig probe_config;
        probe_config.backend = backend();
        probe_config.width = probe_config.height = 16;
        probe_config.device = opt_.device;
        require_frame(*gl::create_context(probe_config), needs);
    }
    gl::ContextConfig config;
    config.backend = backend();
    config.width = scene.width;
    config.height = scene.height;
    config.accum_buffer = accum_buffer;
    config.device = opt_.device;
    return gl::create_context(config);
}

std::vector<double> SampleApp::time_frames(const std::function<void()>& frame) const {
    frame(); // warm-up: shader compilation, buffer allocation, first-touch of memory
    std::vector<double> ms;
    for (int k = 0; k < opt_.repeat; ++k) {
        auto t0 = std::chrono::steady_clock::now();
        frame();
        auto t1 = std::chrono::steady_clock::now();
        ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    }
    return ms;
}

void SampleApp::set_reference(Outcome& o, const Scene& scene, const Filter& filter) const {
    ref::ExactResult exact = ref::render_exact(scene, {.threads = opt_.threads});
    o.edge_mask = std::move(exact.edge_mask);
    if (filter.kind == FilterKind::Box) {
        o.reference = std::move(exact.image);
        o.reference_kind = "exact-box";
    } else {
        o.reference = ref::render_filtered(scene, filter, {.threads = opt_.threads});
        o.reference_kind = "filtered-" + filter.name();
    }
}

namespace {

// The common outputs, with the flag that names each in messages.
std::vector<std::pair<std::string, std::string>> output_flags(const CommonOptions& o) {
    return {{"--out", o.out},
            {"--ref-out", o.ref_out},
            {"--diff-out", o.diff_out},
            {"--aliased-out", o.aliased_out},
            {"--prediction-out", o.prediction_out}};
}

std::string gib(double bytes) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.1f GiB", bytes / double(1 << 30));
    return buf;
}

} // namespace

double SampleApp::estimated_bytes(const Scene& scene, const FrameNeeds& needs) const {
    // What every sample holds per output pixel: RGBA float images (the output, the exact
    // reference and its coverage work, the prediction and the diff) of 16 bytes each, and the
    // emulation's per-thread accumulators. An upper bound: the peak resident memory of a 2048^2
    // run less that of a 64^2 run, per pixel, measured 178 (accum_jitter fbo; estimated 236),
    // 88 (legacy; 144) and 222 (overdraw --factor 4; 272) bytes on llvmpipe (README, "Limits").
    constexpr double kAppBytesPerPixel = 112.0;
    const double pixels = double(scene.width) * double(scene.height);
    return pixels * (kAppBytesPerPixel + needs.gl_bytes_per_pixel);
}

void SampleApp::require_memory(const Scene& scene, const FrameNeeds& needs) const {
    const double need = estimated_bytes(scene, needs);
    const double have = memory_available_bytes();
    if (need > have)
        throw Unavailable("a " + std::to_string(scene.width) + "x" + std::to_string(scene.height) +
                          " scene needs about " + gib(need) + " of memory; " + gib(have) +
                          " is available");
}

void SampleApp::require_frame(gl::Context& ctx, const FrameNeeds& needs) const {
    const auto& gl = ctx.gl();
    GLint viewport[2] = {0, 0};
    gl.GetIntegerv(GL_MAX_VIEWPORT_DIMS, viewport);
    const int renderbuffer = gl::max_renderbuffer_size(ctx), texture = gl::max_texture_size(ctx);
    const struct {
        const char* name;
        int w, h;
    } limits[] = {{"GL_MAX_VIEWPORT_DIMS", viewport[0], viewport[1]},
                  {"GL_MAX_RENDERBUFFER_SIZE", renderbuffer, renderbuffer},
                  {"GL_MAX_TEXTURE_SIZE", texture, texture}};
    for (const auto& l : limits)
        if (needs.width > l.w || needs.height > l.h)
            throw Unavailable("a " + std::to_string(needs.width) + "x" +
                              std::to_string(needs.height) + " frame exceeds this driver's " +
                              l.name + " (" + std::to_string(l.w) + "x" + std::to_string(l.h) +
                              ")");
    if (needs.float_width > 0 && needs.float_height > 0) {
        // llvmpipe refuses a texture over 2 GiB (Mesa 22.3: 32-bit offsets; GL_OUT_OF_MEMORY,
        // "image too large"), so an RGBA32F target stops at 11585^2 although its size limits
        // say 16384: create one and drop it. Any failure here is the driver's refusal.
        try {
            gl::Framebuffer probe(ctx, {.width = needs.float_width,
                                        .height = needs.float_height,
                                        .color = gl::ColorFormat::RGBA32F,
                                        .depth = false,
                                        .color_texture = true});
        } catch (const std::exception& e) {
            throw Unavailable("the driver has no " + std::to_string(needs.float_width) + "x" +
                              std::to_string(needs.float_height) + " float target: " + e.what());
        }
        ctx.bind_default_framebuffer();
    }
}

Judgement SampleApp::judge(const Outcome& o) const {
    Judgement j;
    j.reference = compare_images(o.image, o.reference, &o.edge_mask);
    if (o.prediction) {
        j.prediction = compare_images(o.image, *o.prediction);
        j.fraction_within = fraction_within(o.image, *o.prediction, o.prediction_tolerance);
        j.prediction_ok = j.fraction_within >= o.prediction_min_fraction;
    }
    // AA_FAULT=check-miss: the prediction counts as missed whatever the images say. A test hook
    // (tests/output_files.py): what a failing --check leaves on disk, on drivers that never miss.
    if (const char* fault = std::getenv("AA_FAULT");
        fault && std::string_view(fault) == "check-miss")
        j.prediction_ok = false;
    return j;
}

Image SampleApp::aliased_image(gl::Context& ctx, const Scene& scene) const {
    gl::SceneRenderer renderer(ctx, scene);
    gl::Framebuffer target(ctx, {.width = scene.width,
                                 .height = scene.height,
                                 .color = gl::ColorFormat::RGBA8,
                                 .depth = true});
    target.bind();
    renderer.clear();
    renderer.draw();
    return target.read_rgba();
}

Image SampleApp::predicted_aliased(gl::Context& ctx, const Scene& scene) const {
    // aliased_image draws into an RGBA8 FBO: its rule and snapping (emulation() measures them;
    // with --check and no model it throws Unavailable, as the prediction built on this would
    // have none).
    if (auto eo = emulation(ctx, gl::DrawTarget::Fbo, ref::Geometry::Fixed)) {
        const ref::Sample centre{{0.5, 0.5}, 1.0, 0.0};
        return ref::render_emulated(scene, std::span(&centre, 1), *eo);
    }
    return ref::render_exact(scene, {.threads = opt_.threads}).image;
}

void SampleApp::write_outputs(const Outcome& o, const std::optional<Image>& aliased) const {
    OutputFiles files;
    for (const auto& [flag, path] : output_flags(opt_))
        if (!path.empty()) files.add(flag, path);
    auto put = [&](const std::string& path, const Image& image) {
        if (path.empty()) return;
        const std::vector<unsigned char> bytes = encode_image(path, image);
        files.stage(path, {reinterpret_cast<const char*>(bytes.data()), bytes.size()});
    };
    // A display shows a framebuffer's RGB and ignores its alpha, which a scene's colours set but
    // nothing blends with (README, "Output files"): the files hold alpha 1 so that a viewer shows
    // them as the framebuffer looks, unless --keep-alpha.
    auto shown = [&](const Image& image) {
        if (opt_.keep_alpha) return image;
        Image opaque = image;
        for (std::size_t i = 3; i < opaque.rgba.size(); i += 4)
            opaque.rgba[i] = 1.0f;
        return opaque;
    };
    put(opt_.out, shown(o.image));
    put(opt_.ref_out, shown(o.reference));
    if (!opt_.diff_out.empty())
        put(opt_.diff_out, diff_heatmap(o.image, o.reference, kDiffFullScale, kDiffNoiseFloor));
    if (aliased) put(opt_.aliased_out, shown(*aliased));
    if (o.prediction) put(opt_.prediction_out, shown(*o.prediction));
    files.commit();
}

nlohmann::json SampleApp::result_json(const Outcome& o, const Judgement& jd, const Scene& scene,
                                      const gl::Context& ctx) const {
    nlohmann::json j;
    j["sample"] = name_;
    j["technique"] = o.technique;
    j["settings"] = o.settings;
    j["scene"] = scene.name;
    j["width"] = scene.width;
    j["height"] = scene.height;
    j["backend"] = gl::to_string(ctx.backend());
    j["renderer"] = ctx.renderer();
    j["samples"] = o.samples_per_pixel;
    j["frame_ms"] = median(o.frame_ms);
    j["frame_ms_all"] = o.frame_ms;
    j["reference"] = o.reference_kind;
    j["metrics"] = to_json(jd.reference);
    if (jd.prediction)
        j["prediction"] = {
            {"max_abs", jd.prediction->all.max_abs},     {"rmse", jd.prediction->all.rmse},
            {"tolerance", o.prediction_tolerance},       {"fraction_within", jd.fraction_within},
            {"min_fraction", o.prediction_min_fraction}, {"pass", jd.prediction_ok}};
    if (!opt_.out.empty()) j["out"] = opt_.out;
    // The --diff-out heatmap's fixed colour scale: the error shown white, and the largest one
    // still shown black.
    j["diff_scale"] = kDiffFullScale;
    j["diff_noise_floor"] = kDiffNoiseFloor;
    // The scene's name (a file's stem), the paths and the driver's strings may hold bytes that
    // are not UTF-8: replaced here (core/json_text.h), so that a sample dumping this itself
    // cannot throw after its images are written.
    return utf8_json(j);
}

void SampleApp::print_result(const Outcome& o, const Judgement& jd, const Scene& scene,
                             const gl::Context& ctx) const {
    if (opt_.json) {
        std::cout << json_text(result_json(o, jd, scene, ctx)) << std::endl;
        return;
    }
    const Comparison& cmp = jd.reference;
    std::printf("%s on %s (%s): %d samples/pixel, %.2f ms/frame\n", o.technique.c_str(),
                gl::to_string(ctx.backend()).c_str(), ctx.renderer().c_str(), o.samples_per_pixel,
                median(o.frame_ms));
    std::printf("  vs %s reference: rmse %.5f (edge %.5f), max %.4f at (%d,%d)\n",
                o.reference_kind.c_str(), cmp.all.rmse, cmp.edge.rmse, cmp.all.max_abs,
                cmp.all.max_x, cmp.all.max_y);
    if (jd.prediction)
        std::printf("  vs emulation: %.2f%% of pixels within %.4f (need %.0f%%): %s\n",
                    100.0 * jd.fraction_within, o.prediction_tolerance,
                    100.0 * o.prediction_min_fraction, jd.prediction_ok ? "ok" : "MISMATCH");
}

int SampleApp::exit_status(const Judgement& jd) const {
    if (opt_.check && !jd.prediction_ok) {
        std::fprintf(stderr, "%s: GL output does not match the emulation prediction\n",
                     name_.c_str());
        return kExitFailure;
    }
    return kExitOk;
}

int SampleApp::finish(const Outcome& o, const Scene& scene, gl::Context& ctx) const {
    // --check promises a verdict: a run that reached here with nothing to judge against is
    // skipped (exit 77) before any file is written, never passed.
    if (opt_.check && !o.prediction)
        throw Unavailable("cannot predict: no emulation of " + o.technique +
                          " with these settings, nothing to judge the image against");
    const Judgement jd = judge(o);
    std::optional<Image> aliased;
    if (!opt_.aliased_out.empty()) aliased = aliased_image(ctx, scene);
    write_outputs(o, aliased);
    print_result(o, jd, scene, ctx);
    return exit_status(jd);
}

int SampleApp::run(int argc, char** argv, const std::function<int(SampleApp&)>& body) {
    retain_freed_memory(); // frame times must not depend on what ran before (core/memory.h)
    return tool_main(name_, [&] {
        parse_cli(cli_, argc, argv);
        // Fail fast on output paths, before any rendering: each must be writable and name a
        // file of its own (write_outputs checks again when it writes).
        OutputFiles outputs;
        for (const auto& [flag, path] : output_flags(opt_)) {
            if (path.empty()) continue;
            format_for_path(path);
            outputs.add(flag, path);
        }
        if (!opt_.scene_file.empty() && !opt_.builtin.empty())
            throw BadInput("--scene and --builtin are exclusive");
        if (opt_.caps) {
            gl::ContextConfig config;
            config.backend = backend();
            config.width = config.height = 64;
            config.accum_buffer = true;
            config.device = opt_.device;
            auto ctx = gl::create_context(config);
            std::cout << json_text(gl::to_json(gl::probe_caps(*ctx)), opt_.json ? -1 : 2)
                      << std::endl;
            return kExitOk;
        }
        return body(*this);
    });
}

} // namespace aa
