#include "analysis/tuner.h"

#include <nlopt.hpp>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <chrono>
#include <cmath>
#include <exception>
#include <filesystem>
#include <map>
#include <set>
#include <stdexcept>

#include "core/atomic_file.h"
#include "core/ini.h"
#include "core/text.h"
#include "players/stop_signal.h"

namespace uavarena {
namespace {

struct AlgorithmName {
  const char* name;
  nlopt::algorithm algorithm;
  bool global;
};

constexpr AlgorithmName kAlgorithms[] = {
    {"LN_SBPLX", nlopt::LN_SBPLX, false},   {"LN_COBYLA", nlopt::LN_COBYLA, false},
    {"LN_BOBYQA", nlopt::LN_BOBYQA, false}, {"GN_CRS2_LM", nlopt::GN_CRS2_LM, true},
    {"GN_ESCH", nlopt::GN_ESCH, true},
};

const AlgorithmName* find_algorithm(const std::string& name) {
  for (const auto& a : kAlgorithms)
    if (name == a.name) return &a;
  return nullptr;
}

std::string algorithm_list() {
  std::string out;
  for (const auto& a : kAlgorithms) out += (out.empty() ? "" : ", ") + std::string(a.name);
  return out;
}

bool parse_double(const std::string& s, double& out) {
  if (s.empty()) return false;
  const char* first = s.data();
  if (*first == '+') ++first;  // from_chars does not accept a leading '+'
  auto res = std::from_chars(first, s.data() + s.size(), out);
  return res.ec == std::errc() && res.ptr == s.data() + s.size();
}

std::string csv_header(const std::vector<TuneParameter>& params) {
  std::string h = "id";
  for (const auto& p : params) h += "," + p.name;
  return h + ",score,ci_lo,ci_hi,wall_s";
}

std::string csv_line(const EvalRecord& r) {
  std::string s = std::to_string(r.id);
  for (double v : r.x) s += "," + round_trip_text(v);
  s += "," + round_trip_text(r.score) + "," + round_trip_text(r.ci.lo) + "," +
       round_trip_text(r.ci.hi);
  return s + "," + round_trip_text(r.wall_s);
}

std::vector<EvalRecord> read_log(const std::string& path,
                                 const std::vector<TuneParameter>& params) {
  drop_partial_last_line(path);
  const std::string text = read_file(path);
  std::vector<EvalRecord> records;
  size_t pos = 0;
  int line_no = 0;
  const size_t fields_expected = params.size() + 5;
  while (pos < text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line_no == 1) {
      if (line != csv_header(params))
        throw FileError(path + ": header '" + line + "' does not match the tuned parameters '" +
                        csv_header(params) + "'");
      continue;
    }
    const std::vector<std::string> f = split_csv_line(line);
    const std::string where = path + ": line " + std::to_string(line_no) + ": ";
    if (f.size() != fields_expected)
      throw FileError(where + "expected " + std::to_string(fields_expected) + " fields, found " +
                      std::to_string(f.size()));
    EvalRecord r;
    double id = 0;
    if (!parse_double(f[0], id) || id != static_cast<double>(records.size()))
      throw FileError(where + "evaluation id '" + f[0] + "', expected " +
                      std::to_string(records.size()));
    r.id = static_cast<int>(records.size());
    r.x.resize(params.size());
    for (size_t k = 0; k < params.size(); ++k)
      if (!parse_double(f[1 + k], r.x[k]))
        throw FileError(where + "bad value '" + f[1 + k] + "' for " + params[k].name);
    const size_t s = 1 + params.size();
    if (!parse_double(f[s], r.score) || !parse_double(f[s + 1], r.ci.lo) ||
        !parse_double(f[s + 2], r.ci.hi) || !parse_double(f[s + 3], r.wall_s))
      throw FileError(where + "bad score, ci_lo, ci_hi or wall_s");
    r.replayed = true;
    records.push_back(std::move(r));
  }
  return records;
}

// TuneResult::stop_reason for each way NLopt stops (named after the key that set the limit).
const char* result_text(nlopt::result r) {
  static const std::map<nlopt::result, const char*> kText = {
      {nlopt::SUCCESS, "success"},
      {nlopt::STOPVAL_REACHED, "stopval reached"},
      {nlopt::FTOL_REACHED, "ftol reached"},
      {nlopt::XTOL_REACHED, "xtol reached"},
      {nlopt::MAXEVAL_REACHED, "max_evals reached"},
      {nlopt::MAXTIME_REACHED, "max_seconds reached"}};
  const auto it = kText.find(r);
  return it == kText.end() ? "nlopt stopped" : it->second;
}

// Stops NLopt from inside the objective; the reason is kept in the Search.
struct StopSearch {};

class Search {
 public:
  Search(const TuneConfig& config, const Objective& objective, const std::string& out_dir,
         const TuneProgress& progress)
      : config_(config),
        objective_(objective),
        progress_(progress),
        log_path_(out_dir + "/evals.csv"),
        best_path_(out_dir + "/best.ini"),
        start_(std::chrono::steady_clock::now()) {}

  void load(bool resume) {
    namespace fs = std::filesystem;
    const bool exists = fs::exists(log_path_);
    if (exists && !resume && fs::file_size(log_path_) > 0)
      throw FileError(log_path_ +
                      ": already exists; resume the search or choose another output directory");
    if (resume && exists && fs::file_size(log_path_) > 0) {
      log_ = read_log(log_path_, config_.params);
    } else {
      write_file_atomic(log_path_, csv_header(config_.params) + "\n");
    }
  }

  // Runs one NLopt phase from x0; returns its stop reason. Sets stopped_ when the whole search
  // must end (objective failure, time budget, mismatch, file error).
  std::string run_phase(const AlgorithmName& algorithm, std::vector<double> x0, int eval_limit) {
    const size_t n = config_.params.size();
    nlopt::srand(static_cast<unsigned long>(config_.seed));
    nlopt::opt opt(algorithm.algorithm, static_cast<unsigned>(n));
    std::vector<double> lower(n), upper(n), step(n);
    for (size_t k = 0; k < n; ++k) {
      lower[k] = config_.params[k].lower;
      upper[k] = config_.params[k].upper;
      step[k] = config_.initial_step_fraction * (upper[k] - lower[k]);
    }
    opt.set_lower_bounds(lower);
    opt.set_upper_bounds(upper);
    opt.set_max_objective(&Search::nlopt_objective, this);
    if (eval_limit > 0) opt.set_maxeval(eval_limit - next_id_);
    if (config_.xtol_rel > 0) opt.set_xtol_rel(config_.xtol_rel);
    if (!algorithm.global) opt.set_initial_step(step);
    phase_eval_limit_ = eval_limit;
    stop_reason_.clear();
    double f = 0.0;
    try {
      return result_text(opt.optimize(x0, f));
    } catch (const nlopt::forced_stop&) {
      return stop_reason_.empty() ? "forced stop" : stop_reason_;
    } catch (const nlopt::roundoff_limited&) {
      return "roundoff limited";
    } catch (const std::invalid_argument& e) {
      if (pending_error_) return stop_reason_;
      throw std::invalid_argument(std::string("NLopt rejected the tuner configuration: ") +
                                  e.what());
    } catch (const std::bad_alloc&) {
      throw;
    } catch (const std::runtime_error& e) {
      if (pending_error_) return stop_reason_;
      stopped_ = true;
      return std::string("nlopt failure: ") + e.what();
    }
  }

  void finish(TuneResult& out, const std::string& stop_reason) {
    if (pending_error_) std::rethrow_exception(pending_error_);
    if (found_) write_best(stop_reason);
    out.found = found_;
    out.best = best_;
    out.evaluations = std::move(evaluations_);
    out.objective_calls = objective_calls_;
    out.replayed = replayed_;
    out.stop_reason = stop_reason;
    out.stopped_by_objective = stopped_by_objective_;
  }

  bool stopped() const { return stopped_; }
  bool found() const { return found_; }
  const EvalRecord& best() const { return best_; }
  int evaluations_done() const { return next_id_; }

 private:
  static double nlopt_objective(const std::vector<double>& x, std::vector<double>& grad,
                                void* data) {
    (void)grad;  // derivative-free algorithms only
    Search* self = static_cast<Search*>(data);
    try {
      return self->evaluate(x);
    } catch (const StopSearch&) {
    } catch (...) {
      // File errors, a mismatching log or a throwing progress callback: rethrown by finish().
      self->pending_error_ = std::current_exception();
      self->stopped_ = true;
    }
    throw nlopt::forced_stop();
  }

  [[noreturn]] void stop(const std::string& reason, bool terminal = true) {
    stop_reason_ = reason;
    if (terminal) stopped_ = true;
    throw StopSearch();
  }

  double elapsed_s() const {
    const std::chrono::duration<double> run = std::chrono::steady_clock::now() - start_;
    return replayed_wall_s_ + run.count();
  }

  double evaluate(const std::vector<double>& requested) {
    const int id = next_id_;
    if (phase_eval_limit_ > 0 && id >= phase_eval_limit_) stop("max_evals reached", false);
    if (config_.max_seconds > 0 && elapsed_s() >= config_.max_seconds) stop("max_seconds reached");

    EvalRecord record;
    record.id = id;
    record.x = requested;
    for (size_t k = 0; k < record.x.size(); ++k)
      record.x[k] =
          std::min(config_.params[k].upper, std::max(config_.params[k].lower, record.x[k]));

    if (static_cast<size_t>(id) < log_.size()) {
      const EvalRecord& logged = log_[static_cast<size_t>(id)];
      for (size_t k = 0; k < record.x.size(); ++k) {
        if (std::abs(logged.x[k] - record.x[k]) > 1e-12 * std::max(1.0, std::abs(record.x[k])))
          throw FileError(log_path_ + ": evaluation " + std::to_string(id) + " was logged at " +
                          config_.params[k].name + " = " + round_trip_text(logged.x[k]) +
                          " but the search now asks for " + round_trip_text(record.x[k]) +
                          "; the log was written with another configuration (algorithm, "
                          "seed, bounds, initial values, budgets or polish split)");
      }
      record = logged;
      ++replayed_;
      replayed_wall_s_ += std::max(0.0, logged.wall_s);
    } else {
      ObjectiveResult value;
      const auto t0 = std::chrono::steady_clock::now();
      try {
        ++objective_calls_;
        value = objective_(record.x, id);
      } catch (const Interrupted&) {
        throw;  // SIGTERM or SIGINT: not a failed evaluation; tune --resume runs it again
      } catch (const std::exception& e) {
        stopped_by_objective_ = true;
        stop("objective failed at evaluation " + std::to_string(id) + ": " + e.what());
      } catch (...) {
        stopped_by_objective_ = true;
        stop("objective failed at evaluation " + std::to_string(id) + ": unknown exception");
      }
      const std::chrono::duration<double> took = std::chrono::steady_clock::now() - t0;
      if (!std::isfinite(value.score)) {
        stopped_by_objective_ = true;
        stop("objective returned " +
             (std::isnan(value.score) ? std::string("NaN") : round_trip_text(value.score)) +
             " at evaluation " + std::to_string(id));
      }
      record.score = value.score;
      record.ci = value.ci;
      record.wall_s = took.count();
      append_line_durable(log_path_, csv_line(record));
    }
    ++next_id_;
    const bool improved = !found_ || record.score > best_.score;
    if (improved) {
      best_ = record;
      found_ = true;
      if (!record.replayed) write_best("in progress");
    }
    evaluations_.push_back(record);
    if (progress_) progress_(record, best_);
    return record.score;
  }

  void write_best(const std::string& status) {
    std::vector<std::string> comment = {
        "uavarena tune: best of " + std::to_string(next_id_) + " evaluations: evaluation " +
            std::to_string(best_.id) + ", score " + round_trip_text(best_.score) + " [" +
            round_trip_text(best_.ci.lo) + ", " + round_trip_text(best_.ci.hi) + "]",
        "algorithm " + config_.algorithm +
            (config_.local_algorithm.empty() ? "" : " + " + config_.local_algorithm) + ", seed " +
            std::to_string(config_.seed) + "; " + status};
    write_file_atomic(best_path_, format_best_ini(config_.params, best_.x, comment));
  }

  const TuneConfig& config_;
  const Objective& objective_;
  const TuneProgress& progress_;
  std::string log_path_, best_path_;
  std::chrono::steady_clock::time_point start_;
  std::vector<EvalRecord> log_;
  std::vector<EvalRecord> evaluations_;
  EvalRecord best_;
  bool found_ = false;
  int next_id_ = 0;
  int phase_eval_limit_ = 0;
  int objective_calls_ = 0;
  int replayed_ = 0;
  double replayed_wall_s_ = 0.0;
  std::string stop_reason_;
  bool stopped_ = false;
  bool stopped_by_objective_ = false;
  std::exception_ptr pending_error_;
};

bool valid_name(const std::string& name) {
  if (name.empty() || name.front() == '.' || name.back() == '.') return false;
  for (char c : name)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.'))
      return false;
  return name.find("..") == std::string::npos;
}

}  // namespace

std::vector<std::string> tune_algorithm_names() {
  std::vector<std::string> names;
  for (const auto& a : kAlgorithms) names.push_back(a.name);
  return names;
}

void validate_tune_config(const TuneConfig& c) {
  auto fail = [](const std::string& msg) { throw std::invalid_argument("tune: " + msg); };
  const AlgorithmName* algorithm = find_algorithm(c.algorithm);
  if (!algorithm)
    fail("unknown algorithm '" + c.algorithm + "' (expected one of: " + algorithm_list() + ")");
  if (!c.local_algorithm.empty()) {
    const AlgorithmName* local = find_algorithm(c.local_algorithm);
    if (!local || local->global)
      fail("unknown local_algorithm '" + c.local_algorithm +
           "' (expected LN_SBPLX, LN_COBYLA or LN_BOBYQA)");
    if (!algorithm->global)
      fail("local_algorithm polishes a global algorithm (GN_...), but algorithm is " + c.algorithm);
    if (!(c.local_fraction > 0.0 && c.local_fraction < 1.0))
      fail("local_fraction must be in (0, 1)");
    if (c.max_evals <= 0) fail("local_algorithm needs max_evals to split the budget");
  }
  if (c.max_evals < 0) fail("max_evals must be >= 0");
  if (!(c.max_seconds >= 0.0) || !std::isfinite(c.max_seconds))
    fail("max_seconds must be >= 0 and finite");
  if (c.max_evals == 0 && c.max_seconds == 0.0)
    fail("set a budget: max_evals or max_seconds (or both)");
  if (!(c.xtol_rel >= 0.0)) fail("xtol_rel must be >= 0");
  if (!(c.initial_step_fraction > 0.0 && c.initial_step_fraction <= 1.0))
    fail("initial_step_fraction must be in (0, 1]");
  if (c.params.empty()) fail("no parameters to tune");
  std::set<std::string> seen;
  for (const auto& p : c.params) {
    if (!valid_name(p.name))
      fail("parameter name '" + p.name + "' is not a config key (letters, digits, _ - .)");
    if (!seen.insert(p.name).second) fail("parameter '" + p.name + "' is listed twice");
    if (!std::isfinite(p.lower) || !std::isfinite(p.upper) || !(p.lower < p.upper))
      fail("parameter '" + p.name + "': need finite bounds with lower < upper");
    if (!(p.initial >= p.lower && p.initial <= p.upper))
      fail("parameter '" + p.name + "': initial value " + round_trip_text(p.initial) +
           " is outside [" + round_trip_text(p.lower) + ", " + round_trip_text(p.upper) + "]");
  }
}

std::string format_best_ini(const std::vector<TuneParameter>& params, const std::vector<double>& x,
                            const std::vector<std::string>& comment) {
  if (x.size() != params.size())
    throw std::invalid_argument("format_best_ini: " + std::to_string(x.size()) + " values for " +
                                std::to_string(params.size()) + " parameters");
  std::string out;
  for (const auto& line : comment) out += "# " + line + "\n";
  IniPairs entries;
  for (size_t k = 0; k < params.size(); ++k)
    entries.emplace_back(params[k].name, round_trip_text(x[k]));
  return out + format_ini(entries);
}

TuneResult run_tuner(const TuneConfig& config, const Objective& objective,
                     const std::string& out_dir, bool resume, const TuneProgress& progress) {
  validate_tune_config(config);
  if (!objective) throw std::invalid_argument("tune: no objective");
  ensure_writable_dir(out_dir);

  Search search(config, objective, out_dir, progress);
  search.load(resume);

  const AlgorithmName& main = *find_algorithm(config.algorithm);
  const bool polish = !config.local_algorithm.empty();
  int main_limit = config.max_evals;
  if (polish) {
    const int local_evals = static_cast<int>(std::floor(config.max_evals * config.local_fraction));
    main_limit = std::max(1, config.max_evals - local_evals);
  }
  std::vector<double> x0;
  for (const auto& p : config.params) x0.push_back(p.initial);

  std::string reason = search.run_phase(main, x0, main_limit);
  if (polish && !search.stopped() && search.found() &&
      search.evaluations_done() < config.max_evals) {
    const AlgorithmName& local = *find_algorithm(config.local_algorithm);
    reason += "; polish: " + search.run_phase(local, search.best().x, config.max_evals);
  }
  TuneResult result;
  search.finish(result, reason);
  return result;
}

}  // namespace uavarena
