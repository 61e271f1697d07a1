"""The instructor's grader: every submitted notebook runs sandboxed and is graded against the assignment.

    python -I -m rotlib.grade --assignment hw.toml --out grades/ [--jobs 2] [--timeout 120] [--memory-mb 2048]
                              [--feedback md|html] [--secret-file FILE] [--force] [--no-sandbox]
                              [--scheduler tcp://HOST:PORT] [--] SUB.ipynb ...
    python -I -m rotlib.grade --assignment hw.toml --release students.txt --out release/

The assignment file (assignment.py) says what is graded and how many points each exercise is worth; the
submission's own cells and metadata change nothing (a deleted cell is an unanswered exercise). The
student id is the file name (``alice.ipynb`` is alice's); their variant comes from that id and the
instructor secret, the hidden variant from those and a nonce drawn for every grading (recorded;
``--reproduce`` grades again with the recorded nonces). ``--release`` writes each student's notebook.

Every notebook runs twice in a sandbox (sandbox.py): with the student's variant and with the hidden one,
in an order drawn from the nonce (the hidden run is skipped when the student's came first and none of its
answers was right: then it cannot change the score). From inside the two runs differ only in the numbers
of the statements; the record and the feedback tell the student's own run only. Inside, ``rotlib.exercises`` is sandbox_bank.py:
statements and parameters of that variant, a ``check`` that only records the answer, no solutions. What
comes back (a bounded report: run status, errors, the logged answers as plain data) is parsed
defensively and judged here with the same checker as the notebook's ``check``: full points when both
runs are right, half when only the student's own variant is (numbers typed in instead of computed).

With ``--scheduler`` each notebook's runs (``grading_task``: its bytes, variant seeds and limits, never the
secret) go to the workers of a Dask scheduler; the seeds, the scores, the cache and every output stay here.

Results: ``OUT/grades.csv`` (gradebook: student, points per exercise, total), ``OUT/grades.json``,
``OUT/feedback/<student>.md`` (or .html), and a cache so that a re-run grades only new or changed files.
Exit code 0 when every notebook was graded, 1 when some could not be (missing, not a regular file,
unreadable, duplicate student id, sandbox failure), 2 for a usage error.
"""
from __future__ import annotations

import os
import sys

# The working folder is the submissions' folder: nothing may be imported from it (a planted sympy.py).
sys.path[:] = [p for p in sys.path if p not in ("", ".", os.getcwd())]

import argparse  # noqa: E402
import csv  # noqa: E402
import functools  # noqa: E402
import hashlib  # noqa: E402
import html  # noqa: E402
import json  # noqa: E402
import pathlib  # noqa: E402
import re  # noqa: E402
import shutil  # noqa: E402
import signal  # noqa: E402
import stat  # noqa: E402
import subprocess  # noqa: E402
import tempfile  # noqa: E402
import threading  # noqa: E402
import time  # noqa: E402
from concurrent.futures import Future, ThreadPoolExecutor, as_completed  # noqa: E402
from typing import Any, TextIO  # noqa: E402

from rotlib import identity  # noqa: E402
from rotlib.grading import assignment as assignments  # noqa: E402
from rotlib.grading import sandbox  # noqa: E402

GRADER_VERSION = "3"  # part of the cache key: records of an older grader are graded again
MAX_NOTEBOOK_BYTES = 16 << 20
NOT_GRADED = ("missing", "not-a-file", "too-large", "unreadable", "bad-name", "duplicate", "sandbox-failure")
RUN_STATUSES = ("ok", "error", "timeout")
STARTED = b"S"  # notebook_runner.STARTED
SANDBOX_ROOT = "/grading"
Record = dict[str, Any]


# ---------------------------------------------------------------------------------------------------------
# One notebook: read it safely, run it twice, parse what came back


def read_submission(path: pathlib.Path) -> tuple[bytes | None, str | None]:
    """The file's bytes, never through a symlink, only a regular file; else (None, status)."""
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NOFOLLOW | os.O_NONBLOCK)
    except FileNotFoundError:
        return None, "missing"
    except OSError:
        return None, "not-a-file"  # ELOOP: a symlink
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            return None, "not-a-file"
        if info.st_size > MAX_NOTEBOOK_BYTES:
            return None, "too-large"
        data = os.read(fd, MAX_NOTEBOOK_BYTES + 1)
    finally:
        os.close(fd)
    return (data, None) if len(data) <= MAX_NOTEBOOK_BYTES else (None, "too-large")


PARSE_LIMITS = {"memory_mb": 768, "cpu_seconds": 20, "depth": 32, "cells": 2000}
BANK_SOURCES = ("bank_*.py", "registry.py", "answers.py", "checker.py", "diagnostics.py", "__init__.py")


@functools.lru_cache(maxsize=1)
def bank_fingerprints() -> list[str]:
    """Fingerprints of the lines of the bank's code (notebook_parser.py looks for them, also encoded)."""
    from rotlib.grading.notebook_parser import fingerprints_of

    folder = pathlib.Path(__file__).resolve().parents[1] / "exercises"
    found: set[str] = set()
    for pattern in BANK_SOURCES:
        for path in folder.glob(pattern):
            found |= fingerprints_of(path.read_text(encoding="utf-8"))
    return sorted(found)


def code_sources(data: bytes) -> tuple[list[str] | None, str | None, list[str]]:
    """(code cell sources, None, flags) of a valid notebook, or (None, why it was refused or None when invalid, []).

    The notebook is untrusted: it is parsed, validated and scanned in a child process of its own with limits
    (memory, CPU time, nesting depth, number of cells: notebook_parser.py), never in the grader. No message
    quotes the file's content."""
    limits = PARSE_LIMITS
    script = pathlib.Path(__file__).with_name("notebook_parser.py")
    payload = json.dumps(bank_fingerprints()).encode() + b"\n" + data
    try:
        done = subprocess.run([sys.executable, "-I", str(script), *(str(limits[k]) for k in
                              ("memory_mb", "cpu_seconds", "depth", "cells"))], input=payload, capture_output=True,
                              timeout=limits["cpu_seconds"] * 3, cwd="/", env={"PATH": "/usr/bin:/bin", "LANG": "C.UTF-8"})
    except subprocess.TimeoutExpired:
        return None, f"parsing it took longer than {limits['cpu_seconds'] * 3} s", []
    if done.returncode != 0:
        why = "CPU time" if done.returncode in (-signal.SIGXCPU, -signal.SIGKILL) else f"exit code {done.returncode}"
        return None, f"parsing it went beyond the parser's limits ({why})", []
    try:
        answer = json.loads(done.stdout)
    except ValueError:
        return None, "the parser gave no answer", []
    if not isinstance(answer, dict) or "invalid" in answer:
        return None, None, []
    if "refused" in answer:
        return None, str(answer["refused"])[:200], []
    sources, flags = answer.get("sources"), answer.get("flags")
    if not isinstance(sources, list):
        return None, None, []
    return [str(s) for s in sources], None, [safe_text(f, 120) for f in flags[:20]] if isinstance(flags, list) else []


def bank_data(variant: int, declared: int | None = None) -> dict[str, Any]:
    """What sandbox_bank.py offers for one run: statements and parameters of ``variant``, titles; no answers.

    The variant number it names is ``declared`` (the student's own, in both runs): from inside, the hidden
    run differs from the student's only in the numbers of its statements."""
    import rotlib.exercises as ex

    exercises = {i: {"title": ex.title(i), "chapter": ex.chapter(i), "statement": ex.statement(i, variant),
                     "params": ex.params(i, variant)} for i in ex.ids()}
    return {"variant": variant if declared is None else declared, "chapters": list(ex.CHAPTERS),
            "exercises": exercises}


def build_site(root: pathlib.Path) -> pathlib.Path:
    """A read-only copy of rotlib whose ``exercises`` package is sandbox_bank.py (+ modules without answers).

    Of ``rotlib.grading`` only the notebook runner is copied: no grader, sandbox or assignment code inside.
    Every run gets its own copy (a few milliseconds), made just before it starts: the copy's times (ctime,
    mtime) are the run's own, so they cannot tell a run how long ago the batch or the other run began.
    """
    source = pathlib.Path(__file__).resolve().parents[1]
    package = root / "site" / "rotlib"
    (package / "exercises").mkdir(parents=True)
    (package / "grading").mkdir()
    for module in source.glob("*.py"):
        if module.name != "grade.py":  # the grader's shim: the grader itself is not in the copy
            shutil.copyfile(module, package / module.name)
    for name in ("__init__.py", "notebook_runner.py"):  # of the grader, only what runs inside the sandbox
        shutil.copyfile(source / "grading" / name, package / "grading" / name)
    shutil.copyfile(source / "exercises" / "sandbox_bank.py", package / "exercises" / "__init__.py")
    for name in ("answer_data.py", "parsing.py", "_typing.py"):  # none of them holds an answer
        shutil.copyfile(source / "exercises" / name, package / "exercises" / name)
    for path in [*package.rglob("*"), package, package.parent]:
        path.chmod(0o555 if path.is_dir() else 0o444)
    return package.parent


RUNNER = ("import sys; sys.path[:0] = [sys.argv[1]]; from rotlib.grading.notebook_runner import main; "
          "sys.exit(main(sys.argv[2:]))")
LOG_MB = 4  # the answer log's own file system (the runner reads at most 1 MiB of it)


def run_variant(data: bytes, variant: int, options: argparse.Namespace, declared: int | None = None) -> Record:
    """Run the notebook once on the numbers of ``variant``:
    {'status', 'errors', 'answers', 'seconds', 'cpu_seconds', 'notes'}.

    Nothing of the run names ``variant``: the exercise data goes to the runner through a descriptor (no file,
    no environment variable, not on bubblewrap's command line) and names the variant ``declared``. The
    rotlib copy, the input folder, /tmp and the log are made afresh for the run, its user id is drawn at
    random (sandbox.take_uid): the student's run and the hidden one look alike, also in their files' times."""
    with tempfile.TemporaryDirectory(prefix="rotlib-run-") as scratch:
        site = build_site(pathlib.Path(scratch))
        inputs = pathlib.Path(scratch, "input")
        inputs.mkdir()
        (inputs / "notebook.ipynb").write_bytes(data)
        for path in (inputs, *inputs.iterdir()):
            path.chmod(0o555 if path.is_dir() else 0o444)
        pathlib.Path(scratch).chmod(0o755)
        writable: tuple[tuple[str, int], ...] = ()
        if options.sandboxed:
            site_path, input_path, tmp, log = f"{SANDBOX_ROOT}/site", f"{SANDBOX_ROOT}/input", "/tmp", f"{SANDBOX_ROOT}/log"
            binds = [(sys.prefix, sys.prefix), (os.path.realpath(sys.base_prefix), os.path.realpath(sys.base_prefix)),
                     (str(site), site_path), (str(inputs), input_path)]
            workdir, writable = None, ((log, LOG_MB),)
        else:
            work, log_dir = pathlib.Path(scratch, "work"), pathlib.Path(scratch, "log")
            work.mkdir()
            log_dir.mkdir()
            site_path, input_path, tmp, binds, workdir, log = str(site), str(inputs), str(work), [], str(work), str(log_dir)
        env = {"PATH": f"{os.path.dirname(sys.executable)}:/usr/bin:/bin", "HOME": tmp, "LANG": "C.UTF-8",
               "PYTHONPATH": site_path, "MPLBACKEND": "Agg", "MPLCONFIGDIR": f"{tmp}/.mpl",
               "JUPYTER_RUNTIME_DIR": f"{tmp}/.jupyter", "IPYTHONDIR": f"{tmp}/.ipython", "JUPYTER_PLATFORM_DIRS": "1",
               "ROTLIB_SUBMISSION_LOG": f"{log}/answers.jsonl"}
        limits = sandbox.Limits(wall_seconds=options.timeout + 30, cpu_seconds=int(options.timeout) + 30,
                                memory_mb=options.memory_mb)
        command = [sys.executable, "-I", "-c", RUNNER, site_path, f"{input_path}/notebook.ipynb", "{report_fd}",
                   "{input_fd}", str(options.timeout)]
        bank = json.dumps(bank_data(variant, declared)).encode()
        outcome = sandbox.run(command, binds, limits, env, sandbox=options.sandboxed, workdir=workdir,
                              input_data=bank, writable=writable)
    return parse_outcome(outcome, options.timeout)


SANDBOX_DID_NOT_START = "the sandbox could not start: "
SANDBOX_RETRY_SECONDS = (2.0, 8.0)  # the waits before a run's second and third try when its sandbox did not start


def run_until_the_sandbox_starts(data: bytes, variant: int, options: argparse.Namespace, declared: int) -> Record:
    """run_variant, tried again (twice, after SANDBOX_RETRY_SECONDS) when its sandbox did not start: on a busy
    host bubblewrap can fail for want of namespaces, memory or processes. No code of the notebook had run (the
    runner's first byte tells), so a second try cannot change what the notebook earns, and a notebook cannot
    ask for one. The run's notes say that it was tried again, and why."""
    failures: list[str] = []
    for wait in (*SANDBOX_RETRY_SECONDS, None):
        run = run_variant(data, variant, options, declared=declared)
        if run["status"] != "sandbox-failure" or wait is None:
            break
        failures.append(run["errors"][0].removeprefix(SANDBOX_DID_NOT_START) if run["errors"] else "no reason given")
        time.sleep(wait)
    if run["status"] == "sandbox-failure":
        run["notes"] = [*run["notes"], f"the sandbox did not start on any of {len(failures) + 1} tries"]
    elif failures:
        tries = "once" if len(failures) == 1 else f"{len(failures)} times"
        run["notes"] = [*run["notes"], f"the sandbox did not start {tries} ({safe_text(failures[0], 160)}); "
                                       "then it ran"]
    return run


def parse_outcome(outcome: sandbox.Outcome, timeout: float) -> Record:
    """The run's report, trusted only after a normal exit, parsed defensively; answers: id -> plain answer."""
    notes = ["the memory limit was reached"] if outcome.memory_limit_hit else []
    run: Record = {"status": "crashed", "errors": [], "answers": {}, "seconds": outcome.seconds,
                   "cpu_seconds": outcome.cpu_seconds, "notes": notes}
    # The runner's first byte on the report pipe, before any code of the notebook: without it the sandbox (or the
    # runner) never started, and what the run printed is bubblewrap's or the runner's, not the notebook's.
    started = outcome.report is not None and outcome.report[:1] == STARTED
    if outcome.returncode is None:
        # killed at the wall clock; before the runner's first byte no code of the notebook had run: the grading
        # machine was too busy to start it (not a sandbox fault, not the student's); a timeout is never cached
        unstarted = "" if started else (" before the notebook could start: the grading machine was overloaded; it "
                                        "is graded again on the next run")
        run.update(status="timeout", errors=[f"killed at the wall-clock limit ({timeout:g} s + start-up){unstarted}"])
        return run
    if not started and outcome.report is not None:
        run.update(status="sandbox-failure", errors=[SANDBOX_DID_NOT_START + safe_text(outcome.output_tail, 300)])
        return run
    report = None
    if outcome.returncode == 0 and outcome.report:
        try:
            report = json.loads(outcome.report[1:])
        except (ValueError, RecursionError):
            report = None
    if not isinstance(report, dict) or report.get("status") not in RUN_STATUSES:
        why = "out of memory" if outcome.memory_limit_hit else f"exit code {outcome.returncode}"
        run["errors"] = [f"the run ended abnormally ({why}) and left no valid report; nothing from it counts"]
        return run
    errors, log = report.get("errors"), report.get("log")
    run["status"] = report["status"]
    run["errors"] = [str(e)[:300] for e in errors[:20]] if isinstance(errors, list) else []
    for line in log if isinstance(log, list) else []:
        try:
            entry = json.loads(str(line)[:sandbox_line_limit()])
        except (ValueError, RecursionError):
            continue
        if isinstance(entry, dict) and isinstance(entry.get("id"), str) and isinstance(entry.get("answer"), dict):
            run["answers"][entry["id"][:80]] = entry["answer"]
    return run


def safe_text(text: str, limit: int = 200) -> str:
    """Text from outside (a file name, a program's output) fit for a terminal, a log or a CSV cell: control
    characters (newlines, terminal escape sequences) written as escapes, at most ``limit`` characters."""
    escaped = "".join(c if c.isprintable() else c.encode("unicode_escape").decode("ascii") for c in str(text))
    return escaped[:limit]


def sandbox_line_limit() -> int:
    from rotlib.grading.notebook_runner import LINE_BYTES

    return LINE_BYTES


def run_order(nonce: str) -> tuple[str, str]:
    """The order of the two runs, drawn from the grading's nonce: which run comes first says nothing either.

    When the student's own run comes first and none of its answers is right, the hidden run is skipped."""
    first_hidden = hashlib.sha256(f"order\0{nonce}".encode()).digest()[0] & 1
    return ("hidden_variant", "variant") if first_hidden else ("variant", "hidden_variant")


def grading_task(job: Record) -> Record:
    """One notebook's grading task, plain data in, a plain record out: the local pool and a Dask worker run this.

    ``job``: ``notebook`` (its escaped name), ``student``, ``data`` (the file's bytes, or None and ``problem``:
    why it could not be read), ``task`` (the variant seeds, the nonce, the points: never the secret),
    ``options`` (timeout, memory_mb, sandboxed) and ``grader`` (GRADER_VERSION: a worker of another grader
    refuses). Scoring happens in score(), on the coordinator."""
    options = argparse.Namespace(**job["options"])
    if job.get("grader") != GRADER_VERSION:
        raise RuntimeError(f"this worker's grader is version {GRADER_VERSION}, the coordinator's {job.get('grader')}")
    worker_check(options.sandboxed)
    return collect(job["notebook"], job["student"], job["data"], job["problem"], job["task"], options)


_WORKER: dict[str, Any] = {}  # whether this process (the grader, or a Dask worker) can grade, checked once
_WORKER_LOCK = threading.Lock()


def worker_check(sandboxed: bool) -> None:
    """Once per process: its rotlib must be the book's, and a worker refuses to grade unsandboxed what the
    coordinator meant to sandbox (a Dask worker runs the same sandbox as the local grader)."""
    with _WORKER_LOCK:
        if not _WORKER:
            _WORKER.update(foreign=identity.environment_problem(), problem=sandbox.bubblewrap_problem())
    if _WORKER["foreign"] is not None:
        raise RuntimeError(f"this worker's rotlib is not the book's: {_WORKER['foreign']}")
    if sandboxed and _WORKER["problem"] is not None:
        raise RuntimeError(f"no sandbox on this worker: {_WORKER['problem']}")


def collect(name: str, student: str, data: bytes | None, problem: str | None, task: Record,
            options: argparse.Namespace) -> Record:
    """Run one notebook (the slow part, in a worker thread or on a Dask worker); scoring happens in score()."""
    record: Record = {"student": student, "notebook": name, "status": "ok", "notes": [], "errors": [],
                      "seconds": 0.0, "cpu_seconds": 0.0, "runs": {},
                      "isolation": "bubblewrap" if options.sandboxed else "none", **task}
    if data is None:
        record["status"] = problem
        record["notes"].append({"missing": "no such file", "not-a-file": "not a regular file (a symlink, a folder, "
                                "a device...): not read", "too-large": f"larger than {MAX_NOTEBOOK_BYTES >> 20} MiB"}
                               [problem or "missing"])
        return record
    record["sha256"] = hashlib.sha256(data).hexdigest()
    sources, refused, flags = code_sources(data)
    if sources is None:
        record["status"] = "unreadable"
        record["notes"].append(f"refused unread: {refused} (limits: {PARSE_LIMITS})" if refused else
                               "not a valid Jupyter notebook (nbformat 4)")
        return record
    record["flags"] = flags
    if flags:
        record["notes"].append("flagged: the code reaches for reference solutions, the bank's code or grader internals "
                               f"({'; '.join(flags[:6])}); they are not available while grading: read this notebook")
    for role in run_order(task["nonce"]):
        if role == "hidden_variant" and "variant" in record["runs"] and not any(
                judge(record["runs"]["variant"], i, task["variant"])[0] for i in task["points"]):
            record["notes"].append("the second run was skipped: no answer of the first run was right")
            break
        run = run_until_the_sandbox_starts(data, task[role], options, declared=task["variant"])
        record["runs"][role] = run
        record["seconds"] = round(record["seconds"] + run["seconds"], 2)
        record["cpu_seconds"] = None if run["cpu_seconds"] is None or record["cpu_seconds"] is None else \
            round(record["cpu_seconds"] + run["cpu_seconds"], 2)
        if run["status"] == "sandbox-failure":
            record["status"] = "sandbox-failure"
            break
    record["timed_out"] = any(run["status"] == "timeout" for run in record["runs"].values())
    own = record["runs"].get("variant")  # what the record and the feedback tell: the student's own run only
    if own is not None:
        if record["status"] != "sandbox-failure":
            record["status"] = own["status"]
        record["errors"] = own["errors"]
        record["notes"] += own["notes"]
    return record


# ---------------------------------------------------------------------------------------------------------
# Scoring (main thread: the symbolic check uses an alarm)


def judge(run: Record | None, exercise_id: str, variant: int) -> tuple[bool, str, str | None]:
    from rotlib.exercises.checker import check_plain
    from rotlib.exercises.registry import spec_of

    if run is None:
        return False, "not run", None
    node = run["answers"].get(exercise_id)
    if node is None:
        stopped = {"timeout": " (the notebook ran out of time before it)", "crashed": " (the run ended abnormally)",
                   "error": ""}.get(run["status"], "")
        return False, f"no answer: check(\"{exercise_id}\", ...) never ran{stopped}", "missing"
    result = check_plain(spec_of(exercise_id, variant), node)
    return result.correct, result.feedback, result.hint


def expected_text(exercise_id: str, variant: int) -> str:
    import numpy as np

    import rotlib.exercises as ex

    value = ex.solution(exercise_id, variant)
    if isinstance(value, str):
        return value
    return str(np.round(np.asarray(value, float), 4).tolist())


def score(record: Record, assignment: assignments.Assignment) -> Record:
    runs = record.pop("runs", {})
    record.pop("points", None)
    record["exercises"], record["score"], record["max_score"] = [], 0.0, assignment.max_score
    graded = record["status"] not in NOT_GRADED
    for exercise_id, points in assignment.points.items():
        row: Record = {"id": exercise_id, "max_points": points, "points": 0.0, "correct": False, "hidden_correct": False,
                       "hint": None, "feedback": "not graded", "expected": ""}
        if graded:
            correct, feedback, hint = judge(runs.get("variant"), exercise_id, record["variant"])
            hidden = judge(runs.get("hidden_variant"), exercise_id, record["hidden_variant"])[0] if correct else False
            if correct and not hidden:
                feedback = ("right for your variant but not when the grader ran your notebook with other numbers: "
                            "compute the answer from params(...) instead of typing numbers")
            row.update(correct=correct, hidden_correct=hidden, hint=hint, feedback=feedback,
                       points=points if correct and hidden else points / 2 if correct else 0.0,
                       expected=expected_text(exercise_id, record["variant"]))
        record["exercises"].append(row)
    record["score"] = sum(row["points"] for row in record["exercises"])
    return record


# ---------------------------------------------------------------------------------------------------------
# Outputs


def csv_cell(value: object) -> str:
    text = str(value)
    return "'" + text if text[:1] in ("=", "+", "-", "@", "\t", "\r") else text


def write_gradebook(records: list[Record], assignment: assignments.Assignment, path: pathlib.Path) -> None:
    with open(path, "w", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle)
        writer.writerow(["student", *assignment.points, "total", "max", "status", "flagged"])
        for record in records:
            points = {row["id"]: row["points"] for row in record["exercises"]}
            writer.writerow([csv_cell(record["student"]), *(f"{points.get(i, 0.0):g}" for i in assignment.points),
                             f"{record['score']:g}", f"{assignment.max_score:g}", record["status"],
                             csv_cell("; ".join(record.get("flags", [])))])


def feedback_text(record: Record, assignment: assignments.Assignment, as_html: bool) -> str:
    esc = html.escape if as_html else (lambda text: str(text).replace("\n", " "))
    lines = [f"# {esc(assignment.name)}: {esc(record['student'])}", "",
             f"**Score: {record['score']:g} / {record['max_score']:g}** (status: {record['status']})", ""]
    for row in record["exercises"]:
        verdict = "correct" if row["points"] == row["max_points"] else "half" if row["points"] else "not correct"
        lines += [f"## {esc(row['id'])}: {verdict} ({row['points']:g} / {row['max_points']:g})", "",
                  f"- Feedback: {esc(row['feedback'])}"]
        if row["hint"]:
            lines.append(f"- Hint: {esc(row['hint'])}")
        if row["expected"] and not row["correct"]:
            lines.append(f"- Expected: `{esc(row['expected'])}`")
        lines.append("")
    for note in record["notes"] + record["errors"]:
        lines.append(f"- Note: {esc(note)}")
    if not as_html:
        return "\n".join(lines) + "\n"
    body = []
    for line in (re.sub(r"`([^`]*)`", r"<code>\1</code>", line) for line in lines):
        if line.startswith("## "):
            body.append(f"<h2>{line[3:]}</h2>")
        elif line.startswith("# "):
            body.append(f"<h1>{line[2:]}</h1>")
        elif line.startswith("- "):
            body.append(f"<p>{line[2:]}</p>")
        elif line:
            body.append(f"<p>{line.replace('**', '')}</p>")
    return "<!doctype html><meta charset=utf-8><title>Feedback</title>\n" + "\n".join(body) + "\n"


def own_peak_rss_mb(status: pathlib.Path = pathlib.Path("/proc/self/status")) -> float:
    """The grader's own peak resident memory in MB: Linux's VmHWM, which starts afresh at exec. (getrusage's
    ru_maxrss does not: it keeps the peak of the process that started the grader, from before the exec.)"""
    import resource

    try:
        for line in status.read_text().splitlines():
            if line.startswith("VmHWM:"):
                return round(int(line.split()[1]) / 1024, 1)
    except OSError:
        pass
    return round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, 1)  # (no /proc: the usual peak)


def write_outputs(records: list[Record], assignment: assignments.Assignment, out: pathlib.Path,
                  options: argparse.Namespace) -> None:
    write_gradebook(records, assignment, out / "grades.csv")
    import resource

    usage = resource.getrusage(resource.RUSAGE_SELF)  # the grader's own process: not its sandboxes or parsers
    peak_mb, cpu = own_peak_rss_mb(), round(usage.ru_utime + usage.ru_stime, 2)
    (out / "grades.json").write_text(json.dumps({"assignment": assignment.name, "isolation": "bubblewrap"
                                                 if options.sandboxed else "none", "grader_peak_rss_mb": peak_mb,
                                                 "grader_cpu_seconds": cpu, "notebooks": records}, indent=1))
    feedback = out / "feedback"
    feedback.mkdir(exist_ok=True)
    for record in records:
        if assignments.STUDENT_ID.fullmatch(record["student"]) and record["status"] != "duplicate":
            suffix = "html" if options.feedback == "html" else "md"
            name = record["student"] if record["student"][0] not in "-." else "_" + record["student"]
            (feedback / f"{name}.{suffix}").write_text(feedback_text(record, assignment, options.feedback == "html"))


# ---------------------------------------------------------------------------------------------------------
# The batch


def cache_key(data_digest: str, task: Record, assignment: assignments.Assignment, salt: str,
              options: argparse.Namespace) -> str:
    parts = [GRADER_VERSION, assignment.digest, salt, task["student"], data_digest, str(options.timeout),
             str(options.memory_mb), str(options.sandboxed)]
    return hashlib.sha256("\0".join(parts).encode()).hexdigest()


def recorded_nonces(path: pathlib.Path) -> dict[str, str]:
    """student -> the nonce of their last grading, from a gradebook's grades.json (for --reproduce)."""
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError):
        return {}
    notebooks = data.get("notebooks") if isinstance(data, dict) else None
    return {r["student"]: r["nonce"] for r in notebooks if isinstance(r, dict) and isinstance(r.get("student"), str)
            and isinstance(r.get("nonce"), str) and re.fullmatch(r"[0-9a-f]{16}", r["nonce"])} \
        if isinstance(notebooks, list) else {}


def load_cache(path: pathlib.Path) -> dict[str, Record]:
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError):
        return {}
    return data if isinstance(data, dict) else {}


def progress(done: int, total: int, started: float, name: str, stream: TextIO) -> None:
    elapsed = time.monotonic() - started
    eta = elapsed / done * (total - done) if done else 0.0
    bar = "#" * (20 * done // max(total, 1))
    print(f"\r[{bar:20}] {done}/{total}  {elapsed:5.0f} s elapsed  ETA {eta:5.0f} s  {name[:40]:40}", end="",
          file=stream, flush=True)
    if done == total:
        print(file=stream)


def student_of(path: pathlib.Path) -> str | None:
    stem = path.name[:-len(".ipynb")] if path.name.endswith(".ipynb") else path.name
    return stem if assignments.STUDENT_ID.fullmatch(stem) else None


class SchedulerUnreachable(Exception):
    pass


TASK_RETRIES = 2  # a grading task that raised (a full disk, a defect) is run again, locally as on Dask


def retried_task(job: Record) -> Record:
    """grading_task, run again up to TASK_RETRIES times when it raised: what Dask's ``retries`` does on a worker."""
    for _ in range(TASK_RETRIES):
        try:
            return grading_task(job)
        except Exception:
            continue
    return grading_task(job)  # the last try: what it raises is the task's error


class LocalEngine:
    """The notebooks graded here, ``jobs`` at a time (threads: each notebook's runs are processes anyway)."""

    def __init__(self, jobs: int) -> None:
        self.pool = ThreadPoolExecutor(max_workers=jobs)

    def submit(self, key: str, job: Record) -> Future[Record]:
        return self.pool.submit(retried_task, job)

    def as_completed(self, futures: list[Any]) -> Any:
        return as_completed(futures)

    def close(self) -> None:
        self.pool.shutdown(wait=True)


class DaskEngine:
    """The notebooks graded on the workers of a Dask scheduler (``--scheduler tcp://HOST:PORT``).

    Each worker gets ``grading_task`` and one notebook's plain job (bytes, variant seeds, nonce, limits: never
    the secret) and builds its own rotlib copy. A task whose worker dies is run again elsewhere by the
    scheduler; ``retries`` covers a task that raised on a worker (its disk, its sandbox)."""

    def __init__(self, address: str) -> None:
        from distributed import Client  # only with --scheduler: local grading does not import dask

        try:
            self.client = Client(address, timeout=30, set_as_default=False)  # type: ignore[no-untyped-call]
        except OSError as error:  # distributed's TimeoutError and refused connections
            raise SchedulerUnreachable(f"could not reach the Dask scheduler {safe_text(address, 80)}: "
                                       f"{type(error).__name__}: {safe_text(str(error), 300)}") from None

    def submit(self, key: str, job: Record) -> Any:
        return self.client.submit(grading_task, job, key=key, pure=False, retries=TASK_RETRIES)

    def as_completed(self, futures: list[Any]) -> Any:
        from distributed import as_completed as dask_completed

        return dask_completed(futures, loop=self.client.loop)  # type: ignore[no-untyped-call]

    def close(self) -> None:
        self.client.close()  # type: ignore[no-untyped-call]


def grade_batch(paths: list[pathlib.Path], assignment: assignments.Assignment, secret: bytes, out: pathlib.Path,
                options: argparse.Namespace) -> list[Record]:
    """Grade ``paths``: the coordinator (this process) alone derives the seeds from the secret, scores, and
    writes the cache; each notebook's runs are one ``grading_task``, here or on Dask workers."""
    salt = assignments.cache_salt(secret)
    cache_file = out / ".grade-cache.json"
    cache = {} if options.force else load_cache(cache_file)
    previous = recorded_nonces(out / "grades.json") if options.reproduce else {}
    records: list[Record | None] = [None] * len(paths)
    pending: dict[Any, int] = {}
    seen: set[str] = set()
    started, done = time.monotonic(), 0
    limits = {"timeout": options.timeout, "memory_mb": options.memory_mb, "sandboxed": options.sandboxed}
    scheduler = getattr(options, "scheduler", None)
    engine: LocalEngine | DaskEngine = DaskEngine(scheduler) if scheduler else LocalEngine(options.jobs)
    try:
        for index, path in enumerate(paths):
            student = student_of(path)
            base: Record = {"student": student or safe_text(path.name, 80), "notebook": safe_text(path.name),
                            "notes": [], "errors": [],
                            "seconds": 0.0, "variant": None, "hidden_variant": None,
                            "isolation": "bubblewrap" if options.sandboxed else "none"}
            if student is None or student in seen:
                base.update(status="bad-name" if student is None else "duplicate",
                            notes=["the file name is not a student id (letters, digits, . _ @ + -)" if student
                                   is None else "another file has the same student id; graded only once"])
                records[index] = score(base, assignment)
                continue
            seen.add(student)
            nonce = previous.get(student) or assignments.new_nonce()
            own, hidden = assignments.variants(assignment, secret, student, nonce)
            task = {"variant": own, "hidden_variant": hidden, "nonce": nonce, "points": assignment.points}
            data, problem = read_submission(path)
            key = cache_key(hashlib.sha256(data).hexdigest(), {**task, "student": student}, assignment, salt,
                            options) if data is not None else ""
            if key and isinstance(cache.get(key), dict):
                records[index] = {**cache[key], "cached": True}
                continue
            job = {"notebook": safe_text(path.name), "student": student, "data": data, "problem": problem,
                   "task": task, "options": limits, "grader": GRADER_VERSION}
            pending[engine.submit(f"rotlib-grade-{index}-{nonce}", job)] = index
        total = len(paths)
        done = total - len(pending)
        for future in engine.as_completed(list(pending)):
            index = pending[future]
            if records[index] is not None:
                continue  # recorded once, by the notebook's place in the batch, whatever the engine reports
            try:
                record = score(future.result(), assignment)
            except Exception as error:  # a defect here (or a worker lost too often) costs one notebook
                record = score({"student": student_of(paths[index]) or safe_text(paths[index].name, 80),
                                "notebook": safe_text(paths[index].name),
                                "status": "sandbox-failure", "notes": [f"grader error: {type(error).__name__}"],
                                "errors": [], "seconds": 0.0, "variant": None, "hidden_variant": None,
                                "isolation": "none"}, assignment)
            records[index] = record
            done += 1
            progress(done, total, started, safe_text(paths[index].name), sys.stderr)
            if record["status"] not in NOT_GRADED and record.get("sha256") and not record.get("timed_out"):
                # a timeout may be the machine's (a loaded host, a neighbour): graded again next time, never cached
                cache[cache_key(record["sha256"], record, assignment, salt, options)] = record
    finally:
        engine.close()
    final = [r for r in records if r is not None]
    cache_file.write_text(json.dumps(cache))
    return final


def print_summary(records: list[Record], stream: TextIO) -> None:
    print(f"{'student':30} {'status':>16} {'score':>11}", file=stream)
    for record in records:
        print(f"{record['student'][:30]:30} {record['status']:>16} {record['score']:>5g}/{record['max_score']:<5g}",
              file=stream)


# ---------------------------------------------------------------------------------------------------------
# Command line

VALUE_OPTIONS = ("--assignment", "--out", "--jobs", "--timeout", "--memory-mb", "--feedback", "--secret-file",
                 "--release", "--scheduler")
SCHEDULER_ADDRESS = re.compile(r"(tcp|tls)://[A-Za-z0-9.\-]+(:\d{1,5})|(tcp|tls)://\[[0-9A-Fa-f:.]+\](:\d{1,5})")
FLAG_OPTIONS = ("--force", "--reproduce", "--no-sandbox", "-h", "--help")


def split_arguments(argv: list[str]) -> tuple[list[str], list[str]]:
    """(options, notebooks): a file name starting with '-' (like '-dash.ipynb') is a notebook, not an option."""
    options: list[str] = []
    notebooks: list[str] = []
    items = iter(argv)
    for item in items:
        if item == "--":
            notebooks += list(items)
        elif item in VALUE_OPTIONS:
            options += [item, next(items, "")]
        elif item.split("=", 1)[0] in VALUE_OPTIONS or item in FLAG_OPTIONS:
            options.append(item)
        elif item.startswith("-") and not item.endswith(".ipynb") and not os.path.lexists(item):
            options.append(item)  # an unknown option: argparse says so
        else:
            notebooks.append(item)
    return options, notebooks


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -I -m rotlib.grade", allow_abbrev=False,
                                description="Grade rotlib exercise notebooks against an assignment, each in a sandbox.")
    p.add_argument("--assignment", required=True, help="the assignment file (TOML or JSON; see rotlib/grading/assignment.py)")
    p.add_argument("--out", required=True, help="folder for grades.csv, grades.json, feedback/ (or released notebooks)")
    p.add_argument("--release", metavar="STUDENTS", help="write one notebook per student id (one id a line) into --out")
    p.add_argument("--secret-file", help=f"file holding the instructor secret (else ${assignments.SECRET_ENV})")
    p.add_argument("--jobs", type=int, default=1, help="notebooks graded at the same time (default 1)")
    p.add_argument("--scheduler", metavar="tcp://HOST:PORT",
                   help="grade on the workers of this Dask scheduler (default: here, --jobs at a time)")
    p.add_argument("--timeout", type=float, default=120, help="seconds each run of a notebook may take (default 120)")
    p.add_argument("--memory-mb", type=int, default=2048,
                   help="memory of each notebook's processes together, in MiB (default 2048)")
    p.add_argument("--feedback", choices=("md", "html"), default="md", help="feedback file format (default md)")
    p.add_argument("--force", action="store_true", help="grade everything again (ignore the cache)")
    p.add_argument("--reproduce", action="store_true",
                   help="grade again with the hidden variants recorded in OUT/grades.json (same nonces), not new ones")
    p.add_argument("--no-sandbox", action="store_true", help="run notebooks without bubblewrap (trusted input only)")
    return p


def main(argv: list[str] | None = None) -> int:
    identity.require_book_rotlib()  # never grade with another (PyPI's) rotlib in this environment
    option_args, notebooks = split_arguments(list(sys.argv[1:] if argv is None else argv))
    p = parser()
    options = p.parse_args(option_args)
    if options.jobs < 1 or options.timeout <= 0 or options.memory_mb < 256:
        p.error("--jobs must be >= 1, --timeout > 0 and --memory-mb >= 256 (a kernel with numpy needs that much)")
    if options.scheduler is not None and not SCHEDULER_ADDRESS.fullmatch(options.scheduler):
        p.error(f"--scheduler must be a Dask scheduler's address, tcp://HOST:PORT or tls://HOST:PORT, "
                f"not {safe_text(options.scheduler, 80)!r}")
    try:
        assignment = assignments.load(options.assignment)
        secret = assignments.load_secret(options.secret_file)
    except (OSError, ValueError) as error:
        p.error(str(error))
    out = pathlib.Path(options.out)
    out.mkdir(parents=True, exist_ok=True)
    if options.release:
        students = [s.strip() for s in pathlib.Path(options.release).read_text().splitlines() if s.strip()]
        try:
            written = assignments.release(assignment, secret, students, out)
        except ValueError as error:
            p.error(str(error))
        print(f"wrote {len(written)} notebooks to {out}")
        return 0
    if not notebooks:
        p.error("no notebooks to grade")
    problem = None if options.no_sandbox else sandbox.bubblewrap_problem()
    options.sandboxed = not options.no_sandbox and problem is None
    if not options.sandboxed and os.geteuid() == 0:
        p.error("refusing to run notebooks without a sandbox as root (" + (problem or "--no-sandbox was given") +
                "): unsandboxed, a notebook would run as root. Fix the sandbox, or grade trusted notebooks with "
                "--no-sandbox as an unprivileged user")
    if not options.sandboxed:
        banner = "!" * 100
        why = problem or "--no-sandbox was given"
        print(f"{banner}\nWARNING: NOTEBOOKS RUN WITHOUT A SANDBOX ({why}).\nThey run as this user, can read and "
              "write your files and use the network; only time, memory and output are limited.\n"
              f"Install bubblewrap (apt-get install bubblewrap) and run as root to sandbox them.\n{banner}",
              file=sys.stderr)
    try:
        records = grade_batch([pathlib.Path(n) for n in notebooks], assignment, secret, out, options)
    except SchedulerUnreachable as error:
        print(error, file=sys.stderr)
        return 2
    write_outputs(records, assignment, out, options)
    print_summary(records, sys.stdout)
    failed = [r for r in records if r["status"] in NOT_GRADED]
    if failed:
        print(f"{len(failed)} of {len(records)} notebooks could not be graded:", file=sys.stderr)
        for record in failed[:20]:  # each with its reason: the instructor's terminal may be all that is kept
            why = "; ".join(str(line) for line in record["notes"][:2] + record["errors"][:2]) or "no reason recorded"
            print(f"  {record['notebook']}: {record['status']}: {safe_text(why, 300)}", file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
