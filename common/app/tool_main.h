// The suite's command-line conventions in one place, for the samples (sample_app.h) and the
// tools alike. A program that fails says so in ONE printable ASCII line on stderr (one_line,
// core/errors.h) and exits with the status of core/errors.h:
//   2  "<program>: <what>"        bad input: a flag, a file, a path (BadInput, CLI11 errors)
//   77 "SKIP: <program>: <why>"   the driver or build lacks something (Unavailable)
//   1  "<program>: error: <what>" anything else
#pragma once

#include "core/errors.h"
#include "core/worker.h"

#include <CLI/CLI.hpp>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <functional>
#include <stdexcept>
#include <string>

namespace aa {

// Thrown by parse_cli after --help has been printed: the program ends with `status`.
struct ExitNow {
    int status;
};

// A check for a floating-point flag's every value: text that reads as a number but not a finite
// one ("nan", "inf", "1e999") is refused. Anything else is left to the flag's conversion and its
// own checks. (CLI::Range alone lets NaN through: NaN is neither below nor above a range.)
inline CLI::Validator FiniteNumber() {
    return CLI::Validator(
        [](std::string& text) -> std::string {
            const char* begin = text.c_str();
            char* end = nullptr;
            const double v = std::strtod(begin, &end);
            if (end != begin && *end == '\0' && !std::isfinite(v))
                return "'" + text + "' is not a finite number";
            return {};
        },
        "", "FINITE");
}

// Gives every floating-point option of `app` and its subcommands the FiniteNumber check, so that
// no program needs to remember it flag by flag. CLI11 names the type of a float, a double and
// of lists and optionals of them "FLOAT" (detail::type_name); a list's check runs on each item.
// The check goes first (transform() puts it at the front, check() would append it), so that
// "inf" is refused as not finite rather than as out of a flag's range.
inline void require_finite_floats(CLI::App& app) {
    for (CLI::Option* option : app.get_options()) {
        // The type itself: get_type_name() appends each check's description after a ':'.
        const std::string full = option->get_type_name();
        if (full.substr(0, full.find(':')).find("FLOAT") != std::string::npos)
            option->transform(FiniteNumber());
    }
    for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; }))
        require_finite_floats(*sub);
}

// Parses argv into `app`, every float flag checked to be finite first (require_finite_floats).
// --help prints the help and throws ExitNow; a parse error throws BadInput with CLI11's message
// on one line.
inline void parse_cli(CLI::App& app, int argc, char** argv) {
    require_finite_floats(app);
    try {
        app.parse(argc, argv);
    } catch (const CLI::Success& e) { // --help, --help-all
        throw ExitNow{app.exit(e)};
    } catch (const CLI::ParseError& e) {
        throw BadInput(one_line(e.what()) + " (see --help)");
    }
}

// CLI::Range for integer flags, telling "not an integer" ("abc", "1.5") apart from "out of range"
// (CLI::Range says "not in range" for both).
inline CLI::Validator IntegerIn(long long lo, long long hi) {
    const std::string range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
    return CLI::Validator(
        [lo, hi, range](std::string& text) -> std::string {
            std::size_t used = 0;
            long long v = 0;
            try {
                v = std::stoll(text, &used, 10);
            } catch (const std::out_of_range&) {
                return "'" + text + "' is not in " + range;
            } catch (const std::exception&) {
                used = 0;
            }
            if (used == 0 || used != text.size()) return "'" + text + "' is not an integer";
            if (v < lo || v > hi) return "'" + text + "' is not in " + range;
            return {};
        },
        "INT in " + range);
}

// Runs body() and maps what it throws to the conventions above.
inline int tool_main(const std::string& program, const std::function<int()>& body) {
    // Past a file-size limit (ulimit -f) write() then fails with EFBIG, reported like a full
    // disk (core/atomic_file.h), instead of SIGXFSZ killing the program with its temporaries.
    std::signal(SIGXFSZ, SIG_IGN);
    try {
        return body();
    } catch (const ExitNow& e) {
        return e.status;
    } catch (const BadInput& e) {
        std::fprintf(stderr, "%s: %s\n", program.c_str(), one_line(e.what()).c_str());
        return kExitBadInput;
    } catch (const Unavailable& e) {
        std::fprintf(stderr, "SKIP: %s: %s\n", program.c_str(), one_line(e.what()).c_str());
        return kExitUnavailable;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "%s: error: %s\n", program.c_str(), one_line(e.what()).c_str());
        return kExitFailure;
    }
}

// A program that parses its own argv inside run(argc, argv).
inline int tool_main(const std::string& program, int argc, char** argv,
                     const std::function<int(int, char**)>& run) {
    return tool_main(program, [&] { return run(argc, argv); });
}

// The usual body: parse `app`, then run(); everything reported by tool_main.
inline int tool_main(CLI::App& app, int argc, char** argv, const std::function<int()>& run) {
    return tool_main(app.get_name(), [&] {
        parse_cli(app, argc, argv);
        return run();
    });
}

// Every program's main: `PROGRAM --batch` is a worker that runs many requests in this process
// (core/worker.h), each through `program` exactly as a process would run it, so `program` must
// build everything it parses into (its CLI::App, its flags' variables) anew on each call;
// anything else runs `program` once.
inline int program_main(int argc, char** argv, int (*program)(int, char**)) {
    if (worker::requested(argc, argv)) return worker::serve_requests(argv[0], program);
    return program(argc, argv);
}

} // namespace aa
