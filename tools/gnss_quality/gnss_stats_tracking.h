// Internal to tools/gnss_quality: the per-system tracking figures of gnss-stats (the top of
// gnss_stats.h, figures 1 to 6): the population, phase availability, LLI rates, C/N0 and its
// change, the phase arcs, the code minus carrier and the Doppler residual.
#pragma once

#include <map>
#include <utility>
#include <vector>

#include "tools/gnss_quality/gnss_stats_internal.h"
#include "tools/gnss_quality/gnss_stats_types.h"

namespace gvo::tools::gnss_stats_internal {

// (t, C/N0) of each satellite's scored sat-epochs with a C/N0, in time order.
using Cn0Series = std::map<gnss::SatId, std::vector<std::pair<double, double>>>;

// 1, 3, 4: the population, phase availability, LLI rates, C/N0 and the tables by elevation and
// by C/N0 (all but their CMC). Returns the C/N0 series for ScoreCn0Change.
Cn0Series ScorePopulation(const SystemScope& s, SystemStats* st);
// 4: the C/N0 change over each lag of cn0_lags_s.
void ScoreCn0Change(const SystemScope& s, const Cn0Series& series, SystemStats* st);
// 2, 5: the phase arcs (split at LLI bit 0, and at any bit with the raw flags) and the code
// minus carrier, overall and by elevation.
void ScoreArcsAndCmc(const SystemScope& s, SystemStats* st);
// 6: per epoch, y = -lambda D + c dts_dot against the range rate: with a truth the receiver clock
// drift is fitted to the truth velocity (2 satellites or more), else the velocity and the
// drift (5 or more). Fills doppler_mode, doppler_epochs and doppler_residual_mps.
void ScoreDoppler(const SystemScope& s, SystemStats* st);
// The arc state of every scored satellite with a valid phase at every epoch (the ages of the
// DD breakdown), with the arc starts and half-cycle figures of 3.
ArcStates PhaseArcStates(const SystemScope& s, SystemStats* st);

}  // namespace gvo::tools::gnss_stats_internal
