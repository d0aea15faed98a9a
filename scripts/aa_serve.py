"""Client of the suite's one-process-many-runs mode (`PROGRAM --serve`, common/core/serve.h).

Every program of the suite that is started with `--serve` reads one JSON request per line and
answers each with one JSON line: what running the program alone with those arguments would have
given (exit status, stdout, stderr). The server loads the image module (OpenImageIO, ~0.45 s of
start-up) once and forks a child per request, so a sweep of a hundred runs pays it once.

    p = aa_serve.run([bin / "refrast", "--scene", s, "--out", o], cwd=d, env_add={...})
    p.returncode, p.stdout, p.stderr   # as subprocess.run(..., capture_output=True) gives
        # through a server of refrast kept until the script ends (the pool's, if there is one)

A server that dies (it should not) is restarted for the next request; a request that exceeds its
timeout is killed by the server and reported as subprocess.TimeoutExpired, like subprocess.run.
"""
import argparse
import atexit
import base64
import json
import os
import signal
import socket
import subprocess
import sys
import time

POOL_ENV = "AA_SERVE_POOL"  # folder of a running pool (pool-start), used by every client


# Variables that choose or tune the GL driver: Mesa's (GALLIUM_DRIVER, LP_NUM_THREADS,
# MESA_LOADER_DRIVER_OVERRIDE, LIBGL_ALWAYS_SOFTWARE) and the EGL/GLX vendor libraries'.
DRIVER_ENV_PREFIXES = ("GALLIUM_", "LP_", "MESA_", "LIBGL_", "EGL_", "__EGL_", "__GLX_")


class ServedProcess(subprocess.CompletedProcess):
    """subprocess.CompletedProcess with the child's own wall and CPU seconds."""

    def __init__(self, args, returncode, stdout, stderr, wall_s, cpu_s):
        super().__init__(args, returncode, stdout, stderr)
        self.wall_s = wall_s
        self.cpu_s = cpu_s


def pool_socket(program):
    """The socket of the pool's server of `program` ($AA_SERVE_POOL, started by pool-start for
    the same bin folder), or None."""
    pool = os.environ.get(POOL_ENV)
    if not pool:
        return None
    try:
        with open(os.path.join(pool, "bin"), encoding="utf-8") as f:
            pool_bin = f.read().strip()
    except OSError:
        return None
    program = os.path.realpath(program)
    path = os.path.join(pool, os.path.basename(program) + ".sock")
    if os.path.dirname(program) != pool_bin or not os.path.exists(path):
        return None
    return path


class Server:
    def __init__(self, program, env=None, lazy=False, pool=True):
        """lazy: the server loads its on-demand modules (the image codec, libOSMesa) only once
        a run has needed them (AA_SERVE_LAZY=1): for runs that mostly fail before any work.
        pool: connect to the pool's server of the program when there is one ($AA_SERVE_POOL)
        instead of starting one."""
        self.program = str(program)
        self.env = dict(env if env is not None else os.environ)
        if lazy:
            self.env["AA_SERVE_LAZY"] = "1"
        self.pool = pool
        self._proc = self._sock = self._w = self._r = None

    def _start(self):
        path = pool_socket(self.program) if self.pool else None
        if path:
            sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
            try:
                sock.connect(path)
                self._sock = sock
                self._w = sock.makefile("w", encoding="utf-8")
                self._r = sock.makefile("r", encoding="utf-8", errors="replace")
                return
            except OSError:
                sock.close()  # a pool that went away: a server of our own instead
        self._proc = subprocess.Popen([self.program, "--serve"], stdin=subprocess.PIPE,
                                      stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                                      text=True, encoding="utf-8", errors="replace",
                                      env=self.env)
        self._w, self._r = self._proc.stdin, self._proc.stdout

    def _running(self):
        return self._sock is not None or (self._proc is not None and self._proc.poll() is None)

    def run(self, args, timeout=None, cwd=None, env_add=None, text=True):
        """Runs `program args...` in a fresh child of the server, in `cwd` if given, with the
        variables of `env_add` set; stdout and stderr as str, or bytes with text=False."""
        if not self._running():
            self._start()
        req = {"args": [str(a) for a in args]}
        if timeout:
            req["timeout_s"] = float(timeout)
        if cwd is not None:
            req["cwd"] = os.path.abspath(str(cwd))
        # The GL driver is chosen by the environment (GALLIUM_DRIVER=softpipe, ...), read when
        # the child makes its context: the caller's choice goes with each request, since a
        # pool's server was started with the pool's environment, not this caller's.
        env = {k: v for k, v in os.environ.items() if k.startswith(DRIVER_ENV_PREFIXES)}
        env.update({str(k): str(v) for k, v in (env_add or {}).items()})
        if env:
            req["env"] = env
        cmd = [self.program] + req["args"]
        try:
            self._w.write(json.dumps(req) + "\n")
            self._w.flush()
            line = self._r.readline()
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
        if self._sock is not None:  # the pool's handler of this connection ends with it
            for f in (self._w, self._r, self._sock):
                try:
                    f.close()
                except OSError:
                    pass
            self._sock = self._w = self._r = None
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
            self._proc = self._w = self._r = None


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
    if key not in _SCRIPT_SERVERS:  # instance 0 may be the pool's; others are processes of ours
        _SCRIPT_SERVERS[key] = Server(key[0], lazy=lazy, pool=instance == 0)
    return _SCRIPT_SERVERS[key].run(cmd[1:], timeout, cwd, env_add, text)


@atexit.register
def _close_script_servers():
    for s in _SCRIPT_SERVERS.values():
        s.close()
    _SCRIPT_SERVERS.clear()


# --- the pool: one socket server per program for a whole test run -------------------------

def pool_start(bin_dir, pool, programs):
    """Starts `PROGRAM --serve-socket POOL/PROGRAM.sock` for each program, detached, and
    returns when every socket exists. CTest runs this as a fixture (tests/serve_pool.cmake)."""
    pool_stop(pool)  # a pool left over by a run that was killed
    os.makedirs(pool, exist_ok=True)
    bin_dir = os.path.realpath(bin_dir)
    pids = []
    for name in programs:
        exe = os.path.join(bin_dir, name)
        if not os.access(exe, os.X_OK):
            continue
        p = subprocess.Popen([exe, "--serve-socket", os.path.join(pool, name + ".sock")],
                             stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                             stderr=subprocess.DEVNULL, start_new_session=True)
        pids.append((name, p))
    with open(os.path.join(pool, "pids"), "w", encoding="utf-8") as f:
        f.write("".join(f"{p.pid}\n" for _, p in pids))
    deadline = time.monotonic() + 60
    for name, p in pids:
        sock = os.path.join(pool, name + ".sock")
        while not os.path.exists(sock):
            if p.poll() is not None:
                print(f"pool-start: {name} --serve-socket exited {p.returncode}", file=sys.stderr)
                return 1
            if time.monotonic() > deadline:
                print(f"pool-start: {name} made no socket in 60 s", file=sys.stderr)
                return 1
            time.sleep(0.02)
    # Written last: clients use the pool only once it is complete.
    with open(os.path.join(pool, "bin"), "w", encoding="utf-8") as f:
        f.write(bin_dir + "\n")
    print(f"pool-start: {len(pids)} servers in {pool}")
    return 0


def pool_stop(pool):
    """Stops the pool's servers (SIGTERM: each writes its start-up record and removes its
    socket) and removes the folder."""
    try:
        with open(os.path.join(pool, "pids"), encoding="utf-8") as f:
            pids = [int(line) for line in f if line.strip()]
    except (OSError, ValueError):
        pids = []
    for pid in pids:
        try:
            os.kill(pid, signal.SIGTERM)
        except OSError:
            pass
    deadline = time.monotonic() + 10
    for pid in pids:
        while os.path.exists(f"/proc/{pid}") and time.monotonic() < deadline:
            try:  # reap it if it is our child (pool-start and pool-stop in one process)
                os.waitpid(pid, os.WNOHANG)
            except ChildProcessError:
                pass
            time.sleep(0.02)
        if os.path.exists(f"/proc/{pid}"):
            try:
                os.kill(pid, signal.SIGKILL)
            except OSError:
                pass
    if os.path.isdir(pool):
        for n in os.listdir(pool):
            os.unlink(os.path.join(pool, n))
        os.rmdir(pool)
    return 0


def main():
    ap = argparse.ArgumentParser(description="a pool of socket servers for a test run")
    sub = ap.add_subparsers(dest="verb", required=True)
    start = sub.add_parser("pool-start")
    start.add_argument("--bin", required=True)
    start.add_argument("--dir", required=True)
    start.add_argument("programs", nargs="+")
    stop = sub.add_parser("pool-stop")
    stop.add_argument("--dir", required=True)
    a = ap.parse_args()
    if a.verb == "pool-start":
        return pool_start(a.bin, a.dir, a.programs)
    return pool_stop(a.dir)


if __name__ == "__main__":
    sys.exit(main())
