"""Client of the suite's one-process-many-runs mode (`PROGRAM --serve`, common/core/serve.h).

Every program of the suite that is started with `--serve` reads one JSON request per line and
answers each with one JSON line: what running the program alone with those arguments would have
given (exit status, stdout, stderr). The server loads the image module (OpenImageIO, ~0.45 s of
start-up) once and forks a child per request, so a sweep of a hundred runs pays it once.

    with Servers(bin_dir) as servers:
        p = servers.run("accum_jitter", ["--builtin", "edge", "--json"], timeout=600)
        p.returncode, p.stdout, p.stderr   # as subprocess.run(..., capture_output=True) gives

A server that dies (it should not) is restarted for the next request; a request that exceeds its
timeout is killed by the server and reported as subprocess.TimeoutExpired, like subprocess.run.
"""
import json
import os
import subprocess
from pathlib import Path


class ServedProcess(subprocess.CompletedProcess):
    """subprocess.CompletedProcess with the child's own wall and CPU seconds."""

    def __init__(self, args, returncode, stdout, stderr, wall_s, cpu_s):
        super().__init__(args, returncode, stdout, stderr)
        self.wall_s = wall_s
        self.cpu_s = cpu_s


class Server:
    def __init__(self, program, env=None):
        self.program = str(program)
        self.env = env
        self._proc = None

    def _start(self):
        self._proc = subprocess.Popen([self.program, "--serve"], stdin=subprocess.PIPE,
                                      stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                                      text=True, encoding="utf-8", errors="replace",
                                      env=self.env)

    def run(self, args, timeout=None):
        """Runs `program args...` in a fresh child of the server."""
        if self._proc is None or self._proc.poll() is not None:
            self._start()
        req = {"args": [str(a) for a in args]}
        if timeout:
            req["timeout_s"] = float(timeout)
        cmd = [self.program] + req["args"]
        try:
            self._proc.stdin.write(json.dumps(req) + "\n")
            self._proc.stdin.flush()
            line = self._proc.stdout.readline()
        except (BrokenPipeError, OSError):
            line = ""
        if not line:
            self.close()
            raise OSError(f"{self.program} --serve ended without answering")
        resp = json.loads(line)
        if resp.get("timed_out"):
            raise subprocess.TimeoutExpired(cmd, timeout, resp.get("stdout"), resp.get("stderr"))
        return ServedProcess(cmd, resp["rc"], resp["stdout"], resp["stderr"],
                             resp.get("wall_s", 0.0), resp.get("cpu_s", 0.0))

    def close(self):
        if self._proc is not None:
            try:
                self._proc.stdin.close()
            except OSError:
                pass
            try:
                self._proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                self._proc.kill()
                self._proc.wait()
            self._proc = None


class Servers:
    """One server per program of a bin folder, started on first use."""

    def __init__(self, bin_dir, env=None):
        self.bin_dir = Path(bin_dir)
        self.env = env
        self._servers = {}

    def run(self, program, args, timeout=None):
        name = Path(program).name
        if name not in self._servers:
            self._servers[name] = Server(self.bin_dir / name, self.env)
        return self._servers[name].run(args, timeout)

    def close(self):
        for s in self._servers.values():
            s.close()
        self._servers.clear()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def enabled():
    """AA_SERVE=0 turns the servers off (every run its own process), for comparison."""
    return os.environ.get("AA_SERVE", "1") != "0"
