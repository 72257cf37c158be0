// The per-epoch cost of TDCP odometry (10 s window, Dogleg) and of the
// baselines, on the one-hour emulated drive (scenarios/one_hour_drive.yaml).
#include <benchmark/benchmark.h>

#include "estimator/gnss/baselines.h"
#include "estimator/tdcp/tdcp_odometry.h"
#include "tools/config/scenario.h"
#include "tools/simulate/simulate.h"

namespace {

using namespace gvo;

const tools::Simulation& Drive() {
  static const tools::Simulation sim =
      tools::RunSimulation(tools::LoadScenario(std::string(GVO_SOURCE_DIR) + "/scenarios/one_hour_drive.yaml"));
  return sim;
}

void BM_TdcpOdometryOneHour(benchmark::State& state) {
  const auto& sim = Drive();
  const auto epochs = est::SelectL1(sim.gnss.obs, {});
  est::TdcpStats stats;
  for (auto _ : state) {
    stats = est::TdcpStats{};
    benchmark::DoNotOptimize(est::RunTdcpOdometry(epochs, sim.nav, sim.scenario.vehicle.r_rv_inv, est::TdcpOptions{}, &stats));
  }
  state.counters["epochs"] = static_cast<double>(stats.epochs);
  state.counters["update_median_us"] = stats.median_update_us;
  state.counters["update_p95_us"] = stats.p95_update_us;
  state.counters["per_epoch_us"] =
      benchmark::Counter(static_cast<double>(stats.epochs) * state.iterations(),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert, benchmark::Counter::OneK::kIs1000);
}
BENCHMARK(BM_TdcpOdometryOneHour)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_DopplerOneHour(benchmark::State& state) {
  const auto& sim = Drive();
  const auto epochs = est::SelectL1(sim.gnss.obs, {});
  for (auto _ : state)
    benchmark::DoNotOptimize(est::RunDopplerTrajectory(epochs, sim.nav, sim.scenario.vehicle.r_rv_inv, est::SppOptions{}));
}
BENCHMARK(BM_DopplerOneHour)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
