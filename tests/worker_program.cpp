// A program for tests/test_worker.cpp: each request's first argument says what the run does,
// so that the worker's handling of every way a run can end is tested on its own.
//   echo WORDS...   prints the words on stdout and "err" on stderr, exit 0
//   status N        returns N
//   exit N          ends the process with std::exit(N) (the worker ends with it)
//   crash           raises SIGSEGV
//   sleep S         sleeps S seconds, then exit 0
//   cwd             prints the working folder
#include "app/tool_main.h"

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <string>
#include <thread>

static int run_program(int argc, char** argv) {
    const std::string what = argc > 1 ? argv[1] : "";
    if (what == "echo") {
        for (int i = 2; i < argc; ++i)
            std::cout << argv[i] << (i + 1 < argc ? " " : "\n");
        std::cerr << "err\n";
        return 0;
    }
    if (what == "status" && argc > 2) return std::atoi(argv[2]);
    if (what == "exit" && argc > 2) std::exit(std::atoi(argv[2]));
    if (what == "crash") std::raise(SIGSEGV);
    if (what == "sleep" && argc > 2) {
        std::this_thread::sleep_for(std::chrono::duration<double>(std::atof(argv[2])));
        return 0;
    }
    if (what == "cwd") {
        std::cout << std::filesystem::current_path().string() << "\n";
        return 0;
    }
    std::fprintf(stderr, "worker_program: unknown request '%s'\n", what.c_str());
    return 2;
}

int main(int argc, char** argv) {
    return aa::program_main(argc, argv, run_program);
}
