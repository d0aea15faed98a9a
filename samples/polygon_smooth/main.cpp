// polygon_smooth — polygon antialiasing with GL_SRC_ALPHA_SATURATE (book section 10.6): the flags
// of the technique (technique.h, which sorts the polygons too), and the judging: the exact
// reference, and the saturate model (reference/saturate.h) as the prediction.
#include "app/sample_app.h"
#include "app/tool_main.h"
#include "core/errors.h"
#include "polygon_smooth/technique.h"
#include "reference/reference.h"
#include "reference/saturate.h"
#include "scene/builtin.h"

#include <string>
#include <utility>

using namespace aa;
using polygon_smooth::Blend;
using polygon_smooth::Coverage;

namespace {

int run_outline(SampleApp& app, const Scene& scene) {
    const FrameNeeds needs{scene.width, scene.height, 4.0 + 4.0 + 16.0, 0, 0};
    auto ctx = app.context(scene, needs);
    polygon_smooth::Outlined technique(*ctx, scene);
    Outcome out;
    out.technique = "polygon_smooth";
    out.settings = {{"outline", true}, {"order", "file"}, {"outline_width_px", 1.0}};
    out.frame_ms = app.time_frames([&] { out.image = technique.frame(); });
    app.set_reference(out, scene, Filter::box()); // no model of this variant: no prediction
    return app.finish(out, scene, *ctx);
}

Coverage coverage_from_name(const std::string& name) {
    return name == "driver"   ? Coverage::Driver
           : name == "msaa"   ? Coverage::Msaa
           : name == "shader" ? Coverage::Shader
                              : Coverage::Auto;
}

// Auto resolves to one of these.
const char* used_name(Coverage c) {
    return c == Coverage::Driver ? "driver" : c == Coverage::Msaa ? "msaa" : "shader";
}

} // namespace

// Everything built anew on each call: `--batch` runs it many times in one process.
static int run_program(int argc, char** argv) {
    SampleApp app("polygon_smooth",
                  "Polygon antialiasing with SRC_ALPHA_SATURATE, front to back (book 10.6)");
    std::string blend_name = "saturate", coverage_name = "auto";
    bool unsorted = false, outline = false;
    app.cli()
        .add_option("--blend", blend_name,
                    "saturate: (SRC_ALPHA_SATURATE, ONE) front to back, the book's; over: "
                    "(SRC_ALPHA, ONE_MINUS_SRC_ALPHA) back to front, for the seam study")
        ->capture_default_str()
        ->check(CLI::IsMember({"saturate", "over"}));
    app.cli()
        .add_option("--coverage", coverage_name,
                    "where fragment alpha comes from: driver (GL_POLYGON_SMOOTH), msaa, shader "
                    "(exact area), auto (driver if it measures fractional coverage, else shader)")
        ->capture_default_str()
        ->check(CLI::IsMember({"driver", "msaa", "shader", "auto"}));
    app.cli().add_flag("--unsorted", unsorted,
                       "draw in the file's order instead of sorting (shows what the sort is for)");
    app.cli().add_flag("--outline", outline,
                       "the variant of aliased polygons outlined with 1-pixel antialiased "
                       "lines (OVER, file order; --blend, --coverage, --unsorted do not apply)");

    app.cli().footer("Without --scene or --builtin: the built-in scene 'perspective'.");
    return app.run(argc, argv, [&](SampleApp& app) {
        const Scene scene = app.scene([] { return builtin_scene("perspective"); });
        const polygon_smooth::Settings settings{.blend = blend_name == "saturate" ? Blend::Saturate
                                                                                  : Blend::Over,
                                                .coverage = coverage_from_name(coverage_name),
                                                .sorted = !unsorted};
        const bool saturate = settings.blend == Blend::Saturate;
        if (outline) return run_outline(app, scene);
        const bool msaa = settings.coverage == Coverage::Msaa;
        if (msaa && app.options().check)
            throw BadInput("--check with --coverage msaa: the saturate model has exact areas, "
                           "not k/N of the driver's samples, so nothing predicts this path");
        // The technique's sort first: a scene it cannot sort is bad input, before any GL work.
        polygon_smooth::DrawOrder sorted = polygon_smooth::sort_primitives(scene, settings);

        // GL memory per pixel (from the formats): the RGBA8 target and its float read-back.
        // msaa: its N-sample coverage target (4 B a sample, N <= kMaskSamples) and resolve.
        const FrameNeeds needs{scene.width, scene.height,
                               4.0 + 16.0 + (msaa ? 4.0 * polygon_smooth::kMaskSamples + 4.0 : 0.0),
                               0, 0};
        auto ctx = app.context(scene, needs);
        polygon_smooth::Technique technique(*ctx, scene, settings, std::move(sorted));
        const polygon_smooth::DrawOrder& order = technique.order();
        const Coverage used = technique.coverage_used();

        Outcome out;
        out.technique = "polygon_smooth";
        out.settings = {{"blend", blend_name},
                        {"coverage", coverage_name},
                        {"coverage_used", used_name(used)},
                        {"order", order.name},
                        {"sort", unsorted           ? "none"
                                 : scene.depth_test ? "depth (pairwise overlaps, topological)"
                                                    : "reverse painter's"},
                        {"overlapping_pairs", order.depth.overlapping_pairs},
                        {"interpenetrating_pairs", order.depth.interpenetrating_pairs}};
        if (const auto& probe = technique.driver_probe())
            out.settings["driver_probe"] = {{"covered_pixels", probe->covered},
                                            {"partial_pixels", probe->partial}};
        if (msaa) out.settings["msaa_samples"] = technique.msaa_samples();
        out.samples_per_pixel = 1;
        out.frame_ms = app.time_frames([&] { out.image = technique.frame(); });

        // The ideal image (exact box), and what a correct GL gives with exact coverage, the
        // technique's order and this blend into RGBA8: the saturate model (reference/saturate.h).
        app.set_reference(out, scene, Filter::box());
        if (used == Coverage::Shader) // (msaa: k/N coverage, which the model does not model)
            out.prediction =
                ref::render_saturate(order.window, {.blend = saturate ? ref::CoverageBlend::Saturate
                                                                      : ref::CoverageBlend::Over,
                                                    .quantize_bits = 8,
                                                    .threads = app.options().threads});
        // Tolerance and fraction: the suite's defaults, 2/255 on 99% of the pixels. The
        // model rounds each blend as llvmpipe does to within one step; a pixel blended by
        // many primitives may drift more (README of the sample, "Check").

        return app.finish(out, scene, *ctx);
    });
}

int main(int argc, char** argv) {
    return program_main(argc, argv, run_program);
}
