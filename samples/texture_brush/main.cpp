// texture_brush — antialiased points and lines drawn as quads with alpha brush textures (book
// section 10.5; the technique: technique.cpp). Judged against render_composited, each
// primitive's own exact coverage as alpha blended the same way (program.h).
#include "app/sample_app.h"
#include "app/tool_main.h"
#include "texture_brush/program.h"

using namespace aa;

namespace {

// Everything built anew on each call: `--batch` runs it many times in one process.
int program(int argc, char** argv) {
    SampleApp app("texture_brush",
                  "Antialiased points and lines drawn as quads with alpha brush textures (book "
                  "10.5)");
    texture_brush::program::Flags flags;
    texture_brush::program::add_flags(app.cli(), flags);
    return app.run(argc, argv, [&](SampleApp& app) {
        return texture_brush::program::run(app, flags, /*sums=*/false);
    });
}

} // namespace

int main(int argc, char** argv) {
    return program_main(argc, argv, program);
}
