"""Where a test run's time goes: each test file's span on the xdist worker that ran it, and the shared build's.

The controlling process sees every test report (setup, call, teardown) with its start and stop time and the
worker that ran it. At the end of the run, ``summary`` gives, for each test file, its worker, its first start
and last stop (seconds from the run's start) and the time its tests took; for each worker, the time it spent
in tests and when it ran out of work; and the spans of the shared book build and PDF (tests/shared_build.py).
`make test` keeps this in _build/test-run.json and prints the longest files and the workers' ends, so every
run's log shows its critical path: the worker that ends last, and what it ran.
"""
from __future__ import annotations

import json
from pathlib import Path


class Timeline:
    """A pytest plugin of the controlling process (tests/conftest.py registers it)."""

    def __init__(self):
        self.files: dict[str, dict] = {}

    def pytest_runtest_logreport(self, report) -> None:
        worker = getattr(getattr(getattr(report, "node", None), "gateway", None), "id", None) or "main"
        entry = self.files.setdefault(report.nodeid.split("::")[0],
                                      {"worker": worker, "start": report.start, "stop": report.stop,
                                       "seconds": 0.0, "tests": 0})
        entry["start"] = min(entry["start"], report.start)
        entry["stop"] = max(entry["stop"], report.stop)
        entry["seconds"] += report.duration
        entry["tests"] += report.when == "call"

    def summary(self, started: float, build_steps: dict[str, dict]) -> dict:
        """The run in seconds from ``started``."""
        at = lambda moment: round(moment - started, 1)  # noqa: E731
        files = sorted(({"file": name, "worker": entry["worker"], "from_s": at(entry["start"]),
                         "to_s": at(entry["stop"]), "seconds": round(entry["seconds"], 1), "tests": entry["tests"]}
                        for name, entry in self.files.items()), key=lambda file: file["from_s"])
        workers: dict[str, dict] = {}
        for file in files:
            worker = workers.setdefault(file["worker"], {"seconds": 0.0, "files": 0, "ended_s": 0.0})
            worker["seconds"] = round(worker["seconds"] + file["seconds"], 1)
            worker["files"] += 1
            worker["ended_s"] = max(worker["ended_s"], file["to_s"])
        build = {step: {"from_s": at(record["started"]), "to_s": at(record["ended"])}
                 for step, record in build_steps.items() if record.get("started") is not None}
        return {"files": files, "workers": workers, "build": build}


def build_steps(build_dir: Path, since: float) -> dict[str, dict]:
    """The shared build's step records written during this run (the newest of each step after ``since``)."""
    steps = {}
    for step in ("book", "pdf"):
        written = [path for path in build_dir.glob(f".{step}-*.json") if path.stat().st_mtime >= since]
        if written:
            record = json.loads(max(written, key=lambda path: path.stat().st_mtime).read_text())
            steps[step] = {key: record.get(key) for key in ("started", "ended", "returncode")}
    return steps


def report_lines(summary: dict, longest: int = 12) -> list[str]:
    """The run's critical path in a few lines: each worker's end, the build's span, the longest files."""
    lines = [", ".join(f"{name}: {worker['seconds']:.0f} s in {worker['files']} files, out of work at "
                       f"{worker['ended_s']:.0f} s" for name, worker in sorted(summary["workers"].items()))]
    lines += [f"shared {step} build: {span['from_s']:.0f} s to {span['to_s']:.0f} s"
              for step, span in summary["build"].items()]
    lines += [f"{file['seconds']:7.1f} s  {file['worker']}  {file['from_s']:6.0f}..{file['to_s']:<6.0f} "
              f"{file['file']} ({file['tests']} tests)"
              for file in sorted(summary["files"], key=lambda file: -file["seconds"])[:longest]]
    return lines
