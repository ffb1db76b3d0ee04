// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// @file
/// BarrettHand BH8-280: kinematics and collision geometry (no dependency beyond Eigen, so the
/// planning area can put the same boxes into FCL and the hand area into Bullet).
///
/// @par Frames (fixed by the lead; shared with the planning area)
/// Hand frame H: origin at the centre of the mounting face (where the hand bolts to the WAM
/// wrist; H = the WAM's DH frame 7, X_7H = identity), +z along the palm normal pointing out of
/// the palm (the approach direction), +x from the F1/F2 side of the palm toward F3. The palm
/// surface is the plane z = PALM_Z.
///
/// @par Joints
/// The joint vector is q = (spread, θ1, θ2, θ3) in radians: spread ∈ [0, π] is shared by F1 and
/// F2 (they turn in opposite senses about their own pivots; F3 does not spread); θk ∈ [0, 140°]
/// is finger k's proximal angle, the BH8 convention: θk = 0 is the finger extended flat, radially
/// outward in the palm plane (the hand fully open), 90° points it along +z, and 140° leans it 50°
/// over the palm centre; closing raises it about the knuckle axis. The distal link is coupled to
/// the proximal one, φk = θk/3 + 42° relative to the proximal link (gear ratios 125:1 and
/// 93.75:1), until the TorqueSwitch breaks away (a blocked proximal link); then φk is free and is
/// passed explicitly.
///
/// @par External documentation
/// Barrett Technology, BH8-series User Manual (kinematics: Aw = 25 mm, A1 = 50 mm, A2 = 70 mm,
/// A3 = 50 mm, D3 = 9.5 mm, Φ3 = 42°, palm to proximal axes Dw); DESIGN.md §4. The link boxes
/// are our own approximations of the real links' outer sizes (see third_party_notes.md).

#include <Eigen/Geometry>
#include <array>
#include <string>
#include <vector>

namespace partgrasp::hand {

// ----- Dimensions (metres, radians) -----------------------------------------------------------

/// @brief Height of the palm surface above the mounting face (the palm plane is z = PALM_Z in H).
inline constexpr double PALM_Z = 0.076;
/// @brief Height of the proximal joint axes above the palm surface: the knuckles stand on it.
inline constexpr double KNUCKLE_HEIGHT = 0.008;
/// @brief Offset of the F1 and F2 spread pivots from the palm axis, along ±y (Aw).
inline constexpr double AW = 0.025;
/// @brief Spread pivot (F3: palm axis) to proximal joint axis, radially (A1).
inline constexpr double A1 = 0.050;
/// @brief Proximal link length, proximal axis to distal axis (A2).
inline constexpr double A2 = 0.070;
/// @brief Distal link length, distal axis to fingertip (A3).
inline constexpr double A3 = 0.050;
/// @brief Lateral offset of the fingertip frame (D3); inside the distal box's thickness here.
inline constexpr double D3 = 0.0095;
/// @brief Fixed distal offset Φ3 (42°) of the coupled distal joint.
inline constexpr double DISTAL_OFFSET = 42.0 * 3.14159265358979323846 / 180.0;
/// @brief Coupling ratio of the distal joint to the proximal one (125 : 93.75 -> 1/3 here, as
/// the BH8 manual's θ3 = θ2/3 + Φ3).
inline constexpr double DISTAL_RATIO = 1.0 / 3.0;
/// @brief Proximal joint limit (140°).
inline constexpr double PROXIMAL_MAX = 140.0 * 3.14159265358979323846 / 180.0;
/// @brief Spread limit (180°).
inline constexpr double SPREAD_MAX = 3.14159265358979323846;
/// @brief Distal joint limit relative to the proximal link: where the coupling puts it at the
/// proximal limit (140/3 + 42 = 88.7°); after breakaway the distal link closes up to it.
inline constexpr double DISTAL_MAX = PROXIMAL_MAX * DISTAL_RATIO + DISTAL_OFFSET;
/// @brief Palm diameter of the BH8-280 (the palm box is its square).
inline constexpr double PALM_DIAMETER = 0.089;

/// @brief Outer sizes of the finger link boxes: along the link, across it (parallel to the
/// joint axis), and through it (the inner, contact face is on the closing side).
inline constexpr double PROXIMAL_WIDTH = 0.025;
inline constexpr double PROXIMAL_THICKNESS = 0.020;
inline constexpr double DISTAL_WIDTH = 0.022;
inline constexpr double DISTAL_THICKNESS = 0.016;

inline constexpr int N_FINGERS = 3;
inline constexpr int N_JOINTS = 4;
inline constexpr int N_LINKS = 7;

/// @brief The hand's rigid links, in the order of collision_boxes().
enum class Link : int {
  Palm = 0,
  F1Proximal = 1,
  F1Distal = 2,
  F2Proximal = 3,
  F2Distal = 4,
  F3Proximal = 5,
  F3Distal = 6,
};

/// @brief Name of a link ("palm", "f1_proximal", ...), as in the URDF.
const char* link_name(Link link);
/// @brief Finger (0, 1, 2 for F1, F2, F3) of a finger link; -1 for the palm.
int link_finger(Link link);
/// @brief Whether a link is a distal (fingertip) link.
bool link_is_distal(Link link);

/// @brief Joint vector (spread, θ1, θ2, θ3), radians.
using Joints = Eigen::Vector4d;
/// @brief Distal angles (φ1, φ2, φ3) relative to each proximal link, radians.
using DistalAngles = Eigen::Vector3d;

/// @brief An oriented box: X_HB is the box centre frame in H, half_extents along its x, y, z.
/// Box x runs along the link (from its joint toward its tip), box z is the link's inner normal
/// (the side that closes onto an object), box y = z × x.
struct OrientedBox {
  Link link;
  Eigen::Isometry3d X_HB;
  Eigen::Vector3d half_extents;
};

/// @brief The coupled distal angles φk = θk/3 + 42° of a joint vector.
DistalAngles coupled_distal(const Joints& q);

/// @brief Throws InvalidInputError unless q is finite and within the joint limits (a tolerance
/// of 1e-9 rad absorbs round-off at the limits).
void check_joints(const Joints& q);

/// @brief Clamps q into the joint limits.
Joints clamp_joints(const Joints& q);

/// @brief Frame of finger k's proximal joint (the knuckle) in H: origin on the proximal axis in
/// the finger's plane, x = radial direction away from the palm centre, z = +z of H, y = z × x.
/// The proximal joint turns the finger about -y (from x up toward z and on over the palm) as θ
/// grows.
Eigen::Isometry3d knuckle_frame(int finger, double spread);

/// @brief Pose in H of finger k's proximal link frame (origin on the proximal axis, x along the
/// link, z its inner normal) for proximal angle theta and spread.
Eigen::Isometry3d proximal_frame(int finger, double spread, double theta);

/// @brief Pose in H of finger k's distal link frame (origin on the distal axis, x along the link
/// toward the tip, z its inner normal), distal angle phi relative to the proximal link.
Eigen::Isometry3d distal_frame(int finger, double spread, double theta, double phi);

/// @brief Fingertip point of finger k in H (the distal box's far end, on its axis).
Eigen::Vector3d fingertip(int finger, double spread, double theta, double phi);

/// @brief Collision geometry of the whole hand in H: seven boxes in Link order. With no distal
/// angles given, the coupled ones are used.
std::vector<OrientedBox> collision_boxes(const Joints& q);
std::vector<OrientedBox> collision_boxes(const Joints& q, const DistalAngles& distal);

/// @brief The box of one link only (what the closing loop moves).
OrientedBox link_box(Link link, const Joints& q, const DistalAngles& distal);

/// @brief link_box() of finger k's proximal / distal link from its knuckle frame K =
/// knuckle_frame(k, spread): the same values (link_box() is computed by these), without the
/// knuckle's trigonometry, which a closing finger's steps share (the spread does not move).
OrientedBox proximal_box(Link link, const Eigen::Isometry3d& K, double theta);
OrientedBox distal_box(Link link, const Eigen::Isometry3d& K, double theta, double phi);

/// @brief The hand's URDF (links as boxes, revolute joints with limits, the distal joints as
/// mimic joints of the proximal ones). The package also ships it as data.
std::string urdf();

}  // namespace partgrasp::hand
