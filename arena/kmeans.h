// K-means grouping of IoT devices for the swarm: k-means++ seeding from a seeded Rng, then
// Lloyd iterations until assignments stop changing. An empty cluster is re-seeded with the
// point farthest from its current centre, so every group has at least one device whenever
// there are at least k points.
#pragma once

#include <vector>

#include "arena/geometry.h"
#include "arena/rng.h"

namespace uavarena {

struct KMeansResult {
  std::vector<int> assignment;  // cluster of each point, in 0..k-1
  std::vector<Vec2> centers;
  int iterations = 0;
};

KMeansResult kmeans(const std::vector<Vec2>& points, int k, Rng& rng, int max_iterations = 100);

}  // namespace uavarena
