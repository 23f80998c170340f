#include "arena/orca.h"
#include "arena/orca_math.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace uavarena {
namespace {

using namespace orca_detail;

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
