"""Build time of the book: a clean build (dependencies installed, no caches) and a rebuild after editing
one chapter, on a throw-away copy of the project (the work tree is never touched).

Clean = `tools/build_book.py` into an empty output dir (every chapter executed, math rendered, notebooks,
zip and wheel made). Rebuilds: after a prose edit of one chapter (Sphinx re-reads it, jupyter-cache reuses
its outputs) and after a code edit (that chapter is executed again). Targets on this 2-core machine:
clean <= 90 s, one-chapter rebuild <= 15 s. Beside the clean build, in the same run, the reference: a clean build
read by one Sphinx job (ROTLIB_BOOK_JOBS=1, as before tools/jupyter_book_jobs.py), with the ratio of the two
times; the two builds must write the same files, byte for byte.

Usage: python bench/bench_build.py [--chapter STEM] [--write docs/site_benchmarks.md]
"""
from __future__ import annotations

import argparse
import os
import platform
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT / "tools"))
import build_book  # noqa: E402
from conftest import copy_project  # noqa: E402

TARGETS = {"clean": 90.0, "rebuild": 15.0}


def chromium_version() -> str:
    try:
        return subprocess.run(["/usr/bin/chromium", "--version"], capture_output=True, text=True,
                              timeout=30).stdout.strip() or "chromium ?"
    except (OSError, subprocess.SubprocessError):
        return "no chromium"


def machine_line() -> str:
    load = ", ".join(f"{x:.1f}" for x in os.getloadavg())
    return (f"Machine: {platform.machine()}, {build_book.cores()} cores, Python {platform.python_version()}, "
            f"load average at the end {load} (other jobs share the cores).")


def update_section(path: Path, heading: str, body: str) -> None:
    """Replace (or append) the `## heading` section of a Markdown report."""
    text = path.read_text() if path.is_file() else "# Site benchmarks\n\nWritten by bench/bench_build.py and bench/bench_pages.py.\n"
    section = f"## {heading}\n\n{body.strip()}\n"
    pattern = re.compile(rf"^## {re.escape(heading)}\n.*?(?=^## |\Z)", re.S | re.M)
    text = pattern.sub(lambda _: section + "\n", text) if pattern.search(text) else text.rstrip() + "\n\n" + section
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text.rstrip() + "\n")


def timed_build(project: Path, jobs: int | None = None) -> float:
    env = {**os.environ, **({"ROTLIB_BOOK_JOBS": str(jobs)} if jobs else {})}
    start = time.perf_counter()
    result = subprocess.run([sys.executable, "tools/build_book.py"], cwd=project, capture_output=True, text=True,
                            env=env)
    elapsed = time.perf_counter() - start
    if result.returncode != 0:
        raise SystemExit(f"build failed in {project}:\n{(result.stdout + result.stderr)[-4000:]}")
    return elapsed


def edit(chapter: Path, code: bool) -> None:
    text = chapter.read_text()
    if code:
        text += "\n```{code-cell} python\nbenchmark_edit = 1\n```\n"
    else:
        text += "\nA sentence added by the build benchmark.\n"
    chapter.write_text(text)


def files_differing(site: Path, other: Path) -> list[str]:
    names = {p.relative_to(site) for p in site.rglob("*") if p.is_file()}
    names |= {p.relative_to(other) for p in other.rglob("*") if p.is_file()}
    return sorted(str(n) for n in names if not (site / n).is_file() or not (other / n).is_file()
                  or (site / n).read_bytes() != (other / n).read_bytes())


def run(stem: str) -> list[tuple[str, float, float | None]]:
    with tempfile.TemporaryDirectory(prefix="rotations-bench-") as tmp:
        serial = copy_project(Path(tmp) / "serial")
        one_job = timed_build(serial, jobs=1)
        project = copy_project(Path(tmp) / "book")
        chapter = project / "chapters" / f"{stem}.md"
        clean = timed_build(project)
        differing = files_differing(serial / "_build" / "html", project / "_build" / "html")
        if differing:
            raise SystemExit(f"the parallel build wrote other files than the serial one: {differing[:10]}")
        rows = [("clean build, one Sphinx job (the reference)", one_job, None),
                (f"clean build (empty caches), {build_book.jobs()} jobs: "
                 f"{clean / one_job:.2f} of the reference, the same files", clean, TARGETS["clean"])]
        rows.append(("no-op rebuild (nothing changed)", timed_build(project), None))
        edit(chapter, code=False)
        rows.append((f"rebuild after a prose edit of {stem}", timed_build(project), TARGETS["rebuild"]))
        edit(chapter, code=True)
        rows.append((f"rebuild after a code edit of {stem} (re-executes it)", timed_build(project), TARGETS["rebuild"]))
    return rows


def table(rows) -> str:
    lines = ["| build | seconds | target |", "|---|---:|---:|"]
    for name, seconds, target in rows:
        verdict = "" if target is None else f"<= {target:.0f} s ({'met' if seconds <= target else 'MISSED'})"
        lines.append(f"| {name} | {seconds:.1f} | {verdict} |")
    lines += ["", "Each build runs tools/build_book.py (Jupyter Book + notebooks, zip and wheel) on a copy of the "
              f"project. {machine_line()}"]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--chapter", default="quaternions")
    parser.add_argument("--write", type=Path, default=ROOT / "docs" / "site_benchmarks.md")
    args = parser.parse_args(argv)
    rows = run(args.chapter)
    text = table(rows)
    print(text)
    if args.write:
        update_section(args.write, "Build time", text)
    return 0 if all(target is None or seconds <= target for _, seconds, target in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
