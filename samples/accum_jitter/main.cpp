// accum_jitter — supersampling with the accumulation buffer (book section 10.2.2): the
// technique is technique.cpp; this program maps its flags to Settings and judges the frame.
#include "accum_jitter/technique.h"
#include "app/sample_app.h"
#include "app/tool_main.h"
#include "core/errors.h"
#include "patterns/patterns.h"
#include "reference/reference.h"
#include "scene/builtin.h"

using namespace aa;

namespace {

// What --samples accepts, pattern by pattern, for the help ("book: 2, 3, ...; rooks: any ...").
// (Appended piece by piece: "; " + std::string trips GCC 12's false -Wrestrict, bug 105329.)
std::string pattern_counts_text() {
    std::string text;
    for (const std::string& name : pattern_names()) {
        if (!text.empty()) text += "; ";
        text += name;
        text += ": ";
        text += pattern_count_list(name);
    }
    return text;
}

} // namespace

// Everything built anew on each call: `--batch` runs it many times in one process.
static int run_program(int argc, char** argv) {
    SampleApp app("accum_jitter", "Accumulation-buffer jitter antialiasing (book 10.2.2)");
    accum_jitter::Settings s;
    std::string accum_name = "auto";
    app.cli()
        .add_option("--samples", s.samples,
                    "passes (samples per pixel): the counts --pattern has (" +
                        pattern_counts_text() + ")")
        ->capture_default_str()
        ->check(IntegerIn(1, kMaxPatternCount));
    app.cli()
        .add_option("--pattern", s.pattern, "sample pattern")
        ->capture_default_str()
        ->check(CLI::IsMember(pattern_names()));
    app.cli()
        .add_option("--seed", s.seed, "seed of the seeded patterns (jittered, rooks)")
        ->check(CLI::Range(std::uint64_t(1), std::uint64_t(1) << 53));
    app.cli()
        .add_option("--filter", s.filter, "reconstruction filter")
        ->capture_default_str()
        ->check(CLI::IsMember({"box", "tent", "gaussian"}));
    app.cli()
        .add_option("--accum", accum_name,
                    "legacy (glAccum; OSMesa only), fbo (float FBO read with imageLoad, GL 4.2), "
                    "fbo-blend (float FBO summed by blending, GL 3.0; the same bits as fbo) or "
                    "auto (fbo where the context has GL 4.2, else fbo-blend; --json names it)")
        ->capture_default_str()
        ->check(CLI::IsMember(gl::accum_path_names()));

    app.cli().footer("Without --scene or --builtin: the built-in scene 'perspective'.");
    return app.run(argc, argv, [&](SampleApp& app) {
        check_pattern_count(s.pattern, s.samples); // the help promises it, before any work
        const Scene scene = app.scene([] { return builtin_scene("perspective"); });
        s.accum = gl::parse_accum_path(accum_name);

        // GL memory per pixel, measured with the frame's peak resident memory (README,
        // "Limits"): legacy, the window's colour, depth and 16-bit accumulation buffer and the
        // float read-back; fbo, besides the window, the batch of RGBA8 pass layers, two RGBA32F
        // sums and the read-back (fbo-blend has one sum: 124 is the float paths' most, and
        // auto's, which takes a float path on a context made without an accumulation buffer).
        const bool legacy = s.accum == gl::AccumPath::Legacy;
        const FrameNeeds needs{scene.width, scene.height, legacy ? 32.0 : 124.0,
                               legacy ? 0 : scene.width, legacy ? 0 : scene.height};
        auto ctx = app.context(scene, needs, legacy);
        accum_jitter::Technique technique(*ctx, scene, s);
        const gl::AccumPath path = technique.accum_path(); // auto resolved: what --json reports
        const std::vector<WeightedSample>& passes = technique.passes();

        Outcome out;
        out.technique = "accum_jitter";
        out.settings = {
            {"pattern", s.pattern}, {"filter", s.filter}, {"accum", gl::to_string(path)}};
        if (s.seed != 1) out.settings["seed"] = s.seed; // the default stays out: old results match
        out.samples_per_pixel = s.samples;
        out.frame_ms = app.time_frames([&] { out.image = technique.frame(); });

        // The ideal image, and what a correct GL must output with these very positions/weights.
        app.set_reference(out, scene, filter_from_name(s.filter));
        // The fill rule decides samples lying exactly on edges: measure it where passes land.
        // Legacy passes land in the default framebuffer, float ones in FBO layers.
        const gl::DrawTarget target = path == gl::AccumPath::Legacy
                                          ? gl::DrawTarget::DefaultFramebuffer
                                          : gl::DrawTarget::Fbo;
        if (auto eo = app.emulation(*ctx, target, ref::Geometry::Jittered))
            out.prediction = ref::render_emulated(scene, passes, *eo);
        if (path == gl::AccumPath::Legacy)
            out.prediction_tolerance += gl::legacy_truncation_bound(int(passes.size()));

        return app.finish(out, scene, *ctx);
    });
}

int main(int argc, char** argv) {
    return program_main(argc, argv, run_program);
}
