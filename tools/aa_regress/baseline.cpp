#include "baseline.h"

#include "core/atomic_file.h"
#include "core/errors.h"

#include <cstdint>
#include <fstream>
#include <sstream>
#include <zlib.h>

namespace aa::regress {

namespace fs = std::filesystem;

namespace {

const std::string kSignature("\x89PNG\r\n\x1a\n", 8);

std::uint32_t be32(const std::string& s, std::size_t at) {
    return std::uint32_t(std::uint8_t(s[at])) << 24 | std::uint32_t(std::uint8_t(s[at + 1])) << 16 |
           std::uint32_t(std::uint8_t(s[at + 2])) << 8 | std::uint32_t(std::uint8_t(s[at + 3]));
}

std::string put_be32(std::uint32_t v) {
    return {char(v >> 24), char(v >> 16 & 0xff), char(v >> 8 & 0xff), char(v & 0xff)};
}

std::uint32_t crc_of(const std::string& type_and_data) {
    return std::uint32_t(
        crc32(0, reinterpret_cast<const Bytef*>(type_and_data.data()), uInt(type_and_data.size())));
}

std::string read_file(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw BadInput("baseline '" + path.string() + "' cannot be read");
    std::ostringstream s;
    s << in.rdbuf();
    if (in.bad()) throw BadInput("baseline '" + path.string() + "' cannot be read");
    return s.str();
}

struct Chunk {
    std::string type;
    std::size_t begin, data, length; // offset of the chunk, of its data, data length
};

// Every chunk of a PNG, checked: signature, lengths within the file, CRCs, IEND last.
std::vector<Chunk> chunks_of(const std::string& png, const std::string& origin) {
    const std::string bad = "baseline '" + origin + "' is not a valid PNG: ";
    if (png.compare(0, 8, kSignature) != 0) throw BadInput(bad + "no PNG signature");
    std::vector<Chunk> chunks;
    std::size_t at = 8;
    while (true) {
        if (at + 12 > png.size()) throw BadInput(bad + "truncated");
        const std::size_t length = be32(png, at);
        if (length > png.size() - at - 12) throw BadInput(bad + "truncated");
        Chunk c{png.substr(at + 4, 4), at, at + 8, length};
        if (crc_of(png.substr(at + 4, 4 + length)) != be32(png, at + 8 + length))
            throw BadInput(bad + "CRC error in chunk '" + c.type + "'");
        chunks.push_back(c);
        at += 12 + length;
        if (c.type == "IEND") break;
    }
    return chunks;
}

} // namespace

std::string with_text_chunk(const std::string& png, const std::string& keyword,
                            const std::string& text, const std::string& origin) {
    const std::vector<Chunk> chunks = chunks_of(png, origin);
    const std::string body = "tEXt" + keyword + std::string(1, '\0') + text;
    const std::string chunk =
        put_be32(std::uint32_t(body.size() - 4)) + body + put_be32(crc_of(body));
    const std::size_t iend = chunks.back().begin;
    return png.substr(0, iend) + chunk + png.substr(iend);
}

std::optional<nlohmann::json> read_png_provenance(const fs::path& path) {
    const std::string png = read_file(path);
    for (const Chunk& c : chunks_of(png, path.string())) {
        if (c.type != "tEXt") continue;
        const std::string data = png.substr(c.data, c.length);
        const std::size_t nul = data.find('\0');
        if (nul == std::string::npos || data.substr(0, nul) != kProvenanceKeyword) continue;
        try {
            return nlohmann::json::parse(data.substr(nul + 1));
        } catch (const nlohmann::json::exception&) {
            throw BadInput("baseline '" + path.string() + "': its provenance is not JSON");
        }
    }
    return std::nullopt;
}

void write_png_baseline(const fs::path& path, const Image& image, const nlohmann::json& provenance,
                        const fs::path& scratch) {
    // The codec writes the pixels; the provenance goes in afterwards, before the one rename.
    const fs::path plain = scratch / ("baseline-" + path.filename().string());
    write_image(plain, image);
    const std::string bytes = with_text_chunk(
        read_file(plain), kProvenanceKeyword,
        provenance.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace), plain.string());
    fs::remove(plain);
    write_text_atomically(path, bytes);
}

} // namespace aa::regress
