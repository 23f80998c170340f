#include "players/route.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace uavarena {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();
// Obstacles are shrunk by this much (metres) in every test, so that a segment touching a
// grown obstacle, through its corner or along its edge, is free: paths run exactly there.
constexpr double kTouch = 1e-6;
constexpr int kCircleSides = 12;

Vec2 direction(double angle) {
  return {std::cos(angle), std::sin(angle)};
}

// Counterclockwise convex hull without repeated or collinear points (Andrew's monotone chain),
// so that any polygon the config gives, of either orientation, is a proper convex polygon.
std::vector<Vec2> convex_hull(std::vector<Vec2> p) {
  std::sort(p.begin(), p.end(), [](const Vec2& a, const Vec2& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  const int n = static_cast<int>(p.size());
  if (n < 3) {
    if (n == 2 && (p[1] - p[0]).squaredNorm() < 1e-18) p.pop_back();
    return p;
  }
  std::vector<Vec2> h(2 * n);
  int k = 0;
  for (int i = 0; i < n; ++i) {  // lower hull
    while (k >= 2 && cross(h[k - 1] - h[k - 2], p[i] - h[k - 2]) <= 0) --k;
    h[k++] = p[i];
  }
  for (int i = n - 2, lower = k + 1; i >= 0; --i) {  // upper hull
    while (k >= lower && cross(h[k - 1] - h[k - 2], p[i] - h[k - 2]) <= 0) --k;
    h[k++] = p[i];
  }
  h.resize(k - 1);  // the last point repeats the first
  return h;
}

// Edges of the hull moved out by `m`. At a corner the outward normal turns by theta; the arc
// of the Minkowski sum there is replaced by k tangent segments (k = 1: the plain mitre, for
// corners up to 90 degrees), whose intersections lie at m / cos(theta / 2k) from the corner.
std::vector<Vec2> grow(const std::vector<Vec2>& hull, double m) {
  const int n = static_cast<int>(hull.size());
  std::vector<Vec2> out;
  if (n == 1) {  // a point: a disc of radius m
    for (int j = 0; j < kCircleSides; ++j)
      out.push_back(hull[0] +
                    m / std::cos(kPi / kCircleSides) * direction(2 * kPi * j / kCircleSides));
  }
  for (int i = 0; i < n && n >= 2; ++i) {
    const Vec2& v = hull[i];
    const Vec2 e_in = v - hull[(i + n - 1) % n], e_out = hull[(i + 1) % n] - v;
    const Vec2 n_in = Vec2(e_in.y(), -e_in.x()).normalized();
    const Vec2 n_out = Vec2(e_out.y(), -e_out.x()).normalized();
    double theta = std::atan2(cross(n_in, n_out), n_in.dot(n_out));
    theta = std::fabs(theta);  // a 2-point hull turns by pi, whose sign is noise
    const int k = std::max(1, static_cast<int>(std::ceil(theta / (kPi / 2) - 1e-9)));
    const double step = theta / k, r = m / std::cos(step / 2);
    const double a_in = std::atan2(n_in.y(), n_in.x());
    for (int j = 0; j < k; ++j) out.push_back(v + r * direction(a_in + (j + 0.5) * step));
  }
  // m = 0 makes the points of one corner coincide.
  std::vector<Vec2> unique;
  for (const Vec2& p : out)
    if (unique.empty() || (p - unique.back()).squaredNorm() > 1e-18) unique.push_back(p);
  while (unique.size() > 1 && (unique.front() - unique.back()).squaredNorm() <= 1e-18)
    unique.pop_back();
  return unique;
}

}  // namespace

void Router::add_obstacle(const std::vector<Vec2>& ccw) {
  if (ccw.size() < 3) return;  // no interior, blocks nothing
  Obstacle o;
  o.first = static_cast<int>(verts_.size());
  o.count = static_cast<int>(ccw.size());
  o.center = Vec2::Zero();
  for (const Vec2& v : ccw) o.center += v;
  o.center /= o.count;
  double r_sq = 0.0;
  for (int i = 0; i < o.count; ++i) {
    const Vec2& a = ccw[i];
    const Vec2 e = ccw[(i + 1) % o.count] - a;
    const Vec2 normal = Vec2(e.y(), -e.x()).normalized();
    verts_.push_back(a);
    normals_.push_back(normal);
    offsets_.push_back(normal.dot(a));
    r_sq = std::max(r_sq, (a - o.center).squaredNorm());
  }
  o.radius_sq = square(std::sqrt(r_sq) + 1e-6);
  obstacles_.push_back(o);
}

void Router::set_obstacles(const std::vector<Polygon>& polygons, const std::vector<Circle>& circles,
                           double margin_m) {
  obstacles_.clear();
  verts_.clear();
  normals_.clear();
  offsets_.clear();
  nodes_.clear();
  tight_ = Graph();
  full_ = Graph();
  const double m = std::max(0.0, margin_m);
  for (const Polygon& p : polygons) {
    if (p.vertices.empty()) continue;
    add_obstacle(grow(convex_hull(p.vertices), m));
  }
  for (const Circle& c : circles) {
    const double r = c.radius_m + m;
    if (!(r > 0)) continue;
    // Circumscribed: its edges touch the grown circle, so the polygon contains it.
    std::vector<Vec2> gon;
    for (int j = 0; j < kCircleSides; ++j)
      gon.push_back(c.center +
                    r / std::cos(kPi / kCircleSides) * direction(2 * kPi * j / kCircleSides));
    add_obstacle(gon);
  }

  // Corners inside another obstacle are no way round anything.
  const int m_count = static_cast<int>(obstacles_.size());
  for (int k = 0; k < m_count; ++k) {
    const Obstacle& o = obstacles_[k];
    for (int i = 0; i < o.count; ++i) {
      const Vec2& v = verts_[o.first + i];
      bool covered = false;
      for (int other = 0; other < m_count && !covered; ++other)
        covered = other != k && contains(other, v);
      if (covered) continue;
      const Vec2& prev = verts_[o.first + (i + o.count - 1) % o.count];
      const Vec2& next = verts_[o.first + (i + 1) % o.count];
      nodes_.push_back({v, k, (prev - v).normalized(), (next - v).normalized()});
    }
  }

  // Corner-to-corner edges: all that cross no obstacle, and those of them along supporting
  // lines at both ends (the only ones shortest paths use, unless they start inside).
  const int n = static_cast<int>(nodes_.size());
  std::vector<std::vector<std::pair<int, double>>> tight(n), full(n);
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      const Vec2 &a = nodes_[i].pos, &b = nodes_[j].pos;
      if (blocked(a, b, nullptr)) continue;
      const double d = (b - a).norm();
      full[i].emplace_back(j, d);
      full[j].emplace_back(i, d);
      if (!tangent(b, i) || !tangent(a, j)) continue;
      tight[i].emplace_back(j, d);
      tight[j].emplace_back(i, d);
    }
  for (auto [graph, lists] : {std::pair(&tight_, &tight), std::pair(&full_, &full)}) {
    graph->begin.push_back(0);
    for (const auto& list : *lists) {
      graph->edges.insert(graph->edges.end(), list.begin(), list.end());
      graph->begin.push_back(static_cast<int>(graph->edges.size()));
    }
  }

  dist_.assign(n, kInf);
  pred_.assign(n, -1);
  first_.assign(n, -1);
  done_.assign(n, 0);
  depth_.assign(m_count, -kInf);
  candidates_.clear();
  candidates_.reserve(n);
}

bool Router::contains(int obstacle, const Vec2& p) const {
  return depth(obstacle, p) > kTouch;
}

double Router::depth(int obstacle, const Vec2& p) const {
  const Obstacle& o = obstacles_[obstacle];
  double d = kInf;
  for (int i = o.first; i < o.first + o.count; ++i)
    d = std::min(d, offsets_[i] - normals_[i].dot(p));
  return d;
}

void Router::measure_start(const Vec2& from) const {
  start_inside_ = false;
  for (int k = 0; k < static_cast<int>(obstacles_.size()); ++k) {
    depth_[k] = depth(k, from);
    start_inside_ = start_inside_ || depth_[k] > kTouch;
  }
}

bool Router::inside_obstacle(const Vec2& p) const {
  for (int k = 0; k < static_cast<int>(obstacles_.size()); ++k)
    if (contains(k, p)) return true;
  return false;
}

// Clips the segment a + t (b - a), t in [0, 1], to the obstacle shrunk by kTouch
// (Cyrus-Beck); it crosses the interior when something is left.
bool Router::crosses(int obstacle, const Vec2& a, const Vec2& b) const {
  const Obstacle& o = obstacles_[obstacle];
  const Vec2 d = b - a;
  double t0 = 0.0, t1 = 1.0;
  for (int i = o.first; i < o.first + o.count; ++i) {
    const double num = offsets_[i] - kTouch - normals_[i].dot(a);
    const double den = normals_[i].dot(d);
    if (den > 0) {
      t1 = std::min(t1, num / den);
    } else if (den < 0) {
      t0 = std::max(t0, num / den);
    } else if (num <= 0) {
      return false;  // parallel to the edge and outside it
    }
    if (t0 >= t1) return false;
  }
  return true;
}

bool Router::heads_out(int obstacle, const Vec2& a, const Vec2& b, double depth) const {
  // The depth along the segment is concave (a minimum of linear functions), so it never
  // exceeds `depth` iff it does not grow at a: along some wall nearest to a, d moves outward.
  const Obstacle& o = obstacles_[obstacle];
  const Vec2 d = b - a;
  for (int i = o.first; i < o.first + o.count; ++i)
    if (offsets_[i] - normals_[i].dot(a) <= depth + 1e-9 && normals_[i].dot(d) >= 0) return true;
  return false;
}

bool Router::blocked(const Vec2& a, const Vec2& b, const double* depth_at_a) const {
  for (int k = 0; k < static_cast<int>(obstacles_.size()); ++k) {
    if (depth_at_a && depth_at_a[k] > kTouch) {
      if (!heads_out(k, a, b, depth_at_a[k])) return true;
      continue;
    }
    const Obstacle& o = obstacles_[k];
    if (distance_sq_point_segment(a, b, o.center) >= o.radius_sq) continue;
    if (crosses(k, a, b)) return true;
  }
  return false;
}

bool Router::tangent(const Vec2& p, int n) const {
  const Node& node = nodes_[n];
  const Vec2 d = node.pos - p;
  const double c1 = cross(d, node.to_prev), c2 = cross(d, node.to_next);
  const double tol = 1e-9 * (std::fabs(d.x()) + std::fabs(d.y()));
  return !((c1 > tol && c2 < -tol) || (c1 < -tol && c2 > tol));
}

void Router::search(const Vec2& from) const {
  const int n = static_cast<int>(nodes_.size());
  std::fill(dist_.begin(), dist_.end(), kInf);
  std::fill(pred_.begin(), pred_.end(), -1);
  std::fill(first_.begin(), first_.end(), -1);
  std::fill(done_.begin(), done_.end(), 0);
  for (int i = 0; i < n; ++i) {
    const Node& node = nodes_[i];
    if (!start_inside_ && !tangent(from, i)) continue;
    if (blocked(from, node.pos, depth_.data())) continue;
    dist_[i] = (node.pos - from).norm();
    first_[i] = i;
  }
  // A path whose first leg is held to heading out (see path()) may turn at a corner where it
  // is not tangent, so from inside no edge is left out.
  const Graph& graph = start_inside_ ? full_ : tight_;
  // Dense graph of a few dozen nodes: a linear scan for the minimum beats a heap.
  for (;;) {
    int u = -1;
    for (int i = 0; i < n; ++i)
      if (!done_[i] && dist_[i] < kInf && (u < 0 || dist_[i] < dist_[u])) u = i;
    if (u < 0) break;
    done_[u] = 1;
    for (int e = graph.begin[u]; e < graph.begin[u + 1]; ++e) {
      const auto [v, w] = graph.edges[e];
      if (dist_[u] + w < dist_[v]) {
        dist_[v] = dist_[u] + w;
        pred_[v] = u;
        first_[v] = first_[u];
      }
    }
  }
}

Router::Path Router::finish(const Vec2& from, const Vec2& to, int* via) const {
  *via = -1;
  candidates_.clear();
  for (int i = 0; i < static_cast<int>(nodes_.size()); ++i)
    if (dist_[i] < kInf && (start_inside_ || tangent(to, i)))
      candidates_.emplace_back(dist_[i] + (to - nodes_[i].pos).norm(), i);
  // Shortest first: the first one that sees `to` is the answer, most need no test.
  std::sort(candidates_.begin(), candidates_.end());
  for (const auto& [length, i] : candidates_) {
    if (blocked(nodes_[i].pos, to, nullptr)) continue;
    *via = i;
    return {length, nodes_[first_[i]].pos, false, true};
  }
  return {(to - from).norm(), to, true, false};
}

Router::Path Router::path(const Vec2& from, const Vec2& to) const {
  return polyline(from, to, nullptr);
}

Router::Path Router::polyline(const Vec2& from, const Vec2& to, std::vector<Vec2>* points) const {
  measure_start(from);
  Path p{(to - from).norm(), to, true, true};
  int via = -1;
  if (inside_obstacle(to)) {
    p.reachable = false;
  } else if (blocked(from, to, depth_.data())) {
    search(from);
    p = finish(from, to, &via);
  }
  if (points) {
    points->clear();
    for (int i = via; i >= 0; i = pred_[i]) points->push_back(nodes_[i].pos);
    points->push_back(from);
    std::reverse(points->begin(), points->end());
    points->push_back(to);
  }
  return p;
}

void Router::lengths_from(const Vec2& from, const std::vector<Vec2>& targets,
                          std::vector<Path>* out) const {
  measure_start(from);
  out->resize(targets.size());
  bool searched = false;  // most targets are in sight: search only when one is not
  for (size_t t = 0; t < targets.size(); ++t) {
    const Vec2& to = targets[t];
    Path& p = (*out)[t];
    p = {(to - from).norm(), to, true, true};
    if (inside_obstacle(to)) {
      p.reachable = false;
    } else if (blocked(from, to, depth_.data())) {
      if (!searched) search(from);
      searched = true;
      int via;
      p = finish(from, to, &via);
    }
  }
}

std::vector<std::vector<Vec2>> Router::grown_obstacles() const {
  std::vector<std::vector<Vec2>> out;
  for (const Obstacle& o : obstacles_)
    out.emplace_back(verts_.begin() + o.first, verts_.begin() + o.first + o.count);
  return out;
}

}  // namespace uavarena
