// test_gl's main: Catch2 with one more option, --backend osmesa|egl[,...]. A backend this build
// or machine lacks makes the whole run a SKIP (exit 77, CTest's SKIP_RETURN_CODE).
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

#include "core/errors.h"
#include "test_gl_common.h"

#include <cstdio>
#include <sstream>

namespace aa::gl::test {
namespace {
std::vector<Backend> g_backends;
}
const std::vector<Backend>& backends() {
    return g_backends;
}
} // namespace aa::gl::test

int main(int argc, char** argv) {
    Catch::Session session;
    std::string list;
    using namespace Catch::clara;
    session.cli(session.cli() |
                Opt(list, "osmesa|egl[,...]")["--backend"]("the GL backend(s) to test"));
    if (int rc = session.applyCommandLine(argc, argv)) return rc;
    if (list.empty()) {
        std::fprintf(stderr, "test_gl: --backend osmesa|egl is required\n");
        return aa::kExitBadInput;
    }
    try {
        std::stringstream in(list);
        for (std::string name; std::getline(in, name, ',');)
            aa::gl::test::g_backends.push_back(aa::gl::parse_backend(name));
        for (auto b : aa::gl::test::g_backends) {
            aa::gl::ContextConfig probe;
            probe.backend = b;
            probe.width = probe.height = 8;
            auto ctx = aa::gl::create_context(probe);
            std::printf("backend %s: %s, %s, %s\n", aa::gl::to_string(b).c_str(),
                        ctx->renderer().c_str(), ctx->gl_version().c_str(),
                        ctx->device_name().c_str());
        }
    } catch (const aa::BadInput& e) {
        std::fprintf(stderr, "test_gl: %s\n", e.what());
        return aa::kExitBadInput;
    } catch (const aa::Unavailable& e) {
        std::printf("SKIP: %s\n", e.what());
        return aa::kExitUnavailable;
    }
    return session.run();
}
