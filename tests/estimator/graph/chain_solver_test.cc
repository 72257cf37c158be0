// The chain solver against Ceres (an independent solver of the same least-squares problem)
// on random windows of WNOA, nonholonomic, zero-velocity and prior factors, with and
// without a robust loss; its evaluation caches against solving without them; and its
// contract on the chain structure.
#include "estimator/graph/chain_solver.h"

#include <cmath>
#include <memory>
#include <stdexcept>

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include "sensors/common/rng.h"

namespace gvo::est {
namespace {

Vector6d RandomVector6(Rng* rng, double s) {
  Vector6d v;
  for (int i = 0; i < 6; ++i) v[i] = rng->Uniform(-s, s);
  return v;
}

// A window of n states: a prior on the first, WNOA between neighbours, a nonholonomic
// factor on every velocity, and "position fixes" (a pose prior with a random offset) on
// some states, so that the minimum is not the start.
struct Window {
  std::vector<std::vector<double>> poses, vels;
  std::vector<std::shared_ptr<const Factor>> factors;
  std::vector<std::vector<std::pair<int, bool>>> blocks;
  std::vector<bool> robust;
};

Window MakeWindow(Rng* rng, int n) {
  Window w;
  Vector6d qc;
  qc << 0.5, 0.01, 0.1, 0.01, 0.01, 0.1;
  Eigen::Matrix4d T = Se3Exp(RandomVector6(rng, 3.0));
  Vector6d v = Vector6d::Zero();
  v[0] = 2.0;
  v[5] = 0.1;
  for (int i = 0; i < n; ++i) {
    // the start: the true motion, perturbed
    const Eigen::Matrix4d Ti = Se3Exp(RandomVector6(rng, 0.3)) * T;
    std::vector<double> p(kPoseSize), ve(kVelocitySize);
    PoseToBlock(Ti, p.data());
    const Vector6d vi = v + RandomVector6(rng, 0.3);
    for (int k = 0; k < 6; ++k) ve[k] = vi[k];
    w.poses.push_back(p);
    w.vels.push_back(ve);
    if (i == 0) {
      Matrix12d R = Matrix12d::Identity() * 10.0;
      w.factors.push_back(std::make_shared<PoseVelocityPriorFactor>(T, v, R, Vector12d::Zero()));
      w.blocks.push_back({{0, true}, {0, false}});
      w.robust.push_back(false);
    } else {
      w.factors.push_back(std::make_shared<WnoaFactor>(1.0, qc));
      w.blocks.push_back({{i - 1, true}, {i - 1, false}, {i, true}, {i, false}});
      w.robust.push_back(false);
    }
    w.factors.push_back(std::make_shared<NonholonomicFactor>(0.1, 0.1, 0.1, 0.1));
    w.blocks.push_back({{i, false}});
    w.robust.push_back(false);
    if (i % 3 == 2) {
      // a fix near the truth; one in four far off (an outlier for the robust loss)
      const double off = (i % 4 == 0) ? 5.0 : 0.05;
      Matrix12d R = Matrix12d::Zero();
      R.topLeftCorner<6, 6>() = Matrix6d::Identity() * 20.0;
      R.bottomRightCorner<6, 6>() = Matrix6d::Identity() * 1e-3;
      w.factors.push_back(std::make_shared<PoseVelocityPriorFactor>(Se3Exp(RandomVector6(rng, off)) * T, v, R,
                                                                    Vector12d::Zero()));
      w.blocks.push_back({{i, true}, {i, false}});
      w.robust.push_back(true);
    }
    T = Se3Exp(-1.0 * v) * T;
  }
  return w;
}

void SolveWithCeres(Window* w, const ceres::LossFunction* loss) {
  ceres::Problem::Options po;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  PoseManifold manifold;
  for (auto& p : w->poses) problem.AddParameterBlock(p.data(), kPoseSize, &manifold);
  for (size_t k = 0; k < w->factors.size(); ++k) {
    std::vector<double*> b;
    for (const auto& [i, is_pose] : w->blocks[k]) b.push_back(is_pose ? w->poses[i].data() : w->vels[i].data());
    problem.AddResidualBlock(MakeCeresCost(w->factors[k]), w->robust[k] ? const_cast<ceres::LossFunction*>(loss) : nullptr,
                             b);
  }
  ceres::Solver::Options so;
  so.trust_region_strategy_type = ceres::DOGLEG;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = 200;
  so.function_tolerance = 1e-14;
  so.gradient_tolerance = 1e-14;
  so.parameter_tolerance = 1e-12;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
}

ChainSolverSummary SolveWithChain(Window* w, const ceres::LossFunction* loss) {
  std::vector<ChainState> states;
  for (size_t i = 0; i < w->poses.size(); ++i) states.push_back({w->poses[i].data(), w->vels[i].data()});
  std::vector<ChainFactor> factors;
  for (size_t k = 0; k < w->factors.size(); ++k)
    factors.push_back({w->factors[k].get(), w->blocks[k], w->robust[k] ? loss : nullptr});
  ChainSolverOptions o;
  o.max_iterations = 200;
  o.function_tolerance = 1e-14;
  o.gradient_tolerance = 1e-14;
  o.parameter_tolerance = 1e-12;
  return SolveChain(states, factors, o);
}

void ExpectSameMinimum(const Window& a, const Window& b, double tol) {
  for (size_t i = 0; i < a.poses.size(); ++i) {
    const Vector6d d = Se3Log(PoseFromBlock(a.poses[i].data()) * Se3Inverse(PoseFromBlock(b.poses[i].data())));
    EXPECT_LT(d.norm(), tol) << "pose " << i;
    for (int k = 0; k < 6; ++k) EXPECT_NEAR(a.vels[i][k], b.vels[i][k], tol) << "velocity " << i;
  }
}

TEST(ChainSolver, MatchesCeresOnRandomWindows) {
  Rng rng(5);
  for (int trial = 0; trial < 8; ++trial) {
    Window w = MakeWindow(&rng, 10);
    Window c = w;
    const ChainSolverSummary s = SolveWithChain(&w, nullptr);
    SolveWithCeres(&c, nullptr);
    EXPECT_LT(s.final_cost, s.initial_cost);
    EXPECT_GT(s.accepted, 0);
    ExpectSameMinimum(w, c, 1e-6);
  }
}

TEST(ChainSolver, MatchesCeresWithARobustLoss) {
  // Ceres applies the loss through its corrector, this solver by reweighting: both reach
  // the same stationary point of the same cost
  Rng rng(6);
  const ceres::CauchyLoss loss(2.0);
  for (int trial = 0; trial < 8; ++trial) {
    Window w = MakeWindow(&rng, 12);
    Window c = w;
    SolveWithChain(&w, &loss);
    SolveWithCeres(&c, &loss);
    ExpectSameMinimum(w, c, 1e-5);
  }
}

// Two solves in a row (a window solved again from where it stopped), with and without the
// factors' evaluation caches: the cached products must give the same states bit for bit.
TEST(ChainSolver, CachedProductsGiveTheSameStatesBitForBit) {
  Rng rng(8);
  const ceres::CauchyLoss loss(2.0);
  for (int trial = 0; trial < 4; ++trial) {
    Window plain = MakeWindow(&rng, 10);
    Window cached = plain;
    std::vector<ChainEvaluationCache> caches(cached.factors.size());
    auto solve = [&](Window* w, bool use_cache, int iterations) {
      std::vector<ChainState> states;
      for (size_t i = 0; i < w->poses.size(); ++i) states.push_back({w->poses[i].data(), w->vels[i].data()});
      std::vector<ChainFactor> factors;
      for (size_t k = 0; k < w->factors.size(); ++k)
        factors.push_back({w->factors[k].get(), w->blocks[k], w->robust[k] ? &loss : nullptr,
                           use_cache ? &caches[k] : nullptr});
      ChainSolverOptions o;
      o.max_iterations = iterations;
      return SolveChain(states, factors, o);
    };
    for (int iterations : {2, 3, 50}) {
      const ChainSolverSummary a = solve(&plain, false, iterations);
      const ChainSolverSummary b = solve(&cached, true, iterations);
      EXPECT_EQ(a.iterations, b.iterations);
      EXPECT_EQ(a.final_cost, b.final_cost);
      for (size_t i = 0; i < plain.poses.size(); ++i) {
        for (int k = 0; k < kPoseSize; ++k) EXPECT_EQ(plain.poses[i][k], cached.poses[i][k]) << "pose " << i;
        for (int k = 0; k < kVelocitySize; ++k) EXPECT_EQ(plain.vels[i][k], cached.vels[i][k]) << "velocity " << i;
      }
    }
    // the next solve starts at the cached block values: the caches are used (a changed cached
    // cost shows in the initial cost), and a factor whose block moved is evaluated afresh
    ASSERT_TRUE(caches[0].valid);
    Window copy = cached;
    const double cost_plain = solve(&copy, false, 1).initial_cost;
    caches[0].cost += 1000.0;
    EXPECT_NEAR(solve(&cached, true, 1).initial_cost - cost_plain, 1000.0, 1e-6);
    copy = cached;
    copy.vels[0][0] += 1e-3;
    cached.vels[0][0] += 1e-3;
    caches[0].cost += 1000.0;
    EXPECT_EQ(solve(&cached, true, 1).initial_cost, solve(&copy, false, 1).initial_cost);
  }
}

TEST(ChainSolver, OneStateAndAnEmptyChain) {
  Rng rng(7);
  Window w = MakeWindow(&rng, 1);
  Window c = w;
  SolveWithChain(&w, nullptr);
  SolveWithCeres(&c, nullptr);
  ExpectSameMinimum(w, c, 1e-8);
  EXPECT_EQ(SolveChain({}, {}, ChainSolverOptions{}).iterations, 0);
}

TEST(ChainSolver, RejectsFactorsThatSkipAState) {
  Rng rng(8);
  Window w = MakeWindow(&rng, 3);
  std::vector<ChainState> states;
  for (size_t i = 0; i < w.poses.size(); ++i) states.push_back({w.poses[i].data(), w.vels[i].data()});
  const auto f = std::make_shared<ZeroMotionFactor>(0.01, 0.01);
  std::vector<ChainFactor> factors = {{f.get(), {{0, true}, {2, true}}, nullptr}};
  EXPECT_THROW(SolveChain(states, factors, ChainSolverOptions{}), std::logic_error);
  factors = {{f.get(), {{0, true}, {3, true}}, nullptr}};
  EXPECT_THROW(SolveChain(states, factors, ChainSolverOptions{}), std::logic_error);
}

// Options out of range are refused with the field named, before any work.
TEST(ChainSolver, RefusesOptionsOutOfRange) {
  std::string why;
  EXPECT_TRUE(ChainSolverOptions{}.IsValid(&why)) << why;
  ChainSolverOptions o;
  o.max_iterations = 0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("max_iterations"), std::string::npos);
  o = ChainSolverOptions{};
  o.function_tolerance = -1.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("function_tolerance"), std::string::npos);
  o = ChainSolverOptions{};
  o.initial_radius = 0.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("initial_radius"), std::string::npos);
  const std::vector<ChainState> states(1);
  EXPECT_THROW(SolveChain(states, {}, o), std::invalid_argument);
}

}  // namespace
}  // namespace gvo::est
