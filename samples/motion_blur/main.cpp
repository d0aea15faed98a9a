// motion_blur — motion blur with the accumulation buffer (book section 10.7.1): the technique
// (the time loop and --static-opt's static-scene optimisations) is technique.cpp; the judging
// of its frame against the shutter-integrated reference is program.h.
#include "app/sample_app.h"
#include "app/tool_main.h"
#include "motion_blur/program.h"

using namespace aa;
using namespace aa::motion_blur::program;

namespace {

// Everything built anew on each call: `--batch` runs it many times in one process.
int program(int argc, char** argv) {
    SampleApp app("motion_blur", "Motion blur with the accumulation buffer (book 10.7.1)");
    Flags f; // the flags below write its fields
    CLI::App& cli = app.cli();
    cli.add_option("--samples", f.samples, "time samples t_k = (k + 0.5) / N over the shutter")
        ->capture_default_str()
        ->check(IntegerIn(1, kMaxPatternCount));
    cli.add_option("--time-weights", f.weights,
                   "box (1/N each), accelerate (decreasing, density 2(1-t)), decelerate "
                   "(increasing, 2t), or a list w1,w2,... of slab weights (normalised)")
        ->capture_default_str();
    cli.add_option("--pattern", f.pattern,
                   "a sample pattern giving each time sample one spatial offset (default: every "
                   "time sample at the pixel centre)")
        ->check(CLI::IsMember(pattern_names()));
    cli.add_option("--seed", f.seed, "seed of the seeded patterns (jittered, rooks)")
        ->check(CLI::Range(std::uint64_t(1), std::uint64_t(1) << 53));
    cli.add_option("--static-opt", f.static_opt,
                   "none (redraw everything), accum (the book's LOAD/ACCUM/RETURN steps) or "
                   "restore (static colour and depth saved once, restored per time sample)")
        ->capture_default_str()
        ->check(CLI::IsMember({"none", "accum", "restore"}));
    cli.add_option("--accum", f.accum,
                   "legacy (glAccum; OSMesa only), fbo (float FBO read with imageLoad, GL 4.2), "
                   "fbo-blend (float FBO summed by blending, GL 3.0; the same bits as fbo) or "
                   "auto (fbo where the context has GL 4.2, else fbo-blend; --json names it)")
        ->capture_default_str()
        ->check(CLI::IsMember(gl::accum_path_names()));
    cli.add_option("--shutter-slabs", f.slabs,
                   "slabs of the reference's time integral (midpoint rule; README)")
        ->capture_default_str()
        ->check(IntegerIn(1, 4096));
    cli.add_option("--frame", f.frame,
                   "frame F of an animation: the scene's motion is the motion per frame "
                   "interval, and this frame's shutter opens at time F")
        ->capture_default_str()
        ->check(IntegerIn(0, 1000000));
    cli.add_option("--shutter", f.shutter,
                   "the part of the frame interval the shutter is open, in (0, 1]")
        ->capture_default_str()
        ->check(CLI::Range(0.0, 1.0));
    cli.footer("Without --scene or --builtin: a rolling wheel and a sliding square.");
    return app.run(argc, argv, [&](SampleApp& app) { return run(app, f); });
}

} // namespace

int main(int argc, char** argv) {
    return program_main(argc, argv, program);
}
