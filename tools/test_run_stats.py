"""Write the numbers of the last whole `make test` run into the README (between its test-run markers).

`make test` leaves _build/test-run.json (tests/conftest.py writes it at the end of every run); this script
refuses a record that is not of the whole suite or that did not pass, so the README only ever quotes a real,
green, whole run. Usage: python tools/test_run_stats.py [--check]   (--check: exit 1 if the README differs)
"""
from __future__ import annotations

import json
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RECORD = ROOT / "_build" / "test-run.json"
README = ROOT / "README.md"
BLOCK = re.compile(r"(<!-- test-run -->)(.*?)(<!-- /test-run -->)", re.S)


def sentence(record: dict) -> str:
    counts = record["counts"]
    minutes, seconds = divmod(round(record["seconds"]), 60)
    skipped = f", {counts['skipped']} skipped" if counts.get("skipped") else ""
    workers = f"{record['workers']} pytest-xdist workers" if record["workers"] else "one process"
    cpu = record.get("timeline", {}).get("cpu")  # (records of runs before tests/run_timeline.py measured it: none)
    busy = (f"; the cores were busy {cpu['busy_percent']:.0f} % of the time"
            if cpu and cpu.get("busy_percent") else "")
    return (f"{counts['passed']} tests passed{skipped} in {minutes} min {seconds:02d} s on {record['cpus']} cores "
            f"({workers}; last measured {record['date']}, load average {record['load_average_at_end'][0]:g} at the "
            f"end{busy})")


def main(argv: list[str]) -> int:
    if not RECORD.is_file():
        print(f"no {RECORD.relative_to(ROOT)}: run `make test` first", file=sys.stderr)
        return 1
    record = json.loads(RECORD.read_text())
    if not record.get("whole_suite") or record.get("exit_status") != 0 or record["counts"].get("failed"):
        print(f"{RECORD.relative_to(ROOT)} is not a green run of the whole suite: {record}", file=sys.stderr)
        return 1
    text = README.read_text(encoding="utf-8")
    if not BLOCK.search(text):
        print("README.md has no <!-- test-run --> ... <!-- /test-run --> block", file=sys.stderr)
        return 1
    updated = BLOCK.sub(lambda m: m.group(1) + sentence(record) + m.group(3), text, count=1)
    if "--check" in argv:
        return 0 if updated == text else 1
    README.write_text(updated, encoding="utf-8")
    print(sentence(record))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
