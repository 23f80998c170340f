// Shortest-path router among static 2-D obstacles: the obstacles are grown by the UAV's
// radius plus a safety gap into convex polygons, and a path is the shortest polyline from the
// start to the goal through the visibility graph of their corners (Dijkstra). The
// corner-to-corner graph is built once per obstacle set; a query tests only its own segments.
#pragma once

#include <utility>
#include <vector>

#include "arena/geometry.h"
#include "arena/scenario_config.h"

namespace uavarena {

// Not thread-safe: queries reuse mutable scratch buffers (no allocation after the first
// query), so each policy owns its own Router.
class Router {
 public:
  struct Path {
    double length = 0.0;    // metres along the path (the straight line when !reachable)
    Vec2 first_waypoint;    // where to head now: `to` itself when direct
    bool direct = true;     // the path is the straight segment (free, or the fallback)
    bool reachable = true;  // false: `to` is inside a grown obstacle or cut off; straight line
  };

  // Replaces the obstacles, grown by `margin_m` (the UAV's radius plus a safety gap): polygons
  // (convex; any orientation, their convex hull is used) by offsetting their edges outward,
  // with corners sharper than 90 degrees cut by extra vertices; circles by circumscribed
  // regular 12-gons of radius `radius_m + margin_m`. Each grown obstacle contains the true
  // Minkowski sum with the disc. Precomputes corner visibility and distances.
  void set_obstacles(const std::vector<Polygon>& polygons, const std::vector<Circle>& circles,
                     double margin_m);

  // Shortest collision-free path from `from` to `to`. A segment may touch a grown obstacle
  // (graze a corner, run along an edge) but not cross its interior. When `from` is inside
  // grown obstacles (the UAV got close to a wall), the segments leaving `from` may cross
  // those, as long as they never get deeper in (so the path heads out by the near side
  // rather than across the obstacle).
  Path path(const Vec2& from, const Vec2& to) const;

  // As path(), and writes the whole polyline [from, corners..., to] (for tests and drawing).
  Path polyline(const Vec2& from, const Vec2& to, std::vector<Vec2>* points) const;

  // path(from, t) for every target t, with one Dijkstra run shared by all; out->size() ends
  // equal to targets.size().
  void lengths_from(const Vec2& from, const std::vector<Vec2>& targets,
                    std::vector<Path>* out) const;

  // The grown obstacles (convex, counterclockwise), for drawing and tests.
  std::vector<std::vector<Vec2>> grown_obstacles() const;

  // True when `p` is strictly inside a grown obstacle (deeper than the touching tolerance).
  bool inside_obstacle(const Vec2& p) const;

 private:
  struct Obstacle {
    int first = 0, count = 0;  // its vertices in verts_/normals_/offsets_
    Vec2 center;               // bounding circle, to skip far obstacles cheaply
    double radius_sq = 0.0;
  };
  struct Node {
    Vec2 pos;
    int obstacle;
    Vec2 to_prev, to_next;  // unit vectors toward the neighbouring corners, for tangency
  };
  struct Graph {
    std::vector<int> begin;  // node i's edges are edges[begin[i]] .. edges[begin[i + 1] - 1]
    std::vector<std::pair<int, double>> edges;  // (other node, length)
  };

  void add_obstacle(const std::vector<Vec2>& ccw);
  bool contains(int obstacle, const Vec2& p) const;
  // Distance from `p` to the obstacle's nearest edge line: > 0 inside, <= 0 outside.
  double depth(int obstacle, const Vec2& p) const;
  // Fills depth_ for a start point.
  void measure_start(const Vec2& from) const;
  // True when segment [a, b] crosses the interior of a grown obstacle. With `depth_at_a`
  // (depth_ of a), an obstacle containing a blocks the segment only if it goes deeper.
  bool blocked(const Vec2& a, const Vec2& b, const double* depth_at_a) const;
  bool heads_out(int obstacle, const Vec2& a, const Vec2& b, double depth) const;
  bool crosses(int obstacle, const Vec2& a, const Vec2& b) const;
  // True when the line from `p` through node `n` supports n's obstacle at n: a shortest path
  // (from outside the obstacles) turns at a corner only along such lines, so the others need
  // no visibility test.
  bool tangent(const Vec2& p, int n) const;
  // Dijkstra from `from` into dist_/pred_/first_.
  void search(const Vec2& from) const;
  // With the search done, the best path to `to` (the node it leaves from in *via, -1: direct).
  Path finish(const Vec2& from, const Vec2& to, int* via) const;

  std::vector<Obstacle> obstacles_;
  std::vector<Vec2> verts_, normals_;  // per obstacle edge i: vertex i -> i+1, outward normal
  std::vector<double> offsets_;        // normal . vertex: the edge's line
  std::vector<Node> nodes_;            // corners not inside another obstacle
  Graph tight_;                        // along supporting lines at both ends
  Graph full_;                         // all corner pairs in sight, for starts inside an obstacle

  // Scratch for the queries.
  mutable std::vector<double> dist_;
  mutable std::vector<int> pred_;   // previous node on the shortest path, -1: from the start
  mutable std::vector<int> first_;  // first node after the start
  mutable std::vector<char> done_;
  mutable std::vector<double> depth_;  // of the start in each obstacle
  mutable bool start_inside_ = false;
  mutable std::vector<std::pair<double, int>> candidates_;
};

}  // namespace uavarena
