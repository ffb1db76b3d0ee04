"""Whole-shape descriptors (partgrasp.descriptors) and the nested channel choice of recognition."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import trimesh

from partgrasp.descriptors import (
    DESCRIPTOR_NAMES,
    axial_descriptors,
    compute_descriptors,
    cotangent_laplacian,
    descriptor_distance,
    global_scalars,
    spectral_descriptors,
)
from partgrasp.errors import InvalidInputError
from partgrasp.objects import make_object
from partgrasp.recognition import (
    ExemplarSet,
    PartGraph,
    channel_distances,
    fit_kernel_classifier,
    intrinsic_descriptors,
    intrinsic_descriptors_of,
    recognize,
    select_channels,
)


def _rotation(seed: int) -> np.ndarray:
    q, _ = np.linalg.qr(np.random.default_rng(seed).normal(size=(3, 3)))
    return q * np.sign(np.linalg.det(q))


def test_descriptors_are_invariant_to_pose_and_scale() -> None:
    mesh = make_object("plier", seed=3, resolution=16).to_mesh()
    v, f = mesh.vertices, mesh.faces
    moved = 3.7 * v @ _rotation(1).T + np.array([5.0, -2.0, 1.0])
    a, b = compute_descriptors(v, f), compute_descriptors(moved, f)
    assert set(a) == set(DESCRIPTOR_NAMES)
    for name in DESCRIPTOR_NAMES:
        assert descriptor_distance(name, a[name], b[name]) < 1e-6, name
    for name in ("g2", "g2_area", "ecc_hist", "gps_d2"):
        assert a[name].sum() == pytest.approx(1.0)
    assert a["hks_hist"].sum() == pytest.approx(4.0)  # four time scales, one histogram each


def test_shape_dna_of_a_sphere_follows_its_spectrum() -> None:
    """On the unit-area sphere λ = l(l+1)·4π with multiplicity 2l+1, so λ_i / (4π i) is
    2, 1, 2/3 for l = 1 and 6/4 ... 6/8 for l = 2 (Reuter et al. 2006 use the same check)."""
    tm = trimesh.creation.icosphere(subdivisions=4)
    dna = spectral_descriptors(np.asarray(tm.vertices), np.asarray(tm.faces), k=8)["shape_dna"]
    expected = np.array([2 / i for i in (1, 2, 3)] + [6 / i for i in (4, 5, 6, 7, 8)])
    np.testing.assert_allclose(dna, expected, rtol=0.02)


def test_cotangent_laplacian_kills_constants_and_is_symmetric() -> None:
    tm = trimesh.creation.icosphere(subdivisions=2)
    L, mass = cotangent_laplacian(np.asarray(tm.vertices), np.asarray(tm.faces))
    np.testing.assert_allclose(L @ np.ones(L.shape[0]), 0.0, atol=1e-10)
    assert abs(L - L.T).max() < 1e-12
    assert mass.sum() == pytest.approx(tm.area)


def test_genus_comes_from_the_euler_characteristic() -> None:
    torus = make_object("torus").to_mesh()
    sphere = make_object("sphere").to_mesh()
    assert global_scalars(torus.vertices, torus.faces)[0] == 1.0
    assert global_scalars(sphere.vertices, sphere.faces)[0] == 0.0


def test_axial_share_sees_surfaces_of_revolution() -> None:
    """A cone and a torus are surfaces of revolution (share 1, whatever their inertia: a cone's
    is near isotropic, so its principal axes are arbitrary and only the axis fitted to the
    normals finds it); a cup's handle is the non-symmetric rest; a plier has almost nothing
    round."""
    def share(v: np.ndarray, f: np.ndarray) -> float:
        return float(axial_descriptors(v, f)["axial"][0])

    cone = trimesh.creation.cone(radius=1.0, height=2.0, sections=64)
    assert share(np.asarray(cone.vertices), np.asarray(cone.faces)) > 0.98
    torus = make_object("torus", resolution=16).to_mesh()
    assert share(torus.vertices, torus.faces) > 0.98
    cup = make_object("cup", resolution=16).to_mesh()
    assert 0.8 < share(cup.vertices, cup.faces) < 0.995
    plier = make_object("plier", resolution=16).to_mesh()
    assert share(plier.vertices, plier.faces) < 0.25


def test_axial_profile_has_no_up() -> None:
    """A cone's radius profile grows one way; upside down it is the same shape."""
    cone = trimesh.creation.cone(radius=1.0, height=2.0, sections=64)
    v, f = np.asarray(cone.vertices), np.asarray(cone.faces)
    a = axial_descriptors(v, f)["axial_profile"]
    b = axial_descriptors(v * np.array([1.0, -1.0, -1.0]), f)["axial_profile"]
    assert abs(a[0] - a[-1]) > 0.5  # not flat: the apex end is narrow
    assert descriptor_distance("axial_profile", a, b) < 0.02
    assert descriptor_distance("axial_profile", a, a[::-1]) == 0.0


@pytest.mark.slow
def test_intrinsic_descriptors_of_computes_what_the_full_set_would() -> None:
    mesh = make_object("cup", resolution=16).to_mesh()
    full = intrinsic_descriptors(mesh)
    some = intrinsic_descriptors_of(mesh, ["axial", "axial_profile", "scalars"])
    assert set(some) == {"axial", "axial_profile", "scalars"}
    for name, value in some.items():
        np.testing.assert_array_equal(value, full[name])
    with pytest.raises(InvalidInputError, match="unknown descriptor.*nope"):
        intrinsic_descriptors_of(mesh, ["nope"])


# -- the nested choice of channels ----------------------------------------------------------
def _synthetic(n_classes: int = 4, per_class: int = 4, seed: int = 0):
    """Distances of a channel that separates the classes, one that is anti-informative and one
    that is noise."""
    rng = np.random.default_rng(seed)
    y = np.repeat(np.arange(n_classes), per_class)
    same = y[:, None] == y[None, :]
    good = np.where(same, 0.1, 1.0) + rng.uniform(0, 0.05, same.shape)
    bad = np.where(same, 1.0, 0.1) + rng.uniform(0, 0.05, same.shape)
    noise = rng.uniform(0.5, 1.5, same.shape)
    for m in (good, bad, noise):
        np.fill_diagonal(m, 0.0)
    return {"bad": bad, "good": good, "noise": noise}, [f"c{k}" for k in y]


def test_select_channels_keeps_what_separates_the_classes() -> None:
    dist, classes = _synthetic()
    chosen, acc = select_channels(dist, classes)
    assert "good" in chosen and "bad" not in chosen
    assert acc == 1.0
    only_bad, acc_bad = select_channels(dist, classes, candidates=["bad"])
    assert only_bad == ("bad",) and acc_bad == 0.0


def test_select_channels_never_looks_at_a_held_out_model() -> None:
    """Nested cross-validation: the choice made without model q cannot depend on q's data."""
    dist, classes = _synthetic(seed=1)
    q = 5
    members = [i for i in range(len(classes)) if i != q]
    ref = select_channels(dist, classes, members)
    garbled = {k: v.copy() for k, v in dist.items()}
    rng = np.random.default_rng(9)
    for v in garbled.values():
        v[q, :] = rng.uniform(0, 5, v.shape[1])
        v[:, q] = rng.uniform(0, 5, v.shape[0])
    assert select_channels(garbled, classes, members) == ref
    with pytest.raises(InvalidInputError, match="at least two members"):
        select_channels(dist, classes, [0])


def _graph(label: str, desc: dict[str, np.ndarray]) -> PartGraph:
    a = np.array([[0.0, 1.0], [1.0, 0.0]])
    return PartGraph(a, [[0.6, 1.2, 0.2], [0.4, 3.0, 0.6]], 0, label, desc)


def test_recognize_fuses_the_channels_it_is_given(tmp_path: Path) -> None:
    """Same graphs everywhere: only the descriptor channel can tell the classes apart, and
    channel_distances gives what recognize compares."""
    ex = ExemplarSet(
        (_graph("a1", {"h": np.array([1.0, 0.0])}), _graph("a2", {"h": np.array([0.9, 0.1])}),
         _graph("b1", {"h": np.array([0.0, 1.0])}), _graph("b2", {"h": np.array([0.1, 0.9])})),
        ("table", "table", "plier", "plier"))
    query = _graph("q", {"h": np.array([0.2, 0.8])})
    rec = recognize(query, exemplars=ex, channels=["h"])
    assert rec.object_class == "plier" and rec.ranking[0].via == "b2"
    assert recognize(query, exemplars=ex).object_class == "plier"  # default: graph + h
    d = channel_distances(ex, ["graph", "h"])
    assert d["h"][0, 2] == pytest.approx(2.0) and d["h"][2, 0] == pytest.approx(2.0)
    assert np.all(np.diag(d["graph"]) == 0.0)
    chosen = ExemplarSet(ex.graphs, ex.classes, ("h",)).save(tmp_path / "ex.json")
    back = ExemplarSet.load(chosen)
    assert back.channels == ("h",) and back.without("a1").channels == ("h",)
    assert recognize(query, exemplars=back).ranking[0].via == "b2"
    with pytest.raises(InvalidInputError, match="unknown channel 'nope'"):
        recognize(query, exemplars=ex, channels=["nope"])
    with pytest.raises(InvalidInputError, match="at least one"):
        recognize(query, exemplars=ex, channels=[])


@pytest.mark.slow
def test_recognition_benchmark_on_a_folder_of_builtin_objects(tmp_path: Path) -> None:
    """The benchmark's rows on a SHREC-like folder of procedural objects (ids of their classes):
    every mode scores every model, and the nested choice is recorded per model."""
    from partgrasp.benchmarks.recognition import MODES, run_recognition_benchmark, to_markdown
    from partgrasp.benchmarks.segmentation import class_of

    (tmp_path / "off").mkdir()
    layout = {"table": 141, "plier": 201, "cup": 21}
    for name, first in layout.items():
        for k in range(2):
            mesh = make_object(name, seed=k, resolution=16).to_mesh()
            trimesh.Trimesh(mesh.vertices, mesh.faces, process=False).export(
                tmp_path / "off" / f"{first + k}.off")
    result = run_recognition_benchmark(tmp_path, cache=tmp_path / "cache", progress=False,
                                       save_exemplars=tmp_path / "ex.json")
    saved = ExemplarSet.load(tmp_path / "ex.json")
    assert saved.classifier is not None and len(saved) == 6
    assert saved.classifier.channels == saved.channels
    for mode in MODES:
        assert result["results"][mode]["all"]["n_models"] == 6
        assert 0.0 <= result["results"][mode]["all"]["overall"] <= 1.0
    chosen = result["channels_chosen"]["all"]
    assert set(chosen) == {str(first + k) for first in layout.values() for k in range(2)}
    assert all(set(c) <= set(result["settings"]["channels"]) for c in chosen.values())
    assert "axial" not in result["settings"]["channels"]  # the session-3 rows stay as they were
    assert {"axial", "axial_profile"} <= set(result["settings"]["channels_axial"])
    assert all(set(c) <= set(result["settings"]["channels_axial"])
               for c in result["channels_chosen_axial"]["all"].values())
    assert "nested channel choice" in to_markdown(result)
    # The rows come from the distances computed once; they are what recognize itself says.
    graphs = [PartGraph.from_dict(json.loads(p.read_text())["graph"])
              for p in sorted((tmp_path / "cache").glob("*.json"))]
    for g in graphs:
        ex = ExemplarSet(tuple(h for h in graphs if h.label != g.label),
                         tuple(class_of(h.label) for h in graphs if h.label != g.label))
        for mode, names in (("exemplar_all", result["settings"]["channels"]),
                            ("exemplar_nested", result["channels_chosen"]["all"][g.label]),
                            ("exemplar_all_axial", result["settings"]["channels_axial"])):
            assert (recognize(g, exemplars=ex, channels=names).object_class
                    == result["predictions"][mode]["all"][g.label]), (mode, g.label)
        # The kernel rows: the classifier fitted on the other models' distances alone.
        for mode, names in (("exemplar_kernel_all_axial", result["settings"]["channels_axial"]),
                            ("exemplar_kernel_nested_axial",
                             result["channels_chosen_axial"]["all"][g.label])):
            kc = fit_kernel_classifier(channel_distances(ex, names), ex.classes, channels=names)
            assert [kc.gamma, kc.lam] == result["kernel_hyperparameters"][mode]["all"][
                g.label][:2]
            fitted = ExemplarSet(ex.graphs, ex.classes, None, kc)
            assert (recognize(g, exemplars=fitted).object_class
                    == result["predictions"][mode]["all"][g.label]), (mode, g.label)
    # A cache written before the axial descriptors existed is completed, not recomputed.
    entry = tmp_path / "cache" / "21.json"
    d = json.loads(entry.read_text())
    full = d["graph"]["descriptors"].pop("axial")
    d["graph"]["descriptors"].pop("axial_profile")
    entry.write_text(json.dumps(d))
    again = run_recognition_benchmark(tmp_path, cache=tmp_path / "cache", progress=False)
    assert again["predictions"] == result["predictions"]  # cached graphs, deterministic
    np.testing.assert_array_equal(json.loads(entry.read_text())["graph"]["descriptors"]["axial"],
                                  full)
