// Runs a program of the suite many times through one `PROGRAM --serve` process
// (common/core/serve.h), as the Python scripts do with scripts/aa_serve.py: the CLI tests
// start the image module once per program instead of once per case, or not at all when the
// test run has a pool of servers ($AA_SERVE_POOL, tests/serve_pool.cmake). A served run gives what
// the program alone gives (exit status, stdout, stderr); the determinism suite checks the bytes.
#pragma once

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

namespace aa::test {

struct ServedRun {
    int status = -1;
    std::string out, err;
};

class ServedProgram {
  public:
    explicit ServedProgram(std::string path) : path_(std::move(path)) {}
    ServedProgram(const ServedProgram&) = delete;
    ServedProgram& operator=(const ServedProgram&) = delete;
    ~ServedProgram() { stop(); }

    // Runs `PROGRAM args` in `cwd`; args are split on spaces (the tests quote nothing).
    ServedRun run(const std::string& cwd, const std::string& args) {
        std::vector<std::string> argv;
        std::istringstream words(args);
        for (std::string w; words >> w;)
            argv.push_back(w);
        if (!to_server_) start();
        const std::string line =
            nlohmann::json{{"args", argv}, {"cwd", cwd}, {"timeout_s", 300}}.dump() + "\n";
        if (std::fputs(line.c_str(), to_server_) < 0 || std::fflush(to_server_) != 0)
            throw std::runtime_error(path_ + " --serve: cannot send a request");
        char* reply = nullptr;
        std::size_t capacity = 0;
        const ssize_t n = getline(&reply, &capacity, from_server_);
        const std::string text = n > 0 ? std::string(reply, std::size_t(n)) : std::string();
        std::free(reply);
        if (text.empty()) throw std::runtime_error(path_ + " --serve ended without answering");
        const nlohmann::json j = nlohmann::json::parse(text);
        return {j.at("rc").get<int>(), j.at("stdout").get<std::string>(),
                j.at("stderr").get<std::string>()};
    }

  private:
    // The socket of the test run's pool server of this program ($AA_SERVE_POOL, started by
    // scripts/aa_serve.py pool-start for the same bin folder), or "".
    std::string pool_socket() const {
        const char* pool = std::getenv("AA_SERVE_POOL");
        if (!pool || !*pool) return "";
        std::ifstream bin_file(std::string(pool) + "/bin");
        std::string pool_bin;
        std::getline(bin_file, pool_bin);
        std::error_code ec;
        const auto exe = std::filesystem::canonical(path_, ec);
        if (ec || pool_bin.empty() || exe.parent_path().string() != pool_bin) return "";
        const std::string sock = std::string(pool) + "/" + exe.filename().string() + ".sock";
        return std::filesystem::exists(sock, ec) ? sock : "";
    }

    bool connect_pool() {
        const std::string sock = pool_socket();
        sockaddr_un addr{};
        if (sock.empty() || sock.size() >= sizeof addr.sun_path) return false;
        addr.sun_family = AF_UNIX;
        std::memcpy(addr.sun_path, sock.c_str(), sock.size() + 1);
        const int fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
        if (fd < 0) return false;
        if (connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
            close(fd);
            return false;
        }
        std::signal(SIGPIPE, SIG_IGN);
        to_server_ = fdopen(dup(fd), "w");
        from_server_ = fdopen(fd, "r");
        return true;
    }

    void start() {
        if (connect_pool()) return; // else a server of our own
        int in[2], out[2];
        if (pipe(in) != 0 || pipe(out) != 0)
            throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
        std::signal(SIGPIPE, SIG_IGN);
        pid_ = fork();
        if (pid_ < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
        if (pid_ == 0) {
            dup2(in[0], STDIN_FILENO);
            dup2(out[1], STDOUT_FILENO);
            for (int fd : {in[0], in[1], out[0], out[1]})
                close(fd);
            execl(path_.c_str(), path_.c_str(), "--serve", static_cast<char*>(nullptr));
            _exit(127);
        }
        close(in[0]);
        close(out[1]);
        to_server_ = fdopen(in[1], "w");
        from_server_ = fdopen(out[0], "r");
    }

    void stop() {
        if (to_server_) std::fclose(to_server_); // end of input: the server exits
        if (from_server_) std::fclose(from_server_);
        if (pid_ > 0) waitpid(pid_, nullptr, 0);
        to_server_ = from_server_ = nullptr;
        pid_ = -1;
    }

    std::string path_;
    pid_t pid_ = -1;
    std::FILE* to_server_ = nullptr;
    std::FILE* from_server_ = nullptr;
};

} // namespace aa::test
