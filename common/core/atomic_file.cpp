#include "core/atomic_file.h"

#include "core/errors.h"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fcntl.h>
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

void write_file_checked(const fs::path& file, std::string_view bytes, const fs::path& shown) {
    const auto failed = [&](int err) {
        return WriteFailed("cannot write " + quoted(shown) + ": " + std::strerror(err));
    };
    const int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
    if (fd < 0) throw failed(errno);
    const auto fail = [&](int err) {
        ::unlink(file.c_str()); // created above: no part of it stays
        throw failed(err);
    };
    for (std::size_t done = 0; done < bytes.size();) {
        const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) { // a short write is followed by one that says why; 0 would loop forever
            const int err = n < 0 ? errno : ENOSPC;
            ::close(fd);
            fail(err);
        }
        done += std::size_t(n);
    }
    // NFS (and a few others) report a full disk or quota only here.
    if (::close(fd) != 0) fail(errno);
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

OutputFiles::Entry& OutputFiles::entry(const fs::path& path) {
    auto it = std::find_if(entries_.begin(), entries_.end(),
                           [&](const Entry& e) { return e.path == path; });
    if (it == entries_.end())
        throw std::logic_error("OutputFiles::stage: not added: " + path.string());
    return *it;
}

void OutputFiles::stage(const fs::path& path, std::string_view bytes) {
    Entry& e = entry(path);
    e.staged = true; // from now on the destructor removes whatever part was written
    write_file_checked(e.tmp, bytes, path);
}

void OutputFiles::stage(const fs::path& path, const std::function<void(const fs::path&)>& write) {
    Entry& e = entry(path);
    e.staged = true;
    const auto named = [&](std::string msg) {
        const std::string tmp = e.tmp.string();
        for (std::size_t at; (at = msg.find(tmp)) != std::string::npos;)
            msg.replace(at, tmp.size(), path.string());
        return msg;
    };
    try {
        write(e.tmp);
    } catch (const BadInput& x) {
        throw BadInput(named(x.what()));
    } catch (const WriteFailed& x) {
        throw WriteFailed(named(x.what()));
    }
}

void OutputFiles::commit() {
    // A rename within one folder needs no space: once every temporary is complete, these do
    // not fail on a full disk.
    for (Entry& e : entries_) {
        if (!e.staged) continue;
        std::error_code ec;
        fs::rename(e.tmp, e.path, ec);
        if (ec) throw WriteFailed("cannot write " + quoted(e.path) + ": " + ec.message());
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
        throw WriteFailed("cannot write " + quoted(path) + ": " + ec.message());
    }
}

void write_bytes_atomically(const fs::path& path, std::string_view bytes) {
    write_atomically(path, [&](const fs::path& tmp) { write_file_checked(tmp, bytes, path); });
}

void write_text_atomically(const fs::path& path, const std::string& text) {
    write_bytes_atomically(path, text);
}

} // namespace aa
