// Writing output files atomically: the data goes to a temporary beside the target, which is
// renamed over the target only when it is complete, so a failed run never leaves a half file.
#pragma once
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace aa {

// Checks that `path` can be written: its folder exists, is a folder and takes a new file (tried
// by creating and removing one, which also catches /proc and read-only mounts, even as root),
// and `path` itself is not a folder. Throws BadInput naming the path as given otherwise. Call it
// before any expensive work so bad paths fail fast.
void check_writable(const std::filesystem::path& path);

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
    // Writes `path`'s content to its temporary with write(tmp). BadInput from `write` is
    // rethrown with the temporary's name replaced by `path`.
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
    std::vector<Entry> entries_;
};

// Calls `write(tmp)` with a temporary path in the target's folder, then renames it to `path`.
// If `write` throws, the temporary is removed and the exception propagates.
void write_atomically(const std::filesystem::path& path,
                      const std::function<void(const std::filesystem::path& tmp)>& write);

// Convenience: atomically write a whole text file.
void write_text_atomically(const std::filesystem::path& path, const std::string& text);

} // namespace aa
