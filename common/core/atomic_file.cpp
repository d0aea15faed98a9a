#include "core/atomic_file.h"

#include "core/errors.h"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <stdexcept>
#include <unistd.h>

namespace aa {
namespace fs = std::filesystem;

namespace {

// (Appended piece by piece: "'" + std::string trips GCC 12's false -Wrestrict, bug 105329.)
std::string quoted(const fs::path& p) {
    std::string q = "'";
    q += one_line(p.string(), 300);
    q += '\'';
    return q;
}

// A name for a temporary beside `path`, unique to this process and call. It keeps the target's
// extension so format-by-extension writers still work.
fs::path temporary_for(const fs::path& path) {
    static int counter = 0;
    std::string name = ".";
    name += path.stem().string();
    name += ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
    name += path.extension().string();
    fs::path tmp = path;
    tmp.replace_filename(name);
    return tmp;
}

} // namespace

void check_writable(const fs::path& path) {
    if (path.empty()) throw BadInput("output path is empty");
    fs::path dir = path.parent_path();
    if (dir.empty()) dir = ".";
    const std::string cannot = "cannot write " + quoted(path) + ": ";
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) {
        // The nearest part of the path that exists says why: a regular file where a folder
        // should be ("afile/d.png"), or a folder that is missing.
        for (fs::path up = dir; !up.empty(); up = up.parent_path()) {
            if (fs::exists(up, ec)) {
                if (!fs::is_directory(up, ec))
                    throw BadInput(cannot + quoted(up) + " is not a folder");
                break;
            }
            if (up == up.parent_path()) break;
        }
        throw BadInput(cannot + "folder " + quoted(dir) + " does not exist");
    }
    if (fs::is_directory(path, ec)) throw BadInput(cannot + "it is a folder");
    // Asking access(W_OK) is not enough: root passes it everywhere, and /proc says yes but takes
    // no new file. Creating one is the question itself.
    const fs::path probe = temporary_for(path);
    const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0600);
    if (fd < 0) {
        const int err = errno;
        throw BadInput(cannot + "folder " + quoted(dir) + " is not writable (" +
                       std::strerror(err) + ")");
    }
    ::close(fd);
    ::unlink(probe.c_str());
}

OutputFiles::~OutputFiles() {
    for (const Entry& e : entries_)
        if (e.staged) {
            std::error_code ec;
            fs::remove(e.tmp, ec);
        }
}

void OutputFiles::add(const std::string& what, const fs::path& path) {
    check_writable(path);
    // The same file under two spellings ("x.png", "./x.png", a link) is one output.
    std::error_code ec;
    fs::path key = fs::weakly_canonical(fs::absolute(path), ec);
    if (ec) key = fs::absolute(path).lexically_normal();
    for (const Entry& e : entries_)
        if (e.key == key)
            throw BadInput(e.what + " and " + what + " both name " + quoted(path) +
                           ": give each output its own file");
    entries_.push_back({what, path, key, temporary_for(path), false});
}

void OutputFiles::stage(const fs::path& path, const std::function<void(const fs::path&)>& write) {
    auto it = std::find_if(entries_.begin(), entries_.end(),
                           [&](const Entry& e) { return e.path == path; });
    if (it == entries_.end())
        throw std::logic_error("OutputFiles::stage: not added: " + path.string());
    it->staged = true; // from now on the destructor removes whatever part was written
    try {
        write(it->tmp);
    } catch (const BadInput& e) {
        std::string msg = e.what();
        const std::string tmp = it->tmp.string();
        for (std::size_t at; (at = msg.find(tmp)) != std::string::npos;)
            msg.replace(at, tmp.size(), path.string());
        throw BadInput(msg);
    }
}

void OutputFiles::commit() {
    for (Entry& e : entries_) {
        if (!e.staged) continue;
        std::error_code ec;
        fs::rename(e.tmp, e.path, ec);
        if (ec) throw BadInput("cannot write " + quoted(e.path) + ": " + ec.message());
        e.staged = false;
    }
}

void write_atomically(const fs::path& path, const std::function<void(const fs::path&)>& write) {
    check_writable(path);
    const fs::path tmp = temporary_for(path);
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
