#ifndef RBPLAN_CORE_PLUGIN_MODEL_PLUGIN_ABI_H_
#define RBPLAN_CORE_PLUGIN_MODEL_PLUGIN_ABI_H_

/* The binary interface between rbplan and a model plug-in (docs/MODELS.md).
 *
 * A plug-in is a shared library that exports one C function,
 *
 *     const rbplan_model_plugin* rbplan_get_model_plugin(void);
 *
 * returning a table that lives as long as the library. The table describes
 * the model family (name, version, parameters) and gives the functions of a
 * Rao-Blackwellized model (the paper, Section III; core/models/rb_model.h):
 * the state is a sampled part s^pi of `sampled_dim` components and an
 * analytic part s^alpha of `analytic_dim` components which, given the sampled
 * part's path, is linear-Gaussian:
 *
 *     s'^pi    ~ p(. | s^pi, a)                    sample_sampled_transition
 *     s'^alpha = F s^alpha + b + w, w ~ N(0, Q)    analytic_transition (F, b, Q
 *                                                  may depend on s^pi, s'^pi, a)
 *     o        = h(s^pi, s^alpha) + v, v ~ N(0, R) measure, observation_noise
 *                                                  (R may depend on s^pi)
 *
 * Only C types cross the boundary, so that a plug-in built by another
 * compiler or standard library than the server's still works: the ABI is
 * this header's, versioned by RBPLAN_MODEL_ABI_VERSION. The host refuses a
 * table whose abi_version is not its own, naming both.
 *
 * Conventions, for every function below:
 * - `model` is what `create` returned; a model is immutable once created and
 *   its functions are called from several threads at once, so they must not
 *   write to it (no caches without their own synchronization).
 * - Vectors are arrays of doubles of the stated length; matrices are
 *   column-major (Eigen's default), n x n for an n-dimensional part. The host
 *   owns every array and never passes NULL for one.
 * - Randomness comes only from the `rbplan_random` passed in, so that a seed
 *   gives the same beliefs, plans and worlds on every run (determinism is the
 *   host's: docs/ARCHITECTURE.md, Invariants).
 * - Errors are returned as a nonzero int with a message written, NUL
 *   terminated, into `error` (at most `error_size` bytes including the NUL).
 *   Functions without an error return must not fail for inputs of the stated
 *   shapes; they must return finite numbers for finite inputs.
 */

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Incremented whenever this header's tables change in a way an older host or
 * plug-in would misread. */
#define RBPLAN_MODEL_ABI_VERSION 1

/* The exported function's name. */
#define RBPLAN_MODEL_PLUGIN_ENTRY_POINT "rbplan_get_model_plugin"

/* Bounds the host checks at creation (its filters keep states on the stack). */
#define RBPLAN_MODEL_MAX_SAMPLED_DIM 8
#define RBPLAN_MODEL_MAX_ANALYTIC_DIM 16
#define RBPLAN_MODEL_MAX_OBSERVATION_DIM 48
#define RBPLAN_MODEL_MAX_ACTIONS 64
#define RBPLAN_MODEL_MAX_TERMINAL_EVENTS 4
#define RBPLAN_MODEL_MAX_PARAMETERS 64

/* The host's seeded random stream. */
typedef struct rbplan_random {
  void* state;
  double (*uniform)(void* state); /* in [0, 1) */
  double (*normal)(void* state);  /* standard normal */
} rbplan_random;

/* One parameter of the model family, a number. CreateSession passes a value
 * for some of them by name; the others take their default. The host checks
 * that a value is finite, within [minimum, maximum] and, if `integer`, a
 * whole number before `create` sees it. */
typedef struct rbplan_model_parameter {
  const char* name; /* [a-z][a-z0-9_]*, unique in the family */
  const char* description;
  double default_value;
  double minimum;
  double maximum;
  int integer; /* nonzero: whole numbers only */
} rbplan_model_parameter;

/* The sizes and constants of one model (one parameter set). */
typedef struct rbplan_model_shape {
  int sampled_dim;         /* 1 .. RBPLAN_MODEL_MAX_SAMPLED_DIM */
  int analytic_dim;        /* 1 .. RBPLAN_MODEL_MAX_ANALYTIC_DIM */
  int observation_dim;     /* 1 .. RBPLAN_MODEL_MAX_OBSERVATION_DIM */
  int num_actions;         /* 1 .. RBPLAN_MODEL_MAX_ACTIONS */
  int num_terminal_events; /* 0 .. RBPLAN_MODEL_MAX_TERMINAL_EVENTS */
  int max_steps;           /* an episode ends after this many steps; >= 1 */
  double discount;         /* in (0, 1] */
} rbplan_model_shape;

/* What landing in s' after an action gives: a running reward, and which
 * terminal event s' is in (-1: none; the episode goes on). The step's reward
 * is running_reward + terminal_event_reward(terminal_event). */
typedef struct rbplan_step_outcome {
  double running_reward;
  int terminal_event;
} rbplan_step_outcome;

typedef struct rbplan_model_plugin {
  /* RBPLAN_MODEL_ABI_VERSION as the plug-in was built: first, so that a host
   * of any version can read it. */
  uint32_t abi_version;
  /* sizeof(rbplan_model_plugin) as the plug-in was built. */
  uint32_t table_size;

  const char* name;        /* [a-z][a-z0-9_-]*: what CreateSession names */
  const char* version;     /* the plug-in's own version, e.g. "1.2.0" */
  const char* description; /* one line */
  int num_parameters;      /* 0 .. RBPLAN_MODEL_MAX_PARAMETERS */
  const rbplan_model_parameter* parameters;

  /* A model from `values` (num_parameters of them, in the order of
   * `parameters`, each already checked against its bounds). NULL, with a
   * message naming the parameter ("width: must exceed 2 * margin"), when the
   * values together make no model. */
  void* (*create)(const double* values, char* error, size_t error_size);
  void (*destroy)(void* model);
  void (*shape)(const void* model, rbplan_model_shape* shape);

  /* Names for the API, the viewer and logs; the strings live as long as
   * the model. Components are numbered sampled first, then analytic. */
  const char* (*action_name)(const void* model, int action);
  const char* (*terminal_event_name)(const void* model, int event);
  double (*terminal_event_reward)(const void* model, int event);
  const char* (*state_component_name)(const void* model, int component);
  /* Nonzero for a component that is an angle in radians: the host wraps
   * it to (-pi, pi] and averages it on the circle. Only sampled components
   * and observation components may be angles. */
  int (*state_component_is_angle)(const void* model, int component);
  int (*observation_component_is_angle)(const void* model, int component);

  /* The initial belief: s^pi sampled; s^alpha | s^pi ~ N(mean, covariance),
   * the same for every particle. */
  void (*sample_initial_sampled)(const void* model, rbplan_random* random, double* sampled);
  void (*initial_analytic)(const void* model, double* mean, double* covariance);

  /* The dynamics and the sensor, as in the header comment. */
  void (*sample_sampled_transition)(const void* model, const double* sampled, int action,
                                    rbplan_random* random, double* sampled_next);
  void (*analytic_transition)(const void* model, const double* sampled, const double* sampled_next,
                              int action, double* f, double* b, double* q);
  void (*measure)(const void* model, const double* sampled, const double* analytic,
                  double* observation);
  void (*observation_noise)(const void* model, const double* sampled, double* r);

  /* 0 when `observation` (observation_dim values, any doubles a client sent)
   * is one the sensor can give; else nonzero and why, naming the component
   * ("observation[2]: a range must be >= 0"). NaN and infinities reach it. */
  int (*check_observation)(const void* model, const double* observation, char* error,
                           size_t error_size);

  void (*evaluate_step)(const void* model, const double* sampled_next, const double* analytic_next,
                        int action, rbplan_step_outcome* outcome);

  /* Optional (NULL when absent). A rollout policy from a point estimate of
   * the state (the host's default: uniformly random actions), and an
   * estimate of the discounted return from a state (default: 0). */
  int (*rollout_action)(const void* model, const double* sampled, const double* analytic_mean);
  double (*leaf_value)(const void* model, const double* sampled, const double* analytic);

  /* Added to version 1 after its first release, at the end so that the
   * fields above keep their offsets: a host reads them only when table_size
   * covers them (a table built before they existed has them absent), and a
   * host built before them ignores them.
   *
   * Optional, all three or none (NULL when absent): the full-state views of
   * the same model, which the SIR filter and the planners on full states
   * (POMCP, POMCPOW) call thousands of times a plan. Absent, the host makes
   * them from the functions above: the sampled draw, then s'^alpha from
   * N(F s^alpha + b, Q), one normal per component; h plus a draw from
   * N(0, R(s^pi)); the Gaussian log density of the residual, angles wrapped.
   * A plug-in gives them itself to compute them as cheaply as a compiled-in
   * model does (F = I, R = sigma^2 I known without building a matrix). They
   * must be that same distribution and density (rbplan-model-check compares
   * them); their draws may come in another order. A state is the sampled
   * components, then the analytic ones (sampled_dim + analytic_dim values).
   * The host wraps the angle components of what the samplers write; the
   * likelihood wraps the residual's angle components itself. */
  void (*sample_transition)(const void* model, const double* state, int action,
                            rbplan_random* random, double* state_next);
  void (*sample_observation)(const void* model, const double* state, rbplan_random* random,
                             double* observation);
  double (*observation_log_likelihood)(const void* model, const double* observation,
                                       const double* state);
} rbplan_model_plugin;

/* The size of the first version 1 table, before the fields added at its end:
 * the least table_size a host of this header accepts. */
#define RBPLAN_MODEL_PLUGIN_TABLE_SIZE_V1 (offsetof(rbplan_model_plugin, sample_transition))

/* The one function a plug-in exports (RBPLAN_MODEL_PLUGIN_ENTRY_POINT). */
typedef const rbplan_model_plugin* (*rbplan_model_plugin_entry)(void);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* RBPLAN_CORE_PLUGIN_MODEL_PLUGIN_ABI_H_ */
