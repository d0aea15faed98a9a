// Images in memory and on disk.
//
// In memory an Image is linear float RGBA with row 0 at the BOTTOM (GL window convention: pixel
// (x, y) covers [x, x+1] x [y, y+1], y up), so GL read-backs and the reference need no flips.
// On disk every file is stored top row first, as viewers expect: read/write flip the rows.
// Values travel untouched: no colour-space conversion and no alpha (un)premultiplication on
// either side, so what a test compares is exactly what the program stored.
#pragma once

#include "core/huge_pages.h"

#include <filesystem>
#include <glm/glm.hpp>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace aa {

struct Image {
    int width = 0, height = 0;
    // 4 floats per pixel, row-major, row 0 = bottom. Constructors fill it; rgba.resize() alone
    // leaves new elements unwritten, for callers that overwrite every pixel: a render target's
    // pages are then first touched by the threads that fill it, in parallel, not zero-filled
    // serially first (on a VM that backs memory on first touch that cost a tenth of a whole
    // reference render and capped its thread scaling: perf_targets, target c). A buffer of
    // kHugeFrom (256 KiB) or more is rounded up to whole 2 MiB pages and aligned, so all of it
    // is on huge pages (core/huge_pages.h): an unaligned one keeps up to 2 MiB of 4 KiB pages
    // at its ends, measured at ~5 ms of a 10k-triangle render.
    HugeVector<float> rgba;

    Image() = default;
    Image(int w, int h, glm::vec4 fill = glm::vec4(0.0f))
        : width(w), height(h), rgba(std::size_t(w) * h * 4) {
        for (std::size_t i = 0; i < rgba.size(); i += 4)
            for (int c = 0; c < 4; ++c)
                rgba[i + c] = fill[c];
    }

    std::size_t index(int x, int y) const { return (std::size_t(y) * width + x) * 4; }
    glm::vec4 at(int x, int y) const {
        const float* p = &rgba[index(x, y)];
        return {p[0], p[1], p[2], p[3]};
    }
    void set(int x, int y, glm::vec4 c) {
        float* p = &rgba[index(x, y)];
        p[0] = c.r, p[1] = c.g, p[2] = c.b, p[3] = c.a;
    }
    bool empty() const { return width == 0 || height == 0; }
};

enum class ImageFormat { Png, Exr };

// The format an output path asks for by its extension (.png or .exr, case-insensitive).
// Throws BadInput for any other extension.
ImageFormat format_for_path(const std::filesystem::path& path);

// Writes atomically (temporary + rename, core/atomic_file.h). PNG: 8-bit RGBA, each channel
// round(clamp(v,0,1)*255) (NaN -> 0). EXR: 32-bit float RGBA, zip (lossless), linear. The bytes
// depend only on the pixels: the same image written twice gives identical files (no
// timestamps). Throws BadInput for unwritable paths or unknown extensions, WriteFailed (exit 1)
// when the write itself fails (a full disk): then no file is left.
void write_image(const std::filesystem::path& path, const Image& image);

// The bytes write_image writes to `path` (its extension picks the format), for a caller that
// writes them itself (OutputFiles::stage). Throws BadInput naming `path`.
std::vector<unsigned char> encode_image(const std::filesystem::path& path, const Image& image);

// Reads PNG/EXR (or anything OpenImageIO reads). 8-bit data maps to exactly float(v) / 255.0f,
// the value quantize8 produces, so an 8-bit round trip is bit-exact (no colour conversion: the
// suite treats stored values as linear). Missing channels: RGB -> A = 1, gray -> RGB = v.
// Throws BadInput naming the path for unreadable or truncated files.
Image read_image(const std::filesystem::path& path);

// 8-bit quantisation exactly as write_image does it (what GL's RGBA8 round-to-nearest does too).
inline float quantize8(float v) {
    v = v >= 0.f ? (v > 1.f ? 1.f : v) : 0.f; // written so that NaN maps to 0, not UB in int()
    return float(int(v * 255.0f + 0.5f)) / 255.0f;
}
Image quantized8(const Image& image);

} // namespace aa
