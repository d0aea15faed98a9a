// Catch2's main, plus the start-up record every program of the suite writes
// (core/startup.h): the start-up benchmark counts the test binaries too.
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

#include "core/startup.h"

#include <filesystem>

int main(int argc, char** argv) {
    const std::string name = std::filesystem::path(argc > 0 ? argv[0] : "test").filename();
    aa::startup::main_entered(name.c_str());
    return Catch::Session().run(argc, argv);
}
