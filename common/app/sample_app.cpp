#include "app/sample_app.h"

#include "app/tool_main.h"
#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/memory.h"
#include "gl/caps.h"
#include "gl/framebuffer.h"
#include "gl/scene_renderer.h"
#include "image/compare.h"
#include "scene/builtin.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>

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
    cli_.add_option("--diff-out", opt_.diff_out, "write a heatmap of |out - reference|");
    cli_.add_option("--aliased-out", opt_.aliased_out, "write the one-sample (aliased) image");
    cli_.add_option("--prediction-out", opt_.prediction_out,
                    "write the emulation's prediction of the GL image");
    cli_.add_flag("--json", opt_.json, "print one line of JSON");
    cli_.add_flag("--caps", opt_.caps, "print the capability probe of the backend and exit");
    cli_.add_flag("--check", opt_.check, "exit 1 if GL output misses the predicted image");
    cli_.add_option("--repeat", opt_.repeat, "timed frames (median reported)")
        ->check(CLI::Range(1, 1000));
    cli_.add_option("--threads", opt_.threads, "reference threads (0 = all cores)")
        ->check(CLI::Range(0, 256));
    cli_.get_formatter()->column_width(28);
}

gl::Backend SampleApp::backend() const {
    if (!opt_.backend.empty()) return gl::parse_backend(opt_.backend);
    // OSMesa where it is built: the only backend with the book's accumulation buffer.
    return gl::backend_compiled_in(gl::Backend::OSMesa) ? gl::Backend::OSMesa : gl::Backend::EGL;
}

std::optional<ref::EmulateOptions>
SampleApp::emulation(gl::Context& ctx, gl::DrawTarget passes_target, ref::Geometry geometry) const {
    const gl::FillRule rule = gl::probe_fill_rule(ctx, passes_target);
    const bool consistent = rule.bottom_edge_inside != rule.top_edge_inside &&
                            rule.left_edge_inside != rule.right_edge_inside;
    if (!consistent || !rule.left_edge_inside) { // the emulation knows top- and bottom-left
        std::fprintf(stderr, "%s: the driver's fill rule is '%s': no emulation prediction\n",
                     name_.c_str(), rule.name().c_str());
        return std::nullopt;
    }
    ref::EmulateOptions eo;
    eo.fill_rule = rule.bottom_edge_inside ? ref::FillRule::BottomLeft : ref::FillRule::TopLeft;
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

std::unique_ptr<gl::Context> SampleApp::context(const Scene& scene, bool accum_buffer) const {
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

void SampleApp::write_optional(const std::string& path, const Image& image) const {
    if (!path.empty()) write_image(path, image);
}

void SampleApp::write_images(const Outcome& o, const Scene& scene, gl::Context& ctx) const {
    write_optional(opt_.out, o.image);
    write_optional(opt_.ref_out, o.reference);
    // Full scale of the heatmap: 1/4 of the range, so an edge error of one sample in four is
    // saturated and smaller ones stay visible. Noise floor: half an 8-bit step (plus float
    // slack), the rounding any 8-bit output has against the float reference.
    if (!opt_.diff_out.empty())
        write_image(opt_.diff_out, diff_heatmap(o.image, o.reference, 0.25, 0.51 / 255.0));
    if (o.prediction) write_optional(opt_.prediction_out, *o.prediction);
    if (!opt_.aliased_out.empty()) {
        gl::SceneRenderer plain(ctx, scene);
        ctx.bind_default_framebuffer();
        plain.clear();
        plain.draw();
        write_image(opt_.aliased_out,
                    gl::read_rgba(ctx, 0, 0, scene.width, scene.height, gl::ColorFormat::RGBA8));
    }
}

SampleApp::Verdict SampleApp::judge(const Outcome& o) const {
    Verdict v;
    v.reference = compare_images(o.image, o.reference, &o.edge_mask);
    if (o.prediction) {
        const Comparison p = compare_images(o.image, *o.prediction);
        const double within = fraction_within(o.image, *o.prediction, o.prediction_tolerance);
        v.prediction_ok = within >= o.prediction_min_fraction;
        v.prediction = {{"max_abs", p.all.max_abs},
                        {"rmse", p.all.rmse},
                        {"tolerance", o.prediction_tolerance},
                        {"fraction_within", within},
                        {"min_fraction", o.prediction_min_fraction},
                        {"pass", v.prediction_ok}};
    }
    return v;
}

nlohmann::json SampleApp::result_json(const Outcome& o, const Verdict& v, const Scene& scene,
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
    j["metrics"] = to_json(v.reference);
    if (!v.prediction.is_null()) j["prediction"] = v.prediction;
    if (!opt_.out.empty()) j["out"] = opt_.out;
    return j;
}

void SampleApp::print(const Outcome& o, const Verdict& v, const nlohmann::json& result,
                      const gl::Context& ctx) const {
    if (opt_.json) {
        std::cout << result.dump() << std::endl;
        return;
    }
    const Comparison& cmp = v.reference;
    std::printf("%s on %s (%s): %d samples/pixel, %.2f ms/frame\n", o.technique.c_str(),
                gl::to_string(ctx.backend()).c_str(), ctx.renderer().c_str(), o.samples_per_pixel,
                median(o.frame_ms));
    std::printf("  vs %s reference: rmse %.5f (edge %.5f), max %.4f at (%d,%d)\n",
                o.reference_kind.c_str(), cmp.all.rmse, cmp.edge.rmse, cmp.all.max_abs,
                cmp.all.max_x, cmp.all.max_y);
    if (!v.prediction.is_null())
        std::printf("  vs emulation: %.2f%% of pixels within %.4f (need %.0f%%): %s\n",
                    100.0 * v.prediction["fraction_within"].get<double>(), o.prediction_tolerance,
                    100.0 * o.prediction_min_fraction, v.prediction_ok ? "ok" : "MISMATCH");
}

int SampleApp::exit_status(const Verdict& v) const {
    if (opt_.check && !v.prediction_ok) {
        std::fprintf(stderr, "%s: GL output does not match the emulation prediction\n",
                     name_.c_str());
        return kExitFailure;
    }
    return kExitOk;
}

int SampleApp::finish(const Outcome& o, const Scene& scene, gl::Context& ctx) const {
    write_images(o, scene, ctx);
    const Verdict v = judge(o);
    print(o, v, result_json(o, v, scene, ctx), ctx);
    return exit_status(v);
}

int SampleApp::run(int argc, char** argv, const std::function<int(SampleApp&)>& body) {
    retain_freed_memory(); // frame times must not depend on what ran before (core/memory.h)
    if (serve::requested(argc, argv)) // one process, many runs (core/serve.h)
        return tool_main(name_, argc, argv, [&](int c, char** v) { return run(c, v, body); });
    return tool_main(name_, [&] {
        parse_cli(cli_, argc, argv);
        // Fail fast on output paths, before any rendering.
        for (const std::string* p :
             {&opt_.out, &opt_.ref_out, &opt_.diff_out, &opt_.aliased_out, &opt_.prediction_out}) {
            if (p->empty()) continue;
            format_for_path(*p);
            check_writable(*p);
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
            std::cout << gl::to_json(gl::probe_caps(*ctx)).dump(opt_.json ? -1 : 2) << std::endl;
            return kExitOk;
        }
        return body(*this);
    });
}

} // namespace aa
