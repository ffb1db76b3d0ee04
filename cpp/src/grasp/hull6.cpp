// SPDX-License-Identifier: BSD-3-Clause
//
// A beneath-beyond convex hull for simplicial facets in 6-D: the wrench hull of every kept
// force-closure grasp (Ferrari–Canny ε and volume), which qhull built at ~5 ms a set, 65-85 % of
// a SHREC'07 table/fourleg grasp map's CPU time (session 9). The sets are small (40-48 points,
// 2000-2800 facets) and always full-dimensional (the caller rejects rank < 6), so a hull with
// none of qhull's generality (merging, any dimension, option parsing) and a cheap plane update
// does the same work in a fraction of the time (measured 2.8-3.1x faster per call on real, cone
// and random sets: benchmarks/bench_quality.py).
//
// References: the beneath-beyond method (P. McMullen, G. C. Shephard, "Convex Polytopes and the
// Upper Bound Conjecture", 1971; H. Edelsbrunner, "Algorithms in Combinatorial Geometry", 1987,
// §8.4) in quickhull's point order (C. B. Barber, D. P. Dobkin, H. Huhdanpaa, "The quickhull
// algorithm for convex hulls", ACM TOMS 22(4), 1996: outside sets, the farthest point first),
// and qhull's joggle (option QJ) for simplicial facets.
//
// Never a wrong answer: the result is verified (every input point beneath every facet, every
// plane through its vertices, every ridge shared by two facets); a failed check returns ok =
// false and the caller runs qhull as before.
#include "hull6.hpp"

#include <Eigen/Core>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace partgrasp::grasp::detail {

namespace {

constexpr int kD = 6;
constexpr double kMachEps = std::numeric_limits<double>::epsilon();

// Joggle, relative to the scale: each coordinate moves by up to this. Like qhull's QJ (which
// ended at 1.1e-10 .. 1.1e-9 relative on the real sets of session 9) it breaks the cone edges'
// degeneracy (8 points on a 2-flat per contact) so that every facet is a simplex, and it moves ε
// by ~1e-11 scale, two orders below kRelTol (1e-9 scale), the closure margin.
constexpr double kJoggle = 1e-11;

// Final check: every point at most this far above every facet, every facet plane at most this
// far from its own vertices (relative to the scale). It bounds what the hull's ε can differ from
// the exact hull's of the joggled points by, and sits far below the joggle's effect on ε.
constexpr double kCheckTol = 1e-12;

// A plane obtained by the two-plane combination whose estimated distance error exceeds this
// (relative) is recomputed by elimination: below the joggle (1e-11), so visibility decisions
// between a point and a facet are right whenever the joggle decides them clearly (the rest is
// kAmbiguous's). 1e-12 against 1e-13: the same answers on the real sets with 131 instead of 555
// eliminations a set.
constexpr double kMaxPlaneErr = 1e-12;

// A point this many error estimates or fewer from a plane is on it to working precision.
constexpr double kAmbiguous = 4.0;

// Caps that keep a pathological input from costing more than qhull would: more points than the
// closure check's power sums of vertex ids hold exactly in 64 bits, or far more facets than a
// 6-D hull of that many points has.
constexpr int kMaxPoints = 4096;
constexpr int kMaxFacets = 400000;

// Cache-line aligned, the topology (what the visibility search and the rotation about ridges
// read) in the first 80 bytes, the geometry after it.
struct alignas(64) Facet {
  int v[kD];         // vertex ids
  int nb[kD];        // nb[k]: the facet across the ridge opposite v[k]
  int hnew[kD];      // while visible: the new facet on its horizon ridge opposite v[k], or -1
  int visit;         // stamp of the last visibility search that tested this facet
  bool visible;      // its outcome
  bool alive;
  double n[kD];      // unit outward normal: the interior point is on the negative side
  double o;          // offset: n·x + o is the signed distance of x
  double err;        // estimated absolute error of that distance for |x| <= √6 scale
  double dtmp;       // the current apex's distance (set during its visibility search)
  double far_dist;   // the outside set's largest distance
  int out_head;      // first point of the outside set (linked through Work::next), -1 if none
  int far;           // the outside set's farthest point

  // A new live facet: empty outside set, not yet met by a visibility search.
  void start_live() {
    out_head = -1;
    far = -1;
    far_dist = 0.0;
    visit = 0;
    visible = false;
    alive = true;
  }
};


// Per-thread scratch space: a grasp map evaluates thousands of sets, and the vectors keep their
// capacity from one to the next (the grasp map may run on several threads).
struct Work {
  std::vector<double> P;  // joggled points, n × 6
  std::vector<Facet> F;
  std::vector<int> free_ids, next, visible, horizon_f, horizon_k, newf, pending;
  std::vector<std::int64_t> psum;  // verification: power sums of each facet's vertex ids
  std::vector<double> soa;  // verification: normals and offsets of the final facets, by column
  int stamp = 0;
};

thread_local Work work;

inline double dist(const Facet& f, const double* x) {
  double d = f.o;
  for (int k = 0; k < kD; ++k) d += f.n[k] * x[k];
  return d;
}

// The hyperplane through the 6 vertices by elimination: the system [v_i − v_0 (i = 1..5); hint]
// x = e_6 has the normal direction as its solution whenever the hint is not orthogonal to it (the
// hint is an approximate normal, or for the initial simplex a vector known to point outward).
// The offset is the mean over the vertices (halves the round-off of taking one). Oriented so that
// `inside` is on the negative side. False when the vertices are affinely dependent (to working
// precision).
bool plane_by_elimination(const double* P, const int* v, const double* hint, const double* inside,
                          double scale, Facet& f) {
  Eigen::Matrix<double, kD, kD> A;
  const double* p0 = P + kD * v[0];
  for (int i = 1; i < kD; ++i) {
    const double* pi = P + kD * v[i];
    for (int k = 0; k < kD; ++k) A(i - 1, k) = pi[k] - p0[k];
  }
  for (int k = 0; k < kD; ++k) A(kD - 1, k) = hint[k];
  Eigen::Matrix<double, kD, 1> b = Eigen::Matrix<double, kD, 1>::Zero();
  b[kD - 1] = 1.0;
  const Eigen::Matrix<double, kD, 1> x = A.partialPivLu().solve(b);
  const double len = x.norm();
  if (!std::isfinite(len) || !(len > 0.0)) return false;
  for (int k = 0; k < kD; ++k) f.n[k] = x[k] / len;
  double o = 0.0;
  for (int i = 0; i < kD; ++i) {
    const double* pi = P + kD * v[i];
    double d = 0.0;
    for (int k = 0; k < kD; ++k) d += f.n[k] * pi[k];
    o -= d;
  }
  f.o = o / kD;
  if (dist(f, inside) > 0.0) {
    for (int k = 0; k < kD; ++k) f.n[k] = -f.n[k];
    f.o = -f.o;
  }
  // The residual on the vertices is the error the elimination left, which the round-off of later
  // distance evaluations (a 6-term dot product of O(scale) values) adds to.
  double res = 0.0;
  for (int i = 0; i < kD; ++i) res = std::max(res, std::abs(dist(f, P + kD * v[i])));
  f.err = res + 16.0 * kMachEps * scale;
  return std::isfinite(f.o);
}

// 6! times the volume of the simplex (origin, facet), the cheap way: the facet's distance from
// the origin times 5! times its 5-volume, sqrt(det G) for the Gram matrix G of its 5 edges from
// the first vertex (LDLᵀ without pivoting: G is positive definite). That squares the edges'
// condition number, so a facet whose smallest pivot is below 1e-6 of G's largest diagonal (κ²
// past 1e6) returns -1 and gets abs_det6 instead. ~7 % of a hull less than abs_det6 alone, the
// volume as close to qhull's (7.6e-8 relative on the real sets; without the guard 8.5e-7).
inline double cone_det(const double* P, const int* v, double offset) {
  double e[kD - 1][kD];
  const double* p0 = P + kD * v[0];
  for (int i = 1; i < kD; ++i)
    for (int k = 0; k < kD; ++k) e[i - 1][k] = P[kD * v[i] + k] - p0[k];
  double G[kD - 1][kD - 1];
  for (int i = 0; i < kD - 1; ++i)
    for (int j = 0; j <= i; ++j) {
      double d = 0.0;
      for (int k = 0; k < kD; ++k) d += e[i][k] * e[j][k];
      G[i][j] = d;
    }
  double dmax = 0.0;
  for (int i = 0; i < kD - 1; ++i) dmax = std::max(dmax, G[i][i]);
  double det = 1.0, pmin = dmax;
  for (int c = 0; c < kD - 1; ++c) {
    const double piv = G[c][c];
    pmin = std::min(pmin, piv);
    det *= piv;
    const double inv = 1.0 / piv;
    for (int i = c + 1; i < kD - 1; ++i) {
      const double m = G[i][c] * inv;
      for (int j = c + 1; j <= i; ++j) G[i][j] -= m * G[j][c];
    }
  }
  if (!(pmin > 1e-6 * dmax)) return -1.0;
  return std::abs(offset) * std::sqrt(det);
}

// |det| of the 6×6 matrix whose rows are the facet's vertices: 6! times the volume of the
// simplex (origin, facet). Gaussian elimination with partial pivoting through a row index (no
// row swaps), unrolled by the compiler for the fixed size.
inline double abs_det6(const double* P, const int* v) {
  double a[kD][kD];
  for (int s = 0; s < kD; ++s)
    for (int k = 0; k < kD; ++k) a[s][k] = P[kD * v[s] + k];
  int row[kD] = {0, 1, 2, 3, 4, 5};
  double det = 1.0;
  for (int c = 0; c < kD; ++c) {
    int p = c;
    double best = std::abs(a[row[c]][c]);
    for (int r = c + 1; r < kD; ++r) {  // branch-free: the pivot rows are data-dependent
      const double x = std::abs(a[row[r]][c]);
      p = x > best ? r : p;
      best = x > best ? x : best;
    }
    if (best == 0.0) return 0.0;
    std::swap(row[c], row[p]);
    const double* pr = a[row[c]];
    det *= pr[c];
    const double inv = 1.0 / pr[c];
    for (int r = c + 1; r < kD; ++r) {
      double* ar = a[row[r]];
      const double m = ar[c] * inv;
      for (int k = c + 1; k < kD; ++k) ar[k] -= m * pr[k];
    }
  }
  return std::abs(det);
}

// splitmix64 (S. Vigna): a fixed-seed stream for the joggle, so a set's hull is the same on
// every run and on every thread.
inline double next_uniform(std::uint64_t& s) {
  std::uint64_t z = (s += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  z ^= z >> 31;
  return static_cast<double>(z >> 11) * (2.0 / 9007199254740992.0) - 1.0;  // [-1, 1)
}

}  // namespace

namespace {

Hull6Result attempt(const double* data, int n, double scale, bool want_volume, double joggle,
                    std::uint64_t seed) {
  Hull6Result res;
  if (n < kD + 1) {
    res.failure = 1;
    return res;
  }
  if (n > kMaxPoints) {
    res.failure = 6;
    return res;
  }
  Work& w = work;
  if (w.stamp > (1 << 30)) {  // stamps only need to differ from the last search's: restart them
    w.stamp = 0;
    for (Facet& f : w.F) f.visit = 0;
  }
  w.P.assign(data, data + static_cast<size_t>(kD) * static_cast<size_t>(n));
  const double jog = joggle * scale;
  for (double& x : w.P) x += jog * next_uniform(seed);
  const double* P = w.P.data();
  auto pt = [&](int i) { return P + static_cast<std::ptrdiff_t>(kD) * i; };

  // ---- Initial simplex: greedily the point farthest from the affine span of those chosen
  // (a large simplex keeps the interior point far from every facet and the first planes well
  // conditioned). The span's orthonormal basis by modified Gram–Schmidt.
  int simplex[kD + 1] = {0, 0, 0, 0, 0, 0, 0};
  {
    double mean[kD] = {0, 0, 0, 0, 0, 0};
    for (int i = 0; i < n; ++i)
      for (int k = 0; k < kD; ++k) mean[k] += pt(i)[k];
    for (double& m : mean) m /= n;
    double best = -1.0;
    for (int i = 0; i < n; ++i) {
      double d = 0.0;
      for (int k = 0; k < kD; ++k) d += (pt(i)[k] - mean[k]) * (pt(i)[k] - mean[k]);
      if (d > best) {
        best = d;
        simplex[0] = i;
      }
    }
    double basis[kD][kD];
    for (int j = 1; j <= kD; ++j) {
      int arg = -1;
      double far2 = -1.0;
      double far_r[kD] = {0, 0, 0, 0, 0, 0};
      for (int i = 0; i < n; ++i) {
        double r[kD];
        for (int k = 0; k < kD; ++k) r[k] = pt(i)[k] - pt(simplex[0])[k];
        for (int b = 0; b < j - 1; ++b) {
          double c = 0.0;
          for (int k = 0; k < kD; ++k) c += r[k] * basis[b][k];
          for (int k = 0; k < kD; ++k) r[k] -= c * basis[b][k];
        }
        double d = 0.0;
        for (int k = 0; k < kD; ++k) d += r[k] * r[k];
        if (d > far2) {
          far2 = d;
          arg = i;
          std::copy(r, r + kD, far_r);
        }
      }
      // Rank < 6 never reaches here (the caller's SVD test); this only guards against a set
      // that is full-dimensional by less than working precision.
      const double len = std::sqrt(far2);
      if (!(len > 1e-9 * scale)) {
        res.failure = 1;
        return res;
      }
      simplex[j] = arg;
      for (int k = 0; k < kD; ++k) basis[j - 1][k] = far_r[k] / len;
    }
  }
  double inside[kD] = {0, 0, 0, 0, 0, 0};
  for (int j = 0; j <= kD; ++j)
    for (int k = 0; k < kD; ++k) inside[k] += pt(simplex[j])[k] / (kD + 1);

  w.F.clear();
  w.free_ids.clear();
  w.pending.clear();
  w.next.assign(static_cast<size_t>(n), -1);
  for (int m = 0; m <= kD; ++m) {
    // Facet m omits simplex vertex m; its neighbour across vertex simplex[j] is facet j.
    Facet f{};
    int s = 0;
    double centre[kD] = {0, 0, 0, 0, 0, 0};
    for (int j = 0; j <= kD; ++j) {
      if (j == m) continue;
      f.v[s] = simplex[j];
      f.nb[s] = j;
      for (int k = 0; k < kD; ++k) centre[k] += pt(simplex[j])[k] / kD;
      ++s;
    }
    double hint[kD];
    for (int k = 0; k < kD; ++k) hint[k] = centre[k] - pt(simplex[m])[k];
    if (!plane_by_elimination(P, f.v, hint, inside, scale, f)) {
      res.failure = 5;
      return res;
    }
    f.start_live();
    w.F.push_back(f);
  }

  // A point joins the outside set of the facet it is farthest above (beyond the facet's error:
  // a point within it of the plane is coplanar, kept off, and covered by the final check).
  auto assign = [&](int q, const int* cand, int count) {
    int best = -1;
    double bd = 0.0;
    for (int c = 0; c < count; ++c) {
      const Facet& f = w.F[static_cast<size_t>(cand[c])];
      const double d = dist(f, pt(q));
      if (d > f.err && d > bd) {
        bd = d;
        best = cand[c];
      }
    }
    if (best < 0) return;  // inside the current hull: inside the final one
    Facet& f = w.F[static_cast<size_t>(best)];
    w.next[static_cast<size_t>(q)] = f.out_head;
    f.out_head = q;
    if (bd > f.far_dist || f.far < 0) {
      f.far = q;
      f.far_dist = bd;
    }
  };
  {
    int cand[kD + 1];
    for (int m = 0; m <= kD; ++m) cand[m] = m;
    for (int i = 0; i < n; ++i) {
      if (std::find(simplex, simplex + kD + 1, i) != simplex + kD + 1) continue;
      assign(i, cand, kD + 1);
    }
    for (int m = 0; m <= kD; ++m)
      if (w.F[static_cast<size_t>(m)].out_head >= 0) w.pending.push_back(m);
  }

  auto fail = [&](int why) {
    res.failure = why;
    return res;
  };

  // ---- Insert the points, each the farthest of a facet's outside set.
  while (!w.pending.empty()) {
    const int fid = w.pending.back();
    w.pending.pop_back();
    const Facet& top = w.F[static_cast<size_t>(fid)];
    if (!top.alive || top.out_head < 0) continue;
    const int apex = top.far;
    const double* pa = pt(apex);
    const int stamp = ++w.stamp;

    // Visible set: a search from the facet the apex is farthest above, over neighbours the apex
    // is above by more than their error; the others met on the way are across horizon ridges.
    w.visible.clear();
    w.horizon_f.clear();
    w.horizon_k.clear();
    {
      Facet& f0 = w.F[static_cast<size_t>(fid)];
      f0.visit = stamp;
      f0.visible = true;
      f0.dtmp = dist(f0, pa);
      std::fill(f0.hnew, f0.hnew + kD, -1);
      w.visible.push_back(fid);
    }
    for (size_t i = 0; i < w.visible.size(); ++i) {
      const int f = w.visible[i];
      for (int k = 0; k < kD; ++k) {
        const int g = w.F[static_cast<size_t>(f)].nb[k];
        Facet& G = w.F[static_cast<size_t>(g)];
        if (G.visit != stamp) {
          G.visit = stamp;
          G.dtmp = dist(G, pa);
          if (std::abs(G.dtmp) <= kAmbiguous * G.err) {
            // The apex within a few round-offs of the plane (a cone edge beside a facet through
            // its own cone's 2-flat: the joggle puts it ~1e-11 off, now and then far less).
            // First the plane from its vertices by elimination; if the apex is still within its
            // error, call the facet visible, with d = 2 err so that the combinations over its
            // ridges keep their signs: the new facets then pass at most ~err beyond the hull,
            // which the final check bounds. Calling it hidden leaves a reflex ridge, and when
            // the apex is within the joggle of that ridge's span its new facet has the apex's
            // neighbours up to 1e-3 above it. Measured on 447 real closure sets (session 9,
            // joggle 1e-11): "hidden" failed the final check on 56, giving up on the joggle
            // would have failed 362, "visible" failed 2 (both pass on the retry).
            if (!plane_by_elimination(P, G.v, G.n, inside, scale, G)) return fail(5);
            G.dtmp = dist(G, pa);
            if (std::abs(G.dtmp) <= kAmbiguous * G.err) {
              G.dtmp = std::max(G.dtmp, 2.0 * G.err);
            }
          }
          G.visible = G.dtmp > G.err;
          if (G.visible) {
            std::fill(G.hnew, G.hnew + kD, -1);
            w.visible.push_back(g);
            continue;
          }
        } else if (G.visible) {
          continue;
        }
        w.horizon_f.push_back(f);
        w.horizon_k.push_back(k);
      }
    }

    // New facets: each horizon ridge with the apex. Their planes by the two-plane combination
    // (below); their neighbours across the apex's side by a rotation about each ridge (further
    // below).
    const size_t nh = w.horizon_f.size();
    if (w.F.size() + nh > static_cast<size_t>(kMaxFacets)) return fail(6);
    w.newf.clear();
    for (size_t h = 0; h < nh; ++h) {
      const int f = w.horizon_f[h];
      const int k = w.horizon_k[h];
      int id;
      if (!w.free_ids.empty()) {
        id = w.free_ids.back();
        w.free_ids.pop_back();
      } else {
        id = static_cast<int>(w.F.size());
        w.F.emplace_back();
      }
      // References into F only after the emplace_back above (it may reallocate).
      const Facet& Fv = w.F[static_cast<size_t>(f)];
      const int g = Fv.nb[k];
      const Facet& Gh = w.F[static_cast<size_t>(g)];
      Facet& H = w.F[static_cast<size_t>(id)];
      for (int s = 0; s < kD; ++s) {
        H.v[s] = Fv.v[s];
        H.nb[s] = -1;
      }
      H.v[k] = apex;
      H.nb[k] = g;
      H.start_live();
      // The hyperplane through ridge R and the apex p is a combination of the two planes that
      // share R, visible f and horizon g: d_f·g − d_g·f vanishes on R (both do) and at p
      // (d_f d_g − d_g d_f), and with d_f > 0 ≥ d_g it keeps the interior point on the negative
      // side. O(d) against a 6×6 elimination (qhull's qh_gausselim, 25 % of its time). Its error
      // is the parents' scaled by (|d_f| + |d_g|) / |normal|, large where f and g are nearly
      // opposite; past kMaxPlaneErr the plane is recomputed by elimination.
      const double df = Fv.dtmp, dg = Gh.dtmp;
      double len2 = 0.0;
      for (int c = 0; c < kD; ++c) {
        H.n[c] = df * Gh.n[c] - dg * Fv.n[c];
        len2 += H.n[c] * H.n[c];
      }
      const double len = std::sqrt(len2);
      const double amp = (std::abs(df) + std::abs(dg)) / len;
      // Error of H(x) = (d_f g(x) − d_g f(x)) / |·|: the parents' plane errors scaled by amp.
      H.err = amp * (std::max(Fv.err, Gh.err) + 4.0 * kMachEps * scale);
      if (std::isfinite(amp) && H.err <= kMaxPlaneErr * scale) {
        H.o = (df * Gh.o - dg * Fv.o) / len;
        for (int c = 0; c < kD; ++c) H.n[c] /= len;
      } else {
        double hint[kD];
        const bool finite = std::isfinite(amp);
        for (int c = 0; c < kD; ++c) hint[c] = finite ? H.n[c] / len : Fv.n[c] + Gh.n[c];
        if (!plane_by_elimination(P, H.v, hint, inside, scale, H)) return fail(5);
      }
      // Point g's link to f at the new facet.
      Facet& G = w.F[static_cast<size_t>(g)];
      int j = 0;
      while (j < kD && G.nb[j] != f) ++j;
      if (j == kD) return fail(4);
      G.nb[j] = id;
      w.F[static_cast<size_t>(f)].hnew[k] = id;
      w.newf.push_back(id);
    }
    // The other five neighbours of each new facet H = R ∪ {apex}: across ridge vertex r, the new
    // facet on the next horizon ridge around Q = R \ {r}. Rotate about Q through the visible
    // facets from f (each holds Q and two more vertices: one towards the last facet, one
    // onwards) until the step onwards leaves the visible set: that ridge of the last visible
    // facet is a horizon ridge, and its new facet shares Q ∪ {apex} with H. A few steps each,
    // against a hash of sorted 4-vertex keys (qhull's ridge matching, 16 % of its time).
    for (size_t h = 0; h < nh; ++h) {
      const int id = w.newf[h];
      const int f = w.horizon_f[h];
      const int k = w.horizon_k[h];
      for (int s = 0; s < kD; ++s) {
        if (s == k || w.F[static_cast<size_t>(id)].nb[s] >= 0) continue;
        // At A: crossing slot sf goes onwards, slot sb holds the vertex towards the last facet.
        // From f they are H's own slots (H keeps f's slot order), so most walks, which end at
        // their first ridge, search for no slot.
        int A = f, sf = s, sb = k;
        int steps = 0;
        while (true) {
          const Facet& FA = w.F[static_cast<size_t>(A)];
          // A visible facet's hnew is set on exactly its horizon ridges: the test needs no
          // look at the facet across.
          const int other = FA.hnew[sf];
          if (other >= 0) {
            // (A, sf) is a horizon ridge: its new facet O; H's vertex not in O is r, O's vertex
            // not in H is A's vertex at sb (O keeps A's slot order).
            if (other == id) return fail(2);
            Facet& O = w.F[static_cast<size_t>(other)];
            if (O.nb[sb] >= 0 && O.nb[sb] != id) return fail(2);
            O.nb[sb] = id;
            w.F[static_cast<size_t>(id)].nb[s] = other;
            break;
          }
          // Onwards into the visible B: its vertex not in A (opposite its slot that points back
          // at A) is the one towards A there; onwards is across A's vertex at sb.
          const int B = FA.nb[sf];
          const Facet& FB = w.F[static_cast<size_t>(B)];
          if (!(FB.visit == stamp && FB.visible) || ++steps > 4 * kMaxPoints) return fail(2);
          const int fwd = FA.v[sb];
          int jb = 0, nf = 0;
          while (jb < kD && FB.nb[jb] != A) ++jb;
          while (nf < kD && FB.v[nf] != fwd) ++nf;
          if (jb == kD || nf == kD) return fail(2);
          A = B;
          sf = nf;
          sb = jb;
        }
      }
    }


    // The visible facets' outside points go to the new facets (or are inside now).
    for (const int f : w.visible) {
      int q = w.F[static_cast<size_t>(f)].out_head;
      while (q >= 0) {
        const int nq = w.next[static_cast<size_t>(q)];
        if (q != apex) assign(q, w.newf.data(), static_cast<int>(w.newf.size()));
        q = nq;
      }
      Facet& Fd = w.F[static_cast<size_t>(f)];
      Fd.alive = false;
      Fd.out_head = -1;
      w.free_ids.push_back(f);
    }
    for (const int h : w.newf)
      if (w.F[static_cast<size_t>(h)].out_head >= 0) w.pending.push_back(h);
  }

  // ---- Verification. Closure: every ridge is shared by exactly two live facets that agree on it.
  std::vector<int>& alive = w.newf;  // reuse
  alive.clear();
  for (size_t i = 0; i < w.F.size(); ++i)
    if (w.F[i].alive) alive.push_back(static_cast<int>(i));
  const int nf = static_cast<int>(alive.size());
  // Ridges compared by the power sums 1..5 of their vertex ids: five power sums fix a multiset
  // of five integers (Newton's identities), exactly in 64 bits for ids below 4096.
  auto powers = [](int v, std::int64_t* p) {
    const std::int64_t x = v;
    p[0] = x;
    for (int e = 1; e < 5; ++e) p[e] = p[e - 1] * x;
  };
  w.psum.resize(static_cast<size_t>(5) * w.F.size());
  for (const int f : alive) {
    std::int64_t* ps = &w.psum[static_cast<size_t>(5) * static_cast<size_t>(f)];
    std::fill(ps, ps + 5, 0);
    for (int s = 0; s < kD; ++s) {
      std::int64_t p[5];
      powers(w.F[static_cast<size_t>(f)].v[s], p);
      for (int e = 0; e < 5; ++e) ps[e] += p[e];
    }
  }
  for (const int f : alive) {
    const Facet& A = w.F[static_cast<size_t>(f)];
    const std::int64_t* pa = &w.psum[static_cast<size_t>(5) * static_cast<size_t>(f)];
    for (int k = 0; k < kD; ++k) {
      const int g = A.nb[k];
      if (g < 0 || !w.F[static_cast<size_t>(g)].alive) return fail(4);
      const Facet& B = w.F[static_cast<size_t>(g)];
      int back = 0, j = 0;
      for (int t = 0; t < kD; ++t) {
        const bool hit = B.nb[t] == f;
        back += hit;
        j = hit ? t : j;
      }
      if (back != 1 || B.v[j] == A.v[k]) return fail(4);
      if (g < f) continue;  // the pair's ridge was compared from g
      const std::int64_t* pb = &w.psum[static_cast<size_t>(5) * static_cast<size_t>(g)];
      std::int64_t qa[5], qb[5];
      powers(A.v[k], qa);
      powers(B.v[j], qb);
      for (int e = 0; e < 5; ++e)
        if (pa[e] - qa[e] != pb[e] - qb[e]) return fail(4);
    }
  }
  // Every point beneath every facet, and every plane through its vertices: the facets, by column
  // so that the loop over facets vectorises.
  const double tol = kCheckTol * scale;
  w.soa.resize(static_cast<size_t>(kD + 1) * static_cast<size_t>(nf));
  double* S = w.soa.data();
  for (int c = 0; c < nf; ++c) {
    const Facet& A = w.F[static_cast<size_t>(alive[static_cast<size_t>(c)])];
    for (int k = 0; k < kD; ++k) S[static_cast<size_t>(k) * nf + c] = A.n[k];
    S[static_cast<size_t>(kD) * nf + c] = A.o;
    for (int s = 0; s < kD; ++s)
      if (std::abs(dist(A, pt(A.v[s]))) > tol) {
        return fail(3);
      }
  }
  for (int i = 0; i < n; ++i) {
    const double* x = pt(i);
    const double x0 = x[0], x1 = x[1], x2 = x[2], x3 = x[3], x4 = x[4], x5 = x[5];
    const double *n0 = S, *n1 = S + nf, *n2 = S + 2 * nf, *n3 = S + 3 * nf, *n4 = S + 4 * nf,
                 *n5 = S + 5 * nf, *o = S + 6 * nf;
    int above = 0;
    for (int c = 0; c < nf; ++c) {
      const double d = o[c] + n0[c] * x0 + n1[c] * x1 + n2[c] * x2 + n3[c] * x3 + n4[c] * x4 +
                       n5[c] * x5;
      above |= d > tol;
    }
    if (above) {
      return fail(3);
    }
  }

  // ---- ε: the nearest facet plane (and any within round-off of it) recomputed from its 6
  // vertices by elimination, with the verified plane as the hint.
  double nearest = std::numeric_limits<double>::infinity();
  for (const int f : alive) nearest = std::min(nearest, -w.F[static_cast<size_t>(f)].o);
  double eps = std::numeric_limits<double>::infinity();
  for (const int f : alive) {
    const Facet& A = w.F[static_cast<size_t>(f)];
    if (-A.o > nearest + 2.0 * tol) continue;
    Facet E = A;
    if (!plane_by_elimination(P, A.v, A.n, inside, scale, E)) return fail(5);
    eps = std::min(eps, -E.o);
  }
  res.distance = eps;

  // ---- Volume: with the origin inside, the facets' cones from the origin tile the hull.
  if (want_volume && eps > 0.0) {
    double vol = 0.0;
    for (const int f : alive) {
      const Facet& A = w.F[static_cast<size_t>(f)];
      const double g = cone_det(P, A.v, A.o);
      vol += g >= 0.0 ? g : abs_det6(P, A.v);
    }
    res.volume = vol / 720.0;  // 6!
  }
  res.ok = true;
  return res;
}

}  // namespace

Hull6Result hull6_origin_distance(const double* data, int n, double scale, bool want_volume) {
  Hull6Result res = attempt(data, n, scale, want_volume, kJoggle, 0x5eed6d11ULL);
  // A failed check (a rare near-degeneracy the joggle left, 3 of 747 measured sets) gets one more
  // try with a joggle ten times larger and another stream, as qhull's QJ retries with a larger
  // joggle: it still moves ε by ~1e-10 scale, a tenth of kRelTol. Degenerate input and the caps
  // are not retried.
  if (!res.ok && res.failure != 1 && res.failure != 6) {
    res = attempt(data, n, scale, want_volume, 10.0 * kJoggle, 0x9e3779b97f4a7c15ULL);
  }
  return res;
}

}  // namespace partgrasp::grasp::detail
