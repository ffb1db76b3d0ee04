// SPDX-License-Identifier: BSD-3-Clause
#include "partgrasp/hand/closing.hpp"

#include <btBulletCollisionCommon.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <unordered_map>

#include "partgrasp/common/errors.hpp"

namespace partgrasp::hand {

using detail::cat;

namespace {

// Bullet's default convex margin (4 cm) is larger than the finger links themselves; a box keeps
// its outer size when its margin is set, and 0.2 mm keeps the rounded corners (the margin
// radius) far below the contact tolerances while GJK still gets a non-degenerate shape.
constexpr btScalar kBoxMargin = btScalar(0.0002);

btTransform to_bt(const Eigen::Isometry3d& X) {
  const Eigen::Matrix3d& R = X.linear();
  btMatrix3x3 basis(btScalar(R(0, 0)), btScalar(R(0, 1)), btScalar(R(0, 2)),
                    btScalar(R(1, 0)), btScalar(R(1, 1)), btScalar(R(1, 2)),
                    btScalar(R(2, 0)), btScalar(R(2, 1)), btScalar(R(2, 2)));
  const Eigen::Vector3d& t = X.translation();
  return btTransform(basis, btVector3(btScalar(t.x()), btScalar(t.y()), btScalar(t.z())));
}

Eigen::Vector3d to_eigen(const btVector3& v) { return {v.x(), v.y(), v.z()}; }

// Collects contact points between one link and the mesh (either order of the pair).
struct Collector : btCollisionWorld::ContactResultCallback {
  const btCollisionObject* mesh = nullptr;
  bool any = false;
  bool record = false;
  std::vector<std::pair<Eigen::Vector3d, std::pair<int, double>>> points;  // p_O, (face, dist)

  btScalar addSingleResult(btManifoldPoint& cp, const btCollisionObjectWrapper* w0, int, int index0,
                           const btCollisionObjectWrapper* w1, int, int index1) override {
    if (cp.getDistance() > m_closestDistanceThreshold) return 0;
    any = true;
    if (record) {
      const bool mesh_is_0 = w0->getCollisionObject() == mesh;
      const int face = mesh_is_0 ? index0 : index1;
      // The point on the mesh: Bullet's B is the second object of contactPairTest (the mesh).
      const btVector3 p = mesh_is_0 ? cp.getPositionWorldOnA() : cp.getPositionWorldOnB();
      points.push_back({to_eigen(p), {face, double(cp.getDistance())}});
    }
    (void)w1;
    return 0;
  }
};

// Closest hit along a ray, keeping the triangle index Bullet passes in the local shape info.
struct RayHit : btCollisionWorld::ClosestRayResultCallback {
  int face = -1;
  RayHit(const btVector3& from, const btVector3& to) : ClosestRayResultCallback(from, to) {}
  btScalar addSingleResult(btCollisionWorld::LocalRayResult& r, bool normal_in_world) override {
    // Bullet calls this only for hits nearer than the current closest, so the last call wins.
    if (r.m_localShapeInfo != nullptr) face = r.m_localShapeInfo->m_triangleIndex;
    return ClosestRayResultCallback::addSingleResult(r, normal_in_world);
  }
};

// Closest point of triangle abc to p (Ericson, Real-Time Collision Detection §5.1.5).
Eigen::Vector3d closest_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                    const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  }
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

// Separating-axis test of a box (centre c, axes R columns, half extents h) against triangle
// abc (T. Akenine-Möller, "Fast 3D Triangle-Box Overlap Testing", JGT 2001): 3 box axes,
// the triangle normal and the 9 edge cross products. Touching counts as overlapping.
bool box_triangle_overlap(const Eigen::Vector3d& c, const Eigen::Matrix3d& R,
                          const Eigen::Vector3d& h, const Eigen::Vector3d& a0,
                          const Eigen::Vector3d& b0, const Eigen::Vector3d& c0) {
  const Eigen::Vector3d v0 = R.transpose() * (a0 - c), v1 = R.transpose() * (b0 - c),
                        v2 = R.transpose() * (c0 - c);
  for (int k = 0; k < 3; ++k) {
    const double lo = std::min({v0[k], v1[k], v2[k]}), hi = std::max({v0[k], v1[k], v2[k]});
    if (lo > h[k] || hi < -h[k]) return false;
  }
  const Eigen::Vector3d e[3] = {v1 - v0, v2 - v1, v0 - v2};
  const Eigen::Vector3d n = e[0].cross(e[1]);
  if (std::abs(n.dot(v0)) > h.dot(n.cwiseAbs())) return false;
  for (int i = 0; i < 3; ++i) {
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d axis = Eigen::Vector3d::Unit(k).cross(e[i]);
      if (axis.squaredNorm() < 1e-30) continue;  // edge parallel to a box axis: covered above
      const double p0 = axis.dot(v0), p1 = axis.dot(v1), p2 = axis.dot(v2);
      const double r = h.dot(axis.cwiseAbs());
      if (std::min({p0, p1, p2}) > r || std::max({p0, p1, p2}) < -r) return false;
    }
  }
  return true;
}

// Gathers the BVH's triangles overlapping an AABB and tests each against one oriented box,
// stopping the (cheap) tests at the first overlap; the BVH descent itself cannot be cut short.
struct BoxOverlap : btTriangleCallback {
  const Vertices* V = nullptr;
  const Faces* F = nullptr;
  Eigen::Vector3d c;
  Eigen::Matrix3d R;
  Eigen::Vector3d h;
  bool hit = false;
  bool collect = false;  // gather every overlapping triangle instead of stopping at the first
  std::vector<int> triangles;
  void processTriangle(btVector3*, int, int triangle) override {
    if (hit && !collect) return;
    const Vertices& v = *V;
    const Faces& f = *F;
    const bool overlap = box_triangle_overlap(c, R, h, v.row(f(triangle, 0)).transpose(),
                                              v.row(f(triangle, 1)).transpose(),
                                              v.row(f(triangle, 2)).transpose());
    hit = hit || overlap;
    if (overlap && collect) triangles.push_back(triangle);
  }
};

// A bounding-volume tree (axis-aligned boxes, median splits, leaves of up to 4 triangles) over
// the object in double precision, for the boolean query of the stepping loops. Bullet's BVH is
// queried with an axis-aligned box and so reports every triangle under the AABB of a link's
// oriented box; a finger link at 45° covers several times its own volume that way, and on a
// finely meshed cup all of those triangles went through the separating-axis test (measured: 70 µs
// per closing query). Here each node's box is also tested against the link box's own three
// axes, so whole subtrees outside the oriented box are skipped; leaves keep the exact SAT test.
// Bullet's BVH still serves contact collection and the baseline's rays.
class ObbQueryTree {
 public:
  void build(const Vertices& V, const Faces& F) {
    const Eigen::Index m = F.rows();
    tri_.resize(static_cast<size_t>(m));
    lo_.resize(static_cast<size_t>(m));
    hi_.resize(static_cast<size_t>(m));
    centre_.resize(static_cast<size_t>(m));
    for (Eigen::Index f = 0; f < m; ++f) {
      const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
      lo_[f] = a.cwiseMin(b).cwiseMin(c);
      hi_[f] = a.cwiseMax(b).cwiseMax(c);
      centre_[f] = (a + b + c) / 3.0;
      tri_[f] = static_cast<int>(f);
    }
    nodes_.clear();
    nodes_.reserve(static_cast<size_t>(2 * m / 2 + 2));
    make(0, static_cast<int>(m));
    // The triangles' corners copied in leaf order: a leaf's tests read contiguous memory
    // instead of gathering through the face and vertex arrays (the same values).
    corner_.resize(3 * static_cast<size_t>(m));
    for (Eigen::Index i = 0; i < m; ++i) {
      const int f = tri_[static_cast<size_t>(i)];
      for (int k = 0; k < 3; ++k) {
        corner_[3 * static_cast<size_t>(i) + k] = V.row(F(f, k)).transpose();
      }
    }
  }

  // Whether the box (centre c, axes R columns, half extents h) overlaps any triangle.
  bool any_overlap(const Eigen::Vector3d& c, const Eigen::Matrix3d& R,
                   const Eigen::Vector3d& h) const {
    return visit_overlaps(c, R, h, [](int) { return true; });
  }

  // Calls on_triangle(triangle, corners) for every triangle in the leaves the box (centre c,
  // axes R columns, half extents h) is not culled from, without the exact test: a caller whose
  // own test implies overlap (contacts(): a point of the triangle within the box) skips the
  // separating-axis test, the most expensive step for a triangle that does overlap (all 13
  // axes). The corners are the triangle's vertices in its face order.
  template <class OnTriangle>
  void visit_candidates(const Eigen::Vector3d& c, const Eigen::Matrix3d& R,
                        const Eigen::Vector3d& h, OnTriangle&& on_triangle) const {
    visit_leaves(c, R, h, [&](int begin, int end) {
      for (int i = begin; i < end; ++i) {
        on_triangle(tri_[static_cast<size_t>(i)], &corner_[3 * static_cast<size_t>(i)]);
      }
      return false;
    });
  }

 private:
  // Calls on_leaf(first, end) for the leaf ranges [first, end) of tri_/corner_ whose node
  // boxes the box (centre c, axes R columns, half extents h) may overlap, in the tree's
  // depth-first order, until it returns true; returns whether it did. The culling of every
  // query, so no query can drift from another's.
  template <class OnLeaf>
  bool visit_leaves(const Eigen::Vector3d& c, const Eigen::Matrix3d& R, const Eigen::Vector3d& h,
                    OnLeaf&& on_leaf) const {
    if (nodes_.empty()) return false;
    const Eigen::Matrix3d A = R.cwiseAbs();
    const Eigen::Vector3d ext = A * h;  // the box's AABB half extents
    int stack[128];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const Node& n = nodes_[static_cast<size_t>(stack[--top])];
      const Eigen::Vector3d d = n.centre - c;
      // World axes (the AABB test), then the box's own axes.
      if ((d.cwiseAbs() - ext - n.half).maxCoeff() > 0.0) continue;
      const Eigen::Vector3d dl = (R.transpose() * d).cwiseAbs();
      if ((dl - h - A.transpose() * n.half).maxCoeff() > 0.0) continue;
      if (n.left < 0) {
        if (on_leaf(n.begin, n.end)) return true;
        continue;
      }
      // Depth is about log2(m / 4) + 1: 128 levels cannot be reached by any index range.
      if (top + 2 > 128) throw std::logic_error("ObbQueryTree deeper than its stack");
      stack[top++] = n.left;
      stack[top++] = n.right;
    }
    return false;
  }

  // Calls on_hit(triangle) for every triangle the box overlaps (exact separating-axis test), in
  // the tree's depth-first order, until it returns true; returns whether it did.
  template <class OnHit>
  bool visit_overlaps(const Eigen::Vector3d& c, const Eigen::Matrix3d& R,
                      const Eigen::Vector3d& h, OnHit&& on_hit) const {
    return visit_leaves(c, R, h, [&](int begin, int end) {
      for (int i = begin; i < end; ++i) {
        const Eigen::Vector3d* t = &corner_[3 * static_cast<size_t>(i)];
        if (box_triangle_overlap(c, R, h, t[0], t[1], t[2]) && on_hit(tri_[static_cast<size_t>(i)])) {
          return true;
        }
      }
      return false;
    });
  }

  // A node's box as centre and half extents, the form both queries test (computed once here
  // by the same expressions the queries used per visit, so the same values).
  struct Node {
    Eigen::Vector3d centre = Eigen::Vector3d::Zero(), half = Eigen::Vector3d::Zero();
    int left = -1, right = -1, begin = 0, end = 0;
  };

  int make(int begin, int end) {
    const int id = static_cast<int>(nodes_.size());
    nodes_.push_back({});
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector3d hi = -lo, clo = lo, chi = -lo;
    for (int i = begin; i < end; ++i) {
      const int f = tri_[static_cast<size_t>(i)];
      lo = lo.cwiseMin(lo_[f]);
      hi = hi.cwiseMax(hi_[f]);
      clo = clo.cwiseMin(centre_[f]);
      chi = chi.cwiseMax(centre_[f]);
    }
    nodes_[id].centre = 0.5 * (lo + hi);
    nodes_[id].half = 0.5 * (hi - lo);
    nodes_[id].begin = begin;
    nodes_[id].end = end;
    if (end - begin <= 4) return id;
    int axis = 0;
    (chi - clo).maxCoeff(&axis);
    const int mid = (begin + end) / 2;
    std::nth_element(tri_.begin() + begin, tri_.begin() + mid, tri_.begin() + end,
                     [&](int a, int b) {
                       return centre_[a][axis] < centre_[b][axis] ||
                              (centre_[a][axis] == centre_[b][axis] && a < b);
                     });
    const int l = make(begin, mid);
    const int r = make(mid, end);
    nodes_[id].left = l;
    nodes_[id].right = r;
    return id;
  }

  std::vector<Node> nodes_;
  std::vector<int> tri_;
  std::vector<Eigen::Vector3d> corner_;  // 3 per triangle, in tri_'s (leaf) order
  std::vector<Eigen::Vector3d> lo_, hi_, centre_;
};

}  // namespace

struct GraspSimulator::Impl {
  Vertices V;  // double-precision copy for exact contact points
  Faces F;
  std::vector<btScalar> verts;
  std::vector<int> idx;
  std::vector<Eigen::Vector3d> face_normals;
  std::unique_ptr<btTriangleIndexVertexArray> mesh_iface;
  std::unique_ptr<btBvhTriangleMeshShape> mesh_shape;
  btCollisionObject mesh_object;
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btCollisionWorld world{&dispatcher, &broadphase, &config};
  std::array<std::unique_ptr<btBoxShape>, N_LINKS> boxes;
  std::array<btCollisionObject, N_LINKS> links;
  ObbQueryTree tree;
  // Position of every triangle in the order Bullet's BVH reports it (its leaf order: the
  // stackless quantized walk visits the node array front to back and only skips subtrees, so
  // the triangles of any query come in this order). Empty when that order could not be read,
  // and then contacts() collects through Bullet as before.
  std::vector<int> bullet_rank;
  mutable int queries = 0;
  // Half-spaces of the current simulate()/close() call (none outside one).
  const std::vector<HalfSpace>* walls = nullptr;
  // Stop rule of the current simulate() call (none outside one).
  const ContactStop* stop = nullptr;

  // Whether a link box at X_OH crosses or touches one of the walls: the box's support function
  // along the wall normal (centre plus Σ h_k |n·a_k|) against the offset.
  bool wall_hit(const OrientedBox& box, const Eigen::Isometry3d& X_OH) const {
    if (walls == nullptr) return false;
    const Eigen::Isometry3d X = X_OH * box.X_HB;
    for (const HalfSpace& w : *walls) {
      const Eigen::Vector3d nl = X.linear().transpose() * w.normal;
      if (w.normal.dot(X.translation()) + nl.cwiseAbs().dot(box.half_extents) >= w.offset) {
        return true;
      }
    }
    return false;
  }

  // Poses link `l` (box in H) at X_OH and tests it against the mesh.
  bool test(Link l, const Eigen::Isometry3d& X_OH, const Eigen::Isometry3d& X_HB, double threshold,
            Collector* out) {
    btCollisionObject& obj = links[static_cast<int>(l)];
    obj.setWorldTransform(to_bt(X_OH * X_HB));
    Collector local;
    Collector& c = out != nullptr ? *out : local;
    c.mesh = &mesh_object;
    c.m_closestDistanceThreshold = btScalar(threshold);
    ++queries;
    world.contactPairTest(&obj, &mesh_object, c);
    return c.any;
  }

  // Boolean query of the stepping loops: the OBB tree (or, as the reference path, Bullet's BVH)
  // finds the candidate triangles, an exact separating-axis test decides. Bullet's own
  // box–triangle GJK/EPA for every candidate costs ~0.5 ms per query on a 9K-face object near
  // contact; the SAT test costs tens of nanoseconds per candidate.
  bool bullet_candidates = false;
  bool link_hits(Link l, const Eigen::Isometry3d& X_OH, const Joints& q, const DistalAngles& d) {
    // The link's box once for the wall and the tree (its kinematics are a few sin/cos and
    // matrix products; the stepping loops ask hundreds of queries per trial).
    return box_hits(link_box(l, q, d), X_OH, q, d);
  }

  // link_hits() for a box already computed as link_box(box.link, q, d): the same answer.
  bool box_hits(const OrientedBox& box, const Eigen::Isometry3d& X_OH, const Joints& q,
                const DistalAngles& d) {
    if (walls != nullptr && wall_hit(box, X_OH)) return true;
    if (bullet_candidates) {
      BoxOverlap cb;
      return overlap(box.link, X_OH, q, d, 0.0, cb);
    }
    const Eigen::Isometry3d X = X_OH * box.X_HB;
    ++queries;
    return tree.any_overlap(X.translation(), X.linear(), box.half_extents);
  }

  bool overlap(Link l, const Eigen::Isometry3d& X_OH, const Joints& q, const DistalAngles& d,
               double inflate, BoxOverlap& cb) {
    const OrientedBox box = link_box(l, q, d);
    const Eigen::Isometry3d X = X_OH * box.X_HB;
    cb.V = &V;
    cb.F = &F;
    cb.c = X.translation();
    cb.R = X.linear();
    cb.h = box.half_extents + Eigen::Vector3d::Constant(inflate);
    const Eigen::Vector3d ext = cb.R.cwiseAbs() * cb.h;
    const Eigen::Vector3d lo = cb.c - ext, hi = cb.c + ext;
    ++queries;
    mesh_shape->processAllTriangles(&cb, btVector3(btScalar(lo.x()), btScalar(lo.y()), btScalar(lo.z())),
                                    btVector3(btScalar(hi.x()), btScalar(hi.y()), btScalar(hi.z())));
    return cb.hit;
  }

  bool hand_hits(const Eigen::Isometry3d& X_OH, const Joints& q, const DistalAngles& d) {
    for (int i = 0; i < N_LINKS; ++i) {
      if (link_hits(static_cast<Link>(i), X_OH, q, d)) return true;
    }
    return false;
  }

  // Whether box `b` (in H, the hand at X_OH) swept along the unit direction `dir` (in O) over
  // `length` may touch a wall or the object: the box grown to the box that holds all its
  // translates (centre moved by length/2 along dir, half extents grown by length/2 times
  // |dir| in the box's axes) plus kSweepPad for the round-off of the translated poses, tested
  // exactly. A conservative test: false means no translate touches; true decides nothing.
  bool sweep_hits(const Eigen::Isometry3d& X_OH, const OrientedBox& b, const Eigen::Vector3d& dir,
                  double length) {
    constexpr double kSweepPad = 1e-9;
    const Eigen::Isometry3d X = X_OH * b.X_HB;
    const Eigen::Matrix3d R = X.linear();
    const Eigen::Vector3d c = X.translation() + 0.5 * length * dir;
    const Eigen::Vector3d h = b.half_extents + (0.5 * length) * (R.transpose() * dir).cwiseAbs() +
                              Eigen::Vector3d::Constant(kSweepPad);
    if (walls != nullptr) {
      for (const HalfSpace& w : *walls) {
        const Eigen::Vector3d nl = R.transpose() * w.normal;
        if (w.normal.dot(c) + nl.cwiseAbs().dot(h) >= w.offset) return true;
      }
    }
    ++queries;
    return tree.any_overlap(c, R, h);
  }

  // hand_hits() with the links' boxes of (q, d) computed once: the approach moves the open
  // hand rigidly, so its boxes in H are the same at every step.
  bool hand_hits(const Eigen::Isometry3d& X_OH, const std::vector<OrientedBox>& boxes,
                 const Joints& q, const DistalAngles& d) {
    for (const OrientedBox& b : boxes) {
      if (box_hits(b, X_OH, q, d)) return true;
    }
    return false;
  }
};

Eigen::Isometry3d checked_pose(const Eigen::Matrix4d& X, const char* what) {
  if (!X.allFinite()) throw InvalidInputError(cat(what, " contains a non-finite value"));
  if ((X.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9) {
    throw InvalidInputError(cat(what, " is not homogeneous: its last row must be 0 0 0 1"));
  }
  const Eigen::Matrix3d R = X.topLeftCorner<3, 3>();
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-6 ||
      R.determinant() < 0.0) {
    throw InvalidInputError(cat(what, " has a rotation block that is not a proper rotation"));
  }
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  // Re-orthonormalise so accumulated round-off in a caller's matrix does not skew the boxes.
  out.linear() = Eigen::Quaterniond(R).normalized().toRotationMatrix();
  out.translation() = X.topRightCorner<3, 1>();
  return out;
}

GraspSimulator::GraspSimulator(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Faces>& F,
                               const ClosingOptions& options, const grasp::QualityOptions& quality)
    : impl_(std::make_unique<Impl>()), options_(options), quality_(quality) {
  if (V.rows() < 4 || F.rows() < 4) {
    throw GeometryError(cat("object mesh has ", V.rows(), " vertices and ", F.rows(),
                            " faces; a closed surface needs at least 4 of each"));
  }
  if (!V.allFinite()) throw InvalidInputError("object vertices contain a non-finite coordinate");
  if (!(options.angle_step > 0 && options.angle_tolerance > 0 && options.approach_step > 0 &&
        options.approach_tolerance > 0 && options.max_approach > 0 &&
        options.contact_distance >= 0 && options.contact_merge >= 0 &&
        options.max_contacts_per_link >= 1)) {
    throw InvalidInputError("closing options must be positive (contact_distance, contact_merge >= 0)");
  }
  // Watertightness: every directed edge once, its reverse once (closed, consistently oriented,
  // edge-manifold). Contacts need the outward normals this guarantees.
  std::unordered_map<std::uint64_t, int> directed;
  directed.reserve(static_cast<size_t>(3 * F.rows()));
  const auto key = [](Index a, Index b) {
    return (static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint64_t>(b);
  };
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const Index a = F(f, k), b = F(f, (k + 1) % 3);
      if (a < 0 || a >= V.rows() || b < 0 || b >= V.rows()) {
        throw InvalidInputError(cat("face ", f, " has a vertex index out of range [0, ", V.rows(),
                                    ")"));
      }
      if (++directed[key(a, b)] > 1) {
        throw GeometryError(cat("object mesh is not watertight: edge (", a, ", ", b,
                                ") is used twice in the same direction (face ", f, ")"));
      }
    }
  }
  for (const auto& [k, n] : directed) {
    const Index a = static_cast<Index>(k >> 32), b = static_cast<Index>(k & 0xffffffffu);
    if (directed.find(key(b, a)) == directed.end()) {
      throw GeometryError(cat("object mesh is not watertight: edge (", a, ", ", b,
                              ") has only one face"));
    }
    (void)n;
  }

  Impl& m = *impl_;
  m.V = V;
  m.F = F;
  m.verts.resize(static_cast<size_t>(3 * V.rows()));
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    for (int k = 0; k < 3; ++k) m.verts[3 * i + k] = btScalar(V(i, k));
  }
  m.idx.resize(static_cast<size_t>(3 * F.rows()));
  m.face_normals.resize(static_cast<size_t>(F.rows()));
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  double volume6 = 0.0;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) m.idx[3 * f + k] = static_cast<int>(F(f, k));
    const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    const Eigen::Vector3d n = (b - a).cross(c - a);
    const double len = n.norm();
    m.face_normals[f] = len > 0 ? Eigen::Vector3d(n / len) : Eigen::Vector3d::Zero();
    // Volume centroid by the divergence theorem (signed tetrahedra to the origin).
    const double v6 = a.dot(b.cross(c));
    volume6 += v6;
    centroid += v6 * (a + b + c);
  }
  if (!(volume6 > 0)) {
    throw GeometryError(cat("object mesh encloses a non-positive volume (", volume6 / 6.0,
                            "); its faces must be oriented outward"));
  }
  centroid /= 4.0 * volume6;
  if (quality_.torque_scale <= 0.0) {
    quality_.center = centroid;
    double r = 0.0;
    for (Eigen::Index i = 0; i < V.rows(); ++i) r = std::max(r, (V.row(i).transpose() - centroid).norm());
    quality_.torque_scale = r;
  }
  // Validates friction and cone edges now rather than at the first trial.
  grasp::primitive_wrenches(Vertices(0, 3), Vertices(0, 3), quality_);

  m.mesh_iface = std::make_unique<btTriangleIndexVertexArray>(
      static_cast<int>(F.rows()), m.idx.data(), static_cast<int>(3 * sizeof(int)),
      static_cast<int>(V.rows()), m.verts.data(), static_cast<int>(3 * sizeof(btScalar)));
  m.mesh_shape = std::make_unique<btBvhTriangleMeshShape>(m.mesh_iface.get(), true, true);
  m.mesh_shape->setMargin(btScalar(0));
  m.mesh_object.setCollisionShape(m.mesh_shape.get());
  m.mesh_object.setWorldTransform(btTransform::getIdentity());
  m.tree.build(m.V, m.F);
  m.bullet_candidates = options.bullet_candidates;
  {
    // Bullet's report order of the triangles, read once with a query box around everything.
    struct Order : btTriangleCallback {
      std::vector<int> tri;
      void processTriangle(btVector3*, int, int triangle) override { tri.push_back(triangle); }
    } order;
    const Eigen::Vector3d lo = m.V.colwise().minCoeff().transpose(),
                          hi = m.V.colwise().maxCoeff().transpose();
    const double pad = 1.0 + (hi - lo).maxCoeff();
    order.tri.reserve(static_cast<size_t>(F.rows()));
    m.mesh_shape->processAllTriangles(
        &order, btVector3(btScalar(lo.x() - pad), btScalar(lo.y() - pad), btScalar(lo.z() - pad)),
        btVector3(btScalar(hi.x() + pad), btScalar(hi.y() + pad), btScalar(hi.z() + pad)));
    std::vector<int> rank(static_cast<size_t>(F.rows()), -1);
    bool complete = order.tri.size() == static_cast<size_t>(F.rows());
    for (size_t i = 0; complete && i < order.tri.size(); ++i) {
      const int t = order.tri[i];
      if (t < 0 || t >= F.rows() || rank[static_cast<size_t>(t)] >= 0) {
        complete = false;
      } else {
        rank[static_cast<size_t>(t)] = static_cast<int>(i);
      }
    }
    if (complete) m.bullet_rank = std::move(rank);
  }
  const std::vector<OrientedBox> open = collision_boxes(Joints::Zero());
  for (int i = 0; i < N_LINKS; ++i) {
    const Eigen::Vector3d h = open[i].half_extents;
    m.boxes[i] = std::make_unique<btBoxShape>(btVector3(btScalar(h.x()), btScalar(h.y()), btScalar(h.z())));
    m.boxes[i]->setMargin(kBoxMargin);
    m.links[i].setCollisionShape(m.boxes[i].get());
  }
}

GraspSimulator::~GraspSimulator() = default;

bool GraspSimulator::raycast(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                             double max_length, Eigen::Vector3d& point, Eigen::Vector3d& normal,
                             Index& face) const {
  const double len = direction.norm();
  if (!origin.allFinite() || !std::isfinite(len) || len <= 0.0 || !(max_length > 0.0)) {
    throw InvalidInputError("raycast needs a finite origin, a non-zero direction and a positive length");
  }
  const Eigen::Vector3d to = origin + direction * (max_length / len);
  const btVector3 a(btScalar(origin.x()), btScalar(origin.y()), btScalar(origin.z()));
  const btVector3 b(btScalar(to.x()), btScalar(to.y()), btScalar(to.z()));
  RayHit hit(a, b);
  btTransform from_t(btMatrix3x3::getIdentity(), a), to_t(btMatrix3x3::getIdentity(), b);
  btCollisionWorld::rayTestSingle(from_t, to_t, &impl_->mesh_object, impl_->mesh_shape.get(),
                                  impl_->mesh_object.getWorldTransform(), hit);
  if (!hit.hasHit() || hit.face < 0 || hit.face >= static_cast<int>(impl_->face_normals.size())) {
    return false;
  }
  // The point from the fraction along the double-precision ray, not Bullet's float position.
  point = origin + (to - origin) * double(hit.m_closestHitFraction);
  normal = impl_->face_normals[hit.face];
  face = hit.face;
  return true;
}

bool GraspSimulator::in_collision(const Eigen::Isometry3d& X_OH, const Joints& q,
                                  const DistalAngles& distal) const {
  return impl_->hand_hits(X_OH, q, distal);
}

std::vector<ContactPoint> GraspSimulator::contacts(const Eigen::Isometry3d& X_OH, const Joints& q,
                                                   const DistalAngles& distal,
                                                   double max_distance) const {
  std::vector<ContactPoint> out;
  for (int i = 0; i < N_LINKS; ++i) {
    append_link_contacts(static_cast<Link>(i), X_OH, q, distal, max_distance, out);
  }
  return out;
}

void GraspSimulator::append_link_contacts(Link l, const Eigen::Isometry3d& X_OH, const Joints& q,
                                          const DistalAngles& distal, double max_distance,
                                          std::vector<ContactPoint>& out) const {
  Impl& m = *impl_;
  struct Candidate {
    Eigen::Vector3d point;
    int face;
    double distance;
  };
  std::vector<Candidate> cand;
  // The contact point of a triangle is its point nearest the box centre: on small triangles
  // (the procedural and SHREC meshes) it lies in the contact patch; its depth is the
  // box-frame distance to the box surface (negative inside). A triangle is a candidate when
  // that point is within max_distance of the box.
  auto candidate = [&](int f, const Eigen::Vector3d& centre, const Eigen::Matrix3d& R,
                       const Eigen::Vector3d& h, const Eigen::Vector3d& a,
                       const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
    const Eigen::Vector3d p = closest_on_triangle(centre, a, b, c);
    const Eigen::Vector3d local = (R.transpose() * (p - centre)).cwiseAbs() - h;
    const double dist = local.maxCoeff() > 0 ? local.cwiseMax(0.0).norm() : local.maxCoeff();
    if (dist <= max_distance) cand.push_back({p, f, dist});
  };
  if (m.bullet_candidates || m.bullet_rank.empty()) {
    // Triangles within max_distance of the box: the box inflated by it, exact SAT.
    BoxOverlap cb;
    cb.collect = true;
    m.overlap(l, X_OH, q, distal, max_distance, cb);
    if (cb.triangles.empty()) return;
    const Eigen::Vector3d h = cb.h - Eigen::Vector3d::Constant(max_distance);
    cand.reserve(cb.triangles.size());
    for (const int f : cb.triangles) {
      candidate(f, cb.c, cb.R, h, m.V.row(m.F(f, 0)).transpose(), m.V.row(m.F(f, 1)).transpose(),
                m.V.row(m.F(f, 2)).transpose());
    }
  } else {
    // The same candidates as through Bullet's BVH, in Bullet's report order: the sort below
    // is not stable, so equal depths (two triangles sharing the nearest vertex) keep the
    // order, hence the contact, they had. The tree also culls by the box's own axes, and no
    // separating-axis test is needed: a candidate's point lies on the triangle and within
    // max_distance of the box, so inside the box inflated by it, which the triangle then
    // overlaps; the SAT test (all 13 axes for a triangle that overlaps) was most of a
    // contact query's cost on a finely meshed cup (SHREC'07 teacup 23, 30K faces: ~270
    // triangles per hand). Ordered by rank once filtered: the same sequence as filtering
    // the rank-ordered overlaps.
    const OrientedBox box = link_box(l, q, distal);
    const Eigen::Isometry3d X = X_OH * box.X_HB;
    const Eigen::Vector3d centre = X.translation();
    const Eigen::Matrix3d R = X.linear();
    const Eigen::Vector3d inflated = box.half_extents + Eigen::Vector3d::Constant(max_distance);
    // The same expression as the Bullet path (inflated, then deflated): the same bits.
    const Eigen::Vector3d h = inflated - Eigen::Vector3d::Constant(max_distance);
    ++m.queries;
    m.tree.visit_candidates(centre, R, inflated, [&](int f, const Eigen::Vector3d* t) {
      candidate(f, centre, R, h, t[0], t[1], t[2]);
    });
    std::sort(cand.begin(), cand.end(), [&](const Candidate& x, const Candidate& y) {
      return m.bullet_rank[static_cast<size_t>(x.face)] < m.bullet_rank[static_cast<size_t>(y.face)];
    });
  }
  // Deepest first, then greedy thinning: a box resting on a facet overlaps many triangles;
  // nearby points add no new wrench direction, only hull cost.
  std::sort(cand.begin(), cand.end(),
            [](const Candidate& x, const Candidate& y) { return x.distance < y.distance; });
  int kept = 0;
  const size_t first = out.size();
  for (const Candidate& cd : cand) {
    if (kept >= options_.max_contacts_per_link) break;
    bool near = false;
    for (size_t j = first; j < out.size(); ++j) {
      near = near || (out[j].point - cd.point).norm() < options_.contact_merge;
    }
    if (near) continue;
    out.push_back({cd.point, -m.face_normals[cd.face], l, cd.face, cd.distance});
    ++kept;
  }
}

namespace {

void check_walls(const std::vector<HalfSpace>& walls) {
  for (size_t i = 0; i < walls.size(); ++i) {
    const HalfSpace& w = walls[i];
    if (!w.normal.allFinite() || !std::isfinite(w.offset) ||
        std::abs(w.normal.norm() - 1.0) > 1e-6) {
      throw InvalidInputError(cat("half-space ", i, " needs a finite unit normal and a finite offset"));
    }
  }
}

// Sets the simulator's walls for one call and clears them however the call ends.
struct WallScope {
  const std::vector<HalfSpace>*& slot;
  WallScope(const std::vector<HalfSpace>*& s, const std::vector<HalfSpace>* w) : slot(s) {
    slot = (w != nullptr && !w->empty()) ? w : nullptr;
  }
  ~WallScope() { slot = nullptr; }
};

// Sets the simulator's stop rule for one call and clears it however the call ends.
struct StopScope {
  const ContactStop*& slot;
  StopScope(const ContactStop*& s, const ContactStop* rule) : slot(s) { slot = rule; }
  ~StopScope() { slot = nullptr; }
};

}  // namespace

ClosingResult GraspSimulator::close(const Eigen::Isometry3d& X_OH, const Joints& joints_pre,
                                    const std::vector<HalfSpace>& walls) const {
  check_walls(walls);
  WallScope scope(impl_->walls, &walls);
  return close(X_OH, joints_pre);
}

ClosingResult GraspSimulator::simulate(const Eigen::Isometry3d& X_OH_start, const Joints& joints_pre,
                                       double offset, double max_approach,
                                       const std::vector<HalfSpace>& walls) const {
  check_walls(walls);
  WallScope scope(impl_->walls, &walls);
  return simulate(X_OH_start, joints_pre, offset, max_approach);
}

ClosingResult GraspSimulator::simulate(const Eigen::Isometry3d& X_OH_start, const Joints& joints_pre,
                                       double offset, double max_approach,
                                       const std::vector<HalfSpace>& walls,
                                       const ContactStop& stop) const {
  check_walls(walls);
  WallScope scope(impl_->walls, &walls);
  StopScope stop_scope(impl_->stop, stop ? &stop : nullptr);
  return simulate(X_OH_start, joints_pre, offset, max_approach);
}

ClosingResult GraspSimulator::close(const Eigen::Isometry3d& X_OH, const Joints& joints_pre) const {
  check_joints(joints_pre);
  Impl& m = *impl_;
  const int q0 = m.queries;
  ClosingResult r;
  r.X_OH = X_OH;
  r.joints_pre = joints_pre;
  Joints q = joints_pre;
  DistalAngles d = coupled_distal(q);
  if (m.hand_hits(X_OH, q, d)) {
    r.status = ClosingStatus::StartInCollision;
    r.joints = q;
    r.distal = d;
    r.n_queries = m.queries - q0;
    return r;
  }
  const double tol = options_.angle_tolerance;
  // With a stop rule the contacts are found link by link as each becomes final (the palm now,
  // a finger once it has closed): each link's contacts depend on its own box only, so they are
  // those contacts() finds on the closed hand, in the same (link) order.
  const ContactStop* stop = m.stop;
  std::vector<ContactPoint> found;
  auto stopped_here = [&](int links_left) {
    if (links_left <= 0 || !(*stop)(found, links_left)) return false;
    r.status = ClosingStatus::Stopped;
    r.joints = q;
    r.distal = d;
    r.contacts = std::move(found);
    r.n_queries = m.queries - q0;
    return true;
  };
  if (stop != nullptr) {
    append_link_contacts(Link::Palm, X_OH, q, d, options_.contact_distance, found);
    if (stopped_here(N_LINKS - 1)) return r;
  }
  for (int k = 0; k < N_FINGERS; ++k) {
    const Link prox = static_cast<Link>(1 + 2 * k), dist = static_cast<Link>(2 + 2 * k);
    // The knuckle does not move while the finger closes (the spread is fixed): its frame once
    // per finger instead of in every link box (link_box() computes the same boxes from it;
    // the kinematics were a sixth of a SHREC'07 table's closing instructions).
    const Eigen::Isometry3d K = knuckle_frame(k, q[0]);
    auto prox_hits = [&](const Joints& qq, const DistalAngles& dd) {
      return m.box_hits(proximal_box(prox, K, qq[1 + k]), X_OH, qq, dd);
    };
    auto dist_hits = [&](const Joints& qq, const DistalAngles& dd) {
      return m.box_hits(distal_box(dist, K, qq[1 + k], dd[k]), X_OH, qq, dd);
    };
    // Coupled phase: both links move together (θ, θ/3 + 42°).
    auto pose_at = [&](double theta, Joints& qq, DistalAngles& dd) {
      qq = q;
      qq[1 + k] = theta;
      dd = d;
      dd[k] = theta * DISTAL_RATIO + DISTAL_OFFSET;
    };
    double theta = q[1 + k];
    bool proximal_blocked = false, stopped = false;
    while (theta < PROXIMAL_MAX && !stopped) {
      const double next = std::min(theta + options_.angle_step, PROXIMAL_MAX);
      Joints qq;
      DistalAngles dd;
      pose_at(next, qq, dd);
      const bool hp = prox_hits(qq, dd);
      const bool hd = !hp && dist_hits(qq, dd);
      if (!hp && !hd) {
        theta = next;
        continue;
      }
      // Bisection onto the first touching angle in (theta, next].
      double lo = theta, hi = next;
      bool hi_prox = hp;
      while (hi - lo > tol) {
        const double mid = 0.5 * (lo + hi);
        pose_at(mid, qq, dd);
        const bool mp = prox_hits(qq, dd);
        const bool md = !mp && dist_hits(qq, dd);
        if (mp || md) {
          hi = mid;
          hi_prox = mp;
        } else {
          lo = mid;
        }
      }
      theta = hi;
      proximal_blocked = hi_prox;
      stopped = true;
    }
    q[1 + k] = theta;
    d[k] = theta * DISTAL_RATIO + DISTAL_OFFSET;
    r.finger_contact[k] = stopped;
    if (proximal_blocked) {
      // TorqueSwitch breakaway: the proximal link holds, the distal link closes on alone.
      r.breakaway[k] = true;
      double phi = d[k];
      bool distal_stopped = false;
      auto hits_phi = [&](double p) {
        DistalAngles dd = d;
        dd[k] = p;
        return dist_hits(q, dd);
      };
      while (phi < DISTAL_MAX && !distal_stopped) {
        const double next = std::min(phi + options_.angle_step, DISTAL_MAX);
        if (!hits_phi(next)) {
          phi = next;
          continue;
        }
        double lo = phi, hi = next;
        while (hi - lo > tol) {
          const double mid = 0.5 * (lo + hi);
          (hits_phi(mid) ? hi : lo) = mid;
        }
        phi = hi;
        distal_stopped = true;
      }
      d[k] = phi;
    }
    if (stop != nullptr) {
      append_link_contacts(prox, X_OH, q, d, options_.contact_distance, found);
      append_link_contacts(dist, X_OH, q, d, options_.contact_distance, found);
      if (stopped_here(N_LINKS - 1 - 2 * (k + 1))) return r;
    }
  }
  r.joints = q;
  r.distal = d;
  r.contacts = stop != nullptr ? std::move(found) : contacts(X_OH, q, d, options_.contact_distance);
  r.status = r.contacts.empty() ? ClosingStatus::NoContact : ClosingStatus::Closed;
  if (!r.contacts.empty() && options_.evaluate_quality) {
    Vertices P(static_cast<Eigen::Index>(r.contacts.size()), 3), N(P.rows(), 3);
    for (size_t i = 0; i < r.contacts.size(); ++i) {
      P.row(static_cast<Eigen::Index>(i)) = r.contacts[i].point.transpose();
      N.row(static_cast<Eigen::Index>(i)) = r.contacts[i].normal.transpose();
    }
    r.quality = grasp::evaluate_contacts(P, N, quality_);
  }
  r.n_queries = m.queries - q0;
  return r;
}

ClosingResult GraspSimulator::simulate(const Eigen::Isometry3d& X_OH_start, const Joints& joints_pre,
                                       double offset) const {
  return simulate(X_OH_start, joints_pre, offset, options_.max_approach);
}

ClosingResult GraspSimulator::simulate(const Eigen::Isometry3d& X_OH_start, const Joints& joints_pre,
                                       double offset, double max_approach) const {
  check_joints(joints_pre);
  if (!std::isfinite(max_approach) || max_approach <= 0.0) {
    throw InvalidInputError(cat("max_approach must be finite and > 0, got ", max_approach));
  }
  if (!std::isfinite(offset) || offset < 0.0) {
    throw InvalidInputError(cat("offset must be finite and >= 0, got ", offset));
  }
  Impl& m = *impl_;
  const int q0 = m.queries;
  const DistalAngles d = coupled_distal(joints_pre);
  const Eigen::Vector3d z = X_OH_start.linear().col(2);
  auto at = [&](double s) {
    Eigen::Isometry3d X = X_OH_start;
    X.translation() += s * z;
    return X;
  };
  ClosingResult r;
  r.X_OH = X_OH_start;
  r.joints_pre = r.joints = joints_pre;
  r.distal = d;
  const std::vector<OrientedBox> open = collision_boxes(joints_pre, d);  // link order
  if (m.hand_hits(X_OH_start, open, joints_pre, d)) {
    r.status = ClosingStatus::StartInCollision;
    r.n_queries = m.queries - q0;
    return r;
  }
  double s = 0.0;
  bool touched = false;
  // Steps in chunks of kApproachChunk steps. Each box of the open hand is first swept over the
  // chunk (sweep_hits: grown to hold all its positions there, a conservative test); a box whose
  // sweep is free cannot touch at any step or bisection point inside the chunk and is left out
  // of the chunk's queries, which test the others in the same order (the palm first) except
  // that the box that touched last is asked first (the answer is the same whichever box
  // answers). A chunk with no box left is passed with s given the value its steps would have
  // given it (the same additions). So the same first touching step and the same bisection: the
  // same contact pose. The approach was half a trial's collision queries (SHREC'07 table 142's
  // legs: 94 of 187 per trial closing on the top), most of them boxes far from the object.
  constexpr int kApproachChunk = 4;
  std::vector<OrientedBox> near;
  near.reserve(open.size());
  while (s < max_approach && !touched) {
    double e = s;
    int n = 0;
    while (n < kApproachChunk && e < max_approach) {
      e = std::min(e + options_.approach_step, max_approach);
      ++n;
    }
    near.clear();
    if (m.bullet_candidates) {
      near = open;  // the reference path: every box, every step
    } else {
      const Eigen::Isometry3d Xs = at(s);
      for (const OrientedBox& b : open) {
        if (m.sweep_hits(Xs, b, z, e - s)) near.push_back(b);
      }
      if (near.empty()) {
        s = e;
        continue;
      }
    }
    // The box that touched moves to the front: it is the likeliest to touch again.
    auto hits = [&](const Eigen::Isometry3d& X) {
      for (size_t i = 0; i < near.size(); ++i) {
        if (m.box_hits(near[i], X, joints_pre, d)) {
          if (i > 0) std::swap(near[0], near[i]);
          return true;
        }
      }
      return false;
    };
    for (int i = 0; i < n && s < max_approach; ++i) {
      const double next = std::min(s + options_.approach_step, max_approach);
      if (!hits(at(next))) {
        s = next;
        continue;
      }
      double lo = s, hi = next;
      while (hi - lo > options_.approach_tolerance) {
        const double mid = 0.5 * (lo + hi);
        (hits(at(mid)) ? hi : lo) = mid;
      }
      s = lo;
      touched = true;
      break;
    }
  }
  if (!touched) {
    r.status = ClosingStatus::NoContact;
    r.X_OH = at(s);
    r.standoff = s;
    r.n_queries = m.queries - q0;
    return r;
  }
  // Backing off along -z from a free pose retraces the collision-free approach as long as the
  // offset is within the travel; beyond it the pose is behind the start, which was free too
  // only at the start itself, so the offset is capped at the travel.
  const double back = std::min(offset, s);
  ClosingResult c = close(at(s - back), joints_pre);
  c.standoff = s - back;
  c.n_queries = m.queries - q0;
  return c;
}

}  // namespace partgrasp::hand
