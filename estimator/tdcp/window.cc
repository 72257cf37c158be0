#include "estimator/tdcp/window.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include <Eigen/Cholesky>

namespace gvo::est::tdcp {

namespace {

ceres::Problem::Options ProblemOptions(bool fast_removal) {
  ceres::Problem::Options po;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.enable_fast_removal = fast_removal;
  return po;
}

}  // namespace

void MarginalSystem::Add(const Factor& f, const std::vector<const double*>& blocks, const std::vector<int>& cols,
                         const ceres::LossFunction* loss) {
  // fixed-capacity buffers: no factor has more than 12 rows or 4 blocks
  constexpr int kMaxRows = 12;
  using Rows6 = Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::RowMajor, kMaxRows, 6>;
  const int m = f.ResidualSize();
  const size_t n = blocks.size();
  if (m > kMaxRows || n > 4) throw std::logic_error("tdcp: a factor beyond the marginalisation buffers");
  std::array<const double*, 4> ptrs{};
  std::array<Rows6, 4> J;
  std::array<double*, 4> jp{};
  for (size_t i = 0; i < n; ++i) {
    ptrs[i] = blocks[i];
    J[i].setZero(m, 6);
    jp[i] = J[i].data();
  }
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxRows, 1> r(m);
  f.Evaluate(ptrs.data(), r.data(), jp.data());
  double w = 1.0;
  if (loss) {
    double rho[3];
    loss->Evaluate(r.squaredNorm(), rho);
    w = std::sqrt(std::max(rho[1], 0.0));
  }
  // block by block (a factor's blocks are distinct): H(a, b) += w^2 J_a^T J_b, g(a) += w^2 J_a^T r
  const double w2 = w * w;
  for (size_t i = 0; i < n; ++i) {
    const int ci = cols[i];
    g_.segment<6>(ci).noalias() += w2 * J[i].transpose().lazyProduct(r);
    for (size_t k = 0; k < n; ++k) H_.block<6, 6>(ci, cols[k]).noalias() += w2 * J[i].transpose().lazyProduct(J[k]);
  }
}

void MarginalSystem::Prior(Matrix12d* R, Vector12d* b) const {
  const Matrix12d H00 = H_.topLeftCorner<12, 12>() + 1e-9 * Matrix12d::Identity();
  const Eigen::LDLT<Matrix12d> H00inv(H00);
  const Matrix12d Hs = H_.bottomRightCorner<12, 12>() - H_.bottomLeftCorner<12, 12>() * H00inv.solve(H_.topRightCorner<12, 12>());
  const Vector12d gs = g_.tail<12>() - H_.bottomLeftCorner<12, 12>() * H00inv.solve(g_.head<12>());
  const Eigen::LLT<Matrix12d> llt(0.5 * (Hs + Hs.transpose()) + 1e-9 * Matrix12d::Identity());
  const Matrix12d L = llt.matrixL();
  *R = L.transpose();
  *b = L.triangularView<Eigen::Lower>().solve(gs);
}

Window::Window(const TdcpOptions& opt) : opt_(opt) {
  if (opt_.robust != RobustLoss::kNone) loss_.reset(new ceres::LossFunctionWrapper(MakeLoss(opt_.robust_k), ceres::TAKE_OWNERSHIP));
  use_ceres_ = opt_.solver == WindowSolver::kCeres;
  if (use_ceres_) problem_ = std::make_unique<ceres::Problem>(ProblemOptions(true));
}

double* Window::BlockPtr(std::deque<State>& states, const BlockRef& b) {
  const long i = b.first - states.front().id;
  State* s = (i >= 0 && i < static_cast<long>(states.size())) ? &states[i] : nullptr;
  return b.second ? s->pose : s->vel;
}

ceres::ResidualBlockId Window::AddResidual(ceres::Problem* problem, std::deque<State>& states, const WindowFactor& f) {
  std::vector<double*> blocks;
  for (const auto& b : f.blocks) blocks.push_back(BlockPtr(states, b));
  return problem->AddResidualBlock(MakeCeresCost(f.f), f.robust ? loss_.get() : nullptr, blocks);
}

void Window::PushState(const State& s) {
  states_.push_back(s);
  if (!use_ceres_) return;
  problem_->AddParameterBlock(states_.back().pose, kPoseSize, &manifold_);
  problem_->AddParameterBlock(states_.back().vel, kVelocitySize);
}

void Window::AddFactor(std::shared_ptr<const Factor> f, std::vector<BlockRef> blocks, bool robust) {
  factors_.push_back({std::move(f), std::move(blocks), robust});
  if (use_ceres_) factors_.back().rid = AddResidual(problem_.get(), states_, factors_.back());
}

void Window::ReplacePrior(std::shared_ptr<const Factor> prior, long id) {
  if (prior_rid_) problem_->RemoveResidualBlock(prior_rid_);
  prior_ = std::move(prior);
  prior_id_ = id;
  if (use_ceres_) prior_rid_ = AddResidual(problem_.get(), states_, {prior_, {{id, true}, {id, false}}, false});
}

void Window::SetPrior(std::shared_ptr<const Factor> prior, long id) {
  ReplacePrior(std::move(prior), id);
  if (opt_.batch) batch_priors_.push_back({prior_, {{id, true}, {id, false}}, false});
}

void Window::RemoveNewest(size_t n, const std::vector<bool>& keep) {
  std::vector<WindowFactor> kept(factors_.begin(), factors_.end() - static_cast<long>(n));
  for (size_t i = 0; i < n; ++i) {
    const WindowFactor& f = factors_[factors_.size() - n + i];
    if (keep[i]) {
      kept.push_back(f);
    } else if (use_ceres_) {
      problem_->RemoveResidualBlock(f.rid);
    }
  }
  factors_.swap(kept);
}

double Window::AbsResidual(const WindowFactor& f) {
  std::vector<const double*> ptrs;
  for (const auto& b : f.blocks) ptrs.push_back(BlockPtr(states_, b));
  double r = 0.0;
  f.f->Evaluate(ptrs.data(), &r, nullptr);
  return std::fabs(r);
}

ceres::LossFunction* Window::MakeLoss(double k) const {
  switch (opt_.robust) {
    case RobustLoss::kDcs:
      return new DcsLoss(k);
    case RobustLoss::kCauchy:
      return new ceres::CauchyLoss(k);
    case RobustLoss::kHuber:
      return new ceres::HuberLoss(k);
    case RobustLoss::kNone:
      break;
  }
  throw std::logic_error("Window::MakeLoss: no loss for robust: none");
}

void Window::SolveCeres(int iterations, ceres::Problem* problem) const {
  ceres::Solver::Options so;
  so.trust_region_strategy_type = ceres::DOGLEG;
  so.linear_solver_type = opt_.linear_solver == LinearSolver::kDenseQr                 ? ceres::DENSE_QR
                          : opt_.linear_solver == LinearSolver::kSparseNormalCholesky ? ceres::SPARSE_NORMAL_CHOLESKY
                                                                                      : ceres::DENSE_NORMAL_CHOLESKY;
  so.max_num_iterations = iterations;
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary summary;
  ceres::Solve(so, problem, &summary);
}

void Window::Solve() {
  if (loss_ && opt_.gnc_steps > 0) {
    for (int n = opt_.gnc_steps; n >= 1; --n) {
      loss_->Reset(MakeLoss(opt_.robust_k * std::ldexp(1.0, n)), ceres::TAKE_OWNERSHIP);
      for (auto& f : factors_) f.cache->valid = false;
      SolveOnce();
    }
    loss_->Reset(MakeLoss(opt_.robust_k), ceres::TAKE_OWNERSHIP);
    // the clock-free factors' own values depend on the loss: the chain solver's copies go
    for (auto& f : factors_) f.cache->valid = false;
  }
  SolveOnce();
}

void Window::SolveOnce() {
  if (use_ceres_) {
    SolveCeres(opt_.max_iterations, problem_.get());
    return;
  }
  SolveChainOnce();
}

void Window::SolveChainOnce() {
  // the window as a chain: state i is states_[i], factors by state index
  chain_states_.clear();
  for (auto& st : states_) chain_states_.push_back({st.pose, st.vel});
  const long id0 = states_.front().id;
  chain_factors_.resize(factors_.size() + (prior_ ? 1 : 0));
  size_t k = 0;
  auto add = [&](const Factor* f, const std::vector<BlockRef>& blocks, bool robust, ChainEvaluationCache* cache) {
    ChainFactor& cf = chain_factors_[k++];
    cf.factor = f;
    cf.blocks.clear();
    for (const auto& b : blocks) cf.blocks.push_back({static_cast<int>(b.first - id0), b.second});
    cf.loss = robust ? loss_.get() : nullptr;
    cf.cache = cache;
  };
  // a new prior has no evaluation yet
  if (prior_ != cached_prior_) {
    prior_cache_ = ChainEvaluationCache{};
    cached_prior_ = prior_;
  }
  if (prior_) add(prior_.get(), {{prior_id_, true}, {prior_id_, false}}, false, &prior_cache_);
  // (the cache holds the factor's own residual and Jacobians: the robust weight is applied after)
  for (const auto& f : factors_) add(f.f.get(), f.blocks, f.robust, f.cache.get());
  ChainSolverOptions co;
  co.max_iterations = opt_.max_iterations;
  co.function_tolerance = opt_.function_tolerance;
  const ChainSolverSummary sum = SolveChain(chain_states_, chain_factors_, co);
  solver_iterations_ += sum.iterations;
  ++solves_;
}

void Window::MarginalizeOldest() {
  const long id0 = states_.front().id, id1 = states_[1].id;
  MarginalSystem sys;
  auto accumulate = [&](const WindowFactor& f) {
    std::vector<const double*> ptrs;
    std::vector<int> cols;
    for (const auto& b : f.blocks) {
      ptrs.push_back(BlockPtr(states_, b));
      cols.push_back((b.first == id0 ? 0 : 12) + (b.second ? 0 : 6));
    }
    sys.Add(*f.f, ptrs, cols, f.robust ? loss_.get() : nullptr);
  };
  if (prior_ && prior_id_ == id0) accumulate({prior_, {{id0, true}, {id0, false}}, false});
  std::vector<WindowFactor> keep;
  keep.reserve(factors_.size());
  for (auto& f : factors_) {
    bool touches = false;
    for (const auto& b : f.blocks) touches |= b.first == id0;
    if (touches) {
      accumulate(f);
      if (use_ceres_) problem_->RemoveResidualBlock(f.rid);
      if (opt_.batch) {
        batch_factors_.push_back(f);  // the smoother keeps what the filter folds away
        batch_factors_.back().cache.reset();  // (it solves with Ceres: the chain solver's products go)
      }
    } else {
      keep.push_back(std::move(f));  // factors_ is replaced by keep below
    }
  }
  Matrix12d R;
  Vector12d b;
  sys.Prior(&R, &b);
  const State& s1 = states_[1];
  auto prior = std::make_shared<PoseVelocityPriorFactor>(PoseFromBlock(s1.pose), Eigen::Map<const Vector6d>(s1.vel), R, b);
  factors_.swap(keep);
  if (opt_.batch) batch_states_.push_back(states_.front());
  if (prior_rid_) problem_->RemoveResidualBlock(prior_rid_);
  prior_rid_ = nullptr;
  if (use_ceres_) {
    problem_->RemoveParameterBlock(states_.front().pose);
    problem_->RemoveParameterBlock(states_.front().vel);
  }
  states_.pop_front();
  ReplacePrior(prior, id1);
}

std::deque<State> Window::SolveAll() {
  for (const auto& s : states_) batch_states_.push_back(s);
  batch_factors_.insert(batch_factors_.end(), factors_.begin(), factors_.end());
  std::deque<State> all(batch_states_.begin(), batch_states_.end());
  // the first prior only: later ones summarise factors that are all here
  const std::shared_ptr<const Factor> first_prior = batch_priors_.empty() ? nullptr : batch_priors_.front().f;
  const long prior_id = batch_priors_.empty() ? all.front().id : batch_priors_.front().blocks[0].first;
  // a problem of its own for all the states and factors
  ceres::Problem problem(ProblemOptions(false));
  for (auto& s : all) {
    problem.AddParameterBlock(s.pose, kPoseSize, &manifold_);
    problem.AddParameterBlock(s.vel, kVelocitySize);
  }
  if (first_prior) AddResidual(&problem, all, {first_prior, {{prior_id, true}, {prior_id, false}}, false});
  for (const auto& f : batch_factors_) AddResidual(&problem, all, f);
  SolveCeres(opt_.batch_iterations, &problem);
  return all;
}

}  // namespace gvo::est::tdcp
