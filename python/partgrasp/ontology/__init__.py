"""The class ontology: annotated prototype part graphs, one per object class (paper §III-A).

A prototype is a small graph whose nodes are the parts a class is made of (a table: a top and four
legs), each with a semantic *tag* (``top``, ``leg``) and predefined geometric attributes that the
matcher compares with the parts of a segmented object: the part's share of the surface
(``area``), its elongation (ratio of its two largest PCA extents) and its mean normalised integral
geodesic ``mu`` (0 at the centre of the shape, 1 at its extremities). The ontology also declares
*equivalent parts* (the four legs of a table), which the manipulation planner may substitute for
one another, and the genus the class usually has (a cup's handle makes it genus 1).

The package ships one file per SHREC'07 class in ``partgrasp/ontology/classes``. Users add classes
(or replace shipped ones) with their own files of the same format; see :func:`load_ontology`.

File format (TOML, one class per file)
--------------------------------------
::

    format = "partgrasp-ontology"      # required, identifies the file
    version = 1                        # required
    name = "table"                     # the class name (unique in an ontology)
    description = "A table: a flat top on four legs."
    tags = ["top", "leg"]              # the vocabulary; every part's tag must be in it
    genus = 0                          # optional: usual genus of the class's surfaces
    edges = [["top", "leg1"], ...]     # adjacency between part ids; an optional third entry
                                       # is the number of junctions (2 for a cup's handle)
    [parts]                            # part id = tag and attributes (all three required)
    top  = { tag = "top", area = 0.5, elongation = 1.4, mu = 0.15 }
    leg1 = { tag = "leg", area = 0.125, elongation = 8, mu = 0.75 }
    [equivalence]                      # optional: name = the part ids that may stand in for
    leg = ["leg1", "leg2", "leg3", "leg4"]   # one another; a part is in at most one class

Errors name the file and the entry (``table.toml: parts.leg3.tag 'foot' is not in tags``).
"""

from __future__ import annotations

import sys
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from partgrasp._validation import frozen
from partgrasp.errors import InvalidInputError

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

__all__ = [
    "ATTRIBUTES",
    "Ontology",
    "OntologyError",
    "PrototypeGraph",
    "default_ontology",
    "load_ontology",
    "load_prototype",
    "on_loop",
]

ATTRIBUTES: tuple[str, ...] = ("area", "elongation", "mu")
"""Node attributes every prototype part declares, in the column order of
:attr:`PrototypeGraph.attributes`."""

FORMAT = "partgrasp-ontology"
VERSION = 1


class OntologyError(InvalidInputError):
    """An ontology file or entry is malformed; the message names the file and the entry."""


@dataclass(frozen=True)
class PrototypeGraph:
    """One class's annotated prototype part graph.

    Attributes
    ----------
    name : str
        Class name.
    description : str
        One line for people.
    tags : tuple of str
        The class's tag vocabulary.
    part_ids : tuple of str
        Node ids, in node order.
    part_tags : tuple of str
        Tag of each node.
    adjacency : (k, k) float
        Symmetric adjacency; entries count junctions (1 for an ordinary edge).
    attributes : (k, 3) float
        ``area``, ``elongation``, ``mu`` of each node (:data:`ATTRIBUTES`).
    equivalence : dict of str to tuple of str
        Equivalence classes of parts: name → part ids.
    genus : int
        Usual genus of the class's surfaces.
    source : str
        File the prototype was read from.
    loop_parts : tuple of str
        Parts declared ``loop = true``: parts that close a loop of the part graph (a cup's
        handle joins the body twice). Recognition gives such a part only to an object part on a
        loop of the object's part graph (:func:`on_loop`), and none when the object has no loop.
    """

    name: str
    description: str
    tags: tuple[str, ...]
    part_ids: tuple[str, ...]
    part_tags: tuple[str, ...]
    adjacency: np.ndarray
    attributes: np.ndarray
    equivalence: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    genus: int = 0
    source: str = ""
    loop_parts: tuple[str, ...] = ()

    @property
    def n_parts(self) -> int:
        return len(self.part_ids)

    def equivalence_class(self, part_id: str) -> str:
        """The equivalence class of a part (its tag when the file puts it in none)."""
        for name, members in self.equivalence.items():
            if part_id in members:
                return name
        return self.part_tags[self.part_ids.index(part_id)]

    def equivalents(self, part_id: str) -> tuple[str, ...]:
        """The other part ids equivalent to ``part_id`` (empty when it has none)."""
        for members in self.equivalence.values():
            if part_id in members:
                return tuple(m for m in members if m != part_id)
        return ()


def _fail(where: str, message: str) -> OntologyError:
    return OntologyError(f"{where}: {message}")


def _number(value: Any, where: str, *, positive: bool = False, unit: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise _fail(where, f"must be a number, got {value!r}")
    x = float(value)
    if not np.isfinite(x):
        raise _fail(where, f"must be finite, got {value!r}")
    if positive and x <= 0:
        raise _fail(where, f"must be positive, got {value!r}")
    if unit and not 0.0 <= x <= 1.0:
        raise _fail(where, f"must be in [0, 1], got {value!r}")
    return x


def on_loop(adjacency: np.ndarray) -> np.ndarray:
    """Which nodes of a part graph lie on a loop.

    Entries count junctions, so a loop is a double edge (a cup's handle joined twice to one body
    part) or a cycle of simple edges (a handle joined to a body cut in two). A node is on a loop
    iff it has an edge of multiplicity ≥ 2 or an edge that is not a bridge (its ends stay
    connected without it).

    Parameters
    ----------
    adjacency : (k, k) float

    Returns
    -------
    (k,) bool
    """
    a = np.asarray(adjacency, dtype=np.float64) > 0
    mult = np.asarray(adjacency, dtype=np.float64)
    k = a.shape[0]
    out = np.zeros(k, dtype=bool)
    for i in range(k):
        for j in range(i + 1, k):
            if not a[i, j]:
                continue
            if mult[i, j] >= 2:
                out[i] = out[j] = True
                continue
            # Is j reachable from i without the edge i-j? (part graphs have a handful of nodes)
            seen = {i}
            stack = [i]
            while stack:
                u = stack.pop()
                for v in np.flatnonzero(a[u]):
                    if (u, v) in ((i, j), (j, i)) or v in seen:
                        continue
                    seen.add(int(v))
                    stack.append(int(v))
            if j in seen:
                out[i] = out[j] = True
    return out


def _parse(data: Mapping[str, Any], where: str) -> PrototypeGraph:
    known = {"format", "version", "name", "description", "tags", "genus", "edges", "parts",
             "equivalence"}
    unknown = sorted(set(data) - known)
    if unknown:
        raise _fail(where, f"unknown key(s) {', '.join(unknown)}")
    if data.get("format") != FORMAT:
        raise _fail(where, f"format must be {FORMAT!r}, got {data.get('format')!r}")
    if data.get("version") != VERSION:
        raise _fail(where, f"version {data.get('version')!r} is not supported (expected {VERSION})")
    name = data.get("name")
    if not isinstance(name, str) or not name.strip():
        raise _fail(where, "name must be a non-empty string")
    tags = data.get("tags")
    if not isinstance(tags, list) or not tags or not all(isinstance(t, str) and t for t in tags):
        raise _fail(where, "tags must be a non-empty list of strings")
    if len(set(tags)) != len(tags):
        raise _fail(where, "tags lists a tag twice")
    parts = data.get("parts")
    if not isinstance(parts, Mapping) or not parts:
        raise _fail(where, "the prototype is missing: [parts] must define at least one part")
    ids: list[str] = []
    ptags: list[str] = []
    attrs: list[list[float]] = []
    for pid, spec in parts.items():
        w = f"parts.{pid}"
        if not isinstance(spec, Mapping):
            raise _fail(where, f"{w} must be a table {{ tag = ..., area = ..., ... }}")
        extra = sorted(set(spec) - {"tag", "loop", *ATTRIBUTES})
        if extra:
            raise _fail(where, f"{w} has unknown key(s) {', '.join(extra)}")
        for key in ("tag", *ATTRIBUTES):
            if key not in spec:
                raise _fail(where, f"{w}.{key} is missing")
        if spec["tag"] not in tags:
            raise _fail(where, f"{w}.tag {spec['tag']!r} is not in tags ({', '.join(tags)})")
        if not isinstance(spec.get("loop", False), bool):
            raise _fail(where, f"{w}.loop must be true or false, got {spec['loop']!r}")
        ids.append(pid)
        ptags.append(spec["tag"])
        attrs.append([
            _number(spec["area"], f"{where}: {w}.area", unit=True),
            _number(spec["elongation"], f"{where}: {w}.elongation", positive=True),
            _number(spec["mu"], f"{where}: {w}.mu", unit=True),
        ])
    index = {pid: i for i, pid in enumerate(ids)}
    adjacency = np.zeros((len(ids), len(ids)))
    edges = data.get("edges", [])
    if not isinstance(edges, list):
        raise _fail(where, "edges must be a list of [part, part] or [part, part, junctions]")
    for k, edge in enumerate(edges):
        w = f"edges[{k}]"
        if not isinstance(edge, list) or len(edge) not in (2, 3):
            raise _fail(where, f"{w} must be [part, part] or [part, part, junctions], got {edge!r}")
        a, b = edge[0], edge[1]
        for end in (a, b):
            if end not in index:
                raise _fail(where, f"{w} names a missing part {end!r}")
        if a == b:
            raise _fail(where, f"{w} joins {a!r} to itself")
        mult = _number(edge[2], f"{where}: {w}[2]", positive=True) if len(edge) == 3 else 1.0
        if adjacency[index[a], index[b]]:
            raise _fail(where, f"{w} repeats the edge {a!r}-{b!r}")
        adjacency[index[a], index[b]] = adjacency[index[b], index[a]] = mult
    equivalence: dict[str, tuple[str, ...]] = {}
    seen: dict[str, str] = {}
    eq = data.get("equivalence", {})
    if not isinstance(eq, Mapping):
        raise _fail(where, "[equivalence] must be a table of name = [part ids]")
    for cname, members in eq.items():
        w = f"equivalence.{cname}"
        if not isinstance(members, list) or len(members) < 2:
            raise _fail(where, f"{w} must list at least two part ids")
        for m in members:
            if m not in index:
                raise _fail(where, f"{w} names a missing part {m!r}")
            if m in seen:
                raise _fail(where, f"{w}: part {m!r} is already in equivalence.{seen[m]}")
            seen[m] = cname
        equivalence[cname] = tuple(members)
    genus = data.get("genus", 0)
    if isinstance(genus, bool) or not isinstance(genus, int) or genus < 0:
        raise _fail(where, f"genus must be a non-negative integer, got {genus!r}")
    description = data.get("description", "")
    if not isinstance(description, str):
        raise _fail(where, "description must be a string")
    loop_parts = tuple(pid for pid, spec in parts.items() if spec.get("loop", False))
    cyclic = on_loop(adjacency)
    for pid in loop_parts:
        if not cyclic[index[pid]]:
            raise _fail(where, f"parts.{pid} is declared loop = true but lies on no loop of the "
                               f"prototype's edges (a double edge or a cycle)")
    return PrototypeGraph(
        name=name, description=description, tags=tuple(tags), part_ids=tuple(ids),
        part_tags=tuple(ptags), adjacency=frozen(adjacency, np.float64),
        attributes=frozen(np.asarray(attrs), np.float64), equivalence=equivalence, genus=genus,
        source=where, loop_parts=loop_parts,
    )


def load_prototype(path: str | Path) -> PrototypeGraph:
    """Read and validate one ontology file.

    Raises
    ------
    OntologyError
        For an unreadable file, a TOML syntax error, or any malformed entry; the message names the
        file and the entry.
    """
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise OntologyError(f"{path}: cannot read ontology file: {exc.strerror}") from None
    except tomllib.TOMLDecodeError as exc:
        raise OntologyError(f"{path}: not valid TOML: {exc}") from None
    return _parse(data, path.name)


class Ontology(Mapping[str, PrototypeGraph]):
    """A set of class prototypes, by class name.

    Parameters
    ----------
    prototypes : iterable of PrototypeGraph
        Class names must be unique.
    """

    def __init__(self, prototypes: Iterable[PrototypeGraph]) -> None:
        self._classes: dict[str, PrototypeGraph] = {}
        for p in prototypes:
            if p.name in self._classes:
                raise OntologyError(
                    f"{p.source}: class {p.name!r} is already defined by {self._classes[p.name].source}"
                )
            self._classes[p.name] = p
        if not self._classes:
            raise OntologyError("an ontology needs at least one class")

    def __getitem__(self, name: str) -> PrototypeGraph:
        try:
            return self._classes[name]
        except KeyError:
            raise KeyError(f"no class {name!r} in the ontology ({', '.join(self)})") from None

    def __iter__(self) -> Iterator[str]:
        return iter(self._classes)

    def __len__(self) -> int:
        return len(self._classes)

    def __repr__(self) -> str:
        return f"Ontology({', '.join(self)})"

    def with_classes(self, prototypes: Iterable[PrototypeGraph]) -> Ontology:
        """A new ontology where ``prototypes`` add classes or replace same-named ones."""
        merged = dict(self._classes)
        for p in prototypes:
            merged[p.name] = p
        return Ontology(merged.values())

    def subset(self, names: Iterable[str]) -> Ontology:
        """The ontology restricted to ``names`` (each must exist)."""
        return Ontology(self[n] for n in names)


def _files(folder: Path) -> list[Path]:
    if not folder.is_dir():
        raise OntologyError(f"{folder}: not a folder of ontology files")
    files = sorted(folder.glob("*.toml"))
    if not files:
        raise OntologyError(f"{folder}: holds no *.toml ontology files")
    return files


def default_ontology() -> Ontology:
    """The shipped ontology: one prototype per SHREC'07 class (20 classes)."""
    folder = resources.files("partgrasp.ontology") / "classes"
    return Ontology(load_prototype(Path(str(folder / f.name))) for f in _files(Path(str(folder))))


def load_ontology(*paths: str | Path, include_default: bool = True) -> Ontology:
    """The default ontology extended (or replaced) by user files or folders of files.

    Parameters
    ----------
    *paths : path
        ``.toml`` files or folders of them. A user class with the name of a shipped one replaces it.
    include_default : bool
        Start from :func:`default_ontology` (True) or from the user files alone.
    """
    user: list[PrototypeGraph] = []
    for p in map(Path, paths):
        user.extend(load_prototype(f) for f in (_files(p) if p.is_dir() else [p]))
    if include_default:
        return default_ontology().with_classes(user)
    return Ontology(user)
