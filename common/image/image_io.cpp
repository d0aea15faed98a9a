#include "image/codec.h"
#include "image/image.h"
#include "image/mask.h"

#include "core/atomic_file.h"
#include "core/errors.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cstdint>
#include <fstream>
#include <string_view>

namespace aa {
namespace fs = std::filesystem;

namespace {

// libpng reports a damaged file by printing "libpng error: ..." on stderr before OIIO sees it,
// which would break the one-line-error rule. A truncated PNG, the common case (a killed writer,
// a partial copy), is caught here first by walking the chunk list to IEND.
void check_png_complete(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::array<unsigned char, 8> sig{};
    static const std::array<unsigned char, 8> png_sig = {0x89, 'P',  'N',  'G',
                                                         '\r', '\n', 0x1a, '\n'};
    if (!in.read(reinterpret_cast<char*>(sig.data()), 8) || sig != png_sig) return; // not PNG
    const std::uintmax_t size = fs::file_size(path);
    std::uintmax_t pos = 8;
    for (;;) {
        unsigned char head[8];
        in.seekg(std::streamoff(pos));
        if (!in.read(reinterpret_cast<char*>(head), 8))
            throw BadInput("'" + path.string() + "': truncated PNG (" + std::to_string(size) +
                           " bytes, ends before its IEND chunk)");
        const std::uintmax_t length =
            (std::uintmax_t(head[0]) << 24) | (head[1] << 16) | (head[2] << 8) | head[3];
        const std::string type(reinterpret_cast<const char*>(head + 4), 4);
        const std::uintmax_t end = pos + 8 + length + 4; // header, data, CRC
        if (end > size)
            throw BadInput("'" + path.string() + "': truncated PNG (chunk " + type + " at byte " +
                           std::to_string(pos) + " needs " + std::to_string(end) +
                           " bytes, the file has " + std::to_string(size) + ")");
        if (type == "IEND") return;
        pos = end;
    }
}

// The file bytes for `pixels` (row 0 = bottom, `nc` channels, 8-bit or float), top row first,
// in the format `path` asks for; errors name `path`.
std::vector<unsigned char> encode_bottom_up(const fs::path& path, int width, int height, int nc,
                                            bool is_float, const void* pixels) {
    const ImageFormat format = format_for_path(path);
    std::vector<unsigned char> bytes;
    const std::string error =
        codec::image_codec().encode(format, width, height, nc, is_float, pixels, bytes);
    if (!error.empty()) throw BadInput("'" + path.string() + "': " + error);
    return bytes;
}

std::string_view as_text(const std::vector<unsigned char>& bytes) {
    return {reinterpret_cast<const char*>(bytes.data()), bytes.size()};
}

// Reads any file the codec reads into floats, top row first, `nc` channels as stored.
std::vector<float> read_top_down(const fs::path& path, int& width, int& height, int& nc) {
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) throw BadInput("'" + path.string() + "': no such file");
    check_png_complete(path);
    codec::StoredPixels px;
    const std::string error = codec::image_codec().read(path.string(), px);
    if (!error.empty()) throw BadInput("'" + path.string() + "': " + error);
    width = px.width, height = px.height, nc = px.nc;
    return std::move(px.data);
}

} // namespace

ImageFormat format_for_path(const fs::path& path) {
    std::string ext = path.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return std::tolower(c); });
    if (ext == ".png") return ImageFormat::Png;
    if (ext == ".exr") return ImageFormat::Exr;
    throw BadInput("'" + path.string() + "': unknown image extension '" + ext +
                   "' (expected .png or .exr)");
}

Image quantized8(const Image& image) {
    Image q = image;
    for (float& v : q.rgba)
        v = quantize8(v);
    return q;
}

std::vector<unsigned char> encode_image(const fs::path& path, const Image& image) {
    const ImageFormat format = format_for_path(path);
    if (image.empty()) throw BadInput("'" + path.string() + "': refusing to write an empty image");
    if (image.rgba.size() != std::size_t(image.width) * image.height * 4)
        throw BadInput("'" + path.string() + "': image data does not match its size");
    if (format == ImageFormat::Png) {
        std::vector<unsigned char> bytes(image.rgba.size());
        for (std::size_t i = 0; i < bytes.size(); ++i)
            bytes[i] = static_cast<unsigned char>(quantize8(image.rgba[i]) * 255.0f + 0.5f);
        return encode_bottom_up(path, image.width, image.height, 4, false, bytes.data());
    }
    return encode_bottom_up(path, image.width, image.height, 4, true, image.rgba.data());
}

void write_image(const fs::path& path, const Image& image) {
    write_bytes_atomically(path, as_text(encode_image(path, image)));
}

Image read_image(const fs::path& path) {
    int w = 0, h = 0, nc = 0;
    const std::vector<float> data = read_top_down(path, w, h, nc);
    Image img(w, h);
    for (int y = 0; y < h; ++y) {
        const float* src = &data[std::size_t(h - 1 - y) * w * nc];
        for (int x = 0; x < w; ++x, src += nc) {
            glm::vec4 c;
            if (nc >= 3)
                c = {src[0], src[1], src[2], nc >= 4 ? src[3] : 1.0f};
            else
                c = {src[0], src[0], src[0], nc == 2 ? src[1] : 1.0f};
            img.set(x, y, c);
        }
    }
    return img;
}

// ---- edge masks ----

std::vector<unsigned char> encode_mask(const fs::path& path, const std::vector<std::uint8_t>& mask,
                                       int width, int height) {
    if (format_for_path(path) != ImageFormat::Png)
        throw BadInput("'" + path.string() + "': an edge mask is written as .png");
    if (width < 1 || height < 1 || mask.size() != std::size_t(width) * height)
        throw BadInput("'" + path.string() + "': mask has " + std::to_string(mask.size()) +
                       " entries, expected " + std::to_string(width) + "x" +
                       std::to_string(height));
    std::vector<unsigned char> gray(mask.size());
    for (std::size_t i = 0; i < mask.size(); ++i)
        gray[i] = mask[i] ? 255 : 0;
    return encode_bottom_up(path, width, height, 1, false, gray.data());
}

void write_mask(const fs::path& path, const std::vector<std::uint8_t>& mask, int width,
                int height) {
    write_bytes_atomically(path, as_text(encode_mask(path, mask, width, height)));
}

std::vector<std::uint8_t> read_mask(const fs::path& path, int width, int height) {
    const Image img = read_image(path);
    if (img.width != width || img.height != height)
        throw BadInput("'" + path.string() + "': edge mask is " + std::to_string(img.width) + "x" +
                       std::to_string(img.height) + ", the images are " + std::to_string(width) +
                       "x" + std::to_string(height));
    std::vector<std::uint8_t> mask(std::size_t(width) * height);
    for (std::size_t i = 0; i < mask.size(); ++i) {
        const float* p = &img.rgba[i * 4];
        // Mean of R, G, B so a gray, RGB or RGBA mask all read the same; alpha is ignored.
        mask[i] = (p[0] + p[1] + p[2]) / 3.0f >= 0.5f ? 1 : 0;
    }
    return mask;
}

} // namespace aa
