// Seeded mutation fuzzing of the RINEX readers.
//
// Valid observation (RINEX 2.11 and 3.03) and navigation (RINEX 2.11 and 3.03)
// texts are built here, then mutated at random: byte flips, insertions,
// deletions, duplicated, deleted, swapped and truncated lines, numbers
// replaced by huge ones, NUL bytes and very long lines. Every parse must
// either return or throw gvo::InputError. Whatever parses must also survive
// the writer and parse again. The seed and the iteration count are fixed, so
// a failure reproduces exactly (the failing text is saved under the build
// directory).
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "sensors/common/error.h"
#include "sensors/common/rng.h"
#include "sensors/gnss/rinex/rinex.h"

namespace gvo::gnss {
namespace {

constexpr uint64_t kSeed = 20240624;
constexpr int kIterationsPerBase = 30000;

// GVO_RINEX_FUZZ_SEED / GVO_RINEX_FUZZ_ITERATIONS override the defaults for a
// longer local run; the default run is fixed
uint64_t EnvOr(const char* name, uint64_t fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::strtoull(v, nullptr, 10) : fallback;
}

std::string HeaderLine(const std::string& content, const std::string& label) {
  std::string s = content;
  s.resize(60, ' ');
  return s + label + "\n";
}

ObsData SmallObs() {
  ObsData d;
  d.header.marker_name = "FUZZ";
  d.header.interval_s = 1.0;
  const GpsTime t0 = GpsTime::FromCalendar(Calendar{2020, 12, 1, 14, 0, 0.0});
  for (int k = 0; k < 4; ++k) {
    ObsEpoch ep;
    ep.t = t0 + k;
    for (int j = 0; j < 5; ++j) {
      SatObs s;
      s.sat = j < 3 ? SatId{System::kGps, 3 + 7 * j} : SatId{System::kGalileo, 4 + j};
      for (const char* code : {"1C", "5Q"}) {
        SignalObs o;
        o.code = code;
        o.pseudorange_m = 21000000.0 + 1000.0 * j + 0.123 * k;
        o.phase_cyc = (j == 1 && k == 2) ? kNaN : 110000000.0 + 5000.0 * j + 1.5 * k;
        o.phase_lli = k == 1 ? 1 : 0;
        o.doppler_hz = -1500.25 + 100 * j;
        o.cn0_dbhz = 35.0 + j;
        s.signals.push_back(o);
      }
      ep.sats.push_back(s);
    }
    d.epochs.push_back(ep);
  }
  return d;
}

std::string Obs303() {
  RinexWriteOptions opt;
  opt.date = "20240101 000000 UTC";
  std::string text = FormatRinexObs(SmallObs(), opt);
  // an event with special records and a cycle-slip record
  text += "> 2020 12 01 14 00  4.0000000  4  2\n";
  text += HeaderLine("event comment", "COMMENT");
  text += HeaderLine("G    2 C1C L1C", "SYS / # / OBS TYPES");
  text += "> 2020 12 01 14 00  5.0000000  0  1\n";
  text += "G03  21000000.000   110000000.0001 7\n";
  text += "> 2020 12 01 14 00  5.0000000  6  1\n";
  text += "G03                110000000.0001 7\n";
  return text;
}

std::string Obs211() {
  std::string t;
  t += HeaderLine("     2.11           OBSERVATION DATA    M (MIXED)", "RINEX VERSION / TYPE");
  t += HeaderLine("fuzz", "MARKER NAME");
  t += HeaderLine(" -2414266.9197  5386768.9868  2407460.0314", "APPROX POSITION XYZ");
  t += HeaderLine("    10    C1    L1    D1    S1    P1    P2    L2    D2    S2", "# / TYPES OF OBSERV");
  t += HeaderLine("          C5", "# / TYPES OF OBSERV");
  t += HeaderLine("    30.000", "INTERVAL");
  t += HeaderLine("  2019     4    28    12     0    0.0000000     GPS", "TIME OF FIRST OBS");
  t += HeaderLine("", "END OF HEADER");
  char buf[128];
  for (int k = 0; k < 3; ++k) {
    const int n = k == 1 ? 14 : 3;
    std::snprintf(buf, sizeof(buf), " 19  4 28 12  0%11.7f  0%3d", 30.0 * k, n);
    std::string line = buf;
    for (int s = 0; s < n; ++s) {
      if (s == 12) line += "\n" + std::string(32, ' ');
      std::snprintf(buf, sizeof(buf), "%c%02d", s % 4 == 3 ? 'R' : 'G', 1 + s);
      line += buf;
    }
    t += line + "\n";
    for (int s = 0; s < n; ++s) {
      std::snprintf(buf, sizeof(buf), "%14.3f  %14.3f1 %14.3f  %14.3f  %14.3f", 2.1e7 + s, 1.1e8 + s, -1234.5,
                    40.0, 2.1e7 + 2 * s);
      t += std::string(buf) + "\n";
      std::snprintf(buf, sizeof(buf), "%14.3f  %14.3f 5", 2.1e7 + 3 * s, 8.5e7 + s);
      t += std::string(buf) + "\n";
    }
  }
  t += "                            4  1\n";
  t += HeaderLine("event", "COMMENT");
  return t;
}

KeplerEphemeris Eph(SatId sat, int k) {
  KeplerEphemeris e;
  e.sat = sat;
  e.toc = GpsTime::FromCalendar(Calendar{2020, 12, 1, 14, 0, 0.0}) + 600.0 * k;
  e.toe = e.toc;
  e.af0_s = -1.2345e-4;
  e.af1_sps = -5.6e-12;
  e.sqrt_a = 5153.6;
  e.e = 0.01;
  e.i0_rad = 0.96;
  e.omega0_rad = -2.3;
  e.omega_rad = 0.7;
  e.m0_rad = 2.2;
  e.delta_n_radps = 4.1e-9;
  e.omega_dot_radps = -8.0e-9;
  e.idot_radps = 1.0e-10;
  e.cuc_rad = -2.4e-6;
  e.crs_m = -47.1;
  e.iode = 10 + k;
  e.iodc = 10 + k;
  e.transmit_tow_s = e.toc.tow_s() - 30.0;
  return e;
}

std::string Nav303() {
  NavData nav;
  nav.gps_iono.valid = true;
  nav.gps_iono.alpha = {1.8626e-08, 2.2352e-08, -1.1921e-07, -5.9605e-08};
  nav.gps_iono.beta = {1.2902e+05, 1.6384e+05, -1.9661e+05, -2.6214e+05};
  nav.leap_seconds = 18;
  nav.ephemerides = {Eph({System::kGps, 5}, 0), Eph({System::kGalileo, 11}, 1), Eph({System::kGps, 30}, 2)};
  RinexWriteOptions opt;
  opt.date = "20240101 000000 UTC";
  std::string text = FormatRinexNav(nav, opt);
  // records of skipped systems
  text += "R01 2020 12 01 14 15 00 1.000000000000E-05 0.000000000000E+00 1.152000000000E+05\n";
  for (int k = 0; k < 3; ++k)
    text += "    -5.000000000000E+03 3.000000000000E+00 0.000000000000E+00 0.000000000000E+00\n";
  text += "C01 2020 12 01 14 00 00 2.008653245866E-04-2.171418600483E-11 0.000000000000E+00\n";
  for (int k = 0; k < 7; ++k)
    text += "     1.900000000000E+01 1.018125000000E+02 3.929449391625E-09-1.661095616717E+00\n";
  return text;
}

std::string Nav211() {
  std::string t;
  t += HeaderLine("     2.11           N: GPS NAV DATA", "RINEX VERSION / TYPE");
  t += HeaderLine("    0.9313D-08  0.1490D-07 -0.5960D-07 -0.1192D-06", "ION ALPHA");
  t += HeaderLine("    0.8806D+05  0.4915D+05 -0.1311D+06 -0.3277D+06", "ION BETA");
  t += HeaderLine("    18", "LEAP SECONDS");
  t += HeaderLine("", "END OF HEADER");
  char buf[160];
  for (int r = 0; r < 3; ++r) {
    const double v[31] = {-3.3e-6, -8.5e-12, 0.0, 110, -47.09, 4.16e-9, 2.21, -2.46e-6, 8.7e-3, 4.8e-6,
                          5153.657, 561600, -9.7e-8, -2.36, -8.6e-8, 0.975, 295.5, 0.693, -8.0e-9,
                          1.0e-10, 1, 2050, 0, 2, 0, 5.6e-9, 110, 554340, 4};
    std::snprintf(buf, sizeof(buf), "%2d 19  4 27 %2d  0  0.0%19.12E%19.12E%19.12E", 1 + r, 12 + 2 * r, v[0],
                  v[1], v[2]);
    std::string rec = std::string(buf) + "\n";
    for (int l = 0; l < 7; ++l) {
      std::snprintf(buf, sizeof(buf), "   %19.12E%19.12E%19.12E%19.12E", v[3 + 4 * l], v[4 + 4 * l],
                    v[5 + 4 * l], v[6 + 4 * l]);
      rec += std::string(buf) + "\n";
    }
    for (char& c : rec)
      if (c == 'E') c = 'D';
    t += rec;
  }
  return t;
}

// ---------------------------------------------------------------------------
// mutations

struct Lines {
  std::vector<std::pair<size_t, size_t>> spans;  // begin, end (without '\n')
};

Lines LinesOf(const std::string& s) {
  Lines l;
  size_t b = 0;
  while (b < s.size()) {
    size_t e = s.find('\n', b);
    if (e == std::string::npos) e = s.size();
    l.spans.emplace_back(b, e);
    b = e + 1;
  }
  return l;
}

size_t Pick(Rng& rng, size_t n) { return n == 0 ? 0 : static_cast<size_t>(rng.UniformInt(0, static_cast<int64_t>(n) - 1)); }

std::string Mutate(std::string s, Rng& rng, std::string* log) {
  static const char* const kTokens[] = {"999999", "9999999999999", "-1", "0", "1e308", "-99999999", "1D+300",
                                        "nan", "inf", "  ", "999", "-0", "1.7976931348623157E+308", "4.9E-324",
                                        "+", ".", "E", "2147483648"};
  const int op = static_cast<int>(rng.UniformInt(0, 11));
  *log += std::to_string(op) + " ";
  const Lines lines = LinesOf(s);
  switch (op) {
    case 0:  // flip a byte to any value
      if (!s.empty()) s[Pick(rng, s.size())] = static_cast<char>(rng.UniformInt(0, 255));
      break;
    case 1: {  // insert random bytes
      std::string ins;
      const int n = static_cast<int>(rng.UniformInt(1, 8));
      for (int k = 0; k < n; ++k) ins += static_cast<char>(rng.UniformInt(0, 255));
      s.insert(Pick(rng, s.size() + 1), ins);
      break;
    }
    case 2: {  // delete a range
      if (s.empty()) break;
      const size_t at = Pick(rng, s.size());
      s.erase(at, static_cast<size_t>(rng.UniformInt(1, 40)));
      break;
    }
    case 3: {  // duplicate a line
      if (lines.spans.empty()) break;
      const auto [b, e] = lines.spans[Pick(rng, lines.spans.size())];
      s.insert(b, s.substr(b, e - b) + "\n");
      break;
    }
    case 4: {  // delete a line
      if (lines.spans.empty()) break;
      const auto [b, e] = lines.spans[Pick(rng, lines.spans.size())];
      s.erase(b, e - b + 1);
      break;
    }
    case 5: {  // truncate a line
      if (lines.spans.empty()) break;
      const auto [b, e] = lines.spans[Pick(rng, lines.spans.size())];
      const size_t cut = b + Pick(rng, e - b + 1);
      s.erase(cut, e - cut);
      break;
    }
    case 6: {  // a number becomes a huge (or odd) one, in place or shifting the columns
      if (s.empty()) break;
      size_t at = Pick(rng, s.size());
      while (at < s.size() && !(s[at] >= '0' && s[at] <= '9')) ++at;
      if (at >= s.size()) break;
      size_t end = at;
      while (end < s.size() && ((s[end] >= '0' && s[end] <= '9') || s[end] == '.')) ++end;
      std::string tok = kTokens[Pick(rng, sizeof(kTokens) / sizeof(kTokens[0]))];
      if (rng.UniformInt(0, 1) == 0 && tok.size() <= end - at) tok = std::string(end - at - tok.size(), ' ') + tok;
      s.replace(at, end - at, tok);
      break;
    }
    case 7:  // cut the file
      s.resize(Pick(rng, s.size() + 1));
      break;
    case 8: {  // a very long line
      std::string l(static_cast<size_t>(rng.UniformInt(100, 20000)), ' ');
      for (auto& c : l)
        if (rng.UniformInt(0, 3) == 0) c = static_cast<char>(rng.UniformInt(32, 126));
      const size_t at = lines.spans.empty() ? 0 : lines.spans[Pick(rng, lines.spans.size())].first;
      s.insert(at, l + "\n");
      break;
    }
    case 9: {  // swap two lines
      if (lines.spans.size() < 2) break;
      const size_t a = Pick(rng, lines.spans.size()), b = Pick(rng, lines.spans.size());
      if (a == b) break;
      const auto [ab, ae] = lines.spans[std::min(a, b)];
      const auto [bb, be] = lines.spans[std::max(a, b)];
      const std::string la = s.substr(ab, ae - ab), lb = s.substr(bb, be - bb);
      s.replace(bb, be - bb, la);
      s.replace(ab, ae - ab, lb);
      break;
    }
    case 10:  // a NUL byte
      s.insert(Pick(rng, s.size() + 1), 1, '\0');
      break;
    case 11: {  // a count-like field near an epoch or header start becomes huge
      if (lines.spans.empty()) break;
      const auto [b, e] = lines.spans[Pick(rng, lines.spans.size())];
      const size_t col = static_cast<size_t>(rng.UniformInt(0, 40));
      if (b + col + 3 <= e) s.replace(b + col, 3, rng.UniformInt(0, 1) ? "999" : "99 ");
      break;
    }
  }
  return s;
}

enum class Kind { kObs, kNav };

// parse, and if it parses, write and parse again; "" or what went wrong
std::string Check(const std::string& text, Kind kind, bool* parsed = nullptr) {
  if (parsed) *parsed = false;
  try {
    if (kind == Kind::kObs) {
      const ObsData d = ParseRinexObs(text, "fuzz.obs");
      for (const auto& ep : d.epochs)
        if (ep.sats.size() > 999) return "more than 999 satellites in an epoch";
      const ObsData again = ParseRinexObs(FormatRinexObs(d), "rewritten.obs");
      if (again.epochs.size() != d.epochs.size()) return "rewritten file has another epoch count";
    } else {
      const NavData n = ParseRinexNav(text, "fuzz.nav");
      const NavData again = ParseRinexNav(FormatRinexNav(n), "rewritten.nav");
      if (again.ephemerides.size() != n.ephemerides.size())
        return "rewritten file has another ephemeris count";
    }
    if (parsed) *parsed = true;
  } catch (const InputError& e) {
    const std::string what = e.what();
    if (what.rfind("fuzz.", 0) != 0) return std::string("InputError of the rewritten file: ") + what;
    if (what.find("expected") == std::string::npos) return std::string("message without 'expected': ") + what;
    for (char c : what)
      if (static_cast<unsigned char>(c) < 32 || static_cast<unsigned char>(c) >= 127)
        return std::string("message with an unprintable byte: ") + what;
  } catch (const std::exception& e) {
    return std::string("unexpected exception: ") + e.what();
  } catch (...) {
    return "unexpected non-std exception";
  }
  return "";
}

void SaveFailure(const std::string& text, uint64_t seed, int iteration) {
  const std::string path = std::string(GVO_BINARY_DIR) + "/rinex_fuzz_failure_" + std::to_string(seed) + "_" +
                           std::to_string(iteration) + ".txt";
  std::ofstream(path, std::ios::binary) << text;
}

TEST(RinexFuzz, BaseTextsAreValid) {
  EXPECT_EQ(ParseRinexObs(Obs303(), "obs303").epochs.size(), 5u);
  EXPECT_EQ(ParseRinexObs(Obs211(), "obs211").epochs.size(), 3u);
  EXPECT_EQ(ParseRinexObs(Obs211(), "obs211").epochs[1].sats.size(), 14u);
  EXPECT_EQ(ParseRinexNav(Nav303(), "nav303").ephemerides.size(), 3u);
  EXPECT_EQ(ParseRinexNav(Nav211(), "nav211").ephemerides.size(), 3u);
}

TEST(RinexFuzz, MutatedFilesParseOrThrowInputError) {
  const std::vector<std::pair<std::string, Kind>> bases = {
      {Obs303(), Kind::kObs}, {Obs211(), Kind::kObs}, {Nav303(), Kind::kNav}, {Nav211(), Kind::kNav}};
  const uint64_t seed = EnvOr("GVO_RINEX_FUZZ_SEED", kSeed);
  const int iterations = static_cast<int>(EnvOr("GVO_RINEX_FUZZ_ITERATIONS", kIterationsPerBase));
  Rng rng(seed);
  int failures = 0, parsed = 0, rejected = 0;
  const auto start = std::chrono::steady_clock::now();
  for (int it = 0; it < iterations * static_cast<int>(bases.size()) && failures < 5; ++it) {
    const auto& [base, kind] = bases[it % bases.size()];
    std::string text = base;
    std::string log;
    const int n = static_cast<int>(rng.UniformInt(1, 4));
    for (int k = 0; k < n; ++k) text = Mutate(text, rng, &log);
    // now and then feed one kind of file to the other reader
    const Kind as = rng.UniformInt(0, 19) == 0 ? (kind == Kind::kObs ? Kind::kNav : Kind::kObs) : kind;
    bool ok = false;
    const std::string problem = Check(text, as, &ok);
    if (!problem.empty()) {
      ++failures;
      SaveFailure(text, seed, it);
      ADD_FAILURE() << "seed " << seed << " iteration " << it << " (mutations " << log << "): " << problem;
    }
    (ok ? parsed : rejected) += 1;
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("rinex fuzz: %d parsed, %d rejected with InputError, %.2f s\n", parsed, rejected, seconds);
  // the mutations must exercise both outcomes
  const int total = parsed + rejected;
  EXPECT_GT(parsed, total / 20);
  EXPECT_GT(rejected, total / 20);
}

TEST(RinexFuzz, HostileInputsAreRejectedQuickly) {
  std::vector<std::string> inputs;
  inputs.push_back(std::string(100000, '\0'));
  inputs.push_back(std::string(1 << 20, 'x'));          // one 1 MB line
  inputs.push_back(std::string(200000, '\n'));          // many empty lines
  const std::string obs = Obs303();
  const size_t body = obs.find("END OF HEADER");
  const size_t nl = obs.find('\n', body) + 1;
  // an epoch announcing 999 satellites
  inputs.push_back(obs.substr(0, nl) + "> 2020 12 01 14 00  0.0000000  0999\n");
  // an event announcing 999 special records
  inputs.push_back(obs.substr(0, nl) + "> 2020 12 01 14 00  0.0000000  4999\n");
  // 999 observation types announced
  std::string many = obs;
  many.replace(many.find("G    8"), 6, "G  999");
  inputs.push_back(many);
  // RINEX 2: 999999 types and 999 satellites
  std::string v2 = Obs211();
  v2.replace(v2.find("    10    C1"), 6, "999999");
  inputs.push_back(v2);
  std::string v2b = Obs211();
  v2b.replace(v2b.find("  0  3G01"), 9, "  0999G01");
  inputs.push_back(v2b);
  for (size_t k = 0; k < inputs.size(); ++k) {
    const auto start = std::chrono::steady_clock::now();
    for (Kind kind : {Kind::kObs, Kind::kNav}) {
      EXPECT_EQ(Check(inputs[k], kind), "") << "input " << k;
      EXPECT_THROW(kind == Kind::kObs ? (void)ParseRinexObs(inputs[k], "fuzz.obs")
                                      : (void)ParseRinexNav(inputs[k], "fuzz.nav"),
                   InputError)
          << "input " << k;
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    EXPECT_LT(seconds, 5.0) << "input " << k;
  }
}

}  // namespace
}  // namespace gvo::gnss
