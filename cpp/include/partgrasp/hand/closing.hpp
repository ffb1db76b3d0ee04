// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// @file
/// Closing the BarrettHand on an object with Bullet collision queries (no dynamics).
///
/// The object is a static btBvhTriangleMeshShape; each hand link is an oriented box moved
/// kinematically. A query descends the simulator's own bounding-volume tree (nodes culled by
/// the world axes and the box's own axes) and decides each candidate triangle with an exact
/// box–triangle separating-axis test (Akenine-Möller 2001); contact collection uses the same
/// tree and puts the triangles in the order Bullet's BVH reports them, so its results equal the
/// Bullet-candidate reference path (`ClosingOptions::bullet_candidates`) exactly.
/// Bullet's own narrow phase (contactPairTest: GJK/EPA per candidate triangle) was measured at
/// ~0.5 ms per query near contact on a 9K-face table, the SAT test at tens of microseconds; both
/// are far cheaper than stepping a dynamics world with joint motors, and give the same discrete
/// stopping events the real hand has (a link touching stops its motor). Closing is done in
/// joint steps with bisection onto the first touching angle, so the final joints are within
/// `angle_tolerance` of first contact. Contacts are the touched triangles' points nearest each
/// box centre, with the triangles' inward normals. Bullet's ray test serves the baseline.
///
/// @par Sequence (paper §IV-B, Algorithm 1 lines 8–10)
/// 1. Approach: from the start pose X_OH, the open hand (joints_pre) moves along its own +z
///    until any link touches, then backs off by `offset` (the paper's palm offset).
/// 2. Close: each finger closes from its pregrasp angle. A proximal link that touches the object
///    stops; its distal link goes on closing alone (TorqueSwitch breakaway) until it touches or
///    reaches DISTAL_MAX. A distal link that touches first stops the whole finger.
/// 3. Contacts of every link within `contact_distance`, with the object's face normals, go to
///    grasp::evaluate_contacts (force closure, ε, volume).

#include <Eigen/Geometry>
#include <array>
#include <functional>
#include <memory>
#include <vector>

#include "partgrasp/common/types.hpp"
#include "partgrasp/grasp/quality.hpp"
#include "partgrasp/hand/barrett_hand.hpp"

namespace partgrasp::hand {

/// @brief One hand–object contact, in the object frame O.
struct ContactPoint {
  Eigen::Vector3d point;   ///< On the object's surface.
  Eigen::Vector3d normal;  ///< Unit, pointing into the object (the object face's inward normal).
  Link link;               ///< Hand link touching.
  Index face;              ///< Object face (triangle) touched.
  double distance;         ///< Signed gap (negative = penetration), metres.
};

/// @brief Options of approach and closing.
struct ClosingOptions {
  /// Finger step, rad: 5° moves a fingertip 14 mm, below the thinnest link (16 mm) plus the
  /// thinnest part of interest (8 mm), so a closing finger cannot step through a part.
  double angle_step = 5.0 * 3.14159265358979323846 / 180.0;
  /// Bisection stop, rad (0.3 mm at the fingertip).
  double angle_tolerance = 0.1 * 3.14159265358979323846 / 180.0;
  double approach_step = 0.004;        ///< Approach step, m (below the thinnest link, 16 mm).
  double approach_tolerance = 0.0002;  ///< Approach bisection stop, m.
  double max_approach = 0.4;           ///< Travel before the approach gives up, m.
  double contact_distance = 0.0005;    ///< A link within this gap of the object is in contact.
  double contact_merge = 0.005;        ///< Contacts of one link closer than this are one.
  /// Deepest distinct contacts kept per link. Each adds `cone_edges` points to a 6-D hull whose
  /// cost grows steeply with them (qhull: ~1 ms for 24 points, ~40 ms for 112); two per link
  /// still give a link's contact patch an extent, so a flat finger pad can resist torque.
  int max_contacts_per_link = 2;
  /// Evaluate the grasp quality after closing. A caller that filters grasps first (the grasp
  /// map keeps only those whose contacts vote for the intended part) turns it off and evaluates
  /// the survivors itself: the 6-D hull is most of a trial's cost.
  bool evaluate_quality = true;
  /// Take the candidate triangles of the stepping loops' boolean queries from Bullet's BVH (the
  /// axis-aligned box of each link) instead of the simulator's own tree that also culls by the
  /// link box's axes. Same answers, several times slower near a finely meshed object: kept as
  /// the reference the tree is tested against.
  bool bullet_candidates = false;
};

/// @brief A half-space the hand may not leave while it approaches and closes: n·x <= d for every
/// point x of its links, in the object frame (the floor or table the object stands on). A link
/// that would cross the plane is blocked there, as by the object, but makes no contact: the
/// approach stops at it, a finger stops at it (a blocked proximal link breaks away and its
/// distal link closes on), as a real hand's fingers stop on the table.
struct HalfSpace {
  Eigen::Vector3d normal = -Eigen::Vector3d::UnitZ();  ///< Unit, pointing out of the free side.
  double offset = 0.0;
};

/// @brief How an approach-and-close trial ended.
enum class ClosingStatus : int {
  Closed = 0,            ///< The hand approached, closed and has contacts (maybe not closure).
  NoContact = 1,         ///< Nothing was touched on the way or while closing.
  StartInCollision = 2,  ///< The open hand at the start pose already penetrates the object.
  /// A ContactStop ended the closing before the last finger: the contacts found so far (the
  /// palm's and those of the fingers already closed, in ClosingResult::contacts) decided the
  /// trial for its caller. Only with a stop rule.
  Stopped = 3,
};

/// @brief A caller's early decision while the fingers close: called with the contacts found so
/// far (exactly those contacts() gives for the links already final, in link order: the palm
/// once the approach has ended, then each finger's two links once it has closed) and the
/// number of links still to close; true stops the closing (ClosingStatus::Stopped). Each link
/// adds at most ClosingOptions::max_contacts_per_link contacts, and a link's contacts depend on
/// its own final box only, so a caller can bound what the rest can still add (Algorithm 1: the
/// eq. (1)-(2) vote already lost by the intended part).
using ContactStop = std::function<bool(const std::vector<ContactPoint>& contacts, int links_left)>;

/// @brief The result of one trial.
struct ClosingResult {
  ClosingStatus status = ClosingStatus::NoContact;
  Eigen::Isometry3d X_OH = Eigen::Isometry3d::Identity();  ///< Final hand pose in O.
  double standoff = 0.0;      ///< Collision-free travel from the start pose to X_OH, m.
  Joints joints_pre = Joints::Zero();
  Joints joints = Joints::Zero();  ///< Final (spread, θ1, θ2, θ3).
  DistalAngles distal = DistalAngles::Zero();  ///< Final distal angles.
  std::array<bool, N_FINGERS> breakaway{};     ///< Proximal link blocked, distal closed on.
  /// The finger stopped: on the object, or on a wall (HalfSpace) when walls are given.
  std::array<bool, N_FINGERS> finger_contact{};
  std::vector<ContactPoint> contacts;
  grasp::Quality quality;
  int n_queries = 0;  ///< Collision queries spent (for benchmarks).
};

/// @brief The object in a Bullet collision world, and the hand's links. Build once per object
/// and reuse for every trial. Not thread-safe: one simulator per thread.
class GraspSimulator {
 public:
  /// @param vertices, faces the object, watertight and outward-oriented, in its frame O.
  /// @param quality friction, cone edges, centre and torque scale for the evaluation; a
  ///        torque_scale ≤ 0 asks for the object's own: the volume centroid as the centre and
  ///        the largest vertex distance from it as ρ.
  GraspSimulator(const Eigen::Ref<const Vertices>& vertices, const Eigen::Ref<const Faces>& faces,
                 const ClosingOptions& options = {}, const grasp::QualityOptions& quality = {
                     0.4, 8, Eigen::Vector3d::Zero(), 0.0});
  ~GraspSimulator();
  GraspSimulator(const GraspSimulator&) = delete;
  GraspSimulator& operator=(const GraspSimulator&) = delete;

  /// @brief Approach from X_OH_start along +z_H, back off `offset`, close, evaluate.
  ClosingResult simulate(const Eigen::Isometry3d& X_OH_start, const Joints& joints_pre,
                         double offset) const;
  /// @brief simulate() with its own travel limit (m, > 0) instead of options().max_approach: a
  /// sampler that knows where the part is stops an approach that has passed it.
  ClosingResult simulate(const Eigen::Isometry3d& X_OH_start, const Joints& joints_pre,
                         double offset, double max_approach) const;
  /// @brief simulate() with half-spaces the links stop at (see HalfSpace); the open hand at the
  /// start pose must already be inside them (else StartInCollision).
  ClosingResult simulate(const Eigen::Isometry3d& X_OH_start, const Joints& joints_pre,
                         double offset, double max_approach,
                         const std::vector<HalfSpace>& walls) const;
  /// @brief simulate() with walls and a stop rule (see ContactStop): the same closing, ended
  /// before its last finger when `stop` says so. Without a stop (empty function), as above.
  ClosingResult simulate(const Eigen::Isometry3d& X_OH_start, const Joints& joints_pre,
                         double offset, double max_approach, const std::vector<HalfSpace>& walls,
                         const ContactStop& stop) const;
  /// @brief Close at a fixed hand pose (no approach) and evaluate.
  ClosingResult close(const Eigen::Isometry3d& X_OH, const Joints& joints_pre) const;
  /// @brief close() with half-spaces the fingers stop at.
  ClosingResult close(const Eigen::Isometry3d& X_OH, const Joints& joints_pre,
                      const std::vector<HalfSpace>& walls) const;
  /// @brief Whether any link of the hand at (X_OH, q, distal) touches or penetrates the object.
  bool in_collision(const Eigen::Isometry3d& X_OH, const Joints& q,
                    const DistalAngles& distal) const;
  /// @brief Contacts of every link within `max_distance` of the object.
  std::vector<ContactPoint> contacts(const Eigen::Isometry3d& X_OH, const Joints& q,
                                     const DistalAngles& distal, double max_distance) const;

  /// @brief First hit of a ray from `origin` along `direction` (any length ≠ 0) within
  /// `max_length`: returns false on a miss; else the point, the face's outward unit normal and
  /// the face index. Used by the bounding-box ray baseline (OpenRAVE's approach rays).
  bool raycast(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double max_length,
               Eigen::Vector3d& point, Eigen::Vector3d& normal, Index& face) const;

  const ClosingOptions& options() const { return options_; }
  const grasp::QualityOptions& quality_options() const { return quality_; }

 private:
  // Appends the contacts of link l (within max_distance, thinned) to out: contacts() per link.
  void append_link_contacts(Link l, const Eigen::Isometry3d& X_OH, const Joints& q,
                            const DistalAngles& distal, double max_distance,
                            std::vector<ContactPoint>& out) const;
  struct Impl;
  std::unique_ptr<Impl> impl_;
  ClosingOptions options_;
  grasp::QualityOptions quality_;
};

/// @brief Checks an isometry given as a 4x4 matrix: finite, bottom row (0 0 0 1), orthonormal
/// rotation with det +1 (to 1e-6). Throws InvalidInputError naming `what`.
Eigen::Isometry3d checked_pose(const Eigen::Matrix4d& X, const char* what);

}  // namespace partgrasp::hand
