// Internal to tools/gnss_quality: the antenna's motion from the truth in gnss-stats: the motion
// over each epoch pair, the route (TruthMotion) and the tracking by motion (the top of
// gnss_stats.h; docs/gnss_stats.md, "Tracking by motion" and "The route").
#pragma once

#include <vector>

#include "tools/gnss_quality/gnss_stats_internal.h"
#include "tools/gnss_quality/gnss_stats_types.h"

namespace gvo::tools::gnss_stats_internal {

// The motion over the pair ending at each epoch (parallel to ctx): pairs no longer than
// max_gap_s with both ends from the truth; the turn against the previous pair when both move.
std::vector<PairMotion> TruthPairMotion(const std::vector<EpochContext>& ctx, double max_gap_s);
// The route over the pairs the truth covers: standing share, speed, turn rate.
TruthMotion SummariseRoute(const std::vector<PairMotion>& motion);
// Truth mode: the scored sat-epochs split by the motion over the pair ending there (standing,
// moving): phase present, arc starts and the C/N0 change from the epoch before.
void ScoreTrackingByMotion(const SystemScope& s, SystemStats* st);

}  // namespace gvo::tools::gnss_stats_internal
