// World's layout at reset: where the collectors start and land, the devices, and the random
// buildings (obstacles.random_buildings), each from its own random stream.
#include <algorithm>
#include <cmath>

#include "arena/collision.h"
#include "arena/kmeans.h"
#include "arena/world.h"

namespace uavarena {

Vec2 World::uniform_in_square(Rng& rng, double lo, double size) {
  return {lo + rng.uniform() * size, lo + rng.uniform() * size};
}

void World::place_layout(Rng& rng) {
  const ScenarioConfig& c = scenario_->config;
  const double margin = c.collector.radius_m;
  // Collectors: distinct starts in the departure square, goals in the landing square.
  for (int i = 0; i < collector_count(); ++i) {
    UavState& u = collectors_[i];
    u = UavState();
    for (int attempt = 0; attempt < 1000; ++attempt) {
      u.position = uniform_in_square(rng, margin, c.departure_size_m - 2 * margin);
      bool clear = true;
      for (int j = 0; j < i; ++j)
        clear = clear && (u.position - collectors_[j].position).norm() > 4 * c.collector.radius_m;
      if (clear) break;
    }
    u.goal =
        uniform_in_square(rng, c.size_m - c.landing_size_m + margin, c.landing_size_m - 2 * margin);
    u.heading = u.frame_angle();
  }
  // Devices: uniform in the area, outside obstacles and no-fly zones.
  for (Device& d : devices_) {
    for (int attempt = 0; attempt < 1000; ++attempt) {
      d.position = uniform_in_square(rng, c.iot_edge_margin_m, c.size_m - 2 * c.iot_edge_margin_m);
      bool free = true;
      for (const Polygon& p : polygons_) free = free && !point_in_convex_polygon(p, d.position);
      for (const Circle& z : scenario_->circles)
        free = free && (d.position - z.center).norm() > z.radius_m;
      if (free) break;
    }
    d.initial_bits = d.remaining_bits = rng.uniform(c.iot_min_data_bits, c.iot_max_data_bits);
    d.group = 0;
    d.associated = false;
  }
}

void World::place_buildings(Rng& rng) {
  const ScenarioConfig& c = scenario_->config;
  const double L = c.size_m, gap = c.building_spacing_m;
  auto bounding_circle = [](const Polygon& p) {
    Vec2 centre = Vec2::Zero();
    for (const Vec2& v : p.vertices) centre += v;
    centre /= static_cast<double>(p.vertices.size());
    double r = 0;
    for (const Vec2& v : p.vertices) r = std::max(r, (v - centre).norm());
    return Circle{centre, r};
  };
  // Distance from p to the axis-aligned square [lo, lo + side]^2.
  auto to_square = [](const Vec2& p, double lo, double side) {
    const double dx = std::max({lo - p.x(), 0.0, p.x() - lo - side});
    const double dy = std::max({lo - p.y(), 0.0, p.y() - lo - side});
    return std::hypot(dx, dy);
  };
  for (int b = 0; b < c.random_buildings; ++b) {
    for (int attempt = 0; attempt < 200; ++attempt) {
      const double w = rng.uniform(c.building_min_m, c.building_max_m);
      const double h = rng.uniform(c.building_min_m, c.building_max_m);
      const double angle = rng.uniform(0.0, 0.5 * M_PI);
      const double r = 0.5 * std::hypot(w, h);
      const Vec2 centre(rng.uniform(r, L - r), rng.uniform(r, L - r));
      bool clear = to_square(centre, 0.0, c.departure_size_m) > r + gap &&
                   to_square(centre, L - c.landing_size_m, c.landing_size_m) > r + gap;
      for (size_t k = 0; clear && k < polygons_.size(); ++k) {
        const Circle o = bounding_circle(polygons_[k]);
        clear = (o.center - centre).norm() > o.radius_m + r + gap;
      }
      for (const Circle& z : scenario_->circles)
        clear = clear && (z.center - centre).norm() > z.radius_m + r + gap;
      if (!clear) continue;
      Polygon rect;
      const Vec2 corners[4] = {{-0.5 * w, -0.5 * h},
                               {0.5 * w, -0.5 * h},
                               {0.5 * w, 0.5 * h},
                               {-0.5 * w, 0.5 * h}};  // counterclockwise
      for (const Vec2& v : corners) rect.vertices.push_back(centre + rotate(v, angle));
      for (const Device& d : devices_)
        clear = clear && !swept_hits_polygon(rect, d.position, d.position, gap);
      if (!clear) continue;
      polygons_.push_back(std::move(rect));
      break;
    }
  }
}

}  // namespace uavarena
