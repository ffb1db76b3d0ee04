"""The C++ PATH (partgrasp.matching) against the pure-Python oracle (path_reference.py).

Both implementations take the same decisions in the same order. Their assignment solvers return
the same assignment on the same matrix (tested below against SciPy's), except that the C++ core
warm-starts the assignment of each Frank-Wolfe step from the previous one, which finds the same
optimum but, among several equally good ones, not always the same. Otherwise they differ only in
rounding: Eigen's products and sums against numpy's BLAS. Results differ in two ways.

* Ties. On graphs with symmetries (trees have many automorphisms) several matchings have the same
  objective and the gradient has exact ties; rounding and the warm start decide which matching
  the path ends on. Equal objectives, different permutations. Random real node costs C remove
  most of these ties.
* Branches. When a Frank-Wolfe minimisation stops at fw_max_iter without converging (common on
  the larger graphs), its iterate zig-zags between nearly equally good vertices, and a last-bit
  difference in the gradient picks another one; the path may then follow another branch to a
  different local optimum, better or worse. Running the Python code with another BLAS does the
  same. Measured on the 200 graphs of the slow test (6-30 nodes): 8 objectives differ, 5 lower
  and 3 higher with the C++ core; the small graphs (6-12 nodes) show none.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest
from path_reference import match_graphs as reference_match
from scipy.optimize import linear_sum_assignment

from partgrasp import _core
from partgrasp.matching import graph_distance, match_graphs


def random_tree(n: int, rng: np.random.Generator) -> np.ndarray:
    """A random labelled tree: node v > 0 hangs from a uniformly chosen earlier node."""
    a = np.zeros((n, n))
    for v in range(1, n):
        u = int(rng.integers(0, v))
        a[u, v] = a[v, u] = 1
    return a


def random_er(n: int, rng: np.random.Generator, p: float = 0.3) -> np.ndarray:
    upper = np.triu(rng.random((n, n)) < p, k=1)
    return (upper | upper.T).astype(float)


def make_case(
    seed: int, sizes: tuple[int, int]
) -> tuple[np.ndarray, np.ndarray, np.ndarray | None, float | None]:
    """A seeded (A, B, C, alpha): a tree or G(n, 0.3) graph, B either a noisy renumbered copy with
    0-3 nodes deleted (so B may be smaller) or an unrelated graph (either size may be larger),
    and node costs C in half of the cases."""
    rng = np.random.default_rng([seed, 4242])
    n = int(rng.integers(*sizes))
    tree = bool(rng.integers(2))
    a = random_tree(n, rng) if tree else random_er(n, rng)
    if rng.random() < 0.5:
        keep = np.sort(rng.choice(n, n - int(rng.integers(0, 4)), replace=False))
        m = keep.size
        pi = rng.permutation(m)
        b = np.zeros((m, m))
        b[np.ix_(pi, pi)] = a[np.ix_(keep, keep)]
        iu, ju = np.triu_indices(m, k=1)
        for idx in rng.choice(iu.size, size=min(int(rng.integers(0, 3)), iu.size), replace=False):
            b[iu[idx], ju[idx]] = b[ju[idx], iu[idx]] = 1.0 - b[iu[idx], ju[idx]]
    else:
        m = int(np.clip(n + rng.integers(-3, 4), sizes[0], sizes[1]))
        b = random_tree(m, rng) if tree else random_er(m, rng)
    c: np.ndarray | None = None
    alpha: float | None = None
    if rng.random() < 0.5:
        c = 2.0 * rng.random((n, b.shape[0]))
        alpha = [None, 0.2, 0.5, 0.8][int(rng.integers(4))]
    return a, b, c, alpha


def compare(cases: list[tuple]) -> dict[str, float]:
    counts: dict[str, float] = {
        "cases": 0, "same_permutation": 0, "same_objective": 0, "same_distance": 0,
        "with_cost": 0, "with_cost_same_permutation": 0, "objective_cpp": 0.0,
        "objective_python": 0.0,
    }
    for a, b, c, alpha in cases:
        fast = match_graphs(a, b, c, alpha)
        slow = reference_match(a, b, c, alpha)
        same = bool(np.array_equal(fast.permutation, slow.permutation))
        counts["cases"] += 1
        counts["same_permutation"] += same
        counts["with_cost"] += c is not None
        counts["with_cost_same_permutation"] += same and c is not None
        counts["same_objective"] += fast.objective == pytest.approx(slow.objective, abs=1e-9)
        counts["same_distance"] += fast.distance == pytest.approx(slow.distance, abs=1e-9)
        counts["objective_cpp"] += fast.objective
        counts["objective_python"] += slow.objective
        # Whatever the permutation, each result is consistent with itself.
        assert fast.distance == graph_distance(a, b, fast.permutation)
        assert fast.alpha == slow.alpha
    return counts


def check(counts: dict[str, float], *, all_equal: bool) -> None:
    summary = str(counts)
    if all_equal:
        assert counts["same_objective"] == counts["cases"], summary
        assert counts["same_distance"] == counts["cases"], summary
        assert counts["with_cost_same_permutation"] == counts["with_cost"] > 0, summary
    else:
        # Branches (module docstring): rare, and not worse on the whole.
        assert counts["same_objective"] >= 0.93 * counts["cases"], summary
        assert counts["same_distance"] >= 0.93 * counts["cases"], summary
        assert counts["with_cost_same_permutation"] >= 0.93 * counts["with_cost"] > 0, summary
        assert counts["objective_cpp"] <= counts["objective_python"] * 1.001, summary
    # Ties (module docstring): the rest of the permutations differ only among equal objectives.
    assert counts["same_permutation"] >= 0.6 * counts["cases"], summary


def test_cpp_equals_python_reference_on_small_graphs() -> None:
    # Measured: 40 of 40 objectives equal, 29 permutations (all 21 with C).
    check(compare([make_case(seed, (6, 13)) for seed in range(40)]), all_equal=True)


@pytest.mark.slow
def test_cpp_equals_python_reference_on_200_graphs() -> None:
    # Trees and Erdős–Rényi graphs with 6-30 nodes, unequal sizes, with and without C.
    # Measured: 192 of 200 objectives equal (the C++ total 0.4% lower), 132 permutations (85 of
    # the 88 with C).
    check(compare([make_case(1000 + seed, (6, 31)) for seed in range(200)]), all_equal=False)


def test_linear_assignment_equals_scipy_including_ties() -> None:
    rng = np.random.default_rng(8)
    for trial in range(200):
        rows = int(rng.integers(1, 12))
        cols = rows + int(rng.integers(0, 3))
        # Small integers: many exact ties, broken by the same rule as SciPy.
        cost = rng.integers(0, 3, size=(rows, cols)).astype(float) if trial % 2 else rng.random(
            (rows, cols)
        )
        maximize = bool(trial % 3 == 0)
        ours = np.asarray(_core.matching.linear_assignment(cost, maximize))
        _, theirs = linear_sum_assignment(cost, maximize=maximize)
        np.testing.assert_array_equal(ours, theirs)


def test_linear_assignment_errors() -> None:
    with pytest.raises(ValueError, match=r"at most as many rows as columns, got shape \(3, 2\)"):
        _core.matching.linear_assignment(np.zeros((3, 2)))
    with pytest.raises(ValueError, match=r"cost must be finite; cost\[0, 1\] is inf"):
        _core.matching.linear_assignment(np.array([[0.0, np.inf]]))


def test_concurrent_matches_equal_serial_ones() -> None:
    # The core runs without the GIL and keeps no shared state: threads get the serial results.
    cases = [make_case(seed, (8, 15)) for seed in range(500, 508)]
    serial = [match_graphs(*case).permutation for case in cases]
    with ThreadPoolExecutor(max_workers=4) as pool:
        threaded = list(pool.map(lambda case: match_graphs(*case).permutation, cases))
    for x, y in zip(serial, threaded):
        np.testing.assert_array_equal(x, y)
