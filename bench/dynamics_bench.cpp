// ns per call of the dynamics core on both bundled models, beside MuJoCo's calls for the same
// quantities on the same URDF (loaded by MuJoCo's own parser, tests/support/mujoco_urdf.hpp).
//
// What each MuJoCo row times (constraint solver disabled; the models have no contacts,
// actuators, tendons or sensors):
//  - H/mujoco: mj_kinematics + mj_comPos + mj_crb (qM in MuJoCo's sparse layout, no mj_fullM);
//  - Bias/mujoco: mj_kinematics + mj_comPos + mj_comVel + mj_rne(flg_acc = 0);
//  - FlightFD/mujoco: mj_forward; FlightFD/mujoco_minimal: the smooth part only, H and bias as
//    above + mj_factorM + mj_solveM of (applied - bias);
//  - FlightFDDerivatives/mujoco_transitionFD: mjd_transitionFD, centered finite differences of
//    one mj_step w.r.t. (qpos, qvel) (a different quantity of the same size, eps 1e-6; there are
//    no actuators, so no control columns);
//  - support dynamics, RNEA derivatives and the impact map have no MuJoCo 2.2.2 counterpart on a
//    URDF import (no equality constraints, no mjd_inverseFD, no impact map).
// States cycle through kStates fixed random states, so no call sees the previous one's input.
// After the table: the derivatives as multiples of mj_forward on the same model, from the same
// run (each benchmark's median when repeated, else its fastest run).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "core/dynamics/crba.hpp"
#include "core/dynamics/flight_dynamics.hpp"
#include "core/dynamics/hybrid_dynamics.hpp"
#include "core/dynamics/impact_map.hpp"
#include "core/dynamics/rnea.hpp"
#include "core/dynamics/rnea_derivatives.hpp"
#include "core/dynamics/support_dynamics.hpp"
#include "core/dynamics/workspace.hpp"
#include "tests/support/mujoco_urdf.hpp"
#include "tests/support/test_models.hpp"

namespace gaitopt {
namespace {

using testing::MujocoUrdfModel;

constexpr int kStates = 64;  // a power of two, for the cheap wrap-around below
constexpr int kStance = 0;   // contact index of the support and impact benchmarks

int next(int k) { return (k + 1) & (kStates - 1); }

// One model, its MuJoCo twin and the fixed random states, ours and in MuJoCo's order.
struct Subject {
  std::string label;
  std::shared_ptr<const Model> model;
  std::unique_ptr<MujocoUrdfModel> mujoco;
  std::vector<Eigen::VectorXd> x, xd, xdd, n;                 // (nq, nq, nq, N)
  std::vector<std::vector<double>> qpos, qvel, qfrc_applied;  // MuJoCo order (nv each)

  Subject(std::string label_, std::shared_ptr<const Model> model_, const std::string& urdf_file,
          unsigned seed)
      : label(std::move(label_)), model(std::move(model_)) {
    mujoco = std::make_unique<MujocoUrdfModel>(testing::readModelFile(urdf_file), *model,
                                               std::filesystem::temp_directory_path().string());
    std::mt19937 rng(seed);
    const int nv = mujoco->m()->nv;
    for (int k = 0; k < kStates; ++k) {
      x.push_back(testing::randomCoordinates(*model, rng));
      xd.push_back(testing::randomVelocities(*model, rng));
      xdd.push_back(testing::randomVector(model->nq, 5.0, rng));
      n.push_back(testing::randomVector(model->n_actuated, 50.0, rng));
      std::vector<double> p(nv), v(nv), f(nv, 0.0);
      for (int i = 0; i < model->nq; ++i) {
        p[mujoco->qposOfCoordinate()[i]] = x.back()(i);
        v[mujoco->dofOfCoordinate()[i]] = xd.back()(i);
        if (i < model->n_actuated) f[mujoco->dofOfCoordinate()[i]] = n.back()(i);
      }
      qpos.push_back(p);
      qvel.push_back(v);
      qfrc_applied.push_back(f);
    }
  }

  void loadMujocoState(int k) {
    mjData* d = mujoco->d();
    const int nv = mujoco->m()->nv;
    mju_copy(d->qpos, qpos[k].data(), nv);
    mju_copy(d->qvel, qvel[k].data(), nv);
    mju_copy(d->qfrc_applied, qfrc_applied[k].data(), nv);
  }
};

using BenchFn = std::function<void(benchmark::State&)>;

void add(const Subject& s, const std::string& quantity, const std::string& impl, BenchFn fn) {
  benchmark::RegisterBenchmark(("BM_" + s.label + "_" + quantity + "/" + impl).c_str(),
                               std::move(fn));
}

// The outputs every gaitopt benchmark may write, sized once outside the timed loop.
struct Outputs {
  explicit Outputs(const Model& model)
      : flight(model), support(model), impact(model), flight_hybrid(model), support_hybrid(model) {}
  FlightDynamics flight;
  SupportDynamics support;
  ImpactMap impact;
  FlightHybrid flight_hybrid;
  SupportHybrid support_hybrid;
};

// One gaitopt call per iteration, cycling through the subject's states: call(ws, out, k).
template <typename Call>
void addGaitopt(Subject& s, const std::string& quantity, Call call) {
  add(s, quantity, "gaitopt", [&s, call](benchmark::State& state) mutable {
    Workspace ws(*s.model);
    Outputs out(*s.model);
    int k = 0;
    for (auto _ : state) {
      call(ws, out, k);
      k = next(k);
    }
  });
}

// The same for MuJoCo, its state loaded before each call: call(m, d).
template <typename Call>
void addMujoco(Subject& s, const std::string& quantity, const std::string& impl, Call call) {
  add(s, quantity, impl, [&s, call](benchmark::State& state) mutable {
    const mjModel* m = s.mujoco->m();
    mjData* d = s.mujoco->d();
    int k = 0;
    for (auto _ : state) {
      s.loadMujocoState(k);
      call(m, d);
      k = next(k);
    }
  });
}

void registerAll(Subject& s) {
  const Model& model = *s.model;
  const int ns = model.n_support();
  const int na = model.n_actuated;
  using benchmark::DoNotOptimize;

  addGaitopt(s, "H", [&](Workspace& ws, Outputs&, int k) {
    DoNotOptimize(crba(model, ws, s.x[k]).data());
  });
  addMujoco(s, "H", "mujoco", [](const mjModel* m, mjData* d) {
    mj_kinematics(m, d);
    mj_comPos(m, d);
    mj_crb(m, d);
    DoNotOptimize(d->qM);
  });

  addGaitopt(s, "Bias", [&](Workspace& ws, Outputs&, int k) {
    DoNotOptimize(nonLinearEffects(model, ws, s.x[k], s.xd[k]).data());
  });
  addMujoco(s, "Bias", "mujoco", [](const mjModel* m, mjData* d) {
    mj_kinematics(m, d);
    mj_comPos(m, d);
    mj_comVel(m, d);
    mj_rne(m, d, 0, d->qfrc_bias);
    DoNotOptimize(d->qfrc_bias);
  });

  addGaitopt(s, "FlightFD", [&](Workspace& ws, Outputs& out, int k) {
    DoNotOptimize(flightForwardDynamics(model, ws, s.x[k], s.xd[k], s.n[k], out.flight));
    DoNotOptimize(out.flight.xdd.data());
  });
  addMujoco(s, "FlightFD", "mujoco", [](const mjModel* m, mjData* d) {
    mj_forward(m, d);
    DoNotOptimize(d->qacc);
  });
  addMujoco(s, "FlightFD", "mujoco_minimal",
            [rhs = std::vector<double>(s.mujoco->m()->nv)](const mjModel* m, mjData* d) mutable {
              mj_kinematics(m, d);
              mj_comPos(m, d);
              mj_crb(m, d);
              mj_factorM(m, d);
              mj_comVel(m, d);
              mj_rne(m, d, 0, d->qfrc_bias);
              for (int i = 0; i < m->nv; ++i) rhs[i] = d->qfrc_applied[i] - d->qfrc_bias[i];
              mj_solveM(m, d, d->qacc, rhs.data(), 1);
              DoNotOptimize(d->qacc);
            });

  addGaitopt(s, "SupportFD", [&, ns](Workspace& ws, Outputs& out, int k) {
    DoNotOptimize(supportForwardDynamics(model, ws, kStance, s.x[k].head(ns), s.xd[k].head(ns),
                                         s.n[k], out.support));
    DoNotOptimize(out.support.xdd.data());
  });

  // The solver's right-hand sides: the joint accelerations prescribed, the torques found
  // (core/dynamics/hybrid_dynamics.hpp), at the states' own accelerations.
  addGaitopt(s, "FlightHybrid", [&, na](Workspace& ws, Outputs& out, int k) {
    DoNotOptimize(
        flightHybridDynamics(model, ws, s.x[k], s.xd[k], s.xdd[k].head(na), out.flight_hybrid));
    DoNotOptimize(out.flight_hybrid.xdd.data());
  });
  addGaitopt(s, "SupportHybrid", [&, ns, na](Workspace& ws, Outputs& out, int k) {
    DoNotOptimize(supportHybridDynamics(model, ws, kStance, s.x[k].head(ns), s.xd[k].head(ns),
                                        s.xdd[k].head(na), out.support_hybrid));
    DoNotOptimize(out.support_hybrid.xdd.data());
  });

  addGaitopt(s, "FlightFDDerivatives", [&](Workspace& ws, Outputs& out, int k) {
    DoNotOptimize(flightForwardDynamicsDerivatives(model, ws, s.x[k], s.xd[k], s.n[k], out.flight));
    DoNotOptimize(out.flight.dxdd_dx.data());
  });
  const int nx = 2 * s.mujoco->m()->nv + s.mujoco->m()->na;
  addMujoco(s, "FlightFDDerivatives", "mujoco_transitionFD",
            [A = std::vector<double>(static_cast<std::size_t>(nx) * nx)](const mjModel* m,
                                                                         mjData* d) mutable {
              mjd_transitionFD(m, d, 1e-6, 1, A.data(), nullptr, nullptr, nullptr);
              DoNotOptimize(A.data());
            });

  addGaitopt(s, "SupportFDDerivatives", [&, ns](Workspace& ws, Outputs& out, int k) {
    DoNotOptimize(supportForwardDynamicsDerivatives(model, ws, kStance, s.x[k].head(ns),
                                                    s.xd[k].head(ns), s.n[k], out.support));
    DoNotOptimize(out.support.dxdd_dxs.data());
  });

  // The derivatives the costate equations take at every backward step.
  addGaitopt(s, "FlightHybridDerivatives", [&, na](Workspace& ws, Outputs& out, int k) {
    DoNotOptimize(flightHybridDynamicsDerivatives(model, ws, s.x[k], s.xd[k], s.xdd[k].head(na),
                                                  out.flight_hybrid));
    DoNotOptimize(out.flight_hybrid.dxdd_dx.data());
  });
  addGaitopt(s, "SupportHybridDerivatives", [&, ns, na](Workspace& ws, Outputs& out, int k) {
    DoNotOptimize(supportHybridDynamicsDerivatives(model, ws, kStance, s.x[k].head(ns),
                                                   s.xd[k].head(ns), s.xdd[k].head(na),
                                                   out.support_hybrid));
    DoNotOptimize(out.support_hybrid.dxdd_dxs.data());
  });

  addGaitopt(s, "RneaDerivatives", [&](Workspace& ws, Outputs&, int k) {
    DoNotOptimize(rneaDerivatives(model, ws, s.x[k], s.xd[k], s.xdd[k]).data());
  });
  // The forward-mode differentiation the analytic derivatives are tested against.
  add(s, "RneaDerivatives", "gaitopt_ad", [&s](benchmark::State& state) {
    Workspace ws(*s.model);
    int k = 0;
    for (auto _ : state) {
      DoNotOptimize(rneaDerivativesAD(*s.model, ws, s.x[k], s.xd[k], s.xdd[k]).data());
      k = next(k);
    }
  });

  addGaitopt(s, "ImpactMap", [&](Workspace& ws, Outputs& out, int k) {
    DoNotOptimize(impactMap(model, ws, kStance, s.x[k], s.xd[k], out.impact));
    DoNotOptimize(out.impact.xd_post.data());
  });
  addGaitopt(s, "ImpactMapDerivatives", [&](Workspace& ws, Outputs& out, int k) {
    DoNotOptimize(impactMapDerivatives(model, ws, kStance, s.x[k], s.xd[k], out.impact));
    DoNotOptimize(out.impact.dxdpost_dx.data());
  });
}

// The console table, keeping each benchmark's CPU time per call [ns] for the ratios.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  RatioReporter() : ConsoleReporter(OO_None) {}

  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& run : runs) {
      const bool median = run.run_type == Run::RT_Aggregate && run.aggregate_name == "median";
      if (run.error_occurred || (run.run_type == Run::RT_Aggregate && !median)) continue;
      const double ns =
          run.GetAdjustedCPUTime() * 1e9 / benchmark::GetTimeUnitMultiplier(run.time_unit);
      auto [it, inserted] = times_.try_emplace(run.run_name.str(), Time{ns, median});
      if (inserted || (median && !it->second.median)) {
        it->second = {ns, median};
      } else if (!median && !it->second.median) {
        it->second.ns = std::min(it->second.ns, ns);
      }
    }
  }

  // "quantity/impl over FlightFD/mujoco" for each subject that ran both.
  void printRatios(const std::vector<std::string>& labels) const {
    const char* quantities[] = {"FlightFDDerivatives/gaitopt", "FlightHybridDerivatives/gaitopt",
                                "SupportHybridDerivatives/gaitopt"};
    bool header = false;
    for (const std::string& label : labels) {
      const auto base = times_.find("BM_" + label + "_FlightFD/mujoco");
      if (base == times_.end()) continue;
      for (const char* q : quantities) {
        const auto it = times_.find("BM_" + label + "_" + q);
        if (it == times_.end()) continue;
        if (!header) std::printf("\nAs multiples of mj_forward on the same model (this run):\n");
        header = true;
        std::printf("  %-9s %-33s %5.2fx  (%.0f ns / %.0f ns)\n", label.c_str(), q,
                    it->second.ns / base->second.ns, it->second.ns, base->second.ns);
      }
    }
  }

 private:
  struct Time {
    double ns;
    bool median;
  };
  std::map<std::string, Time> times_;
};

}  // namespace
}  // namespace gaitopt

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::AddCustomContext("mujoco", mj_versionString());
  // Subjects outlive the run: the registered benchmarks refer to them.
  gaitopt::Subject five_link("FiveLink", gaitopt::testing::fiveLinkRunner(),
                             "five_link_runner.urdf", 1);
  gaitopt::Subject biped12("Biped12", gaitopt::testing::biped12(), "biped12.urdf", 2);
  gaitopt::registerAll(five_link);
  gaitopt::registerAll(biped12);
  gaitopt::RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  reporter.printRatios({five_link.label, biped12.label});
  benchmark::Shutdown();
  return 0;
}
