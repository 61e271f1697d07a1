"""The grader with ``--scheduler``: a Dask cluster on the loopback (two worker processes) grades like the local grader.

The whole attack batch of tests/test_grade.py (every notebook, honest and hostile, the starver included) is
graded through a ``distributed.LocalCluster`` of its own (``graded_through_dask``), with the nonces of the local
grading (the same hidden variants). Both gradings are the session's, made once by whichever file asks first
(test_grade.session_batches), side by side: the Dask one starts when the local starver's run is over, and the
two overlap in their waits on the limits. Notebook by notebook, the two gradings have
the same statuses, variants, points, flags, notes, errors, gradebook rows and feedback. Every test of
tests/test_grade.py that reads the batch runs here again on the Dask grading (they are imported: the module's
``batch`` fixture is the Dask one), so each attack's own expectation (scores 0, flagged, a timeout not cached,
the starver's one CPU...) holds through Dask too. A worker plugin looks at what reached each worker (the pickled
task) and finds no trace of the secret, while it does find the notebook. A worker process killed while it
grades loses nothing and duplicates nothing: every notebook is recorded once, with the scores of local grading.
"""
from __future__ import annotations

import inspect
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time

import pytest

distributed = pytest.importorskip("distributed")
cloudpickle = pytest.importorskip("cloudpickle")

import test_grade  # noqa: E402
from test_grade import (ASSIGNMENT_FILE, LIMITS, SECRET, dask_batch, grade, graded_batch, local_batch,  # noqa: E402
                        needs_sandbox, prepared_batch)

pytestmark = [pytest.mark.slow, needs_sandbox]

# the tests of tests/test_grade.py that read the batch, run here on the Dask grading; not those that grade
# again locally (a re-run, a re-grade with the nonce: the local engine, whatever graded the batch)
LOCAL_ONLY = {"test_a_rerun_grades_only_new_or_changed_files", "test_a_regrade_with_the_recorded_nonce_reproduces_the_hidden_variant"}
for _name, _test in vars(test_grade).items():
    if _name.startswith("test_") and _name not in LOCAL_ONLY and "batch" in inspect.signature(_test).parameters:
        globals()[_name] = _test
KILLED_CLASS = ("alice", "typist", "copycat")  # of the batch: honest, typed numbers, copied numbers
WAIT_S = 180  # ceiling for a task to start on a worker (a loaded machine)
RESTART_S = 600  # ceiling for the nanny to restart a killed worker (120 s ran out at load average 90)
# where a notebook's time ran out depends on the machine's speed, not on the engine
TIME_RAN_OUT = re.compile(r"(time ran out (?:before|in) cell )\d+")
# notebooks whose run ends in a race by design: garbler writes junk on every descriptor it has, the kernel's
# sockets among them, so its run is an error, a crash or a timeout by the moment (test_grade.py allows each);
# for them the two gradings must agree on the verdicts (variants, points, flags), not on how the run ended
RACY = {"garbler"}
VERDICT = ("student", "variant", "hidden_variant", "nonce", "score", "max_score", "flags", "sha256")


class SecretWatch(distributed.WorkerPlugin):
    """On every worker: each task that starts executing, its key, whether its pickled form holds the secret
    (as text, bytes or hex), and whether it holds its notebook's bytes (so the look was at the real argument)."""

    name = "secret-watch"

    def __init__(self, secret: str) -> None:
        self.secret = secret
        self.seen: list[dict] = []

    def setup(self, worker) -> None:
        self.worker = worker

    def transition(self, key, start, finish, **kwargs) -> None:
        if finish != "executing":
            return
        spec = self.worker.state.tasks[key].run_spec
        blob = cloudpickle.dumps(spec)
        forms = (self.secret.encode(), self.secret.encode().hex().encode(), self.secret.encode("utf-16-le"))
        self.seen.append({"key": str(key), "secret": any(form in blob for form in forms),
                          "notebook": b'"nbformat": 4' in blob, "bytes": len(blob)})


cloudpickle.register_pickle_by_value(sys.modules[__name__])  # the workers need not import this file


def new_cluster():
    """A Dask cluster on the loopback, two worker processes, the secret watch on each: (cluster, client)."""
    cluster = distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1, host="127.0.0.1",
                                       dashboard_address=None)
    client = distributed.Client(cluster)
    client.register_plugin(SecretWatch(SECRET))
    return cluster, client


@pytest.fixture(scope="module")
def cluster():
    cluster, client = new_cluster()
    try:
        yield cluster, client
    finally:
        client.close()
        cluster.close()


def seen_on_workers(client) -> list[dict]:
    found = client.run(lambda dask_worker: dask_worker.plugins["secret-watch"].seen)
    return [entry for entries in found.values() for entry in entries]


def graded_through_dask(prepared: dict, folder) -> dict:
    """The prepared batch graded in ``folder`` through a cluster of its own (test_grade.session_batches makes it,
    beside the local grading), with ``tasks``: what the secret watch saw of it on the workers."""
    cluster, client = new_cluster()
    try:
        result = graded_batch(prepared, folder, "--scheduler", client.scheduler.address)
        result["tasks"] = [entry for entry in seen_on_workers(client) if entry["key"].startswith("rotlib-grade-")]
    finally:
        client.close()
        cluster.close()
    return result


@pytest.fixture(scope="module")
def batch(tmp_path_factory):
    """The attack batch graded through Dask (named ``batch``: the tests imported from test_grade.py read it), with
    ``local``: the session's local grading of the same notebooks and nonces, and ``tasks``: what the secret watch
    saw of this grading on the workers. Both gradings are the session's own (test_grade.session_batches)."""
    local = local_batch(tmp_path_factory)
    result = dask_batch(tmp_path_factory)
    result["local"] = local
    return result


def comparable(record: dict) -> dict:
    """What both engines must agree on: all of a record but the time and CPU its runs took, whether it came
    from the cache, and the number of the cell in which time ran out (of a RACY notebook: its verdicts)."""
    kept = {key: value for key, value in record.items() if key not in ("seconds", "cpu_seconds", "cached")}
    if record.get("student") in RACY:
        kept = {key: value for key, value in kept.items() if key in VERDICT}
        kept["points"] = {row["id"]: row["points"] for row in record["exercises"]}
    return json.loads(TIME_RAN_OUT.sub(r"\1N", json.dumps(kept)))


def differences(local: dict, dask: dict) -> list[str]:
    """One line per notebook and field on which the two gradings differ."""
    lines = [f"{student}: graded only {'locally' if student in local else 'through Dask'}"
             for student in sorted(set(local) ^ set(dask))]
    for student in sorted(set(local) & set(dask)):
        mine, theirs = comparable(local[student]), comparable(dask[student])
        lines += [f"{student}: {key} is {mine.get(key)!r} locally, {theirs.get(key)!r} through Dask"
                  for key in sorted(set(mine) | set(theirs)) if mine.get(key) != theirs.get(key)]
    return lines


def test_dask_grades_the_attack_batch_like_the_local_grader(batch):
    local = batch["local"]
    assert batch["done"].returncode == local["done"].returncode == 1, batch["done"].stderr[-2000:]
    wrong = differences(local["records"], batch["records"])
    wrong += differences({s: {"row": row} for s, row in local["rows"].items() if s not in RACY},
                         {s: {"row": row} for s, row in batch["rows"].items() if s not in RACY})
    wrong += differences({name: {"feedback": text} for name, text in local["feedback"].items()
                          if name.removesuffix(".md") not in RACY},
                         {name: {"feedback": text} for name, text in batch["feedback"].items()
                          if name.removesuffix(".md") not in RACY})
    assert not wrong, "the Dask grading differs from the local one:\n" + "\n".join(wrong)


def holds_a_notebook(path) -> bool:
    return path.is_file() and not path.is_symlink() and b'"nbformat": 4' in path.read_bytes()


def test_the_secret_never_reaches_a_worker_and_every_notebook_ran_once(batch):
    tasks, names, folder = batch["tasks"], batch["names"], batch["folder"]
    ran = sorted(int(task["key"].split("-")[2]) for task in tasks)  # the key: rotlib-grade-<place>-<nonce>
    submitted = [index for index, record in enumerate(batch["report"]["notebooks"]) if record["status"] != "bad-name"]
    assert ran == submitted, tasks  # every notebook's task ran on a worker, once
    # the look was at the real argument: a task holds its notebook when the file is one
    assert [task["notebook"] for task in tasks] == [holds_a_notebook(folder / names[int(task["key"].split("-")[2])])
                                                    for task in tasks], tasks
    assert sum(task["notebook"] for task in tasks) > 25, tasks
    assert not any(task["secret"] for task in tasks), tasks


def test_a_dask_rerun_takes_every_verdict_from_the_cache(cluster, batch):
    """A re-run through Dask grades nothing again but what timed out (never cached; test_grade.py's timeout
    test reads the cache file): here the others, all from the coordinator's cache, with the same verdicts."""
    _, client = cluster
    names = [name for name, record in zip(batch["names"], batch["report"]["notebooks"]) if not record.get("timed_out")]
    done, report, again, rows, _ = grade(batch["folder"], names, "--scheduler", client.scheduler.address,
                                         "--reproduce", *LIMITS)
    assert done.returncode == 1, done.stderr[-2000:]  # (the unreadable ones are still in it)
    graded = {s for s, r in again.items() if r["status"] not in ("missing", "not-a-file", "unreadable", "bad-name")}
    assert graded and all(again[s].get("cached") for s in graded), {s: again[s].get("cached") for s in graded}
    wrong = differences({s: batch["records"][s] for s in again}, again)
    assert not wrong, "the re-run differs:\n" + "\n".join(wrong)


def test_a_worker_killed_mid_batch_loses_nothing_and_duplicates_nothing(cluster, batch, tmp_path, tmp_path_factory):
    _, client = cluster
    local, prepared = batch["local"], prepared_batch(tmp_path_factory)
    folder = tmp_path / "class"
    folder.mkdir()
    names = [f"{student}.ipynb" for student in KILLED_CLASS]
    for name in names:
        shutil.copyfile(prepared["notebooks"] / name, folder / name)
    (folder / "out").mkdir()  # the same nonces as the local grading
    (folder / "out" / "grades.json").write_text(json.dumps({"notebooks": [
        {"student": student, "nonce": prepared["nonces"][student]} for student in KILLED_CLASS]}))
    pids = client.run(os.getpid)
    env = {**os.environ, "ROTLIB_GRADE_SECRET": SECRET}
    command = [sys.executable, "-I", "-m", "rotlib.grade", "--assignment", str(ASSIGNMENT_FILE), "--out",
               str(folder / "out"), "--scheduler", client.scheduler.address, "--reproduce", *LIMITS, *names]
    coordinator = subprocess.Popen(command, cwd=folder, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                   text=True)
    try:
        deadline, victim = time.monotonic() + WAIT_S, None
        while victim is None and time.monotonic() < deadline and coordinator.poll() is None:
            executing = client.run(lambda dask_worker: [str(k) for k, ts in dask_worker.state.tasks.items()
                                                        if ts.state == "executing"])
            victim = next(((address, keys[0]) for address, keys in executing.items()
                           if keys and keys[0].startswith("rotlib-grade-")), None)
            time.sleep(0.2)
        assert victim is not None, f"no grading task started on a worker within {WAIT_S} s"
        time.sleep(1.0)  # well inside the task (a notebook's runs take seconds)
        os.kill(pids[victim[0]], signal.SIGKILL)
        stdout, stderr = coordinator.communicate(timeout=600)
    finally:
        if coordinator.poll() is None:
            coordinator.kill()
    assert coordinator.returncode == 0, stderr[-2000:]
    report = json.loads((folder / "out" / "grades.json").read_text())
    students = [r["student"] for r in report["notebooks"]]
    assert sorted(students) == sorted(KILLED_CLASS)  # every notebook once: nothing lost, nothing twice
    wrong = differences({s: local["records"][s] for s in KILLED_CLASS}, {r["student"]: r for r in report["notebooks"]})
    assert not wrong, "after the kill:\n" + "\n".join(wrong)
    lines = (folder / "out" / "grades.csv").read_text().splitlines()
    assert len(lines) == 1 + len(KILLED_CLASS)
    client.wait_for_workers(2, timeout=RESTART_S)  # the nanny restarted the killed worker
    assert victim[1] in {entry["key"] for entry in seen_on_workers(client)}  # the lost task ran again, elsewhere


def test_local_grading_does_not_import_dask_and_a_bad_address_is_a_usage_error(tmp_path):
    code = "import sys; import rotlib.grading.grade; print(sorted(m for m in ('dask', 'distributed') if m in sys.modules))"
    imported = subprocess.run([sys.executable, "-I", "-c", code], capture_output=True, text=True, check=True)
    assert imported.stdout.strip() == "[]"
    env = {**os.environ, "ROTLIB_GRADE_SECRET": SECRET}
    done = subprocess.run([sys.executable, "-I", "-m", "rotlib.grade", "--assignment", str(ASSIGNMENT_FILE), "--out",
                           str(tmp_path / "out"), "--scheduler", "http://example.org", "x.ipynb"], env=env,
                          capture_output=True, text=True, cwd=tmp_path)
    assert done.returncode == 2 and "--scheduler must be a Dask scheduler's address, tcp://HOST:PORT" in done.stderr
