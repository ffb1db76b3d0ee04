"""Approximate graph matching by the PATH algorithm (Zaslavskiy, Bach & Vert, TPAMI 31(12), 2009).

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

Examples
--------
>>> import numpy as np
>>> from partgrasp.matching import graph_distance, match_graphs
>>> star = np.zeros((4, 4)); star[0, 1:] = star[1:, 0] = 1      # a table: top and 3 legs
>>> order = np.array([2, 0, 3, 1])                               # B = star with renumbered nodes
>>> B = star[np.ix_(np.argsort(order), np.argsort(order))]
>>> result = match_graphs(star, B)
>>> result.distance
0.0
>>> int(result.permutation[0])                                   # the top goes to the top
2
>>> graph_distance(star, star[:3, :3], [0, 1, 2, -1])           # a table that lost a leg
2.0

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

Implementation
--------------
The algorithm runs in the C++ core (cpp/src/matching/path.cpp, with its own linear assignment
solver), with the GIL released; this module converts and checks the arguments' types and builds
the result. The original pure-Python implementation is kept as the test oracle
(tests/python/path_reference.py): on random trees and Erdős–Rényi graphs the two return the same
objective in about 96% of cases (all of them below 13 nodes) and the same permutation unless
several are equally good; tests/python/test_path_cpp.py explains the differences.

Limitations
-----------
PATH is a first-order method started at the barycentre. When one graph is regular (a cycle, say)
the gradient of every F_λ at the barycentre is constant along each row, so the barycentre is a
stationary point of the whole path and the result is an arbitrary permutation; exact symmetries
(automorphisms) can likewise leave the path on a symmetric mixture of two matchings, whose
projection may mix them. Node costs C break such ties.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike
from scipy import sparse

from partgrasp import _core
from partgrasp.errors import InvalidInputError

__all__ = ["MatchResult", "graph_distance", "match_graphs"]

_cm = _core.matching

# Relative asymmetry tolerated in an adjacency matrix (it is then symmetrised): weights computed in
# floating point (areas, lengths) are symmetric only up to rounding.
_SYMMETRY_RTOL = 1e-9


@dataclass(frozen=True)
class MatchResult:
    """The permutation PATH found, and how it got there.

    Attributes
    ----------
    permutation : (n,) int64 ndarray, read-only
        ``permutation[i]`` is the node of B matched to node i of A, or −1 when node i is matched to
        a dummy node (deleted; only possible when n > m).
    inverse_permutation : (m,) int64 ndarray, read-only
        ``inverse_permutation[j]`` is the node of A matched to node j of B, or −1 (only when m > n).
    permutation_matrix : (N, N) float64 ndarray, read-only
        The padded permutation matrix Π, N = max(n, m): ``Π[i, j] = 1`` when padded node i of A
        is matched to padded node j of B (rows / columns ≥ n / m are the dummy nodes), so that
        ``Π @ B_padded @ Π.T`` is B renumbered like A.
    distance : float
        ‖A − Π B Πᵀ‖²_F on the padded matrices (see the module docstring for dummy nodes).
    objective : float
        (1 − α)·distance + α·Σ_i C[i, permutation[i]] over the real pairs: the minimised function
        at Π. Equal to ``distance`` when no C is given.
    alpha : float
        The weight of the linear term actually used (0 without C).
    relaxed : (N, N) float64 ndarray, read-only
        The doubly stochastic matrix at the end of the path, before the final projection (a
        permutation matrix itself unless the path ended on a flat face of the concave problem).
    iterations : int
        Frank-Wolfe iterations over the whole run, the initial convex problem included.
    lambda_steps : int
        λ values at which F_λ was minimised after the convex start (accepted steps).
    lambda_skips : int
        λ steps taken without minimising, because F_λ barely changed (step 2(b) of Algorithm 1).
    lambda_retries : int
        λ steps rejected and retried with half the step, because the minimiser jumped.
    seconds : float
        Wall-clock time of the match (validation included).
    """

    permutation: np.ndarray
    inverse_permutation: np.ndarray
    permutation_matrix: np.ndarray
    distance: float
    objective: float
    alpha: float
    relaxed: np.ndarray = field(repr=False)
    iterations: int
    lambda_steps: int
    lambda_skips: int
    lambda_retries: int
    seconds: float

    @property
    def size(self) -> int:
        """N = max(n, m), the size of the padded problem."""
        return int(self.permutation_matrix.shape[0])


# --------------------------------------------------------------------------------------------
# Validation


def _as_adjacency(x: ArrayLike, name: str) -> np.ndarray:
    """A validated, symmetrised float64 copy of an adjacency matrix.

    Parameters
    ----------
    x : (n, n) array_like or scipy sparse matrix
        Symmetric, non-negative, finite weights; n ≥ 1.
    name : str
        The argument's name, used in error messages.

    Returns
    -------
    (n, n) float64 ndarray
    """
    if sparse.issparse(x):
        x = x.toarray()  # part graphs have a few dozen nodes: dense algebra is the fast path
    try:
        a = np.array(x, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"{name} must be a square matrix of numbers: {exc}") from None
    if a.ndim != 2 or a.shape[0] != a.shape[1]:
        raise InvalidInputError(f"{name} must be a square (n, n) matrix, got shape {a.shape}")
    if a.shape[0] == 0:
        raise InvalidInputError(f"{name} is empty: a graph needs at least one node")
    bad = ~np.isfinite(a)
    if bad.any():
        i, j = (int(k) for k in np.argwhere(bad)[0])
        raise InvalidInputError(f"{name} must be finite; {name}[{i}, {j}] is {a[i, j]}")
    if (a < 0).any():
        i, j = (int(k) for k in np.argwhere(a < 0)[0])
        raise InvalidInputError(
            f"{name} must be non-negative (edge weights); {name}[{i}, {j}] is {a[i, j]}"
        )
    asym = np.abs(a - a.T)
    if asym.max() > _SYMMETRY_RTOL * max(1.0, float(a.max())):
        i, j = (int(k) for k in np.unravel_index(int(np.argmax(asym)), a.shape))
        raise InvalidInputError(
            f"{name} must be symmetric (an undirected graph); "
            f"{name}[{i}, {j}] = {a[i, j]} but {name}[{j}, {i}] = {a[j, i]}"
        )
    return 0.5 * (a + a.T)


def _as_matrix(x: ArrayLike, name: str) -> np.ndarray:
    """`x` as a 2-D float64 array for the C++ core, which checks the values (square, non-empty,
    finite, non-negative, symmetric) with the messages of `_as_adjacency`."""
    if sparse.issparse(x):
        x = x.toarray()
    try:
        a = np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"{name} must be a square matrix of numbers: {exc}") from None
    if a.ndim != 2:
        raise InvalidInputError(f"{name} must be a square (n, n) matrix, got shape {a.shape}")
    return a


def _as_cost(c: ArrayLike, n: int, m: int) -> np.ndarray:
    """C as an (n, m) float64 array (any sign: it is a cost); the core checks it is finite."""
    if sparse.issparse(c):
        c = c.toarray()
    try:
        arr = np.asarray(c, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"C must be an (n, m) matrix of numbers: {exc}") from None
    if arr.shape != (n, m):
        raise InvalidInputError(
            f"C must have shape (n, m) = ({n}, {m}) (nodes of A × nodes of B), got {arr.shape}"
        )
    return arr


def _as_alpha(alpha: float | None) -> float | None:
    """alpha as a float (None: the core's default, 0.5 with C and 0 without); the core checks
    the range and that a positive alpha comes with C."""
    if alpha is None:
        return None
    try:
        return float(alpha)
    except (TypeError, ValueError):
        raise InvalidInputError(f"alpha must be a number in [0, 1], got {alpha!r}") from None


def _number(value: object, name: str, *, integer: bool = False) -> None:
    """Type check of an option; its range is checked by the core (positive, finite, ...)."""
    ok = isinstance(value, (int, np.integer)) if integer else isinstance(value, (int, float))
    if isinstance(value, bool) or not ok:
        kind = "a positive integer" if integer else "a positive number"
        raise InvalidInputError(f"{name} must be {kind}, got {value!r}")


def _pad(a: np.ndarray, size: int) -> np.ndarray:
    """`a` with zero rows and columns appended up to (size, size): isolated dummy nodes."""
    out = np.zeros((size, size))
    out[: a.shape[0], : a.shape[1]] = a
    return out


def _read_only(a: np.ndarray) -> np.ndarray:
    a.flags.writeable = False
    return a


# --------------------------------------------------------------------------------------------
# The relaxed problem


class _Problem:
    """F_λ^α(P) = (1 − α)[(1 − λ) F0(P) + λ F1(P)] + α⟨C, P⟩ on padded N × N matrices, evaluated
    by the C++ core (partgrasp::matching::RelaxedProblem, the functions `match_graphs` follows).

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

    Parameters
    ----------
    a, b : (N, N) float ndarray
        Padded, symmetric adjacency matrices.
    cost : (N, N) float ndarray
        Padded node costs.
    alpha : float
        Weight of the linear term.
    """

    def __init__(self, a: np.ndarray, b: np.ndarray, cost: np.ndarray, alpha: float) -> None:
        self._core = _cm.RelaxedProblem(a, b, cost, float(alpha))

    @property
    def scale(self) -> float:
        """A size for relative tolerances: (‖A‖² + ‖B‖²)(1 − α) + α·ptp(C)·N."""
        return float(self._core.scale)

    def f0(self, p: np.ndarray) -> float:
        """The convex relaxation ‖AP − PB‖²_F."""
        return float(self._core.f0(p))

    def f1(self, p: np.ndarray) -> float:
        """The concave relaxation c − 2 tr(Pᵀ L_A P L_B) + ⟨K, P⟩."""
        return float(self._core.f1(p))

    def value(self, p: np.ndarray, lam: float) -> float:
        """F_λ^α(P)."""
        return float(self._core.value(p, lam))

    def gradient(self, p: np.ndarray, lam: float) -> np.ndarray:
        """(N, N) float ndarray: ∇F_λ^α(P)."""
        return np.asarray(self._core.gradient(p, lam))

    def curvature(self, d: np.ndarray, lam: float) -> float:
        """q(D) such that F(P + tD) = F(P) + t⟨∇F(P), D⟩ + t² q(D): F is quadratic in P."""
        return float(self._core.curvature(d, lam))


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
    a = _as_matrix(A, "A")
    b = _as_matrix(B, "B")
    cost = _as_cost(C, a.shape[0], b.shape[0]) if C is not None else None
    w = _as_alpha(alpha)
    options = _cm.PathOptions()
    for value, name in (
        (dlambda, "dlambda"),
        (dlambda_min, "dlambda_min"),
        (dlambda_max, "dlambda_max"),
        (epsilon_lambda, "epsilon_lambda"),
        (max_move, "max_move"),
        (fw_tol, "fw_tol"),
    ):
        _number(value, name)
        setattr(options, name, float(value))
    _number(fw_max_iter, "fw_max_iter", integer=True)
    options.fw_max_iter = int(fw_max_iter)
    # The core validates the values (messages as documented above), then runs without the GIL.
    res = _cm.match_graphs(a, b, cost, w, options)
    return MatchResult(
        permutation=_read_only(np.array(res.permutation, dtype=np.int64)),
        inverse_permutation=_read_only(np.array(res.inverse_permutation, dtype=np.int64)),
        permutation_matrix=_read_only(np.array(res.permutation_matrix, order="C")),
        distance=float(res.distance),
        objective=float(res.objective),
        alpha=float(res.alpha),
        relaxed=_read_only(np.array(res.relaxed, order="C")),
        iterations=int(res.iterations),
        lambda_steps=int(res.lambda_steps),
        lambda_skips=int(res.lambda_skips),
        lambda_retries=int(res.lambda_retries),
        seconds=time.perf_counter() - start,
    )


def graph_distance(A: ArrayLike, B: ArrayLike, permutation: ArrayLike) -> float:
    """‖A − Π B Πᵀ‖²_F for a given matching, on the padded matrices (as `match_graphs`).

    Parameters
    ----------
    A : (n, n) array_like
        Adjacency matrix (same rules as in `match_graphs`).
    B : (m, m) array_like
        Adjacency matrix.
    permutation : (n,) array_like of int
        ``permutation[i]`` = node of B matched to node i of A, or −1 for a dummy node. The
        non-negative entries must be distinct nodes of B, and exactly max(0, n − m) entries must
        be −1 (the padded matching is a bijection).

    Returns
    -------
    float
        Squared Frobenius distance: mismatched edges between matched nodes plus every edge that
        touches a node matched to a dummy (each edge counted twice, as in the symmetric matrix).

    Raises
    ------
    InvalidInputError
        For invalid A or B, or a `permutation` that is not a matching as described.
    """
    a0 = _as_adjacency(A, "A")
    b0 = _as_adjacency(B, "B")
    n, m = a0.shape[0], b0.shape[0]
    try:
        raw = np.asarray(permutation)
        perm = raw.astype(np.int64)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"permutation must be an array of integers: {exc}") from None
    if perm.shape != (n,):
        raise InvalidInputError(
            f"permutation must have shape ({n},) (one entry per node of A), got {perm.shape}"
        )
    if raw.dtype.kind not in "iub" and not np.array_equal(perm, raw):
        raise InvalidInputError("permutation must hold integers")
    if ((perm < -1) | (perm >= m)).any():
        i = int(np.argwhere((perm < -1) | (perm >= m))[0][0])
        raise InvalidInputError(
            f"permutation[{i}] = {perm[i]} is not a node of B (0..{m - 1}) or -1 (dummy)"
        )
    matched = perm[perm >= 0]
    if np.unique(matched).size != matched.size:
        raise InvalidInputError("permutation matches some node of B twice")
    if int(np.sum(perm < 0)) != max(0, n - m):
        raise InvalidInputError(
            f"permutation must match exactly max(0, n - m) = {max(0, n - m)} nodes of A to dummies "
            f"(-1), got {int(np.sum(perm < 0))}"
        )
    size = max(n, m)
    # Complete the padded bijection: deleted A nodes take the dummy B nodes, dummy A nodes take
    # the unmatched B nodes. Which dummy goes where does not change the distance.
    full = np.empty(size, dtype=np.int64)
    full[:n] = perm
    full[:n][perm < 0] = np.arange(m, size)
    full[n:] = np.setdiff1d(np.arange(m), matched)
    a, b = _pad(a0, size), _pad(b0, size)
    return float(np.sum((a - b[np.ix_(full, full)]) ** 2))
