"""Averaging, fitting and sampling: rotlib against scipy.spatial.transform in one process.

Batched functions at N = 1e6 (nearest_rotation of noisy matrices, random_rotations, squad evaluated at
N parameters), the reductions at N = 1e5 inputs (rotation_mean of quaternions and of matrices,
align_vectors of weighted vector pairs). Each call is timed from input arrays to output arrays (scipy's
Rotation / RotationSpline objects are built inside the timed call, as a user would), best of --repeat
alternating runs, CPU time of the process. Prints times and the ratio rotlib/scipy; target: no ratio
above 1.5. squad and scipy's RotationSpline are different smooth curves through the same keys (both
pass through the keys with continuous angular velocity); the other pairs compute the same result,
which is checked before timing.

    .venv/bin/python bench/bench_fitting.py [--n 1000000] [--n-reduce 100000] [--repeat 5] [--markdown docs/benchmarks.md]
"""

import argparse
import sys
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation, RotationSpline

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
sys.path.insert(0, str(Path(__file__).resolve().parent))
import rotlib  # noqa: E402
from bench_rotlib import best_times, machine, write_section  # noqa: E402

KEYS = 10


def inputs(n, n_reduce, seed=0):
    rng = np.random.default_rng(seed)
    R = rotlib.quat_to_matrix(rotlib.random_rotations(n, rng))
    centre = rotlib.random_rotations(1, rng)[0]
    q_cluster = rotlib.quat_mul(centre, rotlib.axis_angle_to_quat(rng.normal(size=(n_reduce, 3)),
                                                                 rng.uniform(0, 1.0, n_reduce)))
    b = rng.normal(size=(n_reduce, 3))
    return {
        "noisy": R + 0.05 * rng.normal(size=R.shape),  # det > 0 (scipy's from_matrix rejects det < 0)
        "keys": rotlib.random_rotations(KEYS, rng),
        "t": np.sort(rng.uniform(0, KEYS - 1, n)),
        "q_cluster": q_cluster,
        "R_cluster": rotlib.quat_to_matrix(q_cluster),
        "weights": rng.uniform(0.1, 1.0, n_reduce),
        "a": b @ rotlib.quat_to_matrix(centre).T + 0.01 * rng.normal(size=b.shape),
        "b": b,
    }


def operations(d, n):
    """name -> (rotlib call, scipy call, how to compare the results or None)."""
    seed = 42
    times = np.arange(KEYS, dtype=float)

    def up_to_sign(ours, theirs):
        return np.max(rotlib.quat_distance(ours, theirs))

    def matrices(ours, theirs):
        return np.abs(ours - theirs).max()

    return {
        "nearest_rotation": (
            lambda: rotlib.nearest_rotation(d["noisy"]),
            lambda: Rotation.from_matrix(d["noisy"]).as_matrix(),
            matrices,
        ),
        "random_rotations": (
            lambda: rotlib.random_rotations(n, np.random.default_rng(seed)),
            lambda: Rotation.random(n, rng=np.random.default_rng(seed)).as_quat(scalar_first=True),
            None,  # the same distribution, not the same draws
        ),
        "squad (RotationSpline)": (
            lambda: rotlib.squad(d["keys"], d["t"]),
            lambda: RotationSpline(times, Rotation.from_quat(d["keys"], scalar_first=True))(d["t"]).as_quat(
                scalar_first=True),
            None,  # two different smooth curves through the same keys
        ),
        "rotation_mean (quaternions)": (
            lambda: rotlib.rotation_mean(d["q_cluster"], d["weights"]),
            lambda: Rotation.from_quat(d["q_cluster"], scalar_first=True).mean(d["weights"]).as_quat(
                scalar_first=True),
            up_to_sign,
        ),
        "rotation_mean (matrices)": (
            lambda: rotlib.rotation_mean(d["R_cluster"], d["weights"]),
            lambda: Rotation.from_matrix(d["R_cluster"]).mean(d["weights"]).as_matrix(),
            matrices,
        ),
        "align_vectors": (
            lambda: rotlib.align_vectors(d["a"], d["b"], d["weights"])[0],
            lambda: Rotation.align_vectors(d["a"], d["b"], d["weights"])[0].as_matrix(),
            matrices,
        ),
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=1_000_000)
    parser.add_argument("--n-reduce", type=int, default=100_000)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--markdown", type=Path, help="also write the table into this Markdown file (own section)")
    args = parser.parse_args()

    data = inputs(args.n, args.n_reduce)
    sizes = {"nearest_rotation": args.n, "random_rotations": args.n, "squad (RotationSpline)": args.n}
    rows = []
    for name, (ours, theirs, compare) in operations(data, args.n).items():
        if compare is not None:
            difference = compare(ours(), theirs())
            if not difference < 1e-9:
                raise SystemExit(f"{name}: rotlib and scipy disagree (max difference {difference:.3g})")
        t_ours, t_theirs = best_times(ours, theirs, args.repeat)
        rows.append((name, sizes.get(name, args.n_reduce), t_ours, t_theirs, t_ours / t_theirs))
    worst = max(rows, key=lambda r: r[4])
    lines = ["| operation | N | rotlib [ms] | scipy [ms] | rotlib/scipy |", "|---|---:|---:|---:|---:|"]
    lines += [f"| `{name}` | {n:.0e} | {a * 1e3:.1f} | {b * 1e3:.1f} | {r:.2f} |" for name, n, a, b, r in rows]
    verdict = (f"slowest ratio {worst[4]:.2f} for {worst[0]} (target <= 1.5): "
               f"{'met' if worst[4] <= 1.5 else 'NOT met'}")
    table = "\n".join(lines)
    print(f"Machine: {machine()}\nCPU time of the process, best of {args.repeat} runs, one process.\n\n"
          f"{table}\n\n{verdict}")
    if args.markdown:
        write_section(args.markdown, "bench_fitting", (
            "## Averaging, fitting and sampling\n\n"
            "`bench/bench_fitting.py`: the functions of chapters/averaging.md against their scipy equivalents "
            "(`Rotation.from_matrix` for a noisy matrix, `Rotation.random`, `RotationSpline`, `Rotation.mean`, "
            "`Rotation.align_vectors`), the same inputs, one process, CPU time of the process, best of "
            f"{args.repeat} alternating runs; scipy's objects are built inside the timed call. Results are "
            "compared before timing (within 1e-9; random_rotations and squad vs RotationSpline only in "
            "distribution / kind: different draws, different curves). A ratio below 1 means rotlib is faster.\n\n"
            f"Machine: {machine()}.\n\n{table}\n\n{verdict}.\n\n"
            "How: `nearest_rotation`, the matrix mean and `align_vectors` all maximize tr(R^T B); rotlib "
            "solves that as the top eigenvector of Davenport's symmetric 4x4 matrix K(B) (numpy's batched "
            "`eigh`, block by block), not with a 3x3 SVD plus the det = -1 fix, and needs no special case for "
            "det < 0. `squad` computes the per-segment arcs once and evaluates the three slerps in one "
            "blockwise kernel.\n\n"
            "Reproduce: `.venv/bin/python bench/bench_fitting.py --markdown docs/benchmarks.md` "
            "(`make bench` prints the table only).\n"))


if __name__ == "__main__":
    main()
