"""rotlib vs scipy.spatial.transform.Rotation at N = 1e6, in one process.

Each operation is timed from input arrays to output arrays on both sides (scipy's Rotation
objects are built inside the timed call, as a user would), best of --repeat runs, the two sides
alternating so that a burst of load elsewhere on the machine affects both.
Prints a table of times and the ratio rotlib/scipy (< 1 means rotlib is faster) and the geometric
mean of the ratios. Targets (issue 2): geometric mean < 1, no ratio above 1.5.

    .venv/bin/python bench/bench_rotlib.py [--n 1000000] [--repeat 7] [--markdown docs/benchmarks.md]
"""

import argparse
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np
import scipy
from scipy.spatial.transform import Rotation

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
import rotlib  # noqa: E402

SEQ = "ZYX"
# CPU time of this process: on a shared machine other processes' load does not count (wall-clock
# time with --wall). Both libraries run single-threaded here.
CLOCK = time.process_time


def inputs(n, seed=0):
    rng = np.random.default_rng(seed)
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    p = rng.normal(size=(n, 4))
    p /= np.linalg.norm(p, axis=1, keepdims=True)
    axis = rng.normal(size=(n, 3))
    axis /= np.linalg.norm(axis, axis=1, keepdims=True)
    angle = rng.uniform(0.0, np.pi, n)
    return {
        "angles": rng.uniform(-np.pi / 2, np.pi / 2, (n, 3)),
        "R": rotlib.quat_to_matrix(q),
        "q": q,
        "p": p,
        "v": rng.normal(size=(n, 3)),
        "axis": axis,
        "angle": angle,
        "rotvec": axis * angle[:, None],
    }


def operations(d):
    """name -> (rotlib call, scipy call), each a zero-argument function."""
    def quat(x):
        return Rotation.from_quat(x, scalar_first=True)

    return {
        "euler_to_matrix": (
            lambda: rotlib.euler_to_matrix(d["angles"], SEQ),
            lambda: Rotation.from_euler(SEQ, d["angles"]).as_matrix(),
        ),
        "matrix_to_euler": (
            lambda: rotlib.matrix_to_euler(d["R"], SEQ),
            lambda: Rotation.from_matrix(d["R"]).as_euler(SEQ),
        ),
        "quat_to_matrix": (
            lambda: rotlib.quat_to_matrix(d["q"]),
            lambda: quat(d["q"]).as_matrix(),
        ),
        "matrix_to_quat": (
            lambda: rotlib.matrix_to_quat(d["R"]),
            lambda: Rotation.from_matrix(d["R"]).as_quat(scalar_first=True),
        ),
        "quat_mul": (
            lambda: rotlib.quat_mul(d["p"], d["q"]),
            lambda: (quat(d["p"]) * quat(d["q"])).as_quat(scalar_first=True),
        ),
        "quat_rotate": (
            lambda: rotlib.quat_rotate(d["q"], d["v"]),
            lambda: quat(d["q"]).apply(d["v"]),
        ),
        "axis_angle_to_matrix": (
            lambda: rotlib.axis_angle_to_matrix(d["axis"], d["angle"]),
            lambda: Rotation.from_rotvec(d["rotvec"]).as_matrix(),
        ),
    }


def best_times(ours, theirs, repeat):
    """Best-of-``repeat`` times of both calls, alternated so that a load spike hits both sides."""
    ours(), theirs()  # warm-up (page faults, caches)
    times = {ours: [], theirs: []}
    for _ in range(repeat):
        for fn in (ours, theirs):
            start = CLOCK()
            fn()
            times[fn].append(CLOCK() - start)
    return min(times[ours]), min(times[theirs])


def check_same(name, ours, theirs):
    """The two sides must compute the same thing, or the timing compares nothing."""
    ours, theirs = np.asarray(ours), np.asarray(theirs)
    if name == "matrix_to_quat":  # scipy's sign rule differs; compare up to sign
        theirs = np.where(np.sum(ours * theirs, axis=-1, keepdims=True) < 0, -theirs, theirs)
    if name == "quat_mul":
        theirs = np.where(np.sum(ours * theirs, axis=-1, keepdims=True) < 0, -theirs, theirs)
    if not np.allclose(ours, theirs, atol=1e-9):
        raise SystemExit(f"{name}: rotlib and scipy disagree (max diff {np.abs(ours - theirs).max():.3g})")


def write_section(path, name, text):
    """Replace the section of ``path`` between ``<!-- begin NAME -->`` and ``<!-- end NAME -->`` (or append it).

    The other benchmarks (bench_poses.py, bench_fitting.py) keep their tables in docs/benchmarks.md this way;
    main() below keeps every such section when it rewrites the top of the file."""
    begin, end = f"<!-- begin {name} -->", f"<!-- end {name} -->"
    old = path.read_text() if path.exists() else ""
    section = f"{begin}\n{text.strip()}\n{end}\n"
    if begin in old and end in old:
        head, rest = old.split(begin, 1)
        new = head + section + rest.split(end, 1)[1].lstrip("\n")
    else:
        new = old.rstrip("\n") + ("\n\n" if old else "") + section
    path.write_text(new)


def machine():
    cpu = platform.processor() or "unknown CPU"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    load = ", ".join(f"{x:.2f}" for x in os.getloadavg())
    return (
        f"{os.cpu_count()} CPUs (nproc), {cpu}; Python {platform.python_version()}, "
        f"numpy {np.__version__}, scipy {scipy.__version__}; load average at the start {load}"
    )


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=1_000_000)
    parser.add_argument("--repeat", type=int, default=7)
    parser.add_argument("--markdown", type=Path, help="also write the table to this Markdown file")
    parser.add_argument("--wall", action="store_true", help="time wall-clock (perf_counter), not CPU time")
    args = parser.parse_args()
    global CLOCK
    if args.wall:
        CLOCK = time.perf_counter
    clock_name = "wall-clock time" if args.wall else "CPU time of the process (time.process_time)"

    data = inputs(args.n)
    rows = []
    for name, (ours, theirs) in operations(data).items():
        check_same(name, ours(), theirs())
        t_ours, t_theirs = best_times(ours, theirs, args.repeat)
        rows.append((name, t_ours, t_theirs, t_ours / t_theirs))
    geomean = float(np.exp(np.mean(np.log([r[3] for r in rows]))))
    worst = max(rows, key=lambda r: r[3])

    lines = [
        f"| operation (N = {args.n:.0e}) | rotlib [ms] | scipy [ms] | rotlib/scipy |",
        "|---|---:|---:|---:|",
    ]
    lines += [f"| `{name}` | {a * 1e3:.1f} | {b * 1e3:.1f} | {r:.2f} |" for name, a, b, r in rows]
    lines.append(f"| **geometric mean** | | | **{geomean:.2f}** |")
    verdict = (
        f"geometric mean {geomean:.2f} (target < 1), slowest ratio {worst[3]:.2f} "
        f"for {worst[0]} (target <= 1.5): {'met' if geomean < 1 and worst[3] <= 1.5 else 'NOT met'}"
    )
    table = "\n".join(lines)
    print(f"Machine: {machine()}\n{clock_name}, best of {args.repeat} runs, one process.\n\n{table}\n\n{verdict}")
    if args.markdown:
        args.markdown.parent.mkdir(parents=True, exist_ok=True)
        old = args.markdown.read_text() if args.markdown.exists() else ""
        # sections that other benchmarks (bench_poses.py) wrote between <!-- begin ... --> markers stay
        kept = "\n" + old[old.index("<!-- begin "):] if "<!-- begin " in old else ""
        args.markdown.write_text(
            "# rotlib benchmark\n\n"
            "`bench/bench_rotlib.py`: rotlib against `scipy.spatial.transform.Rotation`, the same inputs, "
            "one process, each call timed from input arrays to output arrays (scipy's `Rotation` objects "
            f"are built inside the timed call), {clock_name}, best of {args.repeat} alternating runs. "
            f"Euler sequence `{SEQ}`. "
            "A ratio below 1 means rotlib is faster.\n\n"
            f"Machine: {machine()}.\n\n{table}\n\n{verdict}.\n\n"
            "How: pure numpy, no loop over entries. Each formula is written out component by component "
            "(the quaternion product as its 16 bilinear terms, quaternion -> matrix as a quadratic form, "
            "Euler angles in closed form after relabelling the axes) and evaluated over blocks of 8192 "
            "entries (`rotlib._validate.blockwise`), so that the temporaries stay in the CPU cache; over "
            "a whole 1e6 batch every strided load and store would go to main memory. Of the time of "
            "`quat_to_matrix` and `axis_angle_to_matrix`, ~13 ms are the first-touch page faults of "
            "the 72 MB result, which scipy pays too. scipy's times include "
            "its own input checks, rotlib's include its checks (finite, shapes, non-zero norms, "
            "rotation within tolerance for matrix input).\n\n"
            "Reproduce: `.venv/bin/python bench/bench_rotlib.py --markdown docs/benchmarks.md` "
            "(`--wall` for wall-clock time; `make bench` prints the table only).\n" + kept
        )


if __name__ == "__main__":
    main()
