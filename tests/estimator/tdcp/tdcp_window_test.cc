#include "estimator/tdcp/window.h"

#include <cmath>
#include <memory>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

namespace gvo::est::tdcp {
namespace {

using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;

State MakeState(long id, double t, const Vector6d& xi, const Vector6d& w) {
  State s;
  s.id = id;
  s.t = gnss::GpsTime(2100, t);
  PoseToBlock(Se3Exp(xi), s.pose);
  for (int i = 0; i < 6; ++i) s.vel[i] = w[i];
  return s;
}

// One factor of a dense reference: its blocks' states and columns among [T0 | w0 | T1 | w1].
struct DenseTerm {
  std::shared_ptr<const Factor> f;
  std::vector<const double*> blocks;
  std::vector<int> cols;
  const ceres::LossFunction* loss = nullptr;
};

// The stacked, weighted Jacobian and residual of the terms, and from them the Schur complement
// of the first 12 columns, by dense algebra.
void DenseSchur(const std::vector<DenseTerm>& terms, Matrix12d* Hs, Vector12d* gs) {
  int rows = 0;
  for (const auto& t : terms) rows += t.f->ResidualSize();
  MatrixXd J = MatrixXd::Zero(rows, 24);
  VectorXd r = VectorXd::Zero(rows);
  int row = 0;
  for (const auto& t : terms) {
    const int m = t.f->ResidualSize();
    std::vector<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> Jb(t.blocks.size(),
                                                                                          MatrixXd::Zero(m, 6));
    std::vector<double*> jp;
    for (auto& b : Jb) jp.push_back(b.data());
    VectorXd ri(m);
    ASSERT_TRUE(t.f->Evaluate(t.blocks.data(), ri.data(), jp.data()));
    double w = 1.0;
    if (t.loss) {
      double rho[3];
      t.loss->Evaluate(ri.squaredNorm(), rho);
      w = std::sqrt(rho[1]);
    }
    for (size_t i = 0; i < t.blocks.size(); ++i) J.block(row, t.cols[i], m, 6) = w * Jb[i];
    r.segment(row, m) = w * ri;
    row += m;
  }
  // H00 regularised as MarginalSystem's
  MatrixXd H = J.transpose() * J;
  H.topLeftCorner(12, 12) += 1e-9 * MatrixXd::Identity(12, 12);
  const VectorXd g = J.transpose() * r;
  const MatrixXd H00inv = H.topLeftCorner(12, 12).inverse();
  *Hs = H.bottomRightCorner(12, 12) - H.bottomLeftCorner(12, 12) * H00inv * H.topRightCorner(12, 12);
  *gs = g.tail(12) - H.bottomLeftCorner(12, 12) * H00inv * g.head(12);
}

TEST(TdcpWindow, MarginalSystemIsTheDenseSchurComplement) {
  const State s0 = MakeState(0, 100.0, (Vector6d() << 1.0, 2.0, 0.1, 0.01, -0.02, 0.3).finished(),
                             (Vector6d() << 5.0, 0.1, 0.0, 0.0, 0.0, 0.05).finished());
  const State s1 = MakeState(1, 101.0, (Vector6d() << -4.1, 2.2, 0.1, 0.01, -0.02, 0.36).finished(),
                             (Vector6d() << 5.2, 0.0, 0.1, 0.0, 0.01, 0.04).finished());
  Vector12d inv_sigma = Vector12d::Constant(2.0);
  ceres::CauchyLoss loss(1.0);
  const std::vector<DenseTerm> terms = {
      {std::make_shared<PoseVelocityPriorFactor>(Se3Exp(Vector6d::Constant(0.01)), Vector6d::Constant(0.5),
                                                 Matrix12d(inv_sigma.asDiagonal()), Vector12d::Zero()),
       {s0.pose, s0.vel}, {0, 6}},
      {std::make_shared<WnoaFactor>(1.0, Vector6d::Constant(0.5)), {s0.pose, s0.vel, s1.pose, s1.vel}, {0, 6, 12, 18}},
      {std::make_shared<NonholonomicFactor>(0.1, 0.1, 0.1, 0.1), {s1.vel}, {18}},
      {std::make_shared<DopplerVelocityFactor>(Vector3d(3.0, 4.0, 0.1), Vector3d(0.5, 0.0, 1.0), 0.3),
       {s1.pose, s1.vel}, {12, 18}, &loss},
  };
  MarginalSystem sys;
  for (const auto& t : terms) sys.Add(*t.f, t.blocks, t.cols, t.loss);
  Matrix12d R, Hs;
  Vector12d b, gs;
  sys.Prior(&R, &b);
  DenseSchur(terms, &Hs, &gs);
  const Matrix12d RtR = R.transpose() * R - 1e-9 * Matrix12d::Identity();
  EXPECT_LT((RtR - Hs).norm(), 1e-8 * Hs.norm()) << RtR - Hs;
  EXPECT_LT((R.transpose() * b - gs).norm(), 1e-8 * (gs.norm() + 1.0));
  EXPECT_TRUE(R.isUpperTriangular());
}

TEST(TdcpWindow, MarginalisingFoldsWhatTouchesTheOldestIntoAPriorOnTheNext) {
  TdcpOptions opt;
  Window window(opt);
  const Vector6d w = (Vector6d() << 4.0, 0.0, 0.0, 0.0, 0.0, 0.1).finished();
  for (int i = 0; i < 3; ++i) {
    const long id = window.NewId();
    window.PushState(MakeState(id, 100.0 + i, (Vector6d() << -4.0 * i, 0.1 * i, 0.0, 0.0, 0.0, -0.1 * i).finished(), w));
  }
  auto& st = window.states();
  Vector12d inv_sigma = Vector12d::Constant(3.0);
  // the prior sits away from state 0, so that the prior's offset b is not zero
  auto prior = std::make_shared<PoseVelocityPriorFactor>(Se3Exp(Vector6d::Constant(0.02)), w + Vector6d::Constant(0.1),
                                                         Matrix12d(inv_sigma.asDiagonal()), Vector12d::Zero());
  window.SetPrior(prior, 0);
  auto wnoa01 = std::make_shared<WnoaFactor>(1.0, opt.qc), wnoa12 = std::make_shared<WnoaFactor>(1.0, opt.qc);
  window.AddFactor(wnoa01, {{0, true}, {0, false}, {1, true}, {1, false}}, false);
  window.AddFactor(wnoa12, {{1, true}, {1, false}, {2, true}, {2, false}}, false);
  // the dense reference of what touches state 0
  Matrix12d Hs;
  Vector12d gs;
  DenseSchur({{prior, {st[0].pose, st[0].vel}, {0, 6}},
              {wnoa01, {st[0].pose, st[0].vel, st[1].pose, st[1].vel}, {0, 6, 12, 18}}},
             &Hs, &gs);
  window.MarginalizeOldest();
  ASSERT_EQ(window.states().size(), 2u);
  EXPECT_EQ(window.states().front().id, 1);
  ASSERT_EQ(window.factors().size(), 1u);
  EXPECT_EQ(window.factors()[0].f, wnoa12);
  ASSERT_NE(window.prior(), nullptr);
  // at state 1 the new prior's residual is b and its Jacobian R: J^T J = Hs, J^T r = gs
  const double* blocks[] = {window.states()[0].pose, window.states()[0].vel};
  Eigen::Matrix<double, 12, 6, Eigen::RowMajor> J_T, J_w;
  double* jp[] = {J_T.data(), J_w.data()};
  Vector12d r;
  ASSERT_TRUE(window.prior()->Evaluate(blocks, r.data(), jp));
  Matrix12d J;
  J << J_T, J_w;
  const Matrix12d JtJ = J.transpose() * J - 1e-9 * Matrix12d::Identity();
  EXPECT_LT((JtJ - Hs).norm(), 1e-7 * Hs.norm());
  EXPECT_LT((J.transpose() * r - gs).norm(), 1e-7 * (gs.norm() + 1.0));
  EXPECT_GT(gs.norm(), 1.0);
}

TEST(TdcpWindow, RemoveNewestKeepsTheOrder) {
  TdcpOptions opt;
  Window window(opt);
  window.PushState(MakeState(window.NewId(), 0.0, Vector6d::Zero(), Vector6d::Zero()));
  std::vector<std::shared_ptr<const Factor>> fs;
  for (int i = 0; i < 4; ++i) {
    fs.push_back(std::make_shared<NonholonomicFactor>(0.1 + i, 0.1, 0.1, 0.1));
    window.AddFactor(fs.back(), {{0, false}}, false);
  }
  window.RemoveNewest(3, {true, false, true});
  ASSERT_EQ(window.factors().size(), 3u);
  EXPECT_EQ(window.factors()[0].f, fs[0]);
  EXPECT_EQ(window.factors()[1].f, fs[1]);
  EXPECT_EQ(window.factors()[2].f, fs[3]);
}

}  // namespace
}  // namespace gvo::est::tdcp
