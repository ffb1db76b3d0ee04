"""Kernel ridge classification over the exemplars' channel distances (recognition, session 5)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from partgrasp.errors import InvalidInputError
from partgrasp.recognition import (
    ExemplarSet,
    KernelClassifier,
    PartGraph,
    _ridge_held_out,
    channel_distances,
    fit_kernel_classifier,
    recognize,
)


def _points(seed: int = 0, n_classes: int = 3, per_class: int = 5, spread: float = 0.8):
    """Gaussian blobs in the plane: Euclidean distances (one channel) and classes."""
    rng = np.random.default_rng(seed)
    centres = 2.0 * np.column_stack([np.cos(np.arange(n_classes)), np.sin(np.arange(n_classes))])
    y = np.repeat(np.arange(n_classes), per_class)
    x = centres[y] + rng.normal(0.0, spread, (y.size, 2))
    d = np.linalg.norm(x[:, None] - x[None], axis=2)
    return {"h": d}, [f"c{k}" for k in y]


def test_closed_form_leave_one_out_equals_refitting_without_the_row() -> None:
    rng = np.random.default_rng(3)
    x = rng.normal(size=(12, 3))
    K = np.exp(-np.linalg.norm(x[:, None] - x[None], axis=2))
    target = np.full((12, 3), -0.5)
    target[np.arange(12), rng.integers(0, 3, 12)] = 1.0
    for lam in (1e-2, 0.3):
        fit = _ridge_held_out(K, target, lam)
        assert fit is not None
        held, alpha = fit
        np.testing.assert_allclose((K + lam * np.eye(12)) @ alpha, target, atol=1e-9)
        for i in range(12):
            keep = np.delete(np.arange(12), i)
            coef = np.linalg.solve(K[np.ix_(keep, keep)] + lam * np.eye(11), target[keep])
            np.testing.assert_allclose(held[i], K[i, keep] @ coef, atol=1e-9)
    # An indefinite "kernel" whose shift by the ridge term is singular gives no fit.
    assert _ridge_held_out(np.diag([1.0, -0.5]), np.eye(2), 0.5) is None


def test_fit_reports_its_leave_one_out_accuracy_and_classifies_held_out_points() -> None:
    dist, classes = _points(seed=1)
    kc = fit_kernel_classifier(dist, classes)
    assert kc.classes == ("c0", "c1", "c2") and kc.coef.shape == (15, 3)
    assert kc.gamma in (0.25, 0.5, 1.0, 2.0, 4.0) and kc.lam in (1e-3, 1e-2, 1e-1, 1.0)
    assert 0.5 < kc.loo_accuracy <= 1.0
    # Hold each point out, fit on the others, classify it: mostly right on separable blobs.
    right = 0
    for q in range(15):
        members = [j for j in range(15) if j != q]
        k = fit_kernel_classifier(dist, classes, members)
        values = k.decision(dist["h"][q, members][:, None])
        right += k.classes[int(values.argmax())] == classes[q]
    assert right >= 12


def test_fit_never_looks_at_a_held_out_model() -> None:
    dist, classes = _points(seed=2)
    q = 4
    members = [i for i in range(15) if i != q]
    ref = fit_kernel_classifier(dist, classes, members)
    garbled = {"h": dist["h"].copy()}
    garbled["h"][q, :] = garbled["h"][:, q] = np.random.default_rng(5).uniform(0, 9, 15)
    again = fit_kernel_classifier(garbled, classes, members)
    assert (again.gamma, again.lam) == (ref.gamma, ref.lam)
    np.testing.assert_array_equal(again.coef, ref.coef)


def test_kernel_weighs_every_exemplar_of_a_class() -> None:
    """Class a's exemplars each lie a little farther from the query than b's single closest
    one, but all of a lie near it while b's others are far: the nearest neighbour says b, the
    kernel classifier a."""
    q = np.zeros(2)
    a = np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]])
    b = np.array([[0.9, 0.3], [4.0, 4.0], [4.5, 3.5], [3.5, 4.5]])
    x = np.vstack([a, b])
    classes = ["a"] * 4 + ["b"] * 4
    d = np.linalg.norm(x[:, None] - x[None], axis=2)
    dq = np.linalg.norm(x - q, axis=1)
    assert classes[int(dq.argmin())] == "b"
    kc = fit_kernel_classifier({"h": d}, classes, gammas=(2.0,), lambdas=(0.1,))
    assert kc.classes[int(kc.decision(dq[:, None]).argmax())] == "a"


def _graph(label: str, h: list[float]) -> PartGraph:
    return PartGraph(np.array([[0.0, 1.0], [1.0, 0.0]]), [[0.6, 1.2, 0.2], [0.4, 3.0, 0.6]], 0,
                     label, {"h": np.array(h)})


def test_recognize_uses_the_sets_classifier_and_files_keep_it(tmp_path: Path) -> None:
    graphs = (_graph("a1", [1.0, 0.0]), _graph("a2", [0.9, 0.1]), _graph("a3", [0.8, 0.2]),
              _graph("b1", [0.0, 1.0]), _graph("b2", [0.1, 0.9]), _graph("b3", [0.3, 0.7]))
    classes = ("table", "table", "table", "plier", "plier", "plier")
    plain = ExemplarSet(graphs, classes)
    kc = fit_kernel_classifier(channel_distances(plain, ["h"]), classes, channels=["h"])
    ex = ExemplarSet(graphs, classes, ("h",), kc)
    query = _graph("q", [0.25, 0.75])
    rec = recognize(query, exemplars=ex)
    assert rec.object_class == "plier" and rec.ranking[0].via == "kernel"
    assert rec.ranking[1].name == "table" and rec.ranking[1].via == "kernel"
    # Classes without exemplars rank after both, by their prototype match.
    assert all(c.via == "prototype" for c in rec.ranking[2:])
    assert rec.ranking[2].score > rec.ranking[1].score
    # Naming channels asks for the nearest-neighbour fusion.
    assert recognize(query, exemplars=ex, channels=["h"]).ranking[0].via == "b3"
    back = ExemplarSet.load(ex.save(tmp_path / "ex.json"))
    assert back.classifier is not None and back.classifier.gamma == kc.gamma
    np.testing.assert_array_equal(back.classifier.coef, kc.coef)
    assert recognize(query, exemplars=back).ranking[0].score == pytest.approx(
        rec.ranking[0].score)
    assert back.without("a1").classifier is None  # its coefficients belong to a1 too
    # Bad files name the file and what is wrong.
    d = json.loads((tmp_path / "ex.json").read_text())
    d["classifier"]["coef"] = d["classifier"]["coef"][:-1]
    (tmp_path / "bad.json").write_text(json.dumps(d))
    with pytest.raises(InvalidInputError, match=r"bad\.json.*5 coefficient rows for 6"):
        ExemplarSet.load(tmp_path / "bad.json")
    del d["classifier"]["gamma"]
    (tmp_path / "bad2.json").write_text(json.dumps(d))
    with pytest.raises(InvalidInputError, match=r"bad2\.json: classifier: missing field 'gamma'"):
        ExemplarSet.load(tmp_path / "bad2.json")


def test_bad_fits_and_classifiers() -> None:
    dist, classes = _points()
    with pytest.raises(InvalidInputError, match="at least two members"):
        fit_kernel_classifier(dist, classes, [0])
    with pytest.raises(InvalidInputError, match="two classes"):
        fit_kernel_classifier(dist, classes, [0, 1, 2])
    with pytest.raises(InvalidInputError, match="no distances for channel.*'nope'"):
        fit_kernel_classifier(dist, classes, channels=["nope"])
    with pytest.raises(InvalidInputError, match="positive"):
        fit_kernel_classifier(dist, classes, gammas=(0.0,))
    with pytest.raises(InvalidInputError, match="one scale per channel"):
        KernelClassifier(("h",), np.ones(2), 1.0, 0.1, ("a", "b"), np.zeros((3, 2)))
    kc = fit_kernel_classifier(dist, classes)
    with pytest.raises(InvalidInputError, match="expected distances of shape"):
        kc.decision(np.zeros((3, 1)))
