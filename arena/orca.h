// Optimal Reciprocal Collision Avoidance (ORCA) for holonomic discs among polygon obstacles.
//
// The algorithm is the one of the RVO2 library (J. van den Berg, S. J. Guy, M. Lin and
// D. Manocha, "Reciprocal n-body collision avoidance", ISRR 2009), reproduced step for step
// in double precision so that it agrees with RVO2 to rounding:
//
//  - neighbours: the max_neighbors nearest other agents closer than neighbor_dist (ties in
//    id order), and the obstacle edges closer than time_horizon_obst * max_speed + radius
//    that face the agent, found with RVO2's obstacle BSP tree (which splits edges that
//    straddle a splitting line, as RVO2 does);
//  - one ORCA half-plane per obstacle edge not already covered (full avoidance effort), then
//    one per agent neighbour (half the effort; when two agents overlap, the cut-off circle
//    of one time step is used);
//  - the new velocity is the point of the half-planes' intersection, within max_speed,
//    closest to the preferred velocity (linearProgram2); when they do not intersect, the
//    velocity that least violates the agent half-planes while keeping the obstacle ones
//    (linearProgram3).
//
// Usage: add obstacles and agents, prepare(), then per step set preferred velocities and
// call step(dt). After prepare(), compute_new_velocities() and apply() do not allocate.
#pragma once

#include <cstddef>
#include <vector>

#include "arena/geometry.h"

namespace uavarena {

// One ORCA agent: a disc that moves with velocity `velocity` and wants `pref_velocity`.
struct OrcaAgent {
  Vec2 position = Vec2::Zero();       // m
  Vec2 velocity = Vec2::Zero();       // m/s
  Vec2 pref_velocity = Vec2::Zero();  // m/s
  double radius = 1.0;                // m, > 0
  double max_speed = 1.0;             // m/s, >= 0
  double neighbor_dist = 10.0;        // m: agents farther than this are ignored
  int max_neighbors = 10;             // how many nearest agents are taken into account
  double time_horizon = 10.0;         // s, > 0: horizon of agent-agent avoidance
  double time_horizon_obst = 10.0;    // s, > 0: horizon of obstacle avoidance
};

// A directed line; the permitted half-plane is on its left.
struct OrcaLine {
  Vec2 point = Vec2::Zero();
  Vec2 direction = Vec2::UnitX();
};

// How agent neighbours are searched. Every mode finds the same neighbours, the
// max_neighbors nearest closer than neighbor_dist, sorted by distance. They differ only in
// the order of exactly equidistant neighbours (which can change the last bits of a result):
// kAuto, kBruteForce and kGrid put them in id order, so a step depends on the agents' state
// alone; kKdTree puts them in the order of RVO2's k-d tree, which depends on the order the
// tree left from the previous step, and reproduces RVO2 to the bit (the reference files,
// symmetric circle case included).
enum class OrcaNeighborSearch {
  kAuto,        // kBruteForce up to 40 agents, kGrid above (the default)
  kBruteForce,  // every pair, O(N^2)
  kGrid,        // uniform grid over the agents, rebuilt every step
  kKdTree,      // RVO2's agent k-d tree, rebuilt every step
};

// A set of ORCA agents and polygon obstacles, stepped together. Agent ids passed to the
// accessors must be below num_agents(). Copying a simulator copies its whole state.
class OrcaSimulator {
 public:
  // Adds a polygon obstacle whose vertices are listed counterclockwise (the obstacle is the
  // inside; clockwise vertices make the outside the obstacle, as in RVO2). Two vertices make
  // a segment, obstacle from both sides. Consecutive vertices must differ. Returns false,
  // adding nothing, for fewer than two vertices.
  bool add_obstacle(const std::vector<Vec2>& ccw_vertices);

  // Removes every obstacle (add new ones, then prepare(): the tree is rebuilt).
  void clear_obstacles() {
    polygons_.clear();
    prepared_ = false;
  }

  // Adds an agent and returns its id: 0, 1, 2, ... in the order of addition.
  std::size_t add_agent(const OrcaAgent& agent);

  // Builds the obstacle tree and sizes every buffer used by a step. The first step after
  // add_obstacle() calls it if you did not; call it yourself to keep that step free of
  // allocations too. Calling it again is harmless.
  void prepare();

  // Number of agents.
  std::size_t num_agents() const { return agents_.size(); }

  // Number of obstacle vertices after prepare(), including those RVO2's tree adds by
  // splitting edges.
  std::size_t num_obstacle_vertices() const { return vertices_.size(); }

  // The agent with this id.
  const OrcaAgent& agent(std::size_t id) const { return agents_[id]; }

  // Replaces the whole agent with this id (may grow buffers: allocates only if
  // max_neighbors grows past every earlier value).
  void set_agent(std::size_t id, const OrcaAgent& agent);

  // Moves (teleports) an agent.
  void set_position(std::size_t id, const Vec2& position) { agents_[id].position = position; }

  // Sets an agent's current velocity.
  void set_velocity(std::size_t id, const Vec2& velocity) { agents_[id].velocity = velocity; }

  // Sets the velocity an agent would take if nothing were in its way.
  void set_pref_velocity(std::size_t id, const Vec2& velocity) {
    agents_[id].pref_velocity = velocity;
  }

  // The velocity computed by the last compute_new_velocities() for this agent.
  const Vec2& new_velocity(std::size_t id) const { return new_velocities_[id]; }

  // Chooses how agent neighbours are searched (default kAuto).
  void set_neighbor_search(OrcaNeighborSearch mode) { search_mode_ = mode; }

  // Computes every agent's new velocity from the current positions and velocities; dt (s)
  // is the step, used when two agents already overlap. Changes no agent.
  void compute_new_velocities(double dt);

  // Sets every agent's velocity to its new velocity and moves it by velocity * dt.
  void apply(double dt);

  // compute_new_velocities(dt) then apply(dt): one ORCA step for all agents at once.
  void step(double dt);

  // Ids of the agent neighbours of agent `id` at the current positions, nearest first, as
  // a step would use them. Diagnostic; allocates.
  std::vector<std::size_t> agent_neighbor_ids(std::size_t id);

  // ORCA half-planes that agent `id` would use at the current state, obstacle lines
  // first. Diagnostic; allocates.
  std::vector<OrcaLine> orca_lines(std::size_t id, double dt);

 private:
  // A polygon vertex and the edge from it to the next vertex (RVO2's Obstacle).
  struct Vertex {
    Vec2 point;
    Vec2 unit_dir;  // direction of the edge to the next vertex
    int next = -1;
    int prev = -1;
    bool convex = true;
  };
  // Node of the obstacle BSP tree: an edge and the subtrees on its left and right.
  struct ObstacleNode {
    int vertex = -1;
    int left = -1;
    int right = -1;
  };
  // Node of the agent k-d tree over tree_order_[begin, end) (RVO2's AgentTreeNode).
  struct AgentNode {
    int begin, end, left, right;
    double min_x, max_x, min_y, max_y;
  };
  // An agent or obstacle edge found near the agent being stepped.
  struct Neighbor {
    double dist_sq;
    int index;
  };

  void grow_buffers();
  void build_obstacles();
  int build_obstacle_tree(std::vector<int>& edges);
  void query_obstacle_tree(int node, const Vec2& position, double range_sq);
  void insert_obstacle_neighbor(int vertex, const Vec2& position, double range_sq);
  void build_neighbor_search();
  void build_grid();
  void build_agent_tree(int begin, int end, int node);
  void find_agent_neighbors(int i);
  void find_agent_neighbors_brute(int i);
  void find_agent_neighbors_grid(int i);
  void query_agent_tree(int i, int node, double range_sq);
  template <bool kTiesById>
  void insert_agent_neighbor(int j, double dist_sq, double range_sq);
  void compute_lines(int i, double dt);

  std::vector<OrcaAgent> agents_;
  std::vector<Vec2> new_velocities_;
  std::vector<std::vector<Vec2>> polygons_;
  OrcaNeighborSearch search_mode_ = OrcaNeighborSearch::kAuto;
  bool prepared_ = false;

  // Obstacles, built by prepare().
  std::vector<Vertex> vertices_;
  std::vector<ObstacleNode> obstacle_nodes_;
  int obstacle_root_ = -1;

  // Per-step scratch, sized by prepare() and add_agent().
  std::vector<Neighbor> agent_neighbors_;
  int num_agent_neighbors_ = 0;
  int max_agent_neighbors_ = 0;  // buffer size: largest max_neighbors, at most num_agents
  int current_capacity_ = 0;     // max_neighbors of the agent being searched
  std::vector<Neighbor> obstacle_neighbors_;
  int num_obstacle_neighbors_ = 0;
  std::vector<OrcaLine> lines_;
  int num_lines_ = 0;
  int num_obstacle_lines_ = 0;
  std::vector<OrcaLine> projected_lines_;

  // Uniform grid over the agents' bounding box, rebuilt every step.
  std::vector<int> cell_start_;  // agents of cell c are sorted_*[cell_start_[c] .. c + 1)
  std::vector<int> sorted_ids_;  // agent ids ordered by cell, then id
  std::vector<double> sorted_x_, sorted_y_;  // their positions
  std::vector<int> agent_cells_;
  double grid_min_x_ = 0, grid_min_y_ = 0, grid_cell_ = 1, grid_inv_cell_ = 1;
  double grid_margin_ = 0;
  int grid_nx_ = 1, grid_ny_ = 1;
  bool grid_built_ = false;

  // Agent k-d tree. tree_order_ is permuted in place by every build, starting from the
  // previous step's order, as in RVO2.
  std::vector<int> tree_order_;
  std::vector<AgentNode> agent_nodes_;
  bool tree_built_ = false;
};

}  // namespace uavarena
