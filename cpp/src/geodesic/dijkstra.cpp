// SPDX-License-Identifier: BSD-3-Clause
// Dijkstra on the edge graph, optionally with triangle updates (fast marching).
//
// Plain Dijkstra is exact for the edge graph but the edge graph is not the surface: a path must
// zig-zag along edges, which overestimates distances by an amount that depends on the direction
// (metrication error). The triangle update of Kimmel & Sethian (1998) lets a vertex be reached
// through the interior of a triangle whose two other vertices are final; we use the point-source
// form of Novotni & Klein (2002): unfold the triangle, place the virtual source S at the
// intersection of the circles |S−A| = d(A), |S−B| = d(B) on the far side of AB, and accept
// |S−C| when the straight segment S→C crosses AB. That is exact for a point source on a flat
// patch and otherwise a first-order correction; where it does not apply (obtuse triangles,
// inconsistent distances) the edge update remains. Updates only ever lower a distance, so the
// result is never longer than plain Dijkstra's (which only overestimates).
//
// Obtuse angles (Kimmel & Sethian 1998, §"Obtuse triangles"; the same splitting is used by
// Sethian & Vladimirsky's "Fast methods for the Eikonal and related Hamilton-Jacobi equations on
// unstructured meshes", PNAS 97, 2000): at a vertex C whose angle in triangle ABC exceeds 90°,
// the ray that reaches C through AB may come from a direction in which A or B is FARTHER from
// the source than C, so the update through AB is not available when C should become final
// (non-causal) and C is settled by an edge path. The remedy is to unfold the triangles beyond AB
// into the plane of ABC, along the bisector of the angle at C, until a vertex D lands in the
// "acute section" (the directions within 90° of both CA and CB), and to add the virtual
// triangles ACD and DCB: their angles at C are acute, so their updates are causal. The walk is
// done once per obtuse corner at construction; a query treats each virtual triangle like a real
// one (triggered when its second base vertex becomes final).
//
// Optionally (intrinsic_delaunay) all of this runs on the intrinsic Delaunay triangulation of the
// same vertices instead of the input one (intrinsic_delaunay() below): the graph, the wings and
// the unfolding walks then take intrinsic edge lengths, never 3-D positions, since an intrinsic
// edge is a geodesic segment across the input faces, not a chord. This file keeps its own flip
// pass rather than CGAL's (heat.cpp uses CGAL's Intrinsic_Delaunay_triangulation_3 behind the
// heat method) so that the fast-marching core needs no CGAL.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <utility>

#include "partgrasp/common/errors.hpp"
#include "partgrasp/geodesic/geodesic.hpp"
#include "partgrasp/mesh/validation.hpp"

namespace partgrasp::geodesic {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// A final vertex is reopened when a later triangle update lowers its distance by more than this
// relative amount. On obtuse triangles (over half the faces of a decimated scan) a vertex is
// often final, by an edge path, before the second vertex of the triangle that reaches it
// straight across becomes final, so the triangle update used to be lost and the overestimate
// propagated downstream (label-correcting rather than label-setting order; cf. the causality
// discussion of Kimmel & Sethian 1998). Measured on SHREC'07 model 1 at 10K vertices against MMP
// geodesics: max relative error of μ 2.0% -> 1.5% with the pipeline's bases. 1e-4 gives the
// same accuracy as 1e-9 at about half the cost (tiny improvements no longer cascade).
constexpr double kReopen = 1e-4;

// The triangle on one side of half-edge A→B, unfolded into the plane with A at the origin and B
// at (|AB|, 0); its third vertex C lands at (cx, cy), cy > 0. Precomputed at construction so a
// query does no geometry beyond the virtual source.
// 12 bytes: the wings are the largest array a query streams through (two per half-edge), and
// the query is memory-bound, so single precision for the planar coordinates halves its traffic.
// Their rounding (~1e-7 relative) is far below the update's own discretisation error.
//
// The top bit of the vertex word says whether the angle at C is acute (C outside the circle on
// AB as diameter). Then an accepted update is never below min(d(A), d(B)): |SC| < r with
// r = min(|SA|, |SB|) puts C in the part of the disk D(S, r) beyond line AB, whose chord lies
// in AB (A and B are outside the open disk, and the crossing point of S→C must be on AB) and
// which, as a minor segment, lies inside the circle on that chord as diameter, hence inside
// the circle on AB. So a final C at most min(d(A), d(B)) cannot be reopened by this triangle
// and the query skips the update (the usual case: most triangle updates of a query are for
// vertices already final, met again when the last vertex of a triangle becomes final). The
// skip is exact, results do not change.
struct Wing {
  std::uint32_t word;  // the vertex the update is for, | kAcuteBit when the angle at C is acute
  float cx, cy;        // its planar coordinates
  static constexpr std::uint32_t kAcuteBit = 0x80000000u;
  std::int32_t c() const { return static_cast<std::int32_t>(word & ~kAcuteBit); }
  bool acute() const { return (word & kAcuteBit) != 0; }
};

// Relative margin of the acute test (1e-3 of |AB|²): corners within a fraction of a degree of
// 90° count as obtuse, so the float rounding of the planar coordinates and of a virtual
// triangle's |PQ| (which the query reads in single precision) cannot invalidate the bound.
constexpr double kAcuteMargin = 1e-3;

Wing make_wing(std::int32_t c, double ab, double cx, double cy) {
  const float fx = static_cast<float>(cx), fy = static_cast<float>(cy);
  const double px = fx, py = fy;
  // C outside the circle on AB as diameter: (cx − ab/2)² + cy² > (ab/2)².
  const bool acute = px * (px - ab) + py * py > kAcuteMargin * ab * ab;
  return {static_cast<std::uint32_t>(c) | (acute ? Wing::kAcuteBit : 0u), fx, fy};
}

// The wing of C over A→B from |AB| and the squared lengths |AC|², |BC|² alone, so the same code
// serves the input triangulation (lengths from 3-D positions) and the intrinsic one (lengths
// only; its edges are geodesics on the surface, not chords).
Wing unfold(double ab, double ac2, double bc2, std::int32_t c) {
  const double cx = (ac2 - bc2 + ab * ab) / (2 * ab);
  // Validation rejects zero-area faces, so cy > 0 up to round-off; clamp the round-off.
  const double cy = std::sqrt(std::max(0.0, ac2 - cx * cx));
  return make_wing(c, ab, cx, cy);
}

Wing unfold(const Eigen::Vector3d& A, const Eigen::Vector3d& B, const Eigen::Vector3d& C,
            std::int32_t c) {
  return unfold((B - A).norm(), (C - A).squaredNorm(), (C - B).squaredNorm(), c);
}

// A virtual triangle (C; P, Q) of an obtuse corner C, stored under base vertex P: the other base
// vertex Q, |PQ| in the unfolding, and C's planar coordinates with P at the origin and Q on +x.
// When P–Q is also a real edge (the last triangle of the unfolding strip has it), `far` is the
// triangle beyond it, away from C, unfolded on its own side like a real edge's second wing, so
// the far-side test (fictitious_source) applies; otherwise far.cy is 0 and the test is skipped.
struct VirtualWing {
  std::int32_t other;
  float ab;
  Wing w;
  Wing far;
};

// An obtuse corner's unfolding walk crosses at most this many triangles. Angles within a degree
// or two of 180° (slivers of decimated meshes) have a section too narrow to reach in a bounded
// strip, and keep the edge fallback; far unfoldings would also drift from the surface on curved
// meshes (the development is exact only for the strip itself). On the brick-pattern test slab
// (171° angles) 12 steps leave 0.01% error against 0.4% for the fallback.
constexpr int kMaxUnfoldSteps = 12;
// Also measured and dropped (session 8): refusing a virtual triangle whose development is
// stretched (planar |CD| over the chord |CD| above 1.05; 1.083 at SHREC'07 bearing 344's worst
// corner, a 170.4° angle whose 5-step strip is a fan round one vertex). Bearing 344 went only
// from 6.55% to 6.31%: the same fan's real triangles then carry the error, each update 1.6-5.5%
// short even from exact distances (hub angle sum 332°, far-side ratios below 1). Refusing real
// updates at near-straight corners (apex angle over 170° or 175°) is far worse (141 at 10K:
// 8.2%, 8.3%): those slivers' updates are needed. So is refusing the non-causal ones alone
// (obtuse C, |SC| < max(d(A), d(B))): 141 at 10K 9.2%, 101 at 10K 7.8%.
// What does fix it (session 9) is removing the slivers instead: on the intrinsic Delaunay
// triangulation (intrinsic_delaunay, below) bearing 344 is 0.40% and 141 at 10K 0.60%.

// Distance at C through the triangle from final distances da at A and db at B (|AB| = ab), or
// +inf when the unfolded straight ray from the virtual source does not enter C through AB.
double unfold_update(const Wing& w, double ab, double da, double db) {
  if (!(w.cy > 0)) return kInf;
  // Virtual source S below AB. No intersection means |da − db| > |AB|: the two distances are
  // not consistent with a single straight front through this edge.
  const double sx = (da * da - db * db + ab * ab) / (2 * ab);
  const double sy2 = da * da - sx * sx;
  if (sy2 < 0) return kInf;
  const double sy = -std::sqrt(sy2);
  // Where S→C crosses y = 0; the update holds only if that is on the segment AB.
  const double cx = w.cx, cy = w.cy;
  const double x = sx + (-sy / (cy - sy)) * (cx - sx);
  if (x < 0 || x > ab) return kInf;
  const double dx = cx - sx, dy = cy - sy;
  return std::sqrt(dx * dx + dy * dy);
}

// Far-side test of a triangle update through edge AB (Surazhsky et al. 2005 keep, for every
// window of an edge, the source it comes from and propagate it only where it is visible; the
// point-source update keeps no such record, so it is checked here). Any two final distances
// d(A), d(B) with |d(A) − d(B)| <= |AB| define a virtual source S, but S is a real (unfolded)
// source only if the front that reached A and B came from S across the triangle ABD on the far
// side of AB. Then D, if it lies inside the unfolded triangle S A B, is on a straight ray from
// S to AB and its distance is at most |SD| (up to the solver's own error). Where A and B were
// reached round different sides of a feature (the long edges of decimated meshes), S is
// fictitious, |SC| can be far shorter than any path, and D is much farther than |SD|: on
// SHREC'07 table 141 at 10K vertices an edge of 0.90 gave 0.769 for a vertex at exact distance
// 0.951 (MMP), with d(D) >= 0.76 against |SD| = 0.38. The update is refused when d(D), final
// or tentative, exceeds (1 + kFarSideTolerance)·|SD|; the edge update stays. Measured on
// SHREC'07 1 and 141 at 10K and cup 24 (all 32 pipeline bases, every update with D inside):
// d(D)/|SD| is at most 1.013-1.023 at the 99.9th percentile where the update is not too short,
// and about 2 at the table's fictitious sources, so 10% separates the two with margin on both
// sides. A virtual triangle (obtuse corner) is tested when its base is a real edge (then it has
// a far-side triangle); otherwise its base crosses the surface and there is none.
//
// Only D inside S A B is tested. A generalisation was measured and dropped (session 8): when D is
// outside, the ray from S to A or B may still cross triangle ABD, leaving it through edge B–D or
// A–D at X, and a real S gives d(X) <= |SX| while d(X) >= d(D) − |XD| (1-Lipschitz), so
// d(D) − |XD| > 1.1·|SX| also marks S fictitious. With exact (MMP) inputs on table 141 at 10K
// (3 of its bases) it flags half of the updates over 5% short and under 0.05% of those within
// 0.3%, but in the solver the refused updates leave longer paths: 141 at 10K mean 0.307% ->
// 0.337%, max unchanged; cup 24 max 0.69% -> 0.97%, human 22 0.48% -> 0.56% (1.5 in place of
// 1.1: 141's mean 0.316%, 22 and 24 unchanged). 141's max, 1.998%, is set by one update through
// a 177.8° sliver: its far apex is consistent with S (d(D)/|SD| = 0.98), but C's exact distance,
// 1.246, exceeds both base vertices' (1.164, 0.809), so C lies on the cut locus, where the
// point-source update is short by 19% even from exact inputs and no far-side test sees it.
constexpr double kFarSideTolerance = 0.1;

bool fictitious_source(const Wing& far, double ab, double da, double db, double dd) {
  const double sx = (da * da - db * db + ab * ab) / (2 * ab);
  const double sy = -std::sqrt(std::max(0.0, da * da - sx * sx));
  // The far wing was unfolded on its own side (y > 0); mirror it to S's side.
  const double px = far.cx, py = -static_cast<double>(far.cy);
  // Strictly inside the triangle A = (0, 0), B = (ab, 0), S: the same sign of all three edges.
  auto side = [](double ax, double ay, double bx, double by, double x, double y) {
    return (bx - ax) * (y - ay) - (by - ay) * (x - ax);
  };
  const double s1 = side(0, 0, ab, 0, px, py);
  const double s2 = side(ab, 0, sx, sy, px, py);
  const double s3 = side(sx, sy, 0, 0, px, py);
  const bool inside = (s1 < 0 && s2 < 0 && s3 < 0) || (s1 > 0 && s2 > 0 && s3 > 0);
  return inside && dd > (1 + kFarSideTolerance) * std::hypot(px - sx, py - sy);
}

// Intrinsic Delaunay triangulation of the mesh's own vertex set by edge flips (Bobenko &
// Springborn 2007, "A discrete Laplace-Beltrami operator for simplicial surfaces", Discrete
// Comput. Geom. 38; the flip algorithm of Fisher, Springborn, Schröder & Bobenko 2007, and the
// data layout of Sharp, Soliman & Crane 2019, "Navigating intrinsic triangulations", ACM TOG
// 38(4)). Fast marching's error comes from obtuse and sliver triangles: an update through a
// sliver unfolds a strip that is nearly degenerate, and a fan of slivers round a cone vertex
// (SHREC'07 bearing 344, hub vertex 55) makes every update there short even from exact inputs.
// Flipping an edge of the polyhedral surface intrinsically replaces it by the other diagonal of
// the quad its two triangles form when unfolded into the plane: a straight segment in that
// development, so a geodesic on the same surface; the vertices do not move, the surface and its
// exact geodesics do not change, and distances at the original vertices are read off directly.
//
// Everything is edge lengths: slot h = 3f + k is the half-edge faces[f][k] → faces[f][k+1], its
// length len[h], its opposite twin[h]. An edge is Delaunay when the two angles opposite it sum to
// at most π, i.e. cot α + cot β >= 0 (the cotan weight is non-negative). A non-Delaunay edge is
// always flippable (its unfolded quad is convex), and each flip lowers the Dirichlet energy of
// every piecewise-linear function, so the loop terminates (Rippa 1990, "Minimal roughness
// property of the Delaunay triangulation", CAGD 7, for the plane; Bobenko & Springborn and
// Fisher et al. 2007 for intrinsic triangulations).
//
// An intrinsic triangulation may have multi-edges (two edges between the same vertices, e.g.
// flipping an edge at a degree-3 vertex joins two vertices already joined) and self-adjacent
// faces. The solver's graph is keyed by
// vertex pairs (one edge per pair, two wings per edge), so a flip that would create either is
// refused and the edge stays; the result is then Delaunay except at those edges (counted).
struct IntrinsicTriangulation {
  Faces faces;              // (m, 3), the same orientation as the input
  std::vector<double> len;  // len[3f + k]: length of faces(f, k) → faces(f, (k + 1) % 3)
  Index flips = 0;          // edges flipped
  Index refused = 0;        // flips refused (multi-edge); an edge re-queued may count again
};

// Below this (dimensionless) cotan sum an edge counts as non-Delaunay. Four cocircular vertices
// give 0 up to round-off; without a margin such a quad could be flipped back and forth.
constexpr double kDelaunayTolerance = 1e-10;

IntrinsicTriangulation intrinsic_delaunay(const std::vector<Eigen::Vector3d>& points,
                                          const FaceRef& faces) {
  const Index m = faces.rows();
  const auto n = static_cast<std::uint64_t>(points.size());
  IntrinsicTriangulation t;
  t.faces = faces;
  t.len.resize(static_cast<std::size_t>(3 * m));
  std::vector<Index> twin(static_cast<std::size_t>(3 * m), -1);
  auto vert = [&](Index h) { return t.faces(h / 3, h % 3); };
  auto next = [](Index h) { return 3 * (h / 3) + (h % 3 + 1) % 3; };
  {
    // Twins by sorting the half-edges on their undirected edge: a closed manifold has each edge
    // in exactly two faces (validated), so the two entries of an edge are adjacent after the
    // sort (one pass, no search per half-edge).
    std::vector<std::pair<std::uint64_t, Index>> und(static_cast<std::size_t>(3 * m));
    for (Index h = 0; h < 3 * m; ++h) {
      const Index a = vert(h), b = vert(next(h));
      und[h] = {static_cast<std::uint64_t>(std::min(a, b)) * n +
                    static_cast<std::uint64_t>(std::max(a, b)),
                h};
      t.len[h] = (points[a] - points[b]).norm();
    }
    std::sort(und.begin(), und.end());
    for (std::size_t i = 0; i + 1 < und.size(); i += 2) {
      twin[und[i].second] = und[i + 1].second;
      twin[und[i + 1].second] = und[i].second;
    }
  }
  // Whether edge u–w exists: walk the half-edges out of u (the twin of the one coming into u in
  // the same face is the next one out). Vertex degrees are small, so the walk is cheaper than
  // keeping a hash set of the edges up to date (with the one-sort twins and the wings from slot
  // lengths, the flip pass went from 12-17 to 8-10 ms at 10K vertices).
  auto adjacent = [&](Index out_of_u, Index w) {
    Index h = out_of_u;
    do {
      if (vert(next(h)) == w) return true;
      h = twin[next(next(h))];
    } while (h != out_of_u);
    return false;
  };

  // C in the plane with A = (0, 0), B = (ab, 0), C above: x and y from |AC| = ac, |BC| = bc.
  auto place = [](double ab, double ac, double bc) {
    const double x = (ac * ac - bc * bc + ab * ab) / (2 * ab);
    return Eigen::Vector2d(x, std::sqrt(std::max(0.0, ac * ac - x * x)));
  };
  // cot of the angle at C opposite AB in that placement: CA·CB / |CA × CB|.
  auto cot_at = [](double ab, const Eigen::Vector2d& c) {
    return (-c.x() * (ab - c.x()) + c.y() * c.y()) / (ab * c.y());
  };

  std::vector<Index> queue(static_cast<std::size_t>(3 * m));
  for (Index h = 0; h < 3 * m; ++h) queue[h] = h;
  std::vector<char> queued(static_cast<std::size_t>(3 * m), 1);
  while (!queue.empty()) {
    const Index h = queue.back();
    queue.pop_back();
    queued[h] = 0;
    const Index tw = twin[h];
    queued[tw] = 0;  // the same edge
    const Index h_bc = next(h), h_ca = next(h_bc), h_ad = next(tw), h_db = next(h_ad);
    const Index a = vert(h), b = vert(h_bc), c = vert(h_ca), d = vert(h_db);
    const double lab = t.len[h], lbc = t.len[h_bc], lca = t.len[h_ca];
    const double lad = t.len[h_ad], ldb = t.len[h_db];
    const Eigen::Vector2d pc = place(lab, lca, lbc);
    // D from the twin's side (B→A→D counter-clockwise), mirrored below AB.
    const Eigen::Vector2d pd_up = place(lab, lad, ldb);
    const Eigen::Vector2d pd(pd_up.x(), -pd_up.y());
    if (!(cot_at(lab, pc) + cot_at(lab, pd_up) < -kDelaunayTolerance)) continue;
    if (c == d || adjacent(h_ca, d)) {
      ++t.refused;
      continue;
    }
    const double lcd = (pc - pd).norm();
    // Old twins of the four outer half-edges, before the two faces are rewritten.
    const Index t_bc = twin[h_bc], t_ca = twin[h_ca], t_ad = twin[h_ad], t_db = twin[h_db];
    const Index f0 = h / 3, f1 = tw / 3;
    // Quad a→d→b→c (counter-clockwise); the new faces (c, a, d) and (d, b, c).
    t.faces.row(f0) << c, a, d;
    t.faces.row(f1) << d, b, c;
    const Index n0 = 3 * f0, n1 = 3 * f1;
    const Index outer[4] = {n0, n0 + 1, n1, n1 + 1};
    const Index outer_twin[4] = {t_ca, t_ad, t_db, t_bc};
    const double outer_len[4] = {lca, lad, ldb, lbc};
    for (int i = 0; i < 4; ++i) {
      t.len[outer[i]] = outer_len[i];
      twin[outer[i]] = outer_twin[i];
      twin[outer_twin[i]] = outer[i];
    }
    t.len[n0 + 2] = t.len[n1 + 2] = lcd;
    twin[n0 + 2] = n1 + 2;
    twin[n1 + 2] = n0 + 2;
    ++t.flips;
    // Only the four edges of the quad can have stopped being Delaunay.
    for (const Index o : outer)
      if (!queued[o] && !queued[twin[o]]) {
        queued[o] = 1;
        queue.push_back(o);
      }
  }
  return t;
}

// Edge lengths and corner products for the solver's precomputation: from the 3-D positions on
// the input triangulation (bit-identical to the solver before the intrinsic option), from the
// intrinsic lengths on the intrinsic Delaunay triangulation (where an edge is not a chord).
struct Metric {
  const std::vector<Eigen::Vector3d>* points = nullptr;  // extrinsic when set
  std::function<double(Index, Index)> length;            // intrinsic otherwise
  double len(Index a, Index b) const {
    return points ? ((*points)[a] - (*points)[b]).norm() : length(a, b);
  }
  double len2(Index a, Index b) const {
    if (points) return ((*points)[a] - (*points)[b]).squaredNorm();
    const double l = length(a, b);
    return l * l;
  }
  // (A − C)·(B − C); on an intrinsic triangle (C, A, B) by the law of cosines.
  double dot(Index c, Index a, Index b) const {
    if (points) return ((*points)[a] - (*points)[c]).dot((*points)[b] - (*points)[c]);
    return 0.5 * (len2(c, a) + len2(c, b) - len2(a, b));
  }
  Wing unfold(Index a, Index b, Index c) const {
    return points ? partgrasp::geodesic::unfold((*points)[a], (*points)[b], (*points)[c],
                                                static_cast<std::int32_t>(c))
                  : partgrasp::geodesic::unfold(len(a, b), len2(a, c), len2(b, c),
                                                static_cast<std::int32_t>(c));
  }
};

// The query's priority queue: an indexed 4-ary min-heap on (distance, vertex) with decrease-key,
// so every vertex has at most one entry. It replaces a lazy-deletion std::priority_queue whose
// stale duplicates (a vertex is lowered several times by edge and triangle updates) made it two
// to three times longer. Both order entries by the same total order (distance, then vertex id)
// and hold the same live entries, so the pop sequence, and hence every distance, is identical;
// only the cost changes. Four children per node halve the depth, and the four keys of a node's
// children are adjacent in memory (cf. the d-ary heaps of Johnson 1975, and LaMarca & Ladner
// 1996 on their cache behaviour).
class VertexHeap {
 public:
  void reset(std::size_t n) {
    pos_.assign(n, -1);
    heap_.clear();
  }
  bool empty() const { return heap_.empty(); }
  // Insert v with key, or lower its key (callers only ever lower it).
  void push_or_decrease(double key, std::int32_t v) {
    std::int32_t i = pos_[v];
    if (i < 0) {
      i = static_cast<std::int32_t>(heap_.size());
      heap_.push_back({key, v});
    } else {
      heap_[i].key = key;
    }
    sift_up(i);
  }
  // Remove and return the minimum entry.
  std::pair<double, std::int32_t> pop() {
    const Entry top = heap_.front();
    pos_[top.v] = -1;
    const Entry last = heap_.back();
    heap_.pop_back();
    if (!heap_.empty()) {
      heap_[0] = last;
      pos_[last.v] = 0;
      sift_down(0);
    }
    return {top.key, top.v};
  }

 private:
  struct Entry {
    double key;
    std::int32_t v;
  };
  static bool less(const Entry& a, const Entry& b) {
    return a.key < b.key || (a.key == b.key && a.v < b.v);
  }
  void sift_up(std::int32_t i) {
    const Entry e = heap_[i];
    while (i > 0) {
      const std::int32_t parent = (i - 1) / 4;
      if (!less(e, heap_[parent])) break;
      heap_[i] = heap_[parent];
      pos_[heap_[i].v] = i;
      i = parent;
    }
    heap_[i] = e;
    pos_[e.v] = i;
  }
  void sift_down(std::int32_t i) {
    const Entry e = heap_[i];
    const std::int32_t size = static_cast<std::int32_t>(heap_.size());
    for (;;) {
      const std::int32_t first = 4 * i + 1;
      if (first >= size) break;
      std::int32_t best = first;
      const std::int32_t end = std::min(first + 4, size);
      for (std::int32_t c = first + 1; c < end; ++c)
        if (less(heap_[c], heap_[best])) best = c;
      if (!less(heap_[best], e)) break;
      heap_[i] = heap_[best];
      pos_[heap_[i].v] = i;
      i = best;
    }
    heap_[i] = e;
    pos_[e.v] = i;
  }
  std::vector<Entry> heap_;
  std::vector<std::int32_t> pos_;  // index of each vertex's entry, -1 when it has none
};

}  // namespace

struct DijkstraGeodesicSolver::Graph {
  // Vertex adjacency in CSR form: neighbours of v are nbr[offset[v] .. offset[v+1]). 32-bit
  // vertex ids (the constructor checks the count) keep the arrays a query reads small.
  std::vector<Index> offset;
  std::vector<std::int32_t> nbr;
  std::vector<double> length;
  // Index of directed half-edge a→b in nbr / length (neighbours are sorted per vertex).
  std::size_t half_edge(Index a, Index b) const {
    const auto first = nbr.begin() + offset[a], last = nbr.begin() + offset[a + 1];
    return static_cast<std::size_t>(
        std::lower_bound(first, last, static_cast<std::int32_t>(b)) - nbr.begin());
  }
  // Triangle updates (only when enabled): the two triangles beside half-edge e = (A→B), unfolded
  // at A, are wings[2e] and wings[2e + 1]. Indexed by half-edge so that the query's edge loop,
  // which reads done[B] anyway, finds the triangles to update in the same pass.
  std::vector<Wing> wings;
  // Virtual triangles of obtuse corners (Kimmel & Sethian), CSR by base vertex: the entries of
  // P are vwings[voffset[P] .. voffset[P+1]). Empty when obtuse unfolding is off.
  std::vector<Index> voffset;
  std::vector<VirtualWing> vwings;
  // Per-query state, kept between queries so that μ's 32 solves allocate nothing after the
  // first (the solver is documented as not safe for concurrent queries).
  std::vector<char> done;
  std::vector<std::int32_t> label;
  VertexHeap heap;
};

DijkstraGeodesicSolver::DijkstraGeodesicSolver(const VertexRef& vertices, const FaceRef& faces,
                                               bool triangle_updates, bool unfold_obtuse,
                                               bool intrinsic_delaunay)
    : GeodesicSolver(vertices.rows()),
      triangle_updates_(triangle_updates),
      unfold_obtuse_(triangle_updates && unfold_obtuse),
      intrinsic_delaunay_(intrinsic_delaunay) {
  // One component: otherwise distances across components are infinite and μ undefined. The
  // rest of the check keeps both solvers' preconditions identical, so results are comparable.
  mesh::check_closed_manifold(vertices, faces, "DijkstraGeodesicSolver");
  const Index n = vertices.rows();
  if (n > std::numeric_limits<std::int32_t>::max())
    throw InvalidInputError(partgrasp::detail::cat("DijkstraGeodesicSolver: ", n,
                                                   " vertices exceed the 2^31 - 1 supported"));
  graph_ = std::make_unique<Graph>();
  Graph& g = *graph_;
  std::vector<Eigen::Vector3d> points(static_cast<std::size_t>(n));
  for (Index i = 0; i < n; ++i) points[i] = vertices.row(i).transpose();

  // On the intrinsic Delaunay triangulation the solver sees other faces over the same vertices
  // and knows their edges by length only (see intrinsic_delaunay above).
  IntrinsicTriangulation idt;
  if (intrinsic_delaunay_) {
    idt = partgrasp::geodesic::intrinsic_delaunay(points, faces);
    intrinsic_flips_ = idt.flips;
    intrinsic_refused_ = idt.refused;
  }
  const FaceRef tri = intrinsic_delaunay_ ? FaceRef(idt.faces) : faces;
  const Index m = tri.rows();

  // Each undirected edge appears in two faces of a closed manifold; collect directed half-edges
  // once per face corner, then deduplicate per vertex.
  std::vector<std::pair<Index, Index>> half;
  half.reserve(static_cast<std::size_t>(6 * m));
  for (Index f = 0; f < m; ++f)
    for (int c = 0; c < 3; ++c) {
      const Index a = tri(f, c), b = tri(f, (c + 1) % 3);
      half.emplace_back(a, b);
      half.emplace_back(b, a);
    }
  std::sort(half.begin(), half.end());
  half.erase(std::unique(half.begin(), half.end()), half.end());
  g.offset.assign(static_cast<std::size_t>(n + 1), 0);
  g.nbr.resize(half.size());
  g.length.resize(half.size());
  for (std::size_t i = 0; i < half.size(); ++i) {
    ++g.offset[half[i].first + 1];
    g.nbr[i] = static_cast<std::int32_t>(half[i].second);
    if (!intrinsic_delaunay_) g.length[i] = (points[half[i].first] - points[half[i].second]).norm();
  }
  for (Index v = 0; v < n; ++v) g.offset[v + 1] += g.offset[v];
  if (intrinsic_delaunay_)
    // No multi-edges (refused flips), so each vertex pair has one length, in both directions.
    for (Index h = 0; h < 3 * m; ++h) {
      const Index a = tri(h / 3, h % 3), b = tri(h / 3, (h % 3 + 1) % 3);
      g.length[g.half_edge(a, b)] = idt.len[static_cast<std::size_t>(h)];
    }

  Metric metric;
  if (intrinsic_delaunay_)
    metric.length = [&g](Index a, Index b) { return g.length[g.half_edge(a, b)]; };
  else
    metric.points = &points;

  if (triangle_updates_) {
    // Each half-edge gets one wing from each of its two faces (closed manifold: exactly two).
    g.wings.assign(2 * half.size(), Wing{0, 0.0f, 0.0f});
    std::vector<char> filled(half.size(), 0);
    for (Index f = 0; f < m; ++f)
      for (int k = 0; k < 3; ++k) {
        const Index a = tri(f, k), b = tri(f, (k + 1) % 3), c = tri(f, (k + 2) % 3);
        if (intrinsic_delaunay_) {
          // The face's own slot lengths: no edge look-up per wing.
          const double ab = idt.len[3 * f + k], bc = idt.len[3 * f + (k + 1) % 3],
                       ca = idt.len[3 * f + (k + 2) % 3];
          const auto c32 = static_cast<std::int32_t>(c);
          const std::size_t e_ab = g.half_edge(a, b), e_ba = g.half_edge(b, a);
          g.wings[2 * e_ab + filled[e_ab]++] = unfold(ab, ca * ca, bc * bc, c32);
          g.wings[2 * e_ba + filled[e_ba]++] = unfold(ab, bc * bc, ca * ca, c32);
          continue;
        }
        for (const auto& [x, y] : {std::pair<Index, Index>{a, b}, std::pair<Index, Index>{b, a}}) {
          const std::size_t e = g.half_edge(x, y);
          g.wings[2 * e + filled[e]++] = metric.unfold(x, y, c);
        }
      }
  }
  if (unfold_obtuse_) build_virtual_wings(intrinsic_delaunay_ ? nullptr : &points, tri);
}

void DijkstraGeodesicSolver::build_virtual_wings(const std::vector<Eigen::Vector3d>* points,
                                                 const FaceRef& faces) {
  Graph& g = *graph_;
  const Index n = n_vertices();
  const Index m = faces.rows();
  // Lengths from the 3-D positions when given, else the (intrinsic) edge lengths of the graph.
  Metric metric;
  if (points)
    metric.points = points;
  else
    metric.length = [&g](Index a, Index b) { return g.length[g.half_edge(a, b)]; };
  // The third vertex of the face that holds directed half-edge x→y in its orientation (closed
  // and consistently oriented: each directed half-edge is in exactly one face).
  std::vector<std::int32_t> apex(g.nbr.size(), -1);
  for (Index f = 0; f < m; ++f)
    for (int k = 0; k < 3; ++k)
      apex[g.half_edge(faces(f, k), faces(f, (k + 1) % 3))] =
          static_cast<std::int32_t>(faces(f, (k + 2) % 3));

  using V2 = Eigen::Vector2d;
  auto cross = [](const V2& u, const V2& v) { return u.x() * v.y() - u.y() * v.x(); };
  // Virtual triangles found, as (C, P, Q, planar P, planar Q) with C at the planar origin.
  struct Found {
    Index c, p, q;
    V2 p2, q2;
    Index far;  // apex of the real triangle beyond P–Q away from C, or -1 (P–Q not an edge)
  };
  std::vector<Found> found;
  for (Index f = 0; f < m; ++f)
    for (int k = 0; k < 3; ++k) {
      // Face (a, b, c) is counter-clockwise, so is C→A→B: with C at the origin and A on +x, B has
      // y > 0 and every triangle unfolded from here stays counter-clockwise.
      const Index a = faces(f, k), b = faces(f, (k + 1) % 3), c = faces(f, (k + 2) % 3);
      const double cacb = metric.dot(c, a, b);
      if (cacb >= 0) continue;  // not obtuse at C
      const double la = metric.len(c, a);
      const double bx = cacb / la;
      const V2 a2(la, 0.0), b2(bx, std::sqrt(std::max(0.0, metric.len2(c, b) - bx * bx)));
      // The acute section {u : u·CA > 0, u·CB > 0} is symmetric about the bisector of ACB.
      const V2 ray = a2 / a2.norm() + b2 / b2.norm();
      Index p = a, q = b;
      V2 p2 = a2, q2 = b2;
      for (int step = 0; step < kMaxUnfoldSteps; ++step) {
        // The face beyond edge P→Q holds Q→P and is Q→P→D counter-clockwise: D lies to the left
        // of Q→P, placed from its true edge lengths (the development of the strip).
        const Index d = apex[g.half_edge(q, p)];
        if (d == c) break;  // the strip wrapped round to C (tiny closed meshes)
        const double lpq = (p2 - q2).norm();
        const V2 e = (p2 - q2) / lpq, nrm(-e.y(), e.x());
        const double lqd2 = metric.len2(d, q);
        const double lpd2 = metric.len2(d, p);
        const double x = (lqd2 - lpd2 + lpq * lpq) / (2 * lpq);
        const V2 d2 = q2 + x * e + std::sqrt(std::max(0.0, lqd2 - x * x)) * nrm;
        if (d2.dot(a2) > 0 && d2.dot(b2) > 0) {
          // The strip's last triangle is Q→P→D: when P is still A, A–D is its edge P→D and the
          // triangle beyond holds D→P; when Q is still B, D–B is its edge D→Q and the triangle
          // beyond holds Q→D.
          found.push_back({c, a, d, a2, d2, p == a ? apex[g.half_edge(d, p)] : -1});
          found.push_back({c, d, b, d2, b2, q == b ? apex[g.half_edge(q, d)] : -1});
          break;
        }
        // D is outside the section, on one side of the bisector: the bisector leaves the face
        // through the edge between D and the vertex on the other side.
        if ((cross(ray, d2) > 0) == (cross(ray, p2) > 0)) {
          p = d;
          p2 = d2;
        } else {
          q = d;
          q2 = d2;
        }
      }
    }

  // Each virtual triangle is stored under both base vertices, like the wings of a real edge.
  auto planar = [](const V2& origin, const V2& axis_end, const V2& apex2, Index c) {
    const Eigen::Vector3d o(origin.x(), origin.y(), 0), x(axis_end.x(), axis_end.y(), 0);
    const Eigen::Vector3d t(apex2.x(), apex2.y(), 0);
    return unfold(o, x, t, static_cast<std::int32_t>(c));
  };
  g.voffset.assign(static_cast<std::size_t>(n + 1), 0);
  for (const Found& t : found) {
    ++g.voffset[t.p + 1];
    ++g.voffset[t.q + 1];
  }
  for (Index v = 0; v < n; ++v) g.voffset[v + 1] += g.voffset[v];
  g.vwings.resize(2 * found.size());
  std::vector<Index> fill(g.voffset.begin(), g.voffset.end() - 1);
  const V2 origin = V2::Zero();
  for (const Found& t : found) {
    const float lpq = static_cast<float>((t.p2 - t.q2).norm());
    // unfold() works in the frame origin → axis_end; C is the planar origin here.
    // The far triangle is unfolded from its own edge lengths (P–Q is a real edge).
    const Wing none{0, 0.0f, 0.0f};
    const Wing far_p = t.far < 0 ? none : metric.unfold(t.p, t.q, t.far);
    const Wing far_q = t.far < 0 ? none : metric.unfold(t.q, t.p, t.far);
    g.vwings[fill[t.p]++] = {static_cast<std::int32_t>(t.q), lpq, planar(t.p2, t.q2, origin, t.c),
                             far_p};
    g.vwings[fill[t.q]++] = {static_cast<std::int32_t>(t.p), lpq, planar(t.q2, t.p2, origin, t.c),
                             far_q};
  }
}

DijkstraGeodesicSolver::~DijkstraGeodesicSolver() = default;

VectorXd DijkstraGeodesicSolver::compute(const std::vector<Index>& sources) {
  Graph& g = *graph_;
  const Index n = n_vertices();
  VectorXd d = VectorXd::Constant(n, kInf);
  std::vector<char>& done = g.done;
  done.assign(static_cast<std::size_t>(n), 0);
  // Which source each tentative distance comes from. A triangle update combines two vertices'
  // distances into one virtual source, which is meaningful only when both were reached from the
  // same source; across the boundary between two fronts it would invent a source in between and
  // underestimate, so there only the edge update applies.
  std::vector<std::int32_t>& label = g.label;
  label.assign(static_cast<std::size_t>(n), -1);
  // Ties pop in vertex order, so results do not depend on the heap's internals.
  VertexHeap& heap = g.heap;
  heap.reset(static_cast<std::size_t>(n));
  for (std::size_t i = 0; i < sources.size(); ++i) {
    d[sources[i]] = 0;
    label[sources[i]] = static_cast<std::int32_t>(i);
    heap.push_or_decrease(0.0, static_cast<std::int32_t>(sources[i]));
  }
  auto relax = [&](Index u, double du, std::int32_t from) {
    if (du < d[u]) {
      d[u] = du;
      label[u] = from;
      heap.push_or_decrease(du, static_cast<std::int32_t>(u));
    }
  };
  // Update the third vertex of a triangle whose two base vertices are final; a third vertex that
  // is already final is reopened if the update shortens it (see kReopen).
  auto triangle = [&](const Wing& w, const Wing* far, double ab, double da, double db,
                      std::int32_t from) {
    const std::int32_t c = w.c();
    if (done[c] && w.acute() && d[c] <= std::min(da, db)) return;  // cannot reopen (see Wing)
    const double du = unfold_update(w, ab, da, db);
    if (far && du < d[c] && fictitious_source(*far, ab, da, db, d[far->c()])) return;
    if (!done[c]) {
      relax(c, du, from);
    } else if (du < d[c] * (1 - kReopen)) {
      done[c] = 0;
      relax(c, du, from);
    }
  };
  while (!heap.empty()) {
    const auto [dv, v] = heap.pop();
    done[v] = 1;
    for (Index e = g.offset[v]; e < g.offset[v + 1]; ++e) {
      const Index b = g.nbr[e];
      if (!done[b]) {
        relax(b, dv + g.length[e], label[v]);
      } else if (triangle_updates_ && label[b] == label[v]) {
        // v and b are final: the triangles on either side of edge vb can update their third
        // vertex (each triangle is met when its second vertex becomes final).
        for (int side = 0; side < 2; ++side)
          triangle(g.wings[2 * e + side], &g.wings[2 * e + 1 - side], g.length[e], dv, d[b],
                   label[v]);
      }
    }
    if (unfold_obtuse_) {
      // Virtual triangles of obtuse corners with v as one base vertex: updated once both base
      // vertices are final, as above.
      for (Index e = g.voffset[v]; e < g.voffset[v + 1]; ++e) {
        const VirtualWing& vw = g.vwings[e];
        if (done[vw.other] && label[vw.other] == label[v])
          triangle(vw.w, vw.far.cy > 0 ? &vw.far : nullptr, vw.ab, dv, d[vw.other], label[v]);
      }
    }
  }
  return d;
}

}  // namespace partgrasp::geodesic
