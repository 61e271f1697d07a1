"""The run's timeline (tests/run_timeline.py) from reports as xdist's controller receives them."""
from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path
from types import SimpleNamespace

import run_timeline
import shared_build
from conftest import PROCESS_CEILING_S


def report(nodeid: str, worker: str, when: str, start: float, stop: float, cpu: float | None = None):
    return SimpleNamespace(nodeid=nodeid, when=when, start=start, stop=stop, duration=stop - start,
                           node=SimpleNamespace(gateway=SimpleNamespace(id=worker)),
                           user_properties=[("other", 5)] + ([(run_timeline.FILE_CPU, cpu)] if cpu is not None else []))


def test_each_file_is_one_span_on_its_worker_and_workers_end_with_their_last_file(tmp_path):
    timeline = run_timeline.Timeline()
    for args in [("tests/a.py::t1", "gw0", "setup", 100, 160), ("tests/a.py::t1", "gw0", "call", 160, 161),
                 ("tests/b.py::t[x]", "gw1", "call", 101, 103), ("tests/a.py::t2", "gw0", "call", 161, 170, 95.5),
                 ("tests/b.py::t[y]", "gw1", "teardown", 103, 104, 4.0), ("tests/c.py::u", "gw1", "call", 105, 125, 30.25)]:
        timeline.pytest_runtest_logreport(report(*args))
    (tmp_path / ".book-old.json").write_text(json.dumps({"returncode": 0, "started": 1, "ended": 2}))
    os.utime(tmp_path / ".book-old.json", (50, 50))  # an earlier run's record
    (tmp_path / ".book-now.json").write_text(json.dumps({"returncode": 0, "log": "", "started": 98, "ended": 190,
                                                          "cpu_s": 150.0}))
    summary = timeline.summary(90, run_timeline.build_steps(tmp_path, since=60), ended=190, cores=2, machine_busy_s=187.3)
    assert [(f["file"], f["worker"], f["from_s"], f["to_s"], f["seconds"], f["tests"], f["cpu_s"])
            for f in summary["files"]] == [("tests/a.py", "gw0", 10, 80, 70, 2, 95.5), ("tests/b.py", "gw1", 11, 14, 3, 1, 4),
                                           ("tests/c.py", "gw1", 15, 35, 20, 1, 30.2)]
    assert summary["workers"] == {"gw0": {"seconds": 70, "files": 1, "ended_s": 80, "cpu_s": 95.5},
                                  "gw1": {"seconds": 23, "files": 2, "ended_s": 35, "cpu_s": 34.2}}
    assert summary["build"] == {"book": {"from_s": 8, "to_s": 100, "cpu_s": 150}}
    # 95.5 + 4 + 30.2 of the tests and 150 of the build, of 2 cores for the 100 s from 90 to 190
    assert summary["cpu"] == {"tests_s": 129.7, "build_s": 150, "machine_s": 187.3, "available_s": 200,
                              "busy_percent": 93.65}  # 100 * 187.3 / 200
    lines = run_timeline.report_lines(summary, longest=1)
    assert lines[0] == "gw0: 70 s in 1 files, out of work at 80 s, gw1: 23 s in 2 files, out of work at 35 s"
    assert lines[1] == "shared book build: 8 s to 100 s, 150 CPU-s"
    assert lines[2] == ("CPU: the cores were busy 187 s of the 200 s they could give (94 %, every process on the "
                        "machine); the tests' process trees counted 130 s, the shared build 150 s")
    assert "95.5 CPU-s" in lines[3] and "tests/a.py (2 tests)" in lines[3] and len(lines) == 4


BURN = ("import sys, time\nwhile time.process_time() < float(sys.argv[1]):\n    pass\n"
        "print(time.process_time(), flush=True)\n")


def test_a_process_trees_cpu_time_counts_finished_and_running_descendants_and_nothing_else():
    """Truth: the CPU time each burner reports of itself (time.process_time)."""
    before = run_timeline.process_tree_cpu_seconds(os.getpid())
    finished = float(subprocess.run([sys.executable, "-c", BURN, "0.4"], capture_output=True, text=True).stdout)
    # a grandchild still running (its parent, a child of ours, waits for it): counted while it runs
    running = subprocess.Popen([sys.executable, "-c", "import subprocess, sys; subprocess.run(sys.argv[1:])",
                                sys.executable, "-c", BURN + "import time; time.sleep(60)", "0.4"],
                               stdout=subprocess.PIPE, text=True, start_new_session=True)
    outsider = subprocess.Popen([sys.executable, "-c", shared_build.DETACHED, sys.executable, "-c", BURN, "0.4"],
                                stdout=subprocess.PIPE, text=True)
    try:
        burned = float(running.stdout.readline())
        outsider_pid = int(outsider.stdout.readline())
        outsider.wait()
        deadline = time.monotonic() + PROCESS_CEILING_S  # (a busy machine is slow, not wrong)
        while Path(f"/proc/{outsider_pid}").exists() and run_timeline.process_tree_cpu_seconds(outsider_pid) < 0.4:
            assert time.monotonic() < deadline, "the detached burner did not burn its 0.4 CPU-s"
            time.sleep(0.05)  # (the detached burner is nobody's child of ours: its time must not count)
        grown = run_timeline.process_tree_cpu_seconds(os.getpid()) - before
    finally:
        os.killpg(running.pid, 9)  # (the burner too)
        running.wait()
    assert finished >= 0.4 and burned >= 0.4
    # both burners, a little of their Python start-ups and of this test's own; not the third burner
    assert finished + burned - 0.05 <= grown <= finished + burned + 0.4 + 0.3, (finished, burned, grown)


def test_the_machines_busy_time_leaves_out_idle_iowait_and_steal(tmp_path):
    stat = tmp_path / "stat"
    # user nice system idle iowait irq softirq steal guest guest_nice (in clock ticks)
    stat.write_text(f"cpu  {' '.join(str(n * run_timeline.CLOCK_TICKS) for n in (50, 2, 10, 300, 7, 1, 3, 4, 20, 0))}\n"
                    "cpu0 1 2 3 4 5 6 7 8 9 10\n")
    assert run_timeline.machine_busy_seconds(stat) == 50 + 2 + 10 + 1 + 3  # guest time is inside user time
    assert run_timeline.machine_busy_seconds(tmp_path / "missing") == 0.0
    before = run_timeline.machine_busy_seconds()
    burned = float(subprocess.run([sys.executable, "-c", BURN, "0.4"], capture_output=True, text=True).stdout)
    assert run_timeline.machine_busy_seconds() - before >= burned - 0.02  # (clock ticks: 10 ms each)


def test_the_cpu_meter_puts_each_files_cpu_time_on_its_last_report():
    """Truth: a tree whose CPU time is set by hand; the run's last test's finalizers end the session's browser (its
    time leaves the tree), which must not be taken off the file."""
    tree = {"cpu": 10.0}
    meter = run_timeline.CpuMeter(measure=lambda: tree["cpu"])
    items = [SimpleNamespace(path=Path(name)) for name in ("a.py", "a.py", "b.py")]
    spent = {"setup": 0.5, "call": 2.0, "teardown": 0.0}
    reports = []
    for item, nextitem in zip(items, items[1:] + [None]):
        meter.pytest_runtest_protocol(item, nextitem)
        for when in ("setup", "call", "teardown"):
            tree["cpu"] += spent[when]
            if when == "teardown":
                meter.pytest_runtest_teardown(item, nextitem)
                if nextitem is None:
                    tree["cpu"] -= 4.0  # the session's finalizers: the browser ends, its processes leave the tree
            made = SimpleNamespace(when=when, user_properties=[])
            wrapper = meter.pytest_runtest_makereport(item, SimpleNamespace(when=when))
            next(wrapper)
            try:
                wrapper.send(SimpleNamespace(get_result=lambda made=made: made))
            except StopIteration:
                pass
            reports.append((item.path.name, when, made.user_properties))
    marked = [(name, when, props) for name, when, props in reports if props]
    assert marked == [("a.py", "teardown", [(run_timeline.FILE_CPU, 5.0)]),
                      ("b.py", "teardown", [(run_timeline.FILE_CPU, 2.5)])]
    assert run_timeline.CpuMeter.pytest_runtest_teardown.pytest_impl["tryfirst"]  # before pytest's finalizers


def test_the_shared_build_is_nobodys_child_and_records_its_steps_cpu_time(tmp_path, monkeypatch):
    """Truth: the CPU time the step's own process reports of itself."""
    step = tmp_path / "step.py"
    step.write_text(BURN.replace("print(time.process_time(), flush=True)",
                                 "open(sys.argv[2] + '/burned', 'w').write(str(time.process_time()))").replace(
        "float(sys.argv[1])", "0.4"))
    monkeypatch.setitem(shared_build.STEPS, "book", str(step))
    assert shared_build.main([str(tmp_path), "run-1"]) == 0
    record = json.loads(shared_build.status_file(tmp_path, "run-1", "book").read_text())
    burned = float((tmp_path / "burned").read_text())
    assert record["returncode"] == 0 and burned >= 0.4
    assert burned - 0.01 <= record["cpu_s"] <= burned + 0.5, (record["cpu_s"], burned)  # (+ Python's start-up)
    # the started build's parent is the launcher, which has ended: not the process that started it
    launched = subprocess.run([sys.executable, "-c", shared_build.DETACHED, "sleep", "30"],
                              capture_output=True, text=True, check=True)
    pid = int(launched.stdout)
    try:
        parent = int(Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[1])
        assert parent != os.getpid()
    finally:
        os.kill(pid, 9)


def test_start_returns_at_once_and_leaves_the_build_running_as_nobodys_child(tmp_path):
    """Truth: the started script's own parent pid (os.getppid, written by the script) and its being alive."""
    script = tmp_path / "slow_build.py"
    script.write_text("import os, sys, time\n"
                      "open(os.path.join(sys.argv[1], 'parent'), 'w').write(str(os.getppid()))\n"
                      "time.sleep(60)\n")
    began = time.monotonic()
    shared_build.start(tmp_path, "run-3", pdf=False, script=script)
    returned_after = time.monotonic() - began
    pid = json.loads(shared_build.started_file(tmp_path, "run-3").read_text())["pid"]
    try:
        assert returned_after < 30, f"start waited {returned_after:.0f} s: the build ran in the caller's time"
        deadline = time.monotonic() + PROCESS_CEILING_S
        parent_file = tmp_path / "parent"
        while not (parent_file.is_file() and parent_file.read_text()):
            assert time.monotonic() < deadline, "the started script never ran"
            time.sleep(0.05)
        assert shared_build.alive(pid), "the build is not running after start returned"
        assert int(parent_file.read_text()) != os.getpid(), "the build is the test process's child"
    finally:
        os.kill(pid, 9)
