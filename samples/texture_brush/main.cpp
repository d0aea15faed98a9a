// texture_brush — antialiased points and lines drawn as quads with alpha brush textures (book
// section 10.5; the technique: technique.cpp). Judged against render_composited, each
// primitive's own exact coverage as alpha blended the same way (program.h).
#include "app/sample_app.h"
#include "app/tool_main.h"
#include "texture_brush/program.h"

using namespace aa;

int main(int argc, char** argv) {
    return program_main(argc, argv, [](int argc, char** argv) {
        return texture_brush::program::main_program(
            argc, argv, "texture_brush",
            "Antialiased points and lines drawn as quads with alpha brush textures (book 10.5)",
            false);
    });
}
