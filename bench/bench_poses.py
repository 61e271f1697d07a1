"""rotlib's pose, rotation-vector and angular-velocity functions vs scipy at N = 1e6, in one process.

The same method as bench_rotlib.py (CPU time, best of --repeat alternating runs, both sides from input
arrays to output arrays, results checked equal before timing). scipy's equivalents:
``Rotation.from_rotvec / as_rotvec`` for the rotation vectors and quaternion exp/log,
``RigidTransform`` for the poses, and ``Rotation.from_rotvec(w dt) * r`` step by step for
integrate_angular_velocity (N bodies, 2 steps each). Target (issue 11): no ratio above 1.5.

    .venv/bin/python bench/bench_poses.py [--n 1000000] [--repeat 5] [--markdown docs/benchmarks.md]

With --markdown the table replaces this benchmark's section of the file (between the markers
``<!-- begin bench_poses -->`` and ``<!-- end bench_poses -->``), or is appended if there is none.
"""

import argparse
import sys
import time
from pathlib import Path

import numpy as np
from scipy.spatial.transform import RigidTransform, Rotation

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
sys.path.insert(0, str(Path(__file__).resolve().parent))
import bench_rotlib  # noqa: E402
import rotlib  # noqa: E402

STEPS = 2  # integration steps per body in the integrate_angular_velocity benchmark


def inputs(n, seed=1):
    rng = np.random.default_rng(seed)
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    q[q[:, 0] < 0] *= -1  # w >= 0: the principal log of q is then half the rotation vector
    axis = rng.normal(size=(n, 3))
    axis /= np.linalg.norm(axis, axis=1, keepdims=True)
    rotvec = axis * rng.uniform(0.0, np.pi, n)[:, None]
    R = rotlib.quat_to_matrix(q)
    t = rng.normal(size=(n, 3))
    T = rotlib.pose_matrix(R, t)
    T2 = rotlib.pose_matrix(rotlib.quat_to_matrix(rng.normal(size=(n, 4))), rng.normal(size=(n, 3)))
    return {
        "q": q,
        "R": R,
        "t": t,
        "T": T,
        "T2": T2,
        "p": rng.normal(size=(n, 3)),
        "rotvec": rotvec,
        "pure": np.concatenate([np.zeros((n, 1)), rotvec / 2], axis=1),
        "omega": rng.normal(size=(n, STEPS, 3)),
        "dt": 0.01,
    }


def scipy_integrate(q0, omega, dt):
    """What a scipy user writes: compose each body's step rotation, step by step."""
    out = np.empty(omega.shape[:-2] + (omega.shape[-2] + 1, 4))
    current = Rotation.from_quat(q0, scalar_first=True)
    out[:, 0] = current.as_quat(scalar_first=True)
    for k in range(omega.shape[-2]):
        current = Rotation.from_rotvec(omega[:, k] * dt) * current
        out[:, k + 1] = current.as_quat(scalar_first=True)
    return out


def operations(d):
    """name -> (rotlib call, scipy call, compare up to sign of quaternions)."""
    def rigid(T):
        return RigidTransform.from_matrix(T)

    return {
        "rotvec_to_matrix": (lambda: rotlib.rotvec_to_matrix(d["rotvec"]),
                             lambda: Rotation.from_rotvec(d["rotvec"]).as_matrix(), False),
        "rotvec_to_quat": (lambda: rotlib.rotvec_to_quat(d["rotvec"]),
                           lambda: Rotation.from_rotvec(d["rotvec"]).as_quat(scalar_first=True), False),
        "matrix_to_rotvec": (lambda: rotlib.matrix_to_rotvec(d["R"]),
                             lambda: Rotation.from_matrix(d["R"]).as_rotvec(), False),
        "quat_to_rotvec": (lambda: rotlib.quat_to_rotvec(d["q"]),
                           lambda: Rotation.from_quat(d["q"], scalar_first=True).as_rotvec(), False),
        "quat_exp (of [0, v/2])": (lambda: rotlib.quat_exp(d["pure"]),
                                   lambda: Rotation.from_rotvec(d["rotvec"]).as_quat(scalar_first=True), False),
        "quat_log (x2 = rotvec)": (lambda: 2 * rotlib.quat_log(d["q"])[:, 1:],
                                   lambda: Rotation.from_quat(d["q"], scalar_first=True).as_rotvec(), False),
        "pose_matrix": (lambda: rotlib.pose_matrix(d["R"], d["t"]),
                        lambda: RigidTransform.from_components(d["t"], Rotation.from_matrix(d["R"])).as_matrix(),
                        False),
        "pose_inv": (lambda: rotlib.pose_inv(d["T"]), lambda: rigid(d["T"]).inv().as_matrix(), False),
        "pose_compose": (lambda: rotlib.pose_compose(d["T"], d["T2"]),
                         lambda: (rigid(d["T"]) * rigid(d["T2"])).as_matrix(), False),
        "transform_points": (lambda: rotlib.transform_points(d["T"], d["p"]),
                             lambda: rigid(d["T"]).apply(d["p"]), False),
        f"integrate_angular_velocity ({STEPS} steps)": (
            lambda: rotlib.integrate_angular_velocity(d["q"], d["omega"], d["dt"]),
            lambda: scipy_integrate(d["q"], d["omega"], d["dt"]), True),
    }


def check_same(name, ours, theirs, up_to_sign):
    ours, theirs = np.asarray(ours), np.asarray(theirs)
    if up_to_sign:
        theirs = np.where(np.sum(ours * theirs, axis=-1, keepdims=True) < 0, -theirs, theirs)
    if not np.allclose(ours, theirs, atol=1e-9):
        raise SystemExit(f"{name}: rotlib and scipy disagree (max diff {np.abs(ours - theirs).max():.3g})")


def write_section(path, text):
    """Replace this benchmark's marked section of ``path`` (or append it), keeping the rest of the file."""
    bench_rotlib.write_section(path, "bench_poses", text)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=1_000_000)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--markdown", type=Path, help="also write the table into this Markdown file")
    args = parser.parse_args()

    data = inputs(args.n)
    rows = []
    for name, (ours, theirs, up_to_sign) in operations(data).items():
        check_same(name, ours(), theirs(), up_to_sign)
        t_ours, t_theirs = bench_rotlib.best_times(ours, theirs, args.repeat)
        rows.append((name, t_ours, t_theirs, t_ours / t_theirs))
    worst = max(rows, key=lambda r: r[3])
    lines = [f"| operation (N = {args.n:.0e}) | rotlib [ms] | scipy [ms] | rotlib/scipy |", "|---|---:|---:|---:|"]
    lines += [f"| `{name}` | {a * 1e3:.1f} | {b * 1e3:.1f} | {r:.2f} |" for name, a, b, r in rows]
    verdict = (f"slowest ratio {worst[3]:.2f} for {worst[0]} (target <= 1.5): "
               f"{'met' if worst[3] <= 1.5 else 'NOT met'}")
    table = "\n".join(lines)
    machine = bench_rotlib.machine()
    clock = "CPU time of the process (time.process_time)"
    print(f"Machine: {machine}\n{clock}, best of {args.repeat} runs, one process.\n\n{table}\n\n{verdict}")
    if args.markdown:
        write_section(args.markdown, (
            "## Poses, rotation vectors and angular velocity\n\n"
            "`bench/bench_poses.py`: the functions of the chapters on poses and angular velocity against "
            "scipy's equivalents (`Rotation.from_rotvec` / `as_rotvec`, `RigidTransform`, and for "
            f"`integrate_angular_velocity` N bodies integrated {STEPS} steps each with "
            "`Rotation.from_rotvec(w dt) * r`), the same inputs, one process, "
            f"{clock}, best of {args.repeat} alternating runs; results checked equal before timing. "
            "A ratio below 1 means rotlib is faster. rotlib's times include its input checks (a pose's "
            "bottom row and rotation block are validated on every call); scipy's `RigidTransform.from_matrix` "
            "re-orthonormalizes the rotation block, which is most of its time. "
            "`rotvec_to_matrix` is the one above 1: it builds the matrix as the quaternion quadratic form divided by "
            "|q|^2 (R^T R = I within ~3 eps); the direct Rodrigues sum with sin(θ)/θ and (1 - cos θ)/θ^2 was 1.06x "
            "scipy but ~15 eps off orthogonal near π, so accuracy won.\n\n"
            f"Machine: {machine}.\n\n{table}\n\n{verdict}.\n\n"
            "Reproduce: `.venv/bin/python bench/bench_poses.py --markdown docs/benchmarks.md` "
            "(`make bench` prints the table only)."
        ))


if __name__ == "__main__":
    bench_rotlib.CLOCK = time.process_time
    main()
