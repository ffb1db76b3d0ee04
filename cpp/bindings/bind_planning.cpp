// SPDX-License-Identifier: BSD-3-Clause
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "partgrasp/hand/barrett_hand.hpp"
#include "partgrasp/planning/motion_planner.hpp"
#include "partgrasp/planning/wam.hpp"
#include "partgrasp/planning/wam_world.hpp"
#include "pose_utils.hpp"

namespace partgrasp::bindings {

using namespace partgrasp::planning;
using PoseIn = Eigen::Ref<const Eigen::MatrixXd>;
using RowPath = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

namespace {

// Joint vectors arrive as any 1-D float array; a wrong length is an InvalidInputError naming
// the argument rather than pybind11's generic TypeError.
JointVector to_joints(const Eigen::Ref<const Eigen::VectorXd>& v, const char* what) {
  if (v.size() != kWamDof) {
    throw InvalidInputError(detail::cat(what, ": expected ", kWamDof, " joint values, got ", v.size()));
  }
  JointVector q = v;
  WamArm::check_finite(q, what);
  return q;
}

HandJoints to_hand(const Eigen::Ref<const Eigen::VectorXd>& v) {
  if (v.size() != 4) {
    throw InvalidInputError(detail::cat("hand joints: expected 4 values (spread, θ1, θ2, θ3), got ", v.size()));
  }
  return v;
}

RowPath solutions_matrix(const std::vector<JointVector>& s) {
  RowPath out(static_cast<Eigen::Index>(s.size()), kWamDof);
  for (std::size_t i = 0; i < s.size(); ++i) out.row(static_cast<Eigen::Index>(i)) = s[i].transpose();
  return out;
}

}  // namespace

void bind_planning(py::module_ m) {
  m.attr("N_JOINTS") = kWamDof;
  m.attr("PALM_Z") = hand::PALM_Z;
  m.attr("SHOULDER_HEIGHT") = WamArm::kShoulderHeight;

  py::class_<WamArm>(m, "WamArm", "Barrett WAM 7-DoF kinematics (DH, Spong convention).")
      .def(py::init([](const PoseIn& X) { return WamArm(to_isometry(X, "WamArm: X_WB")); }),
           py::arg_v("X_WB", Matrix4::Identity(), "numpy.eye(4)"))
      .def_static("lower_limits", [] { return Eigen::VectorXd(WamArm::lower_limits()); })
      .def_static("upper_limits", [] { return Eigen::VectorXd(WamArm::upper_limits()); })
      .def_static("home", [] { return Eigen::VectorXd(WamArm::home()); })
      .def_static("ready", [] { return Eigen::VectorXd(WamArm::ready()); })
      .def_static("dh_table", [] {
        RowPath t(kWamDof, 3);
        for (int i = 0; i < kWamDof; ++i) t.row(i) << WamArm::dh()[i].a, WamArm::dh()[i].alpha, WamArm::dh()[i].d;
        return t;
      }, "Rows (a, α, d) of the DH table.")
      .def_property_readonly("X_WB", [](const WamArm& a) { return to_matrix(a.base_pose()); })
      .def("fk", [](const WamArm& a, const Eigen::Ref<const Eigen::VectorXd>& q) {
             return to_matrix(a.fk(to_joints(q, "fk: q")));
           }, py::arg("q"), "X_WH (= X_W7) for configuration q.")
      .def("link_frames", [](const WamArm& a, const Eigen::Ref<const Eigen::VectorXd>& q) {
             std::vector<Matrix4> out;
             for (const auto& X : a.link_frames(to_joints(q, "link_frames: q"))) out.push_back(to_matrix(X));
             return out;
           }, py::arg("q"), "X_W0 .. X_W7.")
      .def("jacobian", [](const WamArm& a, const Eigen::Ref<const Eigen::VectorXd>& q) {
             return Eigen::MatrixXd(a.jacobian(to_joints(q, "jacobian: q")));
           }, py::arg("q"))
      .def("within_limits", [](const WamArm& a, const Eigen::Ref<const Eigen::VectorXd>& q) {
             return a.within_limits(to_joints(q, "within_limits: q"));
           }, py::arg("q"));

  py::class_<IkRequest>(m, "IkRequest", "Options of solve_ik.")
      .def(py::init<>())
      .def_property("X_WH", [](const IkRequest& r) { return to_matrix(r.X_WH); },
                    [](IkRequest& r, const PoseIn& X) { r.X_WH = to_isometry(X, "IkRequest.X_WH"); })
      .def_property("initial", [](const IkRequest& r) { return r.initial; },
                    [](IkRequest& r, const Eigen::VectorXd& v) { r.initial = v; })
      .def_readwrite("max_solutions", &IkRequest::max_solutions)
      .def_readwrite("restarts", &IkRequest::restarts)
      .def_readwrite("max_iterations", &IkRequest::max_iterations)
      .def_readwrite("position_tolerance", &IkRequest::position_tolerance)
      .def_readwrite("orientation_tolerance", &IkRequest::orientation_tolerance)
      .def_readwrite("damping", &IkRequest::damping)
      .def_readwrite("distinct", &IkRequest::distinct)
      .def_readwrite("seed", &IkRequest::seed);

  py::class_<IkResult>(m, "IkResult", "Distinct IK solutions, closest to `initial` first.")
      .def_property_readonly("solutions", [](const IkResult& r) { return solutions_matrix(r.solutions); })
      .def_readonly("attempts", &IkResult::attempts)
      .def_readonly("converged", &IkResult::converged)
      .def_readonly("seconds", &IkResult::seconds)
      .def("success", &IkResult::success);

  m.def("solve_ik", [](const WamArm& arm, const IkRequest& r) { return solve_ik(arm, r); },
        py::arg("arm"), py::arg("request"), py::call_guard<py::gil_scoped_release>(),
        "Damped-least-squares IK with joint limits and random restarts.");

  py::enum_<PlanStatus>(m, "PlanStatus", "Outcome of a motion query.")
      .value("success", PlanStatus::Success)
      .value("no_ik", PlanStatus::NoIk)
      .value("invalid_start", PlanStatus::InvalidStart)
      .value("invalid_goal", PlanStatus::InvalidGoal)
      .value("no_path", PlanStatus::NoPath)
      .value("timeout", PlanStatus::Timeout);

  m.def("hand_shapes", [](const Eigen::Ref<const Eigen::VectorXd>& j) { return hand_shapes(to_hand(j)); },
        py::arg("joints"), "Collision shapes of the hand in H for (spread, θ1, θ2, θ3).");
  m.def("open_hand", []() { return Eigen::VectorXd(open_hand()); },
        "The open hand the arm moves with when empty: spread 0, proximal links upright (pi/2).");
  m.def("wam_link_shapes", &wam_link_shapes, "Collision shapes of links 0..7 in their DH frames.");

  py::class_<WamWorld>(m, "WamWorld", "The WAM and its hand in an FCL collision world.")
      .def(py::init([](const PoseIn& X, bool floor) { return std::make_unique<WamWorld>(to_isometry(X, "WamWorld: X_WB"), floor); }),
           py::arg_v("X_WB", Matrix4::Identity(), "numpy.eye(4)"), py::arg("with_floor") = true)
      .def_property_readonly("arm", &WamWorld::arm, py::return_value_policy::reference_internal)
      .def_property_readonly("collision", py::overload_cast<>(&WamWorld::world),
                             py::return_value_policy::reference_internal)
      .def_property_readonly("hand_link", &WamWorld::hand_link)
      .def_property_readonly("n_checks", &WamWorld::n_checks,
                             "Configurations tested by is_valid (and everything built on it) so far.")
      .def("add_mesh", [](WamWorld& w, const std::string& name, const VertexRef& v, const FaceRef& f,
                          const PoseIn& X) { return w.add_mesh(name, v, f, to_isometry(X, "add_mesh: X_WO")); },
           py::arg("name"), py::arg("vertices"), py::arg("faces"), py::arg("X_WO"))
      .def("add_box", [](WamWorld& w, const std::string& name, const Eigen::Vector3d& size, const PoseIn& X) {
             return w.add_box(name, size, to_isometry(X, "add_box: X_WO"));
           }, py::arg("name"), py::arg("size"), py::arg("X_WO"))
      .def("set_hand_joints", [](WamWorld& w, const Eigen::Ref<const Eigen::VectorXd>& j) { w.set_hand_joints(to_hand(j)); },
           py::arg("joints"))
      .def_property_readonly("hand_joints", [](const WamWorld& w) { return Eigen::VectorXd(w.hand_joints()); })
      .def("set_configuration", [](WamWorld& w, const Eigen::Ref<const Eigen::VectorXd>& q) {
             w.set_configuration(to_joints(q, "set_configuration: q"));
           }, py::arg("q"))
      .def("is_valid", [](WamWorld& w, const Eigen::Ref<const Eigen::VectorXd>& q) {
             return w.is_valid(to_joints(q, "is_valid: q"));
           }, py::arg("q"), "Within the joint limits and collision-free.")
      .def("contacts", [](WamWorld& w, const Eigen::Ref<const Eigen::VectorXd>& q) {
             return w.contacts(to_joints(q, "contacts: q"));
           }, py::arg("q"))
      .def("clearance", [](WamWorld& w, const Eigen::Ref<const Eigen::VectorXd>& q) {
             return w.clearance(to_joints(q, "clearance: q"));
           }, py::arg("q"))
      .def("attach", &WamWorld::attach, py::arg("object"))
      .def("detach", &WamWorld::detach, py::arg("object"))
      .def("set_hand_object_allowed", &WamWorld::set_hand_object_allowed, py::arg("object"), py::arg("allowed"))
      .def("hand_free", [](const WamWorld& w, const PoseIn& X, const Eigen::Ref<const Eigen::VectorXd>& j,
                           const std::vector<int>& ignore) {
             return w.hand_free(to_isometry(X, "hand_free: X_WH"), to_hand(j), ignore);
           }, py::arg("X_WH"), py::arg("joints"), py::arg("ignore") = std::vector<int>{},
           "The hand alone (no arm) at X_WH with these joints touches no scene object outside `ignore`.")
      .def("first_invalid", [](WamWorld& w, const Eigen::Ref<const Eigen::MatrixXd>& path, double res) {
             return w.first_invalid(path, res);
           }, py::arg("path"), py::arg("resolution"), py::call_guard<py::gil_scoped_release>(),
           "Index of the first invalid segment of a (k, 7) path, -1 when all are valid.")
      .def("solve_ik", [](WamWorld& w, const IkRequest& r) {
             return solve_ik(w.arm(), r, [&w](const JointVector& q) { return w.is_valid(q); });
           }, py::arg("request"), py::call_guard<py::gil_scoped_release>(),
           "solve_ik keeping only collision-free solutions.");

  py::class_<MotionRequest>(m, "MotionRequest", "RRTConnect between two configurations.")
      .def(py::init<>())
      .def_property("start", [](const MotionRequest& r) { return Eigen::VectorXd(r.start); },
                    [](MotionRequest& r, const Eigen::Ref<const Eigen::VectorXd>& q) { r.start = to_joints(q, "MotionRequest.start"); })
      .def_property("goal", [](const MotionRequest& r) { return Eigen::VectorXd(r.goal); },
                    [](MotionRequest& r, const Eigen::Ref<const Eigen::VectorXd>& q) { r.goal = to_joints(q, "MotionRequest.goal"); })
      .def_property("goals", [](const MotionRequest& r) { return solutions_matrix(r.goals); },
                    [](MotionRequest& r, const Eigen::Ref<const Eigen::MatrixXd>& G) {
                      if (G.size() != 0 && G.cols() != kWamDof) {
                        throw InvalidInputError(detail::cat("MotionRequest.goals: expected (k, ", kWamDof,
                                                            ") joint values, got (", G.rows(), ", ", G.cols(), ")"));
                      }
                      std::vector<JointVector> goals;
                      for (Eigen::Index k = 0; k < G.rows(); ++k) {
                        goals.push_back(to_joints(G.row(k).transpose(), "MotionRequest.goals"));
                      }
                      r.goals = std::move(goals);
                    },
                    "Alternative goals (k, 7); when not empty `goal` is ignored and the path ends at "
                    "whichever is reached (MotionResult.goal_index).")
      .def_readwrite("time_limit", &MotionRequest::time_limit)
      .def_readwrite("max_checks", &MotionRequest::max_checks,
                     "RRTConnect's budget in configuration checks (0: none); load-independent.")
      .def_readwrite("simplify_time", &MotionRequest::simplify_time)
      .def_readwrite("simplify_rounds", &MotionRequest::simplify_rounds)
      .def_readwrite("resolution", &MotionRequest::resolution)
      .def_readwrite("seed", &MotionRequest::seed);

  py::class_<MotionResult>(m, "MotionResult", "Status, path (k, 7) and timings of a motion query.")
      .def_readonly("status", &MotionResult::status)
      .def_property_readonly("path", [](const MotionResult& r) { return RowPath(r.path); })
      .def_readonly("message", &MotionResult::message)
      .def_readonly("seconds_plan", &MotionResult::seconds_plan)
      .def_readonly("seconds_simplify", &MotionResult::seconds_simplify)
      .def_readonly("seconds_check", &MotionResult::seconds_check)
      .def_readonly("raw_waypoints", &MotionResult::raw_waypoints)
      .def_readonly("dense_check_ok", &MotionResult::dense_check_ok)
      .def_readonly("goal_index", &MotionResult::goal_index)
      .def_readonly("checks", &MotionResult::checks)
      .def("success", &MotionResult::success);

  py::class_<PoseRequest>(m, "PoseRequest", "Plan to a hand pose through collision-free IK.")
      .def(py::init<>())
      .def_property("start", [](const PoseRequest& r) { return Eigen::VectorXd(r.start); },
                    [](PoseRequest& r, const Eigen::Ref<const Eigen::VectorXd>& q) { r.start = to_joints(q, "PoseRequest.start"); })
      .def_property("X_WH", [](const PoseRequest& r) { return to_matrix(r.X_WH); },
                    [](PoseRequest& r, const PoseIn& X) { r.X_WH = to_isometry(X, "PoseRequest.X_WH"); })
      .def_readwrite("ik", &PoseRequest::ik)
      .def_readwrite("motion", &PoseRequest::motion);

  py::class_<CartesianRequest>(m, "CartesianRequest", "A straight-line hand motion.")
      .def(py::init<>())
      .def_property("start", [](const CartesianRequest& r) { return Eigen::VectorXd(r.start); },
                    [](CartesianRequest& r, const Eigen::Ref<const Eigen::VectorXd>& q) { r.start = to_joints(q, "CartesianRequest.start"); })
      .def_property("X_WH_goal", [](const CartesianRequest& r) { return to_matrix(r.X_WH_goal); },
                    [](CartesianRequest& r, const PoseIn& X) { r.X_WH_goal = to_isometry(X, "CartesianRequest.X_WH_goal"); })
      .def_readwrite("step", &CartesianRequest::step)
      .def_readwrite("max_joint_step", &CartesianRequest::max_joint_step)
      .def_readwrite("resolution", &CartesianRequest::resolution);

  m.def("plan_motion", &plan_motion, py::arg("world"), py::arg("request"),
        py::call_guard<py::gil_scoped_release>(), "RRTConnect + simplification + dense re-check.");
  m.def("plan_to_pose", &plan_to_pose, py::arg("world"), py::arg("request"),
        py::call_guard<py::gil_scoped_release>(), "Collision-free IK, then plan_motion to each solution.");
  m.def("plan_cartesian", &plan_cartesian, py::arg("world"), py::arg("request"),
        py::call_guard<py::gil_scoped_release>(), "Straight-line hand motion by IK along the line.");
}

}  // namespace partgrasp::bindings
