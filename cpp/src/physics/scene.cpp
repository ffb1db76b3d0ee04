// SPDX-License-Identifier: BSD-3-Clause
#include "partgrasp/physics/scene.hpp"

#include <ode/ode.h>

#include <algorithm>
#include <atomic>
#include <cstdarg>
#include <cmath>
#include <limits>
#include <mutex>
#include <unordered_map>

#include "partgrasp/common/errors.hpp"

namespace partgrasp::physics {

using detail::cat;

bool ode_double_precision() {
#if defined(dDOUBLE)
  return true;
#else
  return false;
#endif
}

namespace {

// ODE must be initialised once per process before any world exists and closed after the last is
// gone (dInitODE2 / dCloseODE, ODE manual "Initialization"). A reference count keeps that true
// however many scenes Python creates and frees, in any order.
std::mutex g_ode_mutex;
int g_ode_users = 0;

// ODE's informational messages (e.g. "trimesh-trimesh contact hash table bucket overflow", which
// only means near-duplicate contacts were kept) would go to stderr on every step; they are
// counted instead. Errors and debug aborts keep ODE's own handlers.
std::atomic<long> g_ode_messages{0};
void quiet_message(int, const char*, va_list) { ++g_ode_messages; }

void ode_acquire() {
  std::lock_guard<std::mutex> lock(g_ode_mutex);
  if (g_ode_users++ == 0) {
    dInitODE2(0);
    dSetMessageHandler(&quiet_message);
  }
}

void ode_release() {
  std::lock_guard<std::mutex> lock(g_ode_mutex);
  if (--g_ode_users == 0) dCloseODE();
}

// Collision needs per-thread data; Python may drive one scene from several threads (one at a
// time), so every entry point that collides allocates it for the calling thread (idempotent).
void ode_thread() { dAllocateODEDataForThread(dAllocateMaskAll); }

Eigen::Isometry3d to_iso(const Eigen::Matrix4d& X, const char* what) {
  if (!X.allFinite()) throw InvalidInputError(cat(what, " has a non-finite entry"));
  const Eigen::Matrix3d R = X.topLeftCorner<3, 3>();
  if ((R * R.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-6 ||
      R.determinant() < 0 || (X.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 0)
    throw InvalidInputError(cat(what, " is not a rigid transform"));
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = X.topRightCorner<3, 1>();
  return T;
}

void set_ode_rotation(dMatrix3 out, const Eigen::Matrix3d& R) {
  // dMatrix3 is 3x4 row-major (the 4th column is padding).
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) out[4 * i + j] = static_cast<dReal>(R(i, j));
    out[4 * i + 3] = 0;
  }
}

Eigen::Isometry3d geom_or_body_pose(const dReal* p, const dReal* r) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) T.linear()(i, j) = r[4 * i + j];
  T.translation() = Eigen::Vector3d(p[0], p[1], p[2]);
  return T;
}

void check_mesh(const VertexRef& V, const FaceRef& F, const std::string& what) {
  if (V.rows() < 4) throw InvalidInputError(cat(what, ": a solid needs at least 4 vertices, got ", V.rows()));
  if (F.rows() < 4) throw InvalidInputError(cat(what, ": a solid needs at least 4 faces, got ", F.rows()));
  if (!V.allFinite()) throw InvalidInputError(cat(what, ": a vertex coordinate is not finite"));
  for (Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      if (F(f, k) < 0 || F(f, k) >= V.rows())
        throw InvalidInputError(cat(what, ": face ", f, " has vertex index ", F(f, k),
                                    " out of range [0, ", V.rows(), ")"));
  if (V.rows() > static_cast<Index>(std::numeric_limits<dTriIndex>::max()))
    throw InvalidInputError(cat(what, ": too many vertices for ODE's index type"));
}

// Categories keep the near callback a table lookup instead of a chain of pointer comparisons.
enum class Kind : int { Floor = 0, Object = 1, Obstacle = 2, Hand = 3 };

struct GeomTag {
  Kind kind;
  Index index;
};

}  // namespace

MassProperties mesh_mass_properties(const VertexRef& V, const FaceRef& F) {
  // Signed tetrahedra (origin, a, b, c): volume det/6, first moment det/24 (a+b+c), second
  // moments by the canonical-tetrahedron covariance det/120 (A C0 Aᵀ), C0 = [[2,1,1],[1,2,1],
  // [1,1,2]] (Blow & Binstock, "How to find the inertia tensor (or other mass properties) of a
  // 3D solid body represented by a triangle mesh", 2004). Exact for any closed oriented mesh.
  MassProperties mp;
  Eigen::Matrix3d C0;
  C0 << 2, 1, 1, 1, 2, 1, 1, 1, 2;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  Eigen::Vector3d first = Eigen::Vector3d::Zero();
  double vol = 0.0;
  for (Index f = 0; f < F.rows(); ++f) {
    Eigen::Matrix3d A;
    A.col(0) = V.row(F(f, 0)).transpose();
    A.col(1) = V.row(F(f, 1)).transpose();
    A.col(2) = V.row(F(f, 2)).transpose();
    const double det = A.determinant();
    vol += det / 6.0;
    first += det / 24.0 * (A.col(0) + A.col(1) + A.col(2));
    cov += det / 120.0 * (A * C0 * A.transpose());
  }
  mp.volume = vol;
  if (vol > 0) {
    mp.center = first / vol;
    // Covariance about the centre (parallel axis), then I = tr(C) Id − C.
    const Eigen::Matrix3d c = cov - vol * mp.center * mp.center.transpose();
    mp.inertia = c.trace() * Eigen::Matrix3d::Identity() - c;
  }
  return mp;
}

struct Scene::Impl {
  dWorldID world = nullptr;
  dSpaceID space = nullptr;
  dJointGroupID contacts = nullptr;
  dGeomID floor = nullptr;

  struct Body {
    std::string name;
    dBodyID body = nullptr;
    dGeomID geom = nullptr;
    dTriMeshDataID data = nullptr;
    std::vector<dReal> vertices;        // relative to the centre of mass (body frame)
    std::vector<dTriIndex> indices;
    Vertices mesh_vertices;             // the input, mesh frame
    Eigen::Vector3d com = Eigen::Vector3d::Zero();
    double mass = 0.0, volume = 0.0;
    Index attached_link = -1;
    Eigen::Isometry3d X_LB = Eigen::Isometry3d::Identity();  // body in its holding link
  };
  struct Link {
    dGeomID geom = nullptr;
    Eigen::Isometry3d X_WL = Eigen::Isometry3d::Identity();
  };
  std::vector<std::unique_ptr<Body>> objects;
  std::vector<std::unique_ptr<Body>> obstacles;
  std::vector<Link> links;
  std::vector<std::unique_ptr<GeomTag>> tags;
  std::unordered_map<std::string, Index> by_name;

  // Collision pass state, read by the near callback.
  bool with_hand = false;
  bool with_dynamics = false;
  std::vector<HandContact>* hand_out = nullptr;
  const SceneOptions* opt = nullptr;
  std::vector<dContactGeom> buffer;

  static void fill_trimesh(Body& b, const VertexRef& V, const FaceRef& F,
                           const Eigen::Vector3d& origin);

  GeomTag* tag(Kind k, Index i) {
    tags.push_back(std::make_unique<GeomTag>(GeomTag{k, i}));
    return tags.back().get();
  }

  static void near_callback(void* data, dGeomID g1, dGeomID g2) {
    static_cast<Impl*>(data)->near(g1, g2);
  }

  // Broad-phase pass before the contacts: a resting (auto-disabled) body whose bounding box
  // overlaps a moving or kinematic body's is woken first. ODE itself would wake it only while
  // stepping the island, after its own resting contacts (with the floor, say) were skipped, and
  // it would fall freely for one substep.
  bool woke_any = false;
  static void wake_callback(void* data, dGeomID g1, dGeomID g2) {
    auto* s = static_cast<Impl*>(data);
    dBodyID b1 = dGeomGetBody(g1), b2 = dGeomGetBody(g2);
    if (!b1 || !b2) return;
    const bool on1 = dBodyIsEnabled(b1) != 0, on2 = dBodyIsEnabled(b2) != 0;
    if (on1 == on2) return;
    dBodyEnable(on1 ? b2 : b1);
    s->woke_any = true;
  }
  void wake() {
    // Waking spreads one contact per pass (a woken cup may touch a resting table); a scene
    // of n bodies settles within n passes.
    for (size_t pass = 0; pass <= objects.size(); ++pass) {
      woke_any = false;
      dSpaceCollide(space, this, &Impl::wake_callback);
      if (!woke_any) break;
    }
  }

  void near(dGeomID g1, dGeomID g2) {
    auto* t1 = static_cast<GeomTag*>(dGeomGetData(g1));
    auto* t2 = static_cast<GeomTag*>(dGeomGetData(g2));
    if (!t1 || !t2) return;
    const bool hand1 = t1->kind == Kind::Hand, hand2 = t2->kind == Kind::Hand;
    if (hand1 || hand2) {
      // Links only sense objects: link–link, link–floor and link–obstacle pairs are ignored.
      if (!with_hand || (hand1 && hand2)) return;
      if ((hand1 ? t2 : t1)->kind != Kind::Object) return;
      const int n = dCollide(g1, g2, static_cast<int>(buffer.size()), buffer.data(), sizeof(dContactGeom));
      for (int i = 0; i < n; ++i) {
        const dContactGeom& c = buffer[i];
        HandContact h;
        h.link = hand1 ? t1->index : t2->index;
        h.object = hand1 ? t2->index : t1->index;
        // ODE's normal points into g1 (moving g1 along it separates the pair). We report it out
        // of the object towards the link.
        Eigen::Vector3d nrm(c.normal[0], c.normal[1], c.normal[2]);
        h.normal = hand1 ? nrm : Eigen::Vector3d(-nrm);
        h.depth = c.depth;
        // ODE reports the link's deepest point, `depth` inside the object (checked for
        // capsule–trimesh in test_physics); moving it back along the outward normal puts it on
        // the object's surface, where eq. (1)–(2) and the hold test want it.
        h.position = Eigen::Vector3d(c.pos[0], c.pos[1], c.pos[2]) + c.depth * h.normal;
        hand_out->push_back(h);
      }
      return;
    }
    if (!with_dynamics) return;
    dBodyID b1 = dGeomGetBody(g1), b2 = dGeomGetBody(g2);
    const bool dyn1 = b1 && !dBodyIsKinematic(b1), dyn2 = b2 && !dBodyIsKinematic(b2);
    if (!dyn1 && !dyn2) return;  // static / kinematic pairs cannot respond
    // Two bodies at rest (auto-disabled, or one at rest on the static world): ODE steps only the
    // islands of enabled bodies, so their contact joints would be built and never used, and the
    // trimesh collider is most of a step's cost. wake() has already woken every resting body
    // near a moving one, so the contacts a woken body needs are all generated.
    const bool awake1 = b1 && dBodyIsEnabled(b1), awake2 = b2 && dBodyIsEnabled(b2);
    if (!awake1 && !awake2) return;
    if (b1 && b2 && dAreConnectedExcluding(b1, b2, dJointTypeContact)) return;
    const int n = dCollide(g1, g2, static_cast<int>(buffer.size()), buffer.data(), sizeof(dContactGeom));
    for (int i = 0; i < n; ++i) {
      dContact c;
      std::fill(reinterpret_cast<char*>(&c), reinterpret_cast<char*>(&c) + sizeof(c), 0);
      c.surface.mode = dContactApprox1 | dContactSoftERP | dContactSoftCFM;
      if (opt->restitution > 0) c.surface.mode |= dContactBounce;
      c.surface.mu = opt->friction;
      c.surface.bounce = opt->restitution;
      c.surface.bounce_vel = 0.05;
      c.surface.soft_erp = opt->erp;
      c.surface.soft_cfm = opt->cfm;
      c.geom = buffer[i];
      // ODE's trimesh–trimesh collider now and then reports a contact centimetres deep between
      // two resting meshes (flat faces meeting at triangle edges); ERP would turn it into a kick
      // that tips a cup off a table. No real penetration exceeds a step's travel, so the depth
      // is clamped to max_depth.
      if (c.geom.depth > opt->max_depth) c.geom.depth = opt->max_depth;
      dJointID j = dJointCreateContact(world, contacts, &c);
      dJointAttach(j, b1, b2);
    }
  }
};

Scene::Scene(const SceneOptions& options) : impl_(std::make_unique<Impl>()), options_(options) {
  if (!options.gravity.allFinite()) throw InvalidInputError("SceneOptions.gravity is not finite");
  if (!(options.friction >= 0) || !std::isfinite(options.friction))
    throw InvalidInputError(cat("SceneOptions.friction must be >= 0, got ", options.friction));
  if (!(options.restitution >= 0 && options.restitution <= 1))
    throw InvalidInputError(cat("SceneOptions.restitution must be in [0, 1], got ", options.restitution));
  if (!(options.erp > 0 && options.erp <= 1))
    throw InvalidInputError(cat("SceneOptions.erp must be in (0, 1], got ", options.erp));
  if (!(options.cfm >= 0) || !std::isfinite(options.cfm))
    throw InvalidInputError(cat("SceneOptions.cfm must be >= 0, got ", options.cfm));
  if (options.iterations < 1)
    throw InvalidInputError(cat("SceneOptions.iterations must be >= 1, got ", options.iterations));
  if (options.max_contacts < 1 || options.max_contacts > 256)
    throw InvalidInputError(cat("SceneOptions.max_contacts must be in [1, 256], got ", options.max_contacts));
  if (!(options.max_depth > 0) || !std::isfinite(options.max_depth))
    throw InvalidInputError(cat("SceneOptions.max_depth must be > 0, got ", options.max_depth));
  if (!(options.linear_damping >= 0 && options.linear_damping < 1) ||
      !(options.angular_damping >= 0 && options.angular_damping < 1))
    throw InvalidInputError("SceneOptions damping must be in [0, 1)");
  ode_acquire();
  ode_thread();
  Impl& s = *impl_;
  s.opt = &options_;
  s.world = dWorldCreate();
  dWorldSetGravity(s.world, options.gravity.x(), options.gravity.y(), options.gravity.z());
  dWorldSetERP(s.world, options.erp);
  dWorldSetCFM(s.world, options.cfm);
  dWorldSetQuickStepNumIterations(s.world, options.iterations);
  dWorldSetLinearDamping(s.world, options.linear_damping);
  dWorldSetAngularDamping(s.world, options.angular_damping);
  // Shallow contact layer: objects may sink 0.5 mm before ERP pushes them out, which removes the
  // jitter of resting trimesh contacts (ODE manual, "Contact surface layer").
  dWorldSetContactSurfaceLayer(s.world, 0.0005);
  dWorldSetContactMaxCorrectingVel(s.world, 0.5);
  // Bodies that have come to rest are disabled (they cost nothing and cannot drift); a contact
  // with an enabled body re-enables them.
  dWorldSetAutoDisableFlag(s.world, 1);
  dWorldSetAutoDisableLinearThreshold(s.world, 0.005);
  dWorldSetAutoDisableAngularThreshold(s.world, 0.02);
  dWorldSetAutoDisableSteps(s.world, 20);
  dWorldSetAutoDisableTime(s.world, 0);
  s.space = dHashSpaceCreate(nullptr);
  s.contacts = dJointGroupCreate(0);
  s.buffer.resize(static_cast<size_t>(options.max_contacts));
  if (options.floor) {
    s.floor = dCreatePlane(s.space, 0, 0, 1, 0);
    dGeomSetData(s.floor, s.tag(Kind::Floor, -1));
  }
}

Scene::~Scene() {
  Impl& s = *impl_;
  auto free_body = [](Impl::Body& b) {
    if (b.geom) dGeomDestroy(b.geom);
    if (b.data) dGeomTriMeshDataDestroy(b.data);
  };
  for (auto& b : s.objects) free_body(*b);
  for (auto& b : s.obstacles) free_body(*b);
  for (auto& l : s.links) dGeomDestroy(l.geom);
  if (s.floor) dGeomDestroy(s.floor);
  dJointGroupDestroy(s.contacts);
  dSpaceDestroy(s.space);
  dWorldDestroy(s.world);  // destroys the bodies
  ode_release();
}

void Scene::Impl::fill_trimesh(Body& b, const VertexRef& V, const FaceRef& F,
                               const Eigen::Vector3d& origin) {
  b.mesh_vertices = V;
  b.vertices.resize(static_cast<size_t>(V.rows()) * 3);
  for (Index i = 0; i < V.rows(); ++i)
    for (int k = 0; k < 3; ++k) b.vertices[3 * i + k] = static_cast<dReal>(V(i, k) - origin[k]);
  b.indices.resize(static_cast<size_t>(F.rows()) * 3);
  for (Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) b.indices[3 * f + k] = static_cast<dTriIndex>(F(f, k));
  b.data = dGeomTriMeshDataCreate();
  // dReal is double exactly when ODE was built with dDOUBLE (ode/precision.h); both builders take
  // the buffers by pointer and keep them, so they live in the Body.
#if defined(dDOUBLE)
  dGeomTriMeshDataBuildDouble(b.data, b.vertices.data(), 3 * sizeof(dReal),
                              static_cast<int>(V.rows()), b.indices.data(),
                              static_cast<int>(b.indices.size()), 3 * sizeof(dTriIndex));
#else
  dGeomTriMeshDataBuildSingle(b.data, b.vertices.data(), 3 * sizeof(dReal),
                              static_cast<int>(V.rows()), b.indices.data(),
                              static_cast<int>(b.indices.size()), 3 * sizeof(dTriIndex));
#endif
}

Index Scene::add_object(const std::string& name, const VertexRef& V, const FaceRef& F,
                        double density, const Eigen::Matrix4d& X_WO) {
  ode_thread();
  Impl& s = *impl_;
  if (name.empty()) throw InvalidInputError("add_object: the object needs a non-empty name");
  if (s.by_name.count(name)) throw InvalidInputError(cat("add_object: an object named '", name, "' already exists"));
  const std::string what = cat("object '", name, "'");
  check_mesh(V, F, what);
  if (!(density > 0) || !std::isfinite(density))
    throw InvalidInputError(cat(what, ": density must be positive, got ", density));
  const Eigen::Isometry3d T_WO = to_iso(X_WO, (what + " pose X_WO").c_str());
  const MassProperties mp = mesh_mass_properties(V, F);
  if (!(mp.volume > 1e-12))
    throw GeometryError(cat(what, ": the mesh encloses no positive volume (", mp.volume,
                            " m^3); it must be closed and outward-oriented"));
  auto b = std::make_unique<Impl::Body>();
  b->name = name;
  b->com = mp.center;
  b->volume = mp.volume;
  b->mass = density * mp.volume;
  // ODE needs the centre of mass at the body origin: the trimesh is stored relative to it.
  Impl::fill_trimesh(*b, V, F, mp.center);
  b->body = dBodyCreate(s.world);
  dMass m;
  const Eigen::Matrix3d I = density * mp.inertia;
  dMassSetParameters(&m, b->mass, 0, 0, 0, I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2));
  if (!dMassCheck(&m)) throw GeometryError(cat(what, ": its inertia tensor is not positive definite"));
  dBodySetMass(b->body, &m);
  b->geom = dCreateTriMesh(s.space, b->data, nullptr, nullptr, nullptr);
  dGeomSetBody(b->geom, b->body);
  const Index idx = static_cast<Index>(s.objects.size());
  dGeomSetData(b->geom, s.tag(Kind::Object, idx));
  s.by_name[name] = idx;
  s.objects.push_back(std::move(b));
  (void)T_WO;  // validated above, before any ODE state was created
  set_object_pose(idx, X_WO);
  return idx;
}

Index Scene::add_obstacle(const std::string& name, const VertexRef& V, const FaceRef& F,
                          const Eigen::Matrix4d& X_WO) {
  ode_thread();
  Impl& s = *impl_;
  const std::string what = cat("obstacle '", name, "'");
  check_mesh(V, F, what);
  const Eigen::Isometry3d T = to_iso(X_WO, (what + " pose X_WO").c_str());
  auto b = std::make_unique<Impl::Body>();
  b->name = name;
  Impl::fill_trimesh(*b, V, F, Eigen::Vector3d::Zero());
  b->geom = dCreateTriMesh(s.space, b->data, nullptr, nullptr, nullptr);
  dGeomSetPosition(b->geom, T.translation().x(), T.translation().y(), T.translation().z());
  dMatrix3 R;
  set_ode_rotation(R, T.linear());
  dGeomSetRotation(b->geom, R);
  const Index idx = static_cast<Index>(s.obstacles.size());
  dGeomSetData(b->geom, s.tag(Kind::Obstacle, idx));
  s.obstacles.push_back(std::move(b));
  return idx;
}

Index Scene::add_hand_capsule(double radius, double length) {
  if (!(radius > 0) || !std::isfinite(radius) || !(length >= 0) || !std::isfinite(length))
    throw InvalidInputError(cat("add_hand_capsule: radius must be > 0 and length >= 0, got ",
                                radius, " and ", length));
  Impl& s = *impl_;
  Impl::Link l;
  l.geom = dCreateCapsule(s.space, radius, length);
  const Index idx = static_cast<Index>(s.links.size());
  dGeomSetData(l.geom, s.tag(Kind::Hand, idx));
  s.links.push_back(l);
  return idx;
}

Index Scene::add_hand_box(const Eigen::Vector3d& size) {
  if (!size.allFinite() || size.minCoeff() <= 0)
    throw InvalidInputError("add_hand_box: every edge length must be positive and finite");
  Impl& s = *impl_;
  Impl::Link l;
  l.geom = dCreateBox(s.space, size.x(), size.y(), size.z());
  const Index idx = static_cast<Index>(s.links.size());
  dGeomSetData(l.geom, s.tag(Kind::Hand, idx));
  s.links.push_back(l);
  return idx;
}

void Scene::set_hand_poses(const std::vector<Eigen::Matrix4d>& X_WL, double dt) {
  Impl& s = *impl_;
  if (X_WL.size() != s.links.size())
    throw InvalidInputError(cat("set_hand_poses: expected ", s.links.size(), " link poses, got ", X_WL.size()));
  if (!(dt > 0) || !std::isfinite(dt)) throw InvalidInputError(cat("set_hand_poses: dt must be > 0, got ", dt));
  std::vector<Eigen::Isometry3d> poses;
  poses.reserve(X_WL.size());
  for (size_t i = 0; i < X_WL.size(); ++i)
    poses.push_back(to_iso(X_WL[i], cat("hand link ", i, " pose").c_str()));
  for (size_t i = 0; i < poses.size(); ++i) {
    Impl::Link& l = s.links[i];
    l.X_WL = poses[i];
    const Eigen::Vector3d p = poses[i].translation();
    dGeomSetPosition(l.geom, p.x(), p.y(), p.z());
    dMatrix3 R;
    set_ode_rotation(R, poses[i].linear());
    dGeomSetRotation(l.geom, R);
  }
  // Held objects follow their link exactly; their velocity is the finite difference, so that
  // whatever rests on them is carried and a released object leaves with the hand's speed.
  for (auto& b : s.objects) {
    if (b->attached_link < 0) continue;
    const Eigen::Isometry3d X_WB_old = geom_or_body_pose(dBodyGetPosition(b->body), dBodyGetRotation(b->body));
    const Eigen::Isometry3d X_WB = s.links[static_cast<size_t>(b->attached_link)].X_WL * b->X_LB;
    const Eigen::Vector3d v = (X_WB.translation() - X_WB_old.translation()) / dt;
    const Eigen::AngleAxisd aa(X_WB.linear() * X_WB_old.linear().transpose());
    const Eigen::Vector3d w = aa.axis() * aa.angle() / dt;
    dBodySetPosition(b->body, X_WB.translation().x(), X_WB.translation().y(), X_WB.translation().z());
    dMatrix3 R;
    set_ode_rotation(R, X_WB.linear());
    dBodySetRotation(b->body, R);
    dBodySetLinearVel(b->body, v.x(), v.y(), v.z());
    dBodySetAngularVel(b->body, w.x(), w.y(), w.z());
  }
}

void Scene::collide(bool with_hand, bool with_dynamics) {
  Impl& s = *impl_;
  s.with_hand = with_hand;
  s.with_dynamics = with_dynamics;
  s.hand_out = &hand_contacts_;
  if (with_hand) hand_contacts_.clear();
  if (with_dynamics) s.wake();
  dSpaceCollide(s.space, &s, &Impl::near_callback);
}

std::vector<HandContact> Scene::probe_hand_contacts() {
  ode_thread();
  collide(true, false);
  return hand_contacts_;
}

void Scene::check_object(Index object, const char* where) const {
  if (object < 0 || object >= static_cast<Index>(impl_->objects.size()))
    throw InvalidInputError(cat(where, ": object index ", object, " out of range [0, ",
                                impl_->objects.size(), ")"));
}

void Scene::attach(Index object, Index link) {
  check_object(object, "attach");
  Impl& s = *impl_;
  if (link < 0 || link >= static_cast<Index>(s.links.size()))
    throw InvalidInputError(cat("attach: hand link index ", link, " out of range [0, ", s.links.size(), ")"));
  Impl::Body& b = *s.objects[static_cast<size_t>(object)];
  const Eigen::Isometry3d X_WB = geom_or_body_pose(dBodyGetPosition(b.body), dBodyGetRotation(b.body));
  b.X_LB = s.links[static_cast<size_t>(link)].X_WL.inverse() * X_WB;
  b.attached_link = link;
  dBodyEnable(b.body);
  dBodySetKinematic(b.body);
}

void Scene::detach(Index object) {
  check_object(object, "detach");
  Impl::Body& b = *impl_->objects[static_cast<size_t>(object)];
  if (b.attached_link < 0) return;
  b.attached_link = -1;
  dBodySetDynamic(b.body);
  dBodyEnable(b.body);
}

Index Scene::attached_link(Index object) const {
  check_object(object, "attached_link");
  return impl_->objects[static_cast<size_t>(object)]->attached_link;
}

void Scene::step(double dt, int substeps) {
  if (!(dt > 0) || !std::isfinite(dt)) throw InvalidInputError(cat("step: dt must be > 0, got ", dt));
  if (substeps < 1) throw InvalidInputError(cat("step: substeps must be >= 1, got ", substeps));
  ode_thread();
  Impl& s = *impl_;
  const double h = dt / substeps;
  for (int i = 0; i < substeps; ++i) {
    collide(i == substeps - 1, true);
    // dWorldQuickStep shuffles constraints with ODE's one global random generator; giving each
    // scene its own generator state makes a replay independent of every other scene stepped in
    // the process (the synthesizer's live scene, a fresh replay): same inputs, same outcome.
    dRandSetSeed(rand_seed_);
    dWorldQuickStep(s.world, h);
    rand_seed_ = dRandGetSeed();
    dJointGroupEmpty(s.contacts);
    time_ += h;
  }
  // A kinematic body integrates its velocity during the step; snap held objects back onto their
  // link so the grasp stays exact (the velocity is kept: it is what objects resting on them feel).
  for (auto& b : s.objects) {
    if (b->attached_link < 0) continue;
    const Eigen::Isometry3d X_WB = s.links[static_cast<size_t>(b->attached_link)].X_WL * b->X_LB;
    dBodySetPosition(b->body, X_WB.translation().x(), X_WB.translation().y(), X_WB.translation().z());
    dMatrix3 R;
    set_ode_rotation(R, X_WB.linear());
    dBodySetRotation(b->body, R);
  }
  // A body that left the world (fell through the floor) would make every later query garbage.
  for (const auto& b : s.objects) {
    const dReal* p = dBodyGetPosition(b->body);
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
      throw Error(cat("step: the simulation diverged (object '", b->name, "' has a non-finite position)"));
  }
}

Eigen::Matrix4d Scene::object_pose(Index object) const {
  check_object(object, "object_pose");
  const Impl::Body& b = *impl_->objects[static_cast<size_t>(object)];
  const Eigen::Isometry3d X_WB = geom_or_body_pose(dBodyGetPosition(b.body), dBodyGetRotation(b.body));
  return (X_WB * Eigen::Translation3d(-b.com)).matrix();
}

void Scene::set_object_pose(Index object, const Eigen::Matrix4d& X_WO) {
  check_object(object, "set_object_pose");
  Impl::Body& b = *impl_->objects[static_cast<size_t>(object)];
  const Eigen::Isometry3d X_WB = to_iso(X_WO, "set_object_pose: X_WO") * Eigen::Translation3d(b.com);
  dBodySetPosition(b.body, X_WB.translation().x(), X_WB.translation().y(), X_WB.translation().z());
  dMatrix3 R;
  set_ode_rotation(R, X_WB.linear());
  dBodySetRotation(b.body, R);
  dBodySetLinearVel(b.body, 0, 0, 0);
  dBodySetAngularVel(b.body, 0, 0, 0);
  dBodyEnable(b.body);
}

Eigen::Vector3d Scene::linear_velocity(Index object) const {
  check_object(object, "linear_velocity");
  const dReal* v = dBodyGetLinearVel(impl_->objects[static_cast<size_t>(object)]->body);
  return {v[0], v[1], v[2]};
}

Eigen::Vector3d Scene::angular_velocity(Index object) const {
  check_object(object, "angular_velocity");
  const dReal* v = dBodyGetAngularVel(impl_->objects[static_cast<size_t>(object)]->body);
  return {v[0], v[1], v[2]};
}

Vertices Scene::object_vertices_world(Index object) const {
  const Eigen::Matrix4d X = object_pose(object);
  const Vertices& V = impl_->objects[static_cast<size_t>(object)]->mesh_vertices;
  Vertices out(V.rows(), 3);
  out = (V * X.topLeftCorner<3, 3>().transpose()).rowwise() + X.topRightCorner<3, 1>().transpose();
  return out;
}

double Scene::mass(Index object) const {
  check_object(object, "mass");
  return impl_->objects[static_cast<size_t>(object)]->mass;
}

double Scene::volume(Index object) const {
  check_object(object, "volume");
  return impl_->objects[static_cast<size_t>(object)]->volume;
}

Eigen::Vector3d Scene::center_of_mass(Index object) const {
  check_object(object, "center_of_mass");
  return impl_->objects[static_cast<size_t>(object)]->com;
}

const std::string& Scene::object_name(Index object) const {
  check_object(object, "object_name");
  return impl_->objects[static_cast<size_t>(object)]->name;
}

Index Scene::object_index(const std::string& name) const {
  auto it = impl_->by_name.find(name);
  return it == impl_->by_name.end() ? -1 : it->second;
}

Index Scene::n_objects() const { return static_cast<Index>(impl_->objects.size()); }
Index Scene::n_obstacles() const { return static_cast<Index>(impl_->obstacles.size()); }
Index Scene::n_hand_links() const { return static_cast<Index>(impl_->links.size()); }

}  // namespace partgrasp::physics
