// Internal to tools/gnss_quality: the double-difference phase residuals of gnss-stats (the top
// of gnss_stats.h, figure 7; docs/gnss_stats.md): the 1 s DDs (against the truth, or post-fit),
// their bins by C/N0, arc age, half-cycle bit and motion, the gross share, the slow error, and
// the 2 s DDs across a one-epoch phase gap.
#pragma once

#include "tools/gnss_quality/gnss_stats_internal.h"
#include "tools/gnss_quality/gnss_stats_types.h"

namespace gvo::tools::gnss_stats_internal {

// The 1 s DDs over consecutive epoch pairs and everything computed from them (the dd_* fields).
// arcs: PhaseArcStates of the same system (the arc ages).
void ScoreDoubleDifferences(const SystemScope& s, const ArcStates& arcs, SystemStats* st);
// Truth mode: the 2 s DDs across a one-epoch phase gap and those of the satellites tracked
// throughout (the gap_* fields).
void ScoreAcrossPhaseGap(const SystemScope& s, SystemStats* st);

}  // namespace gvo::tools::gnss_stats_internal
