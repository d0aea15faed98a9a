// multisample — full-scene antialiasing by multisampling (book section 10.2.3): the technique
// (the multisampled target, its coverage controls and resolves, --passes' accumulation) is
// technique.cpp; the judging of its frame is program.h. --grating and --sprite draw the
// studies' procedural surfaces instead of the scene.
#include "app/sample_app.h"
#include "app/tool_main.h"
#include "multisample/program.h"

using namespace aa;
using namespace aa::multisample::program;

namespace {

// Everything built anew on each call: `--batch` runs it many times in one process.
int program(int argc, char** argv) {
    SampleApp app("multisample",
                  "Multisample antialiasing, resolved by blit or shader (book 10.2.3)");
    Flags f; // the flags below write its fields
    multisample::Settings& s = f.settings;
    CLI::App& cli = app.cli();
    cli.add_option("--samples", s.samples,
                   "samples per pixel asked of the driver (it may grant another count; "
                   "1 = single-sampled); above GL_MAX_SAMPLES: SKIP")
        ->capture_default_str()
        ->check(IntegerIn(1, kMaxAskedSamples));
    cli.add_option("--resolve", s.resolve,
                   "blit (glBlitFramebuffer) or a shader resolve over the samples with the "
                   "box, tent or gaussian filter")
        ->capture_default_str()
        ->check(CLI::IsMember({"blit", "box", "tent", "gaussian"}));
    cli.add_option("--passes", s.passes,
                   "K > 1: K jittered passes of the multisampled target, resolved by blit and "
                   "accumulated (float FBO), K x N positions per pixel")
        ->capture_default_str()
        ->check(IntegerIn(1, kMaxPasses));
    cli.add_option("--sample-mask", s.controls.sample_mask,
                   "glSampleMaski(0, MASK) during the draw: bit s lets sample s be written")
        ->check(CLI::Range(1u, 0xffffffffu));
    cli.add_option("--sample-coverage", s.controls.sample_coverage,
                   "glSampleCoverage(V) during the draw (no prediction: the driver picks the "
                   "samples)")
        ->check(CLI::Range(0.0, 1.0));
    cli.add_option("--smooth-flags", s.smooth_flags,
                   "off, during (GL_*_SMOOTH on through the draw) or before (on and off again "
                   "before it): neither may change the image")
        ->capture_default_str()
        ->check(CLI::IsMember({"off", "during", "before"}));
    cli.add_option("--grating", f.grating_period,
                   "interior aliasing: draw a cosine grating of this period (px, 30 degrees) "
                   "over the window instead of the scene, judged against its exact average")
        ->check(CLI::Range(0.5, 1e6));
    cli.add_flag("--sample-shading", s.sample_shading,
                 "GL_SAMPLE_SHADING with glMinSampleShading(1): shade once per sample");
    cli.add_flag("--sprite", f.sprite,
                 "draw a soft-edged round sprite (alpha 1 to 0 across a wide band) over the "
                 "window instead of the scene: the coverage demos' surface");
    cli.add_option("--shader-sample-mask", f.shader_mask,
                   "with --sprite: its fragment shader writes gl_SampleMask[0] = MASK")
        ->check(CLI::Range(1u, 0x7fffffffu));
    cli.add_flag("--alpha-to-coverage", s.controls.alpha_to_coverage,
                 "GL_SAMPLE_ALPHA_TO_COVERAGE during the draw (no prediction)");
    cli.footer("Without --scene or --builtin: the built-in scene 'perspective'.");
    return app.run(argc, argv, [&](SampleApp& app) { return run(app, f); });
}

} // namespace

int main(int argc, char** argv) {
    return program_main(argc, argv, program);
}
