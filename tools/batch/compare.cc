#include "tools/batch/compare.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include "sensors/common/atomic_file.h"
#include "sensors/common/error.h"
#include "sensors/common/rng.h"
#include "sensors/common/statistics.h"
#include "tools/io/csv.h"
#include "tools/pipeline/estimate.h"
#include "tools/pipeline/run.h"
#include "tools/config/scenario.h"
#include "tools/batch/sweep.h"

namespace gvo::tools {

namespace fs = std::filesystem;

namespace {

std::string F(double v, int decimals) { return FormatFixedOrNa(v, decimals); }
// a p-value: 3 decimals, or "< 0.001"
std::string PValue(double p) { return p < 0.0005 ? std::string("< 0.001") : F(p, 3); }

// Two-sided p of the one-sample t-test of mean q = 0; a constant q: 0 when non-zero, 1 when zero.
double TTestP(const MeanCi& q) {
  if (q.n < 2) return 1.0;
  if (!(q.sd > 0.0)) return q.mean != 0.0 ? 0.0 : 1.0;
  const double t = std::fabs(q.mean) / (q.sd / std::sqrt(static_cast<double>(q.n)));
  return std::min(1.0, 2.0 * StudentTCdf(-t, static_cast<double>(q.n - 1)));
}

// Holm over each family (primary, secondary) of the rows with a decision.
void AdjustByFamily(std::vector<MetricComparison>* rows) {
  for (const bool fam : {true, false}) {
    std::vector<size_t> idx;
    std::vector<double> p;
    for (size_t i = 0; i < rows->size(); ++i)
      // a metric equal on every pair cannot be rejected at any level: it does not dilute the family
      if ((*rows)[i].primary == fam && (*rows)[i].n >= 2 && (*rows)[i].paired.n_tied < (*rows)[i].n) {
        idx.push_back(i);
        p.push_back((*rows)[i].p);
      }
    const std::vector<double> adj = HolmAdjusted(p);
    for (size_t k = 0; k < idx.size(); ++k) (*rows)[idx[k]].p_holm = adj[k];
  }
}

// The paired values of one (label, metric, primary in these jobs) over the jobs, and the pairs
// the candidate lost.
using PairKey = std::tuple<std::string, std::string, bool>;
struct MetricPairs {
  std::vector<double> base, cand;
  std::vector<std::string> scenario;  // each pair's
  size_t lost = 0;                    // measured on the baseline, not on the candidate
};

// The method's primary metric in one job: the first of `primary` that the baseline's result
// holds, finite ("all" anywhere in the list: every metric; empty: none).
std::string JobPrimary(const std::vector<std::string>& primary, const MethodMetrics& bm) {
  if (std::find(primary.begin(), primary.end(), "all") != primary.end()) return "all";
  for (const auto& name : primary) {
    const auto it = bm.metrics.find(name);
    if (it != bm.metrics.end() && std::isfinite(it->second)) return name;
  }
  return "";
}

// One job pair's metrics: every metric the baseline measured. A candidate that no longer
// measures it (no result for the method, or NaN: no segment evaluated) has lost it. New keys
// are appended to *order (first-seen order).
void AddPairs(const JobResult& b, const JobResult& cand, const std::vector<std::string>& primary,
              std::vector<PairKey>* order, std::map<PairKey, MetricPairs>* pairs) {
  for (const auto& bm : b.methods) {
    const MethodMetrics* cm = nullptr;
    for (const auto& x : cand.methods)
      if (x.label == bm.label) cm = &x;
    const std::string job_primary = JobPrimary(primary, bm);
    for (const auto& kv : bm.metrics) {
      if (!std::isfinite(kv.second)) continue;
      const PairKey key(bm.label, kv.first, job_primary == "all" || job_primary == kv.first);
      if (!pairs->count(key)) order->push_back(key);
      MetricPairs& mp = (*pairs)[key];
      const auto cv = cm ? cm->metrics.find(kv.first) : bm.metrics.end();
      if (!cm || cv == cm->metrics.end() || !std::isfinite(cv->second)) {
        ++mp.lost;
        continue;
      }
      mp.base.push_back(kv.second);
      mp.cand.push_back(cv->second);
      mp.scenario.push_back(cand.scenario_name);
    }
  }
}

// The statistics of one (label, metric) row, before the families and verdicts; *q gets its
// log ratios.
MetricComparison MetricRow(const PairKey& key, const MetricPairs& mp, const CompareOptions& opt, std::vector<double>* q) {
  MetricComparison m;
  m.label = std::get<0>(key);
  m.metric = std::get<1>(key);
  m.primary = std::get<2>(key);
  m.lost = mp.lost;
  m.n = mp.base.size();
  m.baseline_mean = MeanConfidence(mp.base).mean;
  m.candidate_mean = MeanConfidence(mp.cand).mean;
  m.paired = Paired(mp.base, mp.cand, opt.level);
  const double a = std::max(opt.tol_abs, 1e-9);
  q->clear();
  for (size_t i = 0; i < mp.base.size(); ++i)
    q->push_back(std::log((std::max(mp.cand[i], 0.0) + a) / (std::max(mp.base[i], 0.0) + a)));
  m.log_ratio = MeanConfidence(*q, opt.level);
  // the log ratios by scenario, in first-seen order (reported for the primary metrics)
  std::vector<std::pair<std::string, std::vector<double>>> by;
  for (size_t i = 0; i < q->size(); ++i) {
    auto it = std::find_if(by.begin(), by.end(), [&](const auto& e) { return e.first == mp.scenario[i]; });
    if (it == by.end()) it = by.insert(by.end(), {mp.scenario[i], {}});
    it->second.push_back((*q)[i]);
  }
  for (const auto& [name, qv] : by) m.by_scenario.push_back({name, MeanConfidence(qv, opt.level)});
  m.p = TTestP(m.log_ratio);
  return m;
}

}  // namespace

PowerResult GatePower(const std::vector<double>& q, double ratio, double tol_rel, double alpha, size_t n_pairs,
                      uint64_t seed) {
  PowerResult r;
  if (q.size() < 2 || n_pairs < 2 || !(ratio > 0.0)) return r;
  double mean = 0.0;
  for (double v : q) mean += v;
  mean /= static_cast<double>(q.size());
  std::vector<double> shifted;
  for (double v : q) shifted.push_back(v - mean + std::log(ratio));
  const double log_tol = std::log1p(tol_rel);
  auto power_at = [&](size_t n) {
    Rng rng(DeriveSeed(seed, n));
    const int kResamples = 1000;
    const double t_crit = StudentTQuantile(1.0 - 0.5 * alpha, static_cast<double>(n - 1));
    int hits = 0;
    std::vector<double> x(n);
    for (int b = 0; b < kResamples; ++b) {
      double s = 0.0, ss = 0.0;
      for (size_t i = 0; i < n; ++i) {
        x[i] = shifted[static_cast<size_t>(rng.UniformInt(0, static_cast<int64_t>(shifted.size()) - 1))];
        s += x[i];
      }
      const double m = s / static_cast<double>(n);
      for (double v : x) ss += (v - m) * (v - m);
      const double sd = std::sqrt(ss / static_cast<double>(n - 1));
      const bool significant = sd > 0.0 ? m / (sd / std::sqrt(static_cast<double>(n))) >= t_crit : m > 0.0;
      hits += m > log_tol && significant;
    }
    return static_cast<double>(hits) / kResamples;
  };
  r.power = power_at(n_pairs);
  // n x 2^k, k = -4..6 (at least 4 pairs): the first that reaches 80 %
  for (int k = -4; k <= 6; ++k) {
    const size_t n = k < 0 ? (n_pairs >> -k) : (n_pairs << k);
    if (n < 4) continue;
    if ((k == 0 ? r.power : power_at(n)) >= 0.8) {
      r.pairs_for_80 = n;
      break;
    }
  }
  return r;
}

std::vector<double> HolmAdjusted(const std::vector<double>& p) {
  const size_t m = p.size();
  std::vector<size_t> order(m);
  for (size_t i = 0; i < m; ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&p](size_t a, size_t b) { return p[a] < p[b]; });
  std::vector<double> adj(m, 1.0);
  double running = 0.0;
  for (size_t k = 0; k < m; ++k) {
    running = std::max(running, std::min(1.0, static_cast<double>(m - k) * p[order[k]]));
    adj[order[k]] = running;
  }
  return adj;
}

std::string ResultKey(const std::string& name, uint64_t seed) { return name + " seed " + std::to_string(seed); }

bool CompareOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& w) {
    if (why) *why = w;
    return false;
  };
  if (!(tol_rel >= 0.0 && tol_rel <= 10.0)) return fail("--tolerance-rel: expected 0 to 10 (a fraction of the baseline)");
  if (!(tol_abs >= 0.0 && tol_abs <= 1000.0)) return fail("--tolerance-abs: expected 0 to 1000 m");
  if (!(level > 0.5 && level < 1.0)) return fail("--level: expected a confidence level in (0.5, 1)");
  if (!(power_ratio > 1.0 && power_ratio <= 100.0)) return fail("--power-ratio: expected a ratio in (1, 100]");
  if (!(fwer > 0.0 && fwer < 0.5)) return fail("--fwer: expected a family-wise error rate in (0, 0.5)");
  if (primary.empty()) return fail("--primary: expected at least one metric name (or all)");
  for (const auto& m : primary)
    if (m.empty()) return fail("--primary: expected metric names such as drift_50m_mean_m, or all");
  return true;
}

bool Comparison::Regressed() const {
  if (candidate_only_failures > 0) return true;
  for (const auto& m : metrics)
    if (m.primary && m.verdict == "regression") return true;
  return false;
}

nlohmann::json BaselineJson(const Baseline& b) {
  nlohmann::json j;
  j["format"] = "gvo-baseline-1";
  j["note"] = "written by 'gvo compare --update-baseline' only; do not edit by hand";
  j["params"] = b.params;
  j["params_hash"] = b.params_hash;
  j["seeds"] = b.seeds;
  j["scenarios"] = b.scenarios;
  j["results"] = nlohmann::json::array();
  for (const auto& r : b.results) j["results"].push_back(JobResultJson(r));
  return j;
}

Baseline ParseBaseline(const std::string& text, const std::string& file) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(file + ": not JSON (" + e.what() + "); expected a baseline written by gvo compare --update-baseline");
  }
  if (!j.is_object() || !j.contains("format") || j["format"] != "gvo-baseline-1")
    throw InputError(file + ": format: expected \"gvo-baseline-1\" (a baseline written by gvo compare --update-baseline)");
  Baseline b;
  auto str = [&](const char* key) {
    if (!j.contains(key) || !j[key].is_string()) throw InputError(file + ": " + key + ": expected a string");
    return j[key].get<std::string>();
  };
  b.params = str("params");
  b.params_hash = str("params_hash");
  if (!j.contains("seeds") || !j["seeds"].is_array() || j["seeds"].empty())
    throw InputError(file + ": seeds: expected a non-empty list");
  for (const auto& s : j["seeds"]) {
    if (!s.is_number_unsigned()) throw InputError(file + ": seeds: expected whole numbers >= 0");
    b.seeds.push_back(s.get<uint64_t>());
  }
  if (!j.contains("scenarios") || !j["scenarios"].is_array() || j["scenarios"].empty())
    throw InputError(file + ": scenarios: expected a non-empty list");
  for (const auto& s : j["scenarios"]) {
    if (!s.is_string() || s.get<std::string>().empty()) throw InputError(file + ": scenarios: expected file names");
    b.scenarios.push_back(s.get<std::string>());
  }
  if (!j.contains("results") || !j["results"].is_array()) throw InputError(file + ": results: expected a list");
  std::set<std::string> keys;
  for (size_t i = 0; i < j["results"].size(); ++i) {
    const std::string where = file + ": results[" + std::to_string(i) + "]";
    JobResult r = ParseJobResult(j["results"][i].dump(), where);
    if (r.status != 0) throw InputError(where + ": status: a baseline holds completed jobs only");
    if (!keys.insert(ResultKey(r.scenario_name, r.seed)).second)
      throw InputError(where + ": " + ResultKey(r.scenario_name, r.seed) + " is stored twice");
    b.results.push_back(r);
  }
  return b;
}

Comparison CompareResults(const std::vector<JobResult>& baseline, const std::vector<JobResult>& candidate,
                          const std::vector<std::string>& candidate_failures,
                          const std::vector<std::string>& baseline_failures, const CompareOptions& opt) {
  std::string why;
  if (!opt.IsValid(&why)) throw InputError(why);
  Comparison c;
  c.options = opt;
  std::map<std::string, const JobResult*> base;
  for (const auto& r : baseline) base[ResultKey(r.scenario_name, r.seed)] = &r;
  for (const auto& f : baseline_failures) c.failed.push_back("baseline: " + f);
  for (const auto& f : candidate_failures) {
    c.failed.push_back("candidate: " + f);
    // the key is the first words "name seed N"
    for (const auto& kv : base)
      if (f.compare(0, kv.first.size() + 1, kv.first + ":") == 0) ++c.candidate_only_failures;
  }
  std::vector<PairKey> order;
  std::map<PairKey, MetricPairs> pairs;
  for (const auto& cand : candidate) {
    const auto it = base.find(ResultKey(cand.scenario_name, cand.seed));
    if (it == base.end()) continue;
    const JobResult& b = *it->second;
    if (!b.scenario_hash.empty() && !cand.scenario_hash.empty() && b.scenario_hash != cand.scenario_hash)
      throw InputError(cand.scenario + ": the scenario changed since the baseline was stored (FNV-1a " + b.scenario_hash +
                       " there, " + cand.scenario_hash +
                       " now); compare against a params file or renew the baseline with gvo compare --update-baseline");
    ++c.pairs;
    AddPairs(b, cand, opt.primary, &order, &pairs);
  }
  std::vector<std::vector<double>> qs;  // each row's q, for the power
  for (const auto& key : order) {
    qs.emplace_back();
    c.metrics.push_back(MetricRow(key, pairs.at(key), opt, &qs.back()));
  }
  for (const auto& m : c.metrics) {
    const bool has = std::any_of(c.metrics.begin(), c.metrics.end(),
                                 [&m](const MetricComparison& x) { return x.label == m.label && x.primary; });
    if (!has && std::find(c.no_primary.begin(), c.no_primary.end(), m.label) == c.no_primary.end())
      c.no_primary.push_back(m.label);
  }
  AdjustByFamily(&c.metrics);
  size_t differing = 0;  // primary metrics that differ between the sides: Holm's m for the power
  for (const auto& m : c.metrics) differing += m.primary && m.n >= 2 && m.paired.n_tied < m.n;
  for (size_t i = 0; i < c.metrics.size(); ++i) {
    MetricComparison& m = c.metrics[i];
    if (!m.primary || m.n < 2 || !(m.log_ratio.sd > 0.0)) continue;
    const PowerResult pw = GatePower(qs[i], opt.power_ratio, opt.tol_rel, opt.fwer / std::max<size_t>(differing, 1), m.n,
                                     DeriveSeed(1, m.label + "/" + m.metric));
    m.power = pw.power;
    m.pairs_for_80 = pw.pairs_for_80;
  }
  const double alpha = opt.fwer, log_tol = std::log1p(opt.tol_rel);
  for (auto& m : c.metrics) {
    const MeanCi& d = m.paired.diff;
    const MeanCi& r = m.log_ratio;
    const bool worse = d.mean > opt.tol_abs && r.mean > log_tol, better = d.mean < -opt.tol_abs && r.mean < -log_tol;
    const bool significant = m.p_holm <= alpha;
    if (m.lost > 0) {
      m.verdict = "regression";  // measured on the baseline, not on the candidate
    } else if (m.n < 2) {
      m.verdict = "no decision";
    } else if (worse && significant) {
      m.verdict = "regression";
    } else if (better && significant) {
      m.verdict = "improvement";
    } else {
      m.verdict = "same";
    }
  }
  return c;
}

std::string ComparisonMarkdown(const Comparison& c, const std::string& baseline_name, const std::string& candidate_name) {
  std::ostringstream r;
  size_t reg = 0, imp = 0, reg2 = 0, imp2 = 0;
  for (const auto& m : c.metrics) {
    (m.primary ? reg : reg2) += m.verdict == "regression";
    (m.primary ? imp : imp2) += m.verdict == "improvement";
  }
  std::string prim;
  for (const auto& n : c.options.primary) prim += (prim.empty() ? "" : ", ") + n;
  r << "### gvo compare: " << (c.Regressed() ? "**REGRESSION**" : "no regression") << "\n\n";
  r << "Baseline `" << baseline_name << "`, candidate `" << candidate_name << "`; " << c.pairs
    << " (scenario, seed) pairs completed on both sides, pooled. Per metric (m, lower is better): the means, the "
       "paired difference d = candidate - baseline (mean, "
    << F(100 * c.options.level, 0) << " % Student-t interval), the geometric-mean ratio candidate / baseline with its "
    << "interval (from q = ln((cand + a) / (base + a)), a = " << F(c.options.tol_abs, 3)
    << " m), the exact two-sided sign test (p, n+/n-/ties), and the two-sided t-test of the log ratio, its p "
       "adjusted by Holm over the metric's family. A metric regresses when mean d > "
    << F(c.options.tol_abs, 3) << " m, the ratio > " << F(1.0 + c.options.tol_rel, 2) << " and its Holm p <= "
    << F(c.options.fwer, 3) << " (the family-wise error). Each method's primary metric (in each job, the first of: " << prim
    << " that its baseline result holds) gates; the others are secondary (their own Holm family) and are reported only. Primary: " << reg
    << " regressed, " << imp << " improved; secondary: " << reg2 << " regressed, " << imp2 << " improved.\n\n";
  r << "| method | metric | n | baseline | candidate | mean d | " << F(100 * c.options.level, 0)
    << " % CI of d | ratio | CI of ratio | sign test p (+/-/=) | t-test p (Holm) | family | verdict |\n"
       "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& m : c.metrics) {
    const MeanCi& d = m.paired.diff;
    const MeanCi& q = m.log_ratio;
    std::string v = m.verdict;
    if (m.primary && v == "regression") v = "**REGRESSION**";
    if (!m.primary && (v == "regression" || v == "improvement")) v += " (secondary)";
    r << "| " << m.label << " | " << m.metric << " | " << m.n << " | " << F(m.baseline_mean, 4) << " | "
      << F(m.candidate_mean, 4) << " | " << F(d.mean, 4) << " | [" << F(d.lo, 4) << ", " << F(d.hi, 4) << "] | "
      << F(std::exp(q.mean), 3) << " | [" << F(std::exp(q.lo), 3) << ", " << F(std::exp(q.hi), 3) << "] | "
      << F(m.paired.sign_p, 3) << " (" << m.paired.n_pos << "/" << m.paired.n_neg << "/" << m.paired.n_tied << ") | "
      << PValue(m.p) << " (" << PValue(m.p_holm) << ") | " << (m.primary ? "primary" : "secondary") << " | " << v
      << " |\n";
  }
  bool by_head = false;
  for (const auto& m : c.metrics) {
    if (!m.primary || m.by_scenario.size() < 2) continue;
    if (!by_head)
      r << "\nPrimary metrics by scenario (geometric-mean ratio candidate / baseline and its " << F(100 * c.options.level, 0)
        << " % interval; for reading, not tested: the verdict is the pooled one above):\n\n"
           "| method | metric | scenario | n | ratio | CI of ratio |\n|---|---|---|---|---|---|\n";
    by_head = true;
    for (const auto& s : m.by_scenario)
      r << "| " << m.label << " | " << m.metric << " | " << s.scenario << " | " << s.log_ratio.n << " | "
        << F(std::exp(s.log_ratio.mean), 3) << " | [" << F(std::exp(s.log_ratio.lo), 3) << ", "
        << F(std::exp(s.log_ratio.hi), 3) << "] |\n";
  }
  for (const auto& m : c.metrics)
    if (m.lost > 0)
      r << "\n" << m.label << " " << m.metric << ": " << m.lost
        << " pairs measured on the baseline and not on the candidate (NaN or missing): a regression.\n";
  if (!c.no_primary.empty()) {
    r << "\nNot gating (none of their metrics is in --primary):";
    for (const auto& l : c.no_primary) r << " " << l;
    r << ".\n";
  }
  bool power_head = false;
  for (const auto& m : c.metrics) {
    if (!m.primary || !std::isfinite(m.power)) continue;
    if (!power_head)
      r << "\nPower of this gate (primary metrics; the pairs' q centred and shifted to a mean ratio of "
        << F(c.options.power_ratio, 2) << ", resampled 1000 times):\n\n";
    power_head = true;
    r << "- " << m.label << " " << m.metric << ": a change with this one's scatter (sd of q " << F(m.log_ratio.sd, 3)
      << ") and a mean ratio of " << F(c.options.power_ratio, 2) << " is flagged in " << F(100.0 * m.power, 0)
      << " % of resamples at " << m.n << " pairs; "
      << (m.pairs_for_80 ? "80 % needs about " + std::to_string(m.pairs_for_80) + " pairs"
                         : "80 % needs more than " + std::to_string(64 * m.n) + " pairs")
      << ".\n";
  }
  if (!c.failed.empty()) {
    r << "\nFailed jobs (left out of the statistics";
    if (c.candidate_only_failures) r << "; " << c.candidate_only_failures << " failed on the candidate only: a regression";
    r << "):\n\n";
    for (const auto& f : c.failed) {
      std::string s = f;
      std::replace(s.begin(), s.end(), '\n', ' ');
      r << "- " << s << "\n";
    }
  }
  return r.str();
}

nlohmann::json ComparisonJson(const Comparison& c) {
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  nlohmann::json j;
  j["format"] = "gvo-compare-1";
  j["regressed"] = c.Regressed();
  j["pairs"] = c.pairs;
  j["tolerance"] = {{"relative", c.options.tol_rel}, {"absolute_m", c.options.tol_abs}, {"level", c.options.level}, {"fwer", c.options.fwer}};
  j["power_ratio"] = c.options.power_ratio;
  j["primary"] = c.options.primary;
  j["no_primary"] = c.no_primary;
  j["failed"] = c.failed;
  j["candidate_only_failures"] = c.candidate_only_failures;
  j["metrics"] = nlohmann::json::array();
  for (const auto& m : c.metrics)
    j["metrics"].push_back({{"label", m.label},
                            {"metric", m.metric},
                            {"n", m.n},
                            {"baseline_mean", num(m.baseline_mean)},
                            {"candidate_mean", num(m.candidate_mean)},
                            {"diff_mean", num(m.paired.diff.mean)},
                            {"diff_ci_lo", num(m.paired.diff.lo)},
                            {"diff_ci_hi", num(m.paired.diff.hi)},
                            {"sign_p", m.paired.sign_p},
                            {"t_p", m.p},
                            {"t_p_holm", m.p_holm},
                            {"primary", m.primary},
                            {"lost", m.lost},
                            {"power", num(m.power)},
                            {"pairs_for_80", m.pairs_for_80},
                            {"n_pos", m.paired.n_pos},
                            {"n_neg", m.paired.n_neg},
                            {"n_tied", m.paired.n_tied},
                            {"ratio", num(std::exp(m.log_ratio.mean))},
                            {"ratio_ci_lo", num(std::exp(m.log_ratio.lo))},
                            {"ratio_ci_hi", num(std::exp(m.log_ratio.hi))},
                            {"verdict", m.verdict}});
  return j;
}

nlohmann::json ComparePlanJson(const ComparePlanFile& p) {
  return {{"format", "gvo-compare-plan-1"},
          {"baseline", p.baseline_arg},
          {"baseline_path", p.baseline_path},
          {"stored", p.stored},
          {"candidate", p.candidate},
          {"tolerance", {{"relative", p.options.tol_rel}, {"absolute_m", p.options.tol_abs}, {"level", p.options.level}, {"fwer", p.options.fwer}}},
          {"primary", p.options.primary},
          {"power_ratio", p.options.power_ratio},
          {"baseline_jobs", JobManifestJson(p.base_jobs)},
          {"candidate_jobs", JobManifestJson(p.cand_jobs)}};
}

ComparePlanFile ParseComparePlan(const std::string& text, const std::string& file) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(file + ": not JSON (" + e.what() + ")");
  }
  if (!j.is_object() || !j.contains("format") || j["format"] != "gvo-compare-plan-1")
    throw InputError(file + ": format: expected \"gvo-compare-plan-1\" (written by gvo compare --emit-only)");
  ComparePlanFile p;
  try {
    p.baseline_arg = j.at("baseline").get<std::string>();
    p.baseline_path = j.at("baseline_path").get<std::string>();
    p.stored = j.at("stored").get<bool>();
    p.candidate = j.at("candidate").get<std::string>();
    const auto& t = j.at("tolerance");
    p.options.tol_rel = t.at("relative").get<double>();
    p.options.tol_abs = t.at("absolute_m").get<double>();
    p.options.level = t.at("level").get<double>();
    if (t.contains("fwer")) p.options.fwer = t.at("fwer").get<double>();
    if (j.contains("primary")) p.options.primary = j.at("primary").get<std::vector<std::string>>();
    if (j.contains("power_ratio")) p.options.power_ratio = j.at("power_ratio").get<double>();
  } catch (const nlohmann::json::exception& e) {
    throw InputError(file + ": expected baseline, baseline_path, stored, candidate and tolerance (" + e.what() + ")");
  }
  std::string why;
  if (!p.options.IsValid(&why)) throw InputError(file + ": tolerance: " + why);
  for (const char* key : {"baseline_jobs", "candidate_jobs"})
    if (!j.contains(key)) throw InputError(file + ": " + key + ": missing");
  p.base_jobs = ParseJobManifest(j["baseline_jobs"].dump(), file + ": baseline_jobs");
  p.cand_jobs = ParseJobManifest(j["candidate_jobs"].dump(), file + ": candidate_jobs");
  if (p.cand_jobs.empty()) throw InputError(file + ": candidate_jobs: expected at least one job");
  if (p.stored == !p.base_jobs.empty())
    throw InputError(file + ": baseline_jobs: expected none for a stored baseline and some for a params file");
  return p;
}

}  // namespace gvo::tools
