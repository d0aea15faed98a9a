// The one boundary between the suite and OpenImageIO.
//
// Debian's OpenImageIO pulls in about 260 shared libraries (GDAL, FFmpeg, OpenCV, ...) whose
// loading and initialisers cost ~0.45 s before main(). A program that never touches an image
// file should not pay that, so the codec lives in a module of its own (aa_image_oiio, beside
// the programs in lib/), opened the first time a file is read or written. image_io.cpp keeps
// everything else (paths, PNG checks, quantisation, row order); the module only moves pixels.
#pragma once

#include "image/image.h"

#include <string>
#include <vector>

namespace aa::codec {

// A file's pixels as stored: `nc` channels per pixel, top row first, 8-bit data as v / 255.0f.
struct StoredPixels {
    int width = 0, height = 0, nc = 0;
    std::vector<float> data;
};

class ImageCodec {
  public:
    virtual ~ImageCodec() = default;
    // Encodes `pixels` (row 0 = BOTTOM, `nc` channels, 8-bit if !is_float else 32-bit float) as
    // a file in `format`, into `bytes`. Returns "" or the error (without a path). The module
    // never writes a file itself: OpenImageIO's writers do not check every write (a full disk
    // gave truncated PNGs and exit 0), so image_io.cpp writes the bytes with checked calls.
    virtual std::string encode(ImageFormat format, int width, int height, int nc, bool is_float,
                               const void* pixels, std::vector<unsigned char>& bytes) = 0;
    // Reads `file` into `out`; returns "" or the error (without the path).
    virtual std::string read(const std::string& file, StoredPixels& out) = 0;
};

// The codec, loaded on first use: $AA_IMAGE_CODEC if set, else lib/libaa_image_oiio.so beside
// the program's bin/ folder. A module that cannot be loaded is an error naming the path tried.
ImageCodec& image_codec();

} // namespace aa::codec

// The module's one entry point (C linkage so dlsym finds it by this name). The number changes
// with ImageCodec's interface, so that a module of another build is refused by name, not called
// through the wrong table (v2: encode() replaced write()).
extern "C" aa::codec::ImageCodec* aa_image_codec_v2();
