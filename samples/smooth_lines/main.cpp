// smooth_lines: antialiased lines and points by coverage as alpha (book 10.4), technique.h;
// judged against render_composited (program.h). The deeper measurements (per-primitive sums,
// gamma, sRGB framebuffer, colour index, the other reference models in the files) are
// smooth_lines_study's (study.cpp).
#include "app/sample_app.h"
#include "app/tool_main.h"
#include "smooth_lines/program.h"

#include <optional>

using namespace aa;

namespace {

// Everything built anew on each call: `--batch` runs it many times in one process.
int program(int argc, char** argv) {
    SampleApp app("smooth_lines",
                  "Antialiased lines and points: GL_LINE_SMOOTH / GL_POINT_SMOOTH, coverage as "
                  "alpha (book 10.4)");
    smooth_lines::Flags flags;
    smooth_lines::add_flags(app.cli(), flags);
    return app.run(argc, argv, [&](SampleApp& app) {
        const auto run = smooth_lines::start(app, flags);
        smooth_lines::Run& r = *run;
        r.out.frame_ms = app.time_frames([&] { r.out.image = r.technique->frame(); });
        smooth_lines::judge(app, r, [](Image im) { return im; });
        std::optional<Image> aliased;
        if (!app.options().aliased_out.empty()) aliased = app.aliased_image(*r.ctx, r.scene);
        // The files are written once every GL step is done: a GL error above leaves none.
        app.write_outputs(r.out, aliased);
        return smooth_lines::finish(app, r);
    });
}

} // namespace

int main(int argc, char** argv) {
    return program_main(argc, argv, program);
}
