#include "image/codec.h"

#include "core/errors.h"

#include <cstdlib>
#include <dlfcn.h>
#include <filesystem>
#include <stdexcept>

namespace aa::codec {
namespace {

namespace fs = std::filesystem;

fs::path module_path() {
    if (const char* env = std::getenv("AA_IMAGE_CODEC"); env && *env) return env;
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (ec) throw std::runtime_error("image I/O: cannot locate this program (/proc/self/exe)");
    return exe.parent_path().parent_path() / "lib" / "libaa_image_oiio.so";
}

ImageCodec* load() {
    const fs::path path = module_path();
    void* handle = dlopen(path.c_str(), RTLD_LAZY | RTLD_LOCAL);
    if (!handle)
        throw std::runtime_error("image I/O module cannot be loaded (set AA_IMAGE_CODEC to "
                                 "libaa_image_oiio.so): " +
                                 one_line(dlerror(), 300));
    using Entry = ImageCodec* (*)();
    auto entry = reinterpret_cast<Entry>(dlsym(handle, "aa_image_codec_v2"));
    if (!entry)
        throw std::runtime_error("image I/O module '" + path.string() +
                                 "' has no aa_image_codec_v2");
    return entry();
}

} // namespace

ImageCodec& image_codec() {
    static ImageCodec* codec = load(); // thread-safe once; a failure is retried by the next call
    return *codec;
}

} // namespace aa::codec
