#include "sensors/gnss/emulator/error_process.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace gvo::gnss {

SmoothProcess::SmoothProcess(Rng* rng, double sigma, double period_min_s, double period_max_s, int terms) {
  if (sigma <= 0.0 || terms <= 0) return;
  // equal power per term: variance of sum a_k sin(.) is sum a_k^2 / 2 = sigma^2
  const double a = sigma * std::sqrt(2.0 / terms);
  const double lmin = std::log(period_min_s), lmax = std::log(period_max_s);
  for (int k = 0; k < terms; ++k) {
    const double period = std::exp(rng->Uniform(lmin, lmax));
    amp_.push_back(a);
    omega_.push_back(2.0 * M_PI / period);
    phase_.push_back(rng->Uniform(0.0, 2.0 * M_PI));
  }
}

double SmoothProcess::Value(double t) const {
  double v = 0.0;
  for (size_t k = 0; k < amp_.size(); ++k) v += amp_[k] * std::sin(omega_[k] * t + phase_[k]);
  return v;
}

double SmoothProcess::Rate(double t) const {
  double v = 0.0;
  for (size_t k = 0; k < amp_.size(); ++k) v += amp_[k] * omega_[k] * std::cos(omega_[k] * t + phase_[k]);
  return v;
}

void SmoothProcess::ValueAndRate(double t, double* value, double* rate) const {
  double v = 0.0, r = 0.0;
  for (size_t k = 0; k < amp_.size(); ++k) {
    const double a = omega_[k] * t + phase_[k];
    const double sn = std::sin(a), cs = std::cos(a);
    v += amp_[k] * sn;
    r += amp_[k] * omega_[k] * cs;
  }
  *value = v;
  *rate = r;
}

const std::vector<std::string>& ClockClassNames() {
  static const std::vector<std::string> kNames = {"tcxo", "ocxo", "tcxo_steered", "tcxo_jumps"};
  return kNames;
}

bool ClockClassFromName(const std::string& name, ClockClass* c) {
  const auto& n = ClockClassNames();
  for (size_t i = 0; i < n.size(); ++i)
    if (n[i] == name) {
      *c = static_cast<ClockClass>(i);
      return true;
    }
  return false;
}

void ClockOptions::SetClockClass(ClockClass c) {
  clock_class = c;
  if (c == ClockClass::kOcxo) {
    h0 = 2e-25;
    hm2 = 6e-25;
  } else {
    h0 = 2e-19;
    hm2 = 2e-20;
  }
  millisecond_jumps = c == ClockClass::kTcxoJumps;
}

void ClockOptions::Check(Checker c) const {
  c.Range("h0", h0, "[0, 1e-15)");
  c.Range("hm2", hm2, "[0, 1e-15)");
  c.Range("initial_bias_max_s", initial_bias_max_s, "[0, 1e-3]");
  c.Range("initial_drift_sigma", initial_drift_sigma, "[0, 1e-5]");
  c.Range("steering_time_constant_s", steering_time_constant_s, "[1, 86400]");
  c.Require("millisecond_jumps", !(clock_class == ClockClass::kTcxoSteered && millisecond_jumps),
            "millisecond_jumps cannot be combined with class tcxo_steered");
}

bool ClockOptions::IsValid(std::string* why) const { return IsValidBy(*this, "", why); }

ReceiverClock::ReceiverClock(const ClockOptions& opt, Rng rng) : opt_(opt), rng_(rng) {
  bias_s_ = rng_.Uniform(-opt_.initial_bias_max_s, opt_.initial_bias_max_s);
  drift_ = rng_.Normal(0.0, opt_.initial_drift_sigma);
  if (opt_.clock_class == ClockClass::kTcxoSteered) {
    // a steered receiver has converged before the log starts (the draws above
    // are still made, so the stream's later samples do not depend on the class)
    bias_s_ = 0.0;
    drift_ = 0.0;
  }
}

double ReceiverClock::OverlappingAllanDeviation(const std::vector<double>& x, double tau0_s, int m) {
  const long n = static_cast<long>(x.size());
  if (m < 1 || n < 2L * m + 1) return 0.0;
  long double sum = 0.0L;
  for (long i = 0; i + 2L * m < n; ++i) {
    const long double d = static_cast<long double>(x[i + 2 * m]) - 2.0L * x[i + m] + x[i];
    sum += d * d;
  }
  const long count = n - 2L * m;
  const double tau = m * tau0_s;
  return std::sqrt(static_cast<double>(sum / (2.0L * count)) ) / tau;
}

void ReceiverClock::Step(double dt) {
  // exact discrete covariance of the two-state model
  const double sf = opt_.h0 / 2.0;
  const double sg = 2.0 * M_PI * M_PI * opt_.hm2;
  const double q11 = sf * dt + sg * dt * dt * dt / 3.0;
  const double q12 = sg * dt * dt / 2.0;
  const double q22 = sg * dt;
  // cholesky of [[q11 q12][q12 q22]]
  const double l11 = std::sqrt(q11);
  const double l21 = l11 > 0.0 ? q12 / l11 : 0.0;
  const double l22 = std::sqrt(std::max(0.0, q22 - l21 * l21));
  const double n1 = rng_.Normal(), n2 = rng_.Normal();
  if (opt_.clock_class == ClockClass::kTcxoSteered) {
    // frequency steering: the deterministic part follows the closed loop
    // drift' = -bias / T^2 - 2 drift / T (critically damped), integrated in
    // sub-steps of at most T / 20 (semi-implicit Euler); the oscillator's
    // noise over dt is then added as in the free clock
    const double T = opt_.steering_time_constant_s;
    const int n_sub = std::max(1, static_cast<int>(std::ceil(dt / (T / 20.0))));
    const double h = dt / n_sub;
    for (int i = 0; i < n_sub; ++i) {
      drift_ += -(bias_s_ / (T * T) + 2.0 * drift_ / T) * h;
      bias_s_ += drift_ * h;
    }
    bias_s_ += l11 * n1;
    drift_ += l21 * n1 + l22 * n2;
  } else {
    bias_s_ += drift_ * dt + l11 * n1;
    drift_ += l21 * n1 + l22 * n2;
  }
  if (opt_.millisecond_jumps && std::fabs(bias_s_) > 1e-3 - 1e-6) {
    bias_s_ -= std::copysign(1e-3, bias_s_);
    ++jumps_;
  }
}

}  // namespace gvo::gnss
