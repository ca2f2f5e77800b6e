// Micro-benchmarks of the CPU building blocks: BVH build (cgh/bvh.h) and traversal with the
// watertight test (cgh/ray_triangle.h). Single-threaded.
//
//   holocast_microbench --benchmark_filter=Bvh
//
// The soup: uniformly placed triangles of edge ~ 2·size in the unit cube at z = -1 (so about
// 10 triangles lie along a ray through 10k of them), and hologram-like rays from the z = 0
// plane into a ±17° cone.
#include <benchmark/benchmark.h>

#include <cmath>
#include <glm/glm.hpp>
#include <random>
#include <vector>

#include "holocast/cgh/bvh.h"
#include "holocast/cgh/propagation.h"

namespace {

using holocast::cgh::Bvh;
using holocast::cgh::BvhHit;

std::vector<glm::dvec3> randomSoup(size_t count, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(-0.5, 0.5);
  const double size = 0.5 / std::cbrt(double(count));
  std::vector<glm::dvec3> soup;
  soup.reserve(3 * count);
  for (size_t t = 0; t < count; ++t) {
    const glm::dvec3 a{unit(rng), unit(rng), unit(rng) - 1.0};
    soup.push_back(a);
    soup.push_back(a + size * glm::dvec3(unit(rng), unit(rng), unit(rng)) * 4.0);
    soup.push_back(a + size * glm::dvec3(unit(rng), unit(rng), unit(rng)) * 4.0);
  }
  return soup;
}

void BM_BvhBuild(benchmark::State& state) {
  const std::vector<glm::dvec3> soup = randomSoup(size_t(state.range(0)), 1);
  for (auto _ : state) {
    Bvh bvh = holocast::cgh::buildBvh(soup);
    benchmark::DoNotOptimize(bvh.nodes.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
  const Bvh bvh = holocast::cgh::buildBvh(soup);
  state.counters["nodes"] = double(bvh.nodes.size());
  state.counters["depth"] = double(bvh.depth);
  state.counters["sah"] = bvh.sahCost;
}
BENCHMARK(BM_BvhBuild)->Arg(10'000)->Arg(100'000)->Unit(benchmark::kMillisecond);

struct Ray {
  glm::dvec3 origin, direction;
};

std::vector<Ray> hologramRays(size_t count, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<Ray> rays(count);
  for (Ray& ray : rays) {
    ray.origin = {0.01 * unit(rng), 0.01 * unit(rng), 0.0};
    const double sx = 0.3 * unit(rng), sy = 0.3 * unit(rng);
    ray.direction = {sx, sy, -std::sqrt(1.0 - sx * sx - sy * sy)};
  }
  return rays;
}

void BM_BvhTraversal(benchmark::State& state) {
  const std::vector<glm::dvec3> soup = randomSoup(size_t(state.range(0)), 2);
  const Bvh bvh = holocast::cgh::buildBvh(soup);
  const std::vector<Ray> rays = hologramRays(1 << 14, 3);
  size_t next = 0, hits = 0;
  for (auto _ : state) {
    const Ray& ray = rays[next++ & (rays.size() - 1)];
    const BvhHit hit = holocast::cgh::traverseBvh(bvh, soup, ray.origin, ray.direction, 1e-9,
                                                      std::numeric_limits<double>::infinity());
    hits += hit.triangle != UINT32_MAX;
    benchmark::DoNotOptimize(hit);
  }
  state.counters["rays/s"] =
      benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["hit%"] = 100.0 * double(hits) / double(state.iterations());
}
BENCHMARK(BM_BvhTraversal)->Arg(10'000);

// The same rays by brute force: what the BVH saves.
void BM_BruteForce(benchmark::State& state) {
  const std::vector<glm::dvec3> soup = randomSoup(size_t(state.range(0)), 2);
  const std::vector<Ray> rays = hologramRays(1 << 14, 3);
  size_t next = 0;
  for (auto _ : state) {
    const Ray& ray = rays[next++ & (rays.size() - 1)];
    const BvhHit hit = holocast::cgh::intersectBruteForce(
        soup, ray.origin, ray.direction, 1e-9, std::numeric_limits<double>::infinity());
    benchmark::DoNotOptimize(hit);
  }
  state.counters["rays/s"] =
      benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_BruteForce)->Arg(10'000);

}  // namespace

// The CPU angular-spectrum propagation (cgh/propagation.h) of a 512×512 field (padded to
// 1024×1024) over 20 mm: what `holocast reconstruct` does per depth on the CPU path.
void BM_Propagate512(benchmark::State& state) {
  holocast::cgh::ComplexField field;
  field.width = field.height = 512;
  field.pitch = 8e-6;
  field.wavelength = 635e-9;
  field.values.assign(512 * 512, {0.0, 0.0});
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (auto& v : field.values) v = {unit(rng), unit(rng)};
  for (auto _ : state) {
    auto out = holocast::cgh::propagate(field, 20e-3);
    benchmark::DoNotOptimize(out.values.data());
  }
  state.SetItemsProcessed(state.iterations() * 512 * 512);
}
BENCHMARK(BM_Propagate512)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
