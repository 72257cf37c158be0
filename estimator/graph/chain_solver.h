// A Dogleg Gauss-Newton solver for the odometry window: a chain of states
// (pose T_vg and body velocity w, see factors.h) in which every factor touches
// one state or two consecutive ones. The normal equations are then
// block-tridiagonal with 12x12 blocks and are solved by a block Cholesky
// factorisation in O(n), with no per-solve symbolic analysis: Ceres spends
// most of a 10-state window's solve preparing its sparse structure again,
// because the window changes at every epoch.
//
// The method is Powell's dogleg on a trust region (Nocedal and Wright,
// "Numerical Optimization", 2nd ed., sec. 4.1), as Ceres' TRADITIONAL_DOGLEG:
// the Gauss-Newton step when it fits in the region, else the Cauchy (steepest
// descent) point, else the segment between them that meets the boundary.
// Robust losses enter as iteratively reweighted least squares: a factor with
// a loss is weighted by sqrt(rho'(|r|^2)) at the current estimate, and the
// cost is 0.5 sum rho(|r|^2).
//
// Pitfalls:
// - A factor whose blocks are on two states that are not neighbours in the
//   chain is a programming error (std::logic_error).
// - States are changed in place; a rejected step restores them exactly.
#pragma once

#include <utility>
#include <vector>

#include <ceres/loss_function.h>

#include "estimator/graph/factors.h"

namespace gvo::est {

// One state of the chain, in order: its 7-double pose block and 6-double velocity block.
struct ChainState {
  double* pose = nullptr;
  double* vel = nullptr;
};

// A factor's last contribution to the normal equations (its cost term and its products
// w^2 J_a^T J_b, w^2 J_a^T r) and the block values it was made at: the solver adds them again
// when the blocks hold exactly the same values (a window's next solve starts where the last
// one ended) instead of evaluating the factor again. The sums are the same, bit for bit.
struct ChainEvaluationCache {
  bool valid = false;
  std::vector<double> inputs;    // the blocks' values, in order
  double cost = 0.0;
  std::vector<double> products;  // in the solver's order
};

// A factor and its blocks: (index of the state in the chain, true for its pose / false for
// its velocity), in the order the factor takes them. loss may be null; so may cache (no reuse).
struct ChainFactor {
  const Factor* factor = nullptr;
  std::vector<std::pair<int, bool>> blocks;
  const ceres::LossFunction* loss = nullptr;
  ChainEvaluationCache* cache = nullptr;
};

struct ChainSolverOptions {
  int max_iterations = 20;              // Gauss-Newton / dogleg iterations at the most
  double function_tolerance = 1e-6;     // stop when the cost change / cost, actual or predicted by the GN model, is below this
  double gradient_tolerance = 1e-10;    // stop when the gradient's max norm is below this
  double parameter_tolerance = 1e-8;    // stop when |step| < tol (|x| + tol)
  double initial_radius = 1e4;          // trust region radius at the start (Ceres' default)
  // max_iterations >= 1, finite tolerances >= 0, initial_radius > 0; false with the reason.
  bool IsValid(std::string* why) const;
};

struct ChainSolverSummary {
  int iterations = 0;                   // iterations run (accepted or not)
  int accepted = 0;                     // steps accepted
  double initial_cost = 0.0, final_cost = 0.0;
};

// Minimises the factors' cost over the states, in place.
ChainSolverSummary SolveChain(const std::vector<ChainState>& states, const std::vector<ChainFactor>& factors,
                              const ChainSolverOptions& options);

}  // namespace gvo::est
