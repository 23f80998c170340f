#include "league/manifest.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <sstream>

#include "arena/rng.h"
#include "core/atomic_file.h"
#include "core/seed_streams.h"
#include "core/text.h"
#include "players/checkpoint_format.h"
#include "players/policy_factory.h"

namespace uavarena {

std::string member_id(Role role, int generation, int k) {
  std::string id = (role == Role::kCollector ? "c" : "j") + std::to_string(generation);
  if (k > 0) id += static_cast<char>('a' + k);
  return id;
}

std::string member_policy(const std::string& dir, const PoolMember& m) {
  if (!m.scripted.empty()) return m.scripted;
  return dir.empty() ? m.checkpoint : (std::filesystem::path(dir) / m.checkpoint).string();
}

uint64_t member_seed(uint64_t league_seed, const PoolMember& m) {
  return derive_seed(league_seed, seed_stream::kLeagueMember +
                                      2 * static_cast<uint64_t>(m.generation) +
                                      (m.role == Role::kJammer ? 1 : 0));
}

std::vector<std::string> initial_members(const LeagueConfig& config, Role role) {
  return split_list(role == Role::kCollector ? config.initial_collector : config.initial_jammer);
}

std::string manifest_path(const std::string& dir) {
  return dir + "/manifest.json";
}

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

// Version 2: several generation-0 members per role; progress lists its ready members
// ("collectors", "jammers"). Version 1 (one member per generation, progress "collector" and
// "jammer") is still read.
constexpr int kManifestVersion = 2;
constexpr const char* kManifestFormat = "uavarena-league";

// ---- JSON (de)serialisation -----------------------------------------------------------------

// The slot of a member id within its generation: "c3" 0, "c3b" 1, "c3c" 2 (member_id).
size_t id_slot(const std::string& id) {
  const char last = id.empty() ? '0' : id.back();
  return last >= 'a' && last <= 'z' && id.size() > 1 ? static_cast<size_t>(last - 'a') : 0;
}

json optional_string(const std::string& s) {
  return s.empty() ? json(nullptr) : json(s);
}

json member_json(const PoolMember& m) {
  json j = {{"id", m.id},
            {"role", role_name(m.role)},
            {"generation", m.generation},
            {"parent", optional_string(m.parent)},
            {"warm_started", m.warm_started},
            {"budget_steps", m.budget_steps},
            {"checkpoint", optional_string(m.checkpoint)},
            {"scripted", optional_string(m.scripted)},
            {"source", optional_string(m.source)},
            {"teacher", optional_string(m.teacher)}};
  if (m.exploiter()) j["exploits"] = m.exploits;  // absent for main members, as before
  return j;
}

json cell_json(const CellResult& c) {
  return {{"row", c.row}, {"col", c.col}, {"mean", c.mean}, {"se", c.se}};
}

// Field access with messages that name manifest.json and the field.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string& what) const { throw FileError(file_ + ": " + what); }

  const json& at(const json& obj, const std::string& key, const std::string& where) const {
    if (!obj.is_object()) fail("'" + where + "' is not an object");
    auto it = obj.find(key);
    if (it == obj.end()) fail("missing field '" + name(where, key) + "'");
    return *it;
  }
  long long integer(const json& obj, const std::string& key, const std::string& where) const {
    const json& v = at(obj, key, where);
    if (!v.is_number_integer()) fail("field '" + name(where, key) + "' must be an integer");
    return v.get<long long>();
  }
  uint64_t unsigned_integer(const json& obj, const std::string& key,
                            const std::string& where) const {
    const json& v = at(obj, key, where);
    if (!v.is_number_unsigned())
      fail("field '" + name(where, key) + "' must be an unsigned integer");
    return v.get<uint64_t>();
  }
  double number(const json& v, const std::string& what) const {
    if (!v.is_number() || !std::isfinite(v.get<double>()))
      fail("'" + what + "' must be a finite number");
    return v.get<double>();
  }
  double number(const json& obj, const std::string& key, const std::string& where) const {
    return number(at(obj, key, where), name(where, key));
  }
  std::string string(const json& obj, const std::string& key, const std::string& where) const {
    const json& v = at(obj, key, where);
    if (!v.is_string()) fail("field '" + name(where, key) + "' must be a string");
    return v.get<std::string>();
  }
  // A string or null (returned as "").
  std::string nullable_string(const json& obj, const std::string& key,
                              const std::string& where) const {
    const json& v = at(obj, key, where);
    if (v.is_null()) return "";
    if (!v.is_string() || v.get<std::string>().empty())
      fail("field '" + name(where, key) + "' must be a non-empty string or null");
    return v.get<std::string>();
  }
  bool boolean(const json& obj, const std::string& key, const std::string& where) const {
    const json& v = at(obj, key, where);
    if (!v.is_boolean()) fail("field '" + name(where, key) + "' must be true or false");
    return v.get<bool>();
  }
  const json& array(const json& obj, const std::string& key, const std::string& where) const {
    const json& v = at(obj, key, where);
    if (!v.is_array()) fail("field '" + name(where, key) + "' must be an array");
    return v;
  }
  std::vector<double> numbers(const json& obj, const std::string& key, const std::string& where,
                              size_t size) const {
    const json& a = array(obj, key, where);
    if (a.size() != size)
      fail("field '" + name(where, key) + "' has " + std::to_string(a.size()) +
           " entries, expected " + std::to_string(size));
    std::vector<double> out;
    for (size_t i = 0; i < a.size(); ++i)
      out.push_back(number(a[i], name(where, key) + "[" + std::to_string(i) + "]"));
    return out;
  }
  std::vector<double> probabilities(const json& obj, const std::string& key,
                                    const std::string& where, size_t size) const {
    std::vector<double> p = numbers(obj, key, where, size);
    double sum = 0;
    for (double x : p) {
      if (x < 0) fail("field '" + name(where, key) + "' has a negative probability");
      sum += x;
    }
    if (std::abs(sum - 1.0) > 1e-6) fail("field '" + name(where, key) + "' does not sum to 1");
    return p;
  }
  // A size x size matrix of finite numbers.
  std::vector<std::vector<double>> matrix(const json& obj, const std::string& key,
                                          const std::string& where, size_t rows,
                                          size_t cols) const {
    const json& a = array(obj, key, where);
    const std::string n = name(where, key);
    if (a.size() != rows)
      fail("payoff matrix '" + n + "' has " + std::to_string(a.size()) + " rows but the pool has " +
           std::to_string(rows) + " collectors");
    std::vector<std::vector<double>> out;
    for (size_t i = 0; i < rows; ++i) {
      if (!a[i].is_array()) fail("row " + std::to_string(i) + " of '" + n + "' is not an array");
      if (a[i].size() != cols)
        fail("payoff matrix '" + n + "' row " + std::to_string(i) + " has " +
             std::to_string(a[i].size()) + " columns but the pool has " + std::to_string(cols) +
             " jammers");
      std::vector<double> row;
      for (size_t j = 0; j < cols; ++j)
        row.push_back(
            number(a[i][j], n + "[" + std::to_string(i) + "][" + std::to_string(j) + "]"));
      out.push_back(std::move(row));
    }
    return out;
  }

  const std::string& file() const { return file_; }

 private:
  static std::string name(const std::string& where, const std::string& key) {
    return where.empty() ? key : where + "." + key;
  }
  std::string file_;
};

PoolMember read_member(const Reader& r, const json& j, const std::string& where, Role role,
                       const std::string& dir,
                       const std::function<bool(const std::string&)>& file_exists) {
  PoolMember m;
  m.id = r.string(j, "id", where);
  if (m.id.empty()) r.fail("field '" + where + ".id' is empty");
  std::string role_text = r.string(j, "role", where);
  if (role_text != role_name(role))
    r.fail("member " + m.id + " has role '" + role_text + "' but is in the " + role_name(role) +
           " pool");
  m.role = role;
  long long g = r.integer(j, "generation", where);
  if (g < 0) r.fail("member " + m.id + " has a negative generation (" + std::to_string(g) + ")");
  if (g > 1000000) r.fail("member " + m.id + " has an implausible generation");
  m.generation = static_cast<int>(g);
  m.parent = r.nullable_string(j, "parent", where);
  m.warm_started = r.boolean(j, "warm_started", where);
  m.budget_steps = r.integer(j, "budget_steps", where);
  if (m.budget_steps < 0) r.fail("member " + m.id + " has a negative budget_steps");
  m.checkpoint = r.nullable_string(j, "checkpoint", where);
  m.scripted = r.nullable_string(j, "scripted", where);
  m.source = r.nullable_string(j, "source", where);
  if (j.is_object() && j.contains("teacher")) m.teacher = r.nullable_string(j, "teacher", where);
  if (j.is_object() && j.contains("exploits")) {
    const json& e = j.at("exploits");
    if (!e.is_array() || e.empty())
      r.fail("field '" + where + ".exploits' must be a non-empty array of member ids");
    for (const json& id : e) {
      if (!id.is_string() || id.get<std::string>().empty())
        r.fail("field '" + where + ".exploits' must hold member ids");
      m.exploits.push_back(id.get<std::string>());
    }
  }
  if (m.checkpoint.empty() == m.scripted.empty())
    r.fail("member " + m.id + " must have exactly one of 'checkpoint' and 'scripted'");
  if (!m.scripted.empty() && !is_scripted_name(m.scripted))
    r.fail("member " + m.id + " names an unknown scripted policy '" + m.scripted + "'");
  if (!m.checkpoint.empty()) {
    fs::path p(m.checkpoint);
    if (p.is_absolute() || m.checkpoint.find("..") != std::string::npos)
      r.fail("member " + m.id + "'s checkpoint '" + m.checkpoint +
             "' must be a path inside the league directory");
    CheckpointFiles files = checkpoint_files(dir + "/" + m.checkpoint);
    for (const std::string& f : {files.weights, files.sidecar})
      if (!file_exists(f)) r.fail("member " + m.id + "'s checkpoint file " + f + " is missing");
  }
  return m;
}

}  // namespace

std::vector<std::vector<double>> LeagueState::mean_matrix() const {
  std::vector<std::vector<double>> a;
  for (const auto& row : payoff) {
    a.emplace_back();
    for (const PayoffCell& c : row) a.back().push_back(c.mean);
  }
  return a;
}

json to_json(const GenerationRecord& r, const LeagueState& s) {
  json cids = json::array(), jids = json::array();
  for (size_t i = 0; i < r.collectors.size() && i < s.collectors.size(); ++i)
    cids.push_back(s.collectors[i].id);
  for (size_t j = 0; j < r.jammers.size() && j < s.jammers.size(); ++j)
    jids.push_back(s.jammers[j].id);
  return {
      {"generation", r.generation}, {"meta_solver", r.meta_solver},
      {"collector_ids", cids},      {"jammer_ids", jids},
      {"collectors", r.collectors}, {"jammers", r.jammers},
      {"nash_value", r.nash.value}, {"nash", {{"collectors", r.nash.row}, {"jammers", r.nash.col}}},
      {"nash_conv", r.nash_conv}};
}

json to_json(const LeagueState& s) {
  json pools = {{"collector", json::array()}, {"jammer", json::array()}};
  for (const PoolMember& m : s.collectors) pools["collector"].push_back(member_json(m));
  for (const PoolMember& m : s.jammers) pools["jammer"].push_back(member_json(m));
  json rows = json::array(), cols = json::array(), mean = json::array(), se = json::array(),
       gen = json::array();
  for (const PoolMember& m : s.collectors) rows.push_back(m.id);
  for (const PoolMember& m : s.jammers) cols.push_back(m.id);
  for (const auto& row : s.payoff) {
    json m = json::array(), e = json::array(), g = json::array();
    for (const PayoffCell& c : row) {
      m.push_back(c.mean);
      e.push_back(c.se);
      g.push_back(c.generation);
    }
    mean.push_back(m);
    se.push_back(e);
    gen.push_back(g);
  }
  json generations = json::array();
  for (const GenerationRecord& r : s.generations) generations.push_back(to_json(r, s));
  json progress = nullptr;
  if (s.progress) {
    const LeagueProgress& p = *s.progress;
    json cells = json::array();
    for (const CellResult& c : p.cells) cells.push_back(cell_json(c));
    json collectors = json::array(), jammers = json::array();
    for (const PoolMember& m : p.collectors) collectors.push_back(member_json(m));
    for (const PoolMember& m : p.jammers) jammers.push_back(member_json(m));
    progress = {{"generation", p.generation},
                {"collectors", collectors},
                {"jammers", jammers},
                {"cells", cells}};
  }
  return {{"format", kManifestFormat},
          {"version", kManifestVersion},
          {"config_ini", to_ini(s.settings)},
          {"seed", s.settings.seed},
          {"pools", pools},
          {"payoff",
           {{"metric", s.settings.league.payoff},
            {"episodes", s.settings.league.eval_episodes},
            {"eval_seed", effective_eval_seed(s.settings)},
            {"rows", rows},
            {"cols", cols},
            {"mean", mean},
            {"se", se},
            {"generation", gen}}},
          {"generations", generations},
          {"progress", progress}};
}

namespace {

// parse_manifest's reader: the header and settings, then the pools, the payoff matrix, the
// generations' records and the progress of the unfinished generation, each checked against
// what came before it.
class ManifestParser {
 public:
  ManifestParser(const std::string& path, const std::string& dir,
                 const std::function<bool(const std::string&)>& file_exists)
      : r_(path), path_(path), dir_(dir), file_exists_(file_exists) {}

  LeagueState parse(const std::string& text) {
    read_header(text);
    read_pools(r_.at(j_, "pools", ""));
    read_payoff(r_.at(j_, "payoff", ""));
    read_generations(r_.array(j_, "generations", ""));
    read_progress(r_.at(j_, "progress", ""));
    return std::move(s_);
  }

 private:
  // The format, version, settings (config_ini) and seed.
  void read_header(const std::string& text) {
    try {
      j_ = json::parse(text);
    } catch (const json::exception& e) {  // parse_error, and out_of_range for a number like 1e400
      r_.fail("not valid JSON (truncated or edited?): " + std::string(e.what()));
    }
    if (!j_.is_object()) r_.fail("not a JSON object");
    if (r_.string(j_, "format", "") != kManifestFormat)
      r_.fail("field 'format' is not '" + std::string(kManifestFormat) + "'");
    version_ = r_.integer(j_, "version", "");
    if (version_ != kManifestVersion && version_ != 1)
      r_.fail("version " + std::to_string(version_) + " is not supported (this build reads " +
              std::to_string(kManifestVersion) + ")");

    s_.settings = settings_from_ini(r_.string(j_, "config_ini", ""), path_ + " (config_ini)");
    if (auto err = validate(s_.settings)) r_.fail("config_ini: " + *err);
    if (r_.unsigned_integer(j_, "seed", "") != s_.settings.seed)
      r_.fail("field 'seed' differs from the seed in config_ini");
  }

  // Pools: the generation-0 members (as many as the config names), then 1 + league.exploiters
  // members per generation and role, in order; ids from member_id.
  void read_pools(const json& pools) {
    initial_c_ = initial_members(s_.settings.league, Role::kCollector).size();
    initial_j_ = initial_members(s_.settings.league, Role::kJammer).size();
    // Generation 0 holds the initial members; every later one a main member and
    // league.exploiters exploiters per role ("c3", "c3b", ...).
    per_generation_ = 1 + static_cast<size_t>(s_.settings.league.exploiters);
    for (Role role : {Role::kCollector, Role::kJammer}) {
      const std::string where = std::string("pools.") + role_name(role);
      const json& a = r_.array(pools, role_name(role), "pools");
      std::vector<PoolMember>& pool = role == Role::kCollector ? s_.collectors : s_.jammers;
      const size_t initial = role == Role::kCollector ? initial_c_ : initial_j_;
      if (!a.empty() && a.size() < initial)
        r_.fail(where + " has " + std::to_string(a.size()) + " members but generation 0 has " +
                std::to_string(initial));
      for (size_t i = 0; i < a.size(); ++i) {
        PoolMember m =
            read_member(r_, a[i], where + "[" + std::to_string(i) + "]", role, dir_, file_exists_);
        const int generation =
            i < initial ? 0 : static_cast<int>((i - initial) / per_generation_ + 1);
        const size_t slot = i < initial ? i : (i - initial) % per_generation_;
        if (m.generation != generation)
          r_.fail("member " + m.id + " is at position " + std::to_string(i) + " of " + where +
                  " but has generation " + std::to_string(m.generation) + " (expected " +
                  std::to_string(generation) + ")");
        const std::string id = member_id(role, generation, static_cast<int>(slot));
        if (m.id != id)
          r_.fail("member " + m.id + " at position " + std::to_string(i) + " of " + where +
                  " should be called " + id);
        check_exploiter(m, slot);
        check_parent(m, pool);
        if (!ids_.insert(m.id).second) r_.fail("member " + m.id + " appears twice");
        pool.push_back(std::move(m));
      }
    }
    // Generations done: every pool holds generations 0..n-1.
    for (const std::vector<PoolMember>* pool : {&s_.collectors, &s_.jammers})
      if (!pool->empty() &&
          (pool->size() - (pool == &s_.collectors ? initial_c_ : initial_j_)) % per_generation_ !=
              0)
        r_.fail("the " + std::string(pool == &s_.collectors ? "collector" : "jammer") +
                " pool ends inside a generation (each adds " + std::to_string(per_generation_) +
                " members of each role)");
    n_ = s_.collectors.empty() ? 0 : (s_.collectors.size() - initial_c_) / per_generation_ + 1;
    const size_t n_jammers =
        s_.jammers.empty() ? 0 : (s_.jammers.size() - initial_j_) / per_generation_ + 1;
    if (n_ != n_jammers)
      r_.fail("the pools hold " + std::to_string(n_) + " generations of collectors but " +
              std::to_string(n_jammers) + " of jammers (each generation adds as many of each)");
    rows_ = s_.collectors.size();
    cols_ = s_.jammers.size();
  }

  void read_payoff(const json& payoff) {
    if (r_.string(payoff, "metric", "payoff") != s_.settings.league.payoff)
      r_.fail("field 'payoff.metric' differs from league.payoff in config_ini");
    if (r_.integer(payoff, "episodes", "payoff") != s_.settings.league.eval_episodes)
      r_.fail("field 'payoff.episodes' differs from league.eval_episodes in config_ini");
    if (r_.unsigned_integer(payoff, "eval_seed", "payoff") != effective_eval_seed(s_.settings))
      r_.fail("field 'payoff.eval_seed' differs from the config's evaluation seed");
    for (const char* key : {"rows", "cols"}) {
      const json& ids_json = r_.array(payoff, key, "payoff");
      const std::vector<PoolMember>& pool = std::string(key) == "rows" ? s_.collectors : s_.jammers;
      if (ids_json.size() != pool.size())
        r_.fail("payoff matrix has " + std::to_string(ids_json.size()) + " " + key +
                " but the pool has " + std::to_string(pool.size()) + " members");
      for (size_t i = 0; i < pool.size(); ++i)
        if (ids_json[i] != pool[i].id)
          r_.fail(std::string("payoff.") + key + "[" + std::to_string(i) + "] is not " +
                  pool[i].id);
    }
    auto mean = r_.matrix(payoff, "mean", "payoff", rows_, cols_);
    auto se = r_.matrix(payoff, "se", "payoff", rows_, cols_);
    auto gen = r_.matrix(payoff, "generation", "payoff", rows_, cols_);
    s_.payoff.assign(rows_, std::vector<PayoffCell>(cols_));
    for (size_t i = 0; i < rows_; ++i)
      for (size_t k = 0; k < cols_; ++k) {
        if (se[i][k] < 0)
          r_.fail("payoff.se[" + std::to_string(i) + "][" + std::to_string(k) + "] is negative");
        const int g = std::max(s_.collectors[i].generation, s_.jammers[k].generation);
        if (gen[i][k] != static_cast<double>(g))
          r_.fail("payoff.generation[" + std::to_string(i) + "][" + std::to_string(k) +
                  "] should be " + std::to_string(g));
        s_.payoff[i][k] = PayoffCell{mean[i][k], se[i][k], g};
      }
  }

  void read_generations(const json& gens) {
    if (gens.size() != n_)
      r_.fail("field 'generations' has " + std::to_string(gens.size()) +
              " records but the pools hold " + std::to_string(n_) + " generations");
    for (size_t g = 0; g < n_; ++g) {
      const std::string where = "generations[" + std::to_string(g) + "]";
      const json& rec = gens[g];
      GenerationRecord out;
      long long gg = r_.integer(rec, "generation", where);
      if (gg != static_cast<long long>(g))
        r_.fail("field '" + where + ".generation' is " + std::to_string(gg) + ", expected " +
                std::to_string(g));
      out.generation = static_cast<int>(g);
      out.meta_solver = r_.string(rec, "meta_solver", where);
      try {
        parse_meta_solver(out.meta_solver);
      } catch (const std::invalid_argument& e) {
        r_.fail("field '" + where + ".meta_solver': " + e.what());
      }
      const size_t rows_g = initial_c_ + g * per_generation_,
                   cols_g = initial_j_ + g * per_generation_;
      out.collectors = r_.probabilities(rec, "collectors", where, rows_g);
      out.jammers = r_.probabilities(rec, "jammers", where, cols_g);
      out.nash.value = r_.number(rec, "nash_value", where);
      const json& nash = r_.at(rec, "nash", where);
      out.nash.row = r_.probabilities(nash, "collectors", where + ".nash", rows_g);
      out.nash.col = r_.probabilities(nash, "jammers", where + ".nash", cols_g);
      out.nash_conv = r_.number(rec, "nash_conv", where);
      s_.generations.push_back(std::move(out));
    }
  }

  // The unfinished generation: its ready members (in slot order, with gaps) and its cells.
  void read_progress(const json& progress) {
    if (!progress.is_null()) {
      LeagueProgress p;
      long long g = r_.integer(progress, "generation", "progress");
      if (g != static_cast<long long>(n_))
        r_.fail("field 'progress.generation' is " + std::to_string(g) + " but the pools hold " +
                std::to_string(n_) + " generations (expected " + std::to_string(n_) + ")");
      p.generation = static_cast<int>(g);
      // The ready members: version 1 had one field per role ("collector", "jammer").
      for (Role role : {Role::kCollector, Role::kJammer}) {
        const size_t initial = role == Role::kCollector ? initial_c_ : initial_j_;
        const size_t wanted = g == 0 ? initial : per_generation_;
        std::vector<json> listed;
        if (version_ == 1) {
          const json& m = r_.at(progress, role_name(role), "progress");
          if (!m.is_null()) listed.push_back(m);
        } else {
          const json& a = r_.array(progress, std::string(role_name(role)) + "s", "progress");
          listed.assign(a.begin(), a.end());
        }
        if (listed.size() > wanted)
          r_.fail("progress lists " + std::to_string(listed.size()) + " new " + role_name(role) +
                  "s but generation " + std::to_string(g) + " has " + std::to_string(wanted));
        std::vector<PoolMember>& out = p.members(role);
        for (size_t k = 0; k < listed.size(); ++k) {
          PoolMember member = read_member(
              r_, listed[k],
              std::string("progress.") + role_name(role) + "s[" + std::to_string(k) + "]", role,
              dir_, file_exists_);
          if (member.generation != p.generation)
            r_.fail("progress member " + member.id + " is not of generation " + std::to_string(g));
          // Generation 0's members are ready in order; later ones in the order of their slots,
          // with gaps (the trainings of several ranks finish in any order).
          size_t slot = k;
          if (p.generation > 0) {
            slot = per_generation_;
            for (size_t q = 0; q < per_generation_; ++q)
              if (member.id == member_id(role, p.generation, static_cast<int>(q))) slot = q;
            if (slot == per_generation_)
              r_.fail("progress member " + member.id + " is not a member of generation " +
                      std::to_string(g));
            if (!out.empty() && !(id_slot(out.back().id) < slot))
              r_.fail("progress member " + member.id + " is out of order");
          } else if (member.id != member_id(role, 0, static_cast<int>(k))) {
            r_.fail("progress member " + member.id + " should be called " +
                    member_id(role, 0, static_cast<int>(k)));
          }
          check_exploiter(member, slot);
          check_parent(member, s_.pool(role));
          if (!ids_.insert(member.id).second) r_.fail("member " + member.id + " appears twice");
          out.push_back(std::move(member));
        }
      }
      const bool ready = p.collectors.size() == (g == 0 ? initial_c_ : per_generation_) &&
                         p.jammers.size() == (g == 0 ? initial_j_ : per_generation_);
      const long long all_rows =
                          static_cast<long long>(rows_ + (g == 0 ? initial_c_ : per_generation_)),
                      all_cols =
                          static_cast<long long>(cols_ + (g == 0 ? initial_j_ : per_generation_));
      const json& cells = r_.array(progress, "cells", "progress");
      std::set<std::pair<long long, long long>> seen;
      for (size_t c = 0; c < cells.size(); ++c) {
        const std::string where = "progress.cells[" + std::to_string(c) + "]";
        CellResult cell;
        long long row = r_.integer(cells[c], "row", where),
                  col = r_.integer(cells[c], "col", where);
        if (row < 0 || col < 0 || row >= all_rows || col >= all_cols ||
            (row < static_cast<long long>(rows_) && col < static_cast<long long>(cols_)))
          r_.fail(where + " (" + std::to_string(row) + ", " + std::to_string(col) +
                  ") is not a cell of generation " + std::to_string(g) + "'s new members");
        if (!ready)
          r_.fail(where + " is evaluated but generation " + std::to_string(g) +
                  "'s members are not ready");
        if (!seen.insert({row, col}).second) r_.fail(where + " evaluates a cell twice");
        cell.row = static_cast<int>(row);
        cell.col = static_cast<int>(col);
        cell.mean = r_.number(cells[c], "mean", where);
        cell.se = r_.number(cells[c], "se", where);
        if (cell.se < 0) r_.fail("field '" + where + ".se' is negative");
        p.cells.push_back(cell);
      }
      s_.progress = std::move(p);
    } else if (n_ == 0) {
      r_.fail("field 'progress' is null but the pools are empty");
    }
  }

  void check_exploiter(const PoolMember& m, size_t slot) {
    const bool exploiter = m.generation > 0 && slot > 0;
    if (m.exploiter() != exploiter)
      r_.fail("member " + m.id +
              (exploiter ? " is an exploiter but has no 'exploits'"
                         : " is not an exploiter but has 'exploits'"));
  }
  void check_parent(const PoolMember& m, const std::vector<PoolMember>& pool) {
    if (m.parent.empty()) return;
    bool earlier = false;
    for (const PoolMember& p : pool) earlier |= p.id == m.parent;
    if (!earlier)
      r_.fail("member " + m.id + "'s parent '" + m.parent + "' is not an earlier " +
              role_name(m.role) + " in the pool");
  }

  Reader r_;
  const std::string path_, dir_;
  const std::function<bool(const std::string&)>& file_exists_;
  json j_;
  LeagueState s_;
  long long version_ = 0;
  std::set<std::string> ids_;
  size_t initial_c_ = 0, initial_j_ = 0, per_generation_ = 1;
  size_t n_ = 0;  // generations done
  size_t rows_ = 0, cols_ = 0;
};

}  // namespace

LeagueState parse_manifest(const std::string& text, const std::string& path, const std::string& dir,
                           const std::function<bool(const std::string&)>& file_exists) {
  return ManifestParser(path, dir, file_exists).parse(text);
}

LeagueState load_league(const std::string& dir) {
  const std::string path = manifest_path(dir);
  if (!fs::exists(path)) throw FileError(path + ": missing (is " + dir + " a league directory?)");
  return parse_manifest(read_file(path), path, dir,
                        [](const std::string& f) { return fs::is_regular_file(f); });
}

json member_to_json(const PoolMember& member) {
  return member_json(member);
}

PoolMember parse_member(const json& j, Role role, const std::string& where,
                        const std::string& dir) {
  return read_member(Reader(where), j, "member", role, dir,
                     [](const std::string& f) { return fs::exists(f); });
}

}  // namespace uavarena
