#include "core/worker.h"

#include "core/errors.h"
#include "core/json_text.h"

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <poll.h>
#include <spawn.h>
#include <stdexcept>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

namespace aa::worker {

namespace {

double cpu_seconds() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u); // every thread of the process: llvmpipe's rasterizer threads too
    return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
           1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

bool write_all(int fd, const std::string& text) {
    for (std::size_t done = 0; done < text.size();) {
        const ssize_t n = write(fd, text.data() + done, text.size() - done);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) return false;
        done += std::size_t(n);
    }
    return true;
}

// Where a run's fd 1 or 2 goes: the request's file, or nowhere.
int open_capture(const nlohmann::json& request, const char* key) {
    const std::string path = request.value(key, std::string());
    return open(path.empty() ? "/dev/null" : path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC,
                0644);
}

// What a run may leave in the standard streams besides bytes: formatting and error state.
void reset_stream(std::ostream& s) {
    s.flush();
    s.clear();
    s.flags(std::ios_base::skipws | std::ios_base::dec);
    s.precision(6);
    s.fill(' ');
    s.width(0);
}

// One request, run in this process: its answer line.
std::string run_request(char* argv0, const std::string& line,
                        const std::function<int(int, char**)>& run, int devnull) {
    nlohmann::json request;
    std::vector<std::string> args;
    try {
        request = nlohmann::json::parse(line);
        args = request.at("args").get<std::vector<std::string>>();
    } catch (const std::exception& e) {
        return json_text(nlohmann::json{{"rc", 2}, {"error", "bad request: " + one_line(e.what())}});
    }
    const int out = open_capture(request, "stdout"), err = open_capture(request, "stderr");
    if (out < 0 || err < 0) {
        if (out >= 0) close(out);
        if (err >= 0) close(err);
        return json_text(nlohmann::json{
            {"rc", 2}, {"error", std::string("cannot open a capture file: ") + std::strerror(errno)}});
    }
    const std::filesystem::path home = std::filesystem::current_path();
    const std::string cwd = request.value("cwd", std::string());
    if (!cwd.empty() && chdir(cwd.c_str()) != 0) {
        close(out);
        close(err);
        return json_text(nlohmann::json{{"rc", 2}, {"error", "cannot enter " + cwd}});
    }
    std::vector<char*> argv{argv0};
    for (std::string& a : args)
        argv.push_back(a.data());
    argv.push_back(nullptr);

    std::fflush(nullptr);
    dup2(out, STDOUT_FILENO);
    dup2(err, STDERR_FILENO);
    close(out);
    close(err);
    const auto t0 = std::chrono::steady_clock::now();
    const double cpu0 = cpu_seconds();
    int rc = 1;
    try {
        rc = run(int(args.size()) + 1, argv.data());
    } catch (const std::exception& e) { // the program's own main maps its errors; this is a net
        std::fprintf(stderr, "%s: error: %s\n", argv0, one_line(e.what()).c_str());
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double cpu = cpu_seconds() - cpu0;
    reset_stream(std::cout);
    reset_stream(std::cerr);
    std::fflush(nullptr);
    dup2(devnull, STDOUT_FILENO);
    dup2(devnull, STDERR_FILENO);
    std::filesystem::current_path(home);
    return json_text(nlohmann::json{{"rc", rc}, {"wall_s", wall}, {"cpu_s", cpu}});
}

std::string read_file(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(f), {});
}

// A new folder of our own under $TMPDIR (or /tmp), for the capture files.
std::string make_scratch_dir(const char* prefix) {
    std::string templ = (std::filesystem::temp_directory_path() / prefix).string() + "-XXXXXX";
    if (!mkdtemp(templ.data()))
        throw std::runtime_error(std::string("mkdtemp: ") + std::strerror(errno));
    return templ;
}

bool workers_enabled() {
    const char* v = std::getenv("AA_WORKER");
    return !(v && std::string(v) == "0");
}

} // namespace

bool requested(int argc, char** argv) {
    return argc == 2 && std::strcmp(argv[1], "--batch") == 0;
}

int serve_requests(char* argv0, const std::function<int(int, char**)>& run) {
    // Requests and answers get descriptors of their own: fd 0, 1 and 2 belong to the runs.
    const int requests = fcntl(STDIN_FILENO, F_DUPFD_CLOEXEC, 3);
    const int answers = fcntl(STDOUT_FILENO, F_DUPFD_CLOEXEC, 3);
    const int devnull = open("/dev/null", O_RDWR | O_CLOEXEC);
    if (requests < 0 || answers < 0 || devnull < 0) return 1;
    dup2(devnull, STDIN_FILENO);
    dup2(devnull, STDOUT_FILENO);
    std::signal(SIGPIPE, SIG_IGN); // a client gone shows as a failed write
    std::FILE* in = fdopen(requests, "r");
    char* buf = nullptr;
    std::size_t cap = 0;
    for (ssize_t n; (n = getline(&buf, &cap, in)) > 0;) {
        std::string line(buf, std::size_t(n));
        if (line.find_first_not_of(" \t\r\n") == std::string::npos) continue;
        if (!write_all(answers, run_request(argv0, line, run, devnull) + "\n")) break;
    }
    std::free(buf);
    std::fclose(in);
    return 0;
}

Client::Client(std::string program) : program_(std::move(program)) {}

Client::~Client() {
    stop(false);
    if (!scratch_.empty()) {
        std::error_code ec;
        std::filesystem::remove_all(scratch_, ec);
    }
}

void Client::start() {
    std::signal(SIGPIPE, SIG_IGN); // a worker that died shows as a failed write, not a signal
    if (scratch_.empty()) scratch_ = make_scratch_dir("aa-worker");
    int in[2], out[2];
    if (pipe2(in, O_CLOEXEC) != 0 || pipe2(out, O_CLOEXEC) != 0)
        throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, in[0], STDIN_FILENO);
    posix_spawn_file_actions_adddup2(&fa, out[1], STDOUT_FILENO);
    posix_spawn_file_actions_addopen(&fa, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
    char* argv[] = {program_.data(), const_cast<char*>("--batch"), nullptr};
    const int rc = posix_spawn(&pid_, program_.c_str(), &fa, nullptr, argv, environ);
    posix_spawn_file_actions_destroy(&fa);
    close(in[0]);
    close(out[1]);
    if (rc != 0) {
        close(in[1]);
        close(out[0]);
        pid_ = -1;
        throw std::runtime_error(program_ + ": cannot start: " + std::strerror(rc));
    }
    to_worker_ = in[1];
    from_worker_ = out[0];
    pending_.clear();
}

void Client::stop(bool kill_it) {
    if (to_worker_ >= 0) close(to_worker_); // end of input: the worker exits
    if (from_worker_ >= 0) close(from_worker_);
    to_worker_ = from_worker_ = -1;
    if (pid_ > 0) {
        if (kill_it) kill(pid_, SIGKILL);
        while (waitpid(pid_, nullptr, 0) < 0 && errno == EINTR) {
        }
    }
    pid_ = -1;
}

RunResult Client::run(const std::vector<std::string>& args, double timeout_s,
                      const std::string& cwd) {
    bool utf8 = utf8_replaced(cwd) == cwd;
    for (const std::string& a : args)
        utf8 = utf8 && utf8_replaced(a) == a;
    if (!workers_enabled() || !utf8) return run_alone(args, cwd);
    if (pid_ < 0) start();
    const std::string base = scratch_ + "/" + std::to_string(serial_++);
    nlohmann::json request{{"args", args}, {"stdout", base + ".out"}, {"stderr", base + ".err"}};
    if (!cwd.empty()) request["cwd"] = std::filesystem::absolute(cwd).string();
    RunResult r;
    const auto t0 = std::chrono::steady_clock::now();
    std::string answer;
    bool timed_out = false;
    if (write_all(to_worker_, json_text(request) + "\n")) {
        for (;;) {
            const std::size_t eol = pending_.find('\n');
            if (eol != std::string::npos) {
                answer = pending_.substr(0, eol);
                pending_.erase(0, eol + 1);
                break;
            }
            const double left =
                timeout_s - std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            if (left <= 0) {
                timed_out = true;
                break;
            }
            pollfd p{from_worker_, POLLIN, 0};
            const int ready = poll(&p, 1, int(std::min(left, 3600.0) * 1000) + 1);
            if (ready < 0 && errno == EINTR) continue;
            if (ready == 0) continue; // the deadline is checked above
            char buf[4096];
            const ssize_t n = read(from_worker_, buf, sizeof buf);
            if (n < 0 && errno == EINTR) continue;
            if (n == 0) break; // the worker is ending: its status is the run's
            if (n < 0) {       // unreadable answers from a live worker: treated as a time-out
                timed_out = true;
                break;
            }
            pending_.append(buf, std::size_t(n));
        }
    }
    if (!answer.empty()) {
        const nlohmann::json j = nlohmann::json::parse(answer);
        r.rc = j.at("rc").get<int>();
        r.wall_s = j.value("wall_s", 0.0);
        if (j.contains("error")) r.err = j["error"].get<std::string>() + "\n";
    } else {
        // The run ended the worker (exit, crash) or ran past its time: that is its status.
        if (timed_out) kill(pid_, SIGKILL);
        int status = 0;
        while (pid_ > 0 && waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
        }
        pid_ = -1;
        stop(false);
        r.timed_out = timed_out;
        r.rc = timed_out ? 124 : WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
        r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    r.out = read_file(base + ".out");
    r.err = read_file(base + ".err") + r.err;
    if (timed_out) r.err += "timed out after " + std::to_string(timeout_s) + " s\n";
    std::error_code ec;
    std::filesystem::remove(base + ".out", ec);
    std::filesystem::remove(base + ".err", ec);
    return r;
}

// A process of its own: posix_spawn with stdout and stderr in files (no pipe to drain).
RunResult Client::run_alone(const std::vector<std::string>& args, const std::string& cwd) const {
    const std::string dir_templ = make_scratch_dir("aa-run");
    const std::string out_path = dir_templ + "/out", err_path = dir_templ + "/err";
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, out_path.c_str(), O_WRONLY | O_CREAT, 0644);
    posix_spawn_file_actions_addopen(&fa, STDERR_FILENO, err_path.c_str(), O_WRONLY | O_CREAT, 0644);
    if (!cwd.empty()) posix_spawn_file_actions_addchdir_np(&fa, cwd.c_str());
    // A relative path names the program from here, not from `cwd`.
    const std::string exe = std::filesystem::absolute(program_).lexically_normal().string();
    std::vector<char*> argv{const_cast<char*>(exe.c_str())};
    for (const std::string& a : args)
        argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    const auto t0 = std::chrono::steady_clock::now();
    pid_t pid = -1;
    const int rc = posix_spawn(&pid, exe.c_str(), &fa, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    RunResult r;
    if (rc == 0) {
        int status = 0;
        while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
        }
        r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
        r.out = read_file(out_path);
        r.err = read_file(err_path);
    }
    r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::error_code ec;
    std::filesystem::remove_all(dir_templ, ec);
    if (rc != 0) throw std::runtime_error(program_ + ": cannot start: " + std::strerror(rc));
    return r;
}

} // namespace aa::worker
