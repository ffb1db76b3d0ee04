// SPDX-License-Identifier: BSD-3-Clause
#include "partgrasp/graspmap/algorithm1.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <utility>
#include <vector>

#include "partgrasp/common/errors.hpp"
#include "partgrasp/grasp/quality.hpp"
#include "partgrasp/hand/barrett_hand.hpp"

namespace partgrasp::graspmap {

using detail::cat;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

// SplitMix64 (Steele, Lea, Flood 2014) seeds xoshiro256** (Blackman, Vigna 2018): both fully
// specified integer recurrences, so a seed gives the same stream everywhere (std::
// uniform_real_distribution and normal_distribution are implementation-defined).
class Rng {
 public:
  explicit Rng(std::uint64_t seed) {
    std::uint64_t z = seed;
    for (auto& s : s_) {
      z += 0x9e3779b97f4a7c15ULL;
      std::uint64_t x = z;
      x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
      x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
      s = x ^ (x >> 31);
    }
  }
  std::uint64_t next() {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }
  /// Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  /// Standard normal by Box–Muller (one draw per call: no hidden state across trials).
  double normal() {
    const double u1 = 1.0 - uniform();  // (0, 1]
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
  }
  bool bernoulli(double p) { return uniform() < p; }
  std::uint64_t below(std::uint64_t n) { return static_cast<std::uint64_t>(uniform() * double(n)) % n; }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4];
};

// A unit vector perpendicular to n.
Eigen::Vector3d any_perpendicular(const Eigen::Vector3d& n) {
  const Eigen::Vector3d h = std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return n.cross(h).normalized();
}

// Height in H of the open hand's highest point (its fingertips, or the palm surface).
double hand_reach(const hand::Joints& q) {
  double top = 0.0;
  for (const hand::OrientedBox& b : hand::collision_boxes(q)) {
    for (int i = 0; i < 8; ++i) {
      const Eigen::Vector3d s((i & 1) ? 1.0 : -1.0, (i & 2) ? 1.0 : -1.0, (i & 4) ? 1.0 : -1.0);
      top = std::max(top, (b.X_HB * s.cwiseProduct(b.half_extents)).z());
    }
  }
  return top;
}

// Hand rotation with z_H = z, x_H = x_ref made perpendicular to z, then turned by roll about z.
Eigen::Matrix3d hand_frame(const Eigen::Vector3d& z_in, const Eigen::Vector3d& x_ref, double roll) {
  const Eigen::Vector3d z = z_in.normalized();
  Eigen::Vector3d x = x_ref - x_ref.dot(z) * z;
  if (x.norm() < 1e-6) x = any_perpendicular(z);
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  const double c = std::cos(roll), s = std::sin(roll);
  Eigen::Matrix3d R;
  R.col(0) = c * x + s * y;
  R.col(1) = -s * x + c * y;
  R.col(2) = z;
  return R;
}

// u turned by angle a away from a support whose normal n points into it (toward -n), in the
// plane of u and n; u unchanged when it is (anti)parallel to n. The turn is capped so the
// approach never points more than straight away from the support.
Eigen::Vector3d turned_away(const Eigen::Vector3d& u, const Eigen::Vector3d& n, double a) {
  const Eigen::Vector3d w = -n;
  const Eigen::Vector3d e = w - w.dot(u) * u;
  const double en = e.norm();
  if (en < 1e-9 || a <= 0.0) return u;
  const double to_w = std::acos(std::clamp(u.dot(w), -1.0, 1.0));
  const double b = std::min(a, to_w);
  return (std::cos(b) * u + std::sin(b) * (e / en)).normalized();
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

// ---- PartVoter ---------------------------------------------------------------------------------

PartVoter::PartVoter(const Eigen::Ref<const Vertices>& points,
                     const Eigen::Ref<const IndexVector>& labels)
    : points_(points), labels_(labels) {
  if (points.rows() == 0) throw InvalidInputError("the voter needs at least one surface sample");
  if (labels.rows() != points.rows()) {
    throw InvalidInputError(cat("the voter has ", points.rows(), " samples but ", labels.rows(),
                                " labels"));
  }
  if (!points.allFinite()) throw InvalidInputError("voter samples contain a non-finite coordinate");
  if (labels.minCoeff() < 0) throw InvalidInputError("voter labels must be >= 0");
  lo_ = points.colwise().minCoeff().transpose();
  const Eigen::Vector3d hi = points.colwise().maxCoeff().transpose();
  const Eigen::Vector3d ext = (hi - lo_).cwiseMax(1e-9);
  // About two samples per cell: a query then reads a few dozen samples.
  const double volume = ext.prod();
  cell_ = std::max(std::cbrt(2.0 * volume / double(points.rows())), 1e-6);
  // Thin objects: a cell no smaller than 1/64 of the longest side keeps the grid small.
  cell_ = std::max(cell_, ext.maxCoeff() / 64.0);
  for (int k = 0; k < 3; ++k) dims_[k] = std::max(1, static_cast<int>(std::ceil(ext[k] / cell_)));
  const size_t cells = static_cast<size_t>(dims_[0]) * dims_[1] * dims_[2];
  std::vector<int> cell_of(static_cast<size_t>(points.rows()));
  start_.assign(cells + 1, 0);
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    Eigen::Vector3i c;
    for (int k = 0; k < 3; ++k) {
      c[k] = std::clamp(static_cast<int>((points(i, k) - lo_[k]) / cell_), 0, dims_[k] - 1);
    }
    cell_of[i] = (c[2] * dims_[1] + c[1]) * dims_[0] + c[0];
    ++start_[cell_of[i] + 1];
  }
  for (size_t c = 0; c < cells; ++c) start_[c + 1] += start_[c];
  order_.resize(static_cast<size_t>(points.rows()));
  std::vector<int> fill(start_.begin(), start_.end() - 1);
  for (Eigen::Index i = 0; i < points.rows(); ++i) order_[fill[cell_of[i]]++] = static_cast<int>(i);
}

template <class Keep>
Index PartVoter::nearest_if(const Eigen::Vector3d& p, Keep&& keep, double* d2) const {
  Eigen::Vector3i c;
  for (int k = 0; k < 3; ++k) {
    c[k] = std::clamp(static_cast<int>(std::floor((p[k] - lo_[k]) / cell_)), 0, dims_[k] - 1);
  }
  double best = std::numeric_limits<double>::infinity();
  Index best_i = -1;
  const int max_r = dims_.maxCoeff();
  for (int r = 0; r <= max_r; ++r) {
    // Shell r: cells at Chebyshev index distance exactly r from c. Every cell farther out is at
    // least r·cell away from p (p lies in, or beyond the grid on the far side of, its cell c).
    for (int z = c[2] - r; z <= c[2] + r; ++z) {
      if (z < 0 || z >= dims_[2]) continue;
      for (int y = c[1] - r; y <= c[1] + r; ++y) {
        if (y < 0 || y >= dims_[1]) continue;
        const bool face_zy = std::abs(z - c[2]) == r || std::abs(y - c[1]) == r;
        for (int x = c[0] - r; x <= c[0] + r; x += (face_zy ? 1 : std::max(1, 2 * r))) {
          if (x < 0 || x >= dims_[0]) continue;
          const int cell = (z * dims_[1] + y) * dims_[0] + x;
          for (int j = start_[cell]; j < start_[cell + 1]; ++j) {
            const int i = order_[j];
            if (!keep(i)) continue;
            const double d = (points_.row(i).transpose() - p).squaredNorm();
            // Ties to the smaller sample index: independent of the grid's visiting order.
            if (d < best || (d == best && i < best_i)) {
              best = d;
              best_i = i;
            }
          }
        }
      }
    }
    const double reach = double(r) * cell_;
    if (best_i >= 0 && best <= reach * reach) break;
  }
  *d2 = best;
  return best_i;
}

Index PartVoter::nearest(const Eigen::Vector3d& p) const {
  double d2 = 0.0;
  return nearest_if(p, [](int) { return true; }, &d2);
}

double PartVoter::distance_to_other(const Eigen::Vector3d& p, Index part) const {
  double d2 = 0.0;
  const Index i = nearest_if(p, [&](int j) { return labels_[j] != part; }, &d2);
  return i < 0 ? std::numeric_limits<double>::infinity() : std::sqrt(d2);
}

Index PartVoter::nearest_other(const Eigen::Vector3d& p, Index part) const {
  double d2 = 0.0;
  return nearest_if(p, [&](int j) { return labels_[j] != part; }, &d2);
}

PartVoter::Vote PartVoter::vote(const std::vector<Eigen::Vector3d>& contacts) const {
  Vote v;
  if (contacts.empty()) return v;
  std::map<Index, int> counts;  // ordered: ties go to the smaller label
  for (const Eigen::Vector3d& p : contacts) ++counts[labels_[nearest(p)]];
  int best = 0;
  for (const auto& [label, n] : counts) {
    if (n > best) {
      best = n;
      v.part = label;
    }
  }
  v.share = double(best) / double(contacts.size());
  return v;
}

// ---- Part frame --------------------------------------------------------------------------------

PartFrame part_frame(const Eigen::Ref<const Vertices>& points) {
  if (points.rows() < 3) {
    throw InvalidInputError(cat("a part needs at least 3 vertices for its principal axes, got ",
                                points.rows()));
  }
  if (!points.allFinite()) throw InvalidInputError("part vertices contain a non-finite coordinate");
  PartFrame f;
  f.centroid = points.colwise().mean().transpose();
  const Eigen::MatrixXd X = points.rowwise() - f.centroid.transpose();
  const Eigen::Matrix3d C = X.transpose() * X / double(points.rows());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
  // Eigen sorts eigenvalues increasingly: e1 (largest variance) is the last column.
  f.axes.col(0) = es.eigenvectors().col(2);
  f.axes.col(1) = es.eigenvectors().col(1);
  f.axes.col(2) = f.axes.col(0).cross(f.axes.col(1));
  const Eigen::VectorXd along = X * f.axes.col(0);
  f.half_length = along.cwiseAbs().maxCoeff();
  const Eigen::MatrixXd radial = X - along * f.axes.col(0).transpose();
  f.radius = radial.rowwise().norm().maxCoeff();
  return f;
}

// ---- Supports ----------------------------------------------------------------------------------

double support_margin(const Eigen::Isometry3d& X_OH, const std::vector<hand::OrientedBox>& boxes,
                      const SupportPlane& s, bool wrist) {
  // The support function of a convex shape along n: max n·x over the shape. A box's is its
  // centre's plus Σ h_k |n·a_k|; a sphere's its centre's plus r; a cylinder's (axis a, half
  // length h) its centre's plus h |n·a| + r sqrt(1 - (n·a)^2).
  const Eigen::Vector3d& n = s.normal;
  double top = -std::numeric_limits<double>::infinity();
  for (const hand::OrientedBox& b : boxes) {
    const Eigen::Isometry3d X = X_OH * b.X_HB;
    const Eigen::Vector3d nl = X.linear().transpose() * n;
    top = std::max(top, n.dot(X.translation()) + nl.cwiseAbs().dot(b.half_extents));
  }
  if (wrist) {
    const Eigen::Vector3d z = X_OH.linear().col(2);
    const Eigen::Vector3d w = X_OH.translation() - WRIST_OFFSET * z;  // the wrist centre
    top = std::max(top, n.dot(w) + WRIST_SPHERE_RADIUS);
    const double nz = n.dot(z);
    top = std::max(top, n.dot(w + 0.5 * WRIST_OFFSET * z) + 0.5 * WRIST_OFFSET * std::abs(nz) +
                            WRIST_CYLINDER_RADIUS * std::sqrt(std::max(0.0, 1.0 - nz * nz)));
  }
  return s.offset - top;
}

double support_margin(const Eigen::Isometry3d& X_OH, const hand::Joints& q,
                      const hand::DistalAngles& distal, const std::vector<SupportPlane>& supports,
                      bool approach_only, bool wrist) {
  double m = std::numeric_limits<double>::infinity();
  if (supports.empty()) return m;
  const std::vector<hand::OrientedBox> boxes = hand::collision_boxes(q, distal);
  for (const SupportPlane& s : supports) {
    if (approach_only && !s.approach) continue;
    m = std::min(m, support_margin(X_OH, boxes, s, wrist));
  }
  return m;
}

namespace {

void check_supports(const std::vector<SupportPlane>& supports) {
  for (size_t i = 0; i < supports.size(); ++i) {
    const SupportPlane& s = supports[i];
    if (!s.normal.allFinite() || !std::isfinite(s.offset)) {
      throw InvalidInputError(cat("support ", i, " has a non-finite normal or offset"));
    }
    if (std::abs(s.normal.norm() - 1.0) > 1e-6) {
      throw InvalidInputError(cat("support ", i, ": the normal must be a unit vector, its norm is ",
                                  s.normal.norm()));
    }
  }
}

}  // namespace

// ---- Algorithm 1 -------------------------------------------------------------------------------

PartGraspResult sample_part_grasps(const hand::GraspSimulator& sim, const PartVoter& voter,
                                   Index part, const PartSurface& surface,
                                   const SamplerOptions& o, std::uint64_t seed) {
  if (o.per_part < 1 || o.max_trials < 1) {
    throw InvalidInputError(cat("per_part and max_trials must be positive, got ", o.per_part,
                                " and ", o.max_trials));
  }
  const double probs[] = {o.surface_probability, o.t_preshape_probability,
                          o.end_approach_probability, o.zero_offset_probability};
  for (const double p : probs) {
    if (!(p >= 0.0 && p <= 1.0)) throw InvalidInputError(cat("probabilities must be in [0, 1], got ", p));
  }
  if (!(o.local_radius > 0 && o.axis_fraction >= 0 && o.tilt_deg >= 0 && o.roll_deg >= 0 &&
        o.max_spread >= 0 && o.max_spread <= hand::SPREAD_MAX && o.min_pre_proximal >= 0 &&
        o.max_pre_proximal >= o.min_pre_proximal && o.max_pre_proximal <= hand::PROXIMAL_MAX &&
        o.pre_jitter >= 0 && o.max_offset >= 0 && o.clearance >= 0)) {
    throw InvalidInputError("sampler options out of range (see SamplerOptions)");
  }
  if (surface.sample_points.rows() != surface.sample_normals.rows()) {
    throw InvalidInputError("part sample points and normals differ in length");
  }
  if (surface.sample_points.rows() == 0 && o.surface_probability > 0.0) {
    throw InvalidInputError(cat("part ", part, " has no surface samples (an empty or tiny part)"));
  }
  if (!surface.sample_points.allFinite() || !surface.sample_normals.allFinite()) {
    throw InvalidInputError("part samples contain a non-finite value");
  }
  check_supports(o.supports);
  if (!(o.junction_radius >= 0.0 && std::isfinite(o.junction_radius))) {
    throw InvalidInputError(cat("junction_radius must be finite and >= 0, got ", o.junction_radius));
  }
  if (!(o.junction_reach >= 0.0 && std::isfinite(o.junction_reach))) {
    throw InvalidInputError(cat("junction_reach must be finite and >= 0, got ", o.junction_reach));
  }
  if (!(o.support_tilt_deg >= 0.0 && o.support_tilt_deg <= 90.0) || o.max_draws < 0) {
    throw InvalidInputError(cat("support_tilt_deg must be in [0, 90] and max_draws >= 0, got ",
                                o.support_tilt_deg, " and ", o.max_draws));
  }
  const bool supported = !o.supports.empty();
  const long max_draws = o.max_draws > 0 ? o.max_draws : 20L * o.max_trials;
  // The first approach support sets the direction the approach is turned away from.
  const SupportPlane* lift = nullptr;
  for (const SupportPlane& sp : o.supports) {
    if (sp.approach) {
      lift = &sp;
      break;
    }
  }
  // The approach supports are walls of the closing simulation: the approach and the fingers
  // stop at them as at the table a real hand closes over. Shifted in by kWallSlack: a finger's
  // bisection ends on its first touching angle, up to angle_tolerance past the wall (0.3 mm at
  // the fingertip for 0.1°), and the kept closed hand must still clear the support itself.
  constexpr double kWallSlack = 0.0005;
  std::vector<hand::HalfSpace> walls;
  for (const SupportPlane& sp : o.supports) {
    if (sp.approach) walls.push_back({sp.normal, sp.offset - kWallSlack});
  }
  // The open hand (and wrist) at the start pose against the approach supports: exact, the start
  // is the pregrasp. The palm (and wrist) against every support: the palm does not move while
  // the fingers close, so where it crosses a support at the grasp no closing helps.
  auto start_clears = [&](const Eigen::Isometry3d& X, const std::vector<hand::OrientedBox>& open) {
    for (const SupportPlane& sp : o.supports) {
      if (sp.approach && support_margin(X, open, sp, o.support_wrist) < 0.0) return false;
    }
    return true;
  };
  auto palm_clears = [&](const Eigen::Isometry3d& X, const std::vector<hand::OrientedBox>& open) {
    const std::vector<hand::OrientedBox> palm(open.begin(), open.begin() + 1);
    for (const SupportPlane& sp : o.supports) {
      if (support_margin(X, palm, sp, o.support_wrist) < 0.0) return false;
    }
    return true;
  };
  const PartFrame f = part_frame(surface.vertices);
  const Eigen::Vector3d c = f.centroid, e1 = f.axes.col(0), e2 = f.axes.col(1), e3 = f.axes.col(2);
  const double half = f.half_length, radial = f.radius;
  const grasp::QualityOptions& qo = sim.quality_options();

  PartGraspResult out;
  PartGraspStats& st = out.stats;
  const auto t_start = std::chrono::steady_clock::now();
  Rng rng(seed);
  const Eigen::Index n_samples = surface.sample_points.rows();
  const double local_r2 = o.local_radius * o.local_radius;
  // The surface mode's draw weighted away from the part's junctions (SamplerOptions::
  // junction_radius): a sample's weight is min(1, d / junction_radius), d its distance to the
  // nearest eq. (1)-(2) sample of another part; `cum` holds the running sums (empty: the
  // uniform draw, exactly as before). A short part under a bigger one (SHREC'07 table 143: legs
  // of 36 mm under the top, the palm 89 mm across) had most trials start in collision or close
  // on another part (free, seed 0: 7723 and 6458 of 16805 trials). Not with
  // supports: there the part also meets the support, and neither weighting measured (with or
  // without the distance to the support) kept every model's floor coverage (see the Python
  // option's docstring).
  //
  // With junction_reach the weight is also anisotropic (a departure from Algorithm 1, whose
  // draw is uniform, like the junction weight itself; SamplerOptions::junction_reach): a
  // neighbour that lies ahead of the palm as it comes in along -n is where the approach ends and
  // the fingers close, and its contacts outvote a small part; one beside or behind the target
  // is passed by the fingers. SHREC'07 teacup 23 (free, seed 0; the handle sticks out 15 mm
  // from a body 68 mm across, the palm 89 mm): of the 2903 trials whose target had n·g < 0 (the
  // body ahead) none kept a grasp, the 1098 with n·g > 0 (the sides of the handle's bar, the
  // hand beside the body, F1 and F2 closing across the bar in the handle's plane) kept all 19.
  // The 1075 on the bar's outer face (n·g ~ -0.9), the side "away from the body", closed the
  // fingers around the bar onto the body every time: the body is ahead of the hand there. The
  // factor only reweights targets: a kept grasp is still a force-closure grasp voted for the
  // part (eq. 1-2).
  std::vector<double> cum;
  if ((o.junction_radius > 0.0 || o.junction_reach > 0.0) && n_samples > 0 &&
      o.supports.empty()) {
    cum.resize(static_cast<size_t>(n_samples));
    double total = 0.0;
    for (Eigen::Index i = 0; i < n_samples; ++i) {
      const Eigen::Vector3d p = surface.sample_points.row(i).transpose();
      const Index j = voter.nearest_other(p, part);
      double w = 1.0;
      if (j >= 0) {
        const Eigen::Vector3d v = voter.points().row(j).transpose() - p;
        const double d = v.norm();
        if (o.junction_radius > 0.0) w = std::min(1.0, d / o.junction_radius);
        if (d < o.junction_reach && d > 0.0) {
          const Eigen::Vector3d n = surface.sample_normals.row(i).transpose().normalized();
          const double ahead = 0.5 * (1.0 - n.dot(v / d));
          w *= 1.0 - ahead * (1.0 - d / o.junction_reach);
        }
      }
      total += w;
      cum[static_cast<size_t>(i)] = total;
    }
    if (!(total > 0.0)) cum.clear();
  }
  std::vector<Eigen::Vector3d> pts;
  // The early end of a closing whose eq. (1)-(2) vote is already lost (SamplerOptions::
  // vote_stop): the contacts so far are final (hand::ContactStop), each link still to close
  // adds at most max_contacts_per_link votes, and PartVoter::vote gives ties to the smaller
  // label. So the part has lost when another label o has n_o > n_part + room, or n_o = n_part +
  // room with o < part. On SHREC'07 teacup 23 (handle under a palm-sized body) 31% of the trials
  // that close on the body are decided once two fingers have closed; on table 142's legs only
  // 3% (there the fingers mostly touch the top alone, which the third finger could still
  // outvote).
  std::map<Index, int> stop_counts;
  size_t stop_seen = 0;
  const int per_link = sim.options().max_contacts_per_link;
  const hand::ContactStop vote_lost = [&](const std::vector<hand::ContactPoint>& cs, int left) {
    for (; stop_seen < cs.size(); ++stop_seen) {
      ++stop_counts[voter.labels()[voter.nearest(cs[stop_seen].point)]];
    }
    const auto it = stop_counts.find(part);
    const int mine = it == stop_counts.end() ? 0 : it->second;
    const int room = left * per_link;
    for (const auto& [label, n] : stop_counts) {
      if (label != part && (n > mine + room || (n == mine + room && label < part))) return true;
    }
    return false;
  };
  const hand::ContactStop no_stop;
  const hand::ContactStop& stop_rule = o.vote_stop ? vote_lost : no_stop;
  // The trial budget counts trials whose open hand starts free (approached and closed): a start
  // in collision is found by one collision test before any motion, like the support pre-check
  // of a draw, and costs as little. Between a horse's legs and under its body most draws start
  // in collision (experiment 2: 60% of leg trials); counting them spent the budget of the front
  // legs before 20 grasps. max_draws still bounds every draw.
  while (static_cast<int>(out.kept.size()) < o.per_part &&
         st.trials - st.start_in_collision < o.max_trials && st.draws < max_draws) {
    ++st.draws;
    const auto t_draw = std::chrono::steady_clock::now();
    // -- 1. start point and approach direction u (pointing from the part toward the hand) --
    const bool surface_mode = rng.bernoulli(o.surface_probability);
    Eigen::Vector3d target, u, across;
    double lead;  // extent of the part ahead of the target, along u
    double travel_extra;
    if (surface_mode) {
      ++st.surface_trials;
      Eigen::Index s;
      if (cum.empty()) {
        s = static_cast<Eigen::Index>(rng.below(static_cast<std::uint64_t>(n_samples)));
      } else {
        // The first sample whose running sum exceeds x: weight w_i's share of [0, total).
        const double x = rng.uniform() * cum.back();
        s = std::min<Eigen::Index>(n_samples - 1,
                                   std::upper_bound(cum.begin(), cum.end(), x) - cum.begin());
      }
      target = surface.sample_points.row(s).transpose();
      Eigen::Vector3d n = surface.sample_normals.row(s).transpose();
      n.normalize();
      const Eigen::Vector3d t1 = any_perpendicular(n), t2 = n.cross(t1);
      const double tilt = o.tilt_deg * kDeg;
      u = (n + tilt * rng.normal() * t1 + tilt * rng.normal() * t2).normalized();
      if (lift != nullptr) u = turned_away(u, lift->normal, o.support_tilt_deg * kDeg * rng.uniform());
      // Local PCA: the thinnest direction across u of the part near the target.
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
      int k = 0;
      for (Eigen::Index i = 0; i < n_samples; ++i) {
        const Eigen::Vector3d d = surface.sample_points.row(i).transpose() - target;
        if (d.squaredNorm() > local_r2) continue;
        mean += d;
        M += d * d.transpose();
        ++k;
      }
      const Eigen::Vector3d a = any_perpendicular(u), b = u.cross(a);
      across = a;
      if (k >= 3) {
        mean /= k;
        const Eigen::Matrix3d C = M / k - mean * mean.transpose();
        // The 2x2 covariance in the plane across u; its smaller eigenvector is the direction
        // the opposing fingers should close along.
        const double caa = a.dot(C * a), cbb = b.dot(C * b), cab = a.dot(C * b);
        const double phi = 0.5 * std::atan2(2.0 * cab, caa - cbb);  // major axis angle
        across = -std::sin(phi) * a + std::cos(phi) * b;            // minor axis
      }
      lead = 0.0;
      travel_extra = 2.0 * radial + 0.01;
    } else {
      const double t = rng.uniform(-o.axis_fraction, o.axis_fraction) * half;
      const double beta = rng.uniform(0.0, 2.0 * kPi);
      const double tilt = o.tilt_deg * kDeg * rng.normal();
      u = std::cos(tilt) * (std::cos(beta) * e2 + std::sin(beta) * e3) + std::sin(tilt) * e1;
      target = c + t * e1;
      lead = radial;
      // Some trials come in along the axis, onto the part's end (a leg's foot, a handle's tip).
      if (rng.bernoulli(o.end_approach_probability)) {
        const double sign = rng.bernoulli(0.5) ? 1.0 : -1.0;
        const double s = o.tilt_deg * kDeg;
        u = sign * e1 + s * Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal());
        lead = half - sign * t;
      }
      u.normalize();
      if (lift != nullptr) u = turned_away(u, lift->normal, o.support_tilt_deg * kDeg * rng.uniform());
      across = e1.cross(u);
      if (across.norm() < 1e-6) across = e2;
      across.normalize();
      travel_extra = radial + 0.01;
    }
    // -- 2. pregrasp: preshape, roll, finger angles, palm offset --
    const bool tee = rng.bernoulli(o.t_preshape_probability);
    const double spread =
        tee ? std::clamp(kPi / 2 + 10.0 * kDeg * rng.normal(), 0.0, hand::SPREAD_MAX)
            : rng.uniform(0.0, o.max_spread);
    // Roll 0 puts x_H (F3 against F1/F2) along `across`; the T preshape closes F1 against F2
    // along y_H, so it is turned by π/2. Either may be turned by π.
    const double flip = double(rng.below(2));
    const double roll_jitter = o.roll_deg * kDeg * rng.normal();
    double roll = kPi * flip + (tee ? kPi / 2 : 0.0) + roll_jitter;
    const double pre = rng.uniform(o.min_pre_proximal, o.max_pre_proximal);
    hand::Joints q;
    q[0] = spread;
    for (int k = 0; k < 3; ++k) {
      q[1 + k] = std::clamp(pre + rng.uniform(-o.pre_jitter, o.pre_jitter), 0.0, hand::PROXIMAL_MAX);
    }
    const double offset = rng.bernoulli(o.zero_offset_probability) ? 0.0 : rng.uniform(0.0, o.max_offset);
    // -- 3. start pose, approach, close --
    const double reach = hand_reach(q);
    const double start = lead + reach + o.clearance;
    // The drawn roll first, then turned by π, then the two quarter turns (the fingers closing
    // along the part's other direction: a body's length instead of its height keeps F1 and F2
    // off the floor); no new random draws. With supports, only the rolls whose open hand clears
    // them at the start (exactly the pregrasp) and whose palm clears them at the predicted grasp
    // pose; nothing is simulated for a draw none clears.
    std::vector<std::pair<double, Eigen::Isometry3d>> rolls;
    const std::vector<hand::OrientedBox> open =
        supported ? hand::collision_boxes(q) : std::vector<hand::OrientedBox>{};
    for (int k = 0; k < 4; ++k) {
      const double rk = roll + (k < 2 ? kPi * k : kPi * (k - 2) + kPi / 2);
      Eigen::Isometry3d Xs = Eigen::Isometry3d::Identity();
      Xs.linear() = hand_frame(-u, across, rk);
      Xs.translation() = target + start * u;
      if (supported) {
        if (!start_clears(Xs, open)) continue;
        if (o.support_predict) {
          // The predicted grasp pose: the hand's highest point at the target, where the
          // approach ends at the earliest (it may go on past a thin part until the palm touches).
          Eigen::Isometry3d Xg = Xs;
          Xg.translation() = target + reach * u;
          if (!palm_clears(Xg, open)) continue;
        }
      }
      rolls.emplace_back(rk, Xs);
    }
    if (rolls.empty()) {
      ++st.rejected_support_draw;
      continue;
    }
    ++st.trials;
    // The palm reaches the target after start - PALM_Z; beyond the part's far side it has missed.
    const double max_travel = std::max(1e-3, start - hand::PALM_Z + travel_extra);
    auto t0 = std::chrono::steady_clock::now();
    // One trial, rolls tried in order until the open hand starts free of the object: between a
    // horse's legs and under its body the drawn roll's open fingers often start inside a
    // neighbouring part, where a turned hand fits (experiment 2: most leg trials started in
    // collision). A start in collision is found before any closing, so this costs little; the
    // trial is the first roll that starts free, judged by every check as before.
    hand::ClosingResult r;
    Eigen::Isometry3d X = rolls.front().second;
    for (const auto& [rk, Xs] : rolls) {
      stop_counts.clear();
      stop_seen = 0;
      r = sim.simulate(Xs, q, offset, max_travel, walls, stop_rule);
      roll = rk;
      X = Xs;
      if (r.status != hand::ClosingStatus::StartInCollision) break;
    }
    st.seconds_closing += seconds_since(t0);
    if (r.status == hand::ClosingStatus::StartInCollision) {
      ++st.start_in_collision;
      st.seconds_start_in_collision += seconds_since(t_draw);
      continue;
    }
    if (r.status == hand::ClosingStatus::Stopped) {
      // Closed on another part (the vote was lost before the last finger closed).
      ++st.closed_off_part;
      ++st.stopped_off_part;
      st.seconds_off_part += seconds_since(t_draw);
      continue;
    }
    if (r.status != hand::ClosingStatus::Closed) {
      ++st.no_contact;
      st.seconds_no_contact += seconds_since(t_draw);
      continue;
    }
    // -- 4. supports (exact, on the hand that closed), vote, then quality --
    if (supported) {
      const hand::DistalAngles d_pre = hand::coupled_distal(r.joints_pre);
      const bool closed_ok =
          support_margin(r.X_OH, r.joints, r.distal, o.supports, false, o.support_wrist) >= 0.0;
      // The open hand at the start pose X passed start_clears() before simulating (the same
      // boxes: joints_pre is the preshape q); only its pose at the grasp is new.
      const bool open_ok =
          support_margin(r.X_OH, r.joints_pre, d_pre, o.supports, true, o.support_wrist) >= 0.0;
      if (!closed_ok || !open_ok) {
        ++st.rejected_support;
        if (!closed_ok) ++st.rejected_support_closed;
        st.seconds_off_part += seconds_since(t_draw);
        continue;
      }
    }
    t0 = std::chrono::steady_clock::now();
    PartVoter::Vote v;
    if (o.vote_stop) {
      // The stop rule has counted the votes of all but the last finger's contacts: the rest,
      // then PartVoter::vote's decision on the counts (the smaller label wins a tie).
      for (; stop_seen < r.contacts.size(); ++stop_seen) {
        ++stop_counts[voter.labels()[voter.nearest(r.contacts[stop_seen].point)]];
      }
      int best = 0;
      for (const auto& [label, n] : stop_counts) {
        if (n > best) {
          best = n;
          v.part = label;
        }
      }
      v.share = double(best) / double(r.contacts.size());
    } else {
      pts.clear();
      for (const auto& ct : r.contacts) pts.push_back(ct.point);
      v = voter.vote(pts);
    }
    st.seconds_vote += seconds_since(t0);
    if (v.part != part) {
      ++st.closed_off_part;
      st.seconds_off_part += seconds_since(t_draw);
      continue;
    }
    t0 = std::chrono::steady_clock::now();
    Vertices P(static_cast<Eigen::Index>(r.contacts.size()), 3), N(P.rows(), 3);
    for (size_t i = 0; i < r.contacts.size(); ++i) {
      P.row(static_cast<Eigen::Index>(i)) = r.contacts[i].point.transpose();
      N.row(static_cast<Eigen::Index>(i)) = r.contacts[i].normal.transpose();
    }
    r.quality = grasp::evaluate_contacts(P, N, qo);
    const double q_seconds = seconds_since(t0);
    st.seconds_quality += q_seconds;
    if (!r.quality.force_closure) {
      if (r.quality.stage == 1) ++st.rejected_rank;
      else if (r.quality.stage == 2) ++st.rejected_projection;
      else ++st.rejected_hull;
      st.seconds_rejected += seconds_since(t_draw);
      continue;
    }
    st.seconds_kept += seconds_since(t_draw);
    st.seconds_kept_quality += q_seconds;
    ++st.force_closure;
    if (surface_mode) ++st.surface_force_closure;
    out.kept.push_back({std::move(r), roll, offset, v.share, surface_mode});
  }
  st.seconds = seconds_since(t_start);
  return out;
}

}  // namespace partgrasp::graspmap
