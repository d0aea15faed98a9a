// texture_brush_study — texture_brush with each point and line also drawn alone: its summed
// alpha against its exact area (--json: per_primitive and worst_sum_error). The measurement
// behind disparity.py's tables (the book's condition: the brush works while the texture's size
// and the primitive's size on screen are close) and checks.py's coverage claims. The same flags
// as texture_brush; --check bounds the same things.
#include "app/sample_app.h"
#include "app/tool_main.h"
#include "texture_brush/program.h"

using namespace aa;

int main(int argc, char** argv) {
    return program_main(argc, argv, [](int argc, char** argv) {
        return texture_brush::program::main_program(
            argc, argv, "texture_brush_study",
            "texture_brush's points and lines, each also drawn alone: its summed coverage "
            "against its exact area",
            true);
    });
}
