"""Bad input raises TypeError or ValueError whose message names the function, the argument, what was
given and what was expected; never a silent NaN or a raw numpy IndexError / broadcast error."""

import numpy as np
import pytest

import rotlib

H = np.sqrt(0.5)
GOOD = {
    "angle": 0.3,
    "vector": [1.0, 2.0, 3.0],
    "axis": [0.0, 0.0, 1.0],
    "quaternion": [H, 0.0, 0.0, H],
    "rotation": np.eye(3),
    "seq": "ZYX",
    "angles": [0.1, 0.2, 0.3],
    "complex": 1.0 + 2.0j,
    "tol": 1e-9,
}

# function -> [(parameter name, kind)]
SIGNATURES = {
    "rot_x": [("theta", "angle")],
    "rot_y": [("theta", "angle")],
    "rot_z": [("theta", "angle")],
    "skew": [("v", "vector")],
    "euler_to_matrix": [("angles", "angles"), ("seq", "seq")],
    "matrix_to_euler": [("R", "rotation"), ("seq", "seq")],
    "quat_mul": [("p", "quaternion"), ("q", "quaternion")],
    "quat_conj": [("q", "quaternion")],
    "quat_inv": [("q", "quaternion")],
    "quat_norm": [("q", "quaternion")],
    "quat_normalize": [("q", "quaternion")],
    "quat_left_matrix": [("p", "quaternion")],
    "quat_right_matrix": [("q", "quaternion")],
    "quat_rotate": [("q", "quaternion"), ("v", "vector")],
    "quat_to_matrix": [("q", "quaternion")],
    "matrix_to_quat": [("R", "rotation")],
    "slerp": [("q0", "quaternion"), ("q1", "quaternion"), ("t", "angle")],
    "quat_distance": [("q1", "quaternion"), ("q2", "quaternion")],
    "axis_angle_to_quat": [("axis", "axis"), ("angle", "angle")],
    "quat_to_axis_angle": [("q", "quaternion")],
    "axis_angle_to_matrix": [("axis", "axis"), ("angle", "angle")],
    "matrix_to_axis_angle": [("R", "rotation")],
    "rodrigues": [("v", "vector"), ("axis", "axis"), ("angle", "angle")],
    "complex_rotate": [("z", "complex"), ("theta", "angle")],
    "is_rotation_matrix": [("R", "matrix"), ("tol", "tol")],
    "rotation_angle": [("R", "rotation")],
    "geodesic_distance": [("R1", "rotation"), ("R2", "rotation")],
    "rotvec_to_matrix": [("v", "vector")],
    "rotvec_to_quat": [("v", "vector")],
    "quat_to_rotvec": [("q", "quaternion")],
    "matrix_to_rotvec": [("R", "rotation")],
    "quat_exp": [("q", "quaternion")],
    "quat_log": [("q", "quaternion")],
    "pose_matrix": [("R", "rotation"), ("t", "vector")],
    "pose_inv": [("T", "pose")],
    "pose_compose": [("T1", "pose"), ("T2", "pose")],
    "transform_points": [("T", "pose"), ("p", "vector")],
    "integrate_angular_velocity": [("q0", "orientation"), ("omega", "rates"), ("dt", "dt")],
}
GOOD["matrix"] = np.eye(3)
GOOD["pose"] = np.eye(4)
GOOD["orientation"] = [1.0, 0.0, 0.0, 0.0]
GOOD["rates"] = [[0.0, 0.0, 1.0], [0.0, 1.0, 0.0]]
GOOD["dt"] = 0.01
# functions that divide by |q|: a zero quaternion is an error there, not in the plain algebra
NEEDS_NONZERO = {"quat_inv", "quat_normalize", "quat_rotate", "quat_to_matrix", "slerp", "quat_distance",
                 "quat_to_axis_angle", "quat_to_rotvec", "quat_log"}

REFLECTION = np.diag([1.0, 1.0, -1.0])
SHEARED = [[1.0, 0.2, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]

# (label, value, exception, fragments of the message besides the function and parameter names)
COMMON = [
    ("string", "abc", TypeError, ["'abc'", "real numbers"]),
    ("None", None, TypeError, ["None"]),
    ("dict", {"a": 1}, TypeError, ["dict"]),
    ("nan", np.nan, ValueError, ["finite", "nan"]),
    ("inf", np.inf, ValueError, ["finite", "inf"]),
    ("ragged", [[1.0, 2.0], [3.0]], ValueError, ["[[1.0, 2.0], [3.0]]"]),
    ("complex", 1j, TypeError, ["complex"]),
]
BY_KIND = {
    "angle": [],  # any shape is a batch of angles
    "tol": [],
    "vector": [("shape (2,)", [1.0, 2.0], ValueError, ["(..., 3)", "(2,)"]),
               ("shape (3, 4)", np.ones((3, 4)), ValueError, ["(..., 3)", "(3, 4)"]),
               ("nan entry", [1.0, np.nan, 0.0], ValueError, ["finite", "nan", "(1,)"])],
    "axis": [("shape (4,)", [1.0, 2.0, 3.0, 4.0], ValueError, ["(..., 3)", "(4,)"]),
             ("zero axis", [0.0, 0.0, 0.0], ValueError, ["non-zero", "squared norm 0"])],
    "quaternion": [("shape (3,)", [1.0, 0.0, 0.0], ValueError, ["(..., 4)", "(3,)"]),
                   ("shape (4, 3)", np.ones((4, 3)), ValueError, ["(..., 4)", "(4, 3)"]),
                   ("inf entry", [1.0, 0.0, np.inf, 0.0], ValueError, ["finite", "inf"]),
                   ("scalar", 1.0, ValueError, ["(..., 4)", "()"])],
    "rotation": [("shape (3,)", [1.0, 0.0, 0.0], ValueError, ["(..., 3, 3)", "(3,)"]),
                 ("shape (3, 4)", np.ones((3, 4)), ValueError, ["(..., 3, 3)", "(3, 4)"]),
                 ("reflection", REFLECTION, ValueError, ["rotation matrix", "det -1", "reflection"]),
                 ("sheared", SHEARED, ValueError, ["rotation matrix", "R^T R - I"]),
                 ("scaled in a batch", np.stack([np.eye(3), 2 * np.eye(3)]), ValueError,
                  ["rotation matrix", "batch index (1,)", "det 8"])],
    "matrix": [("shape (2, 2)", np.eye(2), ValueError, ["(..., 3, 3)", "(2, 2)"])],
    "angles": [("two angles", [0.1, 0.2], ValueError, ["(..., 3)", "(2,)"])],
    "complex": [],
    "pose": [("shape (3, 3)", np.eye(3), ValueError, ["(..., 4, 4)", "(3, 3)"]),
             ("bottom row", [[1.0, 0, 0, 1], [0, 1, 0, 2], [0, 0, 1, 3], [1, 2, 3, 1]], ValueError,
              ["bottom row [0, 0, 0, 1]", "[1.0, 2.0, 3.0, 1.0]"]),
             ("scaled block", np.diag([2.0, 2.0, 2.0, 1.0]), ValueError,
              ["[:3, :3] (the rotation block", "rotation matrix", "det 8"]),
             ("reflected block in a batch", np.stack([np.eye(4), np.diag([1.0, 1.0, -1.0, 1.0])]), ValueError,
              ["rotation block", "batch index (1,)", "reflection"]),
             ("transposed (T^T)", np.eye(4) + np.eye(4, k=-3), ValueError, ["bottom row", "[1.0, 0.0, 0.0, 1.0]"])],
    "orientation": [("shape (3,)", [1.0, 0.0, 0.0], ValueError, ["(..., 4)", "(..., 3, 3)", "got shape (3,)"]),
                    ("zero quaternion", [0.0] * 4, ValueError, ["non-zero", "squared norm 0"]),
                    ("reflection", REFLECTION, ValueError, ["rotation matrix", "reflection"])],
    "rates": [("one vector, no steps", [0.0, 0.0, 1.0], ValueError, ["(..., n, 3)", "got shape (3,)"]),
              ("shape (2, 4)", np.ones((2, 4)), ValueError, ["(..., 3)", "(2, 4)"])],
    "dt": [("zero", 0.0, ValueError, ["> 0", "0.0"]),
           ("negative in an array", [0.1, -0.1], ValueError, ["> 0", "-0.1"])],
}
BAD_SEQUENCES = [
    ("XXY", ValueError, ["'XXY'", "repeats an axis"]),
    ("ZyX", ValueError, ["'ZyX'", "mixes uppercase"]),
    ("XY", ValueError, ["'XY'", "2 characters"]),
    ("XYZX", ValueError, ["'XYZX'", "4 characters"]),
    ("ABC", ValueError, ["'ABC'", "other than x, y, z"]),
    (123, TypeError, ["int", "123"]),
    (None, TypeError, ["NoneType"]),
]


def cases():
    for fn_name, params in SIGNATURES.items():
        for position, (param, kind) in enumerate(params):
            if kind == "seq":
                bad_values = [(repr(v), v, exc, frags) for v, exc, frags in BAD_SEQUENCES]
            elif kind == "complex":
                bad_values = [("string", "abc", TypeError, ["'abc'", "complex (or real) numbers"])] + [
                    c for c in COMMON if c[0] not in ("string", "complex", "ragged")
                ]
            else:
                bad_values = COMMON + BY_KIND[kind]
                if kind == "quaternion" and fn_name in NEEDS_NONZERO:
                    bad_values = bad_values + [("zero quaternion", [0.0] * 4, ValueError, ["non-zero", "0"])]
            for label, value, exc, fragments in bad_values:
                if label in ("nan", "inf") and kind != "seq":  # of the right shape, so only finiteness fails
                    value = np.full(np.shape(GOOD[kind]), value, dtype=np.asarray(GOOD[kind]).dtype)
                args = [GOOD[k] for _, k in params]
                args[position] = value
                expected = [fn_name, param, "must be"] + (fragments if kind != "seq" else ["seq"] + fragments)
                yield pytest.param(fn_name, args, exc, expected, id=f"{fn_name}-{param}-{label}")


@pytest.mark.parametrize("fn_name, args, exc, fragments", list(cases()))
def test_bad_input_is_named_in_the_error(fn_name, args, exc, fragments):
    with pytest.raises(exc) as info:
        getattr(rotlib, fn_name)(*args)
    message = str(info.value)
    for fragment in fragments:
        assert fragment in message, f"{fragment!r} missing from: {message}"


@pytest.mark.parametrize(
    "call",
    [
        lambda: rotlib.quat_mul(np.ones((2, 4)), np.ones((3, 4))),
        lambda: rotlib.quat_rotate(np.ones((2, 4)), np.ones((3, 3))),
        lambda: rotlib.slerp(np.ones((2, 4)), [0, 1.0, 0, 0], np.linspace(0, 1, 3)),
        lambda: rotlib.rodrigues(np.ones((2, 3)), np.ones((3, 3)), 0.1),
        lambda: rotlib.axis_angle_to_matrix(np.ones((2, 3)), [0.1, 0.2, 0.3]),
        lambda: rotlib.geodesic_distance(np.stack([np.eye(3)] * 2), np.stack([np.eye(3)] * 3)),
        lambda: rotlib.complex_rotate([1.0, 2.0], [0.1, 0.2, 0.3]),
        lambda: rotlib.quat_distance(np.ones((2, 4)), np.ones((5, 4))),
        lambda: rotlib.pose_matrix(np.stack([np.eye(3)] * 2), np.ones((3, 3))),
        lambda: rotlib.pose_compose(np.stack([np.eye(4)] * 2), np.stack([np.eye(4)] * 3)),
        lambda: rotlib.transform_points(np.stack([np.eye(4)] * 2), np.ones((3, 3))),
        lambda: rotlib.integrate_angular_velocity(np.ones((2, 4)), np.ones((3, 5, 3)), 0.1),
        lambda: rotlib.integrate_angular_velocity([1.0, 0, 0, 0], np.ones((5, 3)), np.ones(4)),
    ],
)
def test_batches_that_do_not_broadcast_are_named(call):
    with pytest.raises(ValueError, match="broadcast") as info:
        call()
    assert "shape" in str(info.value)


def test_tolerance_must_not_be_negative():
    with pytest.raises(ValueError, match="tol must be >= 0; got -1"):
        rotlib.is_rotation_matrix(np.eye(3), tol=-1.0)


def test_huge_quaternions_are_rejected_not_turned_into_nan():
    with pytest.raises(ValueError, match="moderate size"):
        rotlib.quat_to_matrix([1e200, 0.0, 0.0, 1e200])
    with pytest.raises(ValueError, match="non-zero"):
        rotlib.quat_normalize([1e-170, 0.0, 0.0, 0.0])


def test_nearly_orthogonal_matrices_within_the_documented_tolerance_are_accepted():
    R = rotlib.rot_z(0.4) + 1e-8
    np.testing.assert_allclose(rotlib.quat_to_matrix(rotlib.matrix_to_quat(R)), R, atol=1e-7)
    with pytest.raises(ValueError, match="within 1e-06"):
        rotlib.matrix_to_quat(rotlib.rot_z(0.4) + 1e-5)
    # the distance functions take a tolerance for matrices typed to a few decimals
    typed = np.round(rotlib.rot_z(0.4), 3)
    assert rotlib.geodesic_distance(typed, rotlib.rot_z(0.4), tol=1e-2) < 2e-3
