// Error kinds shared by every program of the suite, and the exit status each one maps to.
#pragma once
#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>

namespace aa {

// Exit statuses: every program uses these and only these.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;      // ran, but failed a check (or GL, or a write)
inline constexpr int kExitBadInput = 2;     // the user's input is wrong: CLI, scene, image, path
inline constexpr int kExitUnavailable = 77; // a capability is missing: backend, accum buffer, ...
                                            // (77 is the automake/CTest "skipped" convention)

// The user's input is wrong. The message is one line and names the file and field or flag.
struct BadInput : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// The driver or build lacks something the run needs. Tests report it as SKIP with this reason.
struct Unavailable : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// Writing an output file failed after its path was accepted (a full disk, a quota, a file-size
// limit, an I/O error): not the user's input, so exit 1 (any std::exception), and the file is
// not left behind. The message names the path as the user gave it and the reason.
struct WriteFailed : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// `text` made fit for a one-line message: trailing line breaks are dropped, inner ones and tabs
// become spaces, other control bytes and bytes outside ASCII (raw bytes of a non-UTF-8 file,
// say) become \xNN, and text longer than `max_chars` is cut to end in "...". Every message
// the suite prints for bad input goes through it (app/tool_main.h).
inline std::string one_line(std::string_view text, std::size_t max_chars = std::string::npos) {
    while (!text.empty() && (text.back() == '\n' || text.back() == '\r'))
        text.remove_suffix(1);
    std::string out;
    for (unsigned char c : text) {
        if (c == '\n' || c == '\r' || c == '\t') {
            out += ' ';
        } else if (c >= 0x20 && c < 0x7f) {
            out += char(c);
        } else {
            static const char* hex = "0123456789abcdef";
            out += "\\x";
            out += hex[c >> 4];
            out += hex[c & 15];
        }
        if (out.size() > max_chars) return out.substr(0, max_chars - 3) + "...";
    }
    return out;
}

} // namespace aa
