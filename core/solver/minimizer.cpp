#include "core/solver/minimizer.hpp"

#include <cmath>
#include <cstdio>
#include <deque>
#include <limits>

#include "core/solver/stopwatch.hpp"

namespace gaitopt {
namespace {

// The problem in the coordinates u = w^(1/2) x, where the metric is Euclidean: the textbook
// CG and L-BFGS formulas then hold as they are.
class ScaledObjective {
 public:
  ScaledObjective(Objective& objective, const Eigen::VectorXd& metric, MinimizerSummary& summary)
      : objective_(objective),
        sqrt_w_(metric.cwiseSqrt()),
        summary_(summary),
        x_(metric.size()),
        grad_x_(metric.size()) {}

  // f and its u-gradient; false when undefined or not finite.
  bool evaluate(const Eigen::VectorXd& u, double* f, Eigen::VectorXd* grad_u) {
    x_ = u.cwiseQuotient(sqrt_w_);
    ++summary_.function_evaluations;
    if (grad_u != nullptr) ++summary_.gradient_evaluations;
    if (!objective_.evaluate(x_, f, grad_u != nullptr ? &grad_x_ : nullptr)) return false;
    if (!std::isfinite(*f)) return false;
    if (grad_u == nullptr) return true;
    *grad_u = grad_x_.cwiseQuotient(sqrt_w_);
    return grad_u->allFinite();
  }
  // The objective's retraction of the accepted point u with f and its u-gradient.
  bool retract(Eigen::VectorXd& u, double* f, Eigen::VectorXd& grad_u) {
    x_ = u.cwiseQuotient(sqrt_w_);
    grad_x_ = grad_u.cwiseProduct(sqrt_w_);
    if (!objective_.retract(x_, f, &grad_x_) || !std::isfinite(*f)) return false;
    u = x_.cwiseProduct(sqrt_w_);
    grad_u = grad_x_.cwiseQuotient(sqrt_w_);
    return grad_u.allFinite();
  }
  // The objective's tangent projection of a u-direction.
  void tangent(Eigen::VectorXd& du) {
    x_ = du.cwiseQuotient(sqrt_w_);
    objective_.tangent(x_);
    du = x_.cwiseProduct(sqrt_w_);
  }
  Eigen::VectorXd toX(const Eigen::VectorXd& u) const { return u.cwiseQuotient(sqrt_w_); }
  Eigen::VectorXd toU(const Eigen::VectorXd& x) const { return x.cwiseProduct(sqrt_w_); }

 private:
  Objective& objective_;
  Eigen::VectorXd sqrt_w_;
  MinimizerSummary& summary_;
  Eigen::VectorXd x_, grad_x_;
};

struct LineSearchResult {
  bool ok = false;
  bool cancelled = false;
  double step = 0.0;
  double f = 0.0;
  int evaluations = 0;
};

// Minimiser of the cubic through (a, fa, ga) and (b, fb, gb), kept inside the safeguarded
// interval; bisection when the cubic has no minimum there.
double cubicStep(double a, double fa, double ga, double b, double fb, double gb) {
  const double d1 = ga + gb - 3.0 * (fa - fb) / (a - b);
  const double disc = d1 * d1 - ga * gb;
  double t = 0.5 * (a + b);
  if (disc >= 0.0) {
    const double d2 = std::copysign(std::sqrt(disc), b - a);
    const double denom = gb - ga + 2.0 * d2;
    if (denom != 0.0) t = b - (b - a) * (gb + d2 - d1) / denom;
  }
  const double lo = std::min(a, b), hi = std::max(a, b), margin = 0.1 * (hi - lo);
  if (!std::isfinite(t) || t < lo + margin || t > hi - margin) t = 0.5 * (a + b);
  return t;
}

// Strong Wolfe line search (Nocedal and Wright, algorithms 3.5 and 3.6) along d from u with
// f0 and slope g0 = grad . d < 0. Leaves the accepted point in u_new, grad_new.
LineSearchResult strongWolfe(ScaledObjective& obj, const MinimizerOptions& o, double c2,
                             const Eigen::VectorXd& u, const Eigen::VectorXd& d, double f0,
                             double g0, double step, Eigen::VectorXd& u_new,
                             Eigen::VectorXd& grad_new) {
  LineSearchResult r;
  auto phi = [&](double a, double* f, double* g) {
    ++r.evaluations;
    u_new = u + a * d;
    if (!obj.evaluate(u_new, f, &grad_new)) return false;
    *g = grad_new.dot(d);
    return true;
  };
  auto cancelled = [&] { return o.cancel != nullptr && o.cancel->load(); };

  // Sufficient decrease up to rounding in f (Hager and Zhang's approximate Wolfe conditions):
  // near a minimum the exact test cannot be met in floating point.
  const double f_slack = 1e-12 * std::abs(f0);
  auto decreases = [&](double a, double f) { return f <= f0 + o.wolfe_c1 * a * g0 + f_slack; };
  double a_prev = 0.0, f_prev = f0, g_prev = g0;
  Eigen::VectorXd u_prev, grad_prev;  // the point at a_prev, kept for the domain-edge exit
  double a_undefined = std::numeric_limits<double>::infinity();  // smallest undefined step
  double a = step;
  double lo = 0.0, f_lo = f0, g_lo = g0, hi = 0.0, f_hi = 0.0, g_hi = 0.0;
  bool bracketed = false;
  while (r.evaluations < o.max_line_search_evaluations) {
    if (cancelled()) {
      r.cancelled = true;
      return r;
    }
    double f, g;
    const bool defined = phi(a, &f, &g);
    // Approximate Wolfe: f no higher than at the start (up to rounding) with a flat enough
    // slope. Near a minimum f stops resolving the decrease, the slope still does.
    if (defined && f <= f0 + f_slack && std::abs(g) <= -c2 * g0) {
      r.ok = true, r.step = a, r.f = f;
      return r;
    }
    if (!bracketed) {
      if (!defined) {  // undefined: shrink towards the last good point
        a_undefined = std::min(a_undefined, a);
        // The edge of the domain is within 25 % beyond a good point with sufficient decrease:
        // settle for that point (below).
        if (a_prev > 0.0 && a - a_prev <= 0.25 * a_prev) break;
        a = a_prev + 0.25 * (a - a_prev);
        continue;
      }
      if (!decreases(a, f) || (r.evaluations > 1 && f >= f_prev)) {
        lo = a_prev, f_lo = f_prev, g_lo = g_prev, hi = a, f_hi = f, g_hi = g;
        bracketed = true;
      } else if (std::abs(g) <= -c2 * g0) {
        r.ok = true, r.step = a, r.f = f;
        return r;
      } else if (g >= 0.0) {
        lo = a, f_lo = f, g_lo = g, hi = a_prev, f_hi = f_prev, g_hi = g_prev;
        bracketed = true;
      } else {
        a_prev = a, f_prev = f, g_prev = g;
        u_prev = u_new, grad_prev = grad_new;
        // Expand, but never again into the undefined region: halve the gap to its edge.
        a = std::min(2.0 * a, a + 0.5 * (a_undefined - a));
        if (a - a_prev <= 0.25 * a_prev) break;
        continue;
      }
    } else {
      // Zoom: a was a trial inside [lo, hi].
      if (!defined || !decreases(a, f) || f >= f_lo) {
        hi = a, f_hi = defined ? f : std::numeric_limits<double>::infinity(),
        g_hi = defined ? g : 0.0;
        if (!defined) {
          a = 0.5 * (lo + hi);
          continue;
        }
      } else {
        if (std::abs(g) <= -c2 * g0) {
          r.ok = true, r.step = a, r.f = f;
          return r;
        }
        if (g * (hi - lo) >= 0.0) hi = lo, f_hi = f_lo, g_hi = g_lo;
        lo = a, f_lo = f, g_lo = g;
      }
      if (std::abs(hi - lo) <= 1e-16 * std::max(1.0, std::abs(lo))) break;
    }
    a = std::isfinite(f_hi) ? cubicStep(lo, f_lo, g_lo, hi, f_hi, g_hi) : 0.5 * (lo + hi);
  }
  // Out of evaluations, or the domain ends before the slope flattens: accept the best
  // sufficient-decrease point if there is one (the Armijo condition alone).
  if (!bracketed && a_prev > 0.0) {
    u_new = u_prev, grad_new = grad_prev;
    r.ok = true, r.step = a_prev, r.f = f_prev;
  } else if (bracketed && lo > 0.0) {
    double f, g;
    if (phi(lo, &f, &g)) r.ok = true, r.step = lo, r.f = f;
  }
  return r;
}

}  // namespace

const char* toString(TerminationReason reason) {
  switch (reason) {
    case TerminationReason::kConverged:
      return "converged";
    case TerminationReason::kIterationLimit:
      return "iteration limit";
    case TerminationReason::kTimeLimit:
      return "time limit";
    case TerminationReason::kCancelled:
      return "cancelled";
    case TerminationReason::kNonFinite:
      return "non-finite";
    case TerminationReason::kLineSearchFailed:
      return "line search failed";
  }
  return "?";
}

std::string MinimizerOptions::validate() const {
  if (max_iterations < 0) return "max_iterations must be >= 0";
  if (!(max_time_seconds > 0.0)) return "max_time_seconds must be positive";
  if (!(gradient_tolerance >= 0.0)) return "gradient_tolerance must be >= 0";
  if (!(function_tolerance >= 0.0)) return "function_tolerance must be >= 0";
  if (!(gradient_reference >= 0.0 && std::isfinite(gradient_reference)))
    return "gradient_reference must be finite and >= 0";
  if (lbfgs_memory < 1) return "lbfgs_memory must be >= 1";
  if (cg_restart_interval < 0) return "cg_restart_interval must be >= 0";
  if (!(wolfe_c1 > 0.0 && wolfe_c1 < wolfe_c2 && wolfe_c2 < 1.0)) {
    return "line search constants must satisfy 0 < wolfe_c1 < wolfe_c2 < 1";
  }
  if (max_line_search_evaluations < 1) return "max_line_search_evaluations must be >= 1";
  if (!(initial_step > 0.0)) return "initial_step must be positive";
  return "";
}

std::string MinimizerSummary::briefReport() const {
  char buf[256];
  std::snprintf(buf, sizeof buf, "%s after %d iterations: cost %.9g -> %.9g, |g| %.3g (%s)",
                toString(reason), iterations, initial_cost, final_cost, final_gradient_norm,
                message.c_str());
  return buf;
}

std::string MinimizerSummary::fullReport() const {
  std::string out = briefReport() + "\n";
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "evaluations: %d of f, %d of the gradient; time %.3f s (line search %.3f s)\n",
                function_evaluations, gradient_evaluations, total_time_seconds,
                line_search_time_seconds);
  out += buf;
  out += "  iter          cost        |g|       step  evals\n";
  for (const IterationSummary& it : history) {
    std::snprintf(buf, sizeof buf, "  %4d  %12.6g  %9.3g  %9.3g  %5d%s\n", it.iteration, it.cost,
                  it.gradient_norm, it.step_size, it.line_search_evaluations,
                  it.restarted ? "  restart" : "");
    out += buf;
  }
  return out;
}

MinimizerSummary minimize(Objective& objective, const Eigen::VectorXd& metric, Eigen::VectorXd& x,
                          const MinimizerOptions& options) {
  const Stopwatch watch;
  MinimizerSummary s;
  ScaledObjective obj(objective, metric, s);
  const bool cg = options.type == MinimizerType::kConjugateGradient;
  // Polak-Ribiere CG needs an accurate line search to keep its directions conjugate.
  const double c2 = cg && options.wolfe_c2 == 0.9 ? 0.1 : options.wolfe_c2;
  const int n = static_cast<int>(x.size());
  const int restart_interval = options.cg_restart_interval > 0 ? options.cg_restart_interval : n;

  Eigen::VectorXd u = obj.toU(x), g(n), d(n), u_new(n), g_new(n);
  double f;
  if (!obj.evaluate(u, &f, &g)) {
    s.reason = TerminationReason::kNonFinite;
    s.message = "the objective or its gradient is not finite at the initial point";
    s.total_time_seconds = watch.seconds();
    return s;
  }
  s.initial_cost = s.final_cost = f;
  const double g0_norm = g.norm();
  s.initial_gradient_norm = s.final_gradient_norm = g0_norm;
  std::deque<std::pair<Eigen::VectorXd, Eigen::VectorXd>> memory;  // L-BFGS (s, y) pairs
  double previous_slope = 0.0, previous_step = 0.0;
  int since_restart = 0;
  bool force_restart = false;  // after a failed line search: one try along steepest descent

  auto finish = [&](TerminationReason reason, std::string message) {
    s.reason = reason;
    s.message = std::move(message);
    s.final_cost = f;
    s.final_gradient_norm = g.norm();
    x = obj.toX(u);
    s.total_time_seconds = watch.seconds();
    return s;
  };
  if (g0_norm == 0.0) return finish(TerminationReason::kConverged, "zero gradient at the start");
  const bool referenced = options.gradient_reference > 0.0;
  const double g_ref = referenced ? options.gradient_reference : g0_norm;
  if (referenced && g0_norm <= options.gradient_tolerance * g_ref)
    return finish(TerminationReason::kConverged,
                  "gradient norm below gradient_tolerance of the reference at the start");

  for (int k = 0;; ++k) {
    if (k >= options.max_iterations)
      return finish(TerminationReason::kIterationLimit, "max_iterations reached");
    if (watch.seconds() > options.max_time_seconds)
      return finish(TerminationReason::kTimeLimit, "max_time_seconds reached");
    if (options.cancel != nullptr && options.cancel->load())
      return finish(TerminationReason::kCancelled, "cancel flag raised");

    // Search direction.
    bool restarted = false;
    bool reset_step = k == 0;  // no usable step length from the previous iteration
    if (force_restart) {
      d = -g;
      memory.clear();
      restarted = reset_step = true;
      force_restart = false;
    } else if (cg) {
      if (k == 0 || since_restart >= restart_interval) {
        d = -g;
        restarted = true;
      }
    } else {
      // Two-loop recursion with the initial Hessian scaled by s'y / y'y.
      Eigen::VectorXd q = g;
      std::vector<double> a(memory.size());
      for (int i = static_cast<int>(memory.size()) - 1; i >= 0; --i) {
        const auto& [si, yi] = memory[i];
        a[i] = si.dot(q) / yi.dot(si);
        q -= a[i] * yi;
      }
      if (!memory.empty())
        q *= memory.back().first.dot(memory.back().second) / memory.back().second.squaredNorm();
      for (size_t i = 0; i < memory.size(); ++i) {
        const auto& [si, yi] = memory[i];
        q += si * (a[i] - yi.dot(q) / yi.dot(si));
      }
      d = -q;
    }
    obj.tangent(d);
    double slope = g.dot(d);
    if (!(slope < 0.0)) {  // not a descent direction: steepest descent
      d = -g;
      slope = -g.squaredNorm();
      memory.clear();
      restarted = reset_step = true;
    }
    if (restarted) since_restart = 0;

    double step = 1.0;
    if (reset_step) {
      step = options.initial_step / std::max(1.0, d.norm());
    } else if (cg) {
      step = std::min(1.0, 1.01 * 2.0 * previous_step * previous_slope / slope);  // N&W (3.60)
      if (!(step > 0.0)) step = 1.0;
    }

    const Stopwatch line_search_watch;
    const LineSearchResult ls = strongWolfe(obj, options, c2, u, d, f, slope, step, u_new, g_new);
    s.line_search_time_seconds += line_search_watch.seconds();
    if (ls.cancelled) return finish(TerminationReason::kCancelled, "cancel flag raised");
    if (!ls.ok) {
      if (!restarted) {  // one more try along steepest descent before giving up
        force_restart = true;
        continue;
      }
      return finish(TerminationReason::kLineSearchFailed,
                    "no step met the strong Wolfe conditions");
    }

    double f_new = ls.f;
    if (!obj.retract(u_new, &f_new, g_new)) {
      if (!restarted) {
        force_restart = true;
        continue;
      }
      return finish(TerminationReason::kLineSearchFailed,
                    "the accepted point could not be retracted");
    }
    const double f_old = f;
    const Eigen::VectorXd s_k = u_new - u;
    const Eigen::VectorXd y_k = g_new - g;
    const double beta = std::max(0.0, g_new.dot(y_k) / g.squaredNorm());  // Polak-Ribiere+
    u = u_new;
    f = f_new;
    g = g_new;
    previous_slope = slope;
    previous_step = ls.step;
    ++since_restart;
    if (cg) {
      d = -g + beta * d;  // kept for the next iteration's direction
    } else if (s_k.dot(y_k) > 1e-12 * s_k.norm() * y_k.norm()) {
      memory.emplace_back(s_k, y_k);
      if (static_cast<int>(memory.size()) > options.lbfgs_memory) memory.pop_front();
    }

    ++s.iterations;
    IterationSummary it{k + 1, f, g.norm(), ls.step, ls.evaluations, restarted};
    s.history.push_back(it);
    if (options.callback && !options.callback(it))
      return finish(TerminationReason::kCancelled, "stopped by the callback");
    if (it.gradient_norm <= options.gradient_tolerance * g_ref) {
      return finish(TerminationReason::kConverged,
                    referenced ? "gradient norm below gradient_tolerance of the reference"
                               : "gradient norm below gradient_tolerance of its initial value");
    }
    if (std::abs(f_old - f) <= options.function_tolerance * std::max(1.0, std::abs(f))) {
      return finish(TerminationReason::kConverged, "cost change below function_tolerance");
    }
  }
}

}  // namespace gaitopt
