#include "sensors/gnss/emulator/error_process.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

namespace gvo::gnss {
namespace {

TEST(SmoothProcess, RmsMatchesSigmaAndRateIsTheDerivative) {
  double sum2 = 0.0;
  int n = 0;
  for (uint64_t seed = 1; seed <= 40; ++seed) {
    Rng rng(seed);
    const SmoothProcess p(&rng, 0.5, 60.0, 600.0);
    for (double t = 0; t < 6000; t += 7.0) {
      const double v = p.Value(t);
      sum2 += v * v;
      ++n;
      const double num = (p.Value(t + 1e-3) - p.Value(t - 1e-3)) / 2e-3;
      ASSERT_NEAR(p.Rate(t), num, 1e-6);
    }
  }
  EXPECT_NEAR(std::sqrt(sum2 / n), 0.5, 0.05);
  Rng r(1);
  EXPECT_TRUE(SmoothProcess(&r, 0.0, 1, 2).empty());
}

TEST(ReceiverClock, IncrementsFollowTheAllanModelCovariance) {
  // Brown and Hwang two-state model: Q11 = h0/2 dt + 2 pi^2 h-2 dt^3 / 3, Q22 = 2 pi^2 h-2 dt
  ClockOptions o;
  o.h0 = 2e-19;
  o.hm2 = 2e-20;
  ReceiverClock clk(o, Rng(11));
  const double dt = 1.0;
  const int n = 40000;
  double s11 = 0, s22 = 0, s12 = 0;
  for (int i = 0; i < n; ++i) {
    const double b0 = clk.bias_s(), d0 = clk.drift();
    clk.Step(dt);
    const double w1 = clk.bias_s() - b0 - d0 * dt, w2 = clk.drift() - d0;
    s11 += w1 * w1;
    s22 += w2 * w2;
    s12 += w1 * w2;
  }
  const double q11 = o.h0 / 2 * dt + 2 * M_PI * M_PI * o.hm2 * dt * dt * dt / 3;
  const double q22 = 2 * M_PI * M_PI * o.hm2 * dt;
  const double q12 = M_PI * M_PI * o.hm2 * dt * dt;
  EXPECT_NEAR(s11 / n / q11, 1.0, 0.03);
  EXPECT_NEAR(s22 / n / q22, 1.0, 0.03);
  EXPECT_NEAR(s12 / n / q12, 1.0, 0.05);
}

TEST(ReceiverClock, MillisecondJumpsKeepTheBiasBounded) {
  ClockOptions o;
  o.initial_bias_max_s = 0.9e-3;
  o.initial_drift_sigma = 5e-6;  // a poor oscillator: it reaches 1 ms in minutes
  o.millisecond_jumps = true;
  ReceiverClock clk(o, Rng(3));
  for (int i = 0; i < 3600; ++i) {
    clk.Step(1.0);
    ASSERT_LT(std::fabs(clk.bias_s()), 1e-3);
  }
  EXPECT_GT(clk.jumps(), 0);
}

// The simulated clock's overlapping Allan deviation against the power-law
// model sigma_y^2(tau) = h0 / (2 tau) + (2 pi^2 / 3) h_-2 tau (Barnes et al.
// 1971; Van Dierendonck et al. 1984) with the published coefficients of
// Brown and Hwang, 4th ed., Table 9.1: TCXO h0 = 2e-19, h_-2 = 2e-20 (about
// 4.8e-10 at 1 s, 1.2e-9 at 10 s, 3.6e-9 at 100 s) and OCXO h0 = 2e-25,
// h_-2 = 6e-25 (2.0e-12 at 1 s, 6.3e-12 at 10 s).
TEST(ReceiverClock, AllanDeviationMatchesThePublishedOscillators) {
  for (ClockClass cls : {ClockClass::kTcxo, ClockClass::kOcxo}) {
    ClockOptions o;
    o.SetClockClass(cls);
    o.initial_bias_max_s = 0.0;
    o.initial_drift_sigma = 0.0;
    ReceiverClock clk(o, Rng(cls == ClockClass::kTcxo ? 5 : 6));
    std::vector<double> x(400000);
    for (double& xi : x) {
      xi = clk.bias_s();
      clk.Step(1.0);
    }
    const double h0 = cls == ClockClass::kTcxo ? 2e-19 : 2e-25, hm2 = cls == ClockClass::kTcxo ? 2e-20 : 6e-25;
    for (int m : {1, 10, 100}) {
      const double tau = m;
      const double published = std::sqrt(h0 / (2 * tau) + 2 * M_PI * M_PI / 3 * hm2 * tau);
      const double sim = ReceiverClock::OverlappingAllanDeviation(x, 1.0, m);
      EXPECT_NEAR(sim / published, 1.0, 0.08) << ClockClassNames()[static_cast<int>(cls)] << " tau " << tau;
    }
  }
  // the spot values quoted above, from the published coefficients alone
  EXPECT_NEAR(std::sqrt(2e-19 / 2 + 2 * M_PI * M_PI / 3 * 2e-20), 4.8e-10, 0.1e-10);
}

TEST(ReceiverClock, SteeringKeepsTheBiasNearZero) {
  ClockOptions o;
  o.SetClockClass(ClockClass::kTcxoSteered);
  o.initial_bias_max_s = 5e-4;
  o.initial_drift_sigma = 1e-7;
  ReceiverClock steered(o, Rng(9));
  ClockOptions f = o;
  f.SetClockClass(ClockClass::kTcxo);
  ReceiverClock free_clock(f, Rng(9));
  double max_steered = 0.0, max_free_change = 0.0;
  const double b0 = free_clock.bias_s();
  for (int i = 0; i < 7200; ++i) {
    steered.Step(1.0);
    free_clock.Step(1.0);
    max_steered = std::max(max_steered, std::fabs(steered.bias_s()));
    max_free_change = std::max(max_free_change, std::fabs(free_clock.bias_s() - b0));
  }
  // the TCXO's random-walk frequency noise over the loop's 30 s leaves a
  // fraction of a microsecond; the free clock wanders by microseconds in two hours
  EXPECT_LT(max_steered, 5e-7);
  EXPECT_GT(max_free_change, 1e-6);
  EXPECT_EQ(steered.jumps(), 0);
}

TEST(ClockOptions, ClassesSetTheirOscillatorAndJumps) {
  ClockOptions o;
  ClockClass c;
  ASSERT_TRUE(ClockClassFromName("tcxo_jumps", &c));
  o.SetClockClass(c);
  EXPECT_TRUE(o.millisecond_jumps);
  EXPECT_EQ(o.h0, 2e-19);
  ASSERT_TRUE(ClockClassFromName("ocxo", &c));
  o.SetClockClass(c);
  EXPECT_FALSE(o.millisecond_jumps);
  EXPECT_EQ(o.hm2, 6e-25);
  EXPECT_FALSE(ClockClassFromName("rubidium", &c));
  std::string why;
  o.SetClockClass(ClockClass::kTcxoSteered);
  o.millisecond_jumps = true;
  EXPECT_FALSE(o.IsValid(&why));
}

TEST(ClockOptions, Validation) {
  std::string why;
  ClockOptions o;
  EXPECT_TRUE(o.IsValid(&why));
  o.h0 = -1;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("h0"), std::string::npos);
}

}  // namespace
}  // namespace gvo::gnss
