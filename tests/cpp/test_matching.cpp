// SPDX-License-Identifier: BSD-3-Clause
// The linear assignment solver against brute force (random and tied costs, wide matrices), the
// relaxations of PATH (F0 = F1 = distance on permutations, convexity / concavity), PATH on
// permuted copies, unequal sizes and node costs, and every validation branch.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "partgrasp/common/errors.hpp"
#include "partgrasp/matching/path.hpp"

using namespace partgrasp;
using namespace partgrasp::matching;

namespace {

// Minimum of Σ_i cost(i, f(i)) over injective f, by enumerating permutations of the columns.
double brute_force_min(const Matrix& cost) {
  const Index rows = cost.rows(), cols = cost.cols();
  std::vector<Index> perm(cols);
  std::iota(perm.begin(), perm.end(), 0);
  double best = std::numeric_limits<double>::infinity();
  do {
    double s = 0;
    for (Index i = 0; i < rows; ++i) s += cost(i, perm[i]);
    best = std::min(best, s);
  } while (std::next_permutation(perm.begin(), perm.end()));
  return best;
}

double assignment_cost(const Matrix& cost, const IndexVector& cols) {
  double s = 0;
  for (Index i = 0; i < cols.size(); ++i) s += cost(i, cols(i));
  return s;
}

void expect_injective(const IndexVector& cols, Index n_cols) {
  std::vector<char> used(n_cols, 0);
  for (Index i = 0; i < cols.size(); ++i) {
    ASSERT_GE(cols(i), 0);
    ASSERT_LT(cols(i), n_cols);
    EXPECT_FALSE(used[cols(i)]) << "column " << cols(i) << " used twice";
    used[cols(i)] = 1;
  }
}

Matrix random_tree(Index n, std::mt19937_64& rng) {
  Matrix a = Matrix::Zero(n, n);
  for (Index v = 1; v < n; ++v) {
    const Index u = std::uniform_int_distribution<Index>(0, v - 1)(rng);
    a(u, v) = a(v, u) = 1;
  }
  return a;
}

Matrix random_er(Index n, std::mt19937_64& rng, double p = 0.3) {
  std::bernoulli_distribution edge(p);
  Matrix a = Matrix::Zero(n, n);
  for (Index i = 0; i < n; ++i)
    for (Index j = i + 1; j < n; ++j)
      if (edge(rng)) a(i, j) = a(j, i) = 1;
  return a;
}

// B with B[pi[i], pi[j]] = A[i, j].
Matrix renumber(const Matrix& a, const std::vector<Index>& pi) {
  Matrix b(a.rows(), a.cols());
  for (Index i = 0; i < a.rows(); ++i)
    for (Index j = 0; j < a.cols(); ++j) b(pi[i], pi[j]) = a(i, j);
  return b;
}

std::vector<Index> random_permutation(Index n, std::mt19937_64& rng) {
  std::vector<Index> pi(n);
  std::iota(pi.begin(), pi.end(), 0);
  std::shuffle(pi.begin(), pi.end(), rng);
  return pi;
}

Matrix table(Index legs) {
  Matrix t = Matrix::Zero(legs + 1, legs + 1);
  for (Index i = 1; i <= legs; ++i) t(0, i) = t(i, 0) = 1;
  return t;
}

template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const InvalidInputError& e) {
    return e.what();
  }
  return "<no InvalidInputError>";
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Linear assignment

TEST(LinearAssignment, MatchesBruteForceOnRandomSquareAndWideMatrices) {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> normal;
  for (Index rows = 1; rows <= 7; ++rows)
    for (Index extra = 0; extra <= 2; ++extra) {
      const Index cols = rows + extra;
      if (cols > 8) continue;
      for (int trial = 0; trial < 20; ++trial) {
        Matrix cost(rows, cols);
        for (Index i = 0; i < rows; ++i)
          for (Index j = 0; j < cols; ++j) cost(i, j) = normal(rng);
        const IndexVector found = linear_assignment(cost);
        ASSERT_EQ(found.size(), rows);
        expect_injective(found, cols);
        EXPECT_NEAR(assignment_cost(cost, found), brute_force_min(cost), 1e-12)
            << rows << "x" << cols << " trial " << trial;
      }
    }
}

TEST(LinearAssignment, OptimalAndDeterministicWithManyTies) {
  std::mt19937_64 rng(2);
  std::uniform_int_distribution<int> small(0, 2);
  for (Index n = 2; n <= 7; ++n)
    for (int trial = 0; trial < 30; ++trial) {
      Matrix cost(n, n);
      for (Index i = 0; i < n; ++i)
        for (Index j = 0; j < n; ++j) cost(i, j) = small(rng);
      const IndexVector first = linear_assignment(cost);
      expect_injective(first, n);
      EXPECT_EQ(assignment_cost(cost, first), brute_force_min(cost));
      EXPECT_EQ(linear_assignment(cost), first);
    }
}

TEST(LinearAssignment, TieRuleGivesTheIdentityOnConstantCosts) {
  // All assignments cost the same: the documented rule (free columns first, the last scanned of
  // the equal ones) assigns row i to column i, as SciPy does.
  for (Index n = 1; n <= 9; ++n) {
    const IndexVector cols = linear_assignment(Matrix::Constant(n, n, 3.5));
    for (Index i = 0; i < n; ++i) EXPECT_EQ(cols(i), i);
  }
}

TEST(LinearAssignment, MaximizeIsMinimizingTheNegation) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> uniform;
  for (int trial = 0; trial < 20; ++trial) {
    Matrix cost(5, 6);
    for (Index i = 0; i < 5; ++i)
      for (Index j = 0; j < 6; ++j) cost(i, j) = uniform(rng);
    const IndexVector best = linear_assignment(cost, /*maximize=*/true);
    EXPECT_EQ(best, linear_assignment(-cost));
    EXPECT_NEAR(assignment_cost(cost, best), -brute_force_min(-cost), 1e-12);
  }
}

TEST(LinearAssignment, WarmStartsStayOptimalAlongASequence) {
  // Frank-Wolfe's use: a sequence of nearby matrices (here with many ties), each solved from the
  // previous state; and arbitrary states (random duals, any permutation) are valid starts too.
  std::mt19937_64 rng(9);
  std::uniform_int_distribution<int> small(0, 3);
  std::normal_distribution<double> normal;
  for (Index n = 2; n <= 7; ++n) {
    Matrix cost(n, n);
    for (Index i = 0; i < n; ++i)
      for (Index j = 0; j < n; ++j) cost(i, j) = small(rng);
    AssignmentState state;
    for (int step = 0; step < 40; ++step) {
      cost(step % n, (3 * step) % n) += step % 2 ? 1.0 : -0.5;  // change a few entries
      const IndexVector warm = linear_assignment_warm(cost, state);
      expect_injective(warm, n);
      EXPECT_EQ(assignment_cost(cost, warm), brute_force_min(cost)) << n << " step " << step;
      EXPECT_EQ(state.col4row, warm);
      if (step % 10 == 9) {  // a random state
        for (Index j = 0; j < n; ++j) state.v(j) = 10 * normal(rng);
        std::vector<Index> pi = random_permutation(n, rng);
        for (Index i = 0; i < n; ++i) state.col4row(i) = pi[i];
      }
    }
  }
  AssignmentState bad;
  bad.v = Eigen::VectorXd::Zero(2);
  bad.col4row = IndexVector::Zero(2);
  EXPECT_EQ(error_of([&] { linear_assignment_warm(Matrix::Zero(2, 2), bad); }),
            "state.col4row must be a permutation and state.v finite; entry 1 is not");
  AssignmentState fresh;
  EXPECT_EQ(error_of([&] { linear_assignment_warm(Matrix::Zero(2, 3), fresh); }),
            "a warm-started assignment needs a square cost, got shape (2, 3)");
}

TEST(LinearAssignment, EmptyAndInvalidInput) {
  EXPECT_EQ(linear_assignment(Matrix(0, 3)).size(), 0);
  EXPECT_EQ(error_of([] { linear_assignment(Matrix::Zero(3, 2)); }),
            "cost must have at most as many rows as columns, got shape (3, 2)");
  Matrix bad = Matrix::Zero(2, 2);
  bad(1, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(error_of([&] { linear_assignment(bad); }), "cost must be finite; cost[1, 0] is nan");
}

// ---------------------------------------------------------------------------------------------
// Messages

TEST(FormatDouble, ReadsLikePythonRepr) {
  EXPECT_EQ(format_double(1.0), "1.0");
  EXPECT_EQ(format_double(0.0), "0.0");
  EXPECT_EQ(format_double(-1.0), "-1.0");
  EXPECT_EQ(format_double(-0.1), "-0.1");
  EXPECT_EQ(format_double(1.5), "1.5");
  EXPECT_EQ(format_double(1e-4), "0.0001");
  EXPECT_EQ(format_double(1e-5), "1e-05");
  EXPECT_EQ(format_double(123456.0), "123456.0");
  EXPECT_EQ(format_double(1e16), "1e+16");
  EXPECT_EQ(format_double(2.5e-7), "2.5e-07");
  EXPECT_EQ(format_double(0.1 + 0.2), "0.30000000000000004");
  EXPECT_EQ(format_double(std::numeric_limits<double>::quiet_NaN()), "nan");
  EXPECT_EQ(format_double(-std::numeric_limits<double>::infinity()), "-inf");
}

// ---------------------------------------------------------------------------------------------
// Relaxations

TEST(RelaxedProblem, ConcaveRelaxationEqualsTheDistanceOnPermutations) {
  // Weighted graphs with self-loops and a linear term.
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> uniform;
  std::normal_distribution<double> normal;
  const Index n = 8;
  Matrix mats[2];
  for (Matrix& w : mats) {
    w = Matrix::Zero(n, n);
    for (Index i = 0; i < n; ++i) {
      for (Index j = i + 1; j < n; ++j)
        if (uniform(rng) < 0.5) w(i, j) = w(j, i) = uniform(rng);
      if (uniform(rng) < 0.5) w(i, i) = uniform(rng);
    }
  }
  Matrix cost(n, n);
  for (Index i = 0; i < n; ++i)
    for (Index j = 0; j < n; ++j) cost(i, j) = normal(rng);
  const RelaxedProblem prob(mats[0], mats[1], cost, 0.25);
  for (int trial = 0; trial < 20; ++trial) {
    const std::vector<Index> pi = random_permutation(n, rng);
    Matrix p = Matrix::Zero(n, n);
    for (Index i = 0; i < n; ++i) p(i, pi[i]) = 1;
    const double d = (mats[0] - p * mats[1] * p.transpose()).squaredNorm();
    EXPECT_NEAR(prob.f0(p), d, 1e-9);
    EXPECT_NEAR(prob.f1(p), d, 1e-9);
    // The value is the documented mix, and the gradient its derivative (checked along D).
    Matrix dir(n, n);
    for (Index i = 0; i < n; ++i)
      for (Index j = 0; j < n; ++j) dir(i, j) = normal(rng);
    const double lam = 0.3, t = 1e-3;
    const double slope = prob.gradient(p, lam).cwiseProduct(dir).sum();
    const double predicted = prob.value(p, lam) + t * slope + t * t * prob.curvature(dir, lam);
    EXPECT_NEAR(prob.value(p + t * dir, lam), predicted, 1e-9);
  }
  for (int trial = 0; trial < 20; ++trial) {
    Matrix dir(n, n);
    for (Index i = 0; i < n; ++i)
      for (Index j = 0; j < n; ++j) dir(i, j) = normal(rng);
    EXPECT_LE(prob.curvature(dir, 1.0), 1e-9);   // F1 concave
    EXPECT_GE(prob.curvature(dir, 0.0), -1e-9);  // F0 convex
  }
}

// ---------------------------------------------------------------------------------------------
// PATH

TEST(MatchGraphs, FindsPermutedCopies) {
  std::mt19937_64 rng(5);
  int trials = 0, zero = 0;
  for (int family = 0; family < 2; ++family)
    for (Index n : {6, 10, 15, 20}) {
      for (int t = 0; t < 5; ++t) {
        const Matrix a = family == 0 ? random_tree(n, rng) : random_er(n, rng);
        const Matrix b = renumber(a, random_permutation(n, rng));
        const PathResult r = match_graphs(a, b);
        ++trials;
        zero += r.distance == 0.0;
        // Result fields agree with each other.
        ASSERT_EQ(r.permutation.size(), n);
        expect_injective(r.permutation, n);
        for (Index i = 0; i < n; ++i) {
          EXPECT_EQ(r.inverse_permutation(r.permutation(i)), i);
          EXPECT_EQ(r.permutation_matrix(i, r.permutation(i)), 1.0);
        }
        EXPECT_EQ(r.permutation_matrix.sum(), static_cast<double>(n));
        const Matrix& p = r.permutation_matrix;
        EXPECT_DOUBLE_EQ(r.distance, (a - p * b * p.transpose()).squaredNorm());
        EXPECT_EQ(r.objective, r.distance);
        EXPECT_GT(r.iterations, 0);
        EXPECT_NEAR((r.relaxed.rowwise().sum().array() - 1.0).abs().maxCoeff(), 0.0, 1e-9);
        EXPECT_NEAR((r.relaxed.colwise().sum().array() - 1.0).abs().maxCoeff(), 0.0, 1e-9);
        EXPECT_GE(r.relaxed.minCoeff(), -1e-12);
      }
    }
  EXPECT_GE(zero, trials * 9 / 10) << zero << " of " << trials;
}

TEST(MatchGraphs, IsDeterministic) {
  std::mt19937_64 rng(6);
  const Matrix a = random_er(12, rng, 0.4);
  Matrix b = renumber(a, random_permutation(12, rng));
  b(0, 5) = b(5, 0) = 1 - b(0, 5);
  const PathResult r1 = match_graphs(a, b), r2 = match_graphs(a, b);
  EXPECT_EQ(r1.permutation, r2.permutation);
  EXPECT_EQ(r1.relaxed, r2.relaxed);
  EXPECT_EQ(r1.iterations, r2.iterations);
  EXPECT_EQ(r1.lambda_steps, r2.lambda_steps);
  EXPECT_EQ(r1.lambda_skips, r2.lambda_skips);
}

TEST(MatchGraphs, TableWithAMissingLegUsesADummy) {
  const PathResult r = match_graphs(table(4), table(3));
  EXPECT_EQ(r.permutation_matrix.rows(), 5);
  EXPECT_EQ(r.permutation(0), 0);
  EXPECT_EQ((r.permutation.array() == -1).count(), 1);
  EXPECT_EQ(r.distance, 2.0);
  EXPECT_EQ((r.inverse_permutation.array() >= 0).count(), 4);
  // The other way round every node of the small graph is matched.
  const PathResult s = match_graphs(table(3), table(4));
  EXPECT_EQ((s.permutation.array() >= 0).count(), 4);
  EXPECT_EQ(s.distance, 2.0);
}

TEST(MatchGraphs, NodeCostsPickTheRightLeg) {
  const Matrix t = table(4);
  const std::vector<Index> pi = {2, 4, 0, 1, 3};
  const Matrix b = renumber(t, pi);
  const double length[5] = {0, 1, 2, 3, 4};
  Matrix c(5, 5);
  for (Index i = 0; i < 5; ++i)
    for (Index j = 0; j < 5; ++j) {
      const Index source = std::find(pi.begin(), pi.end(), j) - pi.begin();
      c(i, j) = std::abs(length[i] - length[source]);
    }
  const PathResult r = match_graphs(t, b, c, 0.1);
  for (Index i = 0; i < 5; ++i) EXPECT_EQ(r.permutation(i), pi[i]);
  EXPECT_EQ(r.alpha, 0.1);
  EXPECT_DOUBLE_EQ(r.objective, 0.9 * r.distance);  // matched costs are all zero
  EXPECT_EQ(match_graphs(t, b, c).alpha, 0.5);
  // alpha = 1 is the linear assignment on C alone.
  const PathResult only_c = match_graphs(t, b, c, 1.0);
  EXPECT_EQ(only_c.permutation, linear_assignment(c));
}

TEST(MatchGraphs, SingleNodeAndEdgelessGraphs) {
  const PathResult one = match_graphs(Matrix::Zero(1, 1), Matrix::Zero(1, 1));
  EXPECT_EQ(one.permutation(0), 0);
  EXPECT_EQ(one.distance, 0.0);
  EXPECT_EQ(match_graphs(Matrix::Zero(3, 3), Matrix::Zero(3, 3)).distance, 0.0);
}

TEST(MatchGraphs, ValidationMessagesNameTheArgument) {
  const Matrix good = table(1);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(error_of([&] { match_graphs(Matrix::Zero(2, 3), good); }),
            "A must be a square (n, n) matrix, got shape (2, 3)");
  EXPECT_EQ(error_of([&] { match_graphs(good, Matrix(0, 0)); }),
            "B is empty: a graph needs at least one node");
  Matrix asym = good;
  asym(1, 0) = 0;
  EXPECT_EQ(error_of([&] { match_graphs(asym, good); }),
            "A must be symmetric (an undirected graph); A[0, 1] = 1.0 but A[1, 0] = 0.0");
  EXPECT_EQ(error_of([&] { match_graphs(good, -good); }),
            "B must be non-negative (edge weights); B[0, 1] is -1.0");
  Matrix inf = good;
  inf(0, 1) = inf(1, 0) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(error_of([&] { match_graphs(good, inf); }), "B must be finite; B[0, 1] is inf");
  EXPECT_EQ(error_of([&] { match_graphs(good, good, Matrix::Zero(2, 3), 0.5); }),
            "C must have shape (n, m) = (2, 2) (nodes of A × nodes of B), got (2, 3)");
  Matrix cnan = Matrix::Zero(2, 2);
  cnan(0, 1) = nan;
  EXPECT_EQ(error_of([&] { match_graphs(good, good, cnan, 0.5); }),
            "C must be finite; C[0, 1] is nan");
  EXPECT_EQ(error_of([&] { match_graphs(good, good, Matrix::Zero(2, 2), 1.5); }),
            "alpha must be in [0, 1], got 1.5");
  EXPECT_EQ(error_of([&] { match_graphs(good, good, Matrix::Zero(2, 2), nan); }),
            "alpha must be in [0, 1], got nan");
  EXPECT_EQ(error_of([&] { match_graphs(good, good, std::nullopt, 0.5); }),
            "alpha = 0.5 weighs a linear term, but no cost matrix C was given");
  PathOptions o;
  o.dlambda = 0;
  EXPECT_EQ(error_of([&] { match_graphs(good, good, std::nullopt, std::nullopt, o); }),
            "dlambda must be a positive number, got 0.0");
  o = PathOptions();
  o.epsilon_lambda = std::numeric_limits<double>::infinity();
  EXPECT_EQ(error_of([&] { match_graphs(good, good, std::nullopt, std::nullopt, o); }),
            "epsilon_lambda must be a positive number, got inf");
  o = PathOptions();
  o.dlambda = 0.5;
  EXPECT_EQ(error_of([&] { match_graphs(good, good, std::nullopt, std::nullopt, o); }),
            "dlambda_min <= dlambda <= dlambda_max <= 1 is required, got dlambda_min=0.0001, "
            "dlambda=0.5, dlambda_max=0.1");
  o = PathOptions();
  o.max_move = 1.5;
  EXPECT_EQ(error_of([&] { match_graphs(good, good, std::nullopt, std::nullopt, o); }),
            "max_move must be in (0, 1], got 1.5");
  o = PathOptions();
  o.fw_max_iter = 0;
  EXPECT_EQ(error_of([&] { match_graphs(good, good, std::nullopt, std::nullopt, o); }),
            "fw_max_iter must be a positive integer, got 0");
  // Rounding-level asymmetry is tolerated (and symmetrised).
  Matrix nearly = good;
  nearly(0, 1) += 1e-13;
  EXPECT_NEAR(match_graphs(nearly, good).distance, 0.0, 1e-20);
}
