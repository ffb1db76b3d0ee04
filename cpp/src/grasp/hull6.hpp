// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Internal to the grasp area (quality.cpp): a beneath-beyond convex hull specialised to the 6-D
// wrench hull of wrench_hull_quality(), which gives the Ferrari–Canny ε and the hull volume
// without qhull on the sets where its own verification passes.

namespace partgrasp::grasp::detail {

/// Outcome of hull6_origin_distance(). ok = false means "not decided here": the caller runs
/// qhull exactly as without this hull.
struct Hull6Result {
  bool ok = false;
  double distance = 0.0;  ///< Signed distance of the origin to the nearest facet (> 0 inside).
  double volume = 0.0;    ///< 6-D volume (only when asked and distance > 0).
  /// Why ok is false: 1 degenerate initial simplex, 2 no consistent neighbour across a new
  /// facet's ridge, 3 a point above a facet or a facet's plane off its vertices, 4 the facet
  /// complex not closed, 5 a plane that could not be computed, 6 too many points or facets.
  int failure = 0;
};

/// Convex hull of the n rows (6 doubles each, row-major) of `data` after a deterministic joggle
/// of 1e-11 `scale` (scale ≥ the largest |coordinate|; once more at 1e-10 if a check fails), by
/// the beneath-beyond method (quickhull point order). Verified before it is returned: every
/// input point beneath every facet, every facet's plane through its 6 vertices (both within
/// 1e-12 scale) and every ridge shared by exactly two facets; a failed check returns ok = false
/// (no partial answer).
Hull6Result hull6_origin_distance(const double* data, int n, double scale, bool want_volume);

}  // namespace partgrasp::grasp::detail
