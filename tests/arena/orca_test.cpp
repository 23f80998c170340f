// ORCA: conformance with the reference cases of tests/data/orca (RVO2's algorithm),
// neighbour search equivalence, obstacle behaviour, no allocation per step, and the
// scenario parser's error messages.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "alloc_counter.h"
#include "arena/orca.h"
#include "arena/orca_scenario.h"
#include "tests/support/temp_dir.h"

namespace uavarena {
namespace {

const std::string kOrcaData = std::string(UAVARENA_TEST_DATA) + "/orca";

// One row of an expected CSV: x, y, vx, vy, keyed by (step, agent).
using Trajectory = std::map<std::pair<int, int>, std::vector<double>>;

Trajectory read_csv(const std::string& path) {
  Trajectory rows;
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "step,agent,x,y,vx,vy") << path;
  while (std::getline(in, line)) {
    int step = 0, agent = 0;
    double x, y, vx, vy;
    if (std::sscanf(line.c_str(), "%d,%d,%lf,%lf,%lf,%lf", &step, &agent, &x, &y, &vx, &vy) != 6) {
      ADD_FAILURE() << path << ": bad row '" << line << "'";
      continue;
    }
    rows[{step, agent}] = {x, y, vx, vy};
  }
  return rows;
}

std::vector<std::string> case_names() {
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(kOrcaData)) {
    if (entry.path().extension() == ".scn") names.push_back(entry.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

OrcaScenario load(const std::string& name) {
  OrcaScenarioParse parse = load_orca_scenario(kOrcaData + "/" + name + ".scn");
  EXPECT_TRUE(parse.ok()) << parse.error;
  return parse.ok() ? *parse.scenario : OrcaScenario{};
}

std::string file_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// x rounded to the 9 significant digits of the reference files.
double printed(double x) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.9g", x);
  return std::strtod(buffer, nullptr);
}

bool tight_case(const std::string& name) {
  return name.rfind("circle_", 0) != 0 && name.rfind("dense_", 0) != 0;
}

// Every reference case, stepped with the default neighbour search: within 0.1 m at every
// step (FORMAT.md), and within 1e-5 m outside the circle_/dense_ cases (a faithful double
// implementation agrees to about 1e-6 m; this one agrees to rounding).
TEST(OrcaConformance, EveryReferenceCaseWithinTolerance) {
  const std::vector<std::string> names = case_names();
  ASSERT_FALSE(names.empty()) << "no .scn files in " << kOrcaData;
  int within_1e3 = 0;
  std::printf("%-14s %6s %6s %14s %14s\n", "case", "agents", "steps", "max_dev_pos_m",
              "max_dev_vel_mps");
  for (const std::string& name : names) {
    SCOPED_TRACE(name);
    const OrcaScenario scenario = load(name);
    const Trajectory expected = read_csv(kOrcaData + "/" + name + ".expected.csv");
    ASSERT_EQ(expected.size(), scenario.agents.size() * scenario.steps);

    double max_position = 0.0, max_velocity = 0.0;
    std::size_t rows = 0;
    run_orca_scenario(scenario, [&](int step, const OrcaSimulator& simulator) {
      for (std::size_t i = 0; i < simulator.num_agents(); ++i) {
        const auto it = expected.find({step, static_cast<int>(i)});
        ASSERT_NE(it, expected.end()) << "step " << step << " agent " << i;
        const std::vector<double>& e = it->second;
        const OrcaAgent& a = simulator.agent(i);
        // Compared as printed, since the reference holds 9 significant digits.
        const double dp =
            std::hypot(printed(a.position.x()) - e[0], printed(a.position.y()) - e[1]);
        const double dv =
            std::hypot(printed(a.velocity.x()) - e[2], printed(a.velocity.y()) - e[3]);
        EXPECT_LE(dp, 0.1) << "step " << step << " agent " << i;
        max_position = std::max(max_position, dp);
        max_velocity = std::max(max_velocity, dv);
        ++rows;
      }
    });
    EXPECT_EQ(rows, expected.size());
    std::printf("%-14s %6zu %6d %14.3g %14.3g\n", name.c_str(), scenario.agents.size(),
                scenario.steps, max_position, max_velocity);
    RecordProperty(name + "_max_dev_m", std::to_string(max_position));
    if (tight_case(name)) {
      EXPECT_LE(max_position, 1e-5);
    }
    if (max_position <= 1e-3) ++within_1e3;
  }
  EXPECT_GT(2 * within_1e3, static_cast<int>(names.size())) << "most cases within 1e-3 m";
}

// With RVO2's k-d tree (and so RVO2's order among equidistant neighbours), the CSV is the
// reference byte for byte, the symmetric circle case included.
TEST(OrcaConformance, RvoTreeOrderReproducesReferenceFiles) {
  for (const std::string& name : case_names()) {
    SCOPED_TRACE(name);
    std::ostringstream csv;
    write_orca_csv(load(name), csv, OrcaNeighborSearch::kKdTree);
    EXPECT_TRUE(csv.str() == file_text(kOrcaData + "/" + name + ".expected.csv"));
  }
}

TEST(OrcaConformance, CsvHasFormatHeaderAndOneRowPerAgentPerStep) {
  OrcaScenario scenario = load("crossing_2");
  scenario.steps = 3;
  std::ostringstream csv;
  write_orca_csv(scenario, csv);
  std::istringstream in(csv.str());
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "step,agent,x,y,vx,vy");
  int rows = 0;
  while (std::getline(in, line)) ++rows;
  EXPECT_EQ(rows, 3 * static_cast<int>(scenario.agents.size()));
  const std::string expected = file_text(kOrcaData + "/crossing_2.expected.csv");
  EXPECT_EQ(csv.str(), expected.substr(0, csv.str().size()));
}

// ---------------------------------------------------------------------------------------
// Neighbour search.

OrcaSimulator random_crowd(int n, std::uint64_t seed, bool lattice) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, std::sqrt(60.0 * n));
  std::uniform_int_distribution<int> pick(0, 3);
  OrcaSimulator simulator;
  const int side = static_cast<int>(std::ceil(std::sqrt(n)));
  for (int i = 0; i < n; ++i) {
    OrcaAgent a;
    // A lattice makes many exactly equal distances: ties must resolve identically.
    a.position = lattice ? Vec2(4.0 * (i % side), 4.0 * (i / side)) : Vec2(u(rng), u(rng));
    a.velocity = Vec2(u(rng), u(rng)) * 0.01;
    a.pref_velocity = Vec2(u(rng) - u(rng), u(rng) - u(rng)).normalized();
    a.radius = 1.0 + 0.25 * pick(rng);
    a.max_speed = 2.0;
    a.neighbor_dist = std::vector<double>{8.0, 12.0, 15.0, 25.0}[pick(rng)];
    a.max_neighbors = std::vector<int>{0, 3, 10, 40}[pick(rng)];
    a.time_horizon = 5.0;
    a.time_horizon_obst = 5.0;
    simulator.add_agent(a);
  }
  simulator.add_obstacle({Vec2(20, 20), Vec2(30, 20), Vec2(30, 30), Vec2(20, 30)});
  simulator.prepare();
  return simulator;
}

TEST(OrcaNeighbors, GridAndBruteForceGiveIdenticalLists) {
  for (bool lattice : {false, true}) {
    OrcaSimulator brute = random_crowd(400, 7, lattice);
    OrcaSimulator grid = brute;
    OrcaSimulator tree = brute;
    brute.set_neighbor_search(OrcaNeighborSearch::kBruteForce);
    grid.set_neighbor_search(OrcaNeighborSearch::kGrid);
    tree.set_neighbor_search(OrcaNeighborSearch::kKdTree);
    for (std::size_t i = 0; i < brute.num_agents(); ++i) {
      const std::vector<std::size_t> expected = brute.agent_neighbor_ids(i);
      EXPECT_EQ(grid.agent_neighbor_ids(i), expected) << "agent " << i << " lattice " << lattice;
      // The tree finds the same agents; only equidistant ones may come in another order.
      std::vector<std::size_t> from_tree = tree.agent_neighbor_ids(i);
      ASSERT_EQ(from_tree.size(), expected.size());
      const Vec2 p = brute.agent(i).position;
      for (std::size_t k = 0; k < expected.size(); ++k) {
        EXPECT_EQ((brute.agent(from_tree[k]).position - p).squaredNorm(),
                  (brute.agent(expected[k]).position - p).squaredNorm());
      }
    }
  }
}

TEST(OrcaNeighbors, GridHandlesFarApartAgents) {
  OrcaSimulator brute = random_crowd(200, 9, false);
  OrcaAgent far;
  for (double x : {1e6, -1e9, 3e12}) {
    far.position = Vec2(x, -x);
    brute.add_agent(far);
    far.position = Vec2(x + 1.0, -x);
    brute.add_agent(far);
  }
  OrcaSimulator grid = brute;
  brute.set_neighbor_search(OrcaNeighborSearch::kBruteForce);
  grid.set_neighbor_search(OrcaNeighborSearch::kGrid);
  for (std::size_t i = 0; i < brute.num_agents(); ++i) {
    EXPECT_EQ(grid.agent_neighbor_ids(i), brute.agent_neighbor_ids(i)) << "agent " << i;
  }
  EXPECT_EQ(grid.agent_neighbor_ids(brute.num_agents() - 1),
            std::vector<std::size_t>{brute.num_agents() - 2});
}

TEST(OrcaNeighbors, NeighborsAreTheNearestWithinRange) {
  OrcaSimulator simulator = random_crowd(200, 3, false);
  for (std::size_t i = 0; i < simulator.num_agents(); ++i) {
    const OrcaAgent& a = simulator.agent(i);
    std::vector<std::pair<double, std::size_t>> all;
    for (std::size_t j = 0; j < simulator.num_agents(); ++j) {
      const double d = (simulator.agent(j).position - a.position).squaredNorm();
      if (j != i && d < a.neighbor_dist * a.neighbor_dist) all.push_back({d, j});
    }
    std::sort(all.begin(), all.end());
    all.resize(std::min<std::size_t>(all.size(), a.max_neighbors));
    std::vector<std::size_t> expected;
    for (const auto& [d, j] : all) expected.push_back(j);
    EXPECT_EQ(simulator.agent_neighbor_ids(i), expected) << "agent " << i;
  }
}

TEST(OrcaNeighbors, GridAndBruteForceTrajectoriesAreBitwiseEqual) {
  OrcaSimulator brute = random_crowd(300, 11, false);
  OrcaSimulator grid = brute;
  brute.set_neighbor_search(OrcaNeighborSearch::kBruteForce);
  grid.set_neighbor_search(OrcaNeighborSearch::kGrid);
  for (int step = 0; step < 60; ++step) {
    brute.step(0.25);
    grid.step(0.25);
  }
  for (std::size_t i = 0; i < brute.num_agents(); ++i) {
    EXPECT_EQ(brute.agent(i).position, grid.agent(i).position) << "agent " << i;
    EXPECT_EQ(brute.agent(i).velocity, grid.agent(i).velocity) << "agent " << i;
  }
}

// ---------------------------------------------------------------------------------------
// Behaviour.

TEST(OrcaSimulator, AloneAgentTakesPreferredVelocityWithinMaxSpeed) {
  OrcaSimulator simulator;
  OrcaAgent a;
  a.max_speed = 2.0;
  a.pref_velocity = Vec2(1.0, -0.5);
  const std::size_t id = simulator.add_agent(a);
  EXPECT_EQ(id, 0u);
  simulator.step(0.5);
  EXPECT_EQ(simulator.agent(0).velocity, Vec2(1.0, -0.5));
  EXPECT_EQ(simulator.agent(0).position, Vec2(0.5, -0.25));
  simulator.set_pref_velocity(0, Vec2(30.0, 40.0));
  simulator.step(0.5);
  EXPECT_NEAR(simulator.agent(0).velocity.norm(), 2.0, 1e-12);
}

TEST(OrcaSimulator, OrcaLinesListObstacleLinesFirst) {
  OrcaSimulator simulator;
  simulator.add_obstacle({Vec2(-1, 3), Vec2(1, 3), Vec2(1, 4), Vec2(-1, 4)});
  OrcaAgent a;
  a.velocity = Vec2(0, 1);
  simulator.add_agent(a);
  a.position = Vec2(4, 0);
  a.velocity = Vec2(-1, 0);
  simulator.add_agent(a);
  simulator.prepare();
  const std::vector<OrcaLine> lines = simulator.orca_lines(0, 0.1);
  ASSERT_EQ(lines.size(), 2u);  // the square's facing edge, then agent 1
  EXPECT_EQ(simulator.agent_neighbor_ids(0), std::vector<std::size_t>{1});
  // The obstacle line forbids continuing at 1 m/s into the square 2 m ahead (horizon 10 s
  // allows about 0.1 m/s); the current velocity violates it.
  EXPECT_GT(cross(lines[0].direction, lines[0].point - Vec2(0, 1)), 0.0);
}

TEST(OrcaSimulator, HeadOnAgentsPassWithoutOverlap) {
  OrcaSimulator simulator;
  OrcaAgent a;
  a.radius = 1.0;
  a.max_speed = 2.0;
  a.position = Vec2(-10.0, 0.05);
  simulator.add_agent(a);
  a.position = Vec2(10.0, -0.05);
  simulator.add_agent(a);
  for (int step = 0; step < 100; ++step) {
    simulator.set_pref_velocity(0, Vec2(2.0, 0.0));
    simulator.set_pref_velocity(1, Vec2(-2.0, 0.0));
    simulator.step(0.1);
    EXPECT_GE((simulator.agent(0).position - simulator.agent(1).position).norm(), 2.0 - 1e-6);
  }
  EXPECT_GT(simulator.agent(0).position.x(), 5.0);
  EXPECT_LT(simulator.agent(1).position.x(), -5.0);
}

TEST(OrcaSimulator, CoincidentAgentsGetFiniteVelocities) {
  OrcaSimulator simulator;
  OrcaAgent a;
  simulator.add_agent(a);
  simulator.add_agent(a);
  simulator.step(0.1);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_TRUE(simulator.agent(i).velocity.allFinite());
  }
  EXPECT_NE(simulator.agent(0).position, simulator.agent(1).position);
}

// Winding-number test: is p strictly inside the counterclockwise polygon?
bool inside(const std::vector<Vec2>& polygon, const Vec2& p) {
  bool in = false;
  for (std::size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++) {
    const Vec2& a = polygon[i];
    const Vec2& b = polygon[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) &&
        p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x()) {
      in = !in;
    }
  }
  return in;
}

TEST(OrcaSimulator, AgentsStayOutOfConvexAndNonConvexObstacles) {
  // A non-convex U shape and a square; agents cross the box toward the opposite side.
  const std::vector<Vec2> u_shape = {Vec2(-10, -10), Vec2(10, -10), Vec2(10, 10), Vec2(6, 10),
                                     Vec2(6, -6),    Vec2(-6, -6),  Vec2(-6, 10), Vec2(-10, 10)};
  const std::vector<Vec2> square = {Vec2(20, -5), Vec2(30, -5), Vec2(30, 5), Vec2(20, 5)};
  OrcaSimulator simulator;
  simulator.add_obstacle(u_shape);
  simulator.add_obstacle(square);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-40.0, 40.0);
  std::vector<Vec2> goals;
  for (int i = 0; i < 40; ++i) {
    OrcaAgent a;
    a.radius = 0.5;
    a.max_speed = 2.0;
    a.time_horizon_obst = 2.0;
    do {
      a.position = Vec2(u(rng), u(rng));
    } while (inside(u_shape, a.position) || inside(square, a.position) ||
             a.position.norm() < 15.0 || (a.position - Vec2(25, 0)).norm() < 10.0);
    simulator.add_agent(a);
    goals.push_back(-a.position);
  }
  simulator.prepare();
  for (int step = 0; step < 300; ++step) {
    for (std::size_t i = 0; i < simulator.num_agents(); ++i) {
      Vec2 d = goals[i] - simulator.agent(i).position;
      if (d.norm() > 2.0) d *= 2.0 / d.norm();
      simulator.set_pref_velocity(i, d);
    }
    simulator.step(0.1);
    for (std::size_t i = 0; i < simulator.num_agents(); ++i) {
      const Vec2& p = simulator.agent(i).position;
      ASSERT_FALSE(inside(u_shape, p) || inside(square, p)) << "agent " << i << " step " << step;
    }
  }
}

TEST(OrcaSimulator, SegmentObstacleBlocksFromBothSides) {
  for (double side : {-1.0, 1.0}) {
    OrcaSimulator simulator;
    ASSERT_TRUE(simulator.add_obstacle({Vec2(0, -5), Vec2(0, 5)}));
    EXPECT_FALSE(simulator.add_obstacle({Vec2(0, 0)}));
    OrcaAgent a;
    a.radius = 0.5;
    a.max_speed = 1.0;
    a.time_horizon_obst = 1.0;
    a.position = Vec2(-3.0 * side, 0.3);
    simulator.add_agent(a);
    simulator.prepare();
    for (int step = 0; step < 100; ++step) {
      simulator.set_pref_velocity(0, Vec2(side, 0.0));
      simulator.step(0.1);
      const double d =
          distance_sq_point_segment(Vec2(0, -5), Vec2(0, 5), simulator.agent(0).position);
      ASSERT_GE(std::sqrt(d), 0.5 - 1e-6) << "step " << step;
    }
    EXPECT_LT(std::fabs(simulator.agent(0).position.x()), 0.6);  // it got there and stopped
  }
}

TEST(OrcaSimulator, ObstacleTreeSplitsStraddlingEdgesAsRvo2) {
  // A pinwheel of four segments: every segment's line cuts the next segment, so RVO2's tree
  // must split edges (adding vertices).
  OrcaSimulator simulator;
  simulator.add_obstacle({Vec2(0, 1), Vec2(4, 1)});
  simulator.add_obstacle({Vec2(-1, 0), Vec2(-1, 4)});
  simulator.add_obstacle({Vec2(0, -1), Vec2(-4, -1)});
  simulator.add_obstacle({Vec2(1, 0), Vec2(1, -4)});
  simulator.prepare();
  EXPECT_GT(simulator.num_obstacle_vertices(), 8u);
  // The split changes nothing an agent sees: aimed at the point where the segment at x = -1
  // was cut, it stops short of it.
  OrcaAgent a;
  a.radius = 0.5;
  a.time_horizon_obst = 1.0;
  a.position = Vec2(-4, 1);
  simulator.add_agent(a);
  for (int step = 0; step < 100; ++step) {
    simulator.set_pref_velocity(0, Vec2(1, 0));
    simulator.step(0.1);
    ASSERT_LE(simulator.agent(0).position.x(), -1.5 + 1e-6) << "step " << step;
  }
  EXPECT_GT(simulator.agent(0).position.x(), -1.6);
}

// ---------------------------------------------------------------------------------------
// No allocation per step.

TEST(OrcaSimulator, StepDoesNotAllocate) {
  const OrcaScenario blocks = load("blocks_1");
  for (OrcaNeighborSearch mode : {OrcaNeighborSearch::kAuto, OrcaNeighborSearch::kBruteForce,
                                  OrcaNeighborSearch::kGrid, OrcaNeighborSearch::kKdTree}) {
    OrcaSimulator simulator = make_orca_simulator(blocks, mode);
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<double> u(0.0, 100.0);
    for (int i = 0; i < 300; ++i) {  // a crowd among the blocks, over the grid threshold
      OrcaAgent a = blocks.agents[0].agent;
      a.position = Vec2(u(rng), u(rng));
      simulator.add_agent(a);
    }
    simulator.prepare();
    const std::size_t before = test::thread_allocation_count();
    for (int step = 0; step < 20; ++step) {
      set_orca_goal_velocities(blocks, simulator);  // the scenario's first agents
      for (std::size_t i = blocks.agents.size(); i < simulator.num_agents(); ++i) {
        simulator.set_position(i, simulator.agent(i).position);
        simulator.set_pref_velocity(i, Vec2(1.0, 0.5));
      }
      simulator.step(blocks.time_step);
    }
    const std::size_t allocations = test::thread_allocation_count() - before;
    EXPECT_EQ(allocations, 0u) << "mode " << static_cast<int>(mode);
  }
}

TEST(AllocCounter, CountsAllocations) {
  const std::size_t before = test::thread_allocation_count();
  const std::size_t before_all = test::allocation_count();
  void* volatile p = ::operator new(64);
  ::operator delete(p);
  void* volatile q = ::operator new[](64, std::align_val_t{64});
  ::operator delete[](q, std::align_val_t{64});
  EXPECT_EQ(test::thread_allocation_count() - before, 2u);
  EXPECT_GE(test::allocation_count() - before_all, 2u);
}

// ---------------------------------------------------------------------------------------
// Parser.

const char* const kValid =
    "orca-scenario 1   # header\n"
    "\n"
    "time_step 0.25\n"
    "steps 4\n"
    "defaults 15 10 5 5\n"
    "agent 0 0 0 0 1 2 1.5 10 0\n"
    "agent 10 0 0 0 1 2 1.5 0 0 20 3 7 8   # overrides\n"
    "obstacle 2 5 -5 5 -3\n"
    "obstacle 4 0 10 2 10 2 12 0 12\n";

TEST(OrcaScenarioParser, ParsesStatementsDefaultsAndOverrides) {
  const OrcaScenarioParse parse = parse_orca_scenario(kValid);
  ASSERT_TRUE(parse.ok()) << parse.error;
  const OrcaScenario& s = *parse.scenario;
  EXPECT_EQ(s.time_step, 0.25);
  EXPECT_EQ(s.steps, 4);
  ASSERT_EQ(s.agents.size(), 2u);
  EXPECT_EQ(s.agents[0].agent.neighbor_dist, 15.0);
  EXPECT_EQ(s.agents[0].agent.max_neighbors, 10);
  EXPECT_EQ(s.agents[0].pref_speed, 1.5);
  EXPECT_EQ(s.agents[0].goal, Vec2(10, 0));
  EXPECT_EQ(s.agents[1].agent.neighbor_dist, 20.0);
  EXPECT_EQ(s.agents[1].agent.max_neighbors, 3);
  EXPECT_EQ(s.agents[1].agent.time_horizon, 7.0);
  EXPECT_EQ(s.agents[1].agent.time_horizon_obst, 8.0);
  ASSERT_EQ(s.obstacles.size(), 2u);
  EXPECT_EQ(s.obstacles[0].size(), 2u);
  EXPECT_EQ(s.obstacles[1][2], Vec2(2, 12));
  std::ostringstream csv;
  write_orca_csv(s, csv);
  EXPECT_NE(csv.str().find("\n4,1,"), std::string::npos);
}

struct BadCase {
  std::string text;
  std::string expected;  // a substring of the error
};

TEST(OrcaScenarioParser, ErrorsNameTheLineAndTheProblem) {
  const std::string head = "orca-scenario 1\ntime_step 0.25\nsteps 4\ndefaults 15 10 5 5\n";
  const std::vector<BadCase> cases = {
      {"time_step 0.25\n", "line 1: expected 'orca-scenario 1'"},
      {"orca-scenario 2\n", "line 1: unsupported orca-scenario version 2"},
      {"orca-scenario\n", "line 1: orca-scenario expects 1 value, got 0"},
      {head + "agent 0 0 0 0 1 2 1.5 10\n", "line 5: agent expects 9 or 13 values"},
      {head + "agent 0 0 0 0 1 2 1.5 10 0 15 10\n", "line 5: agent expects 9 or 13 values"},
      {head + "agent 0 0 zero 0 1 2 1.5 10 0\n", "line 5: agent: 'zero' is not a number"},
      {head + "agent 0 0 0 0 0 2 1.5 10 0\n", "line 5: agent radius must be positive"},
      {head + "agent 0 0 0 0 -1 2 1.5 10 0\n", "line 5: agent radius must be positive"},
      {head + "agent nan 0 0 0 1 2 1.5 10 0\n", "line 5: agent: 'nan' is not a finite number"},
      {head + "agent 0 inf 0 0 1 2 1.5 10 0\n", "line 5: agent: 'inf' is not a finite number"},
      {head + "agent 0 0 0 0 1 -2 1.5 10 0\n", "line 5: agent max speed must not be negative"},
      {head + "agent 0 0 0 0 1 2 1.5 10 0 15 2.5 5 5\n", "line 5: agent: '2.5' is not an integer"},
      {head + "agent 0 0 0 0 1 2 1.5 10 0 15 2 0 5\n", "line 5: time_horizon must be positive"},
      {head + "\n# comment\nwaypoint 1 2\n", "line 7: unknown statement 'waypoint'"},
      {"orca-scenario 1\ntime_step 0\n", "line 2: time_step must be positive, got 0"},
      {"orca-scenario 1\ntime_step -0.5\n", "line 2: time_step must be positive"},
      {"orca-scenario 1\ntime_step 0.1 0.2\n", "line 2: time_step expects 1 value, got 2"},
      {"orca-scenario 1\ntime_step 1e999\n", "line 2: time_step: '1e999' is out of range"},
      {"orca-scenario 1\ntime_step 0.1\ntime_step 0.2\n", "line 3: time_step given twice"},
      {"orca-scenario 1\nsteps -3\n", "line 2: steps must not be negative"},
      {"orca-scenario 1\nsteps 3x\n", "line 2: steps: '3x' is not an integer"},
      {"orca-scenario 1\ndefaults 15 10 5\n", "line 2: defaults expects 4 values"},
      {"orca-scenario 1\nagent 0 0 0 0 1 2 1.5 10 0\n", "line 2: agent without ND MN TH THO"},
      {head + "obstacle 1 0 0\n", "line 5: obstacle needs at least 2 vertices, got 1"},
      {head + "obstacle 3 0 0 1 0\n", "line 5: obstacle with 3 vertices expects 6 coordinates"},
      {head + "obstacle 3 0 0 1 0 1 0\n", "line 5: obstacle vertices 2 and 3 coincide"},
      {head + "obstacle\n", "line 5: obstacle expects N"},
      // Found by fuzz_scn: 2 * N overflowed in this message (tests/data/fuzz/scn).
      {head + "obstacle 6304763018308164720 0 1 0 0\n",
       "line 5: obstacle with 6304763018308164720 vertices: at most 1000000"},
      {"orca-scenario 1\ntime_step 0.1\n", "end of file: missing a 'steps' statement"},
      {"orca-scenario 1\nsteps 3\n", "end of file: missing a 'time_step' statement"},
      {"", "end of file: missing the 'orca-scenario 1' header"},
  };
  for (const BadCase& c : cases) {
    const OrcaScenarioParse parse = parse_orca_scenario(c.text);
    EXPECT_FALSE(parse.ok()) << c.text;
    EXPECT_NE(parse.error.find(c.expected), std::string::npos)
        << "input:\n"
        << c.text << "error: " << parse.error << "\nexpected: " << c.expected;
  }
}

TEST(OrcaScenarioParser, LoadNamesTheFile) {
  const OrcaScenarioParse missing = load_orca_scenario(kOrcaData + "/no_such_case.scn");
  EXPECT_FALSE(missing.ok());
  EXPECT_NE(missing.error.find("no_such_case.scn: cannot open file"), std::string::npos)
      << missing.error;

  const std::string path = test_support::process_temp_path("orca_bad.scn");
  {
    std::ofstream out(path);
    out << "orca-scenario 1\ntime_step 0.1\nsteps two\n";
  }
  const OrcaScenarioParse bad = load_orca_scenario(path);
  std::filesystem::remove(path);
  EXPECT_FALSE(bad.ok());
  EXPECT_NE(bad.error.find(path + ": line 3: steps: 'two' is not an integer"), std::string::npos)
      << bad.error;
}

TEST(OrcaScenarioParser, AcceptsCrlfAndTabs) {
  const OrcaScenarioParse parse = parse_orca_scenario(
      "orca-scenario 1\r\ntime_step\t0.5\r\nsteps 2\r\n"
      "agent 0 0 0 0 1 2 1 5 5 10 4 5 5\r\n");
  ASSERT_TRUE(parse.ok()) << parse.error;
  EXPECT_EQ(parse.scenario->time_step, 0.5);
  EXPECT_EQ(parse.scenario->agents.size(), 1u);
}

}  // namespace
}  // namespace uavarena
