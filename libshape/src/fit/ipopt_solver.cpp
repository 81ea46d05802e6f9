// The Ipopt back end (interior point, coinor-libipopt 3.11): 14 unknowns, the 8 shape
// parameters boxed by bounds, the rotation as a rotation vector w composed onto the start
// (q = q0 * exp(w), so no unit-norm constraint is needed). Objective, gradient and a
// Gauss-Newton Hessian sum_i rho'(r_i^2) J_i^T J_i are exact, from Ceres Jets over the same
// templated residual the Ceres back end uses: the two solvers minimise the same function.
#include <ceres/jet.h>
#include <coin/IpIpoptApplication.hpp>
#include <coin/IpTNLP.hpp>

#include <cstdlib>
#include <cstring>

#include "residual.h"

namespace grains::fit::detail {
namespace {

constexpr int kN = 14;
using Jet = ceres::Jet<double, kN>;

class FitNlp : public Ipopt::TNLP {
 public:
  FitNlp(const Problem& pr, const Params& start) : pr_(pr), start_(start), best_(start) {}

  Params params_at(const double* x) const {
    Params p;
    for (int i = 0; i < 8; ++i) p.shape[i] = x[i];
    for (int i = 0; i < 3; ++i) p.centre[i] = x[8 + i];
    double qw[4];
    ceres::AngleAxisToQuaternion(x + 11, qw);
    ceres::QuaternionProduct(start_.quat.data(), qw, p.quat.data());
    return p;
  }
  const Params& best() const { return best_; }
  int iterations() const { return iterations_; }

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g, Ipopt::Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = kN;
    m = 0;
    nnz_jac_g = 0;
    nnz_h_lag = kN * (kN + 1) / 2;
    index_style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Ipopt::Index, Ipopt::Number* xl, Ipopt::Number* xu, Ipopt::Index, Ipopt::Number*,
                       Ipopt::Number*) override {
    for (int i = 0; i < kN; ++i) xl[i] = -1e19, xu[i] = 1e19;  // Ipopt's "no bound"
    for (int i = 0; i < 8; ++i) xl[i] = pr_.lower[i], xu[i] = pr_.upper[i];
    return true;
  }
  bool get_starting_point(Ipopt::Index, bool, Ipopt::Number* x, bool, Ipopt::Number*, Ipopt::Number*,
                          Ipopt::Index, bool, Ipopt::Number*) override {
    for (int i = 0; i < 8; ++i) x[i] = start_.shape[i];
    for (int i = 0; i < 3; ++i) x[8 + i] = start_.centre[i];
    for (int i = 11; i < kN; ++i) x[i] = 0.0;
    return true;
  }
  bool eval_f(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number& obj) override {
    // The line search asks for values only: plain doubles, no Jets or Hessian.
    if (have_ && std::memcmp(x, x_, sizeof x_) == 0) {
      obj = f_;
    } else {
      const Params p = params_at(x);
      obj = 0.5 * mean_cost(pr_, p);
    }
    return std::isfinite(obj);
  }
  bool eval_grad_f(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number* g) override {
    evaluate(x);
    for (int i = 0; i < kN; ++i) g[i] = grad_[i];
    return true;
  }
  bool eval_g(Ipopt::Index, const Ipopt::Number*, bool, Ipopt::Index, Ipopt::Number*) override { return true; }
  bool eval_jac_g(Ipopt::Index, const Ipopt::Number*, bool, Ipopt::Index, Ipopt::Index, Ipopt::Index*,
                  Ipopt::Index*, Ipopt::Number*) override {
    return true;
  }
  bool eval_h(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number obj_factor, Ipopt::Index, const Ipopt::Number*,
              bool, Ipopt::Index, Ipopt::Index* irow, Ipopt::Index* jcol, Ipopt::Number* values) override {
    if (!values) {
      int k = 0;
      for (int i = 0; i < kN; ++i)
        for (int j = 0; j <= i; ++j) irow[k] = i, jcol[k] = j, ++k;
      return true;
    }
    evaluate(x);
    int k = 0;
    for (int i = 0; i < kN; ++i)
      for (int j = 0; j <= i; ++j) values[k++] = obj_factor * hess_[i][j];
    return true;
  }
  bool intermediate_callback(Ipopt::AlgorithmMode, Ipopt::Index iter, Ipopt::Number, Ipopt::Number, Ipopt::Number,
                             Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Index,
                             const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    iterations_ = iter;
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn, Ipopt::Index, const Ipopt::Number* x, const Ipopt::Number*,
                         const Ipopt::Number*, Ipopt::Index, const Ipopt::Number*, const Ipopt::Number*, Ipopt::Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    best_ = params_at(x);
  }

 private:
  // Objective (1/2N) sum rho(r^2), its gradient and Gauss-Newton Hessian at x, cached.
  void evaluate(const double* x) {
    if (have_ && std::memcmp(x, x_, sizeof x_) == 0) return;
    std::memcpy(x_, x, sizeof x_);
    have_ = true;
    Jet s[8], c[3], w[3];
    for (int i = 0; i < 8; ++i) s[i] = Jet(x[i], i);
    for (int i = 0; i < 3; ++i) c[i] = Jet(x[8 + i], 8 + i);
    for (int i = 0; i < 3; ++i) w[i] = Jet(x[11 + i], 11 + i);
    Jet qw[4], q[4], q0[4];
    ceres::AngleAxisToQuaternion(w, qw);
    for (int i = 0; i < 4; ++i) q0[i] = Jet(start_.quat[i]);
    ceres::QuaternionProduct(q0, qw, q);
    const double inv_n = 1.0 / static_cast<double>(pr_.points.size());
    f_ = 0;
    std::fill(grad_, grad_ + kN, 0.0);
    for (auto& row : hess_) std::fill(row, row + kN, 0.0);
    for (std::size_t i = 0; i < pr_.points.size(); ++i) {
      const Jet r = problem_residual(pr_, i, s, c, q);
      const double r2 = r.a * r.a;
      f_ += 0.5 * inv_n * pr_.loss.rho(r2);
      const double d = pr_.loss.drho(r2) * inv_n;
      for (int i = 0; i < kN; ++i) {
        grad_[i] += d * r.a * r.v[i];
        for (int j = 0; j <= i; ++j) hess_[i][j] += d * r.v[i] * r.v[j];
      }
    }
  }

  const Problem& pr_;
  Params start_;
  Params best_;
  double x_[kN] = {};
  bool have_ = false;
  double f_ = 0, grad_[kN] = {}, hess_[kN][kN] = {};
  int iterations_ = 0;
};

const char* status_name(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded: return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level: return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected: return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small: return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates: return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop: return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found: return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded: return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed: return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation: return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded: return "Maximum_CpuTime_Exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom: return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition: return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option: return "Invalid_Option";
    case Ipopt::Invalid_Number_Detected: return "Invalid_Number_Detected";
    case Ipopt::Unrecoverable_Exception: return "Unrecoverable_Exception";
    case Ipopt::NonIpopt_Exception_Thrown: return "NonIpopt_Exception_Thrown";
    case Ipopt::Insufficient_Memory: return "Insufficient_Memory";
    case Ipopt::Internal_Error: return "Internal_Error";
  }
  return "unknown";
}

}  // namespace

SolveOutcome solve_ipopt(const Problem& pr, const Params& start) {
  Ipopt::SmartPtr<FitNlp> nlp = new FitNlp(pr, start);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  auto& o = *app->Options();
  o.SetStringValue("sb", "yes");  // no banner on stdout
  o.SetIntegerValue("print_level", std::getenv("GRAINS_IPOPT_DEBUG") ? 5 : 0);
  o.SetIntegerValue("max_iter", pr.max_iterations);
  // Ipopt's tol bounds the scaled KKT error (here: the projected gradient of the mean
  // cost); 100x the Ceres cost tolerance reaches the same optimum (checked by test).
  o.SetNumericValue("tol", std::max(pr.tolerance * 100.0, 1e-14));
  o.SetNumericValue("acceptable_tol", std::max(pr.tolerance * 1e4, 1e-10));
  // The mean squared residual is small (1e-4 for 1 % noise): scale it to order one by its
  // value at the start, and start the barrier parameter small, or the log-barrier of the
  // radius box (0.01..100) dominates the first iterations and drags the radii to mid-box.
  const double f0 = mean_cost(pr, start);
  o.SetNumericValue("obj_scaling_factor", 1.0 / std::max(f0, 1e-30));
  o.SetNumericValue("mu_init", 1e-6);
  o.SetStringValue("mu_strategy", "adaptive");
  o.SetStringValue("hessian_approximation", "exact");  // our Gauss-Newton matrix
  SolveOutcome out;
  out.params = start;
  if (app->Initialize() != Ipopt::Solve_Succeeded) {
    out.status = "Ipopt initialisation failed";
    return out;
  }
  const Ipopt::ApplicationReturnStatus st = app->OptimizeTNLP(nlp);
  out.status = status_name(st);
  out.converged = st == Ipopt::Solve_Succeeded || st == Ipopt::Solved_To_Acceptable_Level;
  out.iterations = nlp->iterations();
  if (st == Ipopt::Solve_Succeeded || st == Ipopt::Solved_To_Acceptable_Level ||
      st == Ipopt::Maximum_Iterations_Exceeded || st == Ipopt::Search_Direction_Becomes_Too_Small ||
      st == Ipopt::Maximum_CpuTime_Exceeded) {
    out.params = nlp->best();
  }
  double n = 0;
  for (double v : out.params.quat) n += v * v;
  n = std::sqrt(n) * (out.params.quat[0] < 0 ? -1.0 : 1.0);
  for (double& v : out.params.quat) v /= n;
  out.cost = mean_cost(pr, out.params);
  return out;
}

}  // namespace grains::fit::detail
