// Smolyak sparse grids over non-nested Gauss–Hermite rules (docs/ARCHITECTURE.md,
// Quadrature).
//
// The paper (Section III) writes the grid as
//   A(q, d) = Σ_{q−d+1 ≤ |i| ≤ q} (−1)^{q−|i|} C(d−1, q−|i|) ⊗_j Q_{i_j}.
// We count levels (docs/ARCHITECTURE.md, Quadrature) as SparseGrids.jl and
// Heiss–Winschel do, q = 1 being the single point at the mean, which is the
// paper's formula with its q replaced by q + d − 1:
//   A(q, d) = Σ_{q ≤ |i| ≤ q+d−1} (−1)^{q+d−1−|i|} C(d−1, q+d−1−|i|) ⊗_j Q_{i_j},
// multi-indices i_j ≥ 1, Q_k the k-point Gauss–Hermite rule.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <vector>

#include "core/quadrature/quadrature_internal.h"
#include "core/quadrature/quadrature_rule.h"

namespace rbplan {
namespace {

double Binomial(int n, int k) {
  if (k < 0 || k > n) return 0.0;
  double result = 1.0;
  for (int j = 1; j <= k; ++j) result = result * (n - k + j) / j;
  return std::round(result);
}

// The 1-D rules Q_1..Q_q with every node replaced by the id of its class of
// coincident nodes (nodes within kMergeTolerance of each other, across all
// the rules). Ids increase with the node value, so sorting points by their
// ids sorts them lexicographically by coordinates.
struct LineRules {
  std::vector<QuadratureRule> rules;  // rules[k − 1] is Q_k
  std::vector<std::vector<int>> ids;  // ids[k − 1][m]: class of node m of Q_k
  std::vector<double> class_values;   // the coordinate of each class
};

LineRules BuildLineRules(int level) {
  LineRules lines;
  struct Node {
    double value;
    int rule;
    int index;
  };
  std::vector<Node> nodes;
  for (int k = 1; k <= level; ++k) {
    lines.rules.push_back(GaussHermiteRule(k));
    lines.ids.emplace_back(k, -1);
    for (int m = 0; m < k; ++m) {
      double value = lines.rules.back().points(0, m);
      // Canonical zero: the middle node of every odd rule is the same point.
      if (std::abs(value) <= quadrature_internal::kMergeTolerance) value = 0.0;
      nodes.push_back({value, k - 1, m});
    }
  }
  std::sort(nodes.begin(), nodes.end(),
            [](const Node& a, const Node& b) { return a.value < b.value; });
  // Sweep in ascending order; a node further than the tolerance from the
  // first node of the current class opens a new class. Distinct roots of
  // He_1..He_12 are more than 0.008 apart, 1e10 times the tolerance, so the
  // classes are unambiguous.
  double class_start = 0.0;
  for (size_t n = 0; n < nodes.size(); ++n) {
    if (n == 0 || nodes[n].value - class_start > quadrature_internal::kMergeTolerance) {
      class_start = nodes[n].value;
      lines.class_values.push_back(class_start);
    }
    lines.ids[nodes[n].rule][nodes[n].index] = static_cast<int>(lines.class_values.size()) - 1;
  }
  return lines;
}

}  // namespace

namespace quadrature_internal {

double SmolyakPointCountBeforeMerge(int dimension, int level) {
  // Σ over |i| = s of Π_j i_j is the coefficient of x^s in
  // (Σ_{k≥1} k x^k)^d = x^d (1 − x)^{−2d}, i.e. C(s + d − 1, 2d − 1).
  double count = 0.0;
  for (int s = level; s <= level + dimension - 1; ++s) {
    count += Binomial(s + dimension - 1, 2 * dimension - 1);
  }
  return count;
}

}  // namespace quadrature_internal

QuadratureRule SmolyakRule(int dimension, int level) {
  quadrature_internal::CheckPrecondition(dimension >= 1, "SmolyakRule", "dimension >= 1");
  quadrature_internal::CheckPrecondition(level >= 1, "SmolyakRule", "level >= 1");
  const double raw_count = quadrature_internal::SmolyakPointCountBeforeMerge(dimension, level);
  quadrature_internal::CheckPrecondition(
      raw_count * dimension <= static_cast<double>(std::numeric_limits<int32_t>::max()),
      "SmolyakRule", "the grid before merging fits in memory indexable by int");

  const LineRules lines = BuildLineRules(level);
  const int top = level + dimension - 1;  // the paper's q

  // All tensor-product points of all terms, as rows of class ids, with their
  // signed weights; merged below by sorting.
  const size_t raw = static_cast<size_t>(raw_count);
  std::vector<int> keys;
  keys.reserve(raw * dimension);
  std::vector<double> raw_weights;
  raw_weights.reserve(raw);

  // Odometer over multi-indices i ∈ {1..level}^d with level ≤ |i| ≤ top
  // (no component can exceed level because the others are ≥ 1).
  std::vector<int> index(dimension, 1);
  std::vector<int> digit(dimension, 0);
  int index_sum = dimension;
  while (true) {
    if (index_sum >= level && index_sum <= top) {
      const int m = top - index_sum;
      const double coefficient = (m % 2 == 0 ? 1.0 : -1.0) * Binomial(dimension - 1, m);
      // Every point of ⊗_j Q_{i_j}, again by odometer.
      std::fill(digit.begin(), digit.end(), 0);
      while (true) {
        double weight = coefficient;
        for (int j = 0; j < dimension; ++j) {
          const int k = index[j] - 1;
          keys.push_back(lines.ids[k][digit[j]]);
          weight *= lines.rules[k].weights(digit[j]);
        }
        raw_weights.push_back(weight);
        int j = dimension - 1;
        while (j >= 0 && ++digit[j] == index[j]) digit[j--] = 0;
        if (j < 0) break;
      }
    }
    // Next multi-index; components past the point where the sum exceeds top
    // are reset, which skips every index whose sum is too large.
    int j = dimension - 1;
    while (j >= 0) {
      ++index[j];
      ++index_sum;
      if (index[j] <= level && index_sum <= top) break;
      index_sum -= index[j] - 1;
      index[j] = 1;
      --j;
    }
    if (j < 0) break;
  }

  // Merge coincident points: sort the point numbers by their key rows and sum
  // the weights of equal rows.
  const int count = static_cast<int>(raw_weights.size());
  std::vector<int> order(count);
  std::iota(order.begin(), order.end(), 0);
  const auto key_less = [&](int a, int b) {
    return std::lexicographical_compare(keys.begin() + static_cast<size_t>(a) * dimension,
                                        keys.begin() + static_cast<size_t>(a + 1) * dimension,
                                        keys.begin() + static_cast<size_t>(b) * dimension,
                                        keys.begin() + static_cast<size_t>(b + 1) * dimension);
  };
  std::sort(order.begin(), order.end(), key_less);

  std::vector<int> unique_points;  // a representative raw point per merged point
  std::vector<double> merged_weights;
  for (int n = 0; n < count; ++n) {
    const int p = order[n];
    if (n > 0 && !key_less(order[n - 1], p)) {
      merged_weights.back() += raw_weights[p];
    } else {
      unique_points.push_back(p);
      merged_weights.push_back(raw_weights[p]);
    }
  }

  // Every merged point is kept, even if its weight were to cancel: for these
  // non-nested Gauss–Hermite grids none does (the smallest |weight| is the
  // smallest 1-D weight; quadrature_test checks d ≤ 3, q ≤ 8), and keeping
  // them all is what gives the unique-point counts of docs/ARCHITECTURE.md,
  // Quadrature.
  QuadratureRule rule;
  const int size = static_cast<int>(unique_points.size());
  rule.points.resize(dimension, size);
  rule.weights.resize(size);
  for (int n = 0; n < size; ++n) {
    const size_t row = static_cast<size_t>(unique_points[n]) * dimension;
    for (int j = 0; j < dimension; ++j) rule.points(j, n) = lines.class_values[keys[row + j]];
    rule.weights(n) = merged_weights[n];
  }
  return rule;
}

}  // namespace rbplan
