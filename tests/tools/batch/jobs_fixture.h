// The fixture of jobs_test and runner_test: the gvo binary, a tiny scenario and the jobs of it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "tests/testing/scratch.h"
#include "tools/batch/runner.h"

namespace gvo::tools {

const std::string kGvo = std::string(GVO_BINARY_DIR) + "/bin/gvo";

// A 20 s kinematic drive: a job takes a fraction of a second.
const char* const kTiny =
    "name: tiny\nseed: 3\nvehicle: {dynamics: kinematic}\n"
    "path: {waypoints: [[0, 0], [20, 0], [20, 10]], speed_mps: 1.5, start_wait_s: 2}\n"
    "gnss: {constellations: [gps]}\nevaluation: {segment_lengths_m: [10]}\nestimators: [doppler, tdcp]\n";

class JobsTest : public testing::ScratchDirTest {
 protected:
  std::vector<Job> Jobs(const std::string& root, const std::string& scenario, std::vector<uint64_t> seeds) {
    std::vector<Job> jobs;
    for (uint64_t s : seeds) {
      Job j;
      j.scenario = scenario;
      j.seed = s;
      j.out = Path(root + "/seed_" + std::to_string(s));
      jobs.push_back(j);
    }
    return jobs;
  }
  RunnerOptions Runner(const std::string& kind) {
    RunnerOptions o;
    o.runner = kind;
    o.gvo_exe = kGvo;
    o.jobs = 2;
    o.quiet = true;
    return o;
  }
};

}  // namespace gvo::tools
