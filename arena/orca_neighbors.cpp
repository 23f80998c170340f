// OrcaSimulator's neighbour search (orca.h): RVO2's obstacle BSP tree, its agent k-d tree,
// and the uniform grid and brute force this project adds for large and small crowds.
#include <algorithm>
#include <cmath>
#include <limits>

#include "arena/orca.h"
#include "arena/orca_math.h"

namespace uavarena {

using namespace orca_detail;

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

}  // namespace uavarena
