// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// @file
/// Approximate graph matching by the PATH algorithm (Zaslavskiy, Bach & Vert, TPAMI 31(12),
/// 2009), the matcher of recognition (Aleotti & Caselli, §III-A), and the dense linear assignment
/// solver its Frank-Wolfe steps and final projection need.
///
/// The algorithm, its padding with isolated dummy nodes, the node-cost term (1 − α)F_λ + α⟨C, P⟩,
/// the adaptive λ steps, the skip test and the concave-descent fallback are documented in the
/// Python module partgrasp.matching; this is a port of that implementation, decision for
/// decision. The two return the same objective except where rounding sends the path down another
/// branch (rare; tests/python/test_path_cpp.py measures it), and the same matching unless several
/// are equally good. One deliberate difference: the assignment of each Frank-Wolfe step is
/// warm-started from the previous step's (same optimum, found faster; among tied optima it may
/// pick another). The final projection and linear_assignment itself use SciPy's tie rule.
///
/// Only Eigen is used. Part graphs have N ≲ 30 nodes, so everything is dense.

#include <optional>
#include <string>

#include <Eigen/Core>

#include "partgrasp/common/types.hpp"

namespace partgrasp::matching {

using Matrix = Eigen::MatrixXd;

/// @brief Solves the linear assignment problem min Σ_i cost(i, col[i]) over injective maps from
/// rows to columns (rows ≤ columns), by shortest augmenting paths with dual variables
/// (the Hungarian method in the form of Jonker–Volgenant / Crouse 2016), O(rows² · cols).
///
/// Ties are broken deterministically: rows are inserted in order 0, 1, …; in the Dijkstra scan
/// of a row the column of smallest reduced path cost is taken, and among equal costs an unassigned
/// column (which ends the augmenting path) is preferred; further ties go to the column scanned
/// first, the scan order being the same as SciPy's linear_sum_assignment (columns from last to
/// first, a scanned column replaced by the last unscanned one). On equal input the two return
/// the same assignment.
///
/// @param cost (rows, cols) finite costs, rows ≤ cols, rows ≥ 0.
/// @param maximize maximise the sum instead (the costs are negated).
/// @return col[i] for every row i.
/// @throws InvalidInputError for rows > cols or a non-finite cost (the message names the entry).
IndexVector linear_assignment(const Eigen::Ref<const Matrix>& cost, bool maximize = false);

/// @brief Dual variables and assignment carried from one square assignment to the next.
struct AssignmentState {
  Eigen::VectorXd v;     ///< column duals (empty: cold start)
  IndexVector col4row;   ///< the previous assignment (empty: cold start)
};

/// @brief linear_assignment (minimising, square) warm-started from `state`, which is updated.
///
/// This is what every Frank-Wolfe step of match_graphs does with the previous step's state: the
/// row duals are reset to u_i = min_j (cost_ij − v_j), which keeps every reduced cost
/// non-negative whatever v is (so the result is optimal for any state), previous pairs that are
/// still tight are kept and only the other rows are augmented. The optimum found is the cold
/// start's when it is unique; among tied optima it may be another.
/// @throws InvalidInputError for a non-square or non-finite cost, or a state whose col4row is
/// not a permutation (or whose v is not finite) when both have the cost's size.
IndexVector linear_assignment_warm(const Eigen::Ref<const Matrix>& cost, AssignmentState& state);

/// @brief Options of match_graphs (the keyword arguments of partgrasp.matching.match_graphs).
struct PathOptions {
  double dlambda = 0.01;          ///< first λ step after the convex problem
  double dlambda_min = 1e-4;      ///< smallest λ step
  double dlambda_max = 0.1;       ///< largest λ step
  double epsilon_lambda = 1e-8;   ///< relative change of F_λ under which a step skips (paper's ε_λ)
  double max_move = 0.5;          ///< assignment mass moved above which a step is halved, (0, 1]
  double fw_tol = 1e-3;           ///< relative Frank-Wolfe duality gap that ends a minimisation
  Index fw_max_iter = 100;        ///< Frank-Wolfe iterations allowed per λ
};

/// @brief The permutation PATH found, and how it got there (fields as partgrasp.MatchResult).
struct PathResult {
  IndexVector permutation;          ///< (n): node of B matched to node i of A, −1 = dummy
  IndexVector inverse_permutation;  ///< (m): node of A matched to node j of B, −1 = dummy
  Matrix permutation_matrix;        ///< (N, N) padded Π, N = max(n, m)
  double distance = 0;              ///< ‖A − Π B Πᵀ‖²_F on the padded matrices
  double objective = 0;             ///< (1 − α)·distance + α·Σ_i C[i, permutation[i]]
  double alpha = 0;                 ///< weight of the linear term actually used
  Matrix relaxed;                   ///< (N, N) doubly stochastic matrix before the projection
  Index iterations = 0;             ///< Frank-Wolfe iterations, the convex start included
  Index lambda_steps = 0;           ///< accepted λ steps with a minimisation
  Index lambda_skips = 0;           ///< λ steps taken without minimising (ε_λ test)
  Index lambda_retries = 0;         ///< λ steps rejected and retried with half the step
};

/// @brief F_λ^α(P) = (1 − α)[(1 − λ) F0(P) + λ F1(P)] + α⟨C, P⟩ on padded N × N matrices.
///
/// F0(P) = ‖AP − PB‖², F1(P) = c − 2 tr(Pᵀ L_A P L_B) + ⟨K, P⟩ with the Laplacians of the loop-free
/// parts and K_ij = (A_ii − B_jj)² − (d_A,i − d_B,j)²; F0 = F1 = ‖A − ΠBΠᵀ‖² on permutations (the
/// derivation is in partgrasp.matching._Problem's docstring). Inputs are not validated here
/// beyond equal square shapes: match_graphs validates.
class RelaxedProblem {
 public:
  /// @throws InvalidInputError unless a, b and cost are N × N with N ≥ 1 and alpha is finite.
  RelaxedProblem(const Matrix& a, const Matrix& b, const Matrix& cost, double alpha);

  double f0(const Matrix& p) const;
  double f1(const Matrix& p) const;
  double value(const Matrix& p, double lambda) const;
  Matrix gradient(const Matrix& p, double lambda) const;
  /// q(D) with F(P + tD) = F(P) + t⟨∇F(P), D⟩ + t² q(D) (F is quadratic in P).
  double curvature(const Matrix& d, double lambda) const;
  /// A size for relative tolerances: (‖A‖² + ‖B‖²)(1 − α) + α·ptp(C)·N, at least 1e-300.
  double scale() const { return scale_; }
  Index size() const { return a_.rows(); }
  double alpha() const { return alpha_; }
  const Matrix& a() const { return a_; }
  const Matrix& b() const { return b_; }
  const Matrix& cost() const { return cost_; }
  const Matrix& la() const { return la_; }  ///< L_A = D_A − A° (loop-free Laplacian)
  const Matrix& lb() const { return lb_; }
  const Matrix& k1() const { return k1_; }  ///< the linear part K of F1
  double c1() const { return c1_; }         ///< the constant ‖L_A‖² + ‖L_B‖² of F1

 private:
  Matrix a_, b_, cost_, la_, lb_, k1_;
  double alpha_, c1_, scale_;
};

/// @brief Matches graph A to graph B by PATH (see partgrasp.matching.match_graphs).
///
/// Validation follows partgrasp.matching with the same messages: A and B square, non-empty,
/// finite, non-negative and symmetric up to a relative 1e-9 (then symmetrised); C (n, m) and
/// finite; alpha in [0, 1] (default 0.5 with C, 0 without; alpha > 0 without C is an error);
/// options positive and finite, dlambda_min ≤ dlambda ≤ dlambda_max ≤ 1, max_move ≤ 1.
/// Deterministic.
///
/// @throws InvalidInputError naming the argument (and the entry) at fault.
PathResult match_graphs(const Eigen::Ref<const Matrix>& A, const Eigen::Ref<const Matrix>& B,
                        const std::optional<Matrix>& C = std::nullopt,
                        std::optional<double> alpha = std::nullopt,
                        const PathOptions& options = PathOptions());

/// @brief Python-repr-like text of a double ("1.0", "-0.1", "nan", "inf", "1e-05"): the shortest
/// decimal that reads back as the same double. Error messages use it so that they read the same
/// as partgrasp.matching's.
std::string format_double(double x);

}  // namespace partgrasp::matching
