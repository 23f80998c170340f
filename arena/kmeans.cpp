#include "arena/kmeans.h"

#include <limits>

namespace uavarena {
namespace {

int nearest_center(const Vec2& p, const std::vector<Vec2>& centers, double* dist_sq = nullptr) {
  int best = 0;
  double best_d = std::numeric_limits<double>::infinity();
  for (size_t c = 0; c < centers.size(); ++c) {
    double d = (p - centers[c]).squaredNorm();
    if (d < best_d) {
      best_d = d;
      best = static_cast<int>(c);
    }
  }
  if (dist_sq) *dist_sq = best_d;
  return best;
}

}  // namespace

KMeansResult kmeans(const std::vector<Vec2>& points, int k, Rng& rng, int max_iterations) {
  KMeansResult result;
  const int n = static_cast<int>(points.size());
  result.assignment.assign(n, 0);
  if (n == 0 || k <= 1) {
    result.centers.assign(1, Vec2::Zero());
    for (const Vec2& p : points) result.centers[0] += p / n;
    return result;
  }
  // k-means++: first centre uniform, then each with probability proportional to D^2.
  result.centers.push_back(points[rng.index(n)]);
  std::vector<double> d2(n);
  while (static_cast<int>(result.centers.size()) < k) {
    double total = 0;
    for (int i = 0; i < n; ++i) {
      nearest_center(points[i], result.centers, &d2[i]);
      total += d2[i];
    }
    int pick = 0;
    if (total > 0) {
      double r = rng.uniform() * total;
      for (pick = 0; pick < n - 1 && r >= d2[pick]; ++pick) r -= d2[pick];
    } else {
      pick = rng.index(n);  // all points coincide with centres
    }
    result.centers.push_back(points[pick]);
  }
  std::vector<int> counts(k);
  for (int it = 0; it < max_iterations; ++it) {
    bool changed = it == 0;
    for (int i = 0; i < n; ++i) {
      int c = nearest_center(points[i], result.centers);
      if (c != result.assignment[i]) changed = true;
      result.assignment[i] = c;
    }
    // Re-seed empty clusters with the point farthest from its centre.
    std::fill(counts.begin(), counts.end(), 0);
    for (int a : result.assignment) ++counts[a];
    for (int c = 0; c < k; ++c) {
      if (counts[c] > 0 || n < k) continue;
      int far = 0;
      double far_d = -1;
      for (int i = 0; i < n; ++i) {
        if (counts[result.assignment[i]] <= 1) continue;
        double d = (points[i] - result.centers[result.assignment[i]]).squaredNorm();
        if (d > far_d) {
          far_d = d;
          far = i;
        }
      }
      if (far_d < 0) continue;
      --counts[result.assignment[far]];
      result.assignment[far] = c;
      counts[c] = 1;
      changed = true;
    }
    std::vector<Vec2> sums(k, Vec2::Zero());
    for (int i = 0; i < n; ++i) sums[result.assignment[i]] += points[i];
    for (int c = 0; c < k; ++c)
      if (counts[c] > 0) result.centers[c] = sums[c] / counts[c];
    result.iterations = it + 1;
    if (!changed) break;
  }
  return result;
}

}  // namespace uavarena
