#include "estimator/tdcp/filter.h"

#include <gtest/gtest.h>

namespace gvo::est::tdcp {
namespace {

using Eigen::Vector3d;

TEST(TdcpFilter, AnchorIsTheMeanThenAnExponentialAverage) {
  AnchorAverage anchor(4.0);
  const Vector3d x[] = {{1, 0, 0}, {3, 0, 0}, {2, 6, 0}, {2, 2, 4}, {10, 0, 0}, {10, 0, 0}};
  // the first four: the plain mean
  Vector3d sum = Vector3d::Zero();
  for (int i = 0; i < 4; ++i) {
    anchor.Add(x[i]);
    sum += x[i];
    EXPECT_NEAR((anchor.offset() - sum / (i + 1)).norm(), 0.0, 1e-14) << i;
  }
  // then each new offset weighs 1/4
  Vector3d avg = sum / 4;
  for (int i = 4; i < 6; ++i) {
    anchor.Add(x[i]);
    avg = 0.75 * avg + 0.25 * x[i];
    EXPECT_NEAR((anchor.offset() - avg).norm(), 0.0, 1e-14) << i;
  }
}

}  // namespace
}  // namespace gvo::est::tdcp
