"""Exercises of chapters/quaternions.md: multiply, the 4x4 product matrix, the inverse, derive a component."""
from __future__ import annotations

import numpy as np

import rotlib as rl

from . import diagnostics as d
from ._typing import Answer, Mistake, Params
from .registry import Exercise, register
from .text import mat, num, quat


def random_quat(rng: np.random.Generator) -> list[float]:
    q = rng.integers(-4, 5, size=4)
    while np.count_nonzero(q) < 3:
        q = rng.integers(-4, 5, size=4)
    components: list[float] = q.astype(float).tolist()
    return components


def pair_params(rng: np.random.Generator, seed: int) -> Params:
    if seed == 0:
        return {"p": [1.0, 2.0, 3.0, 4.0], "q": [2.0, -1.0, 0.0, 1.0]}
    return {"p": random_quat(rng), "q": random_quat(rng)}


# -- multiply ------------------------------------------------------------------------------------------

def mul_statement(p: Params) -> str:
    return (f"Compute the Hamilton product $pq$ of $p = {quat(p['p'])}$ and $q = {quat(p['q'])}$ "
            "($i^2 = j^2 = k^2 = ijk = -1$). Give it scalar-first as $[w, x, y, z]$.")


def mul_solution(p: Params) -> Answer:
    return rl.quat_mul(p["p"], p["q"])


def mul_solution_text(p: Params) -> str:
    return ("With $p = a + bi + cj + dk$ and $q = e + fi + gj + hk$: "
            "$pq = (ae - bf - cg - dh) + (af + be + ch - dg)i + (ag - bh + ce + df)j + (ah + bg - cf + de)k$, "
            f"so $pq = {quat(mul_solution(p))}$.")


def mul_mistakes(p: Params) -> list[Mistake]:
    pq = mul_solution(p)
    return [d.order(rl.quat_mul(p["q"], p["p"]), "That is qp: the quaternion product does not commute (ij = k but ji = -k)."),
            d.mistake("sign", "That is -pq: for a plain product the sign matters (only rotation quaternions identify q and -q).", -pq),
            d.xyzw(pq)]


register(Exercise(
    id="q-multiply", chapter="quaternions", title="Multiply two quaternions", skill="multiply quaternions",
    kind="quaternion", shape=(4,), params=pair_params, statement=mul_statement, solution=mul_solution,
    solution_text=mul_solution_text, mistakes=mul_mistakes))


# -- the left-multiplication matrix --------------------------------------------------------------------

def lm_statement(p: Params) -> str:
    return (f"Write the product $p\\,q$ with $p = {quat(p['p'])}$ as a matrix times a vector, $pq = L(p)\\,q$ with "
            "$q = [e, f, g, h]^{\\mathsf T}$. Give the $4\\times 4$ matrix $L(p)$.")


def lm_solution(p: Params) -> Answer:
    return rl.quat_left_matrix(p["p"])


def lm_solution_text(p: Params) -> str:
    return ("Reading the coefficients of $e, f, g, h$ off each component of the product: "
            "$$ L(p) = \\begin{bmatrix} a & -b & -c & -d \\\\ b & a & -d & c \\\\ c & d & a & -b \\\\ d & -c & b & a "
            f"\\end{{bmatrix}} = {mat(lm_solution(p))} $$")


def lm_mistakes(p: Params) -> list[Mistake]:
    return [d.order(rl.quat_right_matrix(p["p"]), "That is the right-multiplication matrix: it computes q p, not p q."),
            d.transpose(lm_solution(p), "That is the transpose of L(p), which is L(p*), the matrix of the conjugate.")]


register(Exercise(
    id="q-product-matrix", chapter="quaternions", title="The product as a 4x4 matrix", skill="multiply quaternions",
    kind="matrix", shape=(4, 4), params=pair_params, statement=lm_statement, solution=lm_solution,
    solution_text=lm_solution_text, mistakes=lm_mistakes))


# -- the inverse ---------------------------------------------------------------------------------------

def inv_params(rng: np.random.Generator, seed: int) -> Params:
    return {"q": [1.0, 1.0, -1.0, 2.0] if seed == 0 else random_quat(rng)}


def inv_statement(p: Params) -> str:
    return f"Find the inverse $q^{{-1}}$ of $q = {quat(p['q'])}$ (not a unit quaternion). Give it as $[w, x, y, z]$."


def inv_solution(p: Params) -> Answer:
    return rl.quat_inv(p["q"])


def inv_solution_text(p: Params) -> str:
    n2 = float(np.dot(p["q"], p["q"]))
    return (f"$q^{{-1}} = q^* / \\lVert q\\rVert^2$ with $\\lVert q\\rVert^2 = {num(n2)}$: "
            f"$q^{{-1}} = {quat(inv_solution(p))}$. Check: $q q^{{-1}} = 1$.")


def inv_mistakes(p: Params) -> list[Mistake]:
    q = np.asarray(p["q"])
    conj = rl.quat_conj(q)
    return [d.conjugate(conj, f"That is the conjugate q*; the inverse also divides by |q|² = {num(q @ q)}."),
            d.mistake("norm", "You divided the conjugate by |q|; the inverse divides by |q|².", conj / np.linalg.norm(q)),
            *d.xyzw_if_distinct(inv_solution(p), up_to_sign=False)]


register(Exercise(
    id="q-inverse", chapter="quaternions", title="Inverse of a quaternion", skill="multiply quaternions",
    kind="quaternion", shape=(4,), params=inv_params, statement=inv_statement, solution=inv_solution,
    solution_text=inv_solution_text, mistakes=inv_mistakes))


# -- derive one component of the product ---------------------------------------------------------------

COMPONENTS = {"w": (0, "scalar part"), "i": (1, "coefficient of i"), "j": (2, "coefficient of j"), "k": (3, "coefficient of k")}
LETTERS = "abcdefgh"


def comp_params(rng: np.random.Generator, seed: int) -> Params:
    return {"component": "j" if seed == 0 else str(rng.choice(list(COMPONENTS)))}


def product_component(first: str, second: str, index: int) -> str:
    import sympy

    p, q = sympy.symbols(first), sympy.symbols(second)
    w1, v1, w2, v2 = p[0], sympy.Matrix(p[1:]), q[0], sympy.Matrix(q[1:])
    scalar = w1 * w2 - v1.dot(v2)
    vector = w1 * v2 + w2 * v1 + v1.cross(v2)
    return str(sympy.expand([scalar, *vector][index]))


def comp_statement(p: Params) -> str:
    _, name = COMPONENTS[p["component"]]
    return ("Multiply $q_1 = a + bi + cj + dk$ by $q_2 = e + fi + gj + hk$ using $i^2 = j^2 = k^2 = ijk = -1$ "
            f"(so $ij = k$, $jk = i$, $ki = j$). Give the **{name}** of $q_1 q_2$ as an expression in `a` ... `h`.")


def comp_solution(p: Params) -> Answer:
    return product_component("a b c d", "e f g h", COMPONENTS[p["component"]][0])


def comp_solution_text(p: Params) -> str:
    return f"Collecting the terms of the product: the {COMPONENTS[p['component']][1]} is `{comp_solution(p)}`."


def comp_mistakes(p: Params) -> list[Mistake]:
    index = COMPONENTS[p["component"]][0]
    if index == 0:
        return [d.mistake("sign", "Mind i² = j² = k² = -1: the products of the vector parts enter with a minus sign.",
                          "a*e + b*f + c*g + d*h")]
    return [d.order(product_component("e f g h", "a b c d", index),
                    "That is the component of q2 q1: the cross-product terms change sign with the order.")]


register(Exercise(
    id="q-derive-component", chapter="quaternions", title="Derive a component of the product",
    skill="derive a formula symbolically", kind="symbolic", params=comp_params, statement=comp_statement,
    solution=comp_solution, solution_text=comp_solution_text, mistakes=comp_mistakes,
    extra=lambda p: {"symbols": list(LETTERS), "domain": [-2, 2]}, answer_help="an expression in a, b, ..., h"))
