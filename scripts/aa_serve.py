"""Client of the suite's one-process-many-runs mode (`PROGRAM --serve`, common/core/serve.h).

Every program of the suite that is started with `--serve` reads one JSON request per line and
answers each with one JSON line: what running the program alone with those arguments would have
given (exit status, stdout, stderr). The server loads the image module (OpenImageIO, ~0.45 s of
start-up) once and forks a child per request, so a sweep of a hundred runs pays it once.

    with Servers(bin_dir) as servers:
        p = servers.run("accum_jitter", ["--builtin", "edge", "--json"], timeout=600)
        p.returncode, p.stdout, p.stderr   # as subprocess.run(..., capture_output=True) gives

    p = aa_serve.run([bin / "refrast", "--scene", s, "--out", o], cwd=d, env_add={...})
        # the same, through a server kept for the whole script (the test scripts use this)

A server that dies (it should not) is restarted for the next request; a request that exceeds its
timeout is killed by the server and reported as subprocess.TimeoutExpired, like subprocess.run.
"""
import atexit
import base64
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
    def __init__(self, program, env=None, lazy=False):
        """lazy: the server loads its on-demand modules (the image codec, libOSMesa) only once
        a run has needed them (AA_SERVE_LAZY=1): for runs that mostly fail before any work."""
        self.program = str(program)
        self.env = dict(env if env is not None else os.environ)
        if lazy:
            self.env["AA_SERVE_LAZY"] = "1"
        self._proc = None

    def _start(self):
        self._proc = subprocess.Popen([self.program, "--serve"], stdin=subprocess.PIPE,
                                      stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                                      text=True, encoding="utf-8", errors="replace",
                                      env=self.env)

    def run(self, args, timeout=None, cwd=None, env_add=None, text=True):
        """Runs `program args...` in a fresh child of the server, in `cwd` if given, with the
        variables of `env_add` set; stdout and stderr as str, or bytes with text=False."""
        if self._proc is None or self._proc.poll() is not None:
            self._start()
        req = {"args": [str(a) for a in args]}
        if timeout:
            req["timeout_s"] = float(timeout)
        if cwd is not None:
            req["cwd"] = os.path.abspath(str(cwd))
        if env_add:
            req["env"] = {str(k): str(v) for k, v in env_add.items()}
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
        out, err = resp["stdout"], resp["stderr"]
        if not text:  # the bytes the program wrote (base64 where they are not UTF-8)
            out, err = (base64.b64decode(resp[k + "_b64"]) if k + "_b64" in resp
                        else resp[k].encode("utf-8") for k in ("stdout", "stderr"))
        return ServedProcess(cmd, resp["rc"], out, err, resp.get("wall_s", 0.0),
                             resp.get("cpu_s", 0.0))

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

    def run(self, program, args, timeout=None, cwd=None, env_add=None, text=True):
        name = Path(program).name
        if name not in self._servers:
            self._servers[name] = Server(self.bin_dir / name, self.env)
        return self._servers[name].run(args, timeout, cwd, env_add, text)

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


_SCRIPT_SERVERS = {}  # (program path, instance) -> Server, for run() below


def run(cmd, cwd=None, timeout=None, env_add=None, instance=0, text=True, lazy=False):
    """subprocess.run(cmd, capture_output=True, text=text, cwd=cwd, timeout=timeout) with
    `env_add` added to the environment, but through a server of cmd[0] kept until the script
    ends: the image module is loaded once per program, not once per run. `instance` picks
    another server of the same program (a separate process: its own address-space layout),
    for checks that runs do not depend on the process they ran in. With AA_SERVE=0 every run
    is its own process. lazy: see Server."""
    cmd = [str(c) for c in cmd]
    if not enabled():
        env = dict(os.environ, **{str(k): str(v) for k, v in (env_add or {}).items()})
        return subprocess.run(cmd, capture_output=True, text=text, cwd=cwd, timeout=timeout,
                              env=env, stdin=subprocess.DEVNULL)
    key = (os.path.abspath(cmd[0]), instance, lazy)
    if key not in _SCRIPT_SERVERS:
        _SCRIPT_SERVERS[key] = Server(key[0], lazy=lazy)
    return _SCRIPT_SERVERS[key].run(cmd[1:], timeout, cwd, env_add, text)


@atexit.register
def _close_script_servers():
    for s in _SCRIPT_SERVERS.values():
        s.close()
    _SCRIPT_SERVERS.clear()
