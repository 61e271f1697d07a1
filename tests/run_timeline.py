"""Where a test run's time goes: each test file's span on the xdist worker that ran it, and the shared build's;
and where its CPU time goes, which on a machine whose cores are all busy is what sets the run's length.

The controlling process sees every test report (setup, call, teardown) with its start and stop time and the
worker that ran it. At the end of the run, ``summary`` gives, for each test file, its worker, its first start
and last stop (seconds from the run's start) and the time its tests took; for each worker, the time it spent
in tests and when it ran out of work; and the spans of the shared book build and PDF (tests/shared_build.py).

CPU: the controller reads how busy the machine's cores were over the run (/proc/stat: every process on the
machine); each worker (``CpuMeter``) reads the CPU time of its whole process tree (itself, its browser, the
kernels, graders and Dask clusters it started, finished ones included) when it ends a file, and puts what the
file took on the file's last report; the shared build records its own. A process that ends outside its
starter's tree is not counted there (a sandbox's processes, killed together and reaped by whoever inherits
them), so the files' numbers are lower bounds, and the machine's is the budget. `make test` keeps this in
_build/test-run.json and prints the longest files and the workers' ends, so every run's log shows its critical
path (the worker that ends last, and what it ran) and its CPU budget.
"""
from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

CLOCK_TICKS = os.sysconf("SC_CLK_TCK")
FILE_CPU = "file_cpu_s"  # the user property of a file's last report: the CPU seconds the file took


def process_tree_cpu_seconds(root: int, proc: Path = Path("/proc")) -> float:
    """CPU seconds (user + system) of process ``root`` and every live descendant, each with its finished
    children (those it has waited for); 0.0 where there is no /proc."""
    times, children = {}, {}
    for entry in proc.iterdir() if proc.is_dir() else ():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
        except OSError:  # it ended while we looked
            continue
        fields = stat[stat.rindex(")") + 2:].split()  # after the name, which may hold spaces and brackets
        pid, parent = int(entry.name), int(fields[1])
        times[pid] = sum(int(value) for value in fields[11:15])  # utime, stime, cutime, cstime
        children.setdefault(parent, []).append(pid)
    total, stack = 0, [root]
    while stack:
        pid = stack.pop()
        total += times.get(pid, 0)
        stack.extend(children.get(pid, ()))
    return total / CLOCK_TICKS


def machine_busy_seconds(stat: Path = Path("/proc/stat")) -> float:
    """CPU seconds that all the machine's cores have spent busy since boot: user, nice, system, irq and softirq
    (not idle, iowait, or steal: time a virtual machine's host gave to others); 0.0 where there is no /proc/stat."""
    try:
        fields = [int(value) for value in stat.read_text().splitlines()[0].split()[1:]]
    except (OSError, IndexError, ValueError):
        return 0.0
    return (sum(fields[:7]) - fields[3] - fields[4]) / CLOCK_TICKS  # (guest time is inside user time already)


class CpuMeter:
    """A pytest plugin of each worker (or of a run without workers): the CPU seconds of its process tree from the
    end of its previous file to the end of this one, on the file's last report (the teardown of its last test).

    The end of a file is read as its last test's teardown begins, before the fixtures' finalizers: the run's
    last test also ends the session's browser, whose processes (and what they had reaped) then leave the tree,
    and a reading after that would take them off the file."""

    def __init__(self, measure=lambda: process_tree_cpu_seconds(os.getpid())):
        self.measure = measure
        self.mark: float | None = None
        self.reading: float | None = None

    @staticmethod
    def ends_a_file(item, nextitem) -> bool:
        return nextitem is None or nextitem.path != item.path

    def pytest_runtest_protocol(self, item, nextitem):
        if self.mark is None:
            self.mark = self.measure()

    @pytest.hookimpl(tryfirst=True)
    def pytest_runtest_teardown(self, item, nextitem):
        if self.mark is not None and self.ends_a_file(item, nextitem):
            self.reading = self.measure()

    @pytest.hookimpl(hookwrapper=True)
    def pytest_runtest_makereport(self, item, call):
        outcome = yield
        if call.when == "teardown" and self.reading is not None:
            outcome.get_result().user_properties.append((FILE_CPU, round(self.reading - self.mark, 2)))
            self.mark, self.reading = self.reading, None


class Timeline:
    """A pytest plugin of the controlling process (tests/conftest.py registers it)."""

    def __init__(self):
        self.files: dict[str, dict] = {}

    def pytest_runtest_logreport(self, report) -> None:
        worker = getattr(getattr(getattr(report, "node", None), "gateway", None), "id", None) or "main"
        entry = self.files.setdefault(report.nodeid.split("::")[0],
                                      {"worker": worker, "start": report.start, "stop": report.stop,
                                       "seconds": 0.0, "tests": 0, "cpu_s": 0.0})
        entry["start"] = min(entry["start"], report.start)
        entry["stop"] = max(entry["stop"], report.stop)
        entry["seconds"] += report.duration
        entry["tests"] += report.when == "call"
        entry["cpu_s"] += sum(value for name, value in getattr(report, "user_properties", ()) if name == FILE_CPU)

    def summary(self, started: float, build_steps: dict[str, dict], ended: float, cores: int,
                machine_busy_s: float = 0.0) -> dict:
        """The run in seconds from ``started`` to ``ended``; its CPU time (``machine_busy_s``: the machine's cores
        busy, the files' and the build's own) against ``cores`` busy all along."""
        at = lambda moment: round(moment - started, 1)  # noqa: E731
        files = sorted(({"file": name, "worker": entry["worker"], "from_s": at(entry["start"]),
                         "to_s": at(entry["stop"]), "seconds": round(entry["seconds"], 1), "tests": entry["tests"],
                         "cpu_s": round(entry["cpu_s"], 1)}
                        for name, entry in self.files.items()), key=lambda file: file["from_s"])
        workers: dict[str, dict] = {}
        for file in files:
            worker = workers.setdefault(file["worker"], {"seconds": 0.0, "files": 0, "ended_s": 0.0, "cpu_s": 0.0})
            worker["seconds"] = round(worker["seconds"] + file["seconds"], 1)
            worker["cpu_s"] = round(worker["cpu_s"] + file["cpu_s"], 1)
            worker["files"] += 1
            worker["ended_s"] = max(worker["ended_s"], file["to_s"])
        build = {step: {"from_s": at(record["started"]), "to_s": at(record["ended"]),
                        **({"cpu_s": record["cpu_s"]} if record.get("cpu_s") is not None else {})}
                 for step, record in build_steps.items() if record.get("started") is not None}
        cpu = {"tests_s": round(sum(file["cpu_s"] for file in files), 1),
               "build_s": round(sum(step.get("cpu_s", 0.0) for step in build.values()), 1),
               "machine_s": round(machine_busy_s, 1), "available_s": round(cores * (ended - started), 1)}
        # (unrounded: the report and the README sentence each round it once, as they did the quotient)
        cpu["busy_percent"] = 100 * cpu["machine_s"] / cpu["available_s"] if cpu["available_s"] else None
        return {"files": files, "workers": workers, "build": build, "cpu": cpu}


def build_steps(build_dir: Path, since: float) -> dict[str, dict]:
    """The shared build's step records written during this run (the newest of each step after ``since``)."""
    steps = {}
    for step in ("book", "pdf"):
        written = [path for path in build_dir.glob(f".{step}-*.json") if path.stat().st_mtime >= since]
        if written:
            record = json.loads(max(written, key=lambda path: path.stat().st_mtime).read_text())
            steps[step] = {key: record.get(key) for key in ("started", "ended", "returncode", "cpu_s")}
    return steps


def report_lines(summary: dict, longest: int = 12) -> list[str]:
    """The run's critical path and CPU budget in a few lines: each worker's end, the build's span, the CPU time
    of the tests and of the build against what the cores could give, the longest files (time, CPU time)."""
    lines = [", ".join(f"{name}: {worker['seconds']:.0f} s in {worker['files']} files, out of work at "
                       f"{worker['ended_s']:.0f} s" for name, worker in sorted(summary["workers"].items()))]
    lines += [f"shared {step} build: {span['from_s']:.0f} s to {span['to_s']:.0f} s"
              + (f", {span['cpu_s']:.0f} CPU-s" if "cpu_s" in span else "") for step, span in summary["build"].items()]
    cpu = summary["cpu"]
    lines.append(f"CPU: the cores were busy {cpu['machine_s']:.0f} s of the {cpu['available_s']:.0f} s they could give "
                 f"({cpu['busy_percent'] or 0:.0f} %, every process on the machine); "
                 f"the tests' process trees counted {cpu['tests_s']:.0f} s, the shared build {cpu['build_s']:.0f} s")
    lines += [f"{file['seconds']:7.1f} s {file['cpu_s']:7.1f} CPU-s  {file['worker']}  "
              f"{file['from_s']:6.0f}..{file['to_s']:<6.0f} {file['file']} ({file['tests']} tests)"
              for file in sorted(summary["files"], key=lambda file: -file["seconds"])[:longest]]
    return lines
