#include "core/atomic_file.h"

#include "core/errors.h"

#include <fstream>
#include <unistd.h>

namespace aa {
namespace fs = std::filesystem;

void check_writable(const fs::path& path) {
    if (path.empty()) throw BadInput("output path is empty");
    fs::path dir = path.parent_path();
    if (dir.empty()) dir = ".";
    std::error_code ec;
    if (!fs::is_directory(dir, ec))
        throw BadInput("cannot write '" + path.string() + "': folder '" + dir.string() +
                       "' does not exist");
    if (fs::is_directory(path, ec))
        throw BadInput("cannot write '" + path.string() + "': it is a folder");
    if (::access(dir.c_str(), W_OK) != 0)
        throw BadInput("cannot write '" + path.string() + "': folder '" + dir.string() +
                       "' is not writable");
}

void write_atomically(const fs::path& path, const std::function<void(const fs::path&)>& write) {
    check_writable(path);
    // The temporary keeps the target's extension so format-by-extension writers still work.
    // (Appended piece by piece: "." + std::string trips GCC 12's false -Wrestrict, bug 105329.)
    std::string name = ".";
    name += path.stem().string();
    name += ".tmp." + std::to_string(::getpid());
    name += path.extension().string();
    fs::path tmp = path;
    tmp.replace_filename(name);
    try {
        write(tmp);
    } catch (...) {
        std::error_code ec;
        fs::remove(tmp, ec);
        throw;
    }
    std::error_code ec;
    fs::rename(tmp, path, ec);
    if (ec) {
        fs::remove(tmp, ec);
        throw BadInput("cannot write '" + path.string() + "': " + ec.message());
    }
}

void write_text_atomically(const fs::path& path, const std::string& text) {
    write_atomically(path, [&](const fs::path& tmp) {
        std::ofstream out(tmp, std::ios::binary);
        out << text;
        out.close();
        if (!out) throw BadInput("cannot write '" + path.string() + "'");
    });
}

} // namespace aa
