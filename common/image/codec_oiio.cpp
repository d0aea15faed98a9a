// The OpenImageIO side of codec.h, built as the module libaa_image_oiio.so.
#include "image/codec.h"

#include "core/errors.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

namespace aa::codec {
namespace {

// OIIO premultiplies PNG colour by alpha on read and divides it out on write unless told the
// data is unassociated. The suite stores raw values (a pixel with alpha 0 keeps its colour), so
// both directions ask for the file's values untouched.
void keep_alpha_unassociated(OIIO::ImageSpec& spec) {
    spec.attribute("oiio:UnassociatedAlpha", 1);
}

class OiioCodec final : public ImageCodec {
  public:
    std::string encode(ImageFormat format, int width, int height, int nc, bool is_float,
                       const void* pixels, std::vector<unsigned char>& bytes) override {
        const OIIO::TypeDesc type = is_float ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::UINT8;
        // The name only picks the writer: the bytes go to memory (an IOProxy), not to a file.
        const std::string name = format == ImageFormat::Png ? "image.png" : "image.exr";
        auto out = OIIO::ImageOutput::create(name);
        if (!out) return "no writer for this format";
        if (!out->supports("ioproxy")) return "this format's writer cannot write to memory";
        OIIO::Filesystem::IOVecOutput memory(bytes);
        if (!out->set_ioproxy(&memory)) return one_line(out->geterror(), 200);
        OIIO::ImageSpec spec(width, height, nc, type);
        if (format == ImageFormat::Png) {
            spec.attribute("oiio:ColorSpace", "sRGB");
            keep_alpha_unassociated(spec);
        } else {
            spec.attribute("oiio:ColorSpace", "Linear");
            spec.attribute("compression", "zip");
            // OIIO's EXR writer stamps the current time into "capDate" unless DateTime is given;
            // an empty one keeps the bytes a function of the pixels alone (checked by a test).
            spec.attribute("DateTime", "");
        }
        if (!out->open(name, spec)) return one_line(out->geterror(), 200);
        // Memory is bottom row first, files are top row first: hand OIIO the rows reversed by
        // pointing at the last row with a negative y stride.
        const OIIO::stride_t row = OIIO::stride_t(width) * nc * type.size();
        const auto* last_row = static_cast<const unsigned char*>(pixels) + row * (height - 1);
        const bool ok = out->write_image(type, last_row, OIIO::AutoStride, -row, OIIO::AutoStride);
        if (!ok || !out->close()) return one_line(out->geterror(), 200);
        return "";
    }

    // 8-bit data is converted here as v / 255.0f so it matches quantize8 bit for bit (OIIO's own
    // conversion is free to multiply by 1/255, which differs in the last bit for some values).
    std::string read(const std::string& file, StoredPixels& px) override {
        OIIO::ImageSpec config;
        keep_alpha_unassociated(config);
        auto in = OIIO::ImageInput::open(file, &config);
        if (!in) return "cannot read image: " + one_line(OIIO::geterror(), 200);
        const OIIO::ImageSpec& spec = in->spec();
        if (spec.width < 1 || spec.height < 1 || spec.width > 65536 || spec.height > 65536 ||
            spec.nchannels < 1 || spec.nchannels > 64 || spec.depth > 1)
            return "unsupported image size or channels";
        px.width = spec.width, px.height = spec.height, px.nc = spec.nchannels;
        const std::size_t count = std::size_t(px.width) * px.height * px.nc;
        px.data.assign(count, 0.0f);
        bool ok;
        if (spec.format == OIIO::TypeDesc::UINT8) {
            std::vector<unsigned char> bytes(count);
            ok = in->read_image(0, 0, 0, px.nc, OIIO::TypeDesc::UINT8, bytes.data());
            for (std::size_t i = 0; i < count; ++i)
                px.data[i] = float(bytes[i]) / 255.0f;
        } else {
            ok = in->read_image(0, 0, 0, px.nc, OIIO::TypeDesc::FLOAT, px.data.data());
        }
        if (!ok) return "cannot read image: " + one_line(in->geterror(), 200);
        in->close();
        return "";
    }
};

} // namespace
} // namespace aa::codec

extern "C" aa::codec::ImageCodec* aa_image_codec_v2() {
    static aa::codec::OiioCodec codec;
    return &codec;
}
