#include "core/serve.h"

#include "core/errors.h"
#include "core/startup.h"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdint>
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
#include <sys/socket.h>
#include <sys/syscall.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

namespace aa::serve {
namespace {

// Modules loaded on demand (add_module). The server loads them before its first child, or,
// with AA_SERVE_LAZY=1, once a child has needed one (the child marks it in memory shared with
// the server): then a program whose runs never need a module never pays for it.
constexpr int kMaxModules = 8;
struct Module {
    void (*load)() = nullptr;
    bool loaded_here = false;
};
std::vector<Module>& modules() {
    static std::vector<Module> m;
    return m;
}
volatile int* g_needed = nullptr; // kMaxModules flags, MAP_SHARED between server and children

void load_needed_modules() {
    for (std::size_t i = 0; i < modules().size(); ++i) {
        Module& m = modules()[i];
        if (m.loaded_here || !g_needed[i]) continue;
        m.loaded_here = true;
        try { // a failure is each child's to report, as the program alone would
            m.load();
        } catch (const std::exception&) {
        }
    }
}

struct Request {
    std::vector<std::string> args;
    std::string cwd;                                      // "": the server's
    std::vector<std::pair<std::string, std::string>> env; // set in the child
    double timeout_s = 0.0;                               // 0: none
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
    if (j.contains("cwd")) {
        if (!j["cwd"].is_string()) throw BadInput("request cwd must be a string");
        r.cwd = j["cwd"].get<std::string>();
    }
    if (j.contains("env")) {
        if (!j["env"].is_object()) throw BadInput("request env must be an object of strings");
        for (const auto& [name, value] : j["env"].items()) {
            if (!value.is_string() || name.empty() || name.find('=') != std::string::npos)
                throw BadInput("request env must map variable names to strings");
            r.env.emplace_back(name, value.get<std::string>());
        }
    }
    for (const auto& [key, value] : j.items())
        if (key != "args" && key != "timeout_s" && key != "cwd" && key != "env")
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

std::string base64(const std::string& bytes) {
    static const char* digits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    for (std::size_t i = 0; i < bytes.size(); i += 3) {
        const std::size_t n = std::min<std::size_t>(3, bytes.size() - i);
        std::uint32_t v = 0;
        for (std::size_t k = 0; k < 3; ++k)
            v = v << 8 | (k < n ? std::uint8_t(bytes[i + k]) : 0u);
        for (std::size_t k = 0; k < 4; ++k)
            out += k <= n ? digits[(v >> (18 - 6 * k)) & 63] : '=';
    }
    return out;
}

// A child's output as JSON text. Bytes that are not UTF-8 (a hostile file's contents echoed)
// are replaced there, and also sent as base64 in "<name>_b64", so a client can check the bytes
// the program wrote (tests/bad_input.py does).
void put_output(nlohmann::json& resp, const std::string& name, const std::string& bytes) {
    resp[name] = bytes;
    try {
        (void)nlohmann::json(bytes).dump(); // strict: throws on invalid UTF-8
    } catch (const nlohmann::json::type_error&) {
        resp[name + "_b64"] = base64(bytes);
    }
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
        if (null_fd >= 0) {
            dup2(null_fd, STDIN_FILENO);
            close(null_fd);
        }
        for (const auto& [name, value] : req.env)
            setenv(name.c_str(), value.c_str(), 1);
        if (!req.cwd.empty() && chdir(req.cwd.c_str()) != 0) {
            std::fprintf(stderr, "--serve: cannot enter cwd '%s': %s\n",
                         one_line(req.cwd, 200).c_str(), std::strerror(errno));
            _exit(kExitBadInput);
        }
        std::vector<std::string> storage = req.args;
        std::vector<char*> child_argv{argv0};
        for (std::string& a : storage)
            child_argv.push_back(a.data());
        child_argv.push_back(nullptr);
        int rc = kExitFailure;
        try { // run() reports its own errors; this only keeps a child out of the server's loop
            rc = run(int(child_argv.size()) - 1, child_argv.data());
        } catch (const std::exception& e) {
            std::fprintf(stderr, "--serve: error: %s\n", one_line(e.what()).c_str());
        } catch (...) {
            std::fprintf(stderr, "--serve: error: unknown exception\n");
        }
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
    if (pidfd < 0 && req.timeout_s > 0) { // no deadline to keep (Linux < 5.3): say so
        const int e = errno;
        kill(pid, SIGKILL);
        waitpid(pid, nullptr, 0);
        throw std::runtime_error(std::string("--serve: timeout_s needs pidfd_open: ") +
                                 std::strerror(e));
    }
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
    nlohmann::json resp = {
        {"rc", rc}, {"wall_s", wall_s}, {"cpu_s", cpu_s}, {"timed_out", timed_out}};
    put_output(resp, "stdout", read_all(out_fd));
    put_output(resp, "stderr", read_all(err_fd));
    close(out_fd);
    close(err_fd);
    return resp;
}

} // namespace

bool requested(int argc, char** argv) {
    return argc == 2 && std::string_view(argv[1]) == "--serve";
}

int add_module(void (*load)()) {
    if (modules().size() >= std::size_t(kMaxModules))
        throw std::logic_error("serve: too many on-demand modules");
    modules().push_back({load, false});
    return int(modules().size()) - 1;
}

void module_loaded(int id) {
    if (g_needed && id >= 0 && id < kMaxModules) g_needed[id] = 1;
}

namespace {

void prepare_modules() {
    void* shared = mmap(nullptr, sizeof(int) * kMaxModules, PROT_READ | PROT_WRITE,
                        MAP_SHARED | MAP_ANONYMOUS, -1, 0);
    if (shared == MAP_FAILED)
        throw std::runtime_error(std::string("--serve: mmap: ") + std::strerror(errno));
    g_needed = static_cast<volatile int*>(shared);
    // Eager by default: a sweep's first run needs the modules too, and loading them here saves
    // that child its own copy. AA_SERVE_LAZY=1 waits for a child to need each module: for runs
    // that mostly fail before any work (the bad-input suite).
    const char* lazy = std::getenv("AA_SERVE_LAZY");
    if (!(lazy && std::string_view(lazy) == "1"))
        for (std::size_t i = 0; i < modules().size(); ++i)
            g_needed[i] = 1;
    load_needed_modules();
}

// The request loop: lines on stdin, answers on stdout.
int serve_lines(char* argv0, const std::function<int(int, char**)>& run) {
    std::string line;
    while (std::getline(std::cin, line)) {
        if (line.empty()) continue;
        nlohmann::json resp;
        try {
            resp = serve_one(argv0, parse_request(line), run);
        } catch (const BadInput& e) {
            resp = {{"rc", kExitBadInput},
                    {"stdout", ""},
                    {"stderr", std::string("--serve: bad request: ") + one_line(e.what()) + "\n"},
                    {"wall_s", 0.0},
                    {"cpu_s", 0.0},
                    {"timed_out", false}};
        }
        load_needed_modules();
        std::cout << resp.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) << '\n'
                  << std::flush;
        if (!std::cout) return kExitFailure; // the client went away
    }
    return kExitOk;
}

volatile std::sig_atomic_t g_stop = 0;

} // namespace

bool socket_requested(int argc, char** argv) {
    return argc == 3 && std::string_view(argv[1]) == "--serve-socket";
}

int run_server(int /*argc*/, char** argv, const std::function<int(int, char**)>& run) {
    prepare_modules();
    std::signal(SIGPIPE, SIG_IGN);
    return serve_lines(argv[0], run);
}

int run_socket_server(int /*argc*/, char** argv, const std::function<int(int, char**)>& run) {
    const std::string path = argv[2];
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    if (path.empty() || path.size() >= sizeof addr.sun_path)
        throw BadInput("--serve-socket: the socket path must be 1 to " +
                       std::to_string(sizeof addr.sun_path - 1) + " characters");
    std::memcpy(addr.sun_path, path.c_str(), path.size() + 1);
    const int listen_fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (listen_fd < 0) throw std::runtime_error(std::string("socket: ") + std::strerror(errno));
    unlink(path.c_str()); // a socket left by a server that was killed
    if (bind(listen_fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0 ||
        listen(listen_fd, 16) != 0)
        throw BadInput("--serve-socket: cannot listen on '" + one_line(path, 200) +
                       "': " + std::strerror(errno));
    prepare_modules();
    std::signal(SIGPIPE, SIG_IGN);
    std::signal(SIGCHLD, SIG_IGN); // connection handlers are reaped by the kernel
    struct sigaction stop {};
    stop.sa_handler = [](int) { g_stop = 1; };
    sigaction(SIGTERM, &stop, nullptr); // no SA_RESTART: poll returns, the server exits cleanly
    sigaction(SIGINT, &stop, nullptr);
    // A server nobody stopped (its client crashed) goes away after ten idle minutes.
    constexpr int kIdleMs = 600 * 1000;
    while (!g_stop) {
        pollfd p{listen_fd, POLLIN, 0};
        const int r = poll(&p, 1, kIdleMs);
        if (r == 0) break;
        if (r < 0) continue; // EINTR: g_stop is checked
        const int conn = accept4(listen_fd, nullptr, nullptr, SOCK_CLOEXEC);
        if (conn < 0) continue;
        const pid_t pid = fork();
        if (pid == 0) { // one handler per connection: the request loop on the socket
            close(listen_fd);
            std::signal(SIGCHLD, SIG_DFL);
            std::signal(SIGTERM, SIG_DFL);
            dup2(conn, STDIN_FILENO);
            dup2(conn, STDOUT_FILENO);
            close(conn);
            const int rc = serve_lines(argv[0], run);
            std::cout.flush();
            _exit(rc); // see serve_one: no exit handlers in a forked process
        }
        close(conn);
    }
    close(listen_fd);
    unlink(path.c_str());
    return kExitOk;
}

} // namespace aa::serve
