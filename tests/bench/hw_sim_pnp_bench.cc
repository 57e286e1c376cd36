// The simulated camera's planar PnP (hw/sim/planar_pnp.h, issue 22: it was ~8 % of a trial): one
// SolvePlanarPnp of a 5 cm marker seen by the plant's camera (1280 px, 1.2 rad field of view) at
// 0.5–3 m, tilted up to 0.8 rad, with 0.3 px corner noise; 64 such views, cycled.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "hw/sim/planar_pnp.h"
#include "hw/sim/random_stream.h"
#include "tests/hw/sim/plant_camera.h"

namespace sortie::hw::sim {
namespace {

constexpr double kMarkerSize = 0.05;

std::vector<std::array<Eigen::Vector2d, 4>> NoisyViews(const PinholeIntrinsics& k) {
  RandomStream random(1, "pnp_bench");
  std::vector<std::array<Eigen::Vector2d, 4>> views;
  const std::array<Eigen::Vector3d, 4> corners = MarkerCorners(kMarkerSize);
  while (views.size() < 64) {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    const Eigen::Vector3d axis(random.Normal(), random.Normal(), random.Normal());
    // Face towards the camera (marker z against the optical axis), then tilted.
    pose.linear() = (Eigen::AngleAxisd(random.Uniform(0.0, 0.8), axis.normalized()) *
                     Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()))
                        .toRotationMatrix();
    const double z = random.Uniform(0.5, 3.0);
    pose.translation() =
        Eigen::Vector3d(random.Uniform(-0.3, 0.3) * z, random.Uniform(-0.3, 0.3) * z, z);
    std::array<Eigen::Vector2d, 4> pixels;
    for (int i = 0; i < 4; ++i) {
      pixels[i] = *k.Project(pose * corners[i]) +
                  Eigen::Vector2d(random.Normal(0.0, 0.3), random.Normal(0.0, 0.3));
    }
    views.push_back(pixels);
  }
  return views;
}

void BM_SolvePlanarPnp(benchmark::State& state) {
  const PinholeIntrinsics k = testing::PlantCameraIntrinsics();
  const std::vector<std::array<Eigen::Vector2d, 4>> views = NoisyViews(k);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(SolvePlanarPnp(views[i], kMarkerSize, k));
    i = (i + 1) % views.size();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SolvePlanarPnp);

}  // namespace
}  // namespace sortie::hw::sim
