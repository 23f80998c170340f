// Reward-weight search with NLopt: maximises an injected, expensive, noisy objective (in
// uavarena: the validation score after a fixed training budget) over box-bounded weights.
//
// Files in out_dir:
//   evals.csv  one line per finished evaluation, appended durably as it finishes:
//                id,<name 1>,...,<name n>,score,ci_lo,ci_hi,wall_s
//              numbers in shortest round-trip form, so a replay reads back the exact doubles.
//   best.ini   the best weights so far, rewritten atomically on every improvement, in the INI
//              form Boost.Program_options reads: a parameter `reward.data_weight` is written as
//              `data_weight = ...` under a `[reward]` header (split at the last dot; names
//              without a dot come first, before any header). Comment lines (#) give the score.
//
// Resume: NLopt is deterministic given the algorithm, bounds, start point, budgets and seed, so
// a killed search is continued by replaying it: the log is read back (after dropping a partial
// last line) and the k-th point NLopt asks for is answered from line k of the log when its
// coordinates match to within 1e-12, without calling the objective. A point that does not
// match means the log came from a different configuration: run_tuner throws FileError.
//
// Pure C++ over NLopt; no LibTorch. nlopt::srand sets NLopt's process-wide seed, so run one
// search at a time per process.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "core/stats.h"

namespace uavarena {

// One tuned parameter: a full config key and its box.
struct TuneParameter {
  std::string name;  // e.g. "reward.data_weight"; letters, digits, '_', '-', '.'
  double lower = 0.0;
  double upper = 1.0;
  double initial = 0.5;  // must lie in [lower, upper]
};

struct TuneConfig {
  // LN_SBPLX, LN_COBYLA, LN_BOBYQA (local, derivative-free) or GN_CRS2_LM, GN_ESCH (global).
  std::string algorithm = "LN_SBPLX";
  // Optional local polish (one of the LN_ algorithms) started from the best point of a global
  // algorithm; empty for none. Not allowed after a local algorithm.
  std::string local_algorithm;
  // Share of max_evals kept for the polish when local_algorithm is set (0 < f < 1).
  double local_fraction = 0.25;
  int max_evals = 100;       // evaluation budget, replayed ones included; 0 = unlimited
  double max_seconds = 0.0;  // wall-time budget in seconds; 0 = unlimited
  // At least one of max_evals and max_seconds must be set. The wall time counts the logged
  // wall_s of replayed evaluations plus this run's time, so a resumed search keeps its budget.
  uint64_t seed = 1;       // passed to nlopt::srand before each NLopt run
  double xtol_rel = 1e-4;  // local algorithms stop when steps get this small (0 = off)
  // Initial step of local algorithms, as a fraction of each parameter's range.
  double initial_step_fraction = 0.1;
  std::vector<TuneParameter> params;
};

// What the objective reports for one point. NaN scores (or exceptions) stop the search.
struct ObjectiveResult {
  double score = std::numeric_limits<double>::quiet_NaN();  // to maximise
  Interval ci{std::numeric_limits<double>::quiet_NaN(),     // confidence interval of the
              std::numeric_limits<double>::quiet_NaN()};    // score; NaN if unknown
};

// The objective: called with a point inside the bounds and its evaluation id (0, 1, ...).
using Objective = std::function<ObjectiveResult(const std::vector<double>& x, int eval_id)>;

// One finished evaluation (a line of evals.csv).
struct EvalRecord {
  int id = -1;
  std::vector<double> x;  // the evaluated point, after clipping to the bounds
  double score = std::numeric_limits<double>::quiet_NaN();
  Interval ci{std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
  double wall_s = 0.0;    // time the objective took (the original run's for a replay)
  bool replayed = false;  // answered from evals.csv instead of calling the objective
};

// Called after every evaluation, replayed ones included, with it and the best so far.
using TuneProgress = std::function<void(const EvalRecord& latest, const EvalRecord& best)>;

struct TuneResult {
  bool found = false;  // at least one evaluation finished; `best` is valid only then
  EvalRecord best;
  std::vector<EvalRecord> evaluations;  // in order, replayed ones included
  int objective_calls = 0;              // evaluations computed in this run
  int replayed = 0;                     // evaluations answered from the log
  // Why the search ended: "max_evals reached", "max_seconds reached", "xtol reached",
  // "ftol reached", "success", "roundoff limited", "objective returned NaN at evaluation 7",
  // "objective failed at evaluation 7: <what>"; with a polish, "<global>; polish: <local>".
  std::string stop_reason;
  bool stopped_by_objective = false;  // the objective threw or returned NaN
};

// Names accepted in TuneConfig::algorithm and local_algorithm.
std::vector<std::string> tune_algorithm_names();

// Checks a configuration; throws std::invalid_argument naming the field and the problem.
void validate_tune_config(const TuneConfig& config);

// The best.ini text for a point (what run_tuner writes), with `comment` lines prefixed by #.
std::string format_best_ini(const std::vector<TuneParameter>& params, const std::vector<double>& x,
                            const std::vector<std::string>& comment = {});

// Runs the search. out_dir is created if needed. Without `resume`, an existing non-empty
// evals.csv is an error (FileError) rather than being overwritten; with it, a missing log
// starts a fresh search. Throws std::invalid_argument for a bad config and FileError for file
// problems or a log that does not match the configuration; an objective that fails or returns
// NaN does not throw but ends the search (see TuneResult::stop_reason). The failed evaluation
// is not logged, so a resume retries it.
TuneResult run_tuner(const TuneConfig& config, const Objective& objective,
                     const std::string& out_dir, bool resume,
                     const TuneProgress& progress = nullptr);

}  // namespace uavarena
