// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// @file
/// Part-based grasp maps, paper §IV-B Algorithm 1: the whole trial loop of one part in C++
/// (sampling, approach and closing on the hand area's GraspSimulator, the eq. (1)-(2) vote,
/// the wrench-space quality), one call per part with no Python in the loop.
///
/// @par Trial (one iteration of Algorithm 1's inner loop, lines 5-12)
/// 1. A start point and approach direction, in one of two modes:
///    - axis: a point c + t·e1 on the part's principal axis (t uniform over `axis_fraction` of
///      the half length), the approach perpendicular to e1 (uniform azimuth, tilted toward e1 by
///      a normal `tilt_deg` deviation) and pointing at the axis; `end_approach_probability` of
///      these come in along ±e1 onto the part's end instead (the paper's sampling);
///    - surface: a point of the part's surface sample (area-uniform) approached against its
///      outward normal (tilted likewise); the fingers then close across the thinnest direction of
///      the part's surface within `local_radius` of that point (local PCA), so a plate (a chair's
///      back) is taken across its thickness from its edge and a bar across its section.
/// 2. A pregrasp: "opposed" (spread uniform in [0, max_spread], F3 against F1/F2) or "T"
///    (spread π/2 ± 10°, F1 against F2: the preshape whose fingers meet on a part thinner than
///    the F1-F2 gap); the wrist roll puts the opposing fingers' closing line across the part
///    (or turned by π), plus a normal `roll_deg` deviation; one proximal angle for the three
///    fingers plus a per-finger jitter; a palm offset 0 or uniform up to `max_offset`.
/// 3. The open hand starts with its highest point `clearance` outside the part along the
///    approach; a start pose already touching the object is dropped (one collision query). It
///    approaches along its palm normal, at most until the palm would have passed the part,
///    backs off by the offset and closes (hand::GraspSimulator).
/// 4. Closed trials vote (eq. 1-2) over their contacts; only those on the intended part are
///    evaluated: rank, then the force and torque projections, then the 6-D hull (grasp::
///    wrench_hull_quality). Force-closure grasps are kept until `per_part` are found or the
///    trial budget is spent. With `vote_stop` (a departure from the paper's Algorithm 1, which
///    closes every trial fully) the closing ends early once the vote is lost whatever the
///    fingers still to close add (at most ClosingOptions::max_contacts_per_link contacts per
///    link): the same decision, and so the same kept grasps, for fewer collision queries.
///
/// @par Supports (the robot's environment)
/// A map is made for an object standing on something: the floor where it stands and, for an
/// action that turns it over, the floor where it is put down. Each support is a half-space in
/// the object frame, given as a plane: every point x of the hand must keep n·x <= d
/// (SupportPlane). A support with `approach` set is where the object is picked: the open hand at
/// the pregrasp (the trial's start pose, which the planner's pregrasp is), the open hand at the
/// grasp pose (the end of the straight approach; the hand's distance to a plane is linear along a
/// translation, so the two ends bound the whole approach) and the closed hand must clear it; a
/// support without it (a place pose) only concerns the closed hand, which is how the hand arrives
/// there. The hand is its seven boxes plus, optionally, the WAM wrist behind it (the planner's
/// link-6 housing sphere and link-7 cylinder, see `SamplerOptions::support_wrist`).
/// With supports, a trial is drawn so that it can clear them, and checked twice:
/// - before any collision query: the approach is turned away from the first approach support by
///   up to `support_tilt_deg` (a leg is taken from slightly above, the palm and wrist high); of
///   the two wrist rolls that put the closing fingers across the part (then, failing both, the
///   two that close them along it), the first whose open
///   hand clears the approach supports at the start pose and whose palm (and wrist) clears every
///   support at the predicted grasp pose (the hand's highest point at the target: the earliest
///   the approach can end) is taken, and a draw with neither is dropped without simulating it
///   (counted in `rejected_support_draw`, not as a trial);
/// - while simulating: the approach supports are walls (hand::HalfSpace) the approach and the
///   closing fingers stop at, as a real hand's fingers stop on the table;
/// - after closing, before the vote and the quality: the exact tests above on the hand that
///   closed (`rejected_support`; the wrist is not in the simulation, the turned floor neither).
/// `max_trials` bounds the simulated trials whose open hand starts free of the object (a start in
/// collision is one collision test, no motion), `max_draws` all draws.
///
/// Randomness comes from one seeded generator per call (SplitMix64 seeding a xoshiro256**
/// stream, own uniform and normal draws): the same seed gives the same grasps on every platform.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "partgrasp/common/types.hpp"
#include "partgrasp/hand/closing.hpp"

namespace partgrasp::graspmap {

/// @brief The eq. (1)-(2) vote: each contact votes for the part label of its nearest surface
/// sample; the part with most votes wins (ties to the smaller label). Exact nearest neighbours
/// over a uniform grid, built once per object.
class PartVoter {
 public:
  /// @param points (n, 3) surface samples; @param labels (n,) their part labels (>= 0).
  PartVoter(const Eigen::Ref<const Vertices>& points, const Eigen::Ref<const IndexVector>& labels);

  /// @brief Index of the sample nearest to p.
  Index nearest(const Eigen::Vector3d& p) const;

  /// @brief Distance from p to the nearest sample whose label is not `part` (infinity when
  /// every sample has that label).
  double distance_to_other(const Eigen::Vector3d& p, Index part) const;

  /// @brief Index of the sample nearest to p whose label is not `part` (-1 when every sample
  /// has that label).
  Index nearest_other(const Eigen::Vector3d& p, Index part) const;

  struct Vote {
    Index part = -1;     ///< Winner (-1 without contacts).
    double share = 0.0;  ///< Winner's share of the votes.
  };
  /// @brief The vote of a set of contact points.
  Vote vote(const std::vector<Eigen::Vector3d>& contacts) const;

  const Vertices& points() const { return points_; }
  const IndexVector& labels() const { return labels_; }

 private:
  // The nearest sample i with keep(i) (-1 when none), its squared distance in *d2.
  template <class Keep>
  Index nearest_if(const Eigen::Vector3d& p, Keep&& keep, double* d2) const;

  Vertices points_;
  IndexVector labels_;
  Eigen::Vector3d lo_;
  double cell_ = 1.0;
  Eigen::Vector3i dims_;
  std::vector<int> start_;  // cell -> first sample in order_ (CSR), size cells + 1
  std::vector<int> order_;
};

/// @brief A half-space the hand must stay in, in the object frame: n·x <= d for every point x of
/// the hand. `normal` points into the support (for the floor under an object at X_WO with rows
/// r1 r2 r3 and translation t: n = -r3, d = t_z - margin).
struct SupportPlane {
  Eigen::Vector3d normal = -Eigen::Vector3d::UnitZ();
  double offset = 0.0;
  /// The object is picked here: the open hand at the pregrasp and on its approach must clear it
  /// too, not only the closed hand.
  bool approach = true;
};

/// @brief Smallest margin d - n·x of a set of hand boxes posed at X_OH (and, with `wrist`, the
/// WAM wrist behind the hand), for one support: negative where the hand crosses it.
double support_margin(const Eigen::Isometry3d& X_OH, const std::vector<hand::OrientedBox>& boxes,
                      const SupportPlane& support, bool wrist);

/// @brief The hand at (X_OH, q, distal) against the supports: the smallest margin over all of
/// them, or with `approach_only` over the approach supports only (the open hand's test); +inf
/// when none applies.
double support_margin(const Eigen::Isometry3d& X_OH, const hand::Joints& q,
                      const hand::DistalAngles& distal, const std::vector<SupportPlane>& supports,
                      bool approach_only, bool wrist);

/// @brief The WAM wrist behind the hand, in H (the planner's wam_link_shapes(): the wrist
/// housing sphere of link 6 at the wrist centre, d7 = 0.06 m behind the mounting face, and the
/// link-7 cylinder from there to the face).
inline constexpr double WRIST_SPHERE_RADIUS = 0.05;
inline constexpr double WRIST_CYLINDER_RADIUS = 0.045;
inline constexpr double WRIST_OFFSET = 0.06;

/// @brief Sampling parameters of Algorithm 1 (see the file comment for their roles).
struct SamplerOptions {
  int per_part = 20;                 ///< Force-closure grasps wanted.
  int max_trials = 600;              ///< Budget of trials that start free (see above).
  double surface_probability = 0.5;  ///< Share of trials aimed at a surface sample.
  double local_radius = 0.03;        ///< Neighbourhood of the surface mode's local PCA, m.
  double axis_fraction = 0.7;
  double tilt_deg = 15.0;
  double roll_deg = 20.0;
  double max_spread = 3.14159265358979323846 / 3.0;
  double t_preshape_probability = 0.5;
  double end_approach_probability = 0.2;
  double min_pre_proximal = 0.0;
  double max_pre_proximal = 1.0;
  double pre_jitter = 0.1;
  double zero_offset_probability = 0.5;
  double max_offset = 0.02;
  double clearance = 0.01;
  /// Half-spaces the hand must stay in (see the file comment); empty: the object alone.
  std::vector<SupportPlane> supports;
  /// Largest turn of the approach away from the first approach support, degrees (uniform in
  /// [0, support_tilt_deg]; used only with supports).
  double support_tilt_deg = 30.0;
  /// Test the WAM wrist behind the hand against the supports too.
  bool support_wrist = true;
  /// Drop a draw before simulating it when its palm (and wrist) at the predicted grasp pose (the
  /// hand's highest point at the target) crosses a support.
  bool support_predict = true;
  /// Budget of all draws (simulated or dropped by the support pre-check); 0: 20 * max_trials.
  int max_draws = 0;
  /// Surface mode without supports: a target sample is drawn with weight min(1, d /
  /// junction_radius), d its distance to the nearest voter sample of another part, m (targets
  /// where the part meets its neighbour, whose trials mostly start in collision or close on the
  /// neighbour, are drawn less); 0, or any support: uniform. The Python options set the palm's
  /// radius.
  double junction_radius = 0.0;
  /// Surface mode without supports: the junction weight also looks at where the neighbour lies
  /// as the hand comes in. With d and g the distance and unit direction from the target to the
  /// nearest voter sample of another part and n the target's outward normal (the approach comes
  /// in along -n), the weight is multiplied by 1 - a (1 - d / junction_reach) for d <
  /// junction_reach, a = (1 - n·g) / 2: 1 when the neighbour lies straight ahead of the palm
  /// (beyond the target), 0 when straight behind it, m. A neighbour ahead is where the palm's
  /// approach ends and the fingers close, and its contacts outvote a small part (SHREC'07 teacup
  /// 23: no trial with n·g < 0 kept a grasp, 2903 of 4001 at seed 0). 0: off (the weight of
  /// `junction_radius` alone, bit for bit). The Python options set the palm's radius, as for
  /// `junction_radius`.
  double junction_reach = 0.0;
  /// Stop a trial's closing once the eq. (1)-(2) vote is lost for the part whatever the fingers
  /// still to close add (hand::ContactStop; counted in `stopped_off_part`): the same grasps
  /// are kept, a closed-off-part trial costs less. Off: every trial closes all three fingers.
  bool vote_stop = true;
};

/// @brief The part a map is built for: its vertices (centroid and PCA axes, Algorithm 1 lines
/// 2-3) and its own surface samples with outward normals (the surface mode's targets).
struct PartSurface {
  Vertices vertices;
  Vertices sample_points;
  Vertices sample_normals;
};

/// @brief Centroid, PCA axes (columns e1, e2, e3 by decreasing variance), half length along e1
/// and radius about it of a point set.
struct PartFrame {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();
  double half_length = 0.0;
  double radius = 0.0;
};
PartFrame part_frame(const Eigen::Ref<const Vertices>& points);

/// @brief One kept grasp.
struct KeptGrasp {
  hand::ClosingResult result;  ///< Closed pose, joints, contacts, quality.
  double roll = 0.0;           ///< Wrist roll about the approach axis (from the part's frame).
  double offset = 0.0;         ///< Palm offset.
  double share = 0.0;          ///< The intended part's share of the contact votes.
  bool surface_mode = false;   ///< Sampled in the surface mode (else the axis mode).
};

/// @brief Where the trials of one part ended.
struct PartGraspStats {
  int draws = 0;                  ///< Trials drawn, including those dropped before simulating.
  int rejected_support_draw = 0;  ///< Dropped: no roll keeps the open hand off the supports.
  int trials = 0;                 ///< Simulated trials (approach and close).
  int start_in_collision = 0;
  int no_contact = 0;
  int rejected_support = 0;    ///< Closed, but the hand crosses a support (open or closed).
  int rejected_support_closed = 0;  ///< Of those, the closed hand crosses one.
  int closed_off_part = 0;     ///< Closed, but the contacts voted for another part.
  /// Of those, stopped before the last finger closed: the vote was already lost (vote_stop;
  /// with supports these may include trials the support test would have rejected first).
  int stopped_off_part = 0;
  int rejected_rank = 0;       ///< On the part; wrench rank < 6.
  int rejected_projection = 0; ///< On the part; a 3-D projection excludes the origin.
  int rejected_hull = 0;       ///< On the part; the 6-D hull excludes the origin.
  int force_closure = 0;       ///< On the part and force closure (all kept, up to per_part).
  int surface_trials = 0;
  int surface_force_closure = 0;
  double seconds_closing = 0.0;  ///< CPU-bound stages, wall clock of this thread.
  double seconds_vote = 0.0;
  double seconds_quality = 0.0;
  double seconds = 0.0;
  /// Wall clock of this thread per outcome class, from the draw to its decision (what each
  /// class of trial costs; the support-draw drops are in none of them).
  double seconds_start_in_collision = 0.0;
  double seconds_no_contact = 0.0;
  double seconds_off_part = 0.0;       ///< closed_off_part (and rejected_support).
  double seconds_rejected = 0.0;       ///< rejected_rank / _projection / _hull.
  double seconds_kept = 0.0;           ///< force_closure trials, quality included.
  double seconds_kept_quality = 0.0;   ///< Of those, the quality evaluation (the 6-D hull).
};

struct PartGraspResult {
  std::vector<KeptGrasp> kept;
  PartGraspStats stats;
};

/// @brief Algorithm 1 for one part: trials until `per_part` force-closure grasps whose contacts
/// vote for `part` (and whose hand clears the supports) are found, or `max_trials` simulated
/// trials that start free or `max_draws` draws are spent. Deterministic for a seed.
/// @throws InvalidInputError for an empty part, non-finite input or bad options.
PartGraspResult sample_part_grasps(const hand::GraspSimulator& sim, const PartVoter& voter,
                                   Index part, const PartSurface& surface,
                                   const SamplerOptions& options, std::uint64_t seed);

}  // namespace partgrasp::graspmap
