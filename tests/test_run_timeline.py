"""The run's timeline (tests/run_timeline.py) from reports as xdist's controller receives them."""
from __future__ import annotations

import json
import os
from types import SimpleNamespace

import run_timeline


def report(nodeid: str, worker: str, when: str, start: float, stop: float):
    return SimpleNamespace(nodeid=nodeid, when=when, start=start, stop=stop, duration=stop - start,
                           node=SimpleNamespace(gateway=SimpleNamespace(id=worker)))


def test_each_file_is_one_span_on_its_worker_and_workers_end_with_their_last_file(tmp_path):
    timeline = run_timeline.Timeline()
    for args in [("tests/a.py::t1", "gw0", "setup", 100, 160), ("tests/a.py::t1", "gw0", "call", 160, 161),
                 ("tests/b.py::t[x]", "gw1", "call", 101, 103), ("tests/a.py::t2", "gw0", "call", 161, 170),
                 ("tests/b.py::t[y]", "gw1", "teardown", 103, 104), ("tests/c.py::u", "gw1", "call", 105, 125)]:
        timeline.pytest_runtest_logreport(report(*args))
    (tmp_path / ".book-old.json").write_text(json.dumps({"returncode": 0, "started": 1, "ended": 2}))
    os.utime(tmp_path / ".book-old.json", (50, 50))  # an earlier run's record
    (tmp_path / ".book-now.json").write_text(json.dumps({"returncode": 0, "log": "", "started": 98, "ended": 190}))
    summary = timeline.summary(90, run_timeline.build_steps(tmp_path, since=60))
    assert [(f["file"], f["worker"], f["from_s"], f["to_s"], f["seconds"], f["tests"]) for f in summary["files"]] == [
        ("tests/a.py", "gw0", 10, 80, 70, 2), ("tests/b.py", "gw1", 11, 14, 3, 1), ("tests/c.py", "gw1", 15, 35, 20, 1)]
    assert summary["workers"] == {"gw0": {"seconds": 70, "files": 1, "ended_s": 80},
                                  "gw1": {"seconds": 23, "files": 2, "ended_s": 35}}
    assert summary["build"] == {"book": {"from_s": 8, "to_s": 100}}
    lines = run_timeline.report_lines(summary, longest=1)
    assert lines[0] == "gw0: 70 s in 1 files, out of work at 80 s, gw1: 23 s in 2 files, out of work at 35 s"
    assert lines[1] == "shared book build: 8 s to 100 s" and "tests/a.py (2 tests)" in lines[2] and len(lines) == 3
