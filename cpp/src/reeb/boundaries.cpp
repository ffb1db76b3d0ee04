// SPDX-License-Identifier: BSD-3-Clause
// Boundary refinement by a minimum cut (Katz & Tal 2003, §4), the C++ form of
// partgrasp.boundaries.refine_boundaries. Every floating-point quantity that decides a label is
// computed in the order numpy computes it (elementwise formulas as written there, sums as numpy's
// pairwise summation), so that the integer capacities, the band and therefore the cut are the
// Python's bit for bit. This file is compiled with -ffp-contract=off for the same reason: a fused
// multiply-add rounds once where numpy rounds twice.
#include "partgrasp/reeb/boundaries.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <map>
#include <numeric>
#include <queue>
#include <utility>

#include "partgrasp/common/errors.hpp"

namespace partgrasp::reeb {

using detail::cat;

namespace {

constexpr double kPi = 3.141592653589793;  // np.pi
constexpr double kInf = std::numeric_limits<double>::infinity();

// numpy's pairwise summation of a contiguous float64 array (numpy/_core/src/umath/loops_utils.h,
// pairwise_sum): blocks of at most 128 summed with 8 accumulators, halves split on a multiple
// of 8. np.sum and np.mean of the Python go through it, so the radius and the mean angular
// distance must too.
double pairwise_sum(const double* a, std::size_t n) {
  if (n < 8) {
    double res = 0.0;
    for (std::size_t i = 0; i < n; ++i) res += a[i];
    return res;
  }
  if (n <= 128) {
    double r[8];
    for (int j = 0; j < 8; ++j) r[j] = a[j];
    std::size_t i = 8;
    for (; i < n - (n % 8); i += 8)
      for (int j = 0; j < 8; ++j) r[j] += a[i + j];
    double res = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
    for (; i < n; ++i) res += a[i];
    return res;
  }
  std::size_t n2 = n / 2;
  n2 -= n2 % 8;
  return pairwise_sum(a, n2) + pairwise_sum(a + n2, n - n2);
}

double pairwise_sum(const std::vector<double>& a) { return pairwise_sum(a.data(), a.size()); }

// Union-find with path halving: loop and component counts below.
struct DisjointSets {
  std::vector<Index> parent_;
  explicit DisjointSets(std::size_t n) : parent_(n) {
    std::iota(parent_.begin(), parent_.end(), 0);
  }
  Index find(Index x) {
    while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];
    return x;
  }
  void unite(Index x, Index y) {
    x = find(x);
    y = find(y);
    if (x != y) parent_[std::max(x, y)] = std::min(x, y);
  }
};

// Maximum flow on an undirected network: each arc is one pair of half-arcs, both of capacity c,
// so the residual capacity of u→v is c − f and of v→u is c + f. Only the flow value and the
// residual reachability from the source are used; both are the same for every maximum flow, so
// the choice of algorithm cannot change the cut. Half-arcs are stored by tail (CSR).
class MaxFlow {
 public:
  explicit MaxFlow(Index n) : n_(n) {}

  void add_undirected(Index u, Index v, std::int64_t c) {
    tail_.push_back(u);
    head_.push_back(v);
    arc_cap_.push_back(c);
  }

  // Boykov & Kolmogorov's augmenting-path search ("An experimental comparison of min-cut/
  // max-flow algorithms for energy minimization in vision", IEEE PAMI 26(9), 2004): a search
  // tree grows from each terminal and is repaired after each augmentation instead of being
  // rebuilt, which on these band graphs (a few thousand faces, many short s-t paths) costs a
  // fraction of Dinic's phase-by-phase breadth-first searches.
  std::int64_t max_flow(Index s, Index t) {
    build();
    constexpr char kFree = 0, kS = 1, kT = 2;
    constexpr Index kNone = -1;
    tree_.assign(n_, kFree);
    parent_.assign(n_, kNone);  // slot in the node's own row of the arc to its parent
    std::vector<char> active(n_, 0);
    std::deque<Index> queue;
    std::vector<Index> orphans;
    tree_[s] = kS;
    tree_[t] = kT;
    queue.push_back(s);
    queue.push_back(t);
    active[s] = active[t] = 1;
    // Residual capacity of the arc towards a tree's node from its parent (S) or from the node to
    // its parent (T), given the slot e in the node's row pointing to the parent.
    auto tree_arc_cap = [&](Index e, char tr) -> std::int64_t& {
      return tr == kS ? cap_[rev_[e]] : cap_[e];
    };
    auto rooted = [&](Index u) {
      while (u != s && u != t) {
        if (parent_[u] == kNone) return false;
        u = to_[parent_[u]];
      }
      return true;
    };
    std::int64_t total = 0;
    while (!queue.empty()) {
      const Index p = queue.front();
      if (tree_[p] == kFree) {
        queue.pop_front();
        active[p] = 0;
        continue;
      }
      // Grow: the first neighbour in the other tree gives an s-t path through the arc `mid`.
      Index mid = kNone, x = kNone, y = kNone;
      for (Index e = start_[p]; e < start_[p + 1] && mid == kNone; ++e) {
        const Index q = to_[e];
        const std::int64_t c = tree_[p] == kS ? cap_[e] : cap_[rev_[e]];
        if (c <= 0) continue;
        if (tree_[q] == kFree) {
          tree_[q] = tree_[p];
          parent_[q] = rev_[e];
          if (!active[q]) {
            active[q] = 1;
            queue.push_back(q);
          }
        } else if (tree_[q] != tree_[p]) {
          // The arc from the S side x to the T side y, as a slot in x's row.
          if (tree_[p] == kS) {
            mid = e, x = p, y = q;
          } else {
            mid = rev_[e], x = q, y = p;
          }
        }
      }
      if (mid == kNone) {
        queue.pop_front();
        active[p] = 0;
        continue;
      }
      // Augment along s ~> x -> y ~> t by the bottleneck; saturated tree arcs orphan their child.
      std::int64_t f = cap_[mid];
      for (Index u = x; u != s; u = to_[parent_[u]]) f = std::min(f, tree_arc_cap(parent_[u], kS));
      for (Index u = y; u != t; u = to_[parent_[u]]) f = std::min(f, tree_arc_cap(parent_[u], kT));
      cap_[mid] -= f;
      cap_[rev_[mid]] += f;
      for (const auto& [start, tr] : {std::pair{x, kS}, std::pair{y, kT}}) {
        for (Index u = start; u != (tr == kS ? s : t);) {
          const Index e = parent_[u], up = to_[e];
          tree_arc_cap(e, tr) -= f;
          (tr == kS ? cap_[e] : cap_[rev_[e]]) += f;
          if (tree_arc_cap(e, tr) == 0) {
            parent_[u] = kNone;
            orphans.push_back(u);
          }
          u = up;
        }
      }
      total += f;
      // Adopt: an orphan takes a neighbour of its tree still rooted at the terminal as parent,
      // or leaves the tree, orphaning its children and re-activating its neighbours.
      while (!orphans.empty()) {
        const Index o = orphans.back();
        orphans.pop_back();
        const char tr = tree_[o];
        bool adopted = false;
        for (Index e = start_[o]; e < start_[o + 1] && !adopted; ++e) {
          const Index q = to_[e];
          if (tree_[q] != tr || tree_arc_cap(e, tr) <= 0 || !rooted(q)) continue;
          parent_[o] = e;
          adopted = true;
        }
        if (adopted) continue;
        for (Index e = start_[o]; e < start_[o + 1]; ++e) {
          const Index q = to_[e];
          if (tree_[q] != tr) continue;
          if (tree_arc_cap(e, tr) > 0 && !active[q]) {
            active[q] = 1;
            queue.push_back(q);
          }
          if (parent_[q] != kNone && to_[parent_[q]] == o) {
            parent_[q] = kNone;
            orphans.push_back(q);
          }
        }
        tree_[o] = kFree;
      }
    }
    return total;
  }

  /// Nodes reachable from s over arcs with residual capacity left (the minimal min cut's side).
  std::vector<char> reachable(Index s) const {
    std::vector<char> seen(n_, 0);
    std::vector<Index> stack{s};
    seen[s] = 1;
    while (!stack.empty()) {
      const Index u = stack.back();
      stack.pop_back();
      for (Index e = start_[u]; e < start_[u + 1]; ++e)
        if (cap_[e] > 0 && !seen[to_[e]]) {
          seen[to_[e]] = 1;
          stack.push_back(to_[e]);
        }
    }
    return seen;
  }

 private:
  // Half-arc 2i is arc i forwards, 2i+1 backwards; slot_[h] is its place in the CSR arrays.
  void build() {
    const std::size_t arcs = tail_.size();
    start_.assign(n_ + 1, 0);
    for (std::size_t i = 0; i < arcs; ++i) {
      ++start_[tail_[i] + 1];
      ++start_[head_[i] + 1];
    }
    for (Index u = 0; u < n_; ++u) start_[u + 1] += start_[u];
    std::vector<Index> fill(start_.begin(), start_.end() - 1), slot(2 * arcs);
    to_.resize(2 * arcs);
    cap_.resize(2 * arcs);
    rev_.resize(2 * arcs);
    for (std::size_t i = 0; i < arcs; ++i) {
      slot[2 * i] = fill[tail_[i]]++;
      slot[2 * i + 1] = fill[head_[i]]++;
      to_[slot[2 * i]] = head_[i];
      to_[slot[2 * i + 1]] = tail_[i];
      cap_[slot[2 * i]] = cap_[slot[2 * i + 1]] = arc_cap_[i];
    }
    for (std::size_t h = 0; h < 2 * arcs; ++h) rev_[slot[h]] = slot[h ^ 1];
  }

  Index n_;
  std::vector<Index> tail_, head_;
  std::vector<std::int64_t> arc_cap_;
  std::vector<Index> start_, to_, rev_, parent_;
  std::vector<char> tree_;
  std::vector<std::int64_t> cap_;
};

using PairLoops = std::map<std::pair<Index, Index>, Index>;

// Boundary loops (connected sets of boundary edges) of every pair touching part a or b, over the
// edges `touch` (every edge with a face in a or b), with face labels `lab`.
PairLoops pair_loops(const DualGraph& g, const std::vector<Index>& touch, const IndexVector& lab,
                     Index a, Index b, DisjointSets& vsets) {
  std::map<std::pair<Index, Index>, std::vector<Index>> by_pair;
  for (const Index e : touch) {
    const Index la = lab[g.face_a[e]], lb = lab[g.face_b[e]];
    if (la == lb || !(la == a || la == b || lb == a || lb == b)) continue;
    by_pair[{std::min(la, lb), std::max(la, lb)}].push_back(e);
  }
  PairLoops out;
  for (const auto& [pq, edges] : by_pair) {
    for (const Index e : edges) {  // reset only the vertices this pair uses
      vsets.parent_[g.edge_v(e, 0)] = g.edge_v(e, 0);
      vsets.parent_[g.edge_v(e, 1)] = g.edge_v(e, 1);
    }
    for (const Index e : edges) vsets.unite(g.edge_v(e, 0), g.edge_v(e, 1));
    Index roots = 0;
    std::vector<Index> used;
    used.reserve(2 * edges.size());
    for (const Index e : edges) {
      used.push_back(g.edge_v(e, 0));
      used.push_back(g.edge_v(e, 1));
    }
    std::sort(used.begin(), used.end());
    used.erase(std::unique(used.begin(), used.end()), used.end());
    for (const Index x : used) roots += vsets.find(x) == x;
    out[pq] = roots;
  }
  return out;
}

// Connected components of parts a and b over the local dual arcs (ia, ib), local labels `lab`.
std::pair<Index, Index> components(const std::vector<Index>& ia, const std::vector<Index>& ib,
                                   const std::vector<Index>& lab, Index a, Index b) {
  DisjointSets sets(lab.size());
  for (std::size_t i = 0; i < ia.size(); ++i)
    if (lab[ia[i]] == lab[ib[i]]) sets.unite(ia[i], ib[i]);
  Index na = 0, nb = 0;
  for (std::size_t x = 0; x < lab.size(); ++x) {
    if (sets.find(static_cast<Index>(x)) != static_cast<Index>(x)) continue;
    // A root stands for its component; the component's label is the root's (arcs join equals).
    na += lab[x] == a;
    nb += lab[x] == b;
  }
  return {na, nb};
}

}  // namespace

namespace {
void check_mesh(const char* who, VertexRef vertices, FaceRef faces) {
  const Index n = vertices.rows(), m = faces.rows();
  for (Index f = 0; f < m; ++f)
    for (int k = 0; k < 3; ++k)
      if (faces(f, k) < 0 || faces(f, k) >= n)
        throw InvalidInputError(cat(who, ": face ", f, " has vertex index ", faces(f, k),
                                    " out of range [0, ", n, ")"));
  if (!vertices.allFinite()) throw InvalidInputError(cat(who, ": vertices must be finite"));
}
}  // namespace

DualGraph dual_graph(VertexRef vertices, FaceRef faces, double convex_eta) {
  const Index m = faces.rows();
  check_mesh("dual_graph", vertices, faces);
  if (m == 0) return DualGraph{};
  if (!std::isfinite(convex_eta)) throw InvalidInputError("dual_graph: convex_eta must be finite");

  // Half-edges as sorted vertex pairs, ordered by pair and then by face corner (a stable order:
  // numpy's argsort is not stable, so which of the two faces is face_a can differ from the
  // Python; only the concavity test below reads that choice, see there).
  // A counting sort on the smaller vertex, then the (few) half-edges of each vertex sorted by the
  // larger one; flat order breaks ties (the buckets are filled in it and the sort is stable).
  const Index n = vertices.rows();
  std::vector<Index> bucket(n + 1, 0), half(3 * m);
  auto lo = [&](Index h) { return std::min(faces(h / 3, h % 3), faces(h / 3, (h % 3 + 1) % 3)); };
  auto hi = [&](Index h) { return std::max(faces(h / 3, h % 3), faces(h / 3, (h % 3 + 1) % 3)); };
  for (Index h = 0; h < 3 * m; ++h) ++bucket[lo(h) + 1];
  for (Index v = 0; v < n; ++v) bucket[v + 1] += bucket[v];
  {
    std::vector<Index> fill(bucket.begin(), bucket.end() - 1);
    for (Index h = 0; h < 3 * m; ++h) half[fill[lo(h)]++] = h;
  }
  std::vector<Index> half_hi(3 * m);
  for (Index v = 0; v < n; ++v) {
    for (Index i = bucket[v] + 1; i < bucket[v + 1]; ++i)  // insertion sort: stable, tiny runs
      for (Index j = i; j > bucket[v] && hi(half[j - 1]) > hi(half[j]); --j)
        std::swap(half[j - 1], half[j]);
  }
  for (Index i = 0; i < 3 * m; ++i) half_hi[i] = hi(half[i]);
  // A closed 2-manifold lists every edge twice, consecutively once sorted.
  std::vector<Index> first;
  first.reserve(3 * m / 2);
  for (Index i = 0; i + 1 < 3 * m; ++i)
    if (half_hi[i] == half_hi[i + 1] && lo(half[i]) == lo(half[i + 1])) first.push_back(i);
  const Index e_count = static_cast<Index>(first.size());

  // Unit normals and centroids, each operation as numpy does it (np.cross, norm, / 3.0).
  Vertices normal(m, 3), centroid(m, 3);
  for (Index f = 0; f < m; ++f) {
    const auto p0 = vertices.row(faces(f, 0)), p1 = vertices.row(faces(f, 1)),
               p2 = vertices.row(faces(f, 2));
    const double a0 = p1(0) - p0(0), a1 = p1(1) - p0(1), a2 = p1(2) - p0(2);
    const double b0 = p2(0) - p0(0), b1 = p2(1) - p0(1), b2 = p2(2) - p0(2);
    const double c0 = a1 * b2 - a2 * b1, c1 = a2 * b0 - a0 * b2, c2 = a0 * b1 - a1 * b0;
    const double len = std::max(std::sqrt(c0 * c0 + c1 * c1 + c2 * c2), 1e-300);
    normal(f, 0) = c0 / len;
    normal(f, 1) = c1 / len;
    normal(f, 2) = c2 / len;
    for (int k = 0; k < 3; ++k) centroid(f, k) = (p0(k) + p1(k) + p2(k)) / 3.0;
  }

  DualGraph g;
  g.face_a.resize(e_count);
  g.face_b.resize(e_count);
  g.edge_v.resize(e_count, 2);
  g.length.resize(e_count);
  g.centroid_dist.resize(e_count);
  g.ang_dist.resize(e_count);
  g.concave_angle.resize(e_count);
  for (Index e = 0; e < e_count; ++e) {
    const Index fa = half[first[e]] / 3, fb = half[first[e] + 1] / 3;
    const Index u = lo(half[first[e]]), v = half_hi[first[e]];
    g.face_a[e] = fa;
    g.face_b[e] = fb;
    g.edge_v(e, 0) = u;
    g.edge_v(e, 1) = v;
    // np.einsum("ij,ij->i") over 3 columns sums (x0 y0 + x2 y2) + x1 y1: its inner loop keeps
    // two SIMD lanes, the third product joins lane 0 (numpy 2.4 on x86-64; checked bit for bit on
    // 10⁵ random rows).
    const double cos_raw = (normal(fa, 0) * normal(fb, 0) + normal(fa, 2) * normal(fb, 2)) +
                           normal(fa, 1) * normal(fb, 1);
    const double cos_a = std::clamp(cos_raw, -1.0, 1.0);
    // Concave where face_b's centroid lies on the outer side of face_a's plane. On a consistently
    // oriented mesh the test is symmetric in the two faces except where they are coplanar to
    // rounding, where 1 − cos α is (nearly) zero and η hardly matters.
    const double d0 = centroid(fb, 0) - centroid(fa, 0), d1 = centroid(fb, 1) - centroid(fa, 1),
                 d2 = centroid(fb, 2) - centroid(fa, 2);
    const bool concave = (d0 * normal(fa, 0) + d2 * normal(fa, 2)) + d1 * normal(fa, 1) > 0;
    const double eta = concave ? 1.0 : convex_eta;
    const double l0 = vertices(u, 0) - vertices(v, 0), l1 = vertices(u, 1) - vertices(v, 1),
                 l2 = vertices(u, 2) - vertices(v, 2);
    g.length[e] = std::sqrt(l0 * l0 + l1 * l1 + l2 * l2);
    const double c0 = centroid(fa, 0) - centroid(fb, 0), c1 = centroid(fa, 1) - centroid(fb, 1),
                 c2 = centroid(fa, 2) - centroid(fb, 2);
    g.centroid_dist[e] = std::sqrt(c0 * c0 + c1 * c1 + c2 * c2);
    g.ang_dist[e] = eta * (1.0 - cos_a);
    g.concave_angle[e] = concave ? std::acos(cos_a) : 0.0;
  }
  return g;
}

namespace {
// cap = length / (1 + ang / mean ang) as the Python writes it, and the scale 10⁴ / max cap.
std::vector<double> real_capacities(const DualGraph& g, double& cap_scale) {
  const std::size_t e_count = static_cast<std::size_t>(g.length.size());
  const double mean_ang =
      e_count ? pairwise_sum(g.ang_dist.data(), e_count) / static_cast<double>(e_count) : 0.0;
  const double denom = std::max(mean_ang, 1e-300);
  std::vector<double> cap(e_count);
  double cap_max = -kInf;
  for (std::size_t e = 0; e < e_count; ++e) {
    cap[e] = g.length[e] / (1.0 + g.ang_dist[e] / denom);
    cap_max = std::max(cap_max, cap[e]);
  }
  cap_scale = kCapScale / std::max(cap_max, 1e-300);
  return cap;
}

// np.maximum(np.rint(cap * cap_scale), 1): rint rounds half to even, as nearbyint does in the
// default rounding mode.
std::int64_t integer_capacity(double cap, double cap_scale) {
  return static_cast<std::int64_t>(std::max(std::nearbyint(cap * cap_scale), 1.0));
}
}  // namespace

IndexVector cut_capacities(const DualGraph& g) {
  double cap_scale = 0;
  const std::vector<double> cap = real_capacities(g, cap_scale);
  IndexVector out(static_cast<Index>(cap.size()));
  for (std::size_t e = 0; e < cap.size(); ++e) out[e] = integer_capacity(cap[e], cap_scale);
  return out;
}

namespace {
// Edge e of the dual graph, between faces of the pair's two parts, added to the pair's crease
// (Σ dihedral × length over concave edges), length and curve.
void add_cut_edge(PairCrease& pc, const DualGraph& g, Index e, VertexRef vertices) {
  pc.crease += g.concave_angle[e] * g.length[e];
  pc.length += g.length[e];
  const Index u = g.edge_v(e, 0), v = g.edge_v(e, 1);
  pc.midpoints.push_back({0.5 * (vertices(u, 0) + vertices(v, 0)),
                          0.5 * (vertices(u, 1) + vertices(v, 1)),
                          0.5 * (vertices(u, 2) + vertices(v, 2))});
  pc.lengths.push_back(g.length[e]);
  pc.ends.push_back({u, v});
}

// The length of the curve through the midpoints of a cut's mesh edges: at a vertex where two of
// them meet, the distance between their midpoints; elsewhere (a loop's end, several loops) half of
// each edge. Along a straight run of edges it is their length; across a zigzag, which a cut along
// mesh edges makes wherever it leaves the edges' directions, it is the curve the zigzag follows
// (a zigzag of edges at ±30° is 1/cos 30° = 15 % longer than its curve).
}  // namespace

double cut_curve_length(const PairCrease& pc) {
  std::map<Index, std::vector<std::size_t>> at;
  for (std::size_t i = 0; i < pc.ends.size(); ++i) {
    at[pc.ends[i][0]].push_back(i);
    at[pc.ends[i][1]].push_back(i);
  }
  double total = 0;
  for (const auto& [v, edges] : at) {
    if (edges.size() == 2) {
      const auto& p = pc.midpoints[edges[0]];
      const auto& q = pc.midpoints[edges[1]];
      total += std::sqrt((p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) +
                         (p[2] - q[2]) * (p[2] - q[2]));
    } else {
      for (const std::size_t i : edges) total += 0.5 * pc.lengths[i];
    }
  }
  return total;
}

namespace {
// refine_boundaries, and with `creases` its scoring form: every pair's minimum cut is then taken
// from the input labels, none is applied, and each pair's crease and length along its cut are
// appended (see cut_creases). With `refused` (refining form only): the crease along every cut the
// disconnection or part-graph test refuses, which is not applied.
BoundaryRefinement refine_impl(VertexRef vertices, FaceRef faces,
                               const Eigen::Ref<const IndexVector>& face_labels, double band_width,
                               double convex_eta, double max_band_share,
                               std::vector<PairCrease>* creases, bool narrow_first,
                               const DualGraph* prebuilt = nullptr,
                               std::vector<PairCrease>* refused = nullptr) {
  const Index m = faces.rows();
  if (face_labels.size() != m)
    throw InvalidInputError(cat("refine_boundaries: face_labels has ", face_labels.size(),
                                " entries for ", m, " faces"));
  if (!std::isfinite(band_width) || !std::isfinite(convex_eta))
    throw InvalidInputError("refine_boundaries: band_width and convex_eta must be finite");
  if (!(max_band_share > 0) || !std::isfinite(max_band_share))
    throw InvalidInputError(cat("refine_boundaries: max_band_share must be positive, got ",
                                max_band_share));
  if (!prebuilt) check_mesh("refine_boundaries", vertices, faces);  // else checked when built
  BoundaryRefinement result;
  result.face_labels = face_labels;
  if (m > 0 && face_labels.minCoeff() < 0)
    throw InvalidInputError("refine_boundaries: face labels must be non-negative");
  if (band_width <= 0 || m == 0 || face_labels.maxCoeff() == face_labels.minCoeff())
    return result;

  DualGraph own;
  if (!prebuilt) own = dual_graph(vertices, faces, convex_eta);
  const DualGraph& g = prebuilt ? *prebuilt : own;
  double cap_scale = 0;
  const std::vector<double> cap = real_capacities(g, cap_scale);
  const Index e_count = g.face_a.size();
  IndexVector& labels = result.face_labels;
  const IndexVector start = labels;

  std::vector<std::pair<Index, Index>> pairs;
  for (Index e = 0; e < e_count; ++e) {
    const Index la = start[g.face_a[e]], lb = start[g.face_b[e]];
    if (la != lb) pairs.emplace_back(std::min(la, lb), std::max(la, lb));
  }
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  if (narrow_first) {
    // Shortest boundary first (ties by ids): a limb's narrow junction takes its cut onto its
    // crease before a wide boundary beside it (two halves of a table top) moves the faces round
    // the limb's base and the part-graph test refuses the limb's cut.
    std::map<std::pair<Index, Index>, double> length;
    for (Index e = 0; e < e_count; ++e) {
      const Index la = start[g.face_a[e]], lb = start[g.face_b[e]];
      if (la != lb) length[{std::min(la, lb), std::max(la, lb)}] += g.length[e];
    }
    std::stable_sort(pairs.begin(), pairs.end(), [&](const auto& x, const auto& y) {
      return length[x] < length[y];
    });
  }

  DisjointSets vsets(static_cast<std::size_t>(vertices.rows()));
  std::vector<Index> local(m, -1);
  std::vector<Index> touch, faces_ab, ia, ib, inner_edge;
  for (const auto& [a, b] : pairs) {
    const std::string tag = cat("parts ", a, "-", b, ": ");
    // Everything below reads only the edges with a face in A or B.
    auto in_ab = [&](Index f) { return labels[f] == a || labels[f] == b; };
    touch.clear();
    bool any_boundary = false;
    for (Index e = 0; e < e_count; ++e) {
      const bool ina = in_ab(g.face_a[e]), inb = in_ab(g.face_b[e]);
      if (!ina && !inb) continue;
      touch.push_back(e);
      any_boundary |= ina && inb && labels[g.face_a[e]] != labels[g.face_b[e]];
    }
    if (!any_boundary) {
      result.log.push_back(tag + "kept (no longer adjacent)");
      continue;
    }
    const PairLoops before_loops = pair_loops(g, touch, labels, a, b, vsets);
    const auto it = before_loops.find({a, b});
    const Index n_loops = it == before_loops.end() ? 1 : it->second;
    // The boundary's radius: its length (numpy's pairwise sum, in edge order) / 2π per loop.
    std::vector<double> boundary_length;
    ia.clear();
    ib.clear();
    inner_edge.clear();
    faces_ab.clear();
    for (Index f = 0; f < m; ++f) {
      local[f] = -1;
      if (in_ab(f)) {
        local[f] = static_cast<Index>(faces_ab.size());
        faces_ab.push_back(f);
      }
    }
    for (const Index e : touch) {
      const Index fa = g.face_a[e], fb = g.face_b[e];
      if (local[fa] < 0 || local[fb] < 0) continue;
      if (labels[fa] != labels[fb]) boundary_length.push_back(g.length[e]);
      ia.push_back(local[fa]);
      ib.push_back(local[fb]);
      inner_edge.push_back(e);
    }
    const double radius =
        pairwise_sum(boundary_length) / (2.0 * kPi * static_cast<double>(n_loops));
    const double width = band_width * radius;
    const double limit = width / max_band_share;
    const Index n_ab = static_cast<Index>(faces_ab.size());
    std::vector<Index> lab_ab(n_ab);
    for (Index i = 0; i < n_ab; ++i) lab_ab[i] = labels[faces_ab[i]];

    // Geodesic distance from the boundary within A ∪ B along the dual graph (centroid to
    // centroid), Dijkstra from every boundary face at once, as scipy's dijkstra(min_only=True,
    // limit=...): a face farther than the limit keeps an infinite distance. Parallel arcs (two
    // faces sharing two edges) are summed, as scipy's sparse matrix sums duplicate entries.
    std::vector<Index> row_start(n_ab + 1, 0);
    for (std::size_t i = 0; i < ia.size(); ++i) {
      ++row_start[ia[i] + 1];
      ++row_start[ib[i] + 1];
    }
    for (Index i = 0; i < n_ab; ++i) row_start[i + 1] += row_start[i];
    std::vector<std::pair<Index, double>> adj(row_start[n_ab]);
    {
      std::vector<Index> fill(row_start.begin(), row_start.end() - 1);
      for (std::size_t i = 0; i < ia.size(); ++i) {
        adj[fill[ia[i]]++] = {ib[i], g.centroid_dist[inner_edge[i]]};
        adj[fill[ib[i]]++] = {ia[i], g.centroid_dist[inner_edge[i]]};
      }
    }
    std::vector<Index> row_end(n_ab);
    for (Index r = 0; r < n_ab; ++r) {  // rows hold ~3 arcs: insertion sort, merge duplicates
      const Index b0 = row_start[r], b1 = row_start[r + 1];
      for (Index i = b0 + 1; i < b1; ++i)
        for (Index j = i; j > b0 && adj[j - 1].first > adj[j].first; --j)
          std::swap(adj[j - 1], adj[j]);
      Index out = b0;
      for (Index j = b0; j < b1; ++j) {
        if (out > b0 && adj[out - 1].first == adj[j].first)
          adj[out - 1].second += adj[j].second;
        else
          adj[out++] = adj[j];
      }
      row_end[r] = out;
    }
    std::vector<double> dist(n_ab, kInf);
    using Item = std::pair<double, Index>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> heap;
    for (std::size_t i = 0; i < ia.size(); ++i)
      if (lab_ab[ia[i]] != lab_ab[ib[i]])
        for (const Index s : {ia[i], ib[i]})
          if (dist[s] != 0.0) {
            dist[s] = 0.0;
            heap.emplace(0.0, s);
          }
    std::vector<char> done(n_ab, 0);
    while (!heap.empty()) {
      const auto [d, u] = heap.top();
      heap.pop();
      if (done[u]) continue;
      done[u] = 1;
      for (Index j = row_start[u]; j < row_end[u]; ++j) {
        const auto [v, w] = adj[j];
        const double nd = d + w;
        if (nd <= limit && nd < dist[v]) {
          dist[v] = nd;
          heap.emplace(nd, v);
        }
      }
    }
    std::vector<char> band(n_ab, 0);
    for (const Index part : {a, b}) {
      double depth = -kInf;
      for (Index i = 0; i < n_ab; ++i)
        if (lab_ab[i] == part) depth = std::max(depth, dist[i]);  // inf if any is unreached
      const double reach = std::min(width, max_band_share * depth);
      for (Index i = 0; i < n_ab; ++i)
        if (lab_ab[i] == part) band[i] = dist[i] <= reach;
    }

    // Nodes: band faces 0..k-1, source k, sink k+1. Arcs: dual edges with both ends in the band,
    // and those from a band face to a face of A (B) outside it, onto the source (sink).
    std::vector<Index> node(n_ab, -1);
    Index k = 0;
    for (Index i = 0; i < n_ab; ++i)
      if (band[i]) node[i] = k++;
    const Index src = k, snk = k + 1;
    auto terminal = [&](Index i) { return band[i] ? node[i] : (lab_ab[i] == a ? src : snk); };
    MaxFlow flow(k + 2);
    bool has_src = false, has_snk = false;
    std::int64_t old_cut = 0;
    for (std::size_t i = 0; i < ia.size(); ++i) {
      if (!band[ia[i]] && !band[ib[i]]) continue;
      const Index na = terminal(ia[i]), nb = terminal(ib[i]);
      const std::int64_t c = integer_capacity(cap[inner_edge[i]], cap_scale);
      has_src |= na == src || nb == src;
      has_snk |= na == snk || nb == snk;
      if (lab_ab[ia[i]] != lab_ab[ib[i]]) old_cut += c;
      flow.add_undirected(na, nb, c);
    }
    // The crease (Σ dihedral × length over concave edges) and length of the edges between faces
    // labelled a and b by `lab` (scoring form).
    auto record = [&](const std::vector<Index>& lab, std::vector<PairCrease>* into) {
      PairCrease pc{a, b, 0.0, 0.0};
      for (std::size_t i = 0; i < ia.size(); ++i) {
        if (lab[ia[i]] != lab[ib[i]]) add_cut_edge(pc, g, inner_edge[i], vertices);
      }
      pc.curve_length = cut_curve_length(pc);
      pc.refused = into == refused;
      into->push_back(pc);
    };
    if (!has_snk || !has_src) {
      result.log.push_back(tag + "kept (a side has no terminal)");
      if (creases) record(lab_ab, creases);
      continue;
    }
    const std::int64_t flow_value = flow.max_flow(src, snk);
    const std::vector<char> source_side = flow.reachable(src);
    std::vector<Index> new_lab = lab_ab;
    Index moved = 0;
    for (Index i = 0; i < n_ab; ++i)
      if (band[i]) {
        new_lab[i] = source_side[node[i]] ? a : b;
        moved += new_lab[i] != lab_ab[i];
      }
    if (creases) {  // the cut itself, whether or not refine_boundaries would take it
      record(new_lab, creases);
      continue;
    }
    if (moved == 0) {
      result.log.push_back(cat(tag, "unchanged (cut ", old_cut, ")"));
      continue;
    }
    const auto before = components(ia, ib, lab_ab, a, b);
    const auto after = components(ia, ib, new_lab, a, b);
    if (after.first > before.first || after.second > before.second) {
      result.log.push_back(tag + "kept (the cut would disconnect a part)");
      if (refused) record(new_lab, refused);
      continue;
    }
    IndexVector trial = labels;
    for (Index i = 0; i < n_ab; ++i) trial[faces_ab[i]] = new_lab[i];
    if (pair_loops(g, touch, trial, a, b, vsets) != before_loops) {
      result.log.push_back(tag + "kept (the cut would change the part graph)");
      if (refused) record(new_lab, refused);
      continue;
    }
    labels = std::move(trial);
    result.log.push_back(cat(tag, moved, " faces moved, cut ", old_cut, " -> ", flow_value));
  }
  result.moved_faces = (labels.array() != start.array()).count();
  return result;
}
}  // namespace

BoundaryRefinement refine_boundaries(VertexRef vertices, FaceRef faces,
                                     const Eigen::Ref<const IndexVector>& face_labels,
                                     double band_width, double convex_eta, double max_band_share) {
  return refine_impl(vertices, faces, face_labels, band_width, convex_eta, max_band_share, nullptr,
                     false);
}

std::vector<PairCrease> cut_creases(VertexRef vertices, FaceRef faces,
                                    const Eigen::Ref<const IndexVector>& face_labels,
                                    double band_width, double convex_eta, double max_band_share,
                                    bool sequential, IndexVector* labels_out,
                                    const DualGraph* graph, bool refused_on_cut) {
  if (graph && graph->face_a.size() != 3 * faces.rows() / 2)
    throw InvalidInputError("cut_creases: the dual graph was built from another mesh");
  if (sequential) {
    std::vector<PairCrease> refused;
    IndexVector labels = refine_impl(vertices, faces, face_labels, band_width, convex_eta,
                                     max_band_share, nullptr, true, graph,
                                     refused_on_cut ? &refused : nullptr).face_labels;
    auto out = boundary_creases(vertices, faces, labels, graph);
    // The cuts refused, after the boundaries (the merge filter's junction test weighs the two:
    // PartOptions::junction_cut_refused_on_cut).
    for (auto& pc : refused) out.push_back(std::move(pc));
    if (labels_out) *labels_out = std::move(labels);
    return out;
  }
  if (labels_out) *labels_out = face_labels;
  std::vector<PairCrease> out;
  refine_impl(vertices, faces, face_labels, band_width, convex_eta, max_band_share, &out, false,
              graph);
  return out;
}

std::vector<PairCrease> boundary_creases(VertexRef vertices, FaceRef faces,
                                         const Eigen::Ref<const IndexVector>& face_labels,
                                         const DualGraph* graph) {
  if (!graph) check_mesh("boundary_creases", vertices, faces);
  if (face_labels.size() != faces.rows())
    throw InvalidInputError(cat("boundary_creases: face_labels has ", face_labels.size(),
                                " entries for ", faces.rows(), " faces"));
  DualGraph own;
  if (!graph) own = dual_graph(vertices, faces, 1.0);
  const DualGraph& g = graph ? *graph : own;
  std::map<std::pair<Index, Index>, PairCrease> per_pair;
  for (Index e = 0; e < g.face_a.size(); ++e) {
    const Index la = face_labels[g.face_a[e]], lb = face_labels[g.face_b[e]];
    if (la == lb) continue;
    auto& pc = per_pair[{std::min(la, lb), std::max(la, lb)}];
    pc.a = std::min(la, lb);
    pc.b = std::max(la, lb);
    add_cut_edge(pc, g, e, vertices);
  }
  std::vector<PairCrease> out;
  for (auto& [key, pc] : per_pair) {
    pc.curve_length = cut_curve_length(pc);
    out.push_back(std::move(pc));
  }
  return out;
}

}  // namespace partgrasp::reeb
