// aa_scenes — lists the built-in scenes and writes them as scene files (examples for users, and
// the inputs of the stored ideal images in reference_images/).
#include "app/tool_main.h"
#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/json_text.h"
#include "scene/builtin.h"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

// The program's body, run once per process or once per request of a --batch worker.
static int run_program(int argc, char** argv) {
    CLI::App cli("Built-in scenes of aa-suite", "aa_scenes");
    std::string write_dir, print_name;
    bool list = false;
    cli.add_flag("--list", list, "print the names");
    cli.add_option("--write", write_dir, "write every built-in scene as DIR/<name>.json");
    cli.add_option("--print", print_name, "print one scene as JSON");
    return aa::tool_main(cli, argc, argv, [&] {
        if (list)
            for (const auto& n : aa::builtin_scene_names())
                std::cout << n << "\n";
        if (!print_name.empty())
            std::cout << aa::json_text(aa::scene_to_json(aa::builtin_scene(print_name)), 1) << "\n";
        if (!write_dir.empty()) { // all or nothing: a full disk leaves none of the files
            aa::OutputFiles files;
            for (const auto& n : aa::builtin_scene_names())
                files.add("--write", write_dir + "/" + n + ".json");
            for (const auto& n : aa::builtin_scene_names())
                files.stage(write_dir + "/" + n + ".json",
                            aa::json_text(aa::scene_to_json(aa::builtin_scene(n)), 1) + "\n");
            files.commit();
        }
        return aa::kExitOk;
    });
}

int main(int argc, char** argv) {
    return aa::program_main(argc, argv, run_program);
}
