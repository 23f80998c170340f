#include "arena/orca.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace uavarena {
namespace {

// RVO2's RVO_EPSILON: tolerance of the parallel-line and tree-split tests.
constexpr double kEpsilon = 1e-5;

// Above this many agents, kAuto searches neighbours with the grid.
constexpr std::size_t kBruteForceMaxAgents = 40;

// Grid cell edge as a fraction of the largest neighbor_dist.
constexpr double kCellPerNeighborDist = 0.5;

// Leaf size of the agent k-d tree (RVO2's MAX_LEAF_SIZE).
constexpr int kMaxLeafSize = 10;

// v / s as RVO2 computes it (times the reciprocal), so that results agree to the last bit.
inline Vec2 divide(const Vec2& v, double s) {
  const double inv = 1.0 / s;
  return Vec2(v.x() * inv, v.y() * inv);
}

inline Vec2 normalize(const Vec2& v) {
  return divide(v, std::sqrt(v.squaredNorm()));
}

// Positive when c is on the left of the directed line from a to b.
inline double left_of(const Vec2& a, const Vec2& b, const Vec2& c) {
  return cross(a - c, b - a);
}

// Squared distance from c to the segment [a, b], computed as RVO2 does: the end points are
// taken exactly, so two edges sharing a vertex tie exactly when that vertex is nearest.
inline double dist_sq_point_segment(const Vec2& a, const Vec2& b, const Vec2& c) {
  const double r = (c - a).dot(b - a) / (b - a).squaredNorm();
  if (r < 0.0) return (c - a).squaredNorm();
  if (r > 1.0) return (c - b).squaredNorm();
  return (c - (a + r * (b - a))).squaredNorm();
}

// Left leg direction of the velocity obstacle of a disc of radius r at relative position p,
// where dist_sq = |p|^2 and leg = sqrt(dist_sq - r^2).
inline Vec2 left_leg(const Vec2& p, double r, double leg, double dist_sq) {
  return divide(Vec2(p.x() * leg - p.y() * r, p.x() * r + p.y() * leg), dist_sq);
}

// Right leg direction, pointing away from the apex like the left one.
inline Vec2 right_leg(const Vec2& p, double r, double leg, double dist_sq) {
  return divide(Vec2(p.x() * leg + p.y() * r, -p.x() * r + p.y() * leg), dist_sq);
}

// Optimises along line `line_no` within the disc of `radius`, subject to lines 0..line_no-1.
// Returns false when that part of the line is empty.
bool linear_program1(const OrcaLine* lines, int line_no, double radius, const Vec2& opt_velocity,
                     bool direction_opt, Vec2& result) {
  const OrcaLine& line = lines[line_no];
  const double dot = line.point.dot(line.direction);
  const double discriminant = dot * dot + radius * radius - line.point.squaredNorm();
  if (discriminant < 0.0) return false;  // the speed disc misses the line

  const double sqrt_discriminant = std::sqrt(discriminant);
  double t_left = -dot - sqrt_discriminant;
  double t_right = -dot + sqrt_discriminant;

  for (int i = 0; i < line_no; ++i) {
    const double denominator = cross(line.direction, lines[i].direction);
    const double numerator = cross(lines[i].direction, line.point - lines[i].point);
    if (std::fabs(denominator) <= kEpsilon) {
      // Parallel lines: line_no is either wholly allowed or wholly forbidden by line i.
      if (numerator < 0.0) return false;
      continue;
    }
    const double t = numerator / denominator;
    if (denominator >= 0.0) {
      t_right = std::min(t_right, t);  // line i bounds line_no on the right
    } else {
      t_left = std::max(t_left, t);  // line i bounds line_no on the left
    }
    if (t_left > t_right) return false;
  }

  if (direction_opt) {
    // Optimise direction: take the end point of the interval farthest along opt_velocity.
    result =
        line.point + (opt_velocity.dot(line.direction) > 0.0 ? t_right : t_left) * line.direction;
  } else {
    // Optimise closest point: project opt_velocity and clamp to the interval.
    const double t = line.direction.dot(opt_velocity - line.point);
    if (t < t_left) {
      result = line.point + t_left * line.direction;
    } else if (t > t_right) {
      result = line.point + t_right * line.direction;
    } else {
      result = line.point + t * line.direction;
    }
  }
  return true;
}

// Point within the disc of `radius` and left of every line that is closest to opt_velocity
// (or farthest along the unit vector opt_velocity when direction_opt). Returns the number
// of lines when it succeeds, else the index of the line that made it fail (result then
// holds the optimum for the lines before it).
int linear_program2(const OrcaLine* lines, int num_lines, double radius, const Vec2& opt_velocity,
                    bool direction_opt, Vec2& result) {
  if (direction_opt) {
    result = opt_velocity * radius;  // opt_velocity is a unit vector here
  } else if (opt_velocity.squaredNorm() > radius * radius) {
    result = normalize(opt_velocity) * radius;
  } else {
    result = opt_velocity;
  }

  for (int i = 0; i < num_lines; ++i) {
    if (cross(lines[i].direction, lines[i].point - result) > 0.0) {
      // result violates line i: the new optimum lies on line i.
      const Vec2 previous = result;
      if (!linear_program1(lines, i, radius, opt_velocity, direction_opt, result)) {
        result = previous;
        return i;
      }
    }
  }
  return num_lines;
}

// Called when linear_program2 failed at begin_line: finds the velocity that minimises the
// largest violation of lines num_obstacle_lines.. (agent lines) while satisfying lines
// 0..num_obstacle_lines-1 (obstacle lines). `projected` is scratch for num_lines lines.
void linear_program3(const OrcaLine* lines, int num_lines, int num_obstacle_lines, int begin_line,
                     double radius, Vec2& result, OrcaLine* projected) {
  std::copy(lines, lines + num_obstacle_lines, projected);
  double distance = 0.0;

  for (int i = begin_line; i < num_lines; ++i) {
    if (cross(lines[i].direction, lines[i].point - result) <= distance) continue;

    // result violates line i by more than the current distance: keep the obstacle lines and
    // add, for every earlier agent line j, the bisector of lines i and j.
    int num_projected = num_obstacle_lines;
    for (int j = num_obstacle_lines; j < i; ++j) {
      OrcaLine line;
      const double determinant = cross(lines[i].direction, lines[j].direction);
      if (std::fabs(determinant) <= kEpsilon) {
        if (lines[i].direction.dot(lines[j].direction) > 0.0) continue;  // same direction
        line.point = 0.5 * (lines[i].point + lines[j].point);            // opposite
      } else {
        line.point = lines[i].point +
                     (cross(lines[j].direction, lines[i].point - lines[j].point) / determinant) *
                         lines[i].direction;
      }
      line.direction = normalize(lines[j].direction - lines[i].direction);
      projected[num_projected++] = line;
    }

    const Vec2 previous = result;
    const Vec2 outward(-lines[i].direction.y(), lines[i].direction.x());
    if (linear_program2(projected, num_projected, radius, outward, true, result) < num_projected) {
      // Cannot happen in exact arithmetic (result is feasible for this program); keep the
      // previous result on a rounding failure, as RVO2 does.
      result = previous;
    }
    distance = cross(lines[i].direction, lines[i].point - result);
  }
}

}  // namespace

bool OrcaSimulator::add_obstacle(const std::vector<Vec2>& ccw_vertices) {
  if (ccw_vertices.size() < 2) return false;
  polygons_.push_back(ccw_vertices);
  prepared_ = false;
  return true;
}

std::size_t OrcaSimulator::add_agent(const OrcaAgent& agent) {
  agents_.push_back(agent);
  new_velocities_.push_back(agent.velocity);
  grow_buffers();
  return agents_.size() - 1;
}

void OrcaSimulator::set_agent(std::size_t id, const OrcaAgent& agent) {
  agents_[id] = agent;
  grow_buffers();
}

void OrcaSimulator::prepare() {
  if (!prepared_) build_obstacles();
  prepared_ = true;
  grow_buffers();
}

void OrcaSimulator::grow_buffers() {
  const std::size_t n = agents_.size();
  int max_neighbors = 0;
  for (const OrcaAgent& a : agents_) max_neighbors = std::max(max_neighbors, a.max_neighbors);
  max_agent_neighbors_ = static_cast<int>(std::min<std::size_t>(max_neighbors, n));
  const std::size_t max_lines = max_agent_neighbors_ + vertices_.size();

  auto grow = [](auto& v, std::size_t size) {
    if (v.size() < size) v.resize(size);
  };
  grow(agent_neighbors_, std::max(max_agent_neighbors_, 1));
  grow(obstacle_neighbors_, std::max<std::size_t>(vertices_.size(), 1));
  grow(lines_, std::max<std::size_t>(max_lines, 1));
  grow(projected_lines_, std::max<std::size_t>(max_lines, 1));
  grow(new_velocities_, n);
  grow(sorted_ids_, n);
  grow(sorted_x_, n);
  grow(sorted_y_, n);
  grow(agent_cells_, n);
  grow(cell_start_, 4 * n + 65);
  grow(agent_nodes_, 2 * n);
  for (std::size_t i = tree_order_.size(); i < n; ++i) tree_order_.push_back(static_cast<int>(i));
}

// ---------------------------------------------------------------------------------------
// Obstacles: RVO2's vertex list and BSP tree.

void OrcaSimulator::build_obstacles() {
  vertices_.clear();
  obstacle_nodes_.clear();
  obstacle_root_ = -1;

  for (const std::vector<Vec2>& polygon : polygons_) {
    const int first = static_cast<int>(vertices_.size());
    const int count = static_cast<int>(polygon.size());
    for (int i = 0; i < count; ++i) {
      const int prev_i = i == 0 ? count - 1 : i - 1;
      const int next_i = i == count - 1 ? 0 : i + 1;
      Vertex v;
      v.point = polygon[i];
      v.prev = first + prev_i;
      v.next = first + next_i;
      v.unit_dir = normalize(polygon[next_i] - polygon[i]);
      v.convex = count == 2 || left_of(polygon[prev_i], polygon[i], polygon[next_i]) >= 0.0;
      vertices_.push_back(v);
    }
  }
  if (vertices_.empty()) return;

  std::vector<int> edges(vertices_.size());
  for (std::size_t i = 0; i < edges.size(); ++i) edges[i] = static_cast<int>(i);
  obstacle_root_ = build_obstacle_tree(edges);
}

int OrcaSimulator::build_obstacle_tree(std::vector<int>& edges) {
  if (edges.empty()) return -1;
  const std::size_t count = edges.size();

  // Classifies edge j against the line of edge i: 0 left, 1 right, 2 straddling.
  auto side = [this](int i, int j, double* j1_left_of_i) {
    const Vertex& i1 = vertices_[i];
    const Vertex& i2 = vertices_[i1.next];
    const Vertex& j1 = vertices_[j];
    const Vertex& j2 = vertices_[j1.next];
    const double a = left_of(i1.point, i2.point, j1.point);
    const double b = left_of(i1.point, i2.point, j2.point);
    if (j1_left_of_i) *j1_left_of_i = a;
    if (a >= -kEpsilon && b >= -kEpsilon) return 0;
    if (a <= kEpsilon && b <= kEpsilon) return 1;
    return 2;
  };

  // The splitting edge: the one that minimises (larger side, smaller side), first wins.
  std::size_t best = 0;
  std::size_t best_left = count, best_right = count;
  for (std::size_t i = 0; i < count; ++i) {
    std::size_t left = 0, right = 0;
    const auto best_key =
        std::make_pair(std::max(best_left, best_right), std::min(best_left, best_right));
    for (std::size_t j = 0; j < count; ++j) {
      if (i == j) continue;
      const int s = side(edges[i], edges[j], nullptr);
      if (s != 1) ++left;
      if (s != 0) ++right;
      if (std::make_pair(std::max(left, right), std::min(left, right)) >= best_key) break;
    }
    if (std::make_pair(std::max(left, right), std::min(left, right)) < best_key) {
      best_left = left;
      best_right = right;
      best = i;
    }
  }

  // Distribute the other edges, splitting those that straddle the line.
  std::vector<int> left_edges, right_edges;
  left_edges.reserve(best_left);
  right_edges.reserve(best_right);
  const int split = edges[best];
  for (std::size_t j = 0; j < count; ++j) {
    if (j == best) continue;
    double j1_left_of_i = 0.0;
    const int s = side(split, edges[j], &j1_left_of_i);
    if (s == 0) {
      left_edges.push_back(edges[j]);
    } else if (s == 1) {
      right_edges.push_back(edges[j]);
    } else {
      const Vec2 i1 = vertices_[split].point;
      const Vec2 i2 = vertices_[vertices_[split].next].point;
      const int j1 = edges[j];
      const int j2 = vertices_[j1].next;
      const Vec2 p1 = vertices_[j1].point;
      const Vec2 p2 = vertices_[j2].point;
      const double t = cross(i2 - i1, p1 - i1) / cross(i2 - i1, p1 - p2);
      Vertex cut;
      cut.point = p1 + t * (p2 - p1);
      cut.prev = j1;
      cut.next = j2;
      cut.convex = true;
      cut.unit_dir = vertices_[j1].unit_dir;
      const int cut_index = static_cast<int>(vertices_.size());
      vertices_.push_back(cut);
      vertices_[j1].next = cut_index;
      vertices_[j2].prev = cut_index;
      if (j1_left_of_i > 0.0) {
        left_edges.push_back(j1);
        right_edges.push_back(cut_index);
      } else {
        right_edges.push_back(j1);
        left_edges.push_back(cut_index);
      }
    }
  }

  const int node = static_cast<int>(obstacle_nodes_.size());
  obstacle_nodes_.push_back(ObstacleNode{split, -1, -1});
  const int left = build_obstacle_tree(left_edges);
  const int right = build_obstacle_tree(right_edges);
  obstacle_nodes_[node].left = left;
  obstacle_nodes_[node].right = right;
  return node;
}

void OrcaSimulator::query_obstacle_tree(int node, const Vec2& position, double range_sq) {
  if (node < 0) return;
  const ObstacleNode& n = obstacle_nodes_[node];
  const Vertex& v1 = vertices_[n.vertex];
  const Vertex& v2 = vertices_[v1.next];
  const double agent_left_of_line = left_of(v1.point, v2.point, position);

  query_obstacle_tree(agent_left_of_line >= 0.0 ? n.left : n.right, position, range_sq);

  const double dist_sq_line =
      agent_left_of_line * agent_left_of_line / (v2.point - v1.point).squaredNorm();
  if (dist_sq_line < range_sq) {
    // The edge is seen only from its right side (outside of a counterclockwise polygon).
    if (agent_left_of_line < 0.0) insert_obstacle_neighbor(n.vertex, position, range_sq);
    query_obstacle_tree(agent_left_of_line >= 0.0 ? n.right : n.left, position, range_sq);
  }
}

void OrcaSimulator::insert_obstacle_neighbor(int vertex, const Vec2& position, double range_sq) {
  const Vertex& v1 = vertices_[vertex];
  const double dist_sq = dist_sq_point_segment(v1.point, vertices_[v1.next].point, position);
  if (!(dist_sq < range_sq)) return;
  int i = num_obstacle_neighbors_++;
  while (i != 0 && dist_sq < obstacle_neighbors_[i - 1].dist_sq) {
    obstacle_neighbors_[i] = obstacle_neighbors_[i - 1];
    --i;
  }
  obstacle_neighbors_[i] = Neighbor{dist_sq, vertex};
}

// ---------------------------------------------------------------------------------------
// Agent neighbours: the max_neighbors nearest by (distance, id), by brute force or grid.

void OrcaSimulator::build_neighbor_search() {
  grid_built_ = tree_built_ = false;
  OrcaNeighborSearch mode = search_mode_;
  if (mode == OrcaNeighborSearch::kAuto) {
    mode = agents_.size() > kBruteForceMaxAgents ? OrcaNeighborSearch::kGrid
                                                 : OrcaNeighborSearch::kBruteForce;
  }
  if (mode == OrcaNeighborSearch::kGrid) build_grid();
  if (mode == OrcaNeighborSearch::kKdTree && !agents_.empty()) {
    build_agent_tree(0, static_cast<int>(agents_.size()), 0);
    tree_built_ = true;
  }
}

// Inserts agent j at dist_sq into the sorted neighbour list, keeping the current_capacity_
// nearest. Equal distances keep arrival order (RVO2's insertion sort), or, with
// kTiesById, go by id whatever the arrival order.
template <bool kTiesById>
inline void OrcaSimulator::insert_agent_neighbor(int j, double dist_sq, double range_sq) {
  if (!(dist_sq < range_sq)) return;
  Neighbor* buffer = agent_neighbors_.data();
  int n = num_agent_neighbors_;
  if (n == current_capacity_) {
    const Neighbor& last = buffer[n - 1];
    if (dist_sq > last.dist_sq || (dist_sq == last.dist_sq && (!kTiesById || j > last.index))) {
      return;
    }
    --n;  // the farthest one drops out
  }
  int i = n;
  while (i != 0 && (dist_sq < buffer[i - 1].dist_sq ||
                    (kTiesById && dist_sq == buffer[i - 1].dist_sq && j < buffer[i - 1].index))) {
    buffer[i] = buffer[i - 1];
    --i;
  }
  buffer[i] = Neighbor{dist_sq, j};
  num_agent_neighbors_ = n + 1;
}

void OrcaSimulator::build_agent_tree(int begin, int end, int node) {
  AgentNode& n = agent_nodes_[node];
  n.begin = begin;
  n.end = end;
  const Vec2& first = agents_[tree_order_[begin]].position;
  n.min_x = n.max_x = first.x();
  n.min_y = n.max_y = first.y();
  for (int k = begin + 1; k < end; ++k) {
    const Vec2& p = agents_[tree_order_[k]].position;
    n.max_x = std::max(n.max_x, p.x());
    n.min_x = std::min(n.min_x, p.x());
    n.max_y = std::max(n.max_y, p.y());
    n.min_y = std::min(n.min_y, p.y());
  }
  if (end - begin <= kMaxLeafSize) return;

  // Split the longer side of the box at its middle.
  const bool vertical = n.max_x - n.min_x > n.max_y - n.min_y;
  const double split = vertical ? 0.5 * (n.max_x + n.min_x) : 0.5 * (n.max_y + n.min_y);
  auto coordinate = [&](int k) {
    const Vec2& p = agents_[tree_order_[k]].position;
    return vertical ? p.x() : p.y();
  };
  int left = begin, right = end;
  while (left < right) {
    while (left < right && coordinate(left) < split) ++left;
    while (right > left && coordinate(right - 1) >= split) --right;
    if (left < right) {
      std::swap(tree_order_[left], tree_order_[right - 1]);
      ++left;
      --right;
    }
  }
  if (left == begin) {
    ++left;
    ++right;
  }
  const int left_node = node + 1;
  const int right_node = node + 2 * (left - begin);
  n.left = left_node;
  n.right = right_node;
  build_agent_tree(begin, left, left_node);
  build_agent_tree(left, end, right_node);
}

void OrcaSimulator::query_agent_tree(int i, int node, double range_sq) {
  const AgentNode& n = agent_nodes_[node];
  if (n.end - n.begin <= kMaxLeafSize) {
    const Vec2& position = agents_[i].position;
    for (int k = n.begin; k < n.end; ++k) {
      const int j = tree_order_[k];
      if (j == i) continue;
      insert_agent_neighbor<false>(j, (position - agents_[j].position).squaredNorm(), range_sq);
    }
    return;
  }
  const Vec2& p = agents_[i].position;
  auto box_dist_sq = [&p](const AgentNode& b) {
    const double a = std::max(0.0, b.min_x - p.x()), c = std::max(0.0, p.x() - b.max_x);
    const double d = std::max(0.0, b.min_y - p.y()), e = std::max(0.0, p.y() - b.max_y);
    return a * a + c * c + d * d + e * e;
  };
  const double dist_sq_left = box_dist_sq(agent_nodes_[n.left]);
  const double dist_sq_right = box_dist_sq(agent_nodes_[n.right]);
  const int near = dist_sq_left < dist_sq_right ? n.left : n.right;
  const int far = dist_sq_left < dist_sq_right ? n.right : n.left;
  const double near_dist_sq = std::min(dist_sq_left, dist_sq_right);
  const double far_dist_sq = dist_sq_left < dist_sq_right ? dist_sq_right : dist_sq_left;
  auto limit = [&] {
    return num_agent_neighbors_ == current_capacity_
               ? agent_neighbors_[num_agent_neighbors_ - 1].dist_sq
               : range_sq;
  };
  if (near_dist_sq < limit()) {
    query_agent_tree(i, near, range_sq);
    if (far_dist_sq < limit()) query_agent_tree(i, far, range_sq);
  }
}

void OrcaSimulator::build_grid() {
  const int n = static_cast<int>(agents_.size());
  double min_x = std::numeric_limits<double>::infinity(), min_y = min_x;
  double max_x = -min_x, max_y = -min_x;
  double max_neighbor_dist = 0.0;
  for (const OrcaAgent& a : agents_) {
    const Vec2& p = a.position;
    if (std::isfinite(p.x()) && std::isfinite(p.y())) {
      min_x = std::min(min_x, p.x());
      max_x = std::max(max_x, p.x());
      min_y = std::min(min_y, p.y());
      max_y = std::max(max_y, p.y());
    }
    if (a.max_neighbors > 0 && a.neighbor_dist > max_neighbor_dist &&
        std::isfinite(a.neighbor_dist)) {
      max_neighbor_dist = a.neighbor_dist;
    }
  }
  if (!(min_x <= max_x)) min_x = max_x = min_y = max_y = 0.0;

  const double width = max_x - min_x, height = max_y - min_y;
  const double capacity = static_cast<double>(cell_start_.size() - 1);
  double cell = max_neighbor_dist > 0.0 ? kCellPerNeighborDist * max_neighbor_dist : 1.0;
  double nx = std::floor(width / cell) + 1.0, ny = std::floor(height / cell) + 1.0;
  for (int tries = 0; !(nx * ny <= capacity) && tries < 2100; ++tries) {
    cell *= 2.0;
    nx = std::floor(width / cell) + 1.0;
    ny = std::floor(height / cell) + 1.0;
  }
  if (!(nx * ny <= capacity)) return;  // absurd extent (overflow): brute force this step

  grid_min_x_ = min_x;
  grid_min_y_ = min_y;
  grid_cell_ = cell;
  grid_inv_cell_ = 1.0 / cell;
  grid_nx_ = static_cast<int>(nx);
  grid_ny_ = static_cast<int>(ny);
  // Rounding slack on cell bounds, so that pruning a cell never drops a neighbour.
  grid_margin_ = 1e-9 * (std::fabs(min_x) + std::fabs(min_y) + width + height + cell);

  // Counting sort by cell; filling backwards keeps ids ascending within a cell.
  const int num_cells = grid_nx_ * grid_ny_;
  std::fill(cell_start_.begin(), cell_start_.begin() + num_cells + 1, 0);
  auto cell_of = [this](const Vec2& p) {
    auto index = [](double f, int size) {
      if (!(f > 0.0)) return 0;
      if (f >= size - 1) return size - 1;
      return static_cast<int>(f);
    };
    return index((p.y() - grid_min_y_) * grid_inv_cell_, grid_ny_) * grid_nx_ +
           index((p.x() - grid_min_x_) * grid_inv_cell_, grid_nx_);
  };
  for (int j = 0; j < n; ++j) {
    const int c = cell_of(agents_[j].position);
    agent_cells_[j] = c;
    ++cell_start_[c];
  }
  for (int c = 1; c < num_cells; ++c) cell_start_[c] += cell_start_[c - 1];
  for (int j = n - 1; j >= 0; --j) {
    const int k = --cell_start_[agent_cells_[j]];
    sorted_ids_[k] = j;
    sorted_x_[k] = agents_[j].position.x();
    sorted_y_[k] = agents_[j].position.y();
  }
  cell_start_[num_cells] = n;
  grid_built_ = true;
}

void OrcaSimulator::find_agent_neighbors(int i) {
  num_agent_neighbors_ = 0;
  const OrcaAgent& agent = agents_[i];
  current_capacity_ = std::min(agent.max_neighbors, max_agent_neighbors_);
  if (current_capacity_ <= 0) return;
  if (tree_built_) {
    query_agent_tree(i, 0, agents_[i].neighbor_dist * agents_[i].neighbor_dist);
  } else if (grid_built_) {
    find_agent_neighbors_grid(i);
  } else {
    find_agent_neighbors_brute(i);
  }
}

void OrcaSimulator::find_agent_neighbors_brute(int i) {
  const Vec2& position = agents_[i].position;
  const double range_sq = agents_[i].neighbor_dist * agents_[i].neighbor_dist;
  const int n = static_cast<int>(agents_.size());
  // Ids arrive in increasing order, so arrival order is id order for ties.
  for (int j = 0; j < n; ++j) {
    if (j == i) continue;
    insert_agent_neighbor<false>(j, (position - agents_[j].position).squaredNorm(), range_sq);
  }
}

void OrcaSimulator::find_agent_neighbors_grid(int i) {
  const double px = agents_[i].position.x(), py = agents_[i].position.y();
  const double range = agents_[i].neighbor_dist;
  const double range_sq = range * range;
  const double reach = range * (1.0 + 1e-9) + grid_margin_;

  auto index = [](double f, int size) {
    if (!(f > 0.0)) return 0;
    if (f >= size - 1) return size - 1;
    return static_cast<int>(f);
  };
  const int x0 = index((px - reach - grid_min_x_) * grid_inv_cell_, grid_nx_);
  const int x1 = index((px + reach - grid_min_x_) * grid_inv_cell_, grid_nx_);
  const int y0 = index((py - reach - grid_min_y_) * grid_inv_cell_, grid_ny_);
  const int y1 = index((py + reach - grid_min_y_) * grid_inv_cell_, grid_ny_);

  // A candidate can enter only if its distance is <= limit: range_sq while the list has
  // room, then the distance of the farthest neighbour kept (equal ones may win on id).
  double limit = range_sq;
  const Neighbor* buffer = agent_neighbors_.data();
  const double* xs = sorted_x_.data();
  const double* ys = sorted_y_.data();
  const int* ids = sorted_ids_.data();
  for (int cy = y0; cy <= y1; ++cy) {
    // Cells of one row are contiguous in the sorted arrays: scan x0..x1 as one span.
    const double lo_y = grid_min_y_ + cy * grid_cell_ - grid_margin_;
    const double hi_y = lo_y + grid_cell_ + 2.0 * grid_margin_;
    const double gap_y = std::max({0.0, lo_y - py, py - hi_y});
    if (gap_y * gap_y > limit) continue;
    const int row = cy * grid_nx_;
    const int end = cell_start_[row + x1 + 1];
    for (int k = cell_start_[row + x0]; k < end; ++k) {
      const double dx = px - xs[k], dy = py - ys[k];
      const double dist_sq = dx * dx + dy * dy;
      if (dist_sq > limit) continue;
      const int j = ids[k];
      if (j == i) continue;
      insert_agent_neighbor<true>(j, dist_sq, range_sq);
      if (num_agent_neighbors_ == current_capacity_)
        limit = buffer[num_agent_neighbors_ - 1].dist_sq;
    }
  }
}

// ---------------------------------------------------------------------------------------
// ORCA lines and the new velocity.

void OrcaSimulator::compute_lines(int i, double dt) {
  const OrcaAgent& agent = agents_[i];
  const Vec2& position = agent.position;
  const Vec2& velocity = agent.velocity;
  const double radius = agent.radius;

  num_obstacle_neighbors_ = 0;
  if (obstacle_root_ >= 0) {
    const double range = agent.time_horizon_obst * agent.max_speed + radius;
    query_obstacle_tree(obstacle_root_, position, range * range);
  }
  find_agent_neighbors(i);

  num_lines_ = 0;
  OrcaLine* lines = lines_.data();
  auto add_line = [&](const Vec2& point, const Vec2& direction) {
    lines[num_lines_].point = point;
    lines[num_lines_].direction = direction;
    ++num_lines_;
  };

  // Obstacle lines, nearest edge first.
  const double inv_time_horizon_obst = 1.0 / agent.time_horizon_obst;
  const double radius_sq = radius * radius;
  const double infinity = std::numeric_limits<double>::infinity();
  for (int k = 0; k < num_obstacle_neighbors_; ++k) {
    const Vertex* obstacle1 = &vertices_[obstacle_neighbors_[k].index];
    const Vertex* obstacle2 = &vertices_[obstacle1->next];
    const Vec2 relative_position1 = obstacle1->point - position;
    const Vec2 relative_position2 = obstacle2->point - position;

    // Skip the edge if both its cut-off centres are already behind an earlier obstacle line.
    bool already_covered = false;
    for (int j = 0; j < num_lines_; ++j) {
      const OrcaLine& line = lines[j];
      if (cross(inv_time_horizon_obst * relative_position1 - line.point, line.direction) -
                  inv_time_horizon_obst * radius >=
              -kEpsilon &&
          cross(inv_time_horizon_obst * relative_position2 - line.point, line.direction) -
                  inv_time_horizon_obst * radius >=
              -kEpsilon) {
        already_covered = true;
        break;
      }
    }
    if (already_covered) continue;

    // Collisions: the agent already overlaps a vertex or the edge.
    const double dist_sq1 = relative_position1.squaredNorm();
    const double dist_sq2 = relative_position2.squaredNorm();
    const Vec2 obstacle_vector = obstacle2->point - obstacle1->point;
    const double s = (-relative_position1).dot(obstacle_vector) / obstacle_vector.squaredNorm();
    const double dist_sq_line = (-relative_position1 - s * obstacle_vector).squaredNorm();

    if (s < 0.0 && dist_sq1 <= radius_sq) {
      // Left vertex; ignored if non-convex.
      if (obstacle1->convex) {
        add_line(Vec2::Zero(), normalize(Vec2(-relative_position1.y(), relative_position1.x())));
      }
      continue;
    }
    if (s > 1.0 && dist_sq2 <= radius_sq) {
      // Right vertex; ignored if non-convex or if the next edge will take care of it.
      if (obstacle2->convex && cross(relative_position2, obstacle2->unit_dir) >= 0.0) {
        add_line(Vec2::Zero(), normalize(Vec2(-relative_position2.y(), relative_position2.x())));
      }
      continue;
    }
    if (s >= 0.0 && s < 1.0 && dist_sq_line <= radius_sq) {
      add_line(Vec2::Zero(), -obstacle1->unit_dir);  // the edge itself
      continue;
    }

    // No collision: the legs of the velocity obstacle. Seen obliquely, both legs come from
    // one vertex; at a non-convex vertex the leg extends the cut-off line.
    Vec2 left_leg_direction, right_leg_direction;
    if (s < 0.0 && dist_sq_line <= radius_sq) {
      if (!obstacle1->convex) continue;  // left vertex defines the obstacle but is hidden
      obstacle2 = obstacle1;
      const double leg1 = std::sqrt(dist_sq1 - radius_sq);
      left_leg_direction = left_leg(relative_position1, radius, leg1, dist_sq1);
      right_leg_direction = right_leg(relative_position1, radius, leg1, dist_sq1);
    } else if (s > 1.0 && dist_sq_line <= radius_sq) {
      if (!obstacle2->convex) continue;  // right vertex defines the obstacle but is hidden
      obstacle1 = obstacle2;
      const double leg2 = std::sqrt(dist_sq2 - radius_sq);
      left_leg_direction = left_leg(relative_position2, radius, leg2, dist_sq2);
      right_leg_direction = right_leg(relative_position2, radius, leg2, dist_sq2);
    } else {
      if (obstacle1->convex) {
        const double leg1 = std::sqrt(dist_sq1 - radius_sq);
        left_leg_direction = left_leg(relative_position1, radius, leg1, dist_sq1);
      } else {
        left_leg_direction = -obstacle1->unit_dir;
      }
      if (obstacle2->convex) {
        const double leg2 = std::sqrt(dist_sq2 - radius_sq);
        right_leg_direction = right_leg(relative_position2, radius, leg2, dist_sq2);
      } else {
        right_leg_direction = obstacle1->unit_dir;
      }
    }

    // A leg at a convex vertex cannot point into the neighbouring edge: use that edge's
    // direction instead, and mark the leg foreign (projecting on it adds no constraint).
    const Vertex& left_neighbor = vertices_[obstacle1->prev];
    bool left_leg_foreign = false, right_leg_foreign = false;
    if (obstacle1->convex && cross(left_leg_direction, -left_neighbor.unit_dir) >= 0.0) {
      left_leg_direction = -left_neighbor.unit_dir;
      left_leg_foreign = true;
    }
    if (obstacle2->convex && cross(right_leg_direction, obstacle2->unit_dir) <= 0.0) {
      right_leg_direction = obstacle2->unit_dir;
      right_leg_foreign = true;
    }

    // Project the current velocity on the truncated velocity obstacle.
    const Vec2 left_cutoff = inv_time_horizon_obst * (obstacle1->point - position);
    const Vec2 right_cutoff = inv_time_horizon_obst * (obstacle2->point - position);
    const Vec2 cutoff_vector = right_cutoff - left_cutoff;
    const bool single_vertex = obstacle1 == obstacle2;
    const double t =
        single_vertex ? 0.5
                      : (velocity - left_cutoff).dot(cutoff_vector) / cutoff_vector.squaredNorm();
    const double t_left = (velocity - left_cutoff).dot(left_leg_direction);
    const double t_right = (velocity - right_cutoff).dot(right_leg_direction);
    const double cutoff_offset = radius * inv_time_horizon_obst;

    if ((t < 0.0 && t_left < 0.0) || (single_vertex && t_left < 0.0 && t_right < 0.0)) {
      const Vec2 unit_w = normalize(velocity - left_cutoff);  // left cut-off circle
      add_line(left_cutoff + cutoff_offset * unit_w, Vec2(unit_w.y(), -unit_w.x()));
      continue;
    }
    if (t > 1.0 && t_right < 0.0) {
      const Vec2 unit_w = normalize(velocity - right_cutoff);  // right cut-off circle
      add_line(right_cutoff + cutoff_offset * unit_w, Vec2(unit_w.y(), -unit_w.x()));
      continue;
    }

    // Otherwise the nearest of the cut-off line, the left leg and the right leg.
    const double dist_sq_cutoff =
        (t < 0.0 || t > 1.0 || single_vertex)
            ? infinity
            : (velocity - (left_cutoff + t * cutoff_vector)).squaredNorm();
    const double dist_sq_left =
        t_left < 0.0 ? infinity
                     : (velocity - (left_cutoff + t_left * left_leg_direction)).squaredNorm();
    const double dist_sq_right =
        t_right < 0.0 ? infinity
                      : (velocity - (right_cutoff + t_right * right_leg_direction)).squaredNorm();

    if (dist_sq_cutoff <= dist_sq_left && dist_sq_cutoff <= dist_sq_right) {
      const Vec2 direction = -obstacle1->unit_dir;
      add_line(left_cutoff + cutoff_offset * Vec2(-direction.y(), direction.x()), direction);
    } else if (dist_sq_left <= dist_sq_right) {
      if (left_leg_foreign) continue;
      const Vec2 direction = left_leg_direction;
      add_line(left_cutoff + cutoff_offset * Vec2(-direction.y(), direction.x()), direction);
    } else {
      if (right_leg_foreign) continue;
      const Vec2 direction = -right_leg_direction;
      add_line(right_cutoff + cutoff_offset * Vec2(-direction.y(), direction.x()), direction);
    }
  }
  num_obstacle_lines_ = num_lines_;

  // Agent lines: each agent takes half of the responsibility for avoiding the other.
  const double inv_time_horizon = 1.0 / agent.time_horizon;
  for (int k = 0; k < num_agent_neighbors_; ++k) {
    const int j = agent_neighbors_[k].index;
    const OrcaAgent& other = agents_[j];
    const Vec2 relative_position = other.position - position;
    const Vec2 relative_velocity = velocity - other.velocity;
    const double dist_sq = relative_position.squaredNorm();
    const double combined_radius = radius + other.radius;
    const double combined_radius_sq = combined_radius * combined_radius;

    Vec2 direction, u;
    if (dist_sq > combined_radius_sq) {
      // No collision. w: from the cut-off centre to the relative velocity.
      const Vec2 w = relative_velocity - inv_time_horizon * relative_position;
      const double w_length_sq = w.squaredNorm();
      const double dot_product1 = w.dot(relative_position);
      if (dot_product1 < 0.0 && dot_product1 * dot_product1 > combined_radius_sq * w_length_sq) {
        // Project on the cut-off circle.
        const double w_length = std::sqrt(w_length_sq);
        const Vec2 unit_w = divide(w, w_length);
        direction = Vec2(unit_w.y(), -unit_w.x());
        u = (combined_radius * inv_time_horizon - w_length) * unit_w;
      } else {
        // Project on the nearer leg.
        const double leg = std::sqrt(dist_sq - combined_radius_sq);
        if (cross(relative_position, w) > 0.0) {
          direction = left_leg(relative_position, combined_radius, leg, dist_sq);
        } else {
          direction = -right_leg(relative_position, combined_radius, leg, dist_sq);
        }
        u = relative_velocity.dot(direction) * direction - relative_velocity;
      }
    } else {
      // Collision: project on the cut-off circle of one time step.
      const double inv_time_step = 1.0 / dt;
      const Vec2 w = relative_velocity - inv_time_step * relative_position;
      const double w_length = std::sqrt(w.squaredNorm());
      // Exactly coincident agents with equal velocities: RVO2 divides by zero here; push
      // them apart along x instead, in opposite directions.
      const Vec2 unit_w = w_length > 0.0 ? divide(w, w_length) : Vec2(i < j ? -1.0 : 1.0, 0.0);
      direction = Vec2(unit_w.y(), -unit_w.x());
      u = (combined_radius * inv_time_step - w_length) * unit_w;
    }
    add_line(velocity + 0.5 * u, direction);
  }
}

void OrcaSimulator::compute_new_velocities(double dt) {
  if (!prepared_) prepare();
  build_neighbor_search();

  const int n = static_cast<int>(agents_.size());
  for (int i = 0; i < n; ++i) {
    compute_lines(i, dt);
    const OrcaAgent& agent = agents_[i];
    Vec2 result;
    const int fail = linear_program2(lines_.data(), num_lines_, agent.max_speed,
                                     agent.pref_velocity, false, result);
    if (fail < num_lines_) {
      linear_program3(lines_.data(), num_lines_, num_obstacle_lines_, fail, agent.max_speed, result,
                      projected_lines_.data());
    }
    new_velocities_[i] = result;
  }
}

void OrcaSimulator::apply(double dt) {
  const std::size_t n = agents_.size();
  for (std::size_t i = 0; i < n; ++i) {
    agents_[i].velocity = new_velocities_[i];
    agents_[i].position += agents_[i].velocity * dt;
  }
}

void OrcaSimulator::step(double dt) {
  compute_new_velocities(dt);
  apply(dt);
}

std::vector<std::size_t> OrcaSimulator::agent_neighbor_ids(std::size_t id) {
  if (!prepared_) prepare();
  build_neighbor_search();
  find_agent_neighbors(static_cast<int>(id));
  std::vector<std::size_t> ids;
  for (int k = 0; k < num_agent_neighbors_; ++k) ids.push_back(agent_neighbors_[k].index);
  return ids;
}

std::vector<OrcaLine> OrcaSimulator::orca_lines(std::size_t id, double dt) {
  if (!prepared_) prepare();
  build_neighbor_search();
  compute_lines(static_cast<int>(id), dt);
  return std::vector<OrcaLine>(lines_.begin(), lines_.begin() + num_lines_);
}

}  // namespace uavarena
