// Quadrature specs (validation, text form) and the rules that are not
// Gauss–Hermite or Smolyak (the mean, the cubature, Monte Carlo; kAuto picks) (docs/ARCHITECTURE.md, Quadrature). gauss_hermite.cc and
// smolyak_rule.cc hold the other builders.

#include "core/quadrature/quadrature_rule.h"

#include <cmath>
#include <string>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"
#include "core/quadrature/quadrature_internal.h"

namespace rbplan {
namespace {

using quadrature_internal::kMaxDimension;
using quadrature_internal::kMaxGaussHermitePoints;
using quadrature_internal::kMaxMonteCarloSamples;
using quadrature_internal::kMaxRulePoints;
using quadrature_internal::kMaxSmolyakLevel;

absl::Status CheckOrder(int order, int max_order, absl::string_view what) {
  if (order < 1 || order > max_order) {
    return absl::InvalidArgumentError(
        absl::StrCat("quadrature order (", what, ") must be in [1, ", max_order, "], got ", order));
  }
  return absl::OkStatus();
}

// A non-negative decimal integer with nothing else around it (SimpleAtoi
// would also take signs and whitespace, which a spec should not contain).
bool ParseOrder(absl::string_view text, int* order) {
  if (text.empty() || text.size() > 9) return false;
  for (const char c : text) {
    if (!absl::ascii_isdigit(static_cast<unsigned char>(c))) return false;
  }
  return absl::SimpleAtoi(text, order);
}

}  // namespace

absl::Status QuadratureSpec::Validate() const {
  switch (kind) {
    case QuadratureKind::kMean:
      return absl::OkStatus();  // `order` is ignored
    case QuadratureKind::kMonteCarlo:
      return CheckOrder(order, kMaxMonteCarloSamples, "Monte Carlo samples");
    case QuadratureKind::kGaussHermite:
      return CheckOrder(order, kMaxGaussHermitePoints, "Gauss-Hermite points a side");
    case QuadratureKind::kSmolyak:
      return CheckOrder(order, kMaxSmolyakLevel, "Smolyak level");
    case QuadratureKind::kCubature:
      return absl::OkStatus();  // `order` is ignored
    case QuadratureKind::kAuto:
      return CheckOrder(order, kMaxGaussHermitePoints, "auto: Gauss-Hermite points a side");
  }
  return absl::InvalidArgumentError(
      absl::StrCat("quadrature kind ", static_cast<int>(kind), " is not a QuadratureKind"));
}

std::string QuadratureSpec::ToString() const {
  switch (kind) {
    case QuadratureKind::kMean:
      return "mean";
    case QuadratureKind::kMonteCarlo:
      return absl::StrCat("monte-carlo(", order, ")");
    case QuadratureKind::kGaussHermite:
      return absl::StrCat("gauss-hermite(", order, ")");
    case QuadratureKind::kSmolyak:
      return absl::StrCat("smolyak(", order, ")");
    case QuadratureKind::kCubature:
      return "cubature";
    case QuadratureKind::kAuto:
      return absl::StrCat("auto(", order, ")");
  }
  return absl::StrCat("invalid-kind(", static_cast<int>(kind), ")");
}

absl::StatusOr<QuadratureSpec> ParseQuadratureSpec(const std::string& text) {
  // Case and surrounding blanks do not matter (the text comes from flags and
  // config files); the name and its argument are "name:<n>" or "name(<n>)",
  // with the short or the long name.
  const std::string lowered = absl::AsciiStrToLower(absl::StripAsciiWhitespace(text));
  const absl::string_view spec_text = lowered;
  const auto error = [&text](absl::string_view why) {
    return absl::InvalidArgumentError(absl::StrCat(
        "quadrature spec \"", text, "\": ", why,
        "; expected mean, cubature, mc:<n>, gh:<n>, smolyak:<q>, auto:<n> or "
        "monte-carlo(n), gauss-hermite(n), smolyak(q), auto(n)"));
  };

  QuadratureSpec spec;
  if (spec_text == "mean") {
    spec.kind = QuadratureKind::kMean;
    spec.order = 1;
    return spec;
  }
  if (spec_text == "cubature") {
    spec.kind = QuadratureKind::kCubature;
    spec.order = 1;
    return spec;
  }

  absl::string_view name;
  absl::string_view argument;
  if (const size_t colon = spec_text.find(':'); colon != absl::string_view::npos) {
    name = spec_text.substr(0, colon);
    argument = spec_text.substr(colon + 1);
  } else if (const size_t open = spec_text.find('(');
             open != absl::string_view::npos && absl::EndsWith(spec_text, ")")) {
    name = spec_text.substr(0, open);
    argument = spec_text.substr(open + 1, spec_text.size() - open - 2);
  } else {
    return error("unknown form");
  }

  if (name == "mc" || name == "monte-carlo") {
    spec.kind = QuadratureKind::kMonteCarlo;
  } else if (name == "gh" || name == "gauss-hermite") {
    spec.kind = QuadratureKind::kGaussHermite;
  } else if (name == "smolyak") {
    spec.kind = QuadratureKind::kSmolyak;
  } else if (name == "auto") {
    spec.kind = QuadratureKind::kAuto;
  } else if (name == "mean" || name == "cubature") {
    return error(absl::StrCat(name, " takes no order"));
  } else {
    return error(absl::StrCat("unknown quadrature kind \"", name, "\""));
  }
  if (!ParseOrder(argument, &spec.order)) {
    return error(absl::StrCat("order \"", argument, "\" is not a decimal number (digits only, ",
                              "at most 9)"));
  }
  if (absl::Status status = spec.Validate(); !status.ok()) {
    return error(status.message());
  }
  return spec;
}

QuadratureRule MeanRule(int dimension) {
  quadrature_internal::CheckPrecondition(dimension >= 1, "MeanRule", "dimension >= 1");
  QuadratureRule rule;
  rule.points = Eigen::MatrixXd::Zero(dimension, 1);
  rule.weights = Eigen::VectorXd::Ones(1);
  return rule;
}

QuadratureRule CubatureRule(int dimension) {
  quadrature_internal::CheckPrecondition(dimension >= 1, "CubatureRule", "dimension >= 1");
  QuadratureRule rule;
  rule.points = Eigen::MatrixXd::Zero(dimension, 2 * dimension);
  const double radius = std::sqrt(static_cast<double>(dimension));
  for (int i = 0; i < dimension; ++i) {
    rule.points(i, 2 * i) = radius;
    rule.points(i, 2 * i + 1) = -radius;
  }
  rule.weights = Eigen::VectorXd::Constant(2 * dimension, 1.0 / (2 * dimension));
  return rule;
}

QuadratureSpec ResolveAutoQuadrature(int dimension, const QuadratureSpec& spec) {
  if (spec.kind != QuadratureKind::kAuto) return spec;
  if (quadrature_internal::TensorPointCount(dimension, spec.order) <= kAutoMaxTensorPoints) {
    return {QuadratureKind::kGaussHermite, spec.order};
  }
  return {QuadratureKind::kCubature, 1};
}

QuadratureRule MonteCarloRule(int dimension, int n, Rng& rng) {
  quadrature_internal::CheckPrecondition(dimension >= 1, "MonteCarloRule", "dimension >= 1");
  quadrature_internal::CheckPrecondition(n >= 1, "MonteCarloRule", "n >= 1");
  QuadratureRule rule;
  rule.points.resize(dimension, n);
  // Column by column, coordinate by coordinate: the order of the draws is
  // part of "same seed, same rule" (docs/ARCHITECTURE.md, Invariants).
  for (int k = 0; k < n; ++k) {
    for (int j = 0; j < dimension; ++j) rule.points(j, k) = rng.Normal();
  }
  rule.weights = Eigen::VectorXd::Constant(n, 1.0 / n);
  return rule;
}

absl::StatusOr<QuadratureRule> BuildQuadratureRule(int dimension, const QuadratureSpec& spec) {
  if (dimension < 1 || dimension > kMaxDimension) {
    return absl::InvalidArgumentError(
        absl::StrCat("quadrature dimension must be in [1, ", kMaxDimension, "], got ", dimension));
  }
  if (absl::Status status = spec.Validate(); !status.ok()) return status;
  switch (spec.kind) {
    case QuadratureKind::kMean:
      return MeanRule(dimension);
    case QuadratureKind::kCubature:
      return CubatureRule(dimension);
    case QuadratureKind::kAuto:
      return BuildQuadratureRule(dimension, ResolveAutoQuadrature(dimension, spec));
    case QuadratureKind::kMonteCarlo:
      return absl::InvalidArgumentError(
          absl::StrCat("quadrature kind ", spec.ToString(),
                       " is drawn per use with MonteCarloRule, not built once"));
    case QuadratureKind::kGaussHermite: {
      const double points = quadrature_internal::TensorPointCount(dimension, spec.order);
      if (points > kMaxRulePoints) {
        return absl::InvalidArgumentError(
            absl::StrCat("quadrature order: ", spec.ToString(), " in dimension ", dimension,
                         " has ", points, " points, more than the limit of ", kMaxRulePoints));
      }
      return TensorGaussHermiteRule(dimension, spec.order);
    }
    case QuadratureKind::kSmolyak: {
      const double points =
          quadrature_internal::SmolyakPointCountBeforeMerge(dimension, spec.order);
      if (points > kMaxRulePoints) {
        return absl::InvalidArgumentError(absl::StrCat(
            "quadrature order: ", spec.ToString(), " in dimension ", dimension, " sums ", points,
            " tensor-product points, more than the limit of ", kMaxRulePoints));
      }
      return SmolyakRule(dimension, spec.order);
    }
  }
  // Unreachable: Validate rejects any other kind.
  return absl::InvalidArgumentError("quadrature kind is not a QuadratureKind");
}

}  // namespace rbplan
