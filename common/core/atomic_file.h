// Writing output files atomically: the data goes to a temporary beside the target, which is
// renamed over the target only when it is complete, so a failed run never leaves a half file.
//
// Every byte is written by write_file_checked: each write() and the close() are checked, so a
// full disk, a quota or a file-size limit (EFBIG) is an error, never a truncated file renamed
// into place. Such a failure throws WriteFailed (exit 1) naming the user's path, never the
// temporary, and removes the temporary. No fsync: ENOSPC, EDQUOT and EFBIG come back from
// write() on local filesystems (tmpfs and ext4 reserve the blocks at write time) and from
// close() on NFS; fsync would add ~13 ms a file (measured on this machine's ext4) and protects
// only against a power loss.
#pragma once
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace aa {

// Checks that `path` can be written: its folder exists, is a folder and takes a new file (tried
// by creating and removing one, which also catches /proc and read-only mounts, even as root),
// and `path` itself is not a folder. Throws BadInput naming the path as given otherwise. Call it
// before any expensive work so bad paths fail fast.
void check_writable(const std::filesystem::path& path);

// Creates (or truncates) `file` to hold `bytes`. Any failure (open, a short or failed
// write, close) removes `file` and throws WriteFailed "cannot write '<shown>': <reason>".
void write_file_checked(const std::filesystem::path& file, std::string_view bytes,
                        const std::filesystem::path& shown);

// Several output files of one run, written all or nothing: each is checked when added, written
// to a temporary beside its target when staged, and every temporary is renamed over its target
// only by commit(). Temporaries not committed are removed when the set is destroyed. Messages
// name the paths as the user gave them, never a temporary.
class OutputFiles {
  public:
    OutputFiles() = default;
    OutputFiles(const OutputFiles&) = delete;
    OutputFiles& operator=(const OutputFiles&) = delete;
    ~OutputFiles();

    // check_writable(path); refuses (BadInput) a path that names the same file as one added
    // before. `what` (a flag, say) names the output in that message.
    void add(const std::string& what, const std::filesystem::path& path);
    // Writes `bytes` to `path`'s temporary (write_file_checked).
    void stage(const std::filesystem::path& path, std::string_view bytes);
    // Writes `path`'s content to its temporary with write(tmp), which must check its own
    // writes. BadInput or WriteFailed from `write` is rethrown with the temporary's name
    // replaced by `path`.
    void stage(const std::filesystem::path& path,
               const std::function<void(const std::filesystem::path& tmp)>& write);
    // Renames every staged temporary over its target.
    void commit();

  private:
    struct Entry {
        std::string what;
        std::filesystem::path path, key, tmp;
        bool staged = false;
    };
    Entry& entry(const std::filesystem::path& path);
    std::vector<Entry> entries_;
};

// Writes `bytes` to a temporary in the target's folder, then renames it to `path`.
void write_bytes_atomically(const std::filesystem::path& path, std::string_view bytes);

// Calls `write(tmp)` with a temporary path in the target's folder, then renames it to `path`.
// `write` must check its own writes; if it throws, the temporary is removed and the exception
// propagates.
void write_atomically(const std::filesystem::path& path,
                      const std::function<void(const std::filesystem::path& tmp)>& write);

// Convenience: atomically write a whole text file.
void write_text_atomically(const std::filesystem::path& path, const std::string& text);

} // namespace aa
