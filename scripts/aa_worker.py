"""Client of the suite's many-runs-in-one-process mode (`PROGRAM --batch`, common/core/worker.h).

Every program of the suite started with `--batch` is a worker: it reads one JSON request per line
and runs the program's body in its own process with those arguments, as deqp-runner runs dEQP
cases, so a sweep of a hundred runs loads OpenImageIO (~0.45 s of start-up) once.

    p = aa_worker.run([bin / "refrast", "--scene", s, "--out", o], cwd=d, env_add={...})
    p.returncode, p.stdout, p.stderr   # as subprocess.run(..., capture_output=True) gives

One worker per (program, environment, instance) is kept until the script ends. A run that ends
its worker (exit, crash) gives the worker's status as its own (128 + signal for a crash) and the
next run starts a new worker; a run past its timeout kills the worker and raises
subprocess.TimeoutExpired, as subprocess.run does. AA_WORKER=0: every run its own process.
"""
import atexit
import os
import select
import shutil
import subprocess
import tempfile
import time
import json


class _PastDeadline(Exception):
    """The run's time ran out (not TimeoutError: that is an OSError, which means a dead pipe)."""


class WorkerProcess(subprocess.CompletedProcess):
    """subprocess.CompletedProcess with the run's own wall and CPU seconds."""

    def __init__(self, args, returncode, stdout, stderr, wall_s, cpu_s):
        super().__init__(args, returncode, stdout, stderr)
        self.wall_s = wall_s
        self.cpu_s = cpu_s


class Worker:
    """A `PROGRAM --batch` process with its environment, restarted when a run ends it."""

    def __init__(self, program, env):
        self.program = str(program)
        self.env = env
        self._proc = None
        self._pending = b""
        self._serial = 0
        self._scratch = tempfile.mkdtemp(prefix="aa-worker-")

    def _start(self):
        self._proc = subprocess.Popen([self.program, "--batch"], stdin=subprocess.PIPE,
                                      stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                                      env=self.env)
        self._pending = b""

    def _answer(self, deadline):
        """The next answer line, or None when the worker ended; _PastDeadline past deadline."""
        fd = self._proc.stdout.fileno()
        while b"\n" not in self._pending:
            left = None if deadline is None else deadline - time.monotonic()
            if left is not None and left <= 0:
                raise _PastDeadline
            ready, _, _ = select.select([fd], [], [], left)
            if not ready:
                continue
            chunk = os.read(fd, 65536)
            if not chunk:
                return None
            self._pending += chunk
        line, self._pending = self._pending.split(b"\n", 1)
        return json.loads(line)

    def run(self, args, timeout=None, cwd=None, text=True):
        if self._proc is None or self._proc.poll() is not None:
            self._start()
        self._serial += 1
        base = os.path.join(self._scratch, str(self._serial))
        req = {"args": [str(a) for a in args], "stdout": base + ".out", "stderr": base + ".err"}
        if cwd is not None:
            req["cwd"] = os.path.abspath(str(cwd))
        cmd = [self.program] + req["args"]
        t0 = time.monotonic()
        deadline = t0 + timeout if timeout else None
        timed_out = False
        try:
            self._proc.stdin.write((json.dumps(req) + "\n").encode())
            self._proc.stdin.flush()
            resp = self._answer(deadline)
        except _PastDeadline:
            resp, timed_out = None, True
            self._proc.kill()
        except OSError:  # a broken pipe: the worker is gone
            resp = None
        if resp is None:  # the run ended the worker (or ran out of time): that is its status
            # (End of answers or a broken pipe means the worker is exiting: waiting is safe and
            # gives its own status; killing it here would race with its exit.)
            rc = self._proc.wait()
            self._proc = None
            resp = {"rc": 128 - rc if rc < 0 else rc, "wall_s": time.monotonic() - t0}
        out, err = (self._read(base + ext) for ext in (".out", ".err"))
        if "error" in resp:
            err += (resp["error"] + "\n").encode()
        if text:
            out, err = (b.decode("utf-8", "replace") for b in (out, err))
        if timed_out:
            raise subprocess.TimeoutExpired(cmd, timeout, out, err)
        return WorkerProcess(cmd, resp["rc"], out, err, resp.get("wall_s", 0.0),
                             resp.get("cpu_s", 0.0))

    @staticmethod
    def _read(path):
        try:
            with open(path, "rb") as f:
                data = f.read()
            os.unlink(path)
            return data
        except OSError:
            return b""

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
        shutil.rmtree(self._scratch, ignore_errors=True)


def enabled():
    """AA_WORKER=0 turns the workers off (every run its own process), for comparison."""
    return os.environ.get("AA_WORKER", "1") != "0"


_WORKERS = {}  # (program path, environment, instance) -> Worker


def run(cmd, cwd=None, timeout=None, env_add=None, instance=0, text=True):
    """subprocess.run(cmd, capture_output=True, text=text, cwd=cwd, timeout=timeout) with
    `env_add` added to the environment, through a worker of cmd[0] kept until the script ends.
    The environment is a worker's for its life (Mesa reads GALLIUM_DRIVER once per process):
    each distinct env_add has workers of its own. `instance` picks another worker of the same
    program (a separate process: its own address-space layout and its own history of runs), for
    checks that a run does not depend on the process it ran in."""
    cmd = [str(c) for c in cmd]
    env = dict(os.environ, **{str(k): str(v) for k, v in (env_add or {}).items()})
    if not enabled():
        return subprocess.run(cmd, capture_output=True, text=text, cwd=cwd, timeout=timeout,
                              env=env, stdin=subprocess.DEVNULL)
    # The whole environment is the key: a variable changed in this script since a worker
    # started gets a worker that has it.
    key = (os.path.abspath(cmd[0]), tuple(sorted(env.items())), instance)
    if key not in _WORKERS:
        _WORKERS[key] = Worker(key[0], env)
    return _WORKERS[key].run(cmd[1:], timeout, cwd, text)


@atexit.register
def _close_workers():
    for w in _WORKERS.values():
        w.close()
    _WORKERS.clear()
