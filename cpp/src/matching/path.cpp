// SPDX-License-Identifier: BSD-3-Clause
// PATH graph matching (Zaslavskiy, Bach & Vert 2009), ported from partgrasp/matching.py.
//
// The Python module documents the algorithm and every choice the paper leaves open; this file
// follows it step for step (the comments name the step). What is new here is only how the work
// is done: one workspace of N × N matrices is allocated per match and reused by every
// Frank-Wolfe iteration, and products with a permutation matrix are gathers, not products.
#include "partgrasp/matching/path.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <utility>

#include "partgrasp/common/errors.hpp"

namespace partgrasp::matching {

using detail::cat;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Relative asymmetry tolerated in an adjacency matrix (then symmetrised): weights computed in
// floating point are symmetric only up to rounding (matching.py's _SYMMETRY_RTOL).
constexpr double kSymmetryRtol = 1e-9;

}  // namespace

// ---------------------------------------------------------------------------------------------
// Messages

std::string format_double(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  if (x == 0) return std::signbit(x) ? "-0.0" : "0.0";
  // Shortest round-trip significand, then Python's repr layout: positional for decimal exponents
  // in [-4, 16), scientific otherwise (with at least two exponent digits, as printf writes).
  char buf[64];
  int digits = 1;
  for (; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*e", digits - 1, x);
    if (std::strtod(buf, nullptr) == x) break;
  }
  const char* e = std::strchr(buf, 'e');
  const int exponent = std::atoi(e + 1);
  if (exponent < -4 || exponent >= 16) {
    std::string mantissa(static_cast<const char*>(buf), e);
    if (mantissa.find('.') != std::string::npos) {
      while (mantissa.back() == '0') mantissa.pop_back();
      if (mantissa.back() == '.') mantissa.pop_back();
    }
    return mantissa + e;
  }
  const int decimals = std::max(digits - 1 - exponent, 0);
  std::snprintf(buf, sizeof buf, "%.*f", decimals, x);
  std::string out(buf);
  if (decimals == 0) out += ".0";
  return out;
}

// ---------------------------------------------------------------------------------------------
// Linear assignment: shortest augmenting paths (Crouse, "On implementing 2D rectangular
// assignment algorithms", IEEE TAES 52(4), 2016, the pseudocode of §IV; the same algorithm as
// SciPy's linear_sum_assignment). Each row in turn is joined to the matching by a Dijkstra search
// over reduced costs cost(i, j) − u_i − v_j ≥ 0; the duals are then updated so that the reduced
// costs stay non-negative and are zero on the matching (complementary slackness), which proves
// the result optimal.

namespace {

class Assignment {
 public:
  explicit Assignment(Index cols)
      : v_(cols), shortest_(cols), path_(cols), row4col_(cols), scanned_col_(cols),
        remaining_(cols) {}

  // The duals of a warm start (linear_assignment_warm): any v is valid, u is recomputed.
  void set_duals(const Eigen::VectorXd& v) {
    for (Index j = 0; j < static_cast<Index>(v_.size()); ++j) v_[j] = v(j);
    u_.assign(v_.size(), 0.0);
  }
  void get_duals(Eigen::VectorXd& v) const {
    v.resize(static_cast<Index>(v_.size()));
    for (Index j = 0; j < v.size(); ++j) v(j) = v_[j];
  }

  // `cost` is row-major: row i is cost[i * cols, (i + 1) * cols), read contiguously by the scan.
  //
  // With `warm`, the column duals v and the assignment in `col4row` (a permutation, rows = cols)
  // are those of a previous call on a nearby matrix (consecutive Frank-Wolfe gradients). The row
  // duals are reset to u_i = min_j (cost_ij − v_j), which makes every reduced cost non-negative
  // whatever v is, so the warm start cannot make the result wrong, only the search longer; the
  // previous pairs that are still tight (reduced cost exactly 0) are kept, and only the other
  // rows are augmented. When the optimum is unique the result is the cold start's; among several
  // optimal assignments it may be another one.
  void solve(Index rows, Index cols, const double* cost, IndexVector& col4row, bool warm = false) {
    scanned_row_.assign(rows, 0);
    std::fill(row4col_.begin(), row4col_.end(), -1);
    if (warm && rows == cols && col4row.size() == rows && static_cast<Index>(u_.size()) == rows) {
      for (Index i = 0; i < rows; ++i) {
        const double* row = cost + i * cols;
        double best = kInf;
        for (Index j = 0; j < cols; ++j) best = std::min(best, row[j] - v_[j]);
        u_[i] = best;
        const Index j = col4row(i);
        if (row[j] - v_[j] == best) {
          row4col_[j] = i;
        } else {
          col4row(i) = -1;
        }
      }
    } else {
      col4row.setConstant(rows, -1);
      u_.assign(rows, 0.0);
      std::fill(v_.begin(), v_.end(), 0.0);
    }
    for (Index current = 0; current < rows; ++current) {
      if (col4row(current) >= 0) continue;  // kept from the warm start
      // Dijkstra from `current` until an unassigned column (the sink) is reached.
      std::fill(scanned_row_.begin(), scanned_row_.end(), 0);
      std::fill(scanned_col_.begin(), scanned_col_.end(), 0);
      std::fill(shortest_.begin(), shortest_.end(), kInf);
      // The scan order decides ties: columns from last to first, a taken column replaced by
      // the last one still unscanned (as SciPy, so that both give the same answer).
      Index n_remaining = cols;
      for (Index k = 0; k < cols; ++k) remaining_[k] = cols - 1 - k;
      double min_value = 0;
      Index i = current, sink = -1;
      while (sink < 0) {
        scanned_row_[i] = 1;
        Index best = -1;
        double lowest = kInf;
        const double* row = cost + i * cols;
        for (Index k = 0; k < n_remaining; ++k) {
          const Index j = remaining_[k];
          const double reduced = min_value + row[j] - u_[i] - v_[j];
          if (reduced < shortest_[j]) {
            path_[j] = i;
            shortest_[j] = reduced;
          }
          // Prefer a free column among equals: it ends the path now.
          if (shortest_[j] < lowest || (shortest_[j] == lowest && row4col_[j] < 0)) {
            lowest = shortest_[j];
            best = k;
          }
        }
        // Finite costs keep every reduced cost finite, so a column is always found.
        min_value = lowest;
        const Index j = remaining_[best];
        scanned_col_[j] = 1;
        remaining_[best] = remaining_[--n_remaining];
        if (row4col_[j] < 0) {
          sink = j;
        } else {
          i = row4col_[j];
        }
      }
      // Dual update over the scanned rows and columns.
      u_[current] += min_value;
      for (Index r = 0; r < rows; ++r)
        if (scanned_row_[r] && r != current) u_[r] += min_value - shortest_[col4row[r]];
      for (Index j = 0; j < cols; ++j)
        if (scanned_col_[j]) v_[j] -= min_value - shortest_[j];
      // Augment along the path back to `current`.
      for (Index j = sink;;) {
        const Index r = path_[j];
        row4col_[j] = r;
        std::swap(col4row[r], j);
        if (r == current) break;
      }
    }
  }

 private:
  std::vector<double> u_, v_, shortest_;
  std::vector<Index> path_, row4col_;
  std::vector<char> scanned_row_, scanned_col_;
  std::vector<Index> remaining_;
};

void check_finite(const Eigen::Ref<const Matrix>& cost) {
  for (Index i = 0; i < cost.rows(); ++i)
    for (Index j = 0; j < cost.cols(); ++j)
      if (!std::isfinite(cost(i, j)))
        throw InvalidInputError(
            cat("cost must be finite; cost[", i, ", ", j, "] is ", format_double(cost(i, j))));
}

}  // namespace

IndexVector linear_assignment(const Eigen::Ref<const Matrix>& cost, bool maximize) {
  const Index rows = cost.rows(), cols = cost.cols();
  if (rows > cols)
    throw InvalidInputError(cat("cost must have at most as many rows as columns, got shape (",
                                rows, ", ", cols, ")"));
  check_finite(cost);
  // Column-major storage of the transpose is the row-major layout the solver scans.
  const Matrix transposed = maximize ? Matrix(-cost.transpose()) : Matrix(cost.transpose());
  IndexVector out;
  Assignment solver(cols);
  solver.solve(rows, cols, transposed.data(), out);
  return out;
}

IndexVector linear_assignment_warm(const Eigen::Ref<const Matrix>& cost, AssignmentState& state) {
  const Index n = cost.rows();
  if (cost.cols() != n)
    throw InvalidInputError(cat("a warm-started assignment needs a square cost, got shape (", n,
                                ", ", cost.cols(), ")"));
  check_finite(cost);
  const bool warm = state.v.size() == n && state.col4row.size() == n;
  if (warm) {
    // Only a permutation can be kept; anything else starts cold.
    std::vector<char> seen(n, 0);
    for (Index i = 0; i < n; ++i) {
      const Index j = state.col4row(i);
      if (j < 0 || j >= n || seen[j] || !std::isfinite(state.v(j)))
        throw InvalidInputError(cat("state.col4row must be a permutation and state.v finite; "
                                    "entry ", i, " is not"));
      seen[j] = 1;
    }
  }
  const Matrix transposed = cost.transpose();
  Assignment solver(n);
  if (warm) solver.set_duals(state.v);
  solver.solve(n, n, transposed.data(), state.col4row, warm);
  solver.get_duals(state.v);
  return state.col4row;
}

// ---------------------------------------------------------------------------------------------
// The relaxed problem (matching.py's _Problem; its docstring derives F1 = F0 on permutations).

RelaxedProblem::RelaxedProblem(const Matrix& a, const Matrix& b, const Matrix& cost, double alpha)
    : a_(a), b_(b), cost_(cost), alpha_(alpha) {
  const Index n = a.rows();
  if (n < 1 || a.cols() != n || b.rows() != n || b.cols() != n || cost.rows() != n ||
      cost.cols() != n)
    throw InvalidInputError(cat("RelaxedProblem needs N x N matrices a, b and cost with N >= 1, "
                                "got a (", a.rows(), ", ", a.cols(), "), b (", b.rows(), ", ",
                                b.cols(), "), cost (", cost.rows(), ", ", cost.cols(), ")"));
  if (!std::isfinite(alpha))
    throw InvalidInputError(cat("alpha must be finite, got ", format_double(alpha)));
  Matrix a_off = a, b_off = b;
  a_off.diagonal().setZero();
  b_off.diagonal().setZero();
  const Eigen::VectorXd deg_a = a_off.rowwise().sum(), deg_b = b_off.rowwise().sum();
  la_ = -a_off;
  la_.diagonal() += deg_a;
  lb_ = -b_off;
  lb_.diagonal() += deg_b;
  c1_ = la_.squaredNorm() + lb_.squaredNorm();
  k1_.resize(n, n);
  for (Index j = 0; j < n; ++j)
    for (Index i = 0; i < n; ++i) {
      const double loop = a(i, i) - b(j, j), degree = deg_a(i) - deg_b(j);
      k1_(i, j) = loop * loop - degree * degree;
    }
  const double ptp = n > 0 ? cost.maxCoeff() - cost.minCoeff() : 0.0;
  scale_ = std::max((a.squaredNorm() + b.squaredNorm()) * (1.0 - alpha) +
                        alpha * ptp * static_cast<double>(n),
                    1e-300);
}

double RelaxedProblem::f0(const Matrix& p) const {
  const Matrix r = a_ * p - p * b_;
  return r.squaredNorm();
}

double RelaxedProblem::f1(const Matrix& p) const {
  const Matrix m = la_ * p * lb_;
  return c1_ - 2.0 * m.cwiseProduct(p).sum() + k1_.cwiseProduct(p).sum();
}

double RelaxedProblem::value(const Matrix& p, double lambda) const {
  const double edge = lambda > 0 ? (1.0 - lambda) * f0(p) + lambda * f1(p) : f0(p);
  return (1.0 - alpha_) * edge + alpha_ * cost_.cwiseProduct(p).sum();
}

Matrix RelaxedProblem::gradient(const Matrix& p, double lambda) const {
  // ∇F0 = 2(A R − R B), R = AP − PB; ∇F1 = −4 L_A P L_B + K (A, B, L symmetric).
  const Matrix r = a_ * p - p * b_;
  Matrix g = (1.0 - lambda) * 2.0 * (a_ * r - r * b_);
  if (lambda > 0) g += lambda * (k1_ - 4.0 * (la_ * p * lb_));
  return (1.0 - alpha_) * g + alpha_ * cost_;
}

double RelaxedProblem::curvature(const Matrix& d, double lambda) const {
  const Matrix r = a_ * d - d * b_;
  double q = (1.0 - lambda) * r.squaredNorm();
  if (lambda > 0) q -= lambda * 2.0 * (la_ * d * lb_).cwiseProduct(d).sum();
  return (1.0 - alpha_) * q;
}

// ---------------------------------------------------------------------------------------------
// The solver: Frank-Wolfe on F_λ with a reusable workspace.

namespace {

class Solver {
 public:
  explicit Solver(const RelaxedProblem& prob)
      : prob_(prob), n_(prob.size()), lap_(prob.size()), inv_(prob.size()) {
    for (Matrix* m : {&g_, &r_, &m_, &rs_, &ms_, &t_, &s_}) m->resize(n_, n_);
  }

  // R = AP − PB and M = L_A P L_B at P, the two products every quantity below is made of:
  // F0 = ‖R‖², F1 = c1 − 2⟨M, P⟩ + ⟨K, P⟩, ∇F0 = 2(AR − RB), ∇F1 = K − 4M.
  void sync(const Matrix& p) {
    r_.noalias() = prob_.a() * p;
    r_.noalias() -= p * prob_.b();
    t_.noalias() = prob_.la() * p;
    m_.noalias() = t_ * prob_.lb();
  }
  double f0() const { return r_.squaredNorm(); }
  double f1(const Matrix& p) const {
    return prob_.c1() - 2.0 * m_.cwiseProduct(p).sum() + prob_.k1().cwiseProduct(p).sum();
  }

  // g_ = ∇F_λ(P) from the synced R and M (matching.py's _Problem.gradient).
  void gradient(double lambda) {
    const double alpha = prob_.alpha();
    g_.noalias() = prob_.a() * r_;
    g_.noalias() -= r_ * prob_.b();
    g_ *= (1.0 - lambda) * 2.0;
    if (lambda > 0) g_ += lambda * (prob_.k1() - 4.0 * m_);
    g_ = (1.0 - alpha) * g_ + alpha * prob_.cost();
  }

  // The Frank-Wolfe vertex: an assignment on the gradient, warm-started from the previous one
  // (consecutive gradients differ little), which saves a third of the time at N = 12-20.
  void assign(const Matrix& cost) {
    lap_cost_ = cost.transpose();  // row-major for the assignment's scans
    lap_.solve(n_, n_, lap_cost_.data(), cols_, /*warm=*/true);
  }

  static void to_matrix(const IndexVector& cols, Matrix& out) {
    out.setZero(cols.size(), cols.size());
    for (Index i = 0; i < cols.size(); ++i) out(i, cols(i)) = 1.0;
  }

  // ⟨X, S⟩ for the permutation S of cols_.
  double at_vertex(const Matrix& x) const {
    double s = 0;
    for (Index i = 0; i < n_; ++i) s += x(i, cols_(i));
    return s;
  }

  // Frank-Wolfe from p (in place); returns the iterations used (matching.py's _frank_wolfe).
  // On return R and M are those of the returned p.
  //
  // Every product with the vertex S is a gather (AS: columns of A permuted, SB: rows of B
  // permuted), and R, M are updated along the segment instead of recomputed, because they are
  // linear in P: R(P + tD) = R + t(R_S − R). So an iteration costs three N × N products (AR, RB
  // for the gradient, L_A S · L_B for M_S) and one assignment, not the ten of a direct
  // evaluation; the curvature along D = S − P is then O(N²):
  //   ‖AD − DB‖² = ‖R_S − R‖²,  ⟨L_A D L_B, D⟩ = ⟨M_S − M, S − P⟩.
  // R and M are recomputed from P at every call, so the updates' rounding cannot accumulate
  // over more than fw_max_iter iterations.
  Index frank_wolfe(Matrix& p, double lambda, double tol, Index max_iter) {
    sync(p);
    const Index iterations = fw_loop(p, lambda, tol, max_iter);
    if (lambda <= 0) sync(p);  // M is not followed at λ = 0
    return iterations;
  }

  // The Frank-Wolfe gap ⟨∇F_λ(P), P − S⟩ at the synced P and its vertex S (in cols_), ties
  // broken toward `prefer` by a tilt far below the gradient's scale (matching.py's _fw_gap).
  double fw_gap(const Matrix& p, double lambda, const Matrix* prefer = nullptr) {
    gradient(lambda);
    if (prefer) {
      const double tilt = 1e-9 * std::max(g_.cwiseAbs().maxCoeff(), 1e-300);
      s_ = g_ - tilt * *prefer;
      assign(s_);
    } else {
      assign(g_);
    }
    return g_.cwiseProduct(p).sum() - at_vertex(g_);
  }

  // The permutation nearest to P: argmax_Π ⟨P, Π⟩.
  IndexVector project(const Matrix& p) {
    IndexVector out;
    lap_cost_ = -p.transpose();
    Assignment(n_).solve(n_, n_, lap_cost_.data(), out);  // cold: SciPy's tie rule
    return out;
  }

  const IndexVector& cols() const { return cols_; }

 private:
  Index fw_loop(Matrix& p, double lambda, double tol, Index max_iter) {
    const double threshold = tol * prob_.scale();
    const double alpha = prob_.alpha();
    for (Index it = 1; it <= max_iter; ++it) {
      gradient(lambda);
      assign(g_);
      // slope = ⟨g, S − P⟩ ≤ 0: minus the duality gap.
      const double slope = at_vertex(g_) - g_.cwiseProduct(p).sum();
      if (-slope <= threshold) return it;
      for (Index i = 0; i < n_; ++i) inv_(cols_(i)) = i;
      // R_S = AS − SB: (AS)_ij = A(i, inv_j), (SB)_ij = B(cols_i, j).
      for (Index j = 0; j < n_; ++j)
        for (Index i = 0; i < n_; ++i)
          rs_(i, j) = prob_.a()(i, inv_(j)) - prob_.b()(cols_(i), j);
      double q = (1.0 - lambda) * (rs_ - r_).squaredNorm();
      if (lambda > 0) {
        // M_S = (L_A S) L_B, L_A S gathered.
        for (Index j = 0; j < n_; ++j) t_.col(j) = prob_.la().col(inv_(j));
        ms_.noalias() = t_ * prob_.lb();
        s_ = ms_ - m_;
        q -= lambda * 2.0 * (at_vertex(s_) - s_.cwiseProduct(p).sum());
      }
      q *= 1.0 - alpha;
      double t;
      if (q > 0) {
        t = std::min(1.0, -slope / (2.0 * q));  // the parabola's minimum, clipped
      } else {
        t = slope + q < 0 ? 1.0 : 0.0;  // concave or linear along D: best at an end point
      }
      if (t <= 0.0) return it;
      if (t == 1.0) {
        to_matrix(cols_, p);  // exactly the vertex: no rounding drift off the polytope
        r_ = rs_;
        if (lambda > 0) m_ = ms_;
      } else {
        // P + t(S − P), entry by entry as matching.py computes it.
        for (Index j = 0; j < n_; ++j)
          for (Index i = 0; i < n_; ++i) p(i, j) += t * ((cols_(i) == j ? 1.0 : 0.0) - p(i, j));
        r_ += t * (rs_ - r_);
        if (lambda > 0) m_ += t * s_;
      }
    }
    return max_iter;
  }

  const RelaxedProblem& prob_;
  Index n_;
  Assignment lap_;
  Matrix g_, r_, m_, rs_, ms_, t_, s_, lap_cost_;
  IndexVector cols_, inv_;
};

Matrix validated_adjacency(const Eigen::Ref<const Matrix>& x, const char* name) {
  const Index n = x.rows();
  if (x.cols() != n)
    throw InvalidInputError(cat(name, " must be a square (n, n) matrix, got shape (", x.rows(),
                                ", ", x.cols(), ")"));
  if (n == 0) throw InvalidInputError(cat(name, " is empty: a graph needs at least one node"));
  // Scans in row-major order, so the entry named is the one numpy's argwhere names first.
  for (Index i = 0; i < n; ++i)
    for (Index j = 0; j < n; ++j)
      if (!std::isfinite(x(i, j)))
        throw InvalidInputError(cat(name, " must be finite; ", name, "[", i, ", ", j, "] is ",
                                    format_double(x(i, j))));
  for (Index i = 0; i < n; ++i)
    for (Index j = 0; j < n; ++j)
      if (x(i, j) < 0)
        throw InvalidInputError(cat(name, " must be non-negative (edge weights); ", name, "[", i,
                                    ", ", j, "] is ", format_double(x(i, j))));
  double worst = -1;
  Index wi = 0, wj = 0;
  for (Index i = 0; i < n; ++i)
    for (Index j = 0; j < n; ++j) {
      const double asym = std::abs(x(i, j) - x(j, i));
      if (asym > worst) {
        worst = asym;
        wi = i;
        wj = j;
      }
    }
  if (worst > kSymmetryRtol * std::max(1.0, x.maxCoeff()))
    throw InvalidInputError(cat(name, " must be symmetric (an undirected graph); ", name, "[", wi,
                                ", ", wj, "] = ", format_double(x(wi, wj)), " but ", name, "[",
                                wj, ", ", wi, "] = ", format_double(x(wj, wi))));
  return 0.5 * (x + x.transpose());
}

void check_positive(double value, const char* name) {
  if (!(value > 0) || !std::isfinite(value))
    throw InvalidInputError(cat(name, " must be a positive number, got ", format_double(value)));
}

Matrix padded(const Matrix& x, Index size) {
  Matrix out = Matrix::Zero(size, size);
  out.topLeftCorner(x.rows(), x.cols()) = x;
  return out;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// match_graphs (matching.py's match_graphs, step for step)

PathResult match_graphs(const Eigen::Ref<const Matrix>& A, const Eigen::Ref<const Matrix>& B,
                        const std::optional<Matrix>& C, std::optional<double> alpha,
                        const PathOptions& options) {
  const Matrix a0 = validated_adjacency(A, "A");
  const Matrix b0 = validated_adjacency(B, "B");
  const Index n = a0.rows(), m = b0.rows();
  if (C) {
    if (C->rows() != n || C->cols() != m)
      throw InvalidInputError(cat("C must have shape (n, m) = (", n, ", ", m,
                                  ") (nodes of A × nodes of B), got (", C->rows(), ", ",
                                  C->cols(), ")"));
    for (Index i = 0; i < n; ++i)
      for (Index j = 0; j < m; ++j)
        if (!std::isfinite((*C)(i, j)))
          throw InvalidInputError(
              cat("C must be finite; C[", i, ", ", j, "] is ", format_double((*C)(i, j))));
  }
  // Without a stated trade-off the two terms count equally; without C there is nothing to mix.
  double w = C ? 0.5 : 0.0;
  if (alpha) {
    w = *alpha;
    if (!(0.0 <= w && w <= 1.0))  // also rejects NaN
      throw InvalidInputError(cat("alpha must be in [0, 1], got ", format_double(w)));
    if (w > 0.0 && !C)
      throw InvalidInputError(cat("alpha = ", format_double(w),
                                  " weighs a linear term, but no cost matrix C was given"));
  }
  const PathOptions& o = options;
  check_positive(o.dlambda, "dlambda");
  check_positive(o.dlambda_min, "dlambda_min");
  check_positive(o.dlambda_max, "dlambda_max");
  check_positive(o.epsilon_lambda, "epsilon_lambda");
  check_positive(o.max_move, "max_move");
  check_positive(o.fw_tol, "fw_tol");
  if (o.fw_max_iter <= 0)
    throw InvalidInputError(cat("fw_max_iter must be a positive integer, got ", o.fw_max_iter));
  if (!(o.dlambda_min <= o.dlambda && o.dlambda <= o.dlambda_max && o.dlambda_max <= 1.0))
    throw InvalidInputError(cat("dlambda_min <= dlambda <= dlambda_max <= 1 is required, got "
                                "dlambda_min=",
                                format_double(o.dlambda_min), ", dlambda=",
                                format_double(o.dlambda), ", dlambda_max=",
                                format_double(o.dlambda_max)));
  if (o.max_move > 1.0)
    throw InvalidInputError(cat("max_move must be in (0, 1], got ", format_double(o.max_move)));

  const Index size = std::max(n, m);
  const Matrix a = padded(a0, size), b = padded(b0, size);
  // Dummy rows / columns of C: constant on D (only one side is padded), so zero is as good as any.
  const Matrix cost = C ? padded(*C, size) : Matrix::Zero(size, size);
  const RelaxedProblem prob(a, b, cost, w);
  Solver solver(prob);

  PathResult out;
  // Step 1: the convex relaxation from the barycentre of D (its global minimum; F0 is convex).
  Matrix p = Matrix::Constant(size, size, 1.0 / static_cast<double>(size));
  Index iterations = solver.frank_wolfe(p, 0.0, o.fw_tol, o.fw_max_iter);
  bool synced = true;  // the solver's R = AP − PB and M = L_A P L_B are those of p

  // Step 2: follow the path of minimisers of F_λ from λ = 0 to λ = 1.
  double lam = 0.0, step = o.dlambda;
  Index steps = 0, skips = 0, retries = 0;
  const double threshold = o.fw_tol * prob.scale();
  Matrix p_new(size, size);
  if (w < 1.0 && size > 1) {
    while (lam < 1.0) {
      const double next = std::min(1.0, lam + step);
      // 2(b): F_next(P) − F_λ(P) = (1 − α)(next − λ)(F1(P) − F0(P)) vanishes once P is (nearly)
      // a permutation; P must also still be first-order optimal for F_next, since F1 = F0 can
      // hold by coincidence at a fractional P.
      if (!synced) solver.sync(p);
      synced = true;
      const double change = (1.0 - w) * (next - lam) * std::abs(solver.f1(p) - solver.f0());
      if (change < o.epsilon_lambda * prob.scale() && solver.fw_gap(p, next) <= threshold) {
        lam = next;
        ++skips;
        step = std::min(2.0 * step, o.dlambda_max);
        continue;
      }
      // 2(c): minimise F_next from the current minimiser.
      p_new = p;
      iterations += solver.frank_wolfe(p_new, next, o.fw_tol, o.fw_max_iter);
      const double moved = 0.5 * (p_new - p).cwiseAbs().sum() / static_cast<double>(size);
      if (moved > o.max_move && step > o.dlambda_min) {
        // The minimiser jumped: retry closer, so the path is tracked through the turn.
        step = std::max(0.5 * step, o.dlambda_min);
        ++retries;
        synced = false;  // the solver holds the rejected minimiser's R and M
        continue;
      }
      std::swap(p, p_new);
      lam = next;
      ++steps;
      if (moved < 0.5 * o.max_move) step = std::min(2.0 * step, o.dlambda_max);
    }
  }

  // Step 3: the projection to the nearest permutation (Hungarian on the final P).
  IndexVector cols = solver.project(p);
  Matrix perm_matrix;
  Solver::to_matrix(cols, perm_matrix);
  if (p != perm_matrix) {
    // The path ended on a flat face of the concave F1: by concavity the Frank-Wolfe vertex S of
    // P is at least as good as P; descend from S over vertices and keep the better permutation
    // (matching.py, step 3).
    if (!synced) solver.sync(p);
    solver.fw_gap(p, 1.0, &p);
    Matrix q;
    Solver::to_matrix(solver.cols(), q);
    iterations += solver.frank_wolfe(q, 1.0, o.fw_tol, o.fw_max_iter);
    const IndexVector cols_fw = solver.project(q);
    Matrix fw_matrix;
    Solver::to_matrix(cols_fw, fw_matrix);
    if (prob.value(fw_matrix, 1.0) < prob.value(perm_matrix, 1.0)) {
      cols = cols_fw;
      perm_matrix = fw_matrix;
    }
  }

  // (Π B Πᵀ)_ij = B[cols_i, cols_j].
  double distance = 0;
  for (Index j = 0; j < size; ++j)
    for (Index i = 0; i < size; ++i) {
      const double diff = a(i, j) - b(cols(i), cols(j));
      distance += diff * diff;
    }
  out.permutation.resize(n);
  out.inverse_permutation.setConstant(m, -1);
  double linear = 0;
  for (Index i = 0; i < n; ++i) {
    const Index j = cols(i) < m ? cols(i) : -1;
    out.permutation(i) = j;
    if (j >= 0) {
      out.inverse_permutation(j) = i;
      if (C) linear += (*C)(i, j);
    }
  }
  out.permutation_matrix = std::move(perm_matrix);
  out.distance = distance;
  out.objective = (1.0 - w) * distance + w * linear;
  out.alpha = w;
  out.relaxed = std::move(p);
  out.iterations = iterations;
  out.lambda_steps = steps;
  out.lambda_skips = skips;
  out.lambda_retries = retries;
  return out;
}

}  // namespace partgrasp::matching
