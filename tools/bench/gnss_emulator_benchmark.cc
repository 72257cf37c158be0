// Emulating and writing one hour of 1 Hz GPS + Galileo observations.
#include <unistd.h>

#include <filesystem>

#include <benchmark/benchmark.h>

#include "sensors/common/atomic_file.h"
#include "sensors/common/rng.h"
#include "sensors/gnss/emulator/constellation.h"
#include "sensors/gnss/emulator/emulator.h"
#include "sensors/gnss/rinex/rinex.h"
#include "sensors/gnss/wgs84.h"
#include "tools/config/scenario.h"

namespace {

using namespace gvo;

gnss::NavData Constellation(const gnss::GpsTime& start, const gnss::GpsTime& end) {
  const std::string path = tools::DefaultDataDir() + "/gnss_tle_20201201.txt";
  const auto tles = gnss::ParseTleSet(ReadFileOrThrow(path), path);
  Rng rng(20201201);
  std::vector<gnss::KeplerEphemeris> masters;
  for (const auto& t : tles) masters.push_back(gnss::MasterEphemeris(t, &rng));
  return gnss::GenerateBroadcast(masters, start, end, gnss::ConstellationOptions{});
}

void BM_EmulateAndWriteOneHour(benchmark::State& state) {
  const gnss::GpsTime start = gnss::GpsTime::FromCalendar({2020, 12, 1, 14, 0, 0.0});
  const gnss::GpsTime end = start + 3599.0;
  const gnss::NavData nav = Constellation(start, end);
  const gnss::StaticAntenna antenna(gnss::GeodeticToEcef({gnss::DegToRad(43.782), gnss::DegToRad(-79.466), 150.0}));
  const gnss::EmulatorOptions opt;  // the default error budget
  const std::string path = (std::filesystem::temp_directory_path() / ("gvo_bench_" + std::to_string(::getpid()) + ".rnx")).string();
  size_t obs = 0;
  for (auto _ : state) {
    const gnss::EmulatorOutput out = gnss::Emulate(opt, nav, antenna, nullptr, start, end);
    gnss::WriteRinexObs(path, out.obs, gnss::RinexWriteOptions{});
    obs = 0;
    for (const auto& e : out.obs.epochs) obs += e.sats.size();
    benchmark::DoNotOptimize(obs);
  }
  std::filesystem::remove(path);
  state.counters["epochs"] = 3600;
  state.counters["observations"] = static_cast<double>(obs);
}
BENCHMARK(BM_EmulateAndWriteOneHour)->Unit(benchmark::kMillisecond);

void BM_EmulateOneHourInMemory(benchmark::State& state) {
  const gnss::GpsTime start = gnss::GpsTime::FromCalendar({2020, 12, 1, 14, 0, 0.0});
  const gnss::GpsTime end = start + 3599.0;
  const gnss::NavData nav = Constellation(start, end);
  const gnss::StaticAntenna antenna(gnss::GeodeticToEcef({gnss::DegToRad(43.782), gnss::DegToRad(-79.466), 150.0}));
  const gnss::EmulatorOptions opt;
  for (auto _ : state) benchmark::DoNotOptimize(gnss::Emulate(opt, nav, antenna, nullptr, start, end));
}
BENCHMARK(BM_EmulateOneHourInMemory)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
