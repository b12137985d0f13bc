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
#include <benchmark/benchmark.h>

#include <filesystem>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "core/dynamics/crba.hpp"
#include "core/dynamics/flight_dynamics.hpp"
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

void registerAll(Subject& s) {
  const Model& model = *s.model;
  const int n_support = model.n_support();

  add(s, "H", "gaitopt", [&](benchmark::State& state) {
    Workspace ws(model);
    int k = 0;
    for (auto _ : state) {
      benchmark::DoNotOptimize(crba(model, ws, s.x[k]).data());
      k = next(k);
    }
  });
  add(s, "H", "mujoco", [&](benchmark::State& state) {
    const mjModel* m = s.mujoco->m();
    mjData* d = s.mujoco->d();
    int k = 0;
    for (auto _ : state) {
      s.loadMujocoState(k);
      mj_kinematics(m, d);
      mj_comPos(m, d);
      mj_crb(m, d);
      benchmark::DoNotOptimize(d->qM);
      k = next(k);
    }
  });

  add(s, "Bias", "gaitopt", [&](benchmark::State& state) {
    Workspace ws(model);
    int k = 0;
    for (auto _ : state) {
      benchmark::DoNotOptimize(nonLinearEffects(model, ws, s.x[k], s.xd[k]).data());
      k = next(k);
    }
  });
  add(s, "Bias", "mujoco", [&](benchmark::State& state) {
    const mjModel* m = s.mujoco->m();
    mjData* d = s.mujoco->d();
    int k = 0;
    for (auto _ : state) {
      s.loadMujocoState(k);
      mj_kinematics(m, d);
      mj_comPos(m, d);
      mj_comVel(m, d);
      mj_rne(m, d, 0, d->qfrc_bias);
      benchmark::DoNotOptimize(d->qfrc_bias);
      k = next(k);
    }
  });

  add(s, "FlightFD", "gaitopt", [&](benchmark::State& state) {
    Workspace ws(model);
    FlightDynamics out(model);
    int k = 0;
    for (auto _ : state) {
      benchmark::DoNotOptimize(flightForwardDynamics(model, ws, s.x[k], s.xd[k], s.n[k], out));
      benchmark::DoNotOptimize(out.xdd.data());
      k = next(k);
    }
  });
  add(s, "FlightFD", "mujoco", [&](benchmark::State& state) {
    const mjModel* m = s.mujoco->m();
    mjData* d = s.mujoco->d();
    int k = 0;
    for (auto _ : state) {
      s.loadMujocoState(k);
      mj_forward(m, d);
      benchmark::DoNotOptimize(d->qacc);
      k = next(k);
    }
  });
  add(s, "FlightFD", "mujoco_minimal", [&](benchmark::State& state) {
    const mjModel* m = s.mujoco->m();
    mjData* d = s.mujoco->d();
    std::vector<double> rhs(m->nv);
    int k = 0;
    for (auto _ : state) {
      s.loadMujocoState(k);
      mj_kinematics(m, d);
      mj_comPos(m, d);
      mj_crb(m, d);
      mj_factorM(m, d);
      mj_comVel(m, d);
      mj_rne(m, d, 0, d->qfrc_bias);
      for (int i = 0; i < m->nv; ++i) rhs[i] = d->qfrc_applied[i] - d->qfrc_bias[i];
      mj_solveM(m, d, d->qacc, rhs.data(), 1);
      benchmark::DoNotOptimize(d->qacc);
      k = next(k);
    }
  });

  add(s, "SupportFD", "gaitopt", [&, n_support](benchmark::State& state) {
    Workspace ws(model);
    SupportDynamics out(model);
    int k = 0;
    for (auto _ : state) {
      benchmark::DoNotOptimize(supportForwardDynamics(model, ws, kStance, s.x[k].head(n_support),
                                                      s.xd[k].head(n_support), s.n[k], out));
      benchmark::DoNotOptimize(out.xdd.data());
      k = next(k);
    }
  });

  add(s, "FlightFDDerivatives", "gaitopt", [&](benchmark::State& state) {
    Workspace ws(model);
    FlightDynamics out(model);
    int k = 0;
    for (auto _ : state) {
      benchmark::DoNotOptimize(
          flightForwardDynamicsDerivatives(model, ws, s.x[k], s.xd[k], s.n[k], out));
      benchmark::DoNotOptimize(out.dxdd_dx.data());
      k = next(k);
    }
  });
  add(s, "FlightFDDerivatives", "mujoco_transitionFD", [&](benchmark::State& state) {
    const mjModel* m = s.mujoco->m();
    mjData* d = s.mujoco->d();
    const int nx = 2 * m->nv + m->na;
    std::vector<double> A(static_cast<std::size_t>(nx) * nx);
    int k = 0;
    for (auto _ : state) {
      s.loadMujocoState(k);
      mjd_transitionFD(m, d, 1e-6, 1, A.data(), nullptr, nullptr, nullptr);
      benchmark::DoNotOptimize(A.data());
      k = next(k);
    }
  });

  add(s, "SupportFDDerivatives", "gaitopt", [&, n_support](benchmark::State& state) {
    Workspace ws(model);
    SupportDynamics out(model);
    int k = 0;
    for (auto _ : state) {
      benchmark::DoNotOptimize(supportForwardDynamicsDerivatives(
          model, ws, kStance, s.x[k].head(n_support), s.xd[k].head(n_support), s.n[k], out));
      benchmark::DoNotOptimize(out.dxdd_dxs.data());
      k = next(k);
    }
  });

  add(s, "RneaDerivatives", "gaitopt", [&](benchmark::State& state) {
    Workspace ws(model);
    int k = 0;
    for (auto _ : state) {
      benchmark::DoNotOptimize(rneaDerivatives(model, ws, s.x[k], s.xd[k], s.xdd[k]).data());
      k = next(k);
    }
  });

  add(s, "ImpactMap", "gaitopt", [&](benchmark::State& state) {
    Workspace ws(model);
    ImpactMap out(model);
    int k = 0;
    for (auto _ : state) {
      benchmark::DoNotOptimize(impactMap(model, ws, kStance, s.x[k], s.xd[k], out));
      benchmark::DoNotOptimize(out.xd_post.data());
      k = next(k);
    }
  });
  add(s, "ImpactMapDerivatives", "gaitopt", [&](benchmark::State& state) {
    Workspace ws(model);
    ImpactMap out(model);
    int k = 0;
    for (auto _ : state) {
      benchmark::DoNotOptimize(impactMapDerivatives(model, ws, kStance, s.x[k], s.xd[k], out));
      benchmark::DoNotOptimize(out.dxdpost_dx.data());
      k = next(k);
    }
  });
}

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
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
