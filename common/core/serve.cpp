#include "core/serve.h"

#include "core/errors.h"
#include "core/startup.h"

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <iostream>
#include <nlohmann/json.hpp>
#include <poll.h>
#include <string>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

namespace aa::serve {
namespace {

std::vector<void (*)()>& preload_hooks() {
    static std::vector<void (*)()> hooks;
    return hooks;
}

struct Request {
    std::vector<std::string> args;
    double timeout_s = 0.0; // 0: none
};

Request parse_request(const std::string& line) {
    const nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
    if (!j.is_object() || !j.contains("args") || !j["args"].is_array())
        throw BadInput("a request is a JSON object with an \"args\" array of strings");
    Request r;
    for (const auto& a : j["args"]) {
        if (!a.is_string()) throw BadInput("request args must be strings");
        r.args.push_back(a.get<std::string>());
    }
    if (j.contains("timeout_s")) {
        if (!j["timeout_s"].is_number() || !(j["timeout_s"].get<double>() > 0.0))
            throw BadInput("request timeout_s must be a positive number");
        r.timeout_s = j["timeout_s"].get<double>();
    }
    for (const auto& [key, value] : j.items())
        if (key != "args" && key != "timeout_s")
            throw BadInput("unknown request field '" + one_line(key, 40) + "'");
    return r;
}

std::string read_all(int fd) {
    std::string text;
    lseek(fd, 0, SEEK_SET);
    char buf[65536];
    for (ssize_t n; (n = read(fd, buf, sizeof buf)) > 0;)
        text.append(buf, std::size_t(n));
    return text;
}

int memory_file(const char* name) {
    const int fd = memfd_create(name, MFD_CLOEXEC);
    if (fd < 0) throw std::runtime_error(std::string("memfd_create: ") + std::strerror(errno));
    return fd;
}

// Runs one request in a child and describes the outcome as the response object.
nlohmann::json serve_one(char* argv0, const Request& req,
                         const std::function<int(int, char**)>& run) {
    const int out_fd = memory_file("stdout"), err_fd = memory_file("stderr");
    std::cout.flush();
    std::fflush(nullptr);
    const auto t0 = std::chrono::steady_clock::now();
    const pid_t pid = fork();
    if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
    if (pid == 0) {
        dup2(out_fd, STDOUT_FILENO);
        dup2(err_fd, STDERR_FILENO);
        const int null_fd = open("/dev/null", O_RDONLY);
        if (null_fd >= 0) dup2(null_fd, STDIN_FILENO);
        std::vector<std::string> storage = req.args;
        std::vector<char*> child_argv{argv0};
        for (std::string& a : storage)
            child_argv.push_back(a.data());
        child_argv.push_back(nullptr);
        const int rc = run(int(child_argv.size()) - 1, child_argv.data());
        // _exit, not exit: some libraries the image codec pulls in (log4cplus) join, in an exit
        // handler, a thread that only the parent has, and the child would wait forever.
        std::cout.flush();
        std::cerr.flush();
        std::fflush(nullptr);
        startup::write_record();
        _exit(rc);
    }
    // Wait with a deadline: a pidfd becomes readable when the child ends.
    const int pidfd = int(syscall(SYS_pidfd_open, pid, 0));
    bool timed_out = false;
    if (pidfd >= 0) {
        pollfd p{pidfd, POLLIN, 0};
        const int ms = req.timeout_s > 0 ? int(req.timeout_s * 1000.0) : -1;
        int r;
        while ((r = poll(&p, 1, ms)) < 0 && errno == EINTR) {
        }
        if (r == 0) {
            timed_out = true;
            kill(pid, SIGKILL);
        }
        close(pidfd);
    }
    int status = 0;
    rusage usage{};
    while (wait4(pid, &status, 0, &usage) < 0 && errno == EINTR) {
    }
    const double wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double cpu_s = double(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
                         1e-6 * double(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
    const int rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    nlohmann::json resp = {{"rc", rc},
                           {"stdout", read_all(out_fd)},
                           {"stderr", read_all(err_fd)},
                           {"wall_s", wall_s},
                           {"cpu_s", cpu_s},
                           {"timed_out", timed_out}};
    close(out_fd);
    close(err_fd);
    return resp;
}

} // namespace

bool requested(int argc, char** argv) {
    return argc == 2 && std::string_view(argv[1]) == "--serve";
}

void add_preload(void (*hook)()) {
    preload_hooks().push_back(hook);
}

int run_server(int /*argc*/, char** argv, const std::function<int(int, char**)>& run) {
    // A failed preload is not the server's failure: each child meets it again and reports it
    // the way the program would alone.
    for (void (*hook)() : preload_hooks()) {
        try {
            hook();
        } catch (const std::exception&) {
        }
    }
    std::signal(SIGPIPE, SIG_IGN);
    std::string line;
    while (std::getline(std::cin, line)) {
        if (line.empty()) continue;
        nlohmann::json resp;
        try {
            resp = serve_one(argv[0], parse_request(line), run);
        } catch (const BadInput& e) {
            resp = {{"rc", kExitBadInput},
                    {"stdout", ""},
                    {"stderr", std::string("--serve: bad request: ") + one_line(e.what()) + "\n"},
                    {"wall_s", 0.0},
                    {"cpu_s", 0.0},
                    {"timed_out", false}};
        }
        std::cout << resp.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) << '\n'
                  << std::flush;
        if (!std::cout) return kExitFailure; // the client went away
    }
    return kExitOk;
}

} // namespace aa::serve
