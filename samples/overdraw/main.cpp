// overdraw — supersampling by overdrawing (book section 10.2.1): the flags of the technique
// (technique.h), judged against the reference and the point-sampling emulation of its grid.
#include "app/sample_app.h"
#include "app/tool_main.h"
#include "overdraw/technique.h"
#include "reference/reference.h"
#include "scene/builtin.h"

#include <cmath>

using namespace aa;

namespace {

// The same supersamples as point samples of the reference's emulation: positions relative to
// the pixel, filter weights normalised per pixel (they are the same for every pixel).
std::vector<ref::Sample> supersample_grid(int factor, const Filter& filter) {
    std::vector<ref::Sample> samples;
    const int reach = filter.apron_px() * factor; // the box: no ring (its weights there are 0)
    double total = 0.0;
    for (int b = -reach; b < factor + reach; ++b)
        for (int a = -reach; a < factor + reach; ++a) {
            glm::dvec2 p{(a + 0.5) / factor, (b + 0.5) / factor};
            double w = filter.eval(p.x - 0.5, p.y - 0.5);
            if (w <= 0.0) continue;
            samples.push_back({p, w, 0.0});
            total += w;
        }
    for (auto& s : samples)
        s.weight /= total;
    return samples;
}

} // namespace

// Everything built anew on each call: `--batch` runs it many times in one process.
static int run_program(int argc, char** argv) {
    SampleApp app("overdraw",
                  "Supersampling by overdrawing: render K x larger, filter down (book 10.2.1)");
    overdraw::Settings settings;
    std::string filter_name = "box";
    app.cli()
        .add_option("--factor", settings.factor, "supersamples per pixel per axis (K)")
        ->capture_default_str()
        ->check(IntegerIn(1, 64));
    app.cli()
        .add_option("--filter", filter_name, "reconstruction filter")
        ->capture_default_str()
        ->check(CLI::IsMember({"box", "tent", "gaussian"}));

    app.cli().footer("Without --scene or --builtin: the built-in scene 'wedges'.");
    return app.run(argc, argv, [&](SampleApp& app) {
        const Scene scene = app.scene([] { return builtin_scene("wedges"); });
        settings.filter = filter_from_name(filter_name);
        const int factor = settings.factor;
        // Refused before any GL work (SampleApp::context): more memory than the process may
        // have, or a big target the driver cannot hold.
        const glm::ivec2 big = overdraw::big_window_size(scene, settings);
        // GL memory per output pixel: the big RGBA8 target and its depth (8 bytes per
        // supersample), the RGBA32F result and its float read-back.
        const double big_pixels = double(big.x) * big.y / (double(scene.width) * scene.height);
        const FrameNeeds needs{big.x, big.y, 8.0 * big_pixels + 32.0, scene.width, scene.height};
        auto ctx = app.context(scene, needs);

        Outcome out;
        out.technique = "overdraw";
        out.settings = {{"factor", factor}, {"filter", filter_name}};
        out.samples_per_pixel = factor * factor;
        // Alive to the end: the scene renderers put back the program current before them.
        overdraw::Technique technique(*ctx, scene, settings);
        out.frame_ms = app.time_frames([&] { out.image = technique.frame(); });

        app.set_reference(out, scene, settings.filter);
        // The big window is an FBO: the fill rule is measured in one.
        if (auto eo = app.emulation(*ctx, gl::DrawTarget::Fbo, ref::Geometry::Fixed)) {
            // GL snaps the big window's vertices to 1/2^b of a big pixel (b measured: 8 on
            // llvmpipe, 0 = unsnapped on softpipe): 1/(2^b K) of an output pixel.
            if (eo->subpixel_bits > 0)
                eo->subpixel_scale = std::ldexp(1.0, eo->subpixel_bits) * factor;
            out.prediction =
                ref::render_emulated(scene, supersample_grid(factor, settings.filter), *eo);
        }

        return app.finish(out, scene, *ctx);
    });
}

int main(int argc, char** argv) {
    return program_main(argc, argv, run_program);
}
