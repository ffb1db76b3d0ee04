// SPDX-License-Identifier: BSD-3-Clause
#include "partgrasp/grasp/quality.hpp"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <limits>
#include <vector>

#include "hull6.hpp"
#include "partgrasp/common/errors.hpp"

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

namespace partgrasp::grasp {

using partgrasp::detail::cat;

namespace {

constexpr double kPi = 3.14159265358979323846;

// Relative tolerance of the rank test and of "strictly inside": a facet closer to the origin
// than this (relative to the wrench magnitudes, which are O(1) with the torque normalised) is
// treated as passing through it. 1e-9 is far above qhull's round-off in 6-D on O(1) data and far
// below any ε a useful grasp has (≥ 1e-4).
constexpr double kRelTol = 1e-9;

// qhull reports failures (a flat simplex, precision trouble) on its error stream; we turn them
// into a "not force closure" outcome, so the stream goes to /dev/null rather than to the user's
// terminal.
FILE* qhull_errfile() {
  static FILE* f = std::fopen("/dev/null", "w");
  return f != nullptr ? f : stderr;
}

struct Hull {
  bool ok = false;
  double distance = -std::numeric_limits<double>::infinity();  // origin to the nearest facet
  double volume = 0.0;
};

// Convex hull of n points in dim dimensions (row-major) by libqhull_r; the signed distance of
// the origin to the hull's nearest facet plane (positive inside) and, when asked and the origin
// is inside, the hull volume.
//
// Option QJ (joggled input) rather than qhull's default exact pre-merging (Qx in 5-D and up):
// every friction cone puts its 8 edge wrenches on one 2-D circle, a degenerate input that Qx
// resolves by merging facets, measured at 8.6 ms per closure grasp against 5.0 ms with QJ (CPU,
// 337 contact sets of the grasp sampler, 6-D, volume included); the joggle (~1e-11 relative,
// fixed seed, so deterministic) moves ε by ~1e-10, far below kRelTol and any useful ε. A
// simplicial (joggled) hull also makes the volume a plain sum of simplex volumes.
Hull origin_distance(const double* data, int dim, int n, bool want_volume) {
  Hull h;
  std::vector<coordT> pts(data, data + static_cast<size_t>(dim) * static_cast<size_t>(n));
  qhT qh_qh;
  qhT* qh = &qh_qh;
  FILE* err = qhull_errfile();
  qh_zero(qh, err);
  // Pp: no precision warnings on the error stream.
  char flags[] = "qhull Pp QJ";
  const int exitcode = qh_new_qhull(qh, dim, n, pts.data(), False, flags, nullptr, err);
  if (exitcode == 0) {
    h.ok = true;
    double min_dist = std::numeric_limits<double>::infinity();
    facetT* facet;
    FORALLfacets {
      // Inside points satisfy normal·x + offset <= 0, normals unit: -offset is the signed
      // distance of the origin to that facet's plane (positive when the origin is inside).
      min_dist = std::min(min_dist, -facet->offset);
    }
    h.distance = min_dist;
    if (want_volume && min_dist > 0.0) {
      // The volume costs a pass over the facets; only closure grasps are kept, so only they pay.
      qh_getarea(qh, qh->facet_list);
      h.volume = qh->totvol;
    }
  }
  qh_freeqhull(qh, !qh_ALL);
  int curlong = 0, totlong = 0;
  qh_memfreeshort(qh, &curlong, &totlong);
  return h;
}

// Gilbert's minimum-norm-point iteration (E. G. Gilbert, "An iterative procedure for computing
// the minimum of a quadratic form on a convex set", SIAM J. Control 4(1), 1966) over the convex
// hull of n points (rows of `stride` doubles, the first `dim` used), stopped as soon as its
// iterate x certifies that the origin is OUTSIDE the closed hull: min_i x·w_i > 0 puts every
// point, hence the hull, in the open half-space {y : x·y > 0}. A certificate is an exact
// rejection whatever the iteration count; no certificate within max_iter (the origin inside,
// or too close to the boundary for the iteration to settle) decides nothing and the caller
// runs qhull as before. So the outcome of every set, and ε and the volume of every closure set,
// are qhull's: the iteration only spares qhull the sets it would reject.
//
// Why it agrees with qhull: with the certificate the origin's signed distance to the hull is
// at most -min_i x·w_i / |x| < 0, and qhull's joggle (QJ, ~1e-11 relative) cannot turn that
// into the kRelTol (1e-9) margin "strictly inside" needs. The test's own round-off (a dot
// product of O(1) values, ~1e-15) is covered by demanding min_i x·w_i > 1e-12 |x| scale.
bool separated_from_origin(const double* data, int stride, int dim, int n, double scale,
                           int max_iter) {
  if (n == 0) return true;
  auto row = [&](int i) { return data + static_cast<std::ptrdiff_t>(i) * stride; };
  auto dot = [&](const double* a, const double* b) {
    double d = 0.0;
    for (int k = 0; k < dim; ++k) d += a[k] * b[k];
    return d;
  };
  // Start at the point nearest the origin.
  double x[6];
  int first = 0;
  double first_norm = std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i) {
    const double d = dot(row(i), row(i));
    if (d < first_norm) {
      first_norm = d;
      first = i;
    }
  }
  for (int k = 0; k < dim; ++k) x[k] = row(first)[k];
  for (int it = 0; it < max_iter; ++it) {
    const double xx = dot(x, x);
    // The origin (nearly) in the hull: no separating direction to find.
    if (xx <= 1e-24 * scale * scale) return false;
    int s = 0;
    double lo = std::numeric_limits<double>::infinity();
    for (int i = 0; i < n; ++i) {
      const double d = dot(x, row(i));
      if (d < lo) {
        lo = d;
        s = i;
      }
    }
    if (lo > 1e-12 * std::sqrt(xx) * scale) return true;
    // Closest point to the origin on the segment from x to the support point w_s.
    double dvec[6];
    for (int k = 0; k < dim; ++k) dvec[k] = row(s)[k] - x[k];
    const double dd = dot(dvec, dvec);
    if (dd <= 0.0) return false;
    const double t = std::clamp(-dot(x, dvec) / dd, 0.0, 1.0);
    if (t <= 0.0) return false;  // x is already the minimum-norm point and not separating
    for (int k = 0; k < dim; ++k) x[k] += t * dvec[k];
  }
  return false;
}

// Wolfe's minimum-norm-point algorithm (P. Wolfe, "Finding the nearest point in a polytope",
// Math. Programming 11, 1976): the exact minimum-norm point of the hull in finitely many
// corral steps, where Gilbert's iteration above only converges like 1/k and zig-zags when the
// nearest point lies on a face: a set whose origin is ~1e-2 outside its 6-D hull can take more
// than SEPARATION_ITERATIONS Gilbert steps (measured: about half of the sets that reached the
// 6-D qhull call on SHREC'07 table 144 and experiment 2's horse legs and were rejected there).
// Only a certificate counts, and it is checked directly on every point (min_i x·w_i >
// 1e-12 |x| scale, the same test as Gilbert's), so the solver's round-off can cost a missed
// certificate (qhull then decides) but never a wrong rejection. Returns true only with a
// certificate: Separated; the iteration converged to (near) the origin without one: Inside (the
// origin in, or within round-off of, the hull: Gilbert's iteration could not certify either);
// a numerical dead end (a singular corral, no progress, the iteration limits): Unknown.
enum class Wolfe { Separated, Inside, Unknown };

Wolfe separated_by_wolfe(const double* data, int stride, int dim, int n, double scale,
                         int max_major, std::vector<int>* corral = nullptr) {
  if (n == 0) return Wolfe::Separated;
  auto row = [&](int i) {
    return Eigen::Map<const Eigen::VectorXd>(data + static_cast<std::ptrdiff_t>(i) * stride, dim);
  };
  const double tiny = 1e-12 * scale * scale;
  std::vector<int> S;
  std::vector<double> lambda;
  S.reserve(static_cast<size_t>(dim) + 2);
  int first = 0;
  for (int i = 1; i < n; ++i) {
    if (row(i).squaredNorm() < row(first).squaredNorm()) first = i;
  }
  S.push_back(first);
  lambda.push_back(1.0);
  Eigen::VectorXd x = row(first);
  auto certificate = [&](int& arg) {
    double lo = std::numeric_limits<double>::infinity();
    arg = 0;
    for (int i = 0; i < n; ++i) {
      const double d = x.dot(row(i));
      if (d < lo) {
        lo = d;
        arg = i;
      }
    }
    return lo;
  };
  for (int major = 0; major < max_major; ++major) {
    const double xx = x.squaredNorm();
    if (xx <= 1e-24 * scale * scale) {
      // The corral's points hold the origin (up to round-off): the caller may test them.
      if (corral != nullptr) *corral = S;
      return Wolfe::Inside;
    }
    int j = 0;
    const double lo = certificate(j);
    if (lo > 1e-12 * std::sqrt(xx) * scale) return Wolfe::Separated;
    // x is the minimum-norm point (up to round-off) and does not separate: the origin is on
    // the hull or inside it.
    if (lo >= xx - tiny) return Wolfe::Inside;
    if (std::find(S.begin(), S.end(), j) != S.end()) return Wolfe::Unknown;  // round-off
    if (static_cast<int>(S.size()) > dim) return Wolfe::Unknown;  // a full simplex holds x*
    S.push_back(j);
    lambda.push_back(0.0);
    for (int minor = 0; minor < 2 * dim + 4; ++minor) {
      // The affine minimiser of the corral: minimise |Σ a_k p_k|² with Σ a_k = 1 (the KKT
      // system [G 1; 1ᵀ 0] [a; μ] = [0; 1], G the Gram matrix of the corral's points).
      const int k = static_cast<int>(S.size());
      Eigen::MatrixXd K = Eigen::MatrixXd::Zero(k + 1, k + 1);
      for (int a = 0; a < k; ++a) {
        for (int b = a; b < k; ++b) K(a, b) = K(b, a) = row(S[a]).dot(row(S[b]));
        K(a, k) = K(k, a) = 1.0;
      }
      Eigen::VectorXd rhs = Eigen::VectorXd::Zero(k + 1);
      rhs[k] = 1.0;
      Eigen::FullPivLU<Eigen::MatrixXd> lu(K);
      if (lu.rank() < k + 1) return Wolfe::Unknown;  // an affinely dependent corral
      const Eigen::VectorXd sol = lu.solve(rhs);
      const Eigen::VectorXd alpha = sol.head(k);
      if (!alpha.allFinite()) return Wolfe::Unknown;
      if (alpha.minCoeff() > 1e-14) {
        lambda.assign(alpha.data(), alpha.data() + k);
        break;
      }
      // Move from λ toward α until a weight reaches zero, then drop it from the corral.
      double theta = 1.0;
      for (int a = 0; a < k; ++a) {
        if (alpha[a] <= 1e-14) theta = std::min(theta, lambda[a] / (lambda[a] - alpha[a]));
      }
      for (int a = 0; a < k; ++a) lambda[a] = theta * alpha[a] + (1.0 - theta) * lambda[a];
      int w = 0;
      for (int a = 0; a < k; ++a) {
        if (lambda[a] > 1e-14) {
          S[w] = S[a];
          lambda[w] = lambda[a];
          ++w;
        }
      }
      if (w == 0) return Wolfe::Unknown;
      S.resize(static_cast<size_t>(w));
      lambda.resize(static_cast<size_t>(w));
      if (minor == 2 * dim + 3) return Wolfe::Unknown;
    }
    x.setZero();
    double sum = 0.0;
    for (size_t a = 0; a < S.size(); ++a) sum += lambda[a];
    for (size_t a = 0; a < S.size(); ++a) x += (lambda[a] / sum) * row(S[a]);
  }
  return Wolfe::Unknown;
}

// Smallest margin (relative to the wrench scale) by which a tetrahedron of
// the set must hold the origin to pass a 3-D projection without qhull (see inside_certified).
constexpr double kInsideMargin = 1e-6;

// An exact acceptance of a 3-D projection, the mirror of the rejection: when Wolfe's algorithm
// ends with a corral of four points whose tetrahedron holds the origin at distance > 1e-6 scale
// from each of its face planes, the projected hull (a superset) holds the origin at least that
// far inside, so qhull's distance, which the joggle (QJ, ~1e-11 relative) moves by far less
// than the gap to kRelTol (1e-9), would pass it: the set passes without qhull. Any other corral
// (fewer points: the origin on an edge or a face of the corral; a thin tetrahedron) decides
// nothing and qhull runs as before. Measured on SHREC'07 table 145, table 143 and fourleg 385
// (session 7): the two 3-D qhull calls of every set that passes the projections were 0.13-0.35
// s of the 0.9-2.2 s a four-part map costs.
bool inside_certified(const double* data, int stride, const std::vector<int>& S, double scale) {
  if (S.size() != 4) return false;
  Eigen::Vector3d v[4];
  for (int a = 0; a < 4; ++a) {
    v[a] = Eigen::Map<const Eigen::Vector3d>(data + static_cast<std::ptrdiff_t>(S[a]) * stride);
  }
  const double margin = kInsideMargin * scale;
  for (int a = 0; a < 4; ++a) {
    // The face opposite v[a]; the origin must lie on v[a]'s side of its plane, farther than
    // `margin` from it.
    const Eigen::Vector3d& p = v[(a + 1) % 4];
    const Eigen::Vector3d& q = v[(a + 2) % 4];
    const Eigen::Vector3d& r = v[(a + 3) % 4];
    Eigen::Vector3d nrm = (q - p).cross(r - p);
    const double len = nrm.norm();
    if (!(len > 0.0)) return false;
    nrm /= len;
    double side = nrm.dot(v[a] - p);
    if (side < 0.0) {
      nrm = -nrm;
      side = -side;
    }
    if (!(side > margin) || !(-nrm.dot(p) > margin)) return false;
  }
  return true;
}

// The exact test before a qhull call: Wolfe's algorithm, and Gilbert's iteration only where
// Wolfe's ended in a numerical dead end (where it converged inside, Gilbert's 1000 steps, ~0.1
// ms on a 6-D set, cannot find a certificate either). Separated only with a certificate; Inside
// leaves Wolfe's final corral in `corral` (when given); iterations 0 turn both off (Unknown:
// qhull alone).
Wolfe exact_separation(const double* data, int stride, int dim, int n, double scale,
                       int iterations, std::vector<int>* corral = nullptr) {
  if (iterations <= 0) return Wolfe::Unknown;
  const Wolfe w = separated_by_wolfe(data, stride, dim, n, scale, WOLFE_MAJOR_ITERATIONS, corral);
  if (w == Wolfe::Unknown && separated_from_origin(data, stride, dim, n, scale, iterations))
    return Wolfe::Separated;
  return w;
}

}  // namespace

bool projections_contain_origin(const Eigen::Ref<const Wrenches>& W) {
  return projections_contain_origin(W, SEPARATION_ITERATIONS);
}

bool projections_contain_origin(const Eigen::Ref<const Wrenches>& W, int separation_iterations) {
  if (W.rows() < 4) return false;
  const double scale = std::max(1.0, W.cwiseAbs().maxCoeff());
  for (int part = 0; part < 2; ++part) {
    Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> P = W.middleCols<3>(3 * part);
    // A flat projection (all torques in one plane, e.g. contacts on a line through the centre)
    // cannot contain a 3-D ball; qhull would fail on it anyway.
    const Eigen::RowVector3d mean = P.colwise().mean();
    Eigen::JacobiSVD<Eigen::MatrixXd> svd((P.rowwise() - mean).eval());
    if (svd.singularValues()[2] <= kRelTol * scale * std::sqrt(double(P.rows()))) return false;
    std::vector<int> corral;
    const Wolfe w = exact_separation(P.data(), 3, 3, static_cast<int>(P.rows()), scale,
                                     separation_iterations, &corral);
    if (w == Wolfe::Separated) return false;
    if (w == Wolfe::Inside && inside_certified(P.data(), 3, corral, scale)) continue;
    const Hull h = origin_distance(P.data(), 3, static_cast<int>(P.rows()), false);
    if (!h.ok || !(h.distance > kRelTol * scale)) return false;
  }
  return true;
}

Wrenches primitive_wrenches(const Eigen::Ref<const Vertices>& points,
                            const Eigen::Ref<const Vertices>& normals,
                            const QualityOptions& o) {
  if (points.rows() != normals.rows()) {
    throw InvalidInputError(cat("points has ", points.rows(), " rows but normals has ",
                                normals.rows()));
  }
  if (!std::isfinite(o.friction) || o.friction < 0.0) {
    throw InvalidInputError(cat("friction must be finite and >= 0, got ", o.friction));
  }
  if (o.cone_edges < 3) {
    throw InvalidInputError(cat("cone_edges must be at least 3, got ", o.cone_edges));
  }
  if (!std::isfinite(o.torque_scale) || o.torque_scale <= 0.0) {
    throw InvalidInputError(cat("torque_scale must be finite and > 0, got ", o.torque_scale));
  }
  if (!o.center.allFinite()) throw InvalidInputError("center is not finite");
  const int m = o.friction > 0.0 ? o.cone_edges : 1;
  Wrenches W(points.rows() * m, 6);
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    const Eigen::Vector3d p = points.row(i).transpose();
    Eigen::Vector3d n = normals.row(i).transpose();
    if (!p.allFinite()) throw InvalidInputError(cat("contact ", i, " has a non-finite point"));
    const double len = n.norm();
    if (!std::isfinite(len) || len < 1e-12) {
      throw InvalidInputError(cat("contact ", i, " has a zero or non-finite normal"));
    }
    n /= len;
    // Any orthonormal tangent pair will do: the cone is symmetric about n.
    const Eigen::Vector3d helper =
        std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    const Eigen::Vector3d t1 = n.cross(helper).normalized();
    const Eigen::Vector3d t2 = n.cross(t1);
    const Eigen::Vector3d r = (p - o.center) / o.torque_scale;
    for (int j = 0; j < m; ++j) {
      const double a = 2.0 * kPi * j / m;
      const Eigen::Vector3d f = n + o.friction * (std::cos(a) * t1 + std::sin(a) * t2);
      W.row(i * m + j).head<3>() = f.transpose();
      W.row(i * m + j).tail<3>() = r.cross(f).transpose();
    }
  }
  return W;
}

Quality wrench_hull_quality(const Eigen::Ref<const Wrenches>& W) {
  return wrench_hull_quality(W, SEPARATION_ITERATIONS);
}

Quality wrench_hull_quality(const Eigen::Ref<const Wrenches>& W, int separation_iterations) {
  return wrench_hull_quality(W, separation_iterations, HullMethod::Fast);
}

Quality wrench_hull_quality(const Eigen::Ref<const Wrenches>& W, int separation_iterations,
                            HullMethod method) {
  if (separation_iterations < 0) {
    throw InvalidInputError(cat("separation_iterations must be >= 0, got ", separation_iterations));
  }
  Quality q;
  q.n_wrenches = static_cast<int>(W.rows());
  if (W.rows() == 0) return q;
  if (!W.allFinite()) throw InvalidInputError("wrenches contain a non-finite value");
  // Rank of the affine hull first: qhull needs a full-dimensional point set, and a flat set
  // (frictionless contacts, all contacts on one line) can never contain a 6-D ball.
  const Eigen::RowVectorXd mean = W.colwise().mean();
  const Eigen::MatrixXd centred = W.rowwise() - mean;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(centred);
  const auto& s = svd.singularValues();
  const double scale = std::max(1.0, W.cwiseAbs().maxCoeff());
  int rank = 0;
  for (Eigen::Index i = 0; i < s.size(); ++i) rank += s[i] > kRelTol * scale * std::sqrt(W.rows());
  q.rank = rank;
  if (rank < 6 || W.rows() < 7) {
    q.stage = 1;
    return q;
  }

  if (!projections_contain_origin(W, separation_iterations)) {
    q.stage = 2;
    return q;
  }
  if (exact_separation(W.data(), 6, 6, static_cast<int>(W.rows()), scale,
                       separation_iterations) == Wolfe::Separated) {
    q.stage = 3;
    return q;
  }
  // The beneath-beyond hull first (hull6.cpp: ~3x cheaper than qhull on these sets, session 9);
  // it answers only when its own verification passes, otherwise qhull decides exactly as before.
  Hull hull;
  if (method == HullMethod::Fast) {
    const detail::Hull6Result h6 =
        detail::hull6_origin_distance(W.data(), static_cast<int>(W.rows()), scale, true);
    if (h6.ok) {
      hull.ok = true;
      hull.distance = h6.distance;
      hull.volume = h6.volume;
      q.hull = 1;
    }
  }
  if (!hull.ok) {
    hull = origin_distance(W.data(), 6, static_cast<int>(W.rows()), true);
    q.hull = method == HullMethod::Qhull ? 3 : 2;
  }
  if (hull.ok && hull.distance > kRelTol * scale) {
    q.force_closure = true;
    q.epsilon = hull.distance;
    q.volume = hull.volume;
  } else {
    q.stage = 3;
  }
  return q;
}

Quality evaluate_contacts(const Eigen::Ref<const Vertices>& points,
                          const Eigen::Ref<const Vertices>& normals, const QualityOptions& o) {
  return wrench_hull_quality(primitive_wrenches(points, normals, o));
}

}  // namespace partgrasp::grasp
