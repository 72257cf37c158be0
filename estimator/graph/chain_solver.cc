#include "estimator/graph/chain_solver.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include <Eigen/Cholesky>

namespace gvo::est {

namespace {

constexpr int kDof = 12;  // pose tangent (6) and velocity (6) of one state
using Block = Eigen::Matrix<double, kDof, kDof>;
using Vec = Eigen::Matrix<double, kDof, 1>;
constexpr int kMaxRows = 12;      // no factor has more rows
constexpr int kMaxBlocks = 4;

// Checks that a factor's blocks lie on one state or two neighbours, within the buffers.
void CheckChainFactor(const ChainFactor& f, int n_states) {
  int lo = n_states, hi = -1;
  for (const auto& b : f.blocks) {
    if (b.first < 0 || b.first >= n_states) throw std::logic_error("SolveChain: a factor block outside the chain");
    lo = std::min(lo, b.first);
    hi = std::max(hi, b.first);
  }
  if (hi - lo > 1) throw std::logic_error("SolveChain: a factor joins states that are not neighbours");
  if (f.blocks.empty() || f.blocks.size() > kMaxBlocks || f.factor->ResidualSize() > kMaxRows)
    throw std::logic_error("SolveChain: a factor beyond the solver's block buffers");
}

using JacBuffers = std::array<Eigen::Matrix<double, kMaxRows, 6, Eigen::RowMajor>, kMaxBlocks>;
using ResBuffer = Eigen::Matrix<double, kMaxRows, 1>;

// H(a, b) += w2 J_a^T J_b, g(a) += w2 J_a^T r for a factor of M rows. With rec, each
// product is also written there, in the order Replay() adds them back.
template <int M>
void Accumulate(const ChainFactor& f, const JacBuffers& J, const ResBuffer& r, double w2, std::vector<Block>* D,
                std::vector<Block>* O, std::vector<Vec>* g, double* rec) {
  const size_t nb = f.blocks.size();
  const auto rm = r.template head<M>();
  Eigen::Matrix<double, 6, 1> t;
  Eigen::Matrix<double, 6, 6> P;
  for (size_t a = 0; a < nb; ++a) {
    const int sa = f.blocks[a].first, oa = f.blocks[a].second ? 0 : 6;
    const auto Ja = J[a].template topRows<M>();
    t.noalias() = w2 * Ja.transpose().lazyProduct(rm);
    (*g)[sa].template segment<6>(oa) += t;
    if (rec) rec = std::copy(t.data(), t.data() + 6, rec);
    for (size_t b = 0; b < nb; ++b) {
      const int sb = f.blocks[b].first, ob = f.blocks[b].second ? 0 : 6;
      if (sa != sb && sa != sb + 1) continue;
      P.noalias() = w2 * Ja.transpose().lazyProduct(J[b].template topRows<M>());
      (sa == sb ? (*D)[sa] : (*O)[sa]).template block<6, 6>(oa, ob) += P;
      if (rec) rec = std::copy(P.data(), P.data() + 36, rec);
    }
  }
}

// The number of doubles Accumulate() records for a factor.
size_t RecordSize(const ChainFactor& f) {
  size_t n = 0;
  for (const auto& a : f.blocks) {
    n += 6;
    for (const auto& b : f.blocks)
      if (a.first == b.first || a.first == b.first + 1) n += 36;
  }
  return n;
}

// Adds a factor's recorded products back, in Accumulate()'s order.
void Replay(const ChainFactor& f, const double* rec, std::vector<Block>* D, std::vector<Block>* O, std::vector<Vec>* g) {
  for (const auto& fa : f.blocks) {
    const int sa = fa.first, oa = fa.second ? 0 : 6;
    (*g)[sa].segment<6>(oa) += Eigen::Map<const Eigen::Matrix<double, 6, 1>>(rec);
    rec += 6;
    for (const auto& fb : f.blocks) {
      const int sb = fb.first, ob = fb.second ? 0 : 6;
      if (sa != sb && sa != sb + 1) continue;
      (sa == sb ? (*D)[sa] : (*O)[sa]).block<6, 6>(oa, ob) += Eigen::Map<const Eigen::Matrix<double, 6, 6>>(rec);
      rec += 36;
    }
  }
}

void AccumulateDynamic(const ChainFactor& f, int m, const JacBuffers& J, const ResBuffer& r, double w2,
                       std::vector<Block>* D, std::vector<Block>* O, std::vector<Vec>* g) {
  const size_t nb = f.blocks.size();
  for (size_t a = 0; a < nb; ++a) {
    const int sa = f.blocks[a].first, oa = f.blocks[a].second ? 0 : 6;
    const auto Ja = J[a].topRows(m);
    (*g)[sa].segment<6>(oa).noalias() += w2 * Ja.transpose().lazyProduct(r.head(m));
    for (size_t b = 0; b < nb; ++b) {
      const int sb = f.blocks[b].first, ob = f.blocks[b].second ? 0 : 6;
      if (sa == sb)
        (*D)[sa].block<6, 6>(oa, ob).noalias() += w2 * Ja.transpose().lazyProduct(J[b].topRows(m));
      else if (sa == sb + 1)
        (*O)[sa].block<6, 6>(oa, ob).noalias() += w2 * Ja.transpose().lazyProduct(J[b].topRows(m));
    }
  }
}

class Chain {
 public:
  Chain(const std::vector<ChainState>& states, const std::vector<ChainFactor>& factors)
      : states_(states), factors_(factors), n_(static_cast<int>(states.size())) {
    for (const auto& f : factors) CheckChainFactor(f, n_);
    D_.resize(n_);
    O_.resize(n_);
    g_.resize(n_);
    Dc_.resize(n_);
    Oc_.resize(n_);
    gc_.resize(n_);
    L_.resize(n_);
    B_.resize(n_);
  }

  double* Ptr(const std::pair<int, bool>& b) const { return b.second ? states_[b.first].pose : states_[b.first].vel; }

  // The cost and the reweighted normal equations H = J^T W J, g = J^T W r at the current
  // states, into the candidate buffers (Accept() makes them the current ones): a trial step
  // is evaluated once, with its Jacobians, instead of once for the cost and again if accepted.
  double Linearise() {
    auto& D_ = Dc_;
    auto& O_ = Oc_;
    auto& g_ = gc_;
    for (int i = 0; i < n_; ++i) {
      D_[i].setZero();
      O_[i].setZero();
      g_[i].setZero();
    }
    double cost = 0.0;
    std::array<const double*, kMaxBlocks> ptrs{};
    JacBuffers J;
    std::array<double*, kMaxBlocks> jp{};
    ResBuffer r;
    for (size_t k = 0; k < factors_.size(); ++k) {
      const ChainFactor& f = factors_[k];
      const int m = f.factor->ResidualSize();
      for (size_t i = 0; i < f.blocks.size(); ++i) {
        ptrs[i] = Ptr(f.blocks[i]);
        jp[i] = J[i].data();
      }
      // the same block values as at the factor's last evaluation: its products again
      ChainEvaluationCache* c = f.cache;
      if (c && Matches(f, ptrs, *c)) {
        cost += c->cost;
        Replay(f, c->products.data(), &D_, &O_, &g_);
        continue;
      }
      // the factor writes an m x 6 row-major block: keep the buffers' leading dimension 6
      f.factor->Evaluate(ptrs.data(), r.data(), jp.data());
      const double s = r.head(m).squaredNorm();
      double w = 1.0, term;
      if (f.loss) {
        double rho[3];
        f.loss->Evaluate(s, rho);
        term = 0.5 * rho[0];
        w = std::sqrt(std::max(rho[1], 0.0));
      } else {
        term = 0.5 * s;
      }
      cost += term;
      double* rec = nullptr;
      if (c) {
        c->valid = m == 1 || m == 3 || m == 4 || m == 6 || m == 12;
        if (c->valid) {
          c->inputs.clear();
          for (size_t i = 0; i < f.blocks.size(); ++i)
            c->inputs.insert(c->inputs.end(), ptrs[i], ptrs[i] + BlockSize(f.blocks[i]));
          c->cost = term;
          c->products.resize(RecordSize(f));
          rec = c->products.data();
        }
      }
      // block by block: H(a, b) += w^2 J_a^T J_b and g(a) += w^2 J_a^T r, into the diagonal
      // block of a state or the (i, i-1) coupling block (the symmetric one is implied); with
      // the row count fixed at compile time for the factors' sizes (the same sums in the same
      // order, unrolled)
      const double w2 = w * w;
      switch (m) {
        case 1: Accumulate<1>(f, J, r, w2, &D_, &O_, &g_, rec); break;
        case 3: Accumulate<3>(f, J, r, w2, &D_, &O_, &g_, rec); break;
        case 4: Accumulate<4>(f, J, r, w2, &D_, &O_, &g_, rec); break;
        case 6: Accumulate<6>(f, J, r, w2, &D_, &O_, &g_, rec); break;
        case 12: Accumulate<12>(f, J, r, w2, &D_, &O_, &g_, rec); break;
        default: AccumulateDynamic(f, m, J, r, w2, &D_, &O_, &g_); break;
      }
    }
    return cost;
  }

  static size_t BlockSize(const std::pair<int, bool>& b) { return b.second ? kPoseSize : kVelocitySize; }

  // Whether the factor's blocks hold exactly the values its cached products were made at.
  static bool Matches(const ChainFactor& f, const std::array<const double*, kMaxBlocks>& ptrs,
                      const ChainEvaluationCache& c) {
    if (!c.valid) return false;
    const double* in = c.inputs.data();
    for (size_t i = 0; i < f.blocks.size(); ++i) {
      const size_t n = BlockSize(f.blocks[i]);
      if (!std::equal(ptrs[i], ptrs[i] + n, in)) return false;
      in += n;
    }
    return true;
  }

  // Block Cholesky of H (with a small diagonal regularisation, as a solver's minimum
  // diagonal), then h = -H^-1 g. Returns false when a block is not positive definite.
  // The 12x12 kernels are written out (fixed bounds the compiler unrolls): Eigen's LLT and
  // triangular solves take their general, blocked paths for a fixed 12x12 and cost several
  // times more here.
  bool GaussNewton(std::vector<Vec>* h) {
    for (int i = 0; i < n_; ++i) {
      Block& S = L_[i];  // factorised in place: L_i in its lower triangle
      S = D_[i];
      for (int d = 0; d < kDof; ++d) S(d, d) += 1e-10 + 1e-9 * S(d, d);
      if (i > 0) {
        // B_i = O_i L_{i-1}^-T, column by column (B L^T = O; the matrices are column-major,
        // so each step is a whole-column operation), then S -= B_i B_i^T
        const Block& Lp = L_[i - 1];
        Block& B = B_[i];
        for (int c = 0; c < kDof; ++c) {
          Vec col = O_[i].col(c);
          for (int k = 0; k < c; ++k) col -= Lp(c, k) * B.col(k);
          B.col(c) = col / Lp(c, c);
        }
        S.noalias() -= B.lazyProduct(B.transpose());
      }
      if (!CholeskyLower(&S)) return false;
    }
    std::vector<Vec>& y = y_;
    y.resize(n_);
    for (int i = 0; i < n_; ++i) {
      Vec b = -g_[i];
      if (i > 0) b.noalias() -= B_[i].lazyProduct(y[i - 1]);
      ForwardSolve(L_[i], &b);
      y[i] = b;
    }
    h->resize(n_);
    for (int i = n_ - 1; i >= 0; --i) {
      Vec b = y[i];
      if (i + 1 < n_) b.noalias() -= B_[i + 1].transpose().lazyProduct((*h)[i + 1]);
      BackSolveTransposed(L_[i], &b);
      (*h)[i] = b;
    }
    for (const auto& v : *h)
      if (!v.allFinite()) return false;
    return true;
  }

  // A = L L^T for a symmetric A (its lower triangle is read); L replaces it, zero above the
  // diagonal. Left-looking by whole columns: column j is A's minus L(j, k) times column k
  // for k < j (their entries above j are not needed and are cleared). False unless
  // positive definite.
  static bool CholeskyLower(Block* A) {
    Block& a = *A;
    for (int j = 0; j < kDof; ++j) {
      Vec v = a.col(j);
      for (int k = 0; k < j; ++k) v -= a(j, k) * a.col(k);
      const double d = v[j];
      if (!(d > 0.0)) return false;
      v /= std::sqrt(d);
      for (int r = 0; r < j; ++r) v[r] = 0.0;
      a.col(j) = v;
    }
    return true;
  }

  // b <- L^-1 b, L lower triangular
  static void ForwardSolve(const Block& L, Vec* b) {
    Vec& x = *b;
    for (int k = 0; k < kDof; ++k) {
      x[k] /= L(k, k);
      for (int i = k + 1; i < kDof; ++i) x[i] -= L(i, k) * x[k];
    }
  }

  // b <- L^-T b
  static void BackSolveTransposed(const Block& L, Vec* b) {
    Vec& x = *b;
    for (int i = kDof - 1; i >= 0; --i) {
      // row i of L^T is column i of L
      double v = x[i];
      for (int k = i + 1; k < kDof; ++k) v -= L(k, i) * x[k];
      x[i] = v / L(i, i);
    }
  }

  // v^T H v
  double Quadratic(const std::vector<Vec>& v) const {
    double q = 0.0;
    for (int i = 0; i < n_; ++i) {
      q += v[i].dot(D_[i].lazyProduct(v[i]));  // (lazy: inline, not Eigen's gemv kernel)
      if (i > 0) q += 2.0 * v[i].dot(O_[i].lazyProduct(v[i - 1]));
    }
    return q;
  }

  const std::vector<Vec>& gradient() const { return g_; }

  void Accept() {
    D_.swap(Dc_);
    O_.swap(Oc_);
    g_.swap(gc_);
  }

  // x <- x [+] h: left perturbation of the poses, addition for the velocities
  void Apply(const std::vector<Vec>& h) const {
    const PoseManifold manifold;
    double out[kPoseSize];
    for (int i = 0; i < n_; ++i) {
      manifold.Plus(states_[i].pose, h[i].data(), out);
      std::copy(out, out + kPoseSize, states_[i].pose);
      for (int d = 0; d < 6; ++d) states_[i].vel[d] += h[i][6 + d];
    }
  }

  void Save(std::vector<double>* buf) const {
    buf->resize(static_cast<size_t>(n_) * (kPoseSize + kVelocitySize));
    double* p = buf->data();
    for (const auto& s : states_) {
      p = std::copy(s.pose, s.pose + kPoseSize, p);
      p = std::copy(s.vel, s.vel + kVelocitySize, p);
    }
  }

  void Restore(const std::vector<double>& buf) const {
    const double* p = buf.data();
    for (const auto& s : states_) {
      std::copy(p, p + kPoseSize, s.pose);
      p += kPoseSize;
      std::copy(p, p + kVelocitySize, s.vel);
      p += kVelocitySize;
    }
  }

  double StateNorm() const {
    double s = 0.0;
    for (const auto& st : states_) {
      for (int d = 4; d < kPoseSize; ++d) s += st.pose[d] * st.pose[d];
      for (int d = 0; d < kVelocitySize; ++d) s += st.vel[d] * st.vel[d];
    }
    return std::sqrt(s);
  }

 private:
  const std::vector<ChainState>& states_;
  const std::vector<ChainFactor>& factors_;
  int n_;
  std::vector<Block> D_, O_, L_, B_;  // diagonal, (i, i-1) blocks; factor and its coupling
  std::vector<Vec> g_, y_;
  std::vector<Block> Dc_, Oc_;        // the candidate's
  std::vector<Vec> gc_;
};

double Norm(const std::vector<Vec>& v) {
  double s = 0.0;
  for (const auto& x : v) s += x.squaredNorm();
  return std::sqrt(s);
}

double Dot(const std::vector<Vec>& a, const std::vector<Vec>& b) {
  double s = 0.0;
  for (size_t i = 0; i < a.size(); ++i) s += a[i].dot(b[i]);
  return s;
}

}  // namespace

bool ChainSolverOptions::IsValid(std::string* why) const {
  auto tolerance = [](double x) { return std::isfinite(x) && x >= 0.0; };
  if (max_iterations < 1) return *why = "chain solver: max_iterations must be >= 1", false;
  if (!tolerance(function_tolerance)) return *why = "chain solver: function_tolerance must be finite and >= 0", false;
  if (!tolerance(gradient_tolerance)) return *why = "chain solver: gradient_tolerance must be finite and >= 0", false;
  if (!tolerance(parameter_tolerance)) return *why = "chain solver: parameter_tolerance must be finite and >= 0", false;
  if (!(initial_radius > 0.0 && std::isfinite(initial_radius)))
    return *why = "chain solver: initial_radius must be finite and > 0", false;
  return true;
}

ChainSolverSummary SolveChain(const std::vector<ChainState>& states, const std::vector<ChainFactor>& factors,
                              const ChainSolverOptions& opt) {
  std::string why;
  if (!opt.IsValid(&why)) throw std::invalid_argument(why);
  ChainSolverSummary sum;
  if (states.empty()) return sum;
  Chain chain(states, factors);
  double radius = opt.initial_radius;
  double cost = chain.Linearise();
  chain.Accept();
  sum.initial_cost = sum.final_cost = cost;
  std::vector<Vec> h_gn, step;
  std::vector<double> saved;
  const int n = static_cast<int>(states.size());
  for (int it = 0; it < opt.max_iterations; ++it) {
    ++sum.iterations;
    const std::vector<Vec>& g = chain.gradient();
    double g_max = 0.0;
    for (const auto& v : g) g_max = std::max(g_max, v.cwiseAbs().maxCoeff());
    if (g_max < opt.gradient_tolerance) break;
    if (!chain.GaussNewton(&h_gn)) break;
    // the dogleg step: Gauss-Newton if it fits, else towards the Cauchy point
    const double gn_norm = Norm(h_gn);
    step.resize(n);
    if (gn_norm <= radius) {
      step = h_gn;
    } else {
      const double gg = Dot(g, g), gHg = chain.Quadratic(g);
      const double alpha = gHg > 0.0 ? gg / gHg : radius / std::sqrt(gg);
      const double sd_norm = alpha * std::sqrt(gg);
      if (sd_norm >= radius) {
        for (int i = 0; i < n; ++i) step[i] = -(radius / std::sqrt(gg)) * g[i];
      } else {
        // p = a + beta (b - a) with a = -alpha g, b = h_gn, |p| = radius
        std::vector<Vec> a(n), d(n);
        for (int i = 0; i < n; ++i) {
          a[i] = -alpha * g[i];
          d[i] = h_gn[i] - a[i];
        }
        const double dd = Dot(d, d), ad = Dot(a, d), aa = Dot(a, a);
        const double beta = (-ad + std::sqrt(std::max(0.0, ad * ad + dd * (radius * radius - aa)))) / dd;
        for (int i = 0; i < n; ++i) step[i] = a[i] + beta * d[i];
      }
    }
    const double step_norm = Norm(step);
    if (step_norm < opt.parameter_tolerance * (chain.StateNorm() + opt.parameter_tolerance)) break;
    // the model's decrease: -(g^T h + 0.5 h^T H h)
    const double model_decrease = -(Dot(g, step) + 0.5 * chain.Quadratic(step));
    // a step that the model says cannot lower the cost by function_tolerance is not worth
    // evaluating: near the minimum the Gauss-Newton model is exact to second order, so
    // this is the actual-decrease test below one evaluation early (the states, and the
    // factors' cached products, stay at the last accepted point)
    if (gn_norm <= radius && model_decrease >= 0.0 && model_decrease < opt.function_tolerance * cost) break;
    chain.Save(&saved);
    chain.Apply(step);
    const double new_cost = chain.Linearise();
    const double rho = model_decrease > 0.0 ? (cost - new_cost) / model_decrease : -1.0;
    if (std::isfinite(new_cost) && new_cost < cost && rho > 1e-3) {
      ++sum.accepted;
      const double rel = (cost - new_cost) / std::max(cost, 1e-300);
      if (rho > 0.75) radius = std::max(radius, 3.0 * step_norm);
      else if (rho < 0.25) radius *= 0.5;
      chain.Accept();
      cost = new_cost;
      sum.final_cost = cost;
      if (rel < opt.function_tolerance) break;
    } else {
      chain.Restore(saved);
      radius *= 0.25;
      if (radius < 1e-12) break;
    }
  }
  return sum;
}

}  // namespace gvo::est
