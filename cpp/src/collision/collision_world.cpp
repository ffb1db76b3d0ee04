// SPDX-License-Identifier: BSD-3-Clause
#include "partgrasp/collision/collision_world.hpp"

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>
#include <fcl/narrowphase/distance.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <mutex>
#include <set>
#include <unordered_map>
#include <utility>

#include "partgrasp/common/errors.hpp"

namespace partgrasp::collision {

using detail::cat;

namespace {

Eigen::Isometry3d frame_along(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  // Pose whose z axis runs from a to b, centred between them.
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = 0.5 * (a + b);
  const Eigen::Vector3d d = b - a;
  if (d.norm() > 1e-12) {
    X.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), d.normalized())
                     .toRotationMatrix();
  }
  return X;
}

std::shared_ptr<fcl::CollisionGeometryd> make_geometry(const Shape& s, const std::string& where) {
  auto positive = [&](double v, const char* what) {
    if (!(v > 0) || !std::isfinite(v)) {
      throw InvalidInputError(cat(where, ": ", what, " must be positive and finite, got ", v));
    }
  };
  switch (s.kind) {
    case Shape::Kind::Box:
      positive(s.size.x(), "box size x");
      positive(s.size.y(), "box size y");
      positive(s.size.z(), "box size z");
      return std::make_shared<fcl::Boxd>(s.size.x(), s.size.y(), s.size.z());
    case Shape::Kind::Sphere:
      positive(s.size.x(), "sphere radius");
      return std::make_shared<fcl::Sphered>(s.size.x());
    case Shape::Kind::Capsule:
      positive(s.size.x(), "capsule radius");
      positive(s.size.y(), "capsule length");
      return std::make_shared<fcl::Capsuled>(s.size.x(), s.size.y());
    case Shape::Kind::Cylinder:
      positive(s.size.x(), "cylinder radius");
      positive(s.size.y(), "cylinder length");
      return std::make_shared<fcl::Cylinderd>(s.size.x(), s.size.y());
  }
  throw InvalidInputError(cat(where, ": unknown shape kind"));
}

void check_pose(const Eigen::Isometry3d& X, const std::string& where) {
  if (!X.matrix().allFinite()) throw InvalidInputError(cat(where, ": pose is not finite"));
  const Eigen::Matrix3d R = X.linear();
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-6 || R.determinant() < 0) {
    throw InvalidInputError(cat(where, ": rotation part is not a rotation matrix"));
  }
}

// Building a mesh's BVHModel<OBBRSS> (an OBB and an RSS fitted to every node) costs 0.15-0.3 s
// for the 9k-triangle procedural objects, a third of a whole experiment-1 plan; the planner, its
// benchmark and the experiment runner build worlds of the same meshes again and again (one per
// plan, per Table I row). Built models are immutable and FCL shares them between collision
// objects, so the last few are kept, keyed by their exact vertex and face arrays (compared in
// full on a hash hit).
struct CachedMesh {
  std::vector<fcl::Vector3d> points;
  std::vector<fcl::Triangle> tris;
  std::shared_ptr<fcl::BVHModel<fcl::OBBRSSd>> model;
};
constexpr std::size_t kMeshCacheSize = 8;

bool same_mesh(const CachedMesh& c, const std::vector<fcl::Vector3d>& points,
               const std::vector<fcl::Triangle>& tris) {
  if (c.points.size() != points.size() || c.tris.size() != tris.size()) return false;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (c.points[i] != points[i]) return false;
  }
  for (std::size_t i = 0; i < tris.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      if (c.tris[i][k] != tris[i][k]) return false;
    }
  }
  return true;
}

std::shared_ptr<fcl::BVHModel<fcl::OBBRSSd>> mesh_model(std::vector<fcl::Vector3d> points,
                                                        std::vector<fcl::Triangle> tris) {
  static std::mutex mutex;
  static std::deque<CachedMesh> cache;  // most recently used first
  {
    std::lock_guard<std::mutex> lock(mutex);
    for (auto it = cache.begin(); it != cache.end(); ++it) {
      if (same_mesh(*it, points, tris)) {
        CachedMesh hit = std::move(*it);
        cache.erase(it);
        cache.push_front(std::move(hit));
        return cache.front().model;
      }
    }
  }
  auto model = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  model->beginModel(static_cast<int>(tris.size()), static_cast<int>(points.size()));
  model->addSubModel(points, tris);
  model->endModel();
  model->computeLocalAABB();
  std::lock_guard<std::mutex> lock(mutex);
  cache.push_front(CachedMesh{std::move(points), std::move(tris), model});
  if (cache.size() > kMeshCacheSize) cache.pop_back();
  return model;
}

}  // namespace

Shape Shape::box(const Eigen::Vector3d& size, const Eigen::Isometry3d& X_LS) {
  return Shape{Kind::Box, size, X_LS};
}
Shape Shape::sphere(double radius, const Eigen::Vector3d& center) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = center;
  return Shape{Kind::Sphere, Eigen::Vector3d(radius, 0, 0), X};
}
Shape Shape::capsule(double radius, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return Shape{Kind::Capsule, Eigen::Vector3d(radius, (b - a).norm(), 0), frame_along(a, b)};
}
Shape Shape::cylinder(double radius, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return Shape{Kind::Cylinder, Eigen::Vector3d(radius, (b - a).norm(), 0), frame_along(a, b)};
}

struct CollisionWorld::Impl {
  struct Object {
    std::string name;
    std::unique_ptr<fcl::CollisionObjectd> fcl;
    std::shared_ptr<fcl::CollisionGeometryd> geometry;  // shared with probes (object_collides_at)
    Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
    bool enabled = true;
    int attached_to = -1;
    Eigen::Isometry3d X_LO = Eigen::Isometry3d::Identity();
  };
  struct Piece {
    std::unique_ptr<fcl::CollisionObjectd> fcl;
    Eigen::Isometry3d X_LS;
  };
  struct Link {
    std::string name;
    std::vector<Piece> pieces;
    Eigen::Isometry3d X_WL = Eigen::Isometry3d::Identity();
    fcl::AABBd aabb;  // union of the pieces' world AABBs: a link-level broad phase
  };
  std::vector<Object> objects;
  std::vector<Link> links;
  std::unordered_map<std::string, int> object_index, link_index;
  std::set<std::pair<int, int>> allowed_links, allowed_objects, allowed_link_object;

  static std::pair<int, int> key(int a, int b) { return a < b ? std::make_pair(a, b) : std::make_pair(b, a); }

  void check_object(int id, const char* what) const {
    if (id < 0 || id >= static_cast<int>(objects.size())) {
      throw InvalidInputError(cat(what, ": object id ", id, " out of range (", objects.size(), " objects)"));
    }
  }
  void check_link(int id, const char* what) const {
    if (id < 0 || id >= static_cast<int>(links.size())) {
      throw InvalidInputError(cat(what, ": link id ", id, " out of range (", links.size(), " links)"));
    }
  }
  int add_object(const std::string& name, std::shared_ptr<fcl::CollisionGeometryd> geom,
                 const Eigen::Isometry3d& X_WO) {
    if (name.empty()) throw InvalidInputError("add object: the name is empty");
    if (object_index.count(name)) throw InvalidInputError(cat("add object: '", name, "' exists already"));
    check_pose(X_WO, cat("object '", name, "'"));
    Object o;
    o.name = name;
    o.X_WO = X_WO;
    o.fcl = std::make_unique<fcl::CollisionObjectd>(geom, X_WO);
    o.geometry = geom;
    o.fcl->computeAABB();
    objects.push_back(std::move(o));
    object_index[name] = static_cast<int>(objects.size()) - 1;
    return static_cast<int>(objects.size()) - 1;
  }
  void place_link(Link& l) {
    bool first = true;
    for (auto& p : l.pieces) {
      p.fcl->setTransform(l.X_WL * p.X_LS);
      p.fcl->computeAABB();
      if (first) l.aabb = p.fcl->getAABB();
      else l.aabb += p.fcl->getAABB();
      first = false;
    }
  }
  void place_attached(int link) {
    for (auto& o : objects) {
      if (o.attached_to == link) {
        o.X_WO = links[link].X_WL * o.X_LO;
        o.fcl->setTransform(o.X_WO);
        o.fcl->computeAABB();
      }
    }
  }

  // Names of the checked pairs' members, built only when a caller reports them (a contact list,
  // the closest pair): building two strings per visited pair cost more than the AABB tests.
  std::string link_label(int i) const { return "link:" + links[i].name; }
  std::string object_label(int k) const { return "object:" + objects[k].name; }

  // Calls f(a, b, label_a, label_b) for every checked pair of FCL objects whose AABBs overlap
  // (or every pair when `all`); label_a() and label_b() make the pair's names on demand. The
  // AABB tests are the broad phase, first per link (the union of its pieces), then per piece:
  // cheap next to GJK and BVH traversal.
  template <typename F>
  bool for_pairs(bool all, F&& f) const {
    const int nl = static_cast<int>(links.size()), no = static_cast<int>(objects.size());
    for (int i = 0; i < nl; ++i) {
      const auto& li = links[i];
      if (li.pieces.empty()) continue;
      for (int j = i + 1; j < nl; ++j) {
        const auto& lj = links[j];
        if (lj.pieces.empty() || allowed_links.count({i, j})) continue;
        if (!all && !li.aabb.overlap(lj.aabb)) continue;
        for (const auto& pa : li.pieces) {
          for (const auto& pb : lj.pieces) {
            if (!all && !pa.fcl->getAABB().overlap(pb.fcl->getAABB())) continue;
            if (f(*pa.fcl, *pb.fcl, [&] { return link_label(i); }, [&] { return link_label(j); })) return true;
          }
        }
      }
      for (int k = 0; k < no; ++k) {
        const auto& o = objects[k];
        if (!o.enabled || o.attached_to == i || allowed_link_object.count({i, k})) continue;
        if (!all && !li.aabb.overlap(o.fcl->getAABB())) continue;
        for (const auto& p : li.pieces) {
          if (!all && !p.fcl->getAABB().overlap(o.fcl->getAABB())) continue;
          if (f(*p.fcl, *o.fcl, [&] { return link_label(i); }, [&] { return object_label(k); })) return true;
        }
      }
    }
    for (int a = 0; a < no; ++a) {
      for (int b = a + 1; b < no; ++b) {
        const auto& oa = objects[a];
        const auto& ob = objects[b];
        if (!oa.enabled || !ob.enabled) continue;
        if (oa.attached_to < 0 && ob.attached_to < 0) continue;
        if (oa.attached_to >= 0 && oa.attached_to == ob.attached_to) continue;
        if (allowed_objects.count({a, b})) continue;
        if (!all && !oa.fcl->getAABB().overlap(ob.fcl->getAABB())) continue;
        if (f(*oa.fcl, *ob.fcl, [&] { return object_label(a); }, [&] { return object_label(b); })) return true;
      }
    }
    return false;
  }
};

CollisionWorld::CollisionWorld() : impl_(std::make_unique<Impl>()) {}
CollisionWorld::~CollisionWorld() = default;
CollisionWorld::CollisionWorld(CollisionWorld&&) noexcept = default;
CollisionWorld& CollisionWorld::operator=(CollisionWorld&&) noexcept = default;

int CollisionWorld::add_mesh(const std::string& name, const VertexRef& V, const FaceRef& F,
                             const Eigen::Isometry3d& X_WO) {
  if (V.rows() < 3 || F.rows() < 1) {
    throw InvalidInputError(cat("mesh '", name, "': needs at least 3 vertices and 1 face, got ",
                                V.rows(), " and ", F.rows()));
  }
  if (!V.allFinite()) throw InvalidInputError(cat("mesh '", name, "': vertices are not all finite"));
  std::vector<fcl::Vector3d> points(V.rows());
  for (Eigen::Index i = 0; i < V.rows(); ++i) points[i] = V.row(i).transpose();
  std::vector<fcl::Triangle> tris(F.rows());
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    for (int c = 0; c < 3; ++c) {
      if (F(f, c) < 0 || F(f, c) >= V.rows()) {
        throw InvalidInputError(cat("mesh '", name, "': face ", f, " has vertex index ", F(f, c),
                                    " out of range [0, ", V.rows(), ")"));
      }
    }
    tris[f] = fcl::Triangle(F(f, 0), F(f, 1), F(f, 2));
  }
  return impl_->add_object(name, mesh_model(std::move(points), std::move(tris)), X_WO);
}

int CollisionWorld::add_box(const std::string& name, const Eigen::Vector3d& size,
                            const Eigen::Isometry3d& X_WO) {
  auto geom = make_geometry(Shape::box(size, Eigen::Isometry3d::Identity()), cat("box '", name, "'"));
  return impl_->add_object(name, geom, X_WO);
}

int CollisionWorld::n_objects() const { return static_cast<int>(impl_->objects.size()); }
int CollisionWorld::object_id(const std::string& name) const {
  auto it = impl_->object_index.find(name);
  if (it == impl_->object_index.end()) throw InvalidInputError(cat("no object named '", name, "'"));
  return it->second;
}
const std::string& CollisionWorld::object_name(int id) const {
  impl_->check_object(id, "object_name");
  return impl_->objects[id].name;
}
void CollisionWorld::set_object_pose(int id, const Eigen::Isometry3d& X_WO) {
  impl_->check_object(id, "set_object_pose");
  auto& o = impl_->objects[id];
  check_pose(X_WO, cat("object '", o.name, "'"));
  if (o.attached_to >= 0) {
    throw InvalidInputError(cat("set_object_pose: '", o.name, "' is attached; detach it first"));
  }
  o.X_WO = X_WO;
  o.fcl->setTransform(X_WO);
  o.fcl->computeAABB();
}
Eigen::Isometry3d CollisionWorld::object_pose(int id) const {
  impl_->check_object(id, "object_pose");
  return impl_->objects[id].X_WO;
}
void CollisionWorld::set_object_enabled(int id, bool enabled) {
  impl_->check_object(id, "set_object_enabled");
  impl_->objects[id].enabled = enabled;
}

int CollisionWorld::add_link(const std::string& name, const std::vector<Shape>& shapes) {
  if (name.empty()) throw InvalidInputError("add_link: the name is empty");
  if (impl_->link_index.count(name)) throw InvalidInputError(cat("add_link: '", name, "' exists already"));
  impl_->links.push_back(Impl::Link{name, {}, Eigen::Isometry3d::Identity(), fcl::AABBd()});
  const int id = static_cast<int>(impl_->links.size()) - 1;
  impl_->link_index[name] = id;
  set_link_shapes(id, shapes);
  return id;
}
int CollisionWorld::n_links() const { return static_cast<int>(impl_->links.size()); }
int CollisionWorld::link_id(const std::string& name) const {
  auto it = impl_->link_index.find(name);
  if (it == impl_->link_index.end()) throw InvalidInputError(cat("no link named '", name, "'"));
  return it->second;
}
const std::string& CollisionWorld::link_name(int id) const {
  impl_->check_link(id, "link_name");
  return impl_->links[id].name;
}
void CollisionWorld::set_link_shapes(int link, const std::vector<Shape>& shapes) {
  impl_->check_link(link, "set_link_shapes");
  auto& l = impl_->links[link];
  std::vector<Impl::Piece> pieces;
  for (std::size_t i = 0; i < shapes.size(); ++i) {
    const std::string where = cat("link '", l.name, "' shape ", i);
    check_pose(shapes[i].X_LS, where);
    auto geom = make_geometry(shapes[i], where);
    pieces.push_back(Impl::Piece{std::make_unique<fcl::CollisionObjectd>(geom), shapes[i].X_LS});
  }
  l.pieces = std::move(pieces);
  impl_->place_link(l);
}
void CollisionWorld::set_link_pose(int link, const Eigen::Isometry3d& X_WL) {
  impl_->check_link(link, "set_link_pose");
  auto& l = impl_->links[link];
  l.X_WL = X_WL;
  impl_->place_link(l);
  impl_->place_attached(link);
}
Eigen::Isometry3d CollisionWorld::link_pose(int link) const {
  impl_->check_link(link, "link_pose");
  return impl_->links[link].X_WL;
}
void CollisionWorld::set_link_pair_allowed(int a, int b, bool allowed) {
  impl_->check_link(a, "set_link_pair_allowed");
  impl_->check_link(b, "set_link_pair_allowed");
  if (allowed) impl_->allowed_links.insert(Impl::key(a, b));
  else impl_->allowed_links.erase(Impl::key(a, b));
}
void CollisionWorld::set_link_object_allowed(int link, int object, bool allowed) {
  impl_->check_link(link, "set_link_object_allowed");
  impl_->check_object(object, "set_link_object_allowed");
  if (allowed) impl_->allowed_link_object.insert({link, object});
  else impl_->allowed_link_object.erase({link, object});
}
void CollisionWorld::set_object_pair_allowed(int a, int b, bool allowed) {
  impl_->check_object(a, "set_object_pair_allowed");
  impl_->check_object(b, "set_object_pair_allowed");
  if (allowed) impl_->allowed_objects.insert(Impl::key(a, b));
  else impl_->allowed_objects.erase(Impl::key(a, b));
}

void CollisionWorld::attach(int object, int link) {
  impl_->check_object(object, "attach");
  impl_->check_link(link, "attach");
  auto& o = impl_->objects[object];
  if (o.attached_to >= 0) throw InvalidInputError(cat("attach: '", o.name, "' is attached already"));
  o.attached_to = link;
  o.X_LO = impl_->links[link].X_WL.inverse() * o.X_WO;
}
void CollisionWorld::detach(int object) {
  impl_->check_object(object, "detach");
  impl_->objects[object].attached_to = -1;
}
int CollisionWorld::attached_link(int object) const {
  impl_->check_object(object, "attached_link");
  return impl_->objects[object].attached_to;
}

bool CollisionWorld::in_collision(std::vector<Contact>* contacts) const {
  fcl::CollisionRequestd request;  // one contact is enough to decide
  bool any = false;
  impl_->for_pairs(false, [&](const fcl::CollisionObjectd& a, const fcl::CollisionObjectd& b,
                              auto label_a, auto label_b) {
    fcl::CollisionResultd result;
    if (fcl::collide(&a, &b, request, result) == 0) return false;
    any = true;
    if (!contacts) return true;  // stop at the first contact
    const std::string na = label_a(), nb = label_b();
    if (contacts->empty() || contacts->back().first != na || contacts->back().second != nb) {
      contacts->push_back(Contact{na, nb});
    }
    return false;
  });
  return any;
}

DistanceResult CollisionWorld::distance() const {
  DistanceResult best;
  best.distance = std::numeric_limits<double>::infinity();
  fcl::DistanceRequestd request(true);  // nearest points
  impl_->for_pairs(true, [&](const fcl::CollisionObjectd& a, const fcl::CollisionObjectd& b,
                             auto label_a, auto label_b) {
    fcl::DistanceResultd result;
    fcl::distance(&a, &b, request, result);
    // FCL reports a negative (or zero) distance for overlapping pairs without signed distance;
    // clamp to zero so the result reads as "touching or penetrating".
    const double d = std::max(result.min_distance, 0.0);
    if (d < best.distance) {
      best.distance = d;
      best.first = label_a();
      best.second = label_b();
      best.point_first = result.nearest_points[0];
      best.point_second = result.nearest_points[1];
    }
    return false;
  });
  return best;
}

namespace {

bool ignored(const std::vector<int>& ignore, int k) {
  return std::find(ignore.begin(), ignore.end(), k) != ignore.end();
}

}  // namespace

bool CollisionWorld::shapes_collide(const std::vector<Shape>& shapes, const Eigen::Isometry3d& X_WL,
                                    const std::vector<int>& ignore) const {
  check_pose(X_WL, "shapes_collide");
  for (int k : ignore) impl_->check_object(k, "shapes_collide: ignore");
  fcl::CollisionRequestd request;
  for (std::size_t i = 0; i < shapes.size(); ++i) {
    const std::string where = cat("shapes_collide: shape ", i);
    check_pose(shapes[i].X_LS, where);
    fcl::CollisionObjectd probe(make_geometry(shapes[i], where), X_WL * shapes[i].X_LS);
    probe.computeAABB();
    for (int k = 0; k < static_cast<int>(impl_->objects.size()); ++k) {
      const auto& o = impl_->objects[k];
      if (!o.enabled || o.attached_to >= 0 || ignored(ignore, k)) continue;
      if (!probe.getAABB().overlap(o.fcl->getAABB())) continue;
      fcl::CollisionResultd result;
      if (fcl::collide(&probe, o.fcl.get(), request, result) > 0) return true;
    }
  }
  return false;
}

bool CollisionWorld::object_collides_at(int object, const Eigen::Isometry3d& X_WO,
                                        const std::vector<int>& ignore) const {
  impl_->check_object(object, "object_collides_at");
  check_pose(X_WO, "object_collides_at");
  for (int k : ignore) impl_->check_object(k, "object_collides_at: ignore");
  // A second FCL object over the same (shared, immutable) geometry: the object itself stays put.
  fcl::CollisionObjectd probe(impl_->objects[object].geometry, X_WO);
  probe.computeAABB();
  fcl::CollisionRequestd request;
  for (int k = 0; k < static_cast<int>(impl_->objects.size()); ++k) {
    const auto& o = impl_->objects[k];
    if (k == object || !o.enabled || o.attached_to >= 0 || ignored(ignore, k)) continue;
    if (!probe.getAABB().overlap(o.fcl->getAABB())) continue;
    fcl::CollisionResultd result;
    if (fcl::collide(&probe, o.fcl.get(), request, result) > 0) return true;
  }
  return false;
}

}  // namespace partgrasp::collision
