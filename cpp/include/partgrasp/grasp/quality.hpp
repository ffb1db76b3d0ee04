// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// @file
/// Grasp quality in the wrench space: Coulomb friction cones linearised by cone edges, force
/// closure as "the origin lies strictly inside the convex hull of the primitive wrenches"
/// (6-D hull by a verified beneath-beyond construction, libqhull_r as its fallback), the
/// Ferrari–Canny ε (L1: the radius of the largest origin-centred ball inside that hull, each
/// contact's normal force summing to at most 1) and the hull volume.
///
/// @par Conventions
/// Contact points p_i are in the object frame; normals n_i are unit vectors pointing INTO the
/// object (the direction the finger pushes). A primitive force is n_i + μ (cos a_j t1 + sin a_j t2)
/// with a_j = 2πj/m, normal component 1, j = 0..m-1 (OpenRAVE's and GraspIt!'s linearisation).
/// Its wrench is (f, (p_i - c) × f / ρ): torque about the centre c normalised by the object's
/// size ρ, so ε is independent of the object's scale.
///
/// @par External documentation
/// C. Ferrari, J. Canny, "Planning optimal grasps", ICRA 1992; A. T. Miller, P. K. Allen,
/// "GraspIt!", IEEE RAM 2004 (ε, volume); OpenRAVE grasper defaults (μ = 0.4, 8 cone edges).

#include <Eigen/Core>

#include "partgrasp/common/types.hpp"

namespace partgrasp::grasp {

using Wrenches = Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::RowMajor>;

/// @brief Parameters of the quality evaluation.
struct QualityOptions {
  double friction = 0.4;   ///< Coulomb coefficient μ ≥ 0.
  int cone_edges = 8;      ///< Edges m ≥ 3 of each linearised cone (one force when μ = 0).
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  ///< Torque origin c (object centroid).
  double torque_scale = 1.0;  ///< ρ > 0, metres (object size: max distance of a vertex from c).
};

/// @brief Outcome of one evaluation. epsilon is 0 unless force_closure.
struct Quality {
  bool force_closure = false;
  double epsilon = 0.0;  ///< Ferrari–Canny L1 ε (distance from the origin to the hull).
  double volume = 0.0;   ///< 6-D volume of the hull (computed for closure grasps only, else 0).
  int n_wrenches = 0;    ///< Primitive wrenches that went into the hull.
  int rank = 0;          ///< Affine dimension of the wrench set (6 is needed for closure).
  /// Where a non-closure set was decided: 0 not decided (closure, or no wrenches), 1 rank < 6,
  /// 2 a 3-D projection (forces or torques) does not contain the origin, 3 the 6-D hull.
  int stage = 0;
  /// Which 6-D hull decided the set (and gave ε and the volume): 0 none (decided before it),
  /// 1 partgrasp's beneath-beyond hull (verified), 2 qhull after that hull's verification failed,
  /// 3 qhull because HullMethod::Qhull was asked for.
  int hull = 0;
};

/// @brief The 6-D hull behind wrench_hull_quality()'s ε and volume. Fast: a beneath-beyond hull
/// specialised to 6-D simplicial facets (deterministic joggle of 1e-11 scale, like qhull's QJ),
/// verified on every set (every wrench beneath every facet within 1e-12 scale, every ridge shared
/// by two facets), with qhull as the fallback when a check fails; Qhull: qhull alone (options
/// Pp QJ), the reference the tests and benchmarks compare against. Both decide force closure the
/// same way except within the joggles of the closure margin, and their ε and volume agree to the
/// joggles' effect: qhull's QJ (1.1e-10 .. 1.1e-9 scale on the real sets) dominates; measured, ε
/// within 5.9e-10 scale and volumes within 7.6e-8 relative (benchmarks/bench_quality.py).
enum class HullMethod { Fast, Qhull };

/// @brief Primitive wrenches of a contact set, (n·m, 6) (n when μ = 0). Throws
/// InvalidInputError on non-finite input, a zero normal, μ < 0, m < 3 or ρ ≤ 0.
Wrenches primitive_wrenches(const Eigen::Ref<const Vertices>& points,
                            const Eigen::Ref<const Vertices>& normals,
                            const QualityOptions& options);

/// @brief Whether the origin lies strictly inside the convex hull of the wrenches' force parts
/// and of their torque parts (two 3-D hulls). A necessary condition of force closure: the
/// projection of an origin-centred 6-D ball of radius ε inside the wrench hull is a 3-D ball of
/// radius ε inside the projected hull. It costs tens of microseconds against milliseconds for
/// the 6-D hull, and rejects most non-closure contact sets of a grasp sampler. A projection
/// passes without qhull when Wolfe's algorithm ends on a tetrahedron of the set that holds the
/// origin more than 1e-6 scale inside (the hull, a superset, then passes qhull's test too).
bool projections_contain_origin(const Eigen::Ref<const Wrenches>& wrenches);

/// @brief Iterations of the exact rejection before each qhull call (since session 7 the
/// fallback after WOLFE_MAJOR_ITERATIONS, below, and the switch of both): Gilbert's
/// minimum-norm-point iteration (SIAM J. Control 1966) over the points, stopped at the first
/// iterate x with min_i x·w_i > 0 (a hyperplane through the origin with every point on one side:
/// the origin is outside the hull, so qhull would reject the set). Without such a certificate
/// qhull decides as before, so outcomes, ε and volumes are qhull's; the iteration only spares
/// qhull (milliseconds in 6-D) the sets it would reject (microseconds each). 0 turns it off.
/// 1000: on 900 closing trials' contact sets of SHREC'07 chair 101, table 145 and plier 204 the
/// mean cost per set fell from 1.16 ms (qhull alone) to 0.63 ms at 200 iterations, 0.54 ms at
/// 1000 and no further at 5000 (the rest is the closure sets' 6-D hulls, which qhull must build
/// for ε and the volume); a set whose origin is inside costs 1000 iterations of ~100 wrenches,
/// ~0.2 ms, against ~5 ms for its hull.
inline constexpr int SEPARATION_ITERATIONS = 1000;

/// @brief Major iterations of the exact rejection that runs first, Wolfe's minimum-norm-point
/// algorithm (Math. Programming 1976): it reaches the nearest point in finitely many steps (each
/// adds a point to a corral of at most dim + 1), so sets whose origin lies just outside the hull,
/// where Gilbert's iteration zig-zags for thousands of steps, are rejected without qhull, and a
/// set whose origin is inside is recognised in a few steps. Gilbert's iteration
/// (SEPARATION_ITERATIONS) runs only when Wolfe's ends in a numerical dead end. Its certificate
/// is the same direct test, so outcomes stay qhull's; separation_iterations = 0 turns both off.
inline constexpr int WOLFE_MAJOR_ITERATIONS = 100;

/// @brief projections_contain_origin() with a given number of separation iterations (0: qhull
/// alone).
bool projections_contain_origin(const Eigen::Ref<const Wrenches>& wrenches,
                                int separation_iterations);

/// @brief Force closure, ε and volume of the hull of the given wrenches (any number of rows).
/// Rank and the 3-D projections are checked first; only sets passing both pay for the 6-D hull.
Quality wrench_hull_quality(const Eigen::Ref<const Wrenches>& wrenches);

/// @brief wrench_hull_quality() with a given number of separation iterations before each qhull
/// call (0: qhull alone; the outcome is the same, only the cost differs). Throws
/// InvalidInputError when negative.
Quality wrench_hull_quality(const Eigen::Ref<const Wrenches>& wrenches, int separation_iterations);

/// @brief wrench_hull_quality() with a given 6-D hull (HullMethod::Qhull: the reference).
Quality wrench_hull_quality(const Eigen::Ref<const Wrenches>& wrenches, int separation_iterations,
                            HullMethod hull);

/// @brief primitive_wrenches() then wrench_hull_quality(): the quality of a contact set.
Quality evaluate_contacts(const Eigen::Ref<const Vertices>& points,
                          const Eigen::Ref<const Vertices>& normals,
                          const QualityOptions& options);

}  // namespace partgrasp::grasp
