"""The pure-Python PATH implementation, kept as the test oracle of the C++ port.

This is partgrasp.matching as it was before the algorithm moved to the C++ core
(cpp/src/matching/path.cpp): numpy products and SciPy's linear_sum_assignment. The tests
(test_path_cpp.py) and benchmarks/bench_matching.py compare the two; the package never
imports this module. The original module documentation follows.

Approximate graph matching by the PATH algorithm (Zaslavskiy, Bach & Vert, TPAMI 31(12), 2009).

Recognition (Aleotti & Caselli, §III-A) compares the part graph of an object with the part graph of
each class prototype by the smallest Frobenius distance over node permutations,

.. math::  d(A, B) = \\min_{\\Pi} \\|A - \\Pi B \\Pi^T\\|_F^2 ,

an NP-hard quadratic assignment problem. PATH approximates it by following the minimum of a
convex-concave interpolation over the doubly stochastic matrices (Birkhoff polytope) D:

``F0(P) = ||A P - P B||_F^2``
    The convex relaxation. On a permutation Π it equals ‖A − Π B Πᵀ‖²_F, because right-multiplying
    by the orthogonal Πᵀ does not change a Frobenius norm.
``F1(P) = c - 2 tr(Pᵀ L_A P L_B) - tr(Δᵀ P) + tr(Sᵀ P)``
    The concave relaxation, with the Laplacians L = D − A of the loop-free parts of A and B,
    Δ_ij = (D_A(i,i) − D_B(j,j))², S_ij = (A_ii − B_jj)² (self-loops; zero for simple graphs) and
    c = ‖L_A‖²_F + ‖L_B‖²_F. It equals F0 on every permutation (see `_Problem`), and it is concave
    because L_B ⊗ L_A is positive semi-definite, so its minima over D are permutations.
``F_λ = (1 − λ) F0 + λ F1``
    Minimised by Frank-Wolfe at each λ, from the convex minimum (λ = 0, started at the uniform
    matrix) to the concave problem (λ = 1); the last minimiser is projected to a permutation
    (Hungarian algorithm).

Node attributes enter as a linear term (the paper's labelled graph matching): with a cost matrix C
(n × m, lower = more alike) and a weight α ∈ [0, 1], the minimised function is
(1 − α) F_λ(P) + α tr(Cᵀ P). The two terms are added as given: scale C to the size of the edge
term (for 0/1 graphs a mismatched edge costs 2) to set their trade-off.

Graphs of different sizes
-------------------------
The smaller graph is padded with isolated dummy nodes (zero rows and columns) up to
N = max(n, m), as the paper proposes. A node matched to a dummy is "deleted": on the padded
matrices ‖A − Π B Πᵀ‖²_F counts the mismatched edges between matched nodes, plus every edge of
the larger graph that touches a deleted node (each edge twice, as the matrix is symmetric). Which
dummy a node is matched to does not change this distance, so results report a deleted node as −1.
Only one side is ever padded, so every real node of the smaller graph is matched to a real node:
the cost of a dummy row (or column) of C is a constant and C is padded with zeros.

Choices the paper leaves open
-----------------------------
* λ steps: the paper's Algorithm 1 advances λ by dλ and skips the minimisation when F_λ at the
  current point barely changes (its ε_λ test); the step is adapted between ``dlambda_min`` and
  ``dlambda_max`` as described in `match_graphs`. Measured on random trees and Erdős–Rényi graphs
  (benchmarks/bench_matching.py), the accuracy hardly depends on these settings; they trade time.
* The skip test also asks that the current point still be first-order optimal for the new F_λ,
  because F0 = F1 can hold at a fractional point by coincidence.
* At λ = 1 the function is concave; if Frank-Wolfe stopped at a fractional point, the Frank-Wolfe
  vertex descent is compared with the Hungarian projection and the better permutation is kept.

Limitations
-----------
PATH is a first-order method started at the barycentre. When one graph is regular (a cycle, say)
the gradient of every F_λ at the barycentre is constant along each row, so the barycentre is a
stationary point of the whole path and the result is an arbitrary permutation; exact symmetries
(automorphisms) can likewise leave the path on a symmetric mixture of two matchings, whose
projection may mix them. Node costs C break such ties.
"""

from __future__ import annotations

import math
import time

import numpy as np
from numpy.typing import ArrayLike
from scipy import sparse
from scipy.optimize import linear_sum_assignment

from partgrasp.errors import InvalidInputError
from partgrasp.matching import MatchResult, _as_adjacency, _pad, _read_only

# The input checks (_as_adjacency, _pad, _read_only) are the package's own: they are not what
# the oracle is for.

__all__ = ["match_graphs"]

# --------------------------------------------------------------------------------------------
# Validation


def _as_cost(c: ArrayLike, n: int, m: int) -> np.ndarray:
    """C as a finite (n, m) float64 array (any sign: it is a cost, lower = more alike)."""
    if sparse.issparse(c):
        c = c.toarray()
    try:
        arr = np.array(c, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"C must be an (n, m) matrix of numbers: {exc}") from None
    if arr.shape != (n, m):
        raise InvalidInputError(
            f"C must have shape (n, m) = ({n}, {m}) (nodes of A × nodes of B), got {arr.shape}"
        )
    bad = ~np.isfinite(arr)
    if bad.any():
        i, j = (int(k) for k in np.argwhere(bad)[0])
        raise InvalidInputError(f"C must be finite; C[{i}, {j}] is {arr[i, j]}")
    return arr


def _as_alpha(alpha: float | None, has_cost: bool) -> float:
    if alpha is None:
        # Without a stated trade-off the two terms count equally; without C there is nothing to mix.
        return 0.5 if has_cost else 0.0
    try:
        a = float(alpha)
    except (TypeError, ValueError):
        raise InvalidInputError(f"alpha must be a number in [0, 1], got {alpha!r}") from None
    if not 0.0 <= a <= 1.0:  # also rejects NaN
        raise InvalidInputError(f"alpha must be in [0, 1], got {alpha!r}")
    if a > 0.0 and not has_cost:
        raise InvalidInputError(f"alpha = {a} weighs a linear term, but no cost matrix C was given")
    return a


def _positive(value: float, name: str, *, integer: bool = False) -> None:
    ok = isinstance(value, (int, np.integer)) if integer else isinstance(value, (int, float))
    if isinstance(value, bool) or not ok or not value > 0 or not math.isfinite(value):
        kind = "a positive integer" if integer else "a positive number"
        raise InvalidInputError(f"{name} must be {kind}, got {value!r}")


class _Problem:
    """F_λ^α(P) = (1 − α)[(1 − λ) F0(P) + λ F1(P)] + α⟨C, P⟩ on padded N × N matrices.

    Why F1 equals F0 on permutations (the paper's derivation of the concave relaxation, extended
    to weights and self-loops): split A = A° + diag(a) into its loop-free part and its diagonal.
    For a permutation Π the two parts of A − Π B Πᵀ have disjoint supports, so
    ‖A − ΠBΠᵀ‖² = ‖A° − ΠB°Πᵀ‖² + Σ_ij Π_ij (a_i − b_j)². With L = D − A°, L_A − Π L_B Πᵀ is the sum
    of a diagonal (D_A − Π D_B Πᵀ) and a zero-diagonal matrix (−(A° − Π B° Πᵀ)), hence
    ‖A° − ΠB°Πᵀ‖² = ‖L_A − ΠL_BΠᵀ‖² − ‖D_A − ΠD_BΠᵀ‖²
                  = ‖L_A‖² + ‖L_B‖² − 2 tr(Πᵀ L_A Π L_B) − Σ_ij Π_ij (d_A,i − d_B,j)².
    Mind the index order of the degree term: written tr(ΔP) as in the paper, Δ must be indexed
    (node of B, node of A), Δ_ij = (D_A(j,j) − D_B(i,i))², since tr(ΔP) = Σ_ij Δ_ij P_ji. Here
    Δ_ij = (d_A,i − d_B,j)² is indexed like P and enters as ⟨Δ, P⟩ = tr(ΔᵀP): the same number.
    """

    def __init__(self, a: np.ndarray, b: np.ndarray, cost: np.ndarray, alpha: float) -> None:
        self.a, self.b, self.cost, self.alpha = a, b, cost, alpha
        a_off = a - np.diag(np.diag(a))
        b_off = b - np.diag(np.diag(b))
        deg_a, deg_b = a_off.sum(axis=1), b_off.sum(axis=1)
        self.la = np.diag(deg_a) - a_off
        self.lb = np.diag(deg_b) - b_off
        self.c1 = float(np.sum(self.la**2) + np.sum(self.lb**2))
        loops = (np.diag(a)[:, None] - np.diag(b)[None, :]) ** 2
        self.k1 = loops - (deg_a[:, None] - deg_b[None, :]) ** 2  # linear part of F1
        # A size for relative tolerances: F0 ≤ 2(‖A‖² + ‖B‖²) on D, and the linear term's range.
        self.scale = max(
            float(np.sum(a**2) + np.sum(b**2)) * (1.0 - alpha)
            + alpha * float(np.ptp(cost)) * a.shape[0],
            1e-300,
        )

    def f0(self, p: np.ndarray) -> float:
        r = self.a @ p - p @ self.b
        return float(np.sum(r * r))

    def f1(self, p: np.ndarray) -> float:
        return (
            self.c1 - 2.0 * float(np.sum((self.la @ p @ self.lb) * p)) + float(np.sum(self.k1 * p))
        )

    def value(self, p: np.ndarray, lam: float) -> float:
        edge = (1.0 - lam) * self.f0(p) + lam * self.f1(p) if lam > 0 else self.f0(p)
        return (1.0 - self.alpha) * edge + self.alpha * float(np.sum(self.cost * p))

    def gradient(self, p: np.ndarray, lam: float) -> np.ndarray:
        # ∇F0 = 2(A R − R B), R = AP − PB; ∇F1 = −4 L_A P L_B + K (A, B, L symmetric).
        r = self.a @ p - p @ self.b
        g = (1.0 - lam) * 2.0 * (self.a @ r - r @ self.b)
        if lam > 0:
            g += lam * (self.k1 - 4.0 * (self.la @ p @ self.lb))
        return (1.0 - self.alpha) * g + self.alpha * self.cost

    def curvature(self, d: np.ndarray, lam: float) -> float:
        """q(D) such that F(P + tD) = F(P) + t⟨∇F(P), D⟩ + t² q(D): F is quadratic in P."""
        r = self.a @ d - d @ self.b
        q = (1.0 - lam) * float(np.sum(r * r))
        if lam > 0:
            q -= lam * 2.0 * float(np.sum((self.la @ d @ self.lb) * d))
        return (1.0 - self.alpha) * q


def _frank_wolfe(
    prob: _Problem, p: np.ndarray, lam: float, tol: float, max_iter: int
) -> tuple[np.ndarray, int]:
    """Minimise F_λ over the doubly stochastic matrices from `p` by Frank-Wolfe.

    The linear minimisation over D is attained at a vertex, a permutation (Birkhoff-von Neumann),
    so the direction comes from one linear assignment on the gradient. F_λ is quadratic, so the
    line search along the direction is exact (closed form). Stops when the Frank-Wolfe duality
    gap ⟨∇F, P − S⟩ — an upper bound on F(P) − min F when F is convex — falls below
    tol · scale, when the line search gives no progress, or after max_iter iterations.

    Returns
    -------
    p : (N, N) float64 ndarray
        The last iterate (doubly stochastic).
    iterations : int
    """
    threshold = tol * prob.scale
    for it in range(1, max_iter + 1):
        g = prob.gradient(p, lam)
        _, cols = linear_sum_assignment(g)
        d = _matrix(cols) - p  # D = S − P, S the permutation minimising ⟨g, S⟩
        slope = float(np.sum(g * d))  # ≤ 0: minus the duality gap
        if -slope <= threshold:
            return p, it
        q = prob.curvature(d, lam)
        if q > 0:
            t = min(1.0, -slope / (2.0 * q))  # the parabola's minimum, clipped to the segment
        else:
            t = 1.0 if slope + q < 0 else 0.0  # concave or linear along D: best at an end point
        if t <= 0.0:
            return p, it
        # At t = 1 take exactly the vertex: no rounding drift off the polytope.
        p = _matrix(cols) if t == 1.0 else p + t * d
    return p, max_iter


def _fw_gap(
    prob: _Problem, p: np.ndarray, lam: float, prefer: np.ndarray | None = None
) -> tuple[float, np.ndarray]:
    """The Frank-Wolfe gap ⟨∇F_λ(P), P − S⟩ ≥ 0 and the vertex S (as target indices).

    With `prefer`, ties among minimising vertices (common on symmetric graphs) are broken
    toward the permutation closest to `prefer`, by a perturbation far below the gradient's scale.
    """
    g = prob.gradient(p, lam)
    tilted = g if prefer is None else g - 1e-9 * max(float(np.abs(g).max()), 1e-300) * prefer
    _, cols = linear_sum_assignment(tilted)
    return float(np.sum(g * (p - _matrix(cols)))), cols


def _matrix(cols: np.ndarray) -> np.ndarray:
    """The permutation matrix with a 1 at (i, cols[i])."""
    out = np.zeros((cols.size, cols.size))
    out[np.arange(cols.size), cols] = 1.0
    return out


def _project(p: np.ndarray) -> np.ndarray:
    """The permutation (as padded target indices) nearest to P: argmax_Π ⟨P, Π⟩ (Hungarian)."""
    _, cols = linear_sum_assignment(p, maximize=True)
    return cols.astype(np.int64)


# --------------------------------------------------------------------------------------------
# Public functions


def match_graphs(
    A: ArrayLike,
    B: ArrayLike,
    C: ArrayLike | None = None,
    alpha: float | None = None,
    *,
    dlambda: float = 0.01,
    dlambda_min: float = 1e-4,
    dlambda_max: float = 0.1,
    epsilon_lambda: float = 1e-8,
    max_move: float = 0.5,
    fw_tol: float = 1e-3,
    fw_max_iter: int = 100,
) -> MatchResult:
    """Match graph A to graph B by the PATH algorithm.

    Algorithm 1 of Zaslavskiy, Bach & Vert (2009): solve the convex relaxation F0 by Frank-Wolfe
    from the uniform matrix (λ = 0), then raise λ to 1, minimising F_λ by Frank-Wolfe from the
    previous minimiser at each step, and project the final matrix to a permutation.

    λ steps are adaptive. Step 2(b) of the algorithm: when F_λ at the current point changes by
    less than ``epsilon_lambda`` (relative) over a step, λ advances without minimising — this is
    what makes the end of the path cheap, as F0 = F1 on permutations (and, here, only when the
    point is still first-order optimal for the new F_λ). Step control (the paper names dλ and
    dλ_min; the rule is this implementation's): a step whose minimiser moves more than
    ``max_move`` of the assignment mass
    ((1/2N)·‖P_new − P‖₁) is rejected and retried with half the step, down to ``dlambda_min`` — the
    path is followed closely where it turns; a step that moves less than half that doubles the
    next one, up to ``dlambda_max``. If the path ends on a fractional matrix, the Hungarian
    projection is compared with a Frank-Wolfe vertex descent on the concave F_1 (module docstring,
    "Choices the paper leaves open"). The algorithm is deterministic (no random choices).

    Parameters
    ----------
    A : (n, n) array_like or scipy sparse matrix
        Adjacency matrix of the first graph: symmetric, non-negative, finite, n ≥ 1. Weights are
        allowed (junction multiplicities); a diagonal entry is a self-loop.
    B : (m, m) array_like or scipy sparse matrix
        Adjacency matrix of the second graph, same rules, m ≥ 1 (m ≠ n allowed: dummy nodes).
    C : (n, m) array_like, optional
        Node cost: ``C[i, j]`` is the cost of matching node i of A to node j of B (lower = more
        alike, any sign), e.g. differences of geometric attributes of parts.
    alpha : float in [0, 1], optional
        Weight of the linear term: the minimised function is (1 − α) F_λ(P) + α tr(Cᵀ P).
        Default 0.5 with C, 0 without; alpha > 0 without C is an error.
    dlambda : float
        First λ step after the convex problem.
    dlambda_min, dlambda_max : float
        Smallest and largest λ step.
    epsilon_lambda : float
        Relative change of F_λ under which a λ step skips the minimisation (paper's ε_λ).
    max_move : float
        Fraction of assignment mass, in (0, 1], above which a λ step is halved and retried.
    fw_tol : float
        Relative Frank-Wolfe duality gap at which each minimisation stops.
    fw_max_iter : int
        Frank-Wolfe iterations allowed per λ.

    Returns
    -------
    MatchResult

    Raises
    ------
    InvalidInputError
        (a ValueError) for a non-square, non-symmetric, negative, non-finite or empty A or B, a C
        of the wrong shape or with non-finite entries, an alpha outside [0, 1] (or alpha > 0
        without C), and out-of-range options; the message names the argument.

    Notes
    -----
    Each Frank-Wolfe iteration costs O(N³) (dense products and one linear assignment); part
    graphs have N ≲ 30.
    """
    start = time.perf_counter()
    a0 = _as_adjacency(A, "A")
    b0 = _as_adjacency(B, "B")
    n, m = a0.shape[0], b0.shape[0]
    cost0 = _as_cost(C, n, m) if C is not None else None
    w = _as_alpha(alpha, cost0 is not None)
    for value, name in (
        (dlambda, "dlambda"),
        (dlambda_min, "dlambda_min"),
        (dlambda_max, "dlambda_max"),
        (epsilon_lambda, "epsilon_lambda"),
        (max_move, "max_move"),
        (fw_tol, "fw_tol"),
    ):
        _positive(value, name)
    _positive(fw_max_iter, "fw_max_iter", integer=True)
    if not dlambda_min <= dlambda <= dlambda_max <= 1.0:
        raise InvalidInputError(
            "dlambda_min <= dlambda <= dlambda_max <= 1 is required, got "
            f"dlambda_min={dlambda_min}, dlambda={dlambda}, dlambda_max={dlambda_max}"
        )
    if max_move > 1.0:
        raise InvalidInputError(f"max_move must be in (0, 1], got {max_move}")

    size = max(n, m)
    a, b = _pad(a0, size), _pad(b0, size)
    # Dummy rows / columns of C: constant on D (only one side is padded), so zero is as good as any.
    cost = _pad(cost0, size) if cost0 is not None else np.zeros((size, size))
    prob = _Problem(a, b, cost, w)

    # Step 1: the convex relaxation from the barycentre of D (its global minimum; F0 is convex).
    p, iterations = _frank_wolfe(prob, np.full((size, size), 1.0 / size), 0.0, fw_tol, fw_max_iter)

    # Step 2: follow the path of minimisers of F_λ from λ = 0 to λ = 1.
    lam, step = 0.0, dlambda
    steps = skips = retries = 0
    threshold = fw_tol * prob.scale
    if w < 1.0 and size > 1:
        while lam < 1.0:
            new = min(1.0, lam + step)
            # 2(b): F_new(P) − F_λ(P) = (1 − α)(new − λ)(F1(P) − F0(P)); once P is (nearly) a
            # permutation this vanishes and the rest of the path costs nothing.
            # F1 = F0 can also hold by coincidence at a fractional P (the barycentre of two graphs
            # with the same degrees, say), so P must also still be first-order optimal for F_new
            # (a small Frank-Wolfe gap); else the path would coast to λ = 1 without moving.
            change = (1.0 - w) * (new - lam) * abs(prob.f1(p) - prob.f0(p))
            if change < epsilon_lambda * prob.scale and _fw_gap(prob, p, new)[0] <= threshold:
                lam = new
                skips += 1
                step = min(2.0 * step, dlambda_max)
                continue
            # 2(c): minimise F_new from the current minimiser.
            p_new, it = _frank_wolfe(prob, p, new, fw_tol, fw_max_iter)
            iterations += it
            moved = 0.5 * float(np.abs(p_new - p).sum()) / size
            if moved > max_move and step > dlambda_min:
                # The minimiser jumped: retry closer, so the path is tracked through the turn.
                step = max(0.5 * step, dlambda_min)
                retries += 1
                continue
            p, lam = p_new, new
            steps += 1
            if moved < 0.5 * max_move:
                step = min(2.0 * step, dlambda_max)

    # Step 3: the projection to the nearest permutation (Hungarian on the final P).
    cols = _project(p)
    if not np.array_equal(p, _matrix(cols)):
        # The path ended on a flat face of the concave F_1 (L_B ⊗ L_A is singular, so F1 is not
        # strictly concave): the Frank-Wolfe gap is 0 there and FW stops at a fractional P, whose
        # nearest permutation can be much worse. By concavity the Frank-Wolfe vertex S of P is at
        # least as good as P: F(S) ≤ F(P) + ⟨∇F(P), S − P⟩ ≤ F(P). Descend from S over vertices
        # (FW on a concave function) and keep the better of the two permutations.
        _, vertex = _fw_gap(prob, p, 1.0, prefer=p)
        q, it = _frank_wolfe(prob, _matrix(vertex), 1.0, fw_tol, fw_max_iter)
        iterations += it
        cols_fw = _project(q)
        if prob.value(_matrix(cols_fw), 1.0) < prob.value(_matrix(cols), 1.0):
            cols = cols_fw
    perm_matrix = _matrix(cols)
    distance = float(np.sum((a - perm_matrix @ b @ perm_matrix.T) ** 2))
    permutation = np.where(cols[:n] < m, cols[:n], -1).astype(np.int64)
    inverse = np.full(m, -1, dtype=np.int64)
    real = permutation >= 0
    inverse[permutation[real]] = np.nonzero(real)[0]
    linear = (
        float(np.sum(cost0[np.nonzero(real)[0], permutation[real]])) if cost0 is not None else 0.0
    )
    objective = (1.0 - w) * distance + w * linear
    return MatchResult(
        permutation=_read_only(permutation),
        inverse_permutation=_read_only(inverse),
        permutation_matrix=_read_only(perm_matrix),
        distance=distance,
        objective=objective,
        alpha=w,
        relaxed=_read_only(p),
        iterations=iterations,
        lambda_steps=steps,
        lambda_skips=skips,
        lambda_retries=retries,
        seconds=time.perf_counter() - start,
    )
