// Edge masks: one byte per pixel, laid out like aa::Image (index y * width + x, row 0 = bottom).
// 1 marks a pixel the exact reference sees partially covered (the class antialiasing is about),
// 0 a pixel it sees fully covered or empty. compare_images splits its statistics with it.
//
// On disk a mask is an 8-bit grayscale PNG, top row first like every image of the suite:
// white = edge, black = not. Reading accepts any image whose mean of R, G, B is >= 0.5 for edge.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

namespace aa {

// Reads a mask and checks it is width x height. Throws BadInput naming the path when the file
// is unreadable or its size differs (the message gives both sizes).
std::vector<std::uint8_t> read_mask(const std::filesystem::path& path, int width, int height);

// Writes a mask atomically as grayscale PNG (any nonzero entry -> 255). Throws BadInput for a
// path that is not .png, an unwritable path, or mask.size() != width * height; WriteFailed
// when the write itself fails.
void write_mask(const std::filesystem::path& path, const std::vector<std::uint8_t>& mask, int width,
                int height);

// The bytes write_mask writes to `path`, for OutputFiles::stage.
std::vector<unsigned char> encode_mask(const std::filesystem::path& path,
                                       const std::vector<std::uint8_t>& mask, int width,
                                       int height);

} // namespace aa
