#ifndef RBPLAN_CORE_PLANNERS_TREE_EXPORT_H_
#define RBPLAN_CORE_PLANNERS_TREE_EXPORT_H_

// What an exported tree (PlanRequest.tree_depth) says of a belief node beyond
// its counts: the belief summary of its weighted particles B(hao)/W(hao)
// (PlanTreeBelief). Computed while flattening a tree only, so nothing here
// runs during the search.
//
// Angles: a model may declare the state components that are angles,
//   static constexpr std::array<int, K> kAngleStateComponents;
// (LocalizationModel: {2}, the heading), or answer at run time with
// angle_state_components() (AngleStateComponents, core/models/rb_model.h).
// Those get circular moments, as a session's belief summary does; a model
// without either has none.

#include <Eigen/Core>
#include <cmath>
#include <optional>
#include <type_traits>
#include <vector>

#include "absl/types/span.h"
#include "core/math/circular_statistics.h"
#include "core/models/rb_model.h"
#include "core/planners/plan_result.h"

namespace rbplan {
namespace planner_internal {

// A covariance over s^α placed in the full state, zero elsewhere. Compose
// places s^α somewhere in the state; composing unit vectors finds where,
// whatever the model's layout.
template <typename Model>
StateCovarianceOf<Model> EmbedAlphaCovariance(const Model& model,
                                              const typename Model::AlphaCovariance& covariance) {
  const int alpha_dim = AlphaDim(model);
  Eigen::Matrix<double, Model::kStateDim, Model::kAlphaDim, Eigen::ColMajor,
                kMaxStateDimOf<Model>, kMaxAlphaDimOf<Model>>
      embed;
  embed.resize(StateDim(model), alpha_dim);
  for (int j = 0; j < alpha_dim; ++j) {
    typename Model::AlphaState unit = Model::AlphaState::Zero(alpha_dim);
    unit(j) = 1.0;
    embed.col(j) = model.Compose(Model::PiState::Zero(PiDim(model)), unit);
  }
  return embed * covariance * embed.transpose();
}

// The summary of a node's particles: full-state means `means`, their own
// covariances `covariances` (empty: every particle is a point) and weights
// `weights` up to a common factor (the node's relative W(hao)). Negative or
// non-finite weights count as zero, as in the search; when no weight is
// positive every particle counts the same, which is how the search then
// draws from B(hao) (PomcpowSearch::SelectEntry). None for no particles.
// D may be Eigen::Dynamic with the bound MaxD (the size is then the means').
template <int D, int MaxD = D>
std::optional<PlanTreeBelief> SummarizeNodeBelief(
    const std::vector<VectorOf<D, MaxD>>& means,
    const std::vector<SquareMatrixOf<D, MaxD>>& covariances, std::vector<double> weights,
    absl::Span<const int> angle_components) {
  if (means.empty() || weights.size() != means.size() ||
      (!covariances.empty() && covariances.size() != means.size())) {
    return std::nullopt;
  }
  double sum = 0.0;
  for (double& w : weights) {
    if (!(std::isfinite(w) && w > 0.0)) w = 0.0;
    sum += w;
  }
  if (!(sum > 0.0 && std::isfinite(sum))) {
    for (double& w : weights) w = 1.0;
    sum = static_cast<double>(weights.size());
  }
  double sum_squares = 0.0;
  for (double& w : weights) {
    w /= sum;
    sum_squares += w * w;
  }
  const int d = static_cast<int>(means.front().size());
  SquareMatrixOf<D, MaxD> within = SquareMatrixOf<D, MaxD>::Zero(d, d);
  for (size_t i = 0; i < covariances.size(); ++i) within += weights[i] * covariances[i];
  const AngleAwareMoments<D, MaxD> moments = AngleAwareBeliefMoments<D, MaxD>(
      absl::MakeConstSpan(means), absl::MakeConstSpan(weights), within, angle_components);
  PlanTreeBelief belief;
  belief.mean.assign(moments.mean.data(), moments.mean.data() + d);
  belief.covariance.reserve(static_cast<size_t>(d * d));
  for (int r = 0; r < d; ++r) {
    for (int c = 0; c < d; ++c) belief.covariance.push_back(moments.covariance(r, c));
  }
  for (size_t i = 0; i < moments.angles.size(); ++i) {
    belief.angles.push_back({angle_components[i], moments.angles[i].mean,
                             moments.angles[i].mean_resultant_length, moments.angles[i].stddev});
  }
  belief.normalized_ess = 1.0 / (sum_squares * static_cast<double>(weights.size()));
  return belief;
}

}  // namespace planner_internal
}  // namespace rbplan

#endif  // RBPLAN_CORE_PLANNERS_TREE_EXPORT_H_
