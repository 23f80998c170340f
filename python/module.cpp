// The compiled half of the Python package `uavarena` (python/uavarena/__init__.py gives it its
// Python shape): the vectorised worlds with NumPy views of their buffers, the policies, and
// the evaluating commands run in-process. Config keys, checks and messages are the CLI's own
// (cli/options.h), so a dict of keys means what the same flags mean to `uavarena`.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstring>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "arena/vec_world.h"
#include "arena/world.h"
#include "cli/commands.h"
#include "cli/options.h"
#include "cli/policies.h"
#include "cli/progress.h"
#include "core/atomic_file.h"
#include "players/compute_threads.h"
#include "players/d3qn.h"
#include "players/policy_factory.h"

namespace py = pybind11;

namespace uavarena::python {
namespace {

// Bad input from Python: a ValueError whose message names the key, option or file.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// argv for the CLI's parsers: a program name, then `args`.
class Argv {
 public:
  explicit Argv(const std::vector<std::string>& args) : storage_{"uavarena"} {
    storage_.insert(storage_.end(), args.begin(), args.end());
    for (std::string& s : storage_) pointers_.push_back(s.data());
    pointers_.push_back(nullptr);
  }
  int argc() const { return static_cast<int>(storage_.size()); }
  char** argv() { return pointers_.data(); }

 private:
  std::vector<std::string> storage_;
  std::vector<char*> pointers_;
};

// Runs `body`, turning the CLI's bad-input errors into InputError (ValueError in Python).
template <typename F>
auto checked(F&& body) -> decltype(body()) {
  try {
    return body();
  } catch (const cli::UsageError& e) {
    throw InputError(e.what());
  } catch (const FileError& e) {
    throw InputError(e.what());
  } catch (const std::invalid_argument& e) {
    throw InputError(e.what());
  }
}

// The scenario of config flags (`--key=value`, `--config FILE`), as `uavarena eval` builds it.
ScenarioConfig scenario_from_args(const std::vector<std::string>& args) {
  return checked([&] {
    cli::po::options_description desc("scenario config keys");
    cli::add_key_options(desc, scenario_keys());
    cli::po::variables_map vm;
    Argv argv(args);
    cli::parse_command_line(argv.argc(), argv.argv(), "python", "", desc, vm);
    return cli::scenario_from(vm);
  });
}

// A NumPy array over `count` rows of `width` elements of T at `data`, `stride` elements apart,
// that keeps `owner` alive and is read-only (the buffer is the simulator's, rewritten each
// step).
template <typename T>
py::array view(const T* data, py::ssize_t count, py::ssize_t width, py::ssize_t stride,
               py::handle owner) {
  std::vector<py::ssize_t> shape{count}, strides{static_cast<py::ssize_t>(stride * sizeof(T))};
  if (width > 0) {
    shape.push_back(width);
    strides.push_back(sizeof(T));
  }
  py::array a(py::dtype::of<T>(), shape, strides, data, owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

py::list blocks_of(const ObservationLayout& layout) {
  py::list out;
  for (const ObservationBlock& b : layout.blocks())
    out.append(py::dict(py::arg("name") = b.name, py::arg("offset") = b.offset,
                        py::arg("count") = b.count, py::arg("width") = b.width,
                        py::arg("fields") = b.fields));
  return out;
}

// A loaded policy (scripted or D3QN) for one role.
class PyPolicy {
 public:
  PyPolicy(const std::string& name, const std::string& role, const std::vector<std::string>& args,
           uint64_t seed)
      : source_(name), role_(parse_role(role)), scenario_(scenario_from_args(args)) {
    policy_ = checked([&] {
      cli::refuse_asked_conflicts(name, role_, "the policy's config");
      fixed_keys_ = checkpoint_fixed_keys(name, role_);
      return load_policy(name, role_, scenario_, seed);
    });
    std::optional<ObservationSpec> spec = policy_->observation_spec();
    layout_ = std::make_unique<ObservationLayout>(
        role_,
        spec ? *spec
             : (role_ == Role::kCollector ? collector_spec(scenario_) : jammer_spec(scenario_)));
  }

  std::string name() const { return policy_->name(); }
  const std::string& source() const { return source_; }  // the name or path it was loaded from
  std::string role() const { return role_name(role_); }
  int obs_dim() const { return layout_->size(); }
  const ObservationLayout& layout() const { return *layout_; }
  bool has_fixed_layout() const { return policy_->observation_spec().has_value(); }
  // The scenario keys this checkpoint fixes, as the registry formats them (none if scripted).
  const std::vector<std::pair<std::string, std::string>>& fixed_keys() const { return fixed_keys_; }

  py::array_t<int32_t> act(py::array_t<float, py::array::c_style | py::array::forcecast> obs) {
    const auto [rows, dim] = batch_shape(obs);
    py::array_t<int32_t> actions(rows);
    {
      py::gil_scoped_release release;
      policy_->act(obs.data(), rows, dim, actions.mutable_data());
    }
    return actions;
  }

  py::array_t<float> q_values(py::array_t<float, py::array::c_style | py::array::forcecast> obs) {
    D3QNPolicy& net = network("q_values");
    const auto [rows, dim] = batch_shape(obs);
    py::array_t<float> q(
        {static_cast<py::ssize_t>(rows), static_cast<py::ssize_t>(net.num_actions())});
    {
      py::gil_scoped_release release;
      net.q_values(obs.data(), rows, q.mutable_data());
    }
    return q;
  }

  // The network's parameters by name (trunk0.weight, ..., value.bias, advantage.weight, ...),
  // each a float32 array of its own, in the order the network applies them.
  py::dict weights() {
    D3QNPolicy& net = network("weights");
    py::dict out;
    for (const auto& item : net.network()->named_parameters()) {
      torch::Tensor t = item.value().detach().contiguous().to(torch::kFloat32);
      std::vector<py::ssize_t> shape(t.sizes().begin(), t.sizes().end());
      py::array_t<float> a(shape);
      std::memcpy(a.mutable_data(), t.data_ptr<float>(), sizeof(float) * t.numel());
      out[py::str(item.key())] = a;
    }
    return out;
  }

  py::object legal_actions_offset() {
    D3QNPolicy& net = network("legal_actions_offset");
    int64_t offset = net.network()->legal_actions_offset();
    return offset < 0 ? py::object(py::none()) : py::object(py::int_(offset));
  }

  std::string sidecar() { return network("sidecar").sidecar().dump(); }

 private:
  static Role parse_role(const std::string& role) {
    if (role == "collector") return Role::kCollector;
    if (role == "jammer") return Role::kJammer;
    throw InputError("role: '" + role + "' is neither collector nor jammer");
  }

  std::pair<int, int> batch_shape(const py::array_t<float>& obs) const {
    if (obs.ndim() != 2 || obs.shape(1) != layout_->size())
      throw InputError("observations: " + name() + " reads rows of " +
                       std::to_string(layout_->size()) + " floats (a [rows, " +
                       std::to_string(layout_->size()) + "] array), got shape " + shape_text(obs) +
                       (has_fixed_layout() ? "; build the environment with this policy's layout "
                                             "(VecEnv(..., layouts={'" +
                                                 role() + "': policy}))"
                                           : ""));
    return {static_cast<int>(obs.shape(0)), static_cast<int>(obs.shape(1))};
  }

  static std::string shape_text(const py::array& a) {
    std::string s = "(";
    for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
    return s + (a.ndim() == 1 ? ",)" : ")");
  }

  D3QNPolicy& network(const char* what) {
    auto* net = dynamic_cast<D3QNPolicy*>(policy_.get());
    if (!net) throw InputError(std::string(what) + ": " + name() + " is scripted, not a network");
    return *net;
  }

  std::string source_;
  Role role_;
  ScenarioConfig scenario_;
  std::vector<std::pair<std::string, std::string>> fixed_keys_;
  std::unique_ptr<Policy> policy_;
  std::unique_ptr<ObservationLayout> layout_;
};

// VecWorld behind NumPy views: the Python wrapper reads observations, rewards and flags from
// arrays made once over the simulator's buffers.
class PyVecWorld {
 public:
  PyVecWorld(const std::vector<std::string>& args, int num_worlds, int threads,
             const PyPolicy* collector_layout, const PyPolicy* jammer_layout)
      : config_(scenario_from_args(args)) {
    if (num_worlds < 1 || num_worlds > 4096)
      throw InputError("num_worlds: must be in 1..4096 (got " + std::to_string(num_worlds) + ")");
    if (threads < 1 || threads > 256)
      throw InputError("threads: must be in 1..256 (got " + std::to_string(threads) + ")");
    ObservationSpec cspec = layout_for(collector_layout, Role::kCollector);
    ObservationSpec jspec = layout_for(jammer_layout, Role::kJammer);
    env_ = std::make_unique<VecWorld>(config_, num_worlds, threads, cspec, jspec);
  }

  // The fixed keys (players/policy_factory.h, fixed_key_names) of `role` as this environment
  // writes that role's rows and flies its moves: a layout policy's own layout keys, else the
  // config's. Policy.act compares them with a checkpoint's, so that rows written in another
  // layout are refused rather than read silently.
  std::vector<std::pair<std::string, std::string>> written_keys(const std::string& role) const {
    const Role r = role == "jammer" ? Role::kJammer : Role::kCollector;
    std::vector<std::pair<std::string, std::string>> out;
    for (const std::string& key : fixed_key_names(r))
      out.emplace_back(key, scenario_keys().find(key)->get(config_));
    for (const auto& [key, value] : adopted_[r == Role::kJammer])
      for (auto& [k, v] : out)
        if (k == key) v = value;
    return out;
  }

  int num_worlds() const { return env_->num_worlds(); }
  int collectors_per_world() const { return env_->collectors_per_world(); }
  bool has_jammer() const { return config_.has_jammer(); }
  int num_actions(const std::string& role) const {
    const World& w = env_->world(0);
    return static_cast<int>(role == "jammer" ? w.jammer_actions().size()
                                             : w.collector_actions().size());
  }
  const ObservationLayout& layout(const std::string& role) const {
    return role == "jammer" ? env_->jammer_layout() : env_->collector_layout();
  }
  // The scenario the worlds run, then, as comments, the layout keys a layout policy brought.
  std::string config_ini() const {
    std::string ini = scenario_keys().to_ini(config_);
    for (int r = 0; r < 2; ++r) {
      if (adopted_[r].empty()) continue;
      ini += std::string("# the ") + (r ? "jammer" : "collector") + "'s rows are written in " +
             adopted_name_[r] + "'s own layout:\n";
      for (const auto& [key, value] : adopted_[r]) ini += "#   " + key + " = " + value + "\n";
    }
    return ini;
  }

  void reset(uint64_t seed) {
    py::gil_scoped_release release;
    env_->reset(seed);
  }

  // collector: [num_worlds, K] actions (any integer dtype NumPy can cast to int32); jammer:
  // [num_worlds] or None. Returns how many episodes ended in the step.
  int step(py::array_t<int32_t, py::array::c_style | py::array::forcecast> collector,
           py::object jammer) {
    const size_t n = static_cast<size_t>(num_worlds()) * collectors_per_world();
    const size_t m = static_cast<size_t>(num_worlds());
    if (static_cast<size_t>(collector.size()) != n)
      throw InputError("actions: the collectors need " + std::to_string(n) + " actions, got " +
                       std::to_string(collector.size()));
    check_actions(collector.data(), n, num_actions("collector"), "collector");
    const int32_t* jam = nullptr;
    py::array_t<int32_t, py::array::c_style | py::array::forcecast> jammer_array;
    if (has_jammer()) {
      if (jammer.is_none()) throw InputError("actions: the jammer needs an action per world");
      jammer_array = jammer.cast<py::array_t<int32_t, py::array::c_style | py::array::forcecast>>();
      if (static_cast<size_t>(jammer_array.size()) != m)
        throw InputError("actions: the jammer needs " + std::to_string(m) + " actions, got " +
                         std::to_string(jammer_array.size()));
      check_actions(jammer_array.data(), m, num_actions("jammer"), "jammer");
      jam = jammer_array.data();
    }
    {
      py::gil_scoped_release release;
      env_->step(collector.data(), jam);
    }
    return static_cast<int>(env_->finished().size());
  }

  // Episodes that ended in the last step: one dict each (world, episode, seed, metrics).
  py::list finished() const {
    py::list out;
    for (const FinishedEpisode& e : env_->finished()) {
      const EpisodeMetrics& m = e.metrics;
      out.append(py::dict(
          py::arg("world") = e.world, py::arg("episode") = e.episode, py::arg("seed") = e.seed,
          py::arg("success") = m.success, py::arg("collision") = m.collision,
          py::arg("obstacle") = m.obstacle, py::arg("timed_out") = m.timed_out,
          py::arg("bits_collected") = m.bits_collected,
          py::arg("bits_available") = m.bits_available, py::arg("data_rate") = m.data_rate(),
          py::arg("mission_score") = m.mission_score(), py::arg("path_length_m") = m.path_length_m,
          py::arg("steps") = m.steps,
          py::arg("mean_sinr_db") = m.associated_steps ? m.sinr_db_sum / m.associated_steps : 0.0,
          py::arg("jammer_collided") = m.jammer_collided,
          py::arg("return_collector") = m.return_collector,
          py::arg("return_jammer") = m.return_jammer));
    }
    return out;
  }

  // Read-only views of the buffers for one agent: collector k (0..K-1) or the jammer (-1).
  py::dict views(py::object self, int agent) const {
    const int K = env_->collectors_per_world();
    const py::ssize_t W = env_->num_worlds();
    // The agent's rows: every `stride`-th row of its role's buffers from row `first`.
    const bool collector = agent >= 0;
    const AgentRows& rows = collector ? env_->collector_rows() : env_->jammer_rows();
    const py::ssize_t stride = collector ? K : 1, first = collector ? agent : 0;
    const py::ssize_t dim = (collector ? env_->collector_layout() : env_->jammer_layout()).size();
    const py::ssize_t terms = collector ? static_cast<int>(kCollectorTermCount) : kJammerTermCount;
    py::dict d;
    d["obs"] = view(rows.obs.data() + first * dim, W, dim, stride * dim, self);
    d["final_obs"] = view(rows.next_obs.data() + first * dim, W, dim, stride * dim, self);
    d["reward"] = view(rows.rewards.data() + first, W, 0, stride, self);
    d["terminated"] = bools(rows.terminated.data() + first, W, stride, self);
    d["truncated"] = bools(rows.truncated.data() + first, W, stride, self);
    d["live"] = bools(rows.live.data() + first, W, stride, self);
    d["reward_terms"] = view(rows.terms.data() + first * terms, W, terms, stride * terms, self);
    return d;
  }

 private:
  // The spec of `role`'s rows: the layout policy's own, or the config's. A checkpoint's fixed
  // keys that the config asked to change are refused as the CLI refuses them; its action set
  // must be the config's (its moves index the scenario's velocity set).
  ObservationSpec layout_for(const PyPolicy* policy, Role role) {
    if (!policy) return role == Role::kCollector ? collector_spec(config_) : jammer_spec(config_);
    if (policy->layout().role() != role)
      throw InputError("layouts: " + policy->name() + " plays the " + policy->role() +
                       ", not the " + role_name(role));
    checked(
        [&] { cli::refuse_asked_conflicts(policy->source(), role, "the environment's config"); });
    const int r = role == Role::kJammer;
    for (const auto& [key, trained] : policy->fixed_keys()) {
      const std::string here = scenario_keys().find(key)->get(config_);
      if (is_layout_key(key)) {
        adopted_[r].emplace_back(key, trained);
      } else if (here != trained) {
        throw InputError("layouts: " + policy->name() + " was trained with " + key + " = " +
                         trained + " and fixes it (its action set); the environment's config has " +
                         key + " = " + here + ". Set " + key + "=" + trained + " in it");
      }
    }
    adopted_name_[r] = policy->name();
    return policy->layout().spec();
  }

  static py::array bools(const uint8_t* data, py::ssize_t count, py::ssize_t stride,
                         py::handle owner) {
    // uint8 0/1 read as NumPy bool (one byte each).
    py::array a(py::dtype("bool"), {count}, {stride}, reinterpret_cast<const bool*>(data), owner);
    py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
    return a;
  }

  static void check_actions(const int32_t* a, size_t n, int num_actions, const char* who) {
    for (size_t i = 0; i < n; ++i)
      if (a[i] < 0 || a[i] >= num_actions)
        throw InputError(std::string("actions: ") + who + " action " + std::to_string(a[i]) +
                         " at row " + std::to_string(i) + " is outside 0.." +
                         std::to_string(num_actions - 1));
  }

  ScenarioConfig config_;
  // Per role (0 collector, 1 jammer): the layout keys a layout policy brought, and its name.
  std::vector<std::pair<std::string, std::string>> adopted_[2];
  std::string adopted_name_[2];
  std::unique_ptr<VecWorld> env_;
};

// Runs an evaluating command in-process (eval, h2h, impact, simulate, exploit, replay) and returns
// what it printed on stdout. Bad input raises ValueError with the command's own message.
std::string run_command(const std::string& name, const std::vector<std::string>& args,
                        bool progress) {
  using Command = int (*)(int, char**);
  static const std::vector<std::pair<std::string, Command>> kCommands = {
      {"eval", cli::cmd_eval},         {"h2h", cli::cmd_h2h},         {"impact", cli::cmd_impact},
      {"simulate", cli::cmd_simulate}, {"exploit", cli::cmd_exploit}, {"replay", cli::cmd_replay},
  };
  Command command = nullptr;
  for (const auto& [n, c] : kCommands)
    if (n == name) command = c;
  if (!command) throw InputError("command: '" + name + "' cannot be run from Python");
  std::vector<std::string> full{name};
  full.insert(full.end(), args.begin(), args.end());
  std::ostringstream captured;
  int code = 0;
  cli::Progress::set_enabled(progress);  // the CLI's progress line on stderr, if asked for
  {
    py::gil_scoped_release release;
    std::streambuf* previous = std::cout.rdbuf(captured.rdbuf());
    try {
      Argv argv(full);
      code = checked([&] { return command(argv.argc() - 1, argv.argv() + 1); });
    } catch (...) {
      std::cout.rdbuf(previous);
      throw;
    }
    std::cout.rdbuf(previous);
  }
  if (code != 0)
    throw std::runtime_error("uavarena " + name + " exited with code " + std::to_string(code));
  return captured.str();
}

}  // namespace
}  // namespace uavarena::python

PYBIND11_MODULE(_uavarena, m) {
  using namespace uavarena;
  using namespace uavarena::python;
  m.doc() = "uavarena's compiled core; use the package `uavarena`, not this module";
  // One compute thread, as the uavarena binary: for these small networks more made acting
  // slower (docs/results.md, "Scale-out (MPI)").
  use_one_compute_thread();
  py::register_exception<InputError>(m, "InputError", PyExc_ValueError);

  m.def("collector_term_names", [] {
    std::vector<std::string> out;
    for (int t = 0; t < kCollectorTermCount; ++t) out.push_back(collector_term_name(t));
    return out;
  });
  m.def("jammer_term_names", [] {
    std::vector<std::string> out;
    for (int t = 0; t < kJammerTermCount; ++t) out.push_back(jammer_term_name(t));
    return out;
  });
  m.def("scenario_ini", [](const std::vector<std::string>& args) {
    return scenario_keys().to_ini(scenario_from_args(args));
  });
  m.def("run_command", &run_command, py::arg("name"), py::arg("args"), py::arg("progress") = false);

  py::class_<PyPolicy>(m, "Policy")
      .def(py::init<const std::string&, const std::string&, const std::vector<std::string>&,
                    uint64_t>(),
           py::arg("name"), py::arg("role"), py::arg("args"), py::arg("seed"))
      .def_property_readonly("name", &PyPolicy::name)
      .def_property_readonly("role", &PyPolicy::role)
      .def_property_readonly("obs_dim", &PyPolicy::obs_dim)
      .def_property_readonly("has_fixed_layout", &PyPolicy::has_fixed_layout)
      .def_property_readonly("fixed_keys", &PyPolicy::fixed_keys)
      .def_property_readonly("blocks", [](const PyPolicy& p) { return blocks_of(p.layout()); })
      .def_property_readonly("legal_actions_offset", &PyPolicy::legal_actions_offset)
      .def("act", &PyPolicy::act, py::arg("obs"))
      .def("q_values", &PyPolicy::q_values, py::arg("obs"))
      .def("weights", &PyPolicy::weights)
      .def("sidecar", &PyPolicy::sidecar);

  py::class_<PyVecWorld>(m, "VecWorld")
      .def(py::init<const std::vector<std::string>&, int, int, const PyPolicy*, const PyPolicy*>(),
           py::arg("args"), py::arg("num_worlds"), py::arg("threads"),
           py::arg("collector_layout") = nullptr, py::arg("jammer_layout") = nullptr,
           py::keep_alive<1, 5>(), py::keep_alive<1, 6>())
      .def_property_readonly("num_worlds", &PyVecWorld::num_worlds)
      .def_property_readonly("collectors_per_world", &PyVecWorld::collectors_per_world)
      .def_property_readonly("has_jammer", &PyVecWorld::has_jammer)
      .def_property_readonly("config_ini", &PyVecWorld::config_ini)
      .def("num_actions", &PyVecWorld::num_actions, py::arg("role"))
      .def("written_keys", &PyVecWorld::written_keys, py::arg("role"))
      .def("obs_dim",
           [](const PyVecWorld& e, const std::string& role) { return e.layout(role).size(); })
      .def("blocks",
           [](const PyVecWorld& e, const std::string& role) { return blocks_of(e.layout(role)); })
      .def("reset", &PyVecWorld::reset, py::arg("seed"))
      .def("step", &PyVecWorld::step, py::arg("collector"), py::arg("jammer"))
      .def("finished", &PyVecWorld::finished)
      .def("views", [](py::object self, int agent) {
        return self.cast<const PyVecWorld&>().views(self, agent);
      });
}
