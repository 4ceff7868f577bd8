#include "core/plugin/plugin_model.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <set>
#include <utility>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"

namespace rbplan {
namespace {

double Uniform(void* state) { return static_cast<Rng*>(state)->Uniform(); }
double Normal(void* state) { return static_cast<Rng*>(state)->Normal(); }

// [a-z] then [a-z0-9] and `extra`.
bool IsIdentifier(const char* text, absl::string_view extra) {
  if (text == nullptr || !absl::ascii_islower(static_cast<unsigned char>(text[0]))) return false;
  for (const char* c = text; *c != '\0'; ++c) {
    const unsigned char u = static_cast<unsigned char>(*c);
    if (!absl::ascii_islower(u) && !absl::ascii_isdigit(u) && extra.find(*c) == extra.npos) {
      return false;
    }
  }
  return true;
}

std::string TextOr(const char* text, absl::string_view otherwise) {
  return text == nullptr ? std::string(otherwise) : std::string(text);
}

// The plug-in's own message, bounded, as the model's error.
constexpr size_t kErrorBytes = 512;

}  // namespace

PluginRandom::PluginRandom(Rng* rng) : random_{rng, &Uniform, &Normal} {}

absl::StatusOr<std::shared_ptr<const PluginModelFamily>> PluginModelFamily::FromTable(
    const rbplan_model_plugin* table, std::shared_ptr<const void> library, std::string origin) {
  const auto wrong = [&origin](absl::string_view why) {
    return absl::FailedPreconditionError(absl::StrCat("model plug-in ", origin, ": ", why));
  };
  if (table == nullptr)
    return wrong(absl::StrCat(RBPLAN_MODEL_PLUGIN_ENTRY_POINT, "() returned NULL"));
  if (table->abi_version != RBPLAN_MODEL_ABI_VERSION) {
    return wrong(absl::StrCat("built for model ABI version ", table->abi_version,
                              "; this rbplan speaks version ", RBPLAN_MODEL_ABI_VERSION,
                              " (rebuild the plug-in against this rbplan's headers)"));
  }
  // A table of version 1 from before the fields added at its end is shorter
  // than this header's; those fields are then absent (model_plugin_abi.h).
  if (table->table_size < RBPLAN_MODEL_PLUGIN_TABLE_SIZE_V1) {
    return wrong(absl::StrCat("its table has ", table->table_size, " bytes, version ",
                              RBPLAN_MODEL_ABI_VERSION, "'s has at least ",
                              RBPLAN_MODEL_PLUGIN_TABLE_SIZE_V1));
  }
  rbplan_model_plugin copy{};
  std::memcpy(&copy, table, std::min<size_t>(table->table_size, sizeof copy));
  table = &copy;
  if (!IsIdentifier(table->name, "-")) {
    return wrong(
        absl::StrCat("its name \"", TextOr(table->name, "(null)"), "\" is not [a-z][a-z0-9-]*"));
  }
  if (table->version == nullptr || table->version[0] == '\0') return wrong("it has no version");
  const struct {
    const void* function;
    const char* name;
  } required[] = {
      {reinterpret_cast<const void*>(table->create), "create"},
      {reinterpret_cast<const void*>(table->destroy), "destroy"},
      {reinterpret_cast<const void*>(table->shape), "shape"},
      {reinterpret_cast<const void*>(table->action_name), "action_name"},
      {reinterpret_cast<const void*>(table->terminal_event_name), "terminal_event_name"},
      {reinterpret_cast<const void*>(table->terminal_event_reward), "terminal_event_reward"},
      {reinterpret_cast<const void*>(table->state_component_name), "state_component_name"},
      {reinterpret_cast<const void*>(table->state_component_is_angle), "state_component_is_angle"},
      {reinterpret_cast<const void*>(table->observation_component_is_angle),
       "observation_component_is_angle"},
      {reinterpret_cast<const void*>(table->sample_initial_sampled), "sample_initial_sampled"},
      {reinterpret_cast<const void*>(table->initial_analytic), "initial_analytic"},
      {reinterpret_cast<const void*>(table->sample_sampled_transition),
       "sample_sampled_transition"},
      {reinterpret_cast<const void*>(table->analytic_transition), "analytic_transition"},
      {reinterpret_cast<const void*>(table->measure), "measure"},
      {reinterpret_cast<const void*>(table->observation_noise), "observation_noise"},
      {reinterpret_cast<const void*>(table->check_observation), "check_observation"},
      {reinterpret_cast<const void*>(table->evaluate_step), "evaluate_step"},
  };
  for (const auto& entry : required) {
    if (entry.function == nullptr) return wrong(absl::StrCat("its table has no ", entry.name));
  }
  const struct {
    const void* function;
    const char* name;
  } full_state_views[] = {
      {reinterpret_cast<const void*>(table->sample_transition), "sample_transition"},
      {reinterpret_cast<const void*>(table->sample_observation), "sample_observation"},
      {reinterpret_cast<const void*>(table->observation_log_likelihood),
       "observation_log_likelihood"},
  };
  for (const auto& entry : full_state_views) {
    for (const auto& other : full_state_views) {
      if (entry.function != nullptr && other.function == nullptr) {
        return wrong(absl::StrCat("its table has ", entry.name, " but no ", other.name,
                                  " (the full-state views come all three or none)"));
      }
    }
  }
  if (table->num_parameters < 0 || table->num_parameters > RBPLAN_MODEL_MAX_PARAMETERS) {
    return wrong(absl::StrCat("it declares ", table->num_parameters, " parameters (at most ",
                              RBPLAN_MODEL_MAX_PARAMETERS, ")"));
  }
  if (table->num_parameters > 0 && table->parameters == nullptr) {
    return wrong("it declares parameters but gives none");
  }
  std::shared_ptr<PluginModelFamily> family(new PluginModelFamily());
  std::set<std::string> names;
  for (int i = 0; i < table->num_parameters; ++i) {
    const rbplan_model_parameter& p = table->parameters[i];
    if (!IsIdentifier(p.name, "_")) {
      return wrong(absl::StrCat("parameter ", i, "'s name \"", TextOr(p.name, "(null)"),
                                "\" is not [a-z][a-z0-9_]*"));
    }
    if (!names.insert(p.name).second) {
      return wrong(absl::StrCat("parameter ", p.name, " is declared twice"));
    }
    if (!std::isfinite(p.minimum) || !std::isfinite(p.maximum) || !std::isfinite(p.default_value) ||
        p.minimum > p.maximum || p.default_value < p.minimum || p.default_value > p.maximum ||
        (p.integer != 0 && p.default_value != std::floor(p.default_value))) {
      return wrong(absl::StrCat("parameter ", p.name, ": its default ", p.default_value,
                                " is not a ", p.integer != 0 ? "whole number" : "number",
                                " in its bounds [", p.minimum, ", ", p.maximum, "]"));
    }
    family->parameters_.push_back(PluginParameter{
        p.name, TextOr(p.description, ""), p.default_value, p.minimum, p.maximum, p.integer != 0});
  }
  family->table_ = copy;
  family->library_ = std::move(library);
  family->origin_ = std::move(origin);
  family->name_ = table->name;
  family->version_ = table->version;
  family->description_ = TextOr(table->description, "");
  return std::shared_ptr<const PluginModelFamily>(std::move(family));
}

absl::StatusOr<std::vector<double>> PluginModelFamily::ResolveParameters(
    const std::map<std::string, double>& given, const std::string& field) const {
  std::vector<double> values;
  values.reserve(parameters_.size());
  size_t used = 0;
  for (const PluginParameter& p : parameters_) {
    const auto found = given.find(p.name);
    if (found == given.end()) {
      values.push_back(p.default_value);
      continue;
    }
    ++used;
    const double value = found->second;
    const std::string where = absl::StrCat(field, ".", p.name);
    if (!std::isfinite(value) || value < p.minimum || value > p.maximum) {
      return absl::InvalidArgumentError(
          absl::StrCat(where, ": ", value, " is outside [", p.minimum, ", ", p.maximum, "]"));
    }
    if (p.integer && value != std::floor(value)) {
      return absl::InvalidArgumentError(
          absl::StrCat(where, ": must be a whole number, got ", value));
    }
    values.push_back(value);
  }
  if (used != given.size()) {
    std::set<absl::string_view> known;
    for (const PluginParameter& p : parameters_) known.insert(p.name);
    for (const auto& [name, value] : given) {
      if (known.count(name) == 0) {
        return absl::InvalidArgumentError(
            absl::StrCat(field, ".", name, ": model ", name_, " has no such parameter"));
      }
    }
  }
  return values;
}

absl::StatusOr<std::shared_ptr<const PluginModel>> PluginModelFamily::Create(
    const std::vector<double>& values, const std::string& field) const {
  if (values.size() != parameters_.size()) {
    return absl::InvalidArgumentError(absl::StrCat(field, ": model ", name_, " takes ",
                                                   parameters_.size(), " parameters, got ",
                                                   values.size()));
  }
  char error[kErrorBytes] = {0};
  void* instance = table_.create(values.data(), error, sizeof(error));
  if (instance == nullptr) {
    error[sizeof(error) - 1] = '\0';
    return absl::InvalidArgumentError(absl::StrCat(
        field, ": model ", name_, ": ", error[0] == '\0' ? "the parameters make no model" : error));
  }
  std::shared_ptr<PluginModel> model(new PluginModel());
  model->family_ = shared_from_this();
  model->model_ = instance;  // destroyed by ~PluginModel from here on
  model->values_ = values;
  table_.shape(instance, &model->shape_);
  const rbplan_model_shape& s = model->shape_;
  const auto out_of_bounds = [&](absl::string_view what, int value, int low, int high) {
    return absl::FailedPreconditionError(absl::StrCat("model plug-in ", origin_, ": its shape has ",
                                                      what, " = ", value, ", outside [", low, ", ",
                                                      high, "]"));
  };
  if (s.sampled_dim < 1 || s.sampled_dim > RBPLAN_MODEL_MAX_SAMPLED_DIM) {
    return out_of_bounds("sampled_dim", s.sampled_dim, 1, RBPLAN_MODEL_MAX_SAMPLED_DIM);
  }
  if (s.analytic_dim < 1 || s.analytic_dim > RBPLAN_MODEL_MAX_ANALYTIC_DIM) {
    return out_of_bounds("analytic_dim", s.analytic_dim, 1, RBPLAN_MODEL_MAX_ANALYTIC_DIM);
  }
  if (s.observation_dim < 1 || s.observation_dim > RBPLAN_MODEL_MAX_OBSERVATION_DIM) {
    return out_of_bounds("observation_dim", s.observation_dim, 1, RBPLAN_MODEL_MAX_OBSERVATION_DIM);
  }
  if (s.num_actions < 1 || s.num_actions > RBPLAN_MODEL_MAX_ACTIONS) {
    return out_of_bounds("num_actions", s.num_actions, 1, RBPLAN_MODEL_MAX_ACTIONS);
  }
  if (s.num_terminal_events < 0 || s.num_terminal_events > RBPLAN_MODEL_MAX_TERMINAL_EVENTS) {
    return out_of_bounds("num_terminal_events", s.num_terminal_events, 0,
                         RBPLAN_MODEL_MAX_TERMINAL_EVENTS);
  }
  if (s.max_steps < 1) return out_of_bounds("max_steps", s.max_steps, 1, INT32_MAX);
  if (!(s.discount > 0.0 && s.discount <= 1.0)) {
    return absl::FailedPreconditionError(absl::StrCat("model plug-in ", origin_, ": its discount ",
                                                      s.discount, " is outside (0, 1]"));
  }
  const auto named = [&](const char* text, absl::string_view what,
                         int index) -> absl::StatusOr<std::string> {
    if (text == nullptr || text[0] == '\0') {
      return absl::FailedPreconditionError(
          absl::StrCat("model plug-in ", origin_, ": ", what, " ", index, " has no name"));
    }
    return std::string(text);
  };
  for (int a = 0; a < s.num_actions; ++a) {
    absl::StatusOr<std::string> name = named(table_.action_name(instance, a), "action", a);
    if (!name.ok()) return name.status();
    model->action_names_.push_back(*std::move(name));
  }
  for (int e = 0; e < s.num_terminal_events; ++e) {
    absl::StatusOr<std::string> name =
        named(table_.terminal_event_name(instance, e), "terminal event", e);
    if (!name.ok()) return name.status();
    model->event_names_.push_back(*std::move(name));
    const double reward = table_.terminal_event_reward(instance, e);
    if (!std::isfinite(reward)) {
      return absl::FailedPreconditionError(absl::StrCat(
          "model plug-in ", origin_, ": terminal event ", e, "'s reward is not finite"));
    }
    model->event_rewards_.push_back(reward);
  }
  const int state_dim = s.sampled_dim + s.analytic_dim;
  for (int c = 0; c < state_dim; ++c) {
    absl::StatusOr<std::string> name =
        named(table_.state_component_name(instance, c), "state component", c);
    if (!name.ok()) return name.status();
    model->component_names_.push_back(*std::move(name));
    const bool angle = table_.state_component_is_angle(instance, c) != 0;
    if (angle && c >= s.sampled_dim) {
      return absl::FailedPreconditionError(
          absl::StrCat("model plug-in ", origin_, ": state component ", c,
                       " is an angle but analytic (only sampled components may be angles)"));
    }
    model->state_angles_.push_back(angle);
  }
  for (int c = 0; c < s.observation_dim; ++c) {
    model->observation_angles_.push_back(table_.observation_component_is_angle(instance, c) != 0);
  }
  return std::shared_ptr<const PluginModel>(std::move(model));
}

PluginModel::~PluginModel() {
  if (model_ != nullptr) table().destroy(model_);
}

absl::Status PluginModel::CheckObservation(const double* observation) const {
  char error[kErrorBytes] = {0};
  if (table().check_observation(model_, observation, error, sizeof(error)) == 0) {
    return absl::OkStatus();
  }
  error[sizeof(error) - 1] = '\0';
  return absl::InvalidArgumentError(error[0] == '\0' ? "observation: refused by the model" : error);
}

}  // namespace rbplan
