// The Ceres back end: one residual block per point over three parameter blocks (shape,
// centre, rotation), the rotation on Ceres's quaternion manifold, the shape block boxed by
// real solver bounds (Ceres projects steps onto them; the cost never clamps).
#include <ceres/ceres.h>
#include <ceres/manifold.h>

#include "residual.h"

namespace grains::fit::detail {
namespace {

// One point's residual, scaled by w = 1/sqrt(N) (see solve_ceres).
struct PointCost {
  const Problem* pr;
  std::size_t i;
  double w;
  template <class T>
  bool operator()(const T* s, const T* c, const T* q, T* residual) const {
    residual[0] = w * problem_residual(*pr, i, s, c, q);
    return true;
  }
};

// rho_w(s) = w^2 rho(s / w^2): the caller's loss with its knee in unscaled residual units.
struct Rescaled : ceres::LossFunction {
  const ceres::LossFunction* inner;
  double w2;
  Rescaled(const ceres::LossFunction* l, double w) : inner(l), w2(w * w) {}
  void Evaluate(double s, double rho[3]) const override {
    inner->Evaluate(s / w2, rho);
    rho[0] *= w2;
    rho[2] /= w2;
  }
};

}  // namespace

SolveOutcome solve_ceres(const Problem& pr, const Params& start) {
  SolveOutcome out;
  out.params = start;
  Params& x = out.params;

  ceres::Problem::Options popts;
  popts.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  popts.manifold_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(popts);
  std::unique_ptr<ceres::LossFunction> loss;
  if (pr.loss.kind == Loss::Huber) loss = std::make_unique<ceres::HuberLoss>(pr.loss.a);
  if (pr.loss.kind == Loss::Cauchy) loss = std::make_unique<ceres::CauchyLoss>(pr.loss.a);
  // Scaling each residual by 1/sqrt(N) makes Ceres's cost 0.5 * mean, independent of the
  // point count, so one tolerance means the same thing for 30 and 50 000 points. The loss
  // then sees residuals scaled too; ScaledLoss keeps rho's knee at the caller's scale.
  const double w = 1.0 / std::sqrt(static_cast<double>(pr.points.size()));
  std::unique_ptr<ceres::LossFunction> scaled;
  if (loss) {
    scaled = std::make_unique<Rescaled>(loss.get(), w);
  }
  for (std::size_t i = 0; i < pr.points.size(); ++i) {
    auto* f = new ceres::AutoDiffCostFunction<PointCost, 1, 8, 3, 4>(new PointCost{&pr, i, w});
    problem.AddResidualBlock(f, scaled.get(), x.shape.data(), x.centre.data(), x.quat.data());
  }
  problem.SetManifold(x.quat.data(), new ceres::QuaternionManifold());
  for (int i = 0; i < 8; ++i) {
    problem.SetParameterLowerBound(x.shape.data(), i, pr.lower[i]);
    problem.SetParameterUpperBound(x.shape.data(), i, pr.upper[i]);
  }

  ceres::Solver::Options opts;
  opts.linear_solver_type = ceres::DENSE_QR;
  opts.max_num_iterations = pr.max_iterations;
  opts.function_tolerance = pr.tolerance;
  opts.gradient_tolerance = pr.tolerance * 1e-2;
  opts.parameter_tolerance = pr.tolerance;
  opts.num_threads = pr.threads;
  opts.logging_type = ceres::SILENT;
  opts.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary summary;
  ceres::Solve(opts, &problem, &summary);

  out.status = std::string(ceres::TerminationTypeToString(summary.termination_type)) + ": " + summary.message;
  out.converged = summary.termination_type == ceres::CONVERGENCE;
  out.iterations = static_cast<int>(summary.iterations.size()) - 1;
  out.cost = 2.0 * summary.final_cost;
  // Keep the quaternion canonical (w >= 0) and unit.
  double n = 0;
  for (double v : x.quat) n += v * v;
  n = std::sqrt(n) * (x.quat[0] < 0 ? -1.0 : 1.0);
  for (double& v : x.quat) v /= n;
  return out;
}

}  // namespace grains::fit::detail
