#include "core/serve_client.h"

#include "core/json_text.h"

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <spawn.h>
#include <stdexcept>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

namespace aa::serve {

namespace {

bool serving_enabled() {
    const char* v = std::getenv("AA_SERVE");
    return !(v && std::string(v) == "0");
}

std::string read_all(int fd) {
    std::string text;
    char buf[65536];
    for (ssize_t n; (n = read(fd, buf, sizeof buf)) != 0;) {
        if (n < 0) {
            if (errno == EINTR) continue;
            break;
        }
        text.append(buf, std::size_t(n));
    }
    close(fd);
    return text;
}

} // namespace

RunResult ServedProgram::run(const std::vector<std::string>& args, double timeout_s,
                             const std::string& cwd) {
    // A request is JSON, which holds only UTF-8: arguments of other bytes (a Latin-1 path) run
    // as their own process, so that the program sees exactly the bytes it was given.
    bool utf8 = utf8_replaced(cwd) == cwd;
    for (const std::string& a : args)
        utf8 = utf8 && utf8_replaced(a) == a;
    if (!serving_enabled() || !utf8) return run_alone(args, cwd);
    if (!to_server_) start();
    nlohmann::json request{{"args", args}, {"timeout_s", timeout_s}};
    if (!cwd.empty()) request["cwd"] = cwd;
    // The GL driver is chosen by the environment (GALLIUM_DRIVER=softpipe, ...), read when the
    // child makes its context: this caller's choice goes with each request, since a pool's
    // server was started with the pool's environment (scripts/aa_serve.py does the same).
    nlohmann::json env = nlohmann::json::object();
    for (char** e = environ; *e; ++e) {
        const std::string_view var(*e);
        const std::size_t eq = var.find('=');
        if (eq == std::string_view::npos) continue;
        for (const char* prefix : {"GALLIUM_", "LP_", "MESA_", "LIBGL_", "EGL_", "__EGL_", "__GLX_"})
            if (var.substr(0, eq).starts_with(prefix)) {
                env[std::string(var.substr(0, eq))] = std::string(var.substr(eq + 1));
                break;
            }
    }
    if (!env.empty()) request["env"] = env;
    const std::string line = json_text(request) + "\n";
    std::string text;
    if (std::fputs(line.c_str(), to_server_) >= 0 && std::fflush(to_server_) == 0) {
        char* reply = nullptr;
        std::size_t capacity = 0;
        const ssize_t n = getline(&reply, &capacity, from_server_);
        if (n > 0) text.assign(reply, std::size_t(n));
        std::free(reply);
    }
    if (text.empty()) {
        stop(); // the next request starts a new server
        throw std::runtime_error(path_ + " --serve ended without answering");
    }
    const nlohmann::json j = nlohmann::json::parse(text);
    RunResult r{j.at("rc").get<int>(), j.at("stdout").get<std::string>(),
                j.at("stderr").get<std::string>(), j.value("wall_s", 0.0)};
    if (j.value("timed_out", false)) r.err += "timed out after " + std::to_string(timeout_s) + " s";
    return r;
}

// Without a server: posix_spawn with stdout and stderr captured (the child's whole start-up,
// the image module included, paid for this one run).
RunResult ServedProgram::run_alone(const std::vector<std::string>& args,
                                   const std::string& cwd) const {
    int out[2], err[2];
    if (pipe2(out, O_CLOEXEC) != 0 || pipe2(err, O_CLOEXEC) != 0)
        throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, out[1], STDOUT_FILENO);
    posix_spawn_file_actions_adddup2(&fa, err[1], STDERR_FILENO);
    posix_spawn_file_actions_addopen(&fa, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
    if (!cwd.empty()) posix_spawn_file_actions_addchdir_np(&fa, cwd.c_str());
    // A relative path names the program from here, not from `cwd`.
    const std::string exe =
        cwd.empty() ? path_ : std::filesystem::absolute(path_).lexically_normal().string();
    std::vector<char*> argv{const_cast<char*>(exe.c_str())};
    for (const std::string& a : args)
        argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    const auto t0 = std::chrono::steady_clock::now();
    pid_t pid = -1;
    const int rc = posix_spawn(&pid, exe.c_str(), &fa, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    close(out[1]);
    close(err[1]);
    if (rc != 0) {
        close(out[0]);
        close(err[0]);
        throw std::runtime_error(path_ + ": cannot start: " + std::strerror(rc));
    }
    RunResult r;
    // stderr is small (one line); read stdout first, then stderr (no deadlock at these sizes).
    r.out = read_all(out[0]);
    r.err = read_all(err[0]);
    int status = 0;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return r;
}

// The socket of the test run's pool server of this program ($AA_SERVE_POOL, started by
// scripts/aa_serve.py pool-start for the same bin folder), if there is one.
bool ServedProgram::connect_pool() {
    const char* pool = std::getenv("AA_SERVE_POOL");
    if (!pool || !*pool) return false;
    std::ifstream bin_file(std::string(pool) + "/bin");
    std::string pool_bin;
    std::getline(bin_file, pool_bin);
    std::error_code ec;
    const auto exe = std::filesystem::canonical(path_, ec);
    if (ec || pool_bin.empty() || exe.parent_path().string() != pool_bin) return false;
    const std::string sock = std::string(pool) + "/" + exe.filename().string() + ".sock";
    sockaddr_un addr{};
    if (sock.size() >= sizeof addr.sun_path) return false;
    addr.sun_family = AF_UNIX;
    std::memcpy(addr.sun_path, sock.c_str(), sock.size() + 1);
    const int fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd < 0) return false;
    if (connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
        close(fd);
        return false;
    }
    to_server_ = fdopen(fcntl(fd, F_DUPFD_CLOEXEC, 0), "w");
    from_server_ = fdopen(fd, "r");
    return true;
}

void ServedProgram::start() {
    std::signal(SIGPIPE, SIG_IGN); // a server that died shows as a failed write, not a signal
    if (connect_pool()) return;
    int in[2], out[2];
    if (pipe2(in, O_CLOEXEC) != 0 || pipe2(out, O_CLOEXEC) != 0)
        throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, in[0], STDIN_FILENO);
    posix_spawn_file_actions_adddup2(&fa, out[1], STDOUT_FILENO);
    posix_spawn_file_actions_addopen(&fa, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
    char* argv[] = {const_cast<char*>(path_.c_str()), const_cast<char*>("--serve"), nullptr};
    const int rc = posix_spawn(&pid_, path_.c_str(), &fa, nullptr, argv, environ);
    posix_spawn_file_actions_destroy(&fa);
    close(in[0]);
    close(out[1]);
    if (rc != 0) {
        close(in[1]);
        close(out[0]);
        pid_ = -1;
        throw std::runtime_error(path_ + ": cannot start: " + std::strerror(rc));
    }
    to_server_ = fdopen(in[1], "w");
    from_server_ = fdopen(out[0], "r");
}

void ServedProgram::stop() {
    if (to_server_) std::fclose(to_server_); // end of input: the server exits
    if (from_server_) std::fclose(from_server_);
    if (pid_ > 0) waitpid(pid_, nullptr, 0);
    to_server_ = from_server_ = nullptr;
    pid_ = -1;
}

} // namespace aa::serve
