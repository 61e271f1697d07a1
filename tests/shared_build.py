"""The book and its PDF built once per test run, in the background, for every test (and every xdist worker).

The first process of a run that collects a test needing the site starts this file as a script; it builds the
book with `tools/build_book.py` (the command `make book` runs) and then, if asked, the PDF with
`tools/build_pdf.py`, into one output directory, and records each step's exit code and log in a status file.
Tests wait for those files (``wait_for``), so the pure-Python tests run while the book is being built.

Usage (by conftest.py, not by hand): python tests/shared_build.py OUTPUT RUN_ID [--pdf]
"""
from __future__ import annotations

import fcntl
import json
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
STEPS = {"book": "tools/build_book.py", "pdf": "tools/build_pdf.py"}
WAIT_CEILING_S = 3600  # a whole book build on a busy 2-core machine takes minutes, never an hour


def status_file(output: Path, run: str, step: str) -> Path:
    return output / f".{step}-{run}.json"


def started_file(output: Path, run: str) -> Path:
    return output / f".started-{run}"


def claim(output: Path, run: str) -> bool:
    """True for exactly one caller per run: the one that must start the build."""
    output.mkdir(parents=True, exist_ok=True)
    try:
        descriptor = os.open(started_file(output, run), os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
    except FileExistsError:
        return False
    os.close(descriptor)
    return True


# Starts the command given as its arguments and prints its pid: the build is the launcher's child, not the test
# process's, so its CPU time never lands in a test process's (tests/run_timeline.py counts each worker's).
DETACHED = ("import subprocess, sys; print(subprocess.Popen(sys.argv[1:], stdin=subprocess.DEVNULL, "
            "stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL).pid)")


def start(output: Path, run: str, pdf: bool, script: Path = Path(__file__)) -> None:
    """Start the build (``script``: this file) in the background, once per run (the caller has won ``claim``),
    detached from the caller: it returns at once, and the build is not the caller's child."""
    command = [sys.executable, str(script), str(output), run] + (["--pdf"] if pdf else [])
    launcher = subprocess.run([sys.executable, "-c", DETACHED, *command], cwd=ROOT, stdin=subprocess.DEVNULL,
                              capture_output=True, text=True, check=True)
    started_file(output, run).write_text(json.dumps({"pid": int(launcher.stdout), "pdf": pdf}))


def alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    # a finished child that its parent has not reaped yet is a zombie: not building any more
    try:
        return Path(f"/proc/{pid}/stat").read_text().split(")")[-1].split()[0] != "Z"
    except OSError:
        return False


def wait_for(output: Path, run: str, step: str) -> dict:
    """The step's record ({"returncode", "log"}) once it is written; an AssertionError saying what was awaited
    if the build process is gone without writing it, or after the ceiling."""
    target = status_file(output, run, step)
    deadline = time.monotonic() + WAIT_CEILING_S
    while True:
        if target.is_file():
            return json.loads(target.read_text())
        started = started_file(output, run)
        info = json.loads(started.read_text() or "{}") if started.is_file() else {}
        if "pid" in info and not alive(info["pid"]) and not target.is_file():
            raise AssertionError(f"the shared {step} build (pid {info['pid']}) ended without writing {target}")
        if step == "pdf" and info and not info.get("pdf"):
            raise AssertionError("the shared build of this run was started without the PDF")
        if time.monotonic() > deadline:
            raise AssertionError(f"waited {WAIT_CEILING_S} s for the shared {step} build ({target})")
        time.sleep(0.5)


def record(output: Path, run: str, step: str, returncode: int, log: str, started: float | None = None,
           cpu_s: float | None = None) -> None:
    """The step's outcome; ``started`` (its start, epoch seconds) and now as its span, and the CPU time its
    processes took (``cpu_s``), for the run's timeline."""
    target = status_file(output, run, step)
    partial = target.with_suffix(".partial")
    span = {"started": started, "ended": time.time()} if started is not None else {}
    cpu = {"cpu_s": round(cpu_s, 2)} if cpu_s is not None else {}
    partial.write_text(json.dumps({"returncode": returncode, "log": log, **span, **cpu}))
    partial.replace(target)  # atomic: a reader never sees half a record


def children_cpu_seconds() -> float:
    """The CPU time (user + system) of this process's finished children and all their descendants."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def main(argv: list[str]) -> int:
    output, run, pdf = Path(argv[0]), argv[1], "--pdf" in argv[2:]
    steps = ["book", "pdf"] if pdf else ["book"]
    with open(output / ".lock", "w") as lock:  # one build into this directory at a time, across sessions
        fcntl.flock(lock, fcntl.LOCK_EX)
        for step in steps:
            started, cpu_before = time.time(), children_cpu_seconds()
            try:
                done = subprocess.run([sys.executable, STEPS[step], "--path-output", str(output)], cwd=ROOT,
                                      capture_output=True, text=True, stdin=subprocess.DEVNULL)
                returncode, log = done.returncode, done.stdout + done.stderr
            except Exception as error:  # noqa: BLE001 - whatever happened, the waiting tests must hear of it
                returncode, log = -1, f"{type(error).__name__}: {error}"
            record(output, run, step, returncode, log, started, children_cpu_seconds() - cpu_before)
            if returncode != 0:
                for later in steps[steps.index(step) + 1:]:
                    record(output, run, later, -1, f"not built: the {step} build failed first")
                break
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
