#include "faults.h"

#include "core/errors.h"

#include <algorithm>
#include <cmath>

namespace aa::regress {

Image inject_fault(const std::string& kind, const Image& in, const Image& aliased,
                   glm::vec4 background) {
    Image out = in;
    const int w = in.width, h = in.height;
    if (kind == "half-pixel-shift") {
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const int x0 = std::max(x - 1, 0), y0 = std::max(y - 1, 0);
                out.set(x, y, 0.25f * (in.at(x0, y0) + in.at(x, y0) + in.at(x0, y) + in.at(x, y)));
            }
    } else if (kind == "wrong-blend") {
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                out.set(x, y, 0.5f * (in.at(x, y) + background));
    } else if (kind == "missing-aa") {
        out = aliased;
    } else if (kind == "flipped-rows") {
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                out.set(x, y, in.at(x, h - 1 - y));
    } else if (kind == "double-gamma") {
        for (std::size_t i = 0; i < out.rgba.size(); ++i)
            if (i % 4 != 3) out.rgba[i] = std::pow(std::max(out.rgba[i], 0.0f), 1.0f / 2.2f);
    } else {
        throw BadInput("--inject-fault: unknown fault '" + kind + "'");
    }
    // What a PNG would hold: the checks see 8-bit values, as for a real output.
    for (float& v : out.rgba)
        v = quantize8(v);
    return out;
}

} // namespace aa::regress
