// SPDX-License-Identifier: BSD-3-Clause
#include "partgrasp/reeb/reeb_graph.hpp"

#include "partgrasp/reeb/boundaries.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <set>
#include <tuple>
#include <unordered_map>

#include "mesh/topology.hpp"
#include "partgrasp/common/errors.hpp"
#include "partgrasp/mesh/validation.hpp"

namespace partgrasp::reeb {

using partgrasp::detail::cat;
namespace md = partgrasp::mesh::detail;
using Point = std::array<double, 3>;

namespace {

struct PolyVertex {
  Point p;
  double g;  // function value in band units
};
// A triangle clipped by two half-spaces has at most 5 vertices; keep it on the stack.
struct Polygon {
  std::array<PolyVertex, 8> v;
  int n = 0;
};

// Sutherland–Hodgman against g >= c (keep_above) or g <= c. f is linear on the triangle, so the
// crossing point interpolates both position and value.
Polygon clip(const Polygon& in, double c, bool keep_above) {
  Polygon out;
  for (int i = 0; i < in.n; ++i) {
    const auto& a = in.v[i];
    const auto& b = in.v[(i + 1) % in.n];
    const bool ia = keep_above ? a.g >= c : a.g <= c;
    const bool ib = keep_above ? b.g >= c : b.g <= c;
    if (ia) out.v[out.n++] = a;
    if (ia != ib) {
      const double t = (c - a.g) / (b.g - a.g);
      PolyVertex x;
      for (int k = 0; k < 3; ++k) x.p[k] = a.p[k] + t * (b.p[k] - a.p[k]);
      x.g = c;
      out.v[out.n++] = x;
    }
  }
  return out;
}

void area_centroid(const Polygon& poly, double& area, Point& centroid) {
  area = 0.0;
  centroid = {0, 0, 0};
  for (int i = 1; i + 1 < poly.n; ++i) {
    const auto& a = poly.v[0].p;
    const auto& b = poly.v[i].p;
    const auto& c = poly.v[i + 1].p;
    const double t = 0.5 * md::norm(md::cross(md::sub(b, a), md::sub(c, a)));
    area += t;
    for (int k = 0; k < 3; ++k) centroid[k] += t * (a[k] + b[k] + c[k]) / 3.0;
  }
  if (area > 0)
    for (auto& x : centroid) x /= area;
  else if (poly.n > 0)
    centroid = poly.v[0].p;
}

}  // namespace

ReebGraph build_reeb_graph(const VertexRef& vertices, const FaceRef& faces, const VectorXd& f,
                           Index levels) {
  const Index n = vertices.rows();
  if (f.size() != n)
    throw InvalidInputError(cat("build_reeb_graph: the function has ", f.size(),
                                " values but the mesh has ", n, " vertices"));
  if (levels < 1 || levels > 4096)
    throw InvalidInputError(cat("build_reeb_graph: levels must lie in [1, 4096], got ", levels));
  for (Index i = 0; i < n; ++i)
    if (!std::isfinite(f(i)))
      throw InvalidInputError(cat("build_reeb_graph: the function is not finite at vertex ", i));
  mesh::check_closed_manifold(vertices, faces, "build_reeb_graph");

  const auto pts = md::to_points(vertices);
  const auto tris = md::to_triangles(faces);
  const std::size_t m = tris.size();
  const double L = static_cast<double>(levels);
  const double fmin = f.minCoeff(), fmax = f.maxCoeff();
  const double range = fmax - fmin;

  // g = f rescaled to [0, L]; band k holds g in [k, k + 1). A value exactly on an interior
  // boundary is moved up by 1e-9 band widths so that no isoline passes through a vertex: each
  // isoline then crosses a triangle in one segment between two of its edges.
  std::vector<double> g(static_cast<std::size_t>(n), 0.0);
  for (Index i = 0; i < n; ++i) {
    double x = range > 0 ? (f(i) - fmin) / range * L : 0.0;
    const double r = std::round(x);
    if (r > 0 && r < L && std::abs(x - r) < 1e-9) x = r + 1e-9;
    g[i] = x;
  }
  auto band = [&](double x) {
    return std::min<Index>(levels - 1, std::max<Index>(0, static_cast<Index>(std::floor(x))));
  };

  // Pieces: (face, band) for every band a face overlaps, contiguous per face.
  std::vector<Index> piece_start(m + 1, 0), kmin(m), kmax(m);
  for (std::size_t t = 0; t < m; ++t) {
    const auto& tr = tris[t];
    const double lo = std::min({g[tr[0]], g[tr[1]], g[tr[2]]});
    const double hi = std::max({g[tr[0]], g[tr[1]], g[tr[2]]});
    kmin[t] = band(lo);
    kmax[t] = band(hi);
    piece_start[t + 1] = piece_start[t] + (kmax[t] - kmin[t] + 1);
  }
  const auto n_pieces = static_cast<std::size_t>(piece_start[m]);
  auto piece = [&](std::size_t t, Index k) {
    return static_cast<std::size_t>(piece_start[t] + (k - kmin[t]));
  };

  std::vector<double> p_area(n_pieces), p_gmin(n_pieces), p_gmax(n_pieces);
  std::vector<Point> p_centroid(n_pieces);
  std::vector<Index> p_face(n_pieces), p_band(n_pieces);
  for (std::size_t t = 0; t < m; ++t) {
    const auto& tr = tris[t];
    Polygon tri;
    tri.n = 3;
    for (int c = 0; c < 3; ++c) tri.v[c] = {pts[tr[c]], g[tr[c]]};
    const double tmin = std::min({g[tr[0]], g[tr[1]], g[tr[2]]});
    const double tmax = std::max({g[tr[0]], g[tr[1]], g[tr[2]]});
    for (Index k = kmin[t]; k <= kmax[t]; ++k) {
      Polygon poly = tri;
      if (k > kmin[t]) poly = clip(poly, static_cast<double>(k), true);
      if (k < kmax[t]) poly = clip(poly, static_cast<double>(k + 1), false);
      const auto pi = piece(t, k);
      area_centroid(poly, p_area[pi], p_centroid[pi]);
      p_face[pi] = static_cast<Index>(t);
      p_band[pi] = k;
      p_gmin[pi] = std::max(tmin, static_cast<double>(k));
      p_gmax[pi] = std::min(tmax, static_cast<double>(k + 1));
    }
  }

  // Pieces of one band in faces sharing an edge are connected when the edge's value range
  // overlaps that band: the band's region then crosses the edge.
  md::UnionFind uf(n_pieces);
  const auto he = md::sorted_half_edges(tris);
  md::for_each_edge(he, [&](std::size_t b, std::size_t e) {
    if (e - b != 2) return;  // closed manifold: every edge has two faces
    const double lo = std::min(g[he[b].lo], g[he[b].hi]);
    const double hi = std::max(g[he[b].lo], g[he[b].hi]);
    const auto t1 = static_cast<std::size_t>(he[b].face), t2 = static_cast<std::size_t>(he[b + 1].face);
    for (Index k = band(lo); k <= band(hi); ++k) uf.unite(piece(t1, k), piece(t2, k));
  });

  // Number nodes by (band, first piece) so that the graph is deterministic.
  std::vector<std::size_t> root_of(n_pieces);
  std::vector<std::pair<Index, std::size_t>> keys;
  for (std::size_t p = 0; p < n_pieces; ++p) {
    root_of[p] = uf.find(p);
    if (root_of[p] == p) keys.emplace_back(p_band[p], p);
  }
  std::sort(keys.begin(), keys.end());
  std::vector<Index> node_of_root(n_pieces, -1);
  ReebGraph out;
  out.levels = levels;
  out.vertex_value = f;
  out.nodes.resize(keys.size());
  for (std::size_t i = 0; i < keys.size(); ++i) {
    node_of_root[keys[i].second] = static_cast<Index>(i);
    out.nodes[i].level = keys[i].first;
    out.nodes[i].f_min = INFINITY;
    out.nodes[i].f_max = -INFINITY;
  }
  out.piece_face.resize(static_cast<Index>(n_pieces));
  out.piece_node.resize(static_cast<Index>(n_pieces));
  out.piece_area.resize(static_cast<Index>(n_pieces));
  auto to_f = [&](double x) { return range > 0 ? fmin + x / L * range : fmin; };
  for (std::size_t p = 0; p < n_pieces; ++p) {
    const Index node = node_of_root[root_of[p]];
    auto& nd = out.nodes[node];
    nd.area += p_area[p];
    for (int k = 0; k < 3; ++k) nd.centroid[k] += p_area[p] * p_centroid[p][k];
    nd.f_min = std::min(nd.f_min, to_f(p_gmin[p]));
    nd.f_max = std::max(nd.f_max, to_f(p_gmax[p]));
    out.piece_face(static_cast<Index>(p)) = p_face[p];
    out.piece_node(static_cast<Index>(p)) = node;
    out.piece_area(static_cast<Index>(p)) = p_area[p];
  }
  for (auto& nd : out.nodes)
    if (nd.area > 0)
      for (auto& x : nd.centroid) x /= nd.area;

  // A vertex lies inside its band's region, which is connected around it across the fan, so any
  // incident face gives its node.
  out.vertex_node = IndexVector::Constant(n, -1);
  for (std::size_t t = 0; t < m; ++t)
    for (int c = 0; c < 3; ++c) {
      const Index v = tris[t][c];
      if (out.vertex_node(v) < 0) out.vertex_node(v) = node_of_root[root_of[piece(t, band(g[v]))]];
    }
  for (Index v = 0; v < n; ++v)
    if (out.vertex_node(v) >= 0) out.nodes[out.vertex_node(v)].vertices.push_back(v);

  out.face_node.resize(static_cast<Index>(m));
  for (std::size_t t = 0; t < m; ++t) {
    std::size_t best = piece(t, kmin[t]);
    for (Index k = kmin[t]; k <= kmax[t]; ++k)
      if (p_area[piece(t, k)] > p_area[best]) best = piece(t, k);
    out.face_node(static_cast<Index>(t)) = node_of_root[root_of[best]];
  }

  // Edges: the isoline at k + 1 separates pieces k and k + 1 of a face.
  std::map<std::pair<Index, Index>, double> edge_length;
  std::vector<Point> iso_mid;
  std::vector<double> iso_len;
  std::vector<std::pair<Index, Index>> iso_key;
  for (std::size_t t = 0; t < m; ++t) {
    const auto& tr = tris[t];
    for (Index k = kmin[t]; k < kmax[t]; ++k) {
      const double c = static_cast<double>(k + 1);
      Point q[2];
      int nq = 0;
      for (int i = 0; i < 3 && nq < 2; ++i) {
        const Index a = tr[i], b = tr[(i + 1) % 3];
        if ((g[a] - c) * (g[b] - c) < 0) {
          const double s = (c - g[a]) / (g[b] - g[a]);
          for (int d = 0; d < 3; ++d) q[nq][d] = pts[a][d] + s * (pts[b][d] - pts[a][d]);
          ++nq;
        }
      }
      const double len = nq == 2 ? md::norm(md::sub(q[0], q[1])) : 0.0;
      const Index lo = node_of_root[root_of[piece(t, k)]];
      const Index hi = node_of_root[root_of[piece(t, k + 1)]];
      edge_length[{lo, hi}] += len;
      if (nq == 2) {
        iso_mid.push_back({0.5 * (q[0][0] + q[1][0]), 0.5 * (q[0][1] + q[1][1]), 0.5 * (q[0][2] + q[1][2])});
        iso_len.push_back(len);
        iso_key.emplace_back(lo, hi);
      }
    }
  }
  out.edges.reserve(edge_length.size());
  std::map<std::pair<Index, Index>, Index> edge_index;
  for (const auto& [key, len] : edge_length) {
    edge_index[key] = static_cast<Index>(out.edges.size());
    out.edges.push_back({key.first, key.second, len});
  }
  const auto ns = static_cast<Index>(iso_mid.size());
  out.isoline_points.resize(ns, 3);
  out.isoline_length.resize(ns);
  out.isoline_edge.resize(ns);
  for (Index i = 0; i < ns; ++i) {
    for (int k = 0; k < 3; ++k) out.isoline_points(i, k) = iso_mid[i][k];
    out.isoline_length(i) = iso_len[i];
    out.isoline_edge(i) = edge_index[iso_key[i]];
  }
  return out;
}

namespace {

struct Neighbour {
  Index node;
  double length;
};

// For every vertex, the nearest vertex on the far side of the wall it belongs to, or -1: a vertex
// u within `thickness` of v that lies behind v (inside the solid, (u - v)·n_v < 0) and faces the
// other way (n_u·n_v < -0.5, i.e. within 60° of anti-parallel). This is a vertex-sampled shape
// diameter (Shapira, Shamir, Cohen-Or 2008): only points across the material qualify, so an arm
// beside a torso (across air: u in front of v) never does. Grid hashing with the thickness as cell.
// `dist` receives each opposite's distance (infinity where there is none): the nearest vertex
// within a smaller thickness t is this one when its distance is below t, so one search serves
// several thicknesses.
std::vector<Index> opposite_vertices(const std::vector<Point>& pts,
                                     const std::vector<std::array<Index, 3>>& tris,
                                     double thickness, std::vector<double>& dist) {
  const std::size_t n = pts.size();
  std::vector<Index> opp(n, -1);
  dist.assign(n, INFINITY);
  if (!(thickness > 0)) return opp;
  std::vector<Point> normal(n, Point{0, 0, 0});
  for (const auto& t : tris) {
    // Area-weighted vertex normals: the unnormalised face normal is twice the face area.
    const auto c = md::cross(md::sub(pts[t[1]], pts[t[0]]), md::sub(pts[t[2]], pts[t[0]]));
    for (int k = 0; k < 3; ++k)
      for (int j = 0; j < 3; ++j) normal[t[k]][j] += c[j];
  }
  for (auto& nv : normal) {
    const double l = md::norm(nv);
    if (l > 0)
      for (auto& x : nv) x /= l;
  }
  // Vertices sorted by grid cell (cell side = thickness) into contiguous arrays, so that the
  // 27-cell neighbourhood of a cell is looked up once for all its vertices and each candidate
  // cell is streamed from memory (positions and normals side by side). The per-pair tests are the
  // ones above; the result is the same as scanning every vertex of the 27 cells.
  using Key = std::array<std::int64_t, 3>;
  struct KeyHash {
    std::size_t operator()(const Key& k) const {
      return static_cast<std::size_t>(k[0] * 73856093LL ^ k[1] * 19349663LL ^ k[2] * 83492791LL);
    }
  };
  auto cell = [&](const Point& p) {
    return Key{static_cast<std::int64_t>(std::floor(p[0] / thickness)),
               static_cast<std::int64_t>(std::floor(p[1] / thickness)),
               static_cast<std::int64_t>(std::floor(p[2] / thickness))};
  };
  std::vector<std::pair<Key, Index>> keyed(n);
  for (std::size_t v = 0; v < n; ++v) keyed[v] = {cell(pts[v]), static_cast<Index>(v)};
  std::sort(keyed.begin(), keyed.end());
  struct Sample {
    double p[3], nrm[3];
    Index id;
  };
  std::vector<Sample> sample(n);
  std::vector<std::size_t> cell_start;
  std::vector<Key> cell_key;
  std::unordered_map<Key, std::size_t, KeyHash> cell_of;
  cell_of.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Index v = keyed[i].second;
    sample[i] = {{pts[v][0], pts[v][1], pts[v][2]},
                 {normal[v][0], normal[v][1], normal[v][2]}, v};
    if (i == 0 || keyed[i].first != keyed[i - 1].first) {
      cell_of.emplace(keyed[i].first, cell_key.size());
      cell_key.push_back(keyed[i].first);
      cell_start.push_back(i);
    }
  }
  cell_start.push_back(n);
  const double t2 = thickness * thickness;
  std::vector<std::size_t> nearby;
  for (std::size_t c = 0; c + 1 < cell_start.size(); ++c) {
    nearby.clear();
    const auto& key = cell_key[c];
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = cell_of.find({key[0] + dx, key[1] + dy, key[2] + dz});
          if (it != cell_of.end()) nearby.push_back(it->second);
        }
    for (std::size_t i = cell_start[c]; i < cell_start[c + 1]; ++i) {
      const Sample& sv = sample[i];
      double best = t2;
      Index arg = -1;
      for (const std::size_t nc : nearby)
        for (std::size_t j = cell_start[nc]; j < cell_start[nc + 1]; ++j) {
          const Sample& su = sample[j];
          const double d0 = su.p[0] - sv.p[0], d1 = su.p[1] - sv.p[1], d2v = su.p[2] - sv.p[2];
          const double d2 = d0 * d0 + d1 * d1 + d2v * d2v;
          // Ties at the same distance go to the lowest vertex id (independent of scan order);
          // nothing at exactly `thickness` or beyond qualifies.
          if (d2 > best || (d2 == best && (arg < 0 || su.id > arg))) continue;
          if (su.nrm[0] * sv.nrm[0] + su.nrm[1] * sv.nrm[1] + su.nrm[2] * sv.nrm[2] >= -0.5) continue;
          if (d0 * sv.nrm[0] + d1 * sv.nrm[1] + d2v * sv.nrm[2] >= 0) continue;
          best = d2;
          arg = su.id;
        }
      opp[static_cast<std::size_t>(sv.id)] = arg;
      if (arg >= 0) dist[static_cast<std::size_t>(sv.id)] = std::sqrt(best);
    }
  }
  return opp;
}

}  // namespace

PartSegmentation segment_parts(const VertexRef& vertices, const FaceRef& faces,
                               const ReebGraph& graph, const PartOptions& options) {
  if (!(options.min_part_area >= 0 && options.min_part_area < 1))
    throw InvalidInputError(cat("segment_parts: min_part_area must lie in [0, 1), got ",
                                options.min_part_area));
  if (!(options.concavity_threshold >= 0) || options.concavity_window < 0 ||
      !(options.concavity_radius >= 0))
    throw InvalidInputError("segment_parts: concavity_threshold, concavity_window and concavity_radius must be >= 0");
  if (!(options.thin_wall_share >= 0 && options.thin_wall_share <= 1) ||
      !(options.thin_wall_thickness >= 0))
    throw InvalidInputError(cat("segment_parts: thin_wall_share must lie in [0, 1] and "
                                "thin_wall_thickness be >= 0, got ", options.thin_wall_share, " and ",
                                options.thin_wall_thickness));
  if (!(options.thin_wall_bridge_thickness >= 0))
    throw InvalidInputError(cat("segment_parts: thin_wall_bridge_thickness must be >= 0, got ",
                                options.thin_wall_bridge_thickness));
  if (!(options.narrowing_ratio == 0 || options.narrowing_ratio >= 1))
    throw InvalidInputError(cat("segment_parts: narrowing_ratio must be 0 or >= 1, got ",
                                options.narrowing_ratio));
  if (!(options.concavity_girth_exponent >= 0 && options.concavity_girth_exponent <= 8))
    throw InvalidInputError(cat("segment_parts: concavity_girth_exponent must lie in [0, 8], got ",
                                options.concavity_girth_exponent));
  if (!(options.tip_persistence >= 0 && options.tip_persistence <= 1))
    throw InvalidInputError(cat("segment_parts: tip_persistence must lie in [0, 1], got ",
                                options.tip_persistence));
  if (!(options.dominance_ratio >= 1))
    throw InvalidInputError(cat("segment_parts: dominance_ratio must be >= 1, got ",
                                options.dominance_ratio));
  const auto N = static_cast<Index>(graph.nodes.size());
  if (graph.vertex_node.size() != vertices.rows() || graph.face_node.size() != faces.rows())
    throw InvalidInputError("segment_parts: the Reeb graph was built from another mesh");
  for (const auto& e : graph.edges)
    if (e.lower < 0 || e.lower >= N || e.upper < 0 || e.upper >= N)
      throw InvalidInputError(cat("segment_parts: Reeb edge (", e.lower, ", ", e.upper,
                                  ") names a node outside [0, ", N, ")"));

  std::vector<std::vector<Neighbour>> up(N), down(N);
  for (const auto& e : graph.edges) {
    up[e.lower].push_back({e.upper, e.boundary_length});
    down[e.upper].push_back({e.lower, e.boundary_length});
  }
  double total_area = 0;
  for (const auto& nd : graph.nodes) total_area += nd.area;

  // Persistence of every maximum (a node with nothing above), in levels, by the elder rule: sweep
  // the nodes from the top level down, uniting each with the components of its upper neighbours;
  // where components meet, every one but the one with the highest maximum (ties: lowest node)
  // dies, and its maximum's persistence is its top level minus the meeting node's level. The
  // global maximum (and the top of any branch that never meets another) never dies.
  std::vector<double> tip_levels(static_cast<std::size_t>(N), 0.0);
  if (options.flat_merge_keeps_tips_apart && options.tip_persistence > 0) {
    std::vector<Index> order(static_cast<std::size_t>(N));
    std::iota(order.begin(), order.end(), Index{0});
    std::stable_sort(order.begin(), order.end(), [&](Index a, Index b) {
      return graph.nodes[a].level > graph.nodes[b].level;
    });
    std::vector<Index> parent(static_cast<std::size_t>(N)), top(static_cast<std::size_t>(N));
    std::iota(parent.begin(), parent.end(), Index{0});
    std::iota(top.begin(), top.end(), Index{0});  // maximum node of each component (at its root)
    auto find = [&](Index x) {
      while (parent[x] != x) x = parent[x] = parent[parent[x]];
      return x;
    };
    for (Index x = 0; x < N; ++x) tip_levels[x] = up[x].empty() ? INFINITY : 0.0;
    for (const Index x : order) {
      std::vector<Index> roots;
      for (const auto& u : up[x]) {
        const Index r = find(u.node);
        if (std::find(roots.begin(), roots.end(), r) == roots.end()) roots.push_back(r);
      }
      if (roots.empty()) continue;
      auto elder = [&](Index a, Index b) {
        const Index la = graph.nodes[top[a]].level, lb = graph.nodes[top[b]].level;
        return la != lb ? la > lb : top[a] < top[b];
      };
      std::sort(roots.begin(), roots.end(), elder);
      for (std::size_t i = 1; i < roots.size(); ++i) {
        tip_levels[top[roots[i]]] =
            static_cast<double>(graph.nodes[top[roots[i]]].level - graph.nodes[x].level);
        parent[roots[i]] = roots[0];
      }
      parent[x] = roots[0];
    }
  }
  const double min_tip_levels = options.tip_persistence * static_cast<double>(graph.levels);
  // A tip: a maximum (nothing above) persisting over at least min_tip_levels (1e-9: the levels
  // are integers, the threshold a product of doubles).
  auto is_tip = [&](Index nd) {
    return up[nd].empty() && tip_levels[nd] >= min_tip_levels - 1e-9;
  };

  // Highest level reachable from each node going up the Reeb graph (nodes are ordered by level,
  // so one sweep from the last node down suffices).
  std::vector<Index> reach(static_cast<std::size_t>(N), 0);
  for (Index x = N - 1; x >= 0; --x) {
    reach[x] = graph.nodes[x].level;
    for (const auto& u : up[x]) reach[x] = std::max(reach[x], reach[u.node]);
  }
  std::vector<Index> absorbed(N, -1);  // node -> node of the part it was merged into
  auto resolve = [&](Index x) {
    while (absorbed[x] >= 0) x = absorbed[x];
    return x;
  };
  std::vector<Index> label(N);
  PartSegmentation out;
  std::vector<std::pair<Index, Index>> forced;  // Reeb edges merged across flat junctions
  // Loop crossings (see PartOptions::resolve_loop_crossings): the two Reeb edge indices (into the
  // node from below, out of it upwards) that count as one junction while their ends share a part.
  std::vector<std::pair<std::size_t, std::size_t>> crossings;
  auto edge_index = [&](Index lower, Index upper) {
    for (std::size_t i = 0; i < graph.edges.size(); ++i)
      if (graph.edges[i].lower == lower && graph.edges[i].upper == upper) return i;
    return graph.edges.size();
  };
  // Whether Reeb edge `skip` lies on a cycle: its ends stay connected without it.
  auto on_cycle = [&](std::size_t skip) {
    std::vector<std::vector<Index>> adj(static_cast<std::size_t>(N));
    for (std::size_t i = 0; i < graph.edges.size(); ++i) {
      if (i == skip) continue;
      adj[graph.edges[i].lower].push_back(graph.edges[i].upper);
      adj[graph.edges[i].upper].push_back(graph.edges[i].lower);
    }
    const Index from = graph.edges[skip].lower, to = graph.edges[skip].upper;
    std::vector<char> seen(static_cast<std::size_t>(N), 0);
    std::vector<Index> stack{from};
    seen[from] = 1;
    while (!stack.empty()) {
      const Index x = stack.back();
      stack.pop_back();
      if (x == to) return true;
      for (Index y : adj[x])
        if (!seen[y]) {
          seen[y] = 1;
          stack.push_back(y);
        }
    }
    return false;
  };

  // Concave crease measure per node: Σ |dihedral| · length over concave mesh edges, each edge
  // shared by the nodes of its two faces. A 90° crease all around a junction of girth g adds π/2·g.
  std::vector<double> concavity(static_cast<std::size_t>(N), 0.0);
  std::vector<Point> crease_mid;
  std::vector<double> crease_weight;
  std::vector<std::array<Index, 2>> crease_faces;
  double diag = 0.0;
  // The junction test on minimum-cut boundaries (PartOptions::junction_cut_band_width).
  const bool cut_test = options.concavity_threshold > 0 && options.junction_cut_band_width > 0;
  std::vector<double> face_area;  // with the cut test (its small-part rule), from the normals' loop
  DualGraph cut_graph;  // built once for every cut the junction test takes
  if (cut_test) cut_graph = dual_graph(vertices, faces, options.junction_cut_convex_eta);
  if (options.concavity_threshold > 0) {
    const auto tris = md::to_triangles(faces);
    const auto pts = md::to_points(vertices);
    std::vector<Point> normal(tris.size());
    if (cut_test) face_area.resize(tris.size());
    for (std::size_t t = 0; t < tris.size(); ++t) {
      auto c = md::cross(md::sub(pts[tris[t][1]], pts[tris[t][0]]), md::sub(pts[tris[t][2]], pts[tris[t][0]]));
      const double len = md::norm(c);
      if (cut_test) face_area[t] = 0.5 * len;  // md::face_area
      if (len > 0)
        for (auto& x : c) x /= len;
      normal[t] = c;
    }
    // Per-face gradient direction of the function: a crease counts in proportion to how well it
    // runs along the level sets (across the gradient), so a crease crossing a junction (a leg's
    // joint next to a split of the seat) does not pass for one running along it.
    const bool have_f = options.concavity_along_levels && graph.vertex_value.size() == vertices.rows();
    std::vector<Point> grad(tris.size(), Point{0, 0, 0});
    if (have_f) {
      for (std::size_t t = 0; t < tris.size(); ++t) {
        const auto& tr = tris[t];
        const auto e1 = md::sub(pts[tr[1]], pts[tr[0]]), e2 = md::sub(pts[tr[2]], pts[tr[0]]);
        const double d1 = graph.vertex_value(tr[1]) - graph.vertex_value(tr[0]);
        const double d2 = graph.vertex_value(tr[2]) - graph.vertex_value(tr[0]);
        // Gradient of the linear interpolant: solve in the face's plane via its normal.
        const auto& nrm = normal[t];
        const auto a = md::cross(nrm, e2), b2 = md::cross(e1, nrm);
        const double area2 = md::norm(md::cross(e1, e2));
        if (area2 <= 0) continue;
        Point gvec;
        for (int k = 0; k < 3; ++k) gvec[k] = (d1 * a[k] + d2 * b2[k]) / area2;
        const double gl = md::norm(gvec);
        if (gl > 0)
          for (int k = 0; k < 3; ++k) grad[t][k] = gvec[k] / gl;
      }
    }
    const auto he = md::sorted_half_edges(tris);
    md::for_each_edge(he, [&](std::size_t b, std::size_t e) {
      if (e - b != 2) return;
      const auto f1 = static_cast<std::size_t>(he[b].face), f2 = static_cast<std::size_t>(he[b + 1].face);
      const auto& n1 = normal[f1];
      const auto& n2 = normal[f2];
      // The edge is concave when f2's far vertex lies on the outer side of f1's plane.
      Index opp = tris[f2][0];
      for (int c = 0; c < 3; ++c)
        if (tris[f2][c] != he[b].lo && tris[f2][c] != he[b].hi) opp = tris[f2][c];
      const auto d = md::sub(pts[opp], pts[he[b].lo]);
      if (n1[0] * d[0] + n1[1] * d[1] + n1[2] * d[2] <= 0) return;
      const double cosang = std::clamp(n1[0] * n2[0] + n1[1] * n2[1] + n1[2] * n2[2], -1.0, 1.0);
      auto dir = md::sub(pts[he[b].hi], pts[he[b].lo]);
      const double len = md::norm(dir);
      double along = 1.0;
      if (have_f && len > 0) {
        Point gm{grad[f1][0] + grad[f2][0], grad[f1][1] + grad[f2][1], grad[f1][2] + grad[f2][2]};
        const double gl = md::norm(gm);
        if (gl > 0) {
          const double c = (dir[0] * gm[0] + dir[1] * gm[1] + dir[2] * gm[2]) / (len * gl);
          along = std::sqrt(std::max(0.0, 1.0 - c * c));
        }
      }
      const double w = std::acos(cosang) * len * along;
      concavity[graph.face_node(static_cast<Index>(f1))] += 0.5 * w;
      concavity[graph.face_node(static_cast<Index>(f2))] += 0.5 * w;
      const auto& pa = pts[he[b].lo];
      const auto& pb = pts[he[b].hi];
      crease_mid.push_back({0.5 * (pa[0] + pb[0]), 0.5 * (pa[1] + pb[1]), 0.5 * (pa[2] + pb[2])});
      crease_weight.push_back(w);
      crease_faces.push_back({static_cast<Index>(f1), static_cast<Index>(f2)});
    });
    diag = md::bbox_diagonal(pts);
  }
  // Thin walls: the vertex across the wall from each vertex, and the barycentric vertex areas.
  std::vector<Index> opposite;
  std::vector<double> opposite_dist, vertex_area;
  double wall = 0, bridge_wall = 0;  // the two thicknesses, in mesh units
  if (options.thin_wall_share > 0 &&
      (options.thin_wall_thickness > 0 || options.thin_wall_bridge_thickness > 0)) {
    const auto pts = md::to_points(vertices);
    const auto tris = md::to_triangles(faces);
    const double d = md::bbox_diagonal(pts);
    wall = options.thin_wall_thickness * d;
    bridge_wall = options.thin_wall_bridge_thickness * d;
    opposite = opposite_vertices(pts, tris, std::max(wall, bridge_wall), opposite_dist);
    vertex_area.assign(pts.size(), 0.0);
    for (const auto& t : tris) {
      const double a = md::face_area(pts, t) / 3.0;
      for (int k = 0; k < 3; ++k) vertex_area[t[k]] += a;
    }
  }
  // Concavity of the nodes within `concavity_window` levels of `start`, inside start's part, on
  // one side of the junction (dir -1: downwards, +1: upwards), found by a walk along Reeb edges.
  auto window_concavity = [&](Index start, const std::vector<Index>& lab, int dir) {
    const Index part = lab[start];
    const Index l0 = graph.nodes[start].level;
    std::vector<Index> stack{start};
    std::vector<char> seen(static_cast<std::size_t>(N), 0);
    seen[start] = 1;
    double sum = 0;
    while (!stack.empty()) {
      const Index x = stack.back();
      stack.pop_back();
      sum += concavity[x];
      for (const auto* nbrs : {&up[x], &down[x]})
        for (const auto& nb : *nbrs) {
          const Index y = nb.node;
          const Index dl = (graph.nodes[y].level - l0) * dir;
          if (seen[y] || lab[y] != part || dl < 0 || dl > options.concavity_window) continue;
          seen[y] = 1;
          stack.push_back(y);
        }
    }
    return sum;
  };

  // Crease attributed to each Reeb edge that is currently a junction: every concave edge goes to
  // the nearest junction isoline point within the radius (grid hashing with the radius as cell).
  auto attributed_concavity = [&](const std::vector<Index>& lab) {
    std::vector<double> per_edge(graph.edges.size(), 0.0);
    const double radius = options.concavity_radius * diag;
    if (radius <= 0) return per_edge;
    struct KeyHash {
      std::size_t operator()(const std::array<std::int64_t, 3>& k) const {
        return static_cast<std::size_t>(k[0] * 73856093LL ^ k[1] * 19349663LL ^ k[2] * 83492791LL);
      }
    };
    auto cell = [&](double x, double y, double z) {
      return std::array<std::int64_t, 3>{static_cast<std::int64_t>(std::floor(x / radius)),
                                         static_cast<std::int64_t>(std::floor(y / radius)),
                                         static_cast<std::int64_t>(std::floor(z / radius))};
    };
    std::unordered_map<std::array<std::int64_t, 3>, std::vector<Index>, KeyHash> grid;
    for (Index i = 0; i < graph.isoline_points.rows(); ++i) {
      const auto& e = graph.edges[graph.isoline_edge(i)];
      if (lab[resolve(e.lower)] == lab[resolve(e.upper)]) continue;
      grid[cell(graph.isoline_points(i, 0), graph.isoline_points(i, 1), graph.isoline_points(i, 2))]
          .push_back(i);
    }
    if (grid.empty()) return per_edge;
    for (std::size_t c = 0; c < crease_mid.size(); ++c) {
      const auto& p = crease_mid[c];
      const auto key = cell(p[0], p[1], p[2]);
      const double r2 = radius * radius;
      double best = r2;
      double best_girth = INFINITY;
      Index arg = -1;
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dz = -1; dz <= 1; ++dz) {
            auto it = grid.find({key[0] + dx, key[1] + dy, key[2] + dz});
            if (it == grid.end()) continue;
            for (Index i : it->second) {
              const double ddx = graph.isoline_points(i, 0) - p[0];
              const double ddy = graph.isoline_points(i, 1) - p[1];
              const double ddz = graph.isoline_points(i, 2) - p[2];
              const double d2 = ddx * ddx + ddy * ddy + ddz * ddz;
              if (d2 >= r2) continue;
              // Narrowest mode: the crease belongs to the thinnest junction within reach (the
              // protrusion it rings: a leg's hip, not the wide isoline across the body beside
              // it), the nearer one among equals; otherwise simply the nearest.
              double girth = options.concavity_to_narrowest
                                 ? graph.edges[graph.isoline_edge(i)].boundary_length
                                 : 0.0;
              // Girth-scaled distance (see PartOptions::concavity_girth_exponent): the sort key
              // is d * girth^alpha, compared through its square.
              if (!options.concavity_to_narrowest && options.concavity_girth_exponent > 0) {
                girth = d2 * std::pow(graph.edges[graph.isoline_edge(i)].boundary_length,
                                      2 * options.concavity_girth_exponent);
              }
              if (girth < best_girth || (girth == best_girth && d2 < best)) {
                best_girth = girth;
                best = d2;
                arg = i;
              }
            }
          }
      if (arg >= 0) per_edge[static_cast<std::size_t>(graph.isoline_edge(arg))] += crease_weight[c];
    }
    return per_edge;
  };

  // Per-face part of node labels `lab`: the part holding the largest share of the face's pieces.
  auto face_parts_of = [&](const std::vector<Index>& lab) {
    IndexVector fp(faces.rows());
    const Index np = graph.piece_face.size();
    Index i = 0;
    while (i < np) {
      const Index t = graph.piece_face(i);
      Index best = lab[graph.piece_node(i)];
      double best_area = -1;
      for (Index j = i; j < np && graph.piece_face(j) == t; ++j) {
        // A face spans at most a few bands: sum each part's share by a rescan of its pieces.
        double a = 0;
        const Index pj = lab[graph.piece_node(j)];
        for (Index k = i; k < np && graph.piece_face(k) == t; ++k)
          if (lab[graph.piece_node(k)] == pj) a += graph.piece_area(k);
        if (a > best_area || (a == best_area && pj < best)) {
          best_area = a;
          best = pj;
        }
      }
      fp(t) = best;
      while (i < np && graph.piece_face(i) == t) ++i;
    }
    return fp;
  };
  // Crease and length of each junction along its refined boundary (see
  // PartOptions::junction_cut_band_width): the parts' faces, each boundary moved onto the minimum
  // cut of refine_boundaries (Katz & Tal 2003, §4), then Σ dihedral × length over the concave mesh
  // edges between the two parts and Σ length over all of them.
  IndexVector cut_labels;  // the faces' parts after the cuts of the last cut_concavity
  // With junction_cut_once: the first cuts, their labels and one node of each of their parts.
  bool have_base = false;
  std::vector<PairCrease> base_cuts;
  IndexVector base_cut_labels;
  std::vector<Index> base_node;
  auto cut_concavity = [&](const std::vector<Index>& lab) {
    std::map<std::pair<Index, Index>, std::pair<double, double>> per_pair;
    std::vector<PairCrease> cuts;
    if (options.junction_cut_once && have_base) {
      // Parts only unite after the first cuts (creaseless merges, thin walls, small parts on
      // their cuts), so each pair's cut is the union of its members' first cuts.
      std::vector<Index> now(base_node.size());
      for (std::size_t p = 0; p < base_node.size(); ++p) now[p] = lab[base_node[p]];
      cut_labels.resize(base_cut_labels.size());
      for (Index f = 0; f < base_cut_labels.size(); ++f) cut_labels[f] = now[base_cut_labels[f]];
      // Refused cuts (junction_cut_refused_on_cut) unite apart from the boundaries.
      std::map<std::tuple<Index, Index, bool>, PairCrease> merged;
      for (const auto& pc : base_cuts) {
        const Index a = now[pc.a], b = now[pc.b];
        if (a == b) continue;
        auto& m = merged[{std::min(a, b), std::max(a, b), pc.refused}];
        m.refused = pc.refused;
        m.a = std::min(a, b);
        m.b = std::max(a, b);
        m.crease += pc.crease;
        m.length += pc.length;
        m.midpoints.insert(m.midpoints.end(), pc.midpoints.begin(), pc.midpoints.end());
        m.lengths.insert(m.lengths.end(), pc.lengths.begin(), pc.lengths.end());
        m.ends.insert(m.ends.end(), pc.ends.begin(), pc.ends.end());
      }
      for (auto& [key, m] : merged) {
        m.curve_length = cut_curve_length(m);
        cuts.push_back(std::move(m));
      }
    } else {
      const IndexVector fp = face_parts_of(lab);
      cuts = cut_creases(vertices, faces, fp, options.junction_cut_band_width,
                         options.junction_cut_convex_eta, 0.5, options.junction_cut_sequential,
                         &cut_labels, &cut_graph, options.junction_cut_refused_on_cut);
      if (options.junction_cut_once) {
        base_cuts = cuts;
        base_cut_labels = cut_labels;
        Index n_parts = 0;
        for (Index nd = 0; nd < N; ++nd) n_parts = std::max(n_parts, lab[nd] + 1);
        base_node.assign(static_cast<std::size_t>(n_parts), -1);
        for (Index nd = 0; nd < N; ++nd)
          if (base_node[lab[nd]] < 0) base_node[lab[nd]] = nd;
        have_base = true;
      }
    }
    auto len_of = [&](const PairCrease& pc) {
      return options.junction_cut_curve_length ? pc.curve_length : pc.length;
    };
    // PartOptions::junction_cut_refused_on_cut: a refused cut is read only where it runs along a
    // crease itself, and only raises its pair's score (a boundary of the labels is judged as
    // before).
    auto on_crease = [&](const PairCrease& pc) {
      return pc.refused && pc.crease >= options.concavity_threshold * len_of(pc);
    };
    auto raise = [&](const PairCrease& pc, double crease, double length) {
      const auto it = per_pair.find({pc.a, pc.b});
      if (it == per_pair.end()) return;  // no longer adjacent after the other cuts
      const auto [c0, l0] = it->second;
      if (crease * l0 > c0 * length) it->second = {crease, length};
    };
    if (!options.junction_cut_attribute) {
      for (const auto& pc : cuts)
        if (!pc.refused) per_pair[{pc.a, pc.b}] = {pc.crease, pc.length};
      for (const auto& pc : cuts)
        if (on_crease(pc)) raise(pc, pc.crease, pc.length);
      return per_pair;
    }
    // Every concave edge within the radius to the cut point minimising d × girth (the girth the
    // cut's length), as attributed_concavity does with isoline points.
    const double radius = options.concavity_radius * diag;
    if (!(radius > 0)) return per_pair;
    // Cut points hashed by cells of the radius, so each crease edge reads the 27 cells around it.
    struct KeyHash {
      std::size_t operator()(const std::array<std::int64_t, 3>& k) const {
        return static_cast<std::size_t>(k[0] * 73856093LL ^ k[1] * 19349663LL ^ k[2] * 83492791LL);
      }
    };
    auto cell = [&](const std::array<double, 3>& x) {
      return std::array<std::int64_t, 3>{static_cast<std::int64_t>(std::floor(x[0] / radius)),
                                         static_cast<std::int64_t>(std::floor(x[1] / radius)),
                                         static_cast<std::int64_t>(std::floor(x[2] / radius))};
    };
    std::vector<double> girth(cuts.size());
    for (std::size_t k = 0; k < cuts.size(); ++k)
      girth[k] = std::pow(cuts[k].length, options.concavity_girth_exponent);
    // Each concave edge to the nearest cut of `use`; with `refused_last`, to a refused cut only
    // where no other cut of `use` lies within the radius.
    auto attribute = [&](const std::vector<char>& use, bool refused_last) {
      std::vector<double> crease(cuts.size(), 0.0);
      std::unordered_map<std::array<std::int64_t, 3>,
                         std::vector<std::pair<std::size_t, std::size_t>>, KeyHash> grid;
      for (std::size_t k = 0; k < cuts.size(); ++k)
        if (use[k])
          for (std::size_t i = 0; i < cuts[k].midpoints.size(); ++i)
            grid[cell(cuts[k].midpoints[i])].emplace_back(k, i);
      for (std::size_t c = 0; c < crease_mid.size(); ++c) {
        const auto& p = crease_mid[c];
        // best[1], arg[1]: the nearest refused cut (refused_last).
        double best[2] = {INFINITY, INFINITY};
        std::size_t arg[2] = {cuts.size(), cuts.size()};
        // With junction_cut_own_part: a crease between two parts counts for their junction only,
        // one inside a part for a junction of that part only.
        const Index pa = cut_labels(crease_faces[c][0]), pb = cut_labels(crease_faces[c][1]);
        const auto key0 = cell(p);
        for (int dx = -1; dx <= 1; ++dx)
          for (int dy = -1; dy <= 1; ++dy)
            for (int dz = -1; dz <= 1; ++dz) {
              const auto it = grid.find({key0[0] + dx, key0[1] + dy, key0[2] + dz});
              if (it == grid.end()) continue;
              for (const auto& [k, i] : it->second) {
                if (options.junction_cut_own_part) {
                  const bool eligible =
                      pa != pb ? (std::min(pa, pb) == cuts[k].a && std::max(pa, pb) == cuts[k].b)
                               : (cuts[k].a == pa || cuts[k].b == pa);
                  if (!eligible) continue;
                }
                const auto& q = cuts[k].midpoints[i];
                const double d2 = (q[0] - p[0]) * (q[0] - p[0]) + (q[1] - p[1]) * (q[1] - p[1]) +
                                  (q[2] - p[2]) * (q[2] - p[2]);
                if (d2 >= radius * radius) continue;
                const double key = std::sqrt(d2) * girth[k];
                const int tier = refused_last && cuts[k].refused;
                // Ties to the lowest pair, whatever the cells' order.
                if (key < best[tier] || (key == best[tier] && k < arg[tier])) {
                  best[tier] = key;
                  arg[tier] = k;
                }
              }
            }
        const std::size_t to = arg[0] < cuts.size() ? arg[0] : arg[1];
        if (to < cuts.size()) crease[to] += crease_weight[c];
      }
      return crease;
    };
    // The boundaries of the labels, attributed among themselves.
    std::vector<char> use(cuts.size());
    for (std::size_t k = 0; k < cuts.size(); ++k) use[k] = !cuts[k].refused;
    const auto crease = attribute(use, false);
    for (std::size_t k = 0; k < cuts.size(); ++k)
      if (use[k]) per_pair[{cuts[k].a, cuts[k].b}] = {crease[k], len_of(cuts[k])};
    // Refused cuts along creases in place of their pairs' boundaries, after every other
    // boundary: a crease another pair's boundary is nearest to stays with it (on a table whose
    // top and leg meet through a band of the top's corner, the corner/leg cut is refused and runs
    // on the crease the accepted top/corner cut already holds).
    std::set<std::pair<Index, Index>> replaced;
    for (const auto& pc : cuts)
      if (on_crease(pc)) replaced.insert({pc.a, pc.b});
    if (replaced.empty()) return per_pair;
    for (std::size_t k = 0; k < cuts.size(); ++k)
      use[k] = replaced.count({cuts[k].a, cuts[k].b}) ? on_crease(cuts[k]) : !cuts[k].refused;
    const auto crease_refused = attribute(use, true);
    for (std::size_t k = 0; k < cuts.size(); ++k)
      if (cuts[k].refused && use[k]) raise(cuts[k], crease_refused[k], len_of(cuts[k]));
    return per_pair;
  };

  // Whether the branch above node x is longer than it is wide (PartOptions::
  // narrowing_elongation): the path through the centroids of the active nodes from x up the
  // chain it starts (while each node has one active upper neighbour: the protrusion itself, up
  // to its top or its first split, not on into a limb beyond a split) against the diameter
  // girth / π of the isoline at x. The top node's centroid lies inside its cap, so the path
  // underestimates the branch's length by up to half a band: a conservative test.
  auto elongated = [&](Index x, double girth) {
    double length = 0;
    for (;;) {
      Index next = -1;
      int n_next = 0;
      for (const auto& u : up[x]) {
        if (absorbed[u.node] >= 0) continue;
        ++n_next;
        next = u.node;
      }
      if (n_next != 1) break;
      const auto& a = graph.nodes[x].centroid;
      const auto& b = graph.nodes[next].centroid;
      length += std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                          (a[2] - b[2]) * (a[2] - b[2]));
      x = next;
    }
    return length * 3.14159265358979323846 >= girth;
  };

  for (;;) {
    // Label: walk up the levels; a node joins the part below it unless it starts a branch.
    md::UnionFind uf(static_cast<std::size_t>(N));
    auto active = [&](Index x) { return absorbed[x] < 0; };
    // Nodes in a part that a narrowing started (carried up its continuations): a protrusion
    // begins once, so the elongation test does not cut a second narrowing on the same chain
    // (built-in fourleg 3: the rump narrows at level 5 and the tail at 7; the tail's part then
    // holds the rump's cap and the boundary refinement moves its boundary onto the crease).
    std::vector<char> narrowed(static_cast<std::size_t>(N), 0);
    for (Index nd = 0; nd < N; ++nd) {
      if (!active(nd)) continue;
      std::vector<Neighbour> downs;
      for (const auto& d : down[nd])
        if (active(d.node)) downs.push_back(d);
      if (downs.empty()) continue;  // a minimum starts a part
      if (downs.size() == 1) {
        const Index p = downs[0].node;
        double mine = 0, other = 0;
        int n_up = 0;
        for (const auto& u : up[p]) {
          if (!active(u.node) && !options.splits_count_absorbed) continue;
          ++n_up;
          if (u.node == nd) mine = u.length; else other = std::max(other, u.length);
        }
        // Level-set cardinality unchanged (1 -> 1), or the dominant continuation of a split.
        if (!(n_up == 1 || mine >= options.dominance_ratio * other)) continue;
        if (options.narrowing_ratio > 0) {
          // A continuation whose isoline is much shorter than the one below its lower neighbour
          // (a leg leaving a table top's edge once the cap beside it was absorbed, a tail
          // leaving the rump) starts a part: the girth drop is the part boundary (see
          // PartOptions::narrowing_ratio).
          double below = 0;
          for (const auto& d : down[p])
            if (active(d.node)) below += d.length;
          // Only where a protrusion begins: the branch above reaches a persistent tip's number
          // of levels (tip_persistence), so the rounded end of a protrusion or a chair back's
          // knob, where the rings also shrink, does not become a part of its own.
          if (below >= options.narrowing_ratio * mine &&
              (static_cast<double>(reach[nd] - graph.nodes[nd].level) >= min_tip_levels - 1e-9 ||
               (options.narrowing_elongation && !narrowed[p] && elongated(nd, mine)))) {
            narrowed[nd] = 1;
            continue;
          }
        }
        narrowed[nd] = narrowed[p];
        uf.unite(nd, p);
        continue;
      }
      if (options.merge_follows_continuations) {
        // Keep the branches this node continues (see PartOptions::merge_follows_continuations):
        // d's only active upper neighbour is nd, or nd's boundary with d dominates d's others.
        std::vector<Neighbour> through;
        for (const auto& d : downs) {
          double mine = 0, other = 0;
          for (const auto& u : up[d.node]) {
            if (!active(u.node)) continue;
            if (u.node == nd) mine = u.length; else other = std::max(other, u.length);
          }
          if (other == 0 || mine >= options.dominance_ratio * other) through.push_back(d);
        }
        if (through.size() == 1) {
          uf.unite(nd, through[0].node);
          continue;
        }
        if (!through.empty()) downs.swap(through);
      }
      std::sort(downs.begin(), downs.end(), [](const Neighbour& a, const Neighbour& b) {
        return a.length != b.length ? a.length > b.length : a.node < b.node;
      });
      // A merge: continue the dominant branch, or close a loop of comparable branches (the top of
      // a handle) into one part.
      if (downs[0].length >= options.dominance_ratio * downs[1].length) {
        uf.unite(nd, downs[0].node);
      } else if (!options.merge_starts_part) {
        for (const auto& d : downs) uf.unite(nd, d.node);
      }
    }
    if (options.merge_one_level_parts) {
      // A part of one node with one lower neighbour and something above it joins the part
      // below (see PartOptions::merge_one_level_parts). Sizes are taken before any such union,
      // so the decision for a node does not depend on the order of the sweep.
      std::unordered_map<std::size_t, int> n_nodes;
      for (Index nd = 0; nd < N; ++nd)
        if (active(nd)) ++n_nodes[uf.find(static_cast<std::size_t>(nd))];
      std::vector<std::pair<Index, Index>> joins;
      for (Index nd = 0; nd < N; ++nd) {
        if (!active(nd) || n_nodes[uf.find(static_cast<std::size_t>(nd))] != 1) continue;
        Index below = -1;
        int n_down = 0;
        for (const auto& d : down[nd])
          if (active(d.node)) {
            ++n_down;
            below = d.node;
          }
        const bool has_up = std::any_of(up[nd].begin(), up[nd].end(),
                                        [&](const Neighbour& u) { return active(u.node); });
        if (n_down == 1 && has_up) joins.emplace_back(nd, below);
      }
      for (const auto& [a, b] : joins) uf.unite(a, b);
    }
    crossings.clear();
    if (options.resolve_loop_crossings) {
      // A node whose part passes through it (a lower and an upper neighbour in its own part) with
      // exactly one lower neighbour elsewhere, whose edge closes a loop, and exactly one upper
      // neighbour elsewhere: the split and the loop's closure fell into one band, so the two
      // branches are one part (see PartOptions::resolve_loop_crossings). Decided on the sweep's
      // parts before any union here, so the order of the nodes does not matter.
      std::vector<std::pair<Index, Index>> joins;
      for (Index nd = 0; nd < N; ++nd) {
        if (!active(nd)) continue;
        const auto root = uf.find(static_cast<std::size_t>(nd));
        Index in = -1, out_up = -1;
        int n_in = 0, n_out = 0, own_down = 0, own_up = 0;
        for (const auto& d : down[nd]) {
          if (!active(d.node)) continue;
          if (uf.find(static_cast<std::size_t>(d.node)) == root) ++own_down; else ++n_in, in = d.node;
        }
        for (const auto& u : up[nd]) {
          if (!active(u.node)) continue;
          if (uf.find(static_cast<std::size_t>(u.node)) == root) ++own_up; else ++n_out, out_up = u.node;
        }
        if (n_in != 1 || n_out != 1 || own_down == 0 || own_up == 0) continue;
        const auto e_in = edge_index(in, nd), e_out = edge_index(nd, out_up);
        if (e_in == graph.edges.size() || e_out == graph.edges.size() || !on_cycle(e_in)) continue;
        joins.emplace_back(in, out_up);
        crossings.emplace_back(e_in, e_out);
      }
      for (const auto& [a, b] : joins) uf.unite(a, b);
    }
    for (const auto& [a, b] : forced) uf.unite(resolve(a), resolve(b));
    std::map<std::size_t, Index> part_of_root;
    for (Index nd = 0; nd < N; ++nd) {
      if (!active(nd)) continue;
      const auto r = uf.find(static_cast<std::size_t>(nd));
      label[nd] = part_of_root.try_emplace(r, static_cast<Index>(part_of_root.size())).first->second;
    }
    for (Index nd = 0; nd < N; ++nd)
      if (!active(nd)) label[nd] = label[resolve(nd)];
    const auto P = static_cast<Index>(part_of_root.size());
    if (P <= 1) break;

    std::vector<double> area(P, 0.0);
    for (Index nd = 0; nd < N; ++nd) area[label[nd]] += graph.nodes[nd].area;
    // For the merge log: a part as "area% [lo-hi levels] tips".
    auto describe = [&](Index p) {
      Index lo = graph.levels, hi = -1;
      int n_tips = 0;
      for (Index nd = 0; nd < N; ++nd) {
        if (label[nd] != p || !active(nd)) continue;
        lo = std::min(lo, graph.nodes[nd].level);
        hi = std::max(hi, graph.nodes[nd].level);
        if (is_tip(nd)) ++n_tips;
      }
      const long permille = std::lround(1000 * area[p] / total_area);
      return cat(permille / 10, ".", permille % 10, "% [", lo, "-", hi, "] tips ", n_tips);
    };
    // The smallest part below the threshold that touches another part goes first; merging one at
    // a time lets the branches around it be re-decided without it.
    Index victim = -1;
    for (Index p = 0; p < P; ++p)
      if (area[p] < options.min_part_area * total_area && (victim < 0 || area[p] < area[victim]))
        victim = p;
    if (victim < 0 && !opposite.empty()) {
      // No small part left: two adjacent parts that are the two sides of one thin wall (the
      // inside and the outside of a cup, split where μ's level sets run over the rim) are one
      // part. Score of a pair: the area of the vertices of either part whose opposite lies in the
      // other, over the pair's area; the highest pair at or above the threshold merges first.
      // across: within thin_wall_thickness; across_bridge: within thin_wall_bridge_thickness.
      std::map<std::pair<Index, Index>, double> across, across_bridge;
      for (std::size_t v = 0; v < opposite.size(); ++v) {
        if (opposite[v] < 0) continue;
        const Index a = label[graph.vertex_node(static_cast<Index>(v))];
        const Index b = label[graph.vertex_node(opposite[v])];
        if (a == b) continue;
        if (opposite_dist[v] < wall) across[{std::min(a, b), std::max(a, b)}] += vertex_area[v];
        if (opposite_dist[v] < bridge_wall)
          across_bridge[{std::min(a, b), std::max(a, b)}] += vertex_area[v];
      }
      double best_share = options.thin_wall_share;
      const ReebEdge* best = nullptr;
      for (const auto& e : graph.edges) {
        const Index a = label[resolve(e.lower)], b = label[resolve(e.upper)];
        if (a == b) continue;
        const auto it = across.find({std::min(a, b), std::max(a, b)});
        if (it == across.end()) continue;
        const double share = it->second / (area[a] + area[b]);
        if (share >= best_share) {
          best_share = share;
          best = &e;
        }
      }
      if (best) {
        out.merge_log.push_back(cat("thin wall: ", describe(label[resolve(best->lower)]), " + ",
                                    describe(label[resolve(best->upper)]), " share ", best_share));
        forced.emplace_back(best->lower, best->upper);
        ++out.merged_thin_walls;
        continue;
      }
      if (bridge_wall > 0) {
        // No adjacent pair qualifies: two parts across one wall that μ's level sets keep apart by
        // a band between them (a cup's rim band between its inside and outside) merge with that
        // band (see PartOptions::thin_wall_bridge_thickness). Between the pair: the part sharing the
        // longest boundary with the two together, among those adjacent to both.
        std::map<std::pair<Index, Index>, double> boundary;  // (part, part) -> isoline length
        std::vector<Index> node_of(static_cast<std::size_t>(P), -1);
        for (Index nd = 0; nd < N; ++nd)
          if (active(nd) && node_of[label[nd]] < 0) node_of[label[nd]] = nd;
        for (const auto& e : graph.edges) {
          const Index a = label[resolve(e.lower)], b = label[resolve(e.upper)];
          if (a == b) continue;
          boundary[{a, b}] += e.boundary_length;
          boundary[{b, a}] += e.boundary_length;
        }
        double bridge_share = options.thin_wall_share;
        Index ba = -1, bb = -1, bc = -1;
        for (const auto& [pair, shared] : across_bridge) {
          const auto [a, b] = pair;
          if (boundary.count({a, b})) continue;
          const double share = shared / (area[a] + area[b]);
          if (share < bridge_share) continue;
          Index c_best = -1;
          double c_len = 0;
          for (Index c = 0; c < P; ++c) {
            const auto ia = boundary.find({a, c}), ib = boundary.find({b, c});
            if (ia == boundary.end() || ib == boundary.end()) continue;
            if (ia->second + ib->second > c_len) {
              c_len = ia->second + ib->second;
              c_best = c;
            }
          }
          if (c_best < 0) continue;
          bridge_share = share;
          ba = a, bb = b, bc = c_best;
        }
        if (bc >= 0) {
          out.merge_log.push_back(cat("thin wall via band: ", describe(ba), " + ", describe(bb),
                                      " through ", describe(bc), " share ", bridge_share));
          forced.emplace_back(node_of[ba], node_of[bc]);
          forced.emplace_back(node_of[bb], node_of[bc]);
          ++out.merged_thin_walls;
          continue;
        }
      }
    }
    if (victim < 0) {
      // No small part left: look for the flattest junction. A boundary that no concave crease
      // runs along is not a part boundary (minima rule, Hoffman & Richards 1984): the level set
      // split only because of the shape's extent (the two halves of a long table top, the strips
      // of a cup's body between the handle's attachments).
      if (options.concavity_threshold <= 0) break;
      double best_score = options.concavity_threshold;
      const ReebEdge* best = nullptr;
      const bool nearest = options.concavity_radius > 0;
      // For the log: the flattest junction the tip rule blocked, and the flattest one kept.
      double blocked_score = INFINITY, kept_score = INFINITY;
      const ReebEdge* blocked = nullptr;
      const ReebEdge* kept = nullptr;
      const auto per_edge = nearest && !cut_test ? attributed_concavity(label) : std::vector<double>{};
      const auto per_pair = cut_test ? cut_concavity(label)
                                     : std::map<std::pair<Index, Index>, std::pair<double, double>>{};
      if (cut_test && options.junction_cut_small_parts) {
        // A part that the cuts leave under min_part_area (a sliver between a limb's crease and
        // its isoline) is absorbed as the small-part rule does, by the neighbour it shares the
        // longest cut with (see PartOptions::junction_cut_small_parts).
        std::vector<double> cut_area(static_cast<std::size_t>(P), 0.0);
        for (Index f = 0; f < cut_labels.size(); ++f) cut_area[cut_labels[f]] += face_area[f];
        Index small = -1;
        for (Index p = 0; p < P; ++p)
          if (cut_area[p] < options.min_part_area * total_area &&
              (small < 0 || cut_area[p] < cut_area[small]))
            small = p;
        Index into = -1;
        double shared = 0;
        if (small >= 0)
          for (const auto& [pair, cl] : per_pair)
            if ((pair.first == small || pair.second == small) && cl.second > shared) {
              shared = cl.second;
              into = pair.first == small ? pair.second : pair.first;
            }
        if (into >= 0) {
          std::vector<Index> node_of(static_cast<std::size_t>(P), -1);
          for (Index nd = 0; nd < N; ++nd)
            if (active(nd) && node_of[label[nd]] < 0) node_of[label[nd]] = nd;
          const long permille = std::lround(1000 * cut_area[small] / total_area);
          out.merge_log.push_back(cat("small part on its cuts (", permille / 10, ".", permille % 10,
                                      "%): ", describe(small), " into ", describe(into)));
          forced.emplace_back(node_of[small], node_of[into]);
          ++out.merged_small_parts;
          continue;
        }
      }
      // Tips per part: maxima of f (nodes with nothing above) that are still active, i.e. whose
      // part was not absorbed as too small (a table top's corner caps are); see
      // PartOptions::flat_merge_keeps_tips_apart.
      std::vector<int> tips(static_cast<std::size_t>(P), 0);
      if (options.flat_merge_keeps_tips_apart)
        for (Index nd = 0; nd < N; ++nd)
          if (active(nd) && is_tip(nd)) ++tips[label[nd]];
      auto crease_of = [&](std::size_t ei) {
        const auto& e = graph.edges[ei];
        const Index a = resolve(e.lower), b = resolve(e.upper);
        return nearest ? per_edge[ei]
                       : window_concavity(a, label, -1) + window_concavity(b, label, +1);
      };
      // A loop crossing's two edges are one junction: judged together (see
      // PartOptions::resolve_loop_crossings).
      std::map<std::size_t, std::size_t> partner;
      for (const auto& [ea, eb] : crossings) {
        const auto& a = graph.edges[ea];
        const auto& b = graph.edges[eb];
        if (label[resolve(a.lower)] == label[resolve(b.upper)] &&
            label[resolve(a.lower)] != label[resolve(a.upper)]) {
          partner[ea] = eb;
          partner[eb] = ea;
        }
      }
      for (std::size_t ei = 0; ei < graph.edges.size(); ++ei) {
        const auto& e = graph.edges[ei];
        const Index a = resolve(e.lower), b = resolve(e.upper);
        if (label[a] == label[b] || e.boundary_length <= 0) continue;
        double score = 0;
        if (cut_test) {
          // The pair's whole refined boundary (every loop between them, so a loop crossing's two
          // edges count together). A pair whose refined boundary vanished (a part holding no
          // face's majority) has no crease to keep it.
          const auto it = per_pair.find({std::min(label[a], label[b]), std::max(label[a], label[b])});
          score = it == per_pair.end() || it->second.second <= 0
                      ? 0.0 : it->second.first / it->second.second;
        } else {
          double crease = crease_of(ei), length = e.boundary_length;
          if (const auto it = partner.find(ei); it != partner.end()) {
            crease += crease_of(it->second);
            length += graph.edges[it->second].boundary_length;
          }
          score = crease / length;
        }
        if (tips[label[a]] > 0 && tips[label[b]] > 0) {
          if (score < blocked_score) {
            blocked_score = score;
            blocked = &e;
          }
          continue;
        }
        if (score < kept_score) {
          kept_score = score;
          kept = &e;
        }
        if (score < best_score) {
          best_score = score;
          best = &e;
        }
      }
      auto log_junction = [&](const char* what, const ReebEdge& e, double score) {
        out.merge_log.push_back(cat(what, " at level ", graph.nodes[e.upper].level, ": ",
                                    describe(label[resolve(e.lower)]), " + ",
                                    describe(label[resolve(e.upper)]), " crease/length ", score));
      };
      if (!best) {
        if (blocked) log_junction("kept (tips)", *blocked, blocked_score);
        if (kept) log_junction("kept (crease)", *kept, kept_score);
        break;
      }
      log_junction("flat junction", *best, best_score);
      forced.emplace_back(best->lower, best->upper);
      ++out.merged_flat_junctions;
      continue;
    }
    // Its neighbour across the longest boundary, and the node there it touches most.
    std::map<Index, double> shared;  // node of another part -> boundary length
    for (const auto& e : graph.edges) {
      const Index a = e.lower, b = e.upper;
      if (label[a] == victim && label[b] != victim) shared[resolve(b)] += e.boundary_length;
      if (label[b] == victim && label[a] != victim) shared[resolve(a)] += e.boundary_length;
    }
    if (shared.empty()) break;  // cannot happen on a connected surface
    std::map<Index, double> by_part;
    for (const auto& [node, len] : shared) by_part[label[node]] += len;
    Index target_part = by_part.begin()->first;
    for (const auto& [p, len] : by_part)
      if (len > by_part[target_part]) target_part = p;
    Index target = -1;
    for (const auto& [node, len] : shared)
      if (label[node] == target_part && (target < 0 || len > shared[target])) target = node;
    out.merge_log.push_back(cat("small part: ", describe(victim), " into ", describe(target_part)));
    have_base = false;  // the Reeb nodes' parts change: the first cuts no longer apply
    for (Index nd = 0; nd < N; ++nd)
      if (active(nd) && label[nd] == victim) absorbed[nd] = target;
    ++out.merged_small_parts;
  }

  // Parts ordered by decreasing area (ties by first node) so that ids are stable.
  Index P = 0;
  for (Index nd = 0; nd < N; ++nd) P = std::max(P, label[nd] + 1);
  std::vector<double> area(P, 0.0);
  std::vector<Index> first(P, N);
  for (Index nd = 0; nd < N; ++nd) {
    area[label[nd]] += graph.nodes[nd].area;
    first[label[nd]] = std::min(first[label[nd]], nd);
  }
  std::vector<Index> order(P);
  std::iota(order.begin(), order.end(), Index{0});
  std::sort(order.begin(), order.end(), [&](Index a, Index b) {
    return area[a] != area[b] ? area[a] > area[b] : first[a] < first[b];
  });
  std::vector<Index> rank(P);
  for (Index i = 0; i < P; ++i) rank[order[i]] = i;

  out.node_part.resize(N);
  for (Index nd = 0; nd < N; ++nd) out.node_part(nd) = rank[label[nd]];
  out.vertex_part.resize(vertices.rows());
  for (Index v = 0; v < vertices.rows(); ++v) out.vertex_part(v) = out.node_part(graph.vertex_node(v));

  // Per-face label by the largest share of area (a face split by an isoline can span parts).
  const Index m = faces.rows();
  out.face_part.resize(m);
  {
    Index i = 0;
    const Index np = graph.piece_face.size();
    while (i < np) {
      const Index t = graph.piece_face(i);
      Index j = i;
      std::map<Index, double> share;
      while (j < np && graph.piece_face(j) == t) {
        share[out.node_part(graph.piece_node(j))] += graph.piece_area(j);
        ++j;
      }
      Index arg = share.begin()->first;
      for (const auto& [p, a] : share)
        if (a > share[arg]) arg = p;
      out.face_part(t) = arg;
      i = j;
    }
  }

  out.parts.resize(P);
  for (Index nd = 0; nd < N; ++nd) {
    auto& part = out.parts[out.node_part(nd)];
    const auto& node = graph.nodes[nd];
    part.nodes.push_back(nd);
    if (part.nodes.size() == 1) {
      part.f_min = node.f_min;
      part.f_max = node.f_max;
    }
    part.f_min = std::min(part.f_min, node.f_min);
    part.f_max = std::max(part.f_max, node.f_max);
    part.area += node.area;
    for (int k = 0; k < 3; ++k) part.centroid[k] += node.area * node.centroid[k];
    part.n_vertices += static_cast<Index>(node.vertices.size());
  }
  for (auto& part : out.parts) {
    if (part.area > 0)
      for (auto& x : part.centroid) x /= part.area;
    part.relative_area = total_area > 0 ? part.area / total_area : 0.0;
  }

  // PCA of each part's surface from its pieces (area-weighted centroids): pieces always exist,
  // whereas a thin part may hold few or no mesh vertices.
  {
    std::vector<Eigen::Matrix3d> cov(P, Eigen::Matrix3d::Zero());
    std::vector<std::vector<Eigen::Vector3d>> samples(P);
    for (Index i = 0; i < graph.piece_face.size(); ++i) {
      const Index p = out.node_part(graph.piece_node(i));
      const auto t = graph.piece_face(i);
      Eigen::Vector3d c = Eigen::Vector3d::Zero();
      for (int k = 0; k < 3; ++k) c += vertices.row(faces(t, k)).transpose() / 3.0;
      const Eigen::Vector3d mu(out.parts[p].centroid[0], out.parts[p].centroid[1], out.parts[p].centroid[2]);
      cov[p] += graph.piece_area(i) * (c - mu) * (c - mu).transpose();
      samples[p].push_back(c);
    }
    for (Index nd = 0; nd < N; ++nd)
      for (Index v : graph.nodes[nd].vertices) samples[out.node_part(nd)].push_back(vertices.row(v).transpose());
    for (Index p = 0; p < P; ++p) {
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov[p]);
      // Eigen sorts eigenvalues ascending; the principal axis is the last column.
      Eigen::Matrix3d axes;
      for (int k = 0; k < 3; ++k) axes.col(k) = es.eigenvectors().col(2 - k);
      for (int k = 0; k < 3; ++k) {
        double lo = INFINITY, hi = -INFINITY;
        for (const auto& s : samples[p]) {
          const double x = axes.col(k).dot(s);
          lo = std::min(lo, x);
          hi = std::max(hi, x);
        }
        out.parts[p].extents[k] = samples[p].empty() ? 0.0 : hi - lo;
        out.parts[p].principal_axis[k] = axes(k, 0);
      }
    }
  }

  // Part graph. Each Reeb edge is one isoline loop, so every Reeb edge between two parts is a
  // separate junction: a handle meets the body at two, and the loop it closes stays visible as a
  // double edge (cycle rank of the part multigraph = independent loops).
  std::map<std::pair<Index, Index>, PartEdge> between;
  for (const auto& e : graph.edges) {
    const Index a = out.node_part(e.lower), b = out.node_part(e.upper);
    if (a == b) continue;
    auto& pe = between[{std::min(a, b), std::max(a, b)}];
    pe.a = std::min(a, b);
    pe.b = std::max(a, b);
    pe.junctions += 1;
    pe.boundary_length += e.boundary_length;
  }
  // A loop crossing's two edges are one junction (see PartOptions::resolve_loop_crossings).
  for (const auto& [ea, eb] : crossings) {
    const Index a = out.node_part(graph.edges[ea].lower), b = out.node_part(graph.edges[ea].upper);
    if (a == b || out.node_part(graph.edges[eb].upper) != a) continue;
    between[{std::min(a, b), std::max(a, b)}].junctions -= 1;
    out.merge_log.push_back(cat("loop crossing at level ", graph.nodes[graph.edges[ea].upper].level,
                                ": parts ", std::min(a, b), " and ", std::max(a, b),
                                " meet there once"));
  }
  for (const auto& [key, pe] : between) out.edges.push_back(pe);
  return out;
}

}  // namespace partgrasp::reeb
