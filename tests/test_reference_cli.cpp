// refrast on the command line: good runs write the image and one line of JSON; bad input
// gives exit status 2, one line on stderr naming the problem, and no output file.
#include "image/image.h"
#include "worker_client.h"

#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <unistd.h>

namespace fs = std::filesystem;

namespace {

// refrast sits beside this test in the build's bin folder (CTest also says so in AA_BIN_DIR).
fs::path refrast() {
    if (const char* dir = std::getenv("AA_BIN_DIR")) return fs::path(dir) / "refrast";
    return fs::read_symlink("/proc/self/exe").parent_path() / "refrast";
}

struct Run {
    int status;
    std::string out, err;
};

struct Workdir {
    fs::path dir;
    Workdir() {
        dir = fs::temp_directory_path() / ("test_refrast_" + std::to_string(::getpid()));
        fs::create_directories(dir);
        std::ofstream(dir / "scene.json")
            << R"({"width": 8, "height": 6, "projection": {"ortho": [0, 8, 0, 6, -1, 1]},
                   "primitives": [{"type": "triangle", "vertices": [[1,1,0],[7,2,0],[3,5,0]],
                                   "color": [1, 0.5, 0, 1]}]})";
        std::ofstream(dir / "pattern.json") << R"([[0.25, 0.25], {"position": [0.75, 0.75]}])";
    }
    ~Workdir() { fs::remove_all(dir); }

    // One refrast worker for the whole test binary (worker_client.h).
    Run run(const std::string& args) const {
        static aa::test::BatchedProgram program(refrast().string());
        const aa::test::ProgramRun r = program.run(dir.string(), args);
        return {r.status, r.out, r.err};
    }
};

} // namespace

TEST_CASE("refrast: each mode writes its image and reports one JSON line") {
    REQUIRE(fs::exists(refrast()));
    const Workdir w;
    for (const std::string mode :
         {"--mode exact --edge-mask-out mask.png", "--mode emulate --pattern-file pattern.json",
          "--mode emulate --samples-grid 3 --geometry fixed --pass-bits 8",
          "--mode filtered --filter tent"}) {
        INFO(mode);
        const Run r = w.run("--scene scene.json --out image.exr --json " + mode);
        CHECK(r.status == 0);
        CHECK(r.err.empty());
        CHECK(r.out.find("{\"") == 0);
        CHECK(r.out.find("\"tool\":\"refrast\"") != std::string::npos);
        CHECK(r.out.find("\"ms\":") != std::string::npos);
        CHECK(std::count(r.out.begin(), r.out.end(), '\n') == 1);
        const aa::Image im = aa::read_image(w.dir / "image.exr");
        CHECK(im.width == 8);
        CHECK(im.height == 6);
        fs::remove(w.dir / "image.exr");
    }
    CHECK(fs::exists(w.dir / "mask.png"));
}

TEST_CASE("refrast: bad input exits 2 with one line naming the problem, writes nothing") {
    REQUIRE(fs::exists(refrast()));
    const Workdir w;
    std::ofstream(w.dir / "bad_pattern.json") << R"([{"position": [0.5]}])";
    const std::pair<std::string, std::string> cases[] = {
        {"--scene scene.json --out x.jpg", ".jpg"},
        {"--scene missing.json --out x.exr", "missing.json"},
        {"--scene pattern.json --out x.exr", "pattern.json"},
        {"--scene scene.json --out x.exr --mode fast", "--mode"},
        {"--scene scene.json --out x.exr --no-such-flag", "--no-such-flag"},
        {"--scene scene.json --out x.exr --mode emulate", "--pattern-file"},
        {"--scene scene.json --out x.exr --mode emulate --pattern-file bad_pattern.json",
         "bad_pattern.json"},
        {"--scene scene.json --out x.exr --threads -2", "--threads"},
        {"--scene scene.json --out x.exr --time 1.5", "--time"},
        {"--scene scene.json --out x.exr --mode filtered --filter lanczos", "--filter"},
        {"--scene scene.json --out x.exr --edge-mask-out m.exr", "--edge-mask-out"},
        {"--scene scene.json --out no_folder/x.exr", "no_folder"},
    };
    for (const auto& [args, named] : cases) {
        INFO(args);
        const Run r = w.run(args);
        CHECK(r.status == 2);
        CHECK(r.err.find(named) != std::string::npos);
        CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
        CHECK_FALSE(fs::exists(w.dir / "x.exr"));
        CHECK_FALSE(fs::exists(w.dir / "x.jpg"));
        CHECK_FALSE(fs::exists(w.dir / "m.exr"));
    }
}
