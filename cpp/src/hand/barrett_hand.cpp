// SPDX-License-Identifier: BSD-3-Clause
#include "partgrasp/hand/barrett_hand.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "partgrasp/common/errors.hpp"

namespace partgrasp::hand {

using detail::cat;

namespace {

constexpr double kPi = 3.14159265358979323846;
// Round-off allowance at the joint limits: a value computed as 140° in degrees and converted
// back must not be rejected.
constexpr double kLimitTol = 1e-9;

// Spread pivot of finger k in the palm plane, and the radial direction from it to the knuckle.
// F1 and F2 pivot at ±Aw on y and, at spread 0, point to -x (opposing F3 at +x); spread turns
// F1 about -z and F2 about +z so the two open symmetrically (BH8 manual, Fig. "Finger spread").
void pivot_and_radial(int finger, double spread, Eigen::Vector3d& pivot, Eigen::Vector3d& u) {
  switch (finger) {
    case 0:
      pivot = {0.0, AW, 0.0};
      u = {-std::cos(spread), std::sin(spread), 0.0};
      return;
    case 1:
      pivot = {0.0, -AW, 0.0};
      u = {-std::cos(spread), -std::sin(spread), 0.0};
      return;
    case 2:
      pivot = {0.0, 0.0, 0.0};
      u = {1.0, 0.0, 0.0};
      return;
    default:
      throw InvalidInputError(cat("finger index ", finger, " is out of range (0, 1, 2)"));
  }
}

// Rotation about the knuckle's y axis taking the knuckle x axis onto the link direction of a
// link raised by angle a from the radial direction (BH8 convention: 0 = finger extended flat,
// 90° = along +z, 140° = 50° past it over the palm): x -> (cos a, 0, sin a), and the box z (the
// inner normal) -> (-sin a, 0, cos a), facing +z when flat and the palm centre when upright.
Eigen::Matrix3d link_rotation(double a) {
  return Eigen::AngleAxisd(-a, Eigen::Vector3d::UnitY()).toRotationMatrix();
}

}  // namespace

const char* link_name(Link link) {
  switch (link) {
    case Link::Palm: return "palm";
    case Link::F1Proximal: return "f1_proximal";
    case Link::F1Distal: return "f1_distal";
    case Link::F2Proximal: return "f2_proximal";
    case Link::F2Distal: return "f2_distal";
    case Link::F3Proximal: return "f3_proximal";
    case Link::F3Distal: return "f3_distal";
  }
  return "unknown";
}

int link_finger(Link link) {
  const int i = static_cast<int>(link);
  return i == 0 ? -1 : (i - 1) / 2;
}

bool link_is_distal(Link link) {
  const int i = static_cast<int>(link);
  return i > 0 && (i - 1) % 2 == 1;
}

DistalAngles coupled_distal(const Joints& q) {
  return DistalAngles(q[1], q[2], q[3]) * DISTAL_RATIO + DistalAngles::Constant(DISTAL_OFFSET);
}

void check_joints(const Joints& q) {
  static const char* names[N_JOINTS] = {"spread", "theta1", "theta2", "theta3"};
  for (int i = 0; i < N_JOINTS; ++i) {
    if (!std::isfinite(q[i])) {
      throw InvalidInputError(cat("joint ", names[i], " is not finite (", q[i], ")"));
    }
    const double hi = i == 0 ? SPREAD_MAX : PROXIMAL_MAX;
    if (q[i] < -kLimitTol || q[i] > hi + kLimitTol) {
      throw InvalidInputError(cat("joint ", names[i], " = ", q[i], " rad is outside [0, ", hi,
                                  "] rad"));
    }
  }
}

Joints clamp_joints(const Joints& q) {
  Joints out = q;
  out[0] = std::clamp(q[0], 0.0, SPREAD_MAX);
  for (int i = 1; i < N_JOINTS; ++i) out[i] = std::clamp(q[i], 0.0, PROXIMAL_MAX);
  return out;
}

Eigen::Isometry3d knuckle_frame(int finger, double spread) {
  Eigen::Vector3d pivot, u;
  pivot_and_radial(finger, spread, pivot, u);
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  Eigen::Matrix3d R;
  R.col(0) = u;
  R.col(1) = z.cross(u);
  R.col(2) = z;
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = R;
  X.translation() = pivot + A1 * u + Eigen::Vector3d(0.0, 0.0, PALM_Z + KNUCKLE_HEIGHT);
  return X;
}

namespace {

// The proximal and distal frames from the knuckle frame K (one expression each, shared by the
// frame functions and the boxes, so both give the same bits).
Eigen::Isometry3d proximal_from(const Eigen::Isometry3d& K, double theta) {
  Eigen::Isometry3d X = K;
  X.linear() = X.linear() * link_rotation(theta);
  return X;
}

Eigen::Isometry3d distal_from(const Eigen::Isometry3d& K, double theta, double phi) {
  const Eigen::Isometry3d P = proximal_from(K, theta);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = K.linear() * link_rotation(theta + phi);
  X.translation() = P.translation() + A2 * P.linear().col(0);
  return X;
}

}  // namespace

Eigen::Isometry3d proximal_frame(int finger, double spread, double theta) {
  return proximal_from(knuckle_frame(finger, spread), theta);
}

Eigen::Isometry3d distal_frame(int finger, double spread, double theta, double phi) {
  return distal_from(knuckle_frame(finger, spread), theta, phi);
}

Eigen::Vector3d fingertip(int finger, double spread, double theta, double phi) {
  const Eigen::Isometry3d D = distal_frame(finger, spread, theta, phi);
  return D.translation() + A3 * D.linear().col(0);
}

OrientedBox link_box(Link link, const Joints& q, const DistalAngles& distal) {
  OrientedBox box{link, Eigen::Isometry3d::Identity(), Eigen::Vector3d::Zero()};
  if (link == Link::Palm) {
    // The palm is a square prism over the 89 mm disc, from the mounting face to the palm
    // surface: its top face is the plane z = PALM_Z the approach stops on.
    box.X_HB.translation() = Eigen::Vector3d(0.0, 0.0, 0.5 * PALM_Z);
    box.half_extents = Eigen::Vector3d(0.5 * PALM_DIAMETER, 0.5 * PALM_DIAMETER, 0.5 * PALM_Z);
    return box;
  }
  const int k = link_finger(link);
  const Eigen::Isometry3d K = knuckle_frame(k, q[0]);
  return link_is_distal(link) ? distal_box(link, K, q[1 + k], distal[k])
                              : proximal_box(link, K, q[1 + k]);
}

OrientedBox proximal_box(Link link, const Eigen::Isometry3d& K, double theta) {
  OrientedBox box{link, proximal_from(K, theta), Eigen::Vector3d::Zero()};
  box.X_HB.translation() += 0.5 * A2 * box.X_HB.linear().col(0);
  box.half_extents = Eigen::Vector3d(0.5 * A2, 0.5 * PROXIMAL_WIDTH, 0.5 * PROXIMAL_THICKNESS);
  return box;
}

OrientedBox distal_box(Link link, const Eigen::Isometry3d& K, double theta, double phi) {
  OrientedBox box{link, distal_from(K, theta, phi), Eigen::Vector3d::Zero()};
  box.X_HB.translation() += 0.5 * A3 * box.X_HB.linear().col(0);
  box.half_extents = Eigen::Vector3d(0.5 * A3, 0.5 * DISTAL_WIDTH, 0.5 * DISTAL_THICKNESS);
  return box;
}

std::vector<OrientedBox> collision_boxes(const Joints& q, const DistalAngles& distal) {
  std::vector<OrientedBox> boxes;
  boxes.reserve(N_LINKS);
  for (int i = 0; i < N_LINKS; ++i) boxes.push_back(link_box(static_cast<Link>(i), q, distal));
  return boxes;
}

std::vector<OrientedBox> collision_boxes(const Joints& q) {
  return collision_boxes(q, coupled_distal(q));
}

std::string urdf() {
  // Link frames in the URDF are the knuckle frames translated along the finger: at zero joint
  // angles every finger link points radially outward (the knuckle frame's +x), so each box is
  // placed along the link's +x, its thickness along z.
  std::ostringstream o;
  o.precision(10);
  auto box = [&](const char* name, double cx, double sx, double sy, double sz) {
    o << "  <link name=\"" << name << "\">\n";
    for (const char* tag : {"visual", "collision"}) {
      o << "    <" << tag << ">\n      <origin xyz=\"" << cx << " 0 0\" rpy=\"0 0 0\"/>\n"
        << "      <geometry><box size=\"" << sx << " " << sy << " " << sz << "\"/></geometry>\n"
        << "    </" << tag << ">\n";
    }
    o << "  </link>\n";
  };
  auto joint = [&](const char* name, const char* type, const char* parent, const char* child,
                   double x, double y, double z, double yaw, const char* axis, double lo,
                   double hi, const char* mimic, double mult, double offset) {
    o << "  <joint name=\"" << name << "\" type=\"" << type << "\">\n"
      << "    <parent link=\"" << parent << "\"/>\n    <child link=\"" << child << "\"/>\n"
      << "    <origin xyz=\"" << x << " " << y << " " << z << "\" rpy=\"0 0 " << yaw << "\"/>\n";
    if (std::string(type) != "fixed") {
      o << "    <axis xyz=\"" << axis << "\"/>\n"
        << "    <limit lower=\"" << lo << "\" upper=\"" << hi
        << "\" effort=\"5\" velocity=\"1\"/>\n";
    }
    if (mimic != nullptr) {
      o << "    <mimic joint=\"" << mimic << "\" multiplier=\"" << mult << "\" offset=\"" << offset
        << "\"/>\n";
    }
    o << "  </joint>\n";
  };
  const double kz = PALM_Z + KNUCKLE_HEIGHT;
  o << "<?xml version=\"1.0\"?>\n"
    << "<!-- BarrettHand BH8-280, generated by partgrasp::hand::urdf(). Frame of base_link = the\n"
    << "     hand frame H: origin at the mounting face centre, +z the palm normal, +x toward F3.\n"
    << "     Proximal joints close about -y of each knuckle; the distal joints mimic them\n"
    << "     (theta/3 + 42 deg). Boxes are partgrasp's collision geometry. -->\n"
    << "<robot name=\"barrett_bh8_280\">\n";
  o << "  <link name=\"base_link\">\n";
  for (const char* tag : {"visual", "collision"}) {
    o << "    <" << tag << ">\n      <origin xyz=\"0 0 " << 0.5 * PALM_Z << "\" rpy=\"0 0 0\"/>\n"
      << "      <geometry><box size=\"" << PALM_DIAMETER << " " << PALM_DIAMETER << " " << PALM_Z
      << "\"/></geometry>\n    </" << tag << ">\n";
  }
  o << "  </link>\n";
  const char* prefixes[3] = {"f1", "f2", "f3"};
  for (int k = 0; k < 3; ++k) {
    const std::string p = prefixes[k];
    const std::string knuckle = p + "_knuckle", prox = p + "_proximal", dist = p + "_distal";
    o << "  <link name=\"" << knuckle << "\"/>\n";
    box(prox.c_str(), 0.5 * A2, A2, PROXIMAL_WIDTH, PROXIMAL_THICKNESS);
    box(dist.c_str(), 0.5 * A3, A3, DISTAL_WIDTH, DISTAL_THICKNESS);
    const std::string js = p + "_spread", jp = p + "_proximal_joint", jd = p + "_distal_joint";
    if (k == 2) {
      joint(js.c_str(), "fixed", "base_link", knuckle.c_str(), A1, 0.0, kz, 0.0, "", 0, 0,
            nullptr, 0, 0);
    } else {
      // F1 turns about -z, F2 about +z, so one spread value opens both symmetrically.
      joint(js.c_str(), "revolute", "base_link", knuckle.c_str(), 0.0, k == 0 ? AW : -AW, kz,
            kPi, k == 0 ? "0 0 -1" : "0 0 1", 0.0, SPREAD_MAX, k == 1 ? "f1_spread" : nullptr,
            1.0, 0.0);
    }
    // The spread joint sits at the pivot; the knuckle (proximal axis) is A1 out along x.
    const double px = k == 2 ? 0.0 : A1;
    joint(jp.c_str(), "revolute", knuckle.c_str(), prox.c_str(), px, 0.0, 0.0, 0.0, "0 -1 0", 0.0,
          PROXIMAL_MAX, nullptr, 0, 0);
    joint(jd.c_str(), "revolute", prox.c_str(), dist.c_str(), A2, 0.0, 0.0, 0.0, "0 -1 0", 0.0,
          DISTAL_MAX, jp.c_str(), DISTAL_RATIO, DISTAL_OFFSET);
  }
  o << "</robot>\n";
  return o.str();
}

}  // namespace partgrasp::hand
