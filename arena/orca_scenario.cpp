#include "arena/orca_scenario.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <ostream>
#include <sstream>

namespace uavarena {
namespace {

// Parser state for one file; every check returns false after setting `error`.
class Parser {
 public:
  OrcaScenarioParse run(std::string_view text) {
    int line_no = 0;
    std::size_t begin = 0;
    while (begin <= text.size()) {
      std::size_t end = text.find('\n', begin);
      if (end == std::string_view::npos) end = text.size();
      ++line_no;
      if (!statement(line_no, text.substr(begin, end - begin))) return failure();
      begin = end + 1;
    }
    const char* missing = !seen_header_          ? "the 'orca-scenario 1' header"
                          : time_step_line_ == 0 ? "a 'time_step' statement"
                          : steps_line_ == 0     ? "a 'steps' statement"
                                                 : nullptr;
    OrcaScenarioParse result;
    if (missing) {
      result.error = std::string("end of file: missing ") + missing;
    } else {
      result.scenario = std::move(scenario_);
    }
    return result;
  }

 private:
  OrcaScenarioParse failure() const {
    OrcaScenarioParse result;
    result.error = error_;
    return result;
  }

  bool fail(const std::string& message) {
    error_ = "line " + std::to_string(line_) + ": " + message;
    return false;
  }

  bool statement(int line_no, std::string_view line) {
    line_ = line_no;
    const std::size_t hash = line.find('#');
    if (hash != std::string_view::npos) line = line.substr(0, hash);
    tokens_.clear();
    std::size_t i = 0;
    auto is_space = [](char c) {
      return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v';
    };
    while (i < line.size()) {
      while (i < line.size() && is_space(line[i])) ++i;
      const std::size_t start = i;
      while (i < line.size() && !is_space(line[i])) ++i;
      if (i > start) tokens_.push_back(line.substr(start, i - start));
    }
    if (tokens_.empty()) return true;

    name_ = std::string(tokens_[0]);
    if (!seen_header_) {
      if (name_ != "orca-scenario") {
        return fail("expected 'orca-scenario 1' as the first statement, got '" + name_ + "'");
      }
      long long version = 0;
      if (!count(1, "1 value") || !integer(1, &version)) return false;
      if (version != 1) return fail("unsupported orca-scenario version " + std::to_string(version));
      seen_header_ = true;
      return true;
    }
    if (name_ == "orca-scenario") return fail("orca-scenario header given twice");
    if (name_ == "time_step") return time_step();
    if (name_ == "steps") return steps();
    if (name_ == "defaults") return defaults();
    if (name_ == "agent") return agent();
    if (name_ == "obstacle") return obstacle();
    return fail("unknown statement '" + name_ + "'");
  }

  bool time_step() {
    if (time_step_line_ != 0) return once_only(time_step_line_);
    double dt = 0;
    if (!count(1, "1 value") || !number(1, &dt) || !positive(dt, "time_step")) return false;
    scenario_.time_step = dt;
    time_step_line_ = line_;
    return true;
  }

  bool steps() {
    if (steps_line_ != 0) return once_only(steps_line_);
    long long k = 0;
    if (!count(1, "1 value") || !integer(1, &k)) return false;
    if (k < 0) return fail("steps must not be negative, got " + std::to_string(k));
    if (k > std::numeric_limits<int>::max()) return fail("steps is too large");
    scenario_.steps = static_cast<int>(k);
    steps_line_ = line_;
    return true;
  }

  bool defaults() {
    if (!count(4, "4 values (ND MN TH THO)")) return false;
    if (!avoidance(1, &defaults_)) return false;
    have_defaults_ = true;
    return true;
  }

  bool agent() {
    const std::size_t values = tokens_.size() - 1;
    if (values != 9 && values != 13) {
      return fail(
          "agent expects 9 or 13 values (X Y VX VY R MAXV PREFV GX GY [ND MN TH THO]), "
          "got " +
          std::to_string(values));
    }
    double v[9];
    for (int i = 0; i < 9; ++i) {
      if (!number(i + 1, &v[i])) return false;
    }
    OrcaScenarioAgent a;
    if (values == 13) {
      if (!avoidance(10, &a.agent)) return false;
    } else if (have_defaults_) {
      a.agent = defaults_;
    } else {
      return fail("agent without ND MN TH THO and no 'defaults' statement before it");
    }
    if (!positive(v[4], "agent radius") || !non_negative(v[5], "agent max speed") ||
        !non_negative(v[6], "agent preferred speed")) {
      return false;
    }
    a.agent.position = Vec2(v[0], v[1]);
    a.agent.velocity = Vec2(v[2], v[3]);
    a.agent.radius = v[4];
    a.agent.max_speed = v[5];
    a.pref_speed = v[6];
    a.goal = Vec2(v[7], v[8]);
    scenario_.agents.push_back(a);
    return true;
  }

  bool obstacle() {
    if (tokens_.size() < 2) return fail("obstacle expects N then N vertices");
    long long n = 0;
    if (!integer(1, &n)) return false;
    if (n < 2) return fail("obstacle needs at least 2 vertices, got " + std::to_string(n));
    const std::size_t coordinates = tokens_.size() - 2;
    if (n > 1000000)  // (and 2 * n below cannot overflow)
      return fail("obstacle with " + std::to_string(n) + " vertices: at most 1000000");
    if (coordinates != 2 * static_cast<std::size_t>(n)) {
      return fail("obstacle with " + std::to_string(n) + " vertices expects " +
                  std::to_string(2 * n) + " coordinates, got " + std::to_string(coordinates));
    }
    std::vector<Vec2> polygon(n);
    for (long long i = 0; i < n; ++i) {
      double x = 0, y = 0;
      if (!number(2 + 2 * i, &x) || !number(3 + 2 * i, &y)) return false;
      polygon[i] = Vec2(x, y);
    }
    for (long long i = 0; i < n; ++i) {
      const long long next = (i + 1) % n;
      if (polygon[i] == polygon[next]) {
        return fail("obstacle vertices " + std::to_string(i + 1) + " and " +
                    std::to_string(next + 1) + " coincide");
      }
    }
    scenario_.obstacles.push_back(std::move(polygon));
    return true;
  }

  // ND MN TH THO starting at token `first`.
  bool avoidance(int first, OrcaAgent* out) {
    double nd = 0, th = 0, tho = 0;
    long long mn = 0;
    if (!number(first, &nd) || !integer(first + 1, &mn) || !number(first + 2, &th) ||
        !number(first + 3, &tho)) {
      return false;
    }
    if (!non_negative(nd, "neighbor_dist") || !positive(th, "time_horizon") ||
        !positive(tho, "time_horizon_obst")) {
      return false;
    }
    if (mn < 0) return fail("max_neighbors must not be negative, got " + std::to_string(mn));
    if (mn > std::numeric_limits<int>::max()) return fail("max_neighbors is too large");
    out->neighbor_dist = nd;
    out->max_neighbors = static_cast<int>(mn);
    out->time_horizon = th;
    out->time_horizon_obst = tho;
    return true;
  }

  bool count(std::size_t expected, const char* what) {
    const std::size_t values = tokens_.size() - 1;
    if (values == expected) return true;
    return fail(name_ + " expects " + what + ", got " + std::to_string(values));
  }

  bool number(std::size_t index, double* out) {
    std::string_view token = tokens_[index];
    const std::string quoted = "'" + std::string(token) + "'";
    if (token.size() > 1 && token[0] == '+' && token[1] != '-') token.remove_prefix(1);
    double value = 0;
    const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
    if (ec == std::errc::result_out_of_range) {
      return fail(name_ + ": " + quoted + " is out of range");
    }
    if (ec != std::errc() || end != token.data() + token.size()) {
      return fail(name_ + ": " + quoted + " is not a number");
    }
    if (!std::isfinite(value)) return fail(name_ + ": " + quoted + " is not a finite number");
    *out = value;
    return true;
  }

  bool integer(std::size_t index, long long* out) {
    std::string_view token = tokens_[index];
    const std::string quoted = "'" + std::string(token) + "'";
    if (token.size() > 1 && token[0] == '+' && token[1] != '-') token.remove_prefix(1);
    long long value = 0;
    const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
    if (ec == std::errc::result_out_of_range) {
      return fail(name_ + ": " + quoted + " is out of range");
    }
    if (ec != std::errc() || end != token.data() + token.size()) {
      return fail(name_ + ": " + quoted + " is not an integer");
    }
    *out = value;
    return true;
  }

  bool positive(double value, const char* what) {
    if (value > 0) return true;
    return fail(std::string(what) + " must be positive, got " + format(value));
  }

  bool non_negative(double value, const char* what) {
    if (value >= 0) return true;
    return fail(std::string(what) + " must not be negative, got " + format(value));
  }

  bool once_only(int first_line) {
    return fail(name_ + " given twice (first on line " + std::to_string(first_line) + ")");
  }

  static std::string format(double value) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%g", value);
    return buffer;
  }

  OrcaScenario scenario_;
  OrcaAgent defaults_;
  bool have_defaults_ = false;
  bool seen_header_ = false;
  int time_step_line_ = 0;
  int steps_line_ = 0;
  int line_ = 0;
  std::string name_;
  std::vector<std::string_view> tokens_;
  std::string error_;
};

}  // namespace

OrcaScenarioParse parse_orca_scenario(std::string_view text) {
  try {
    return Parser().run(text);
  } catch (const std::exception& e) {  // only std::bad_alloc can get here
    OrcaScenarioParse result;
    result.error = std::string("cannot parse scenario: ") + e.what();
    return result;
  }
}

OrcaScenarioParse load_orca_scenario(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  OrcaScenarioParse result;
  if (!in) {
    result.error = path + ": cannot open file";
    return result;
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) {
    result.error = path + ": cannot read file";
    return result;
  }
  result = parse_orca_scenario(text.str());
  if (!result.ok()) result.error = path + ": " + result.error;
  return result;
}

OrcaSimulator make_orca_simulator(const OrcaScenario& scenario, OrcaNeighborSearch search) {
  OrcaSimulator simulator;
  simulator.set_neighbor_search(search);
  for (const std::vector<Vec2>& polygon : scenario.obstacles) simulator.add_obstacle(polygon);
  for (const OrcaScenarioAgent& a : scenario.agents) simulator.add_agent(a.agent);
  simulator.prepare();
  return simulator;
}

void set_orca_goal_velocities(const OrcaScenario& scenario, OrcaSimulator& simulator) {
  for (std::size_t i = 0; i < scenario.agents.size(); ++i) {
    const OrcaScenarioAgent& a = scenario.agents[i];
    Vec2 d = (a.goal - simulator.agent(i).position) / scenario.time_step;
    const double length = d.norm();
    if (length > a.pref_speed) d = d * a.pref_speed / length;
    simulator.set_pref_velocity(i, d);
  }
}

void run_orca_scenario(const OrcaScenario& scenario,
                       const std::function<void(int step, const OrcaSimulator&)>& on_step,
                       OrcaNeighborSearch search) {
  OrcaSimulator simulator = make_orca_simulator(scenario, search);
  for (int step = 1; step <= scenario.steps; ++step) {
    set_orca_goal_velocities(scenario, simulator);
    simulator.step(scenario.time_step);
    if (on_step) on_step(step, simulator);
  }
}

void write_orca_csv(const OrcaScenario& scenario, std::ostream& out, OrcaNeighborSearch search) {
  out << "step,agent,x,y,vx,vy\n";
  char row[160];
  run_orca_scenario(
      scenario,
      [&](int step, const OrcaSimulator& simulator) {
        for (std::size_t i = 0; i < simulator.num_agents(); ++i) {
          const OrcaAgent& a = simulator.agent(i);
          std::snprintf(row, sizeof row, "%d,%zu,%.9g,%.9g,%.9g,%.9g\n", step, i, a.position.x(),
                        a.position.y(), a.velocity.x(), a.velocity.y());
          out << row;
        }
      },
      search);
}

OrcaAgent benchmark_crowd_agent(const Vec2& position) {
  OrcaAgent a;
  a.position = position;
  a.radius = 1.5;
  a.max_speed = 2.0;
  a.neighbor_dist = 15.0;
  a.max_neighbors = 10;
  a.time_horizon = 10.0;
  a.time_horizon_obst = 10.0;
  return a;
}

}  // namespace uavarena
