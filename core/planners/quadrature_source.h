#ifndef RBPLAN_CORE_PLANNERS_QUADRATURE_SOURCE_H_
#define RBPLAN_CORE_PLANNERS_QUADRATURE_SOURCE_H_

// The quadrature rules the planners integrate the tractable part with
// (Algorithm 2, lines 17 and 28): a rule for N(0, I_D) with fixed-size
// points, so that mapping a point to N(μ, Σ) in the hot loop is a small
// fixed-size product, and a source that hands out either a deterministic rule
// (built once through the cache) or a fresh Monte Carlo rule per use.
//
// D = Eigen::Dynamic (a run-time-sized tractable part, core/models/rb_model.h)
// takes the dimension d ≤ MaxD at Create: the points are then d × K with
// fixed-capacity columns, and everything else is the same.

#include <Eigen/Core>
#include <memory>
#include <utility>

#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "core/math/rng.h"
#include "core/quadrature/quadrature_rule.h"
#include "core/quadrature/rule_cache.h"

namespace rbplan {

// E[f(z)], z ~ N(0, I_D) ≈ Σ_k weights(k) f(points.col(k)). (One row — D
// or its bound 1 — must be row-major: Eigen::Matrix<double, 1, Dynamic>.)
template <int D, int MaxD = D>
struct FixedQuadratureRule {
  Eigen::Matrix<double, D, Eigen::Dynamic, (MaxD == 1 ? Eigen::RowMajor : Eigen::ColMajor), MaxD,
                Eigen::Dynamic>
      points;
  Eigen::VectorXd weights;
  // The index of the point at the origin (z = 0, i.e. x = μ), or -1: the
  // expected transition evaluates h(μ') anyway and reuses it there.
  int mean_point = -1;

  int size() const { return static_cast<int>(weights.size()); }
};

// Copies a rule of dimension D into the fixed-size form.
template <int D, int MaxD = D>
FixedQuadratureRule<D, MaxD> ToFixedQuadratureRule(const QuadratureRule& rule) {
  FixedQuadratureRule<D, MaxD> fixed;
  fixed.points = rule.points;
  fixed.weights = rule.weights;
  for (int k = 0; k < fixed.size(); ++k) {
    if (fixed.points.col(k).isZero(0.0)) {
      fixed.mean_point = k;
      break;
    }
  }
  return fixed;
}

// A per-search source of rules for one QuadratureSpec. Deterministic rules
// come from the cache once, when the planner is created; Monte Carlo rules
// are drawn from the search's generator each time one is needed (so they
// are part of the seeded stream and a plan stays repeatable).
template <int D, int MaxD = D>
class QuadratureSource {
 public:
  using Rule = FixedQuadratureRule<D, MaxD>;

  QuadratureSource() = default;

  // `dimension`: d, read only when D is Eigen::Dynamic (then in [1, MaxD]).
  static absl::StatusOr<QuadratureSource> Create(const QuadratureSpec& spec,
                                                 QuadratureRuleCache& cache,
                                                 int dimension = D) {
    if constexpr (D != Eigen::Dynamic) dimension = D;
    if (dimension < 1 || dimension > MaxD) {
      return absl::InvalidArgumentError(
          absl::StrCat("quadrature: the dimension must be in [1, ", MaxD, "], got ", dimension));
    }
    QuadratureSource source;
    source.spec_ = spec;
    source.dimension_ = dimension;
    if (spec.kind == QuadratureKind::kMonteCarlo) {
      if (absl::Status status = spec.Validate(); !status.ok()) return status;
      source.monte_carlo_samples_ = spec.order;
      source.rule_ = std::make_shared<Rule>();
      source.rule_->points.resize(dimension, spec.order);
      source.rule_->weights = Eigen::VectorXd::Constant(spec.order, 1.0 / spec.order);
      return source;
    }
    absl::StatusOr<std::shared_ptr<const QuadratureRule>> rule = cache.Get(dimension, spec);
    if (!rule.ok()) return rule.status();
    source.rule_ = std::make_shared<Rule>(ToFixedQuadratureRule<D, MaxD>(**rule));
    return source;
  }

  // A copy for one search (one thread): deterministic rules are shared and
  // read-only; a Monte Carlo source gets its own scratch points.
  QuadratureSource ForSearch() const {
    QuadratureSource copy = *this;
    if (monte_carlo_samples_ > 0) copy.rule_ = std::make_shared<Rule>(*rule_);
    return copy;
  }

  // The rule for one expectation. For Monte Carlo: monte_carlo_samples fresh
  // N(0, I) draws, point by point, coordinate by coordinate.
  const Rule& Draw(Rng& rng) {
    if (monte_carlo_samples_ > 0) {
      const int dimension = this->dimension();
      for (int k = 0; k < monte_carlo_samples_; ++k) {
        for (int j = 0; j < dimension; ++j) rule_->points(j, k) = rng.Normal();
      }
    }
    return *rule_;
  }

  // d: the constant D, or the run-time one.
  int dimension() const {
    if constexpr (D == Eigen::Dynamic) {
      return dimension_;
    } else {
      return D;
    }
  }

  const QuadratureSpec& spec() const { return spec_; }
  bool is_monte_carlo() const { return monte_carlo_samples_ > 0; }
  // The deterministic single point at the mean (the "mean" rule, or a
  // one-point Gauss–Hermite or Smolyak rule).
  bool is_mean() const {
    return monte_carlo_samples_ == 0 && rule_ != nullptr && rule_->size() == 1 &&
           rule_->mean_point == 0;
  }

 private:
  QuadratureSpec spec_;
  int dimension_ = D;
  int monte_carlo_samples_ = 0;
  // Shared between searches for deterministic rules (never written after
  // Create); private to one search for Monte Carlo (written by Draw).
  std::shared_ptr<Rule> rule_;
};

}  // namespace rbplan

#endif  // RBPLAN_CORE_PLANNERS_QUADRATURE_SOURCE_H_
