"""Laws every stored gaitoptd result must obey, whatever happened to the server while it was
made: checked by tests/service/random_kill_test.py on every result it reads (over HTTP or from
the database), and usable on any result JSON (docs/results.md, docs/reliability.md).

check_result(text) returns a list of violations (empty: the result obeys every law) and
measures(text) the figures the tolerances below were set from.
"""
import json
import math

# Terminations a result can carry (api/openapi.yaml, docs/service.md "Failed jobs"): a result
# that did not converge must say which of these stopped it.
DOCUMENTED_TERMINATIONS = ("converged", "iteration_limit", "time_limit", "cancelled", "diverged",
                           "stalled")
# The take-off continuity the solver was asked for is 1e-6 (solver.continuity_tolerance); a
# stored step is expected well inside 1e-5.
RESIDUAL_LIMIT = 1e-5
# |trapezoid over the samples of the summed joint power - metrics.energy_J| <= this times
# metrics.abs_work_J. metrics.energy_J is the solver's own quadrature under error control,
# the trapezoid a second-order rule on the 200-500 samples, so they differ by the rule's
# discretisation error. Measured (docs/reliability.md): at most 1.84e-4 of |work| on the 157
# five-link results of four random-kill runs (medians 7.7e-5 to 1.1e-4), 2.1e-4 on the 3D
# biped's service-test result; the bound leaves a factor of about 5.
ENERGY_TOLERANCE = 1e-3
# |sum over joints of metrics.joints[j].mean_power * period - metrics.energy_J| <= this times
# metrics.abs_work_J: the per-joint quadratures and the total are integrated together, so they
# agree to rounding. Measured: at most 8e-16 by BDF; by Adams (orders up to 12, whose history is
# rescaled at every change of step) up to 1.6e-12 on one random-kill job (2026-12-18), most
# below 2e-13.
JOINT_SUM_TOLERANCE = 1e-10
# power == qd * tau for each actuated joint and sample: the sampler computes the product, the
# JSON writer prints round-trip doubles, so the re-computed product is exact (measured: 0).
POWER_TOLERANCE = 1e-12  # relative, per sample and joint
# |metrics.energy_J - metrics.impact_loss_J| <= this times metrics.abs_work_J: over a periodic
# step the actuators' net work equals the kinetic energy the landing takes (gravity's work and
# the kinetic energy return to their start), to within what the take-off residual and the
# integration tolerance leave. Measured: at most 1.7e-8 at integration tolerance 1e-9 (the
# random-kill jobs), 6e-7 at 1e-7 with a residual of 7.5e-7.
IMPACT_TOLERANCE = 1e-5
# The step ends at gait.period.
PERIOD_TOLERANCE = 1e-9


def _finite(x):
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def _trapezoid(t, values):
    return sum(0.5 * (t[k + 1] - t[k]) * (values[k] + values[k + 1]) for k in range(len(t) - 1))


def measures(text):
    """The figures the laws compare, from a result JSON (str or bytes); raises on a result too
    malformed to measure."""
    r = json.loads(text)
    traj = r["trajectory"]
    t = traj["t"]
    power = traj["power"]
    coords = r["model"]["coordinates"]
    actuated = r["model"]["actuated"]
    index = [coords.index(name) for name in actuated]
    summed = [sum(p) for p in power]
    from_product = [sum(qd[i] * tau[j] for j, i in enumerate(index))
                    for qd, tau in zip(traj["qd"], traj["tau"])]
    m = r["metrics"]
    abs_work = m["abs_work_J"]
    period = r["gait"]["period"]
    worst_power = 0.0
    for k, (qd, tau, p) in enumerate(zip(traj["qd"], traj["tau"], power)):
        for j, i in enumerate(index):
            worst_power = max(worst_power, abs(p[j] - qd[i] * tau[j]) / max(1.0, abs(p[j])))
    joint_sum = sum(j["mean_power"] for j in m["joints"]) * period
    return {
        "energy_J": m["energy_J"],
        "abs_work_J": abs_work,
        "trapezoid_power_J": _trapezoid(t, summed),
        "trapezoid_qd_tau_J": _trapezoid(t, from_product),
        "energy_error": abs(_trapezoid(t, summed) - m["energy_J"]) / abs_work,
        "energy_error_qd_tau": abs(_trapezoid(t, from_product) - m["energy_J"]) / abs_work,
        "joint_sum_error": abs(joint_sum - m["energy_J"]) / abs_work,
        "power_error": worst_power,
        "residual": r["convergence"]["residual"],
        "end_error": abs(t[-1] - period),
        "impact_error": abs(m["energy_J"] - m["impact_loss_J"]) / abs_work,
    }


def check_result(text):
    """Every law the result breaks, as messages; [] when it obeys them all."""
    try:
        r = json.loads(text)
    except (ValueError, UnicodeDecodeError) as e:
        return [f"the result is not JSON: {e}"]
    if not isinstance(r, dict):
        return ["the result is not a JSON object"]
    errors = []
    try:
        errors += _check_convergence(r)
        errors += _check_trajectory(r)
        if not errors:
            errors += _check_energy(text)
    except (KeyError, IndexError, TypeError, ValueError, ZeroDivisionError) as e:
        errors.append(f"malformed result: {type(e).__name__}: {e}")
    return errors


def _check_convergence(r):
    errors = []
    c = r["convergence"]
    if c["converged"] is not True:
        if c.get("termination") not in DOCUMENTED_TERMINATIONS or c["termination"] == "converged":
            errors.append(f"not converged and termination {c.get('termination')!r} is not "
                          f"one of the documented ones {DOCUMENTED_TERMINATIONS}")
    elif c.get("termination") != "converged":
        errors.append(f"converged with termination {c.get('termination')!r}")
    if not (_finite(c["residual"]) and c["residual"] < RESIDUAL_LIMIT):
        errors.append(f"convergence.residual {c['residual']!r} not below {RESIDUAL_LIMIT}")
    return errors


def _check_trajectory(r):
    errors = []
    traj = r["trajectory"]
    t, phase = traj["t"], traj["phase"]
    coords, actuated = r["model"]["coordinates"], r["model"]["actuated"]
    n = len(t)
    if n < 2:
        return [f"{n} samples"]
    if n != r["job"]["samples"]:
        errors.append(f"{n} samples, the job asked for {r['job']['samples']}")
    for name in ("phase", "q", "qd", "qdd", "tau", "power", "grf"):
        if len(traj[name]) != n:
            errors.append(f"trajectory.{name} has {len(traj[name])} rows, t has {n}")
    if errors:
        return errors
    for name, width in (("q", len(coords)), ("qd", len(coords)), ("qdd", len(coords)),
                        ("tau", len(actuated)), ("power", len(actuated))):
        for k, row in enumerate(traj[name]):
            if len(row) != width or not all(_finite(x) for x in row):
                errors.append(f"trajectory.{name}[{k}] is not {width} finite numbers")
                break
    if not all(_finite(x) for x in t):
        errors.append("trajectory.t holds a number that is not finite")
        return errors
    # Support samples first, then flight; nothing else.
    if set(phase) - {"support", "flight"}:
        errors.append(f"unknown phases {sorted(set(phase) - {'support', 'flight'})}")
    n_support = 0
    while n_support < n and phase[n_support] == "support":
        n_support += 1
    if n_support == 0:
        errors.append("the step does not start in support")
    if any(p != "flight" for p in phase[n_support:]):
        errors.append("a support sample follows a flight sample")
    # Time: from 0, increasing within each phase; the take-off instant is both the last support
    # sample and the first flight sample (a zero-width pair, the only repeated time).
    if abs(t[0]) > PERIOD_TOLERANCE:
        errors.append(f"t starts at {t[0]!r}, not 0")
    for k in range(n - 1):
        if t[k + 1] > t[k]:
            continue
        if not (k + 1 == n_support and t[k + 1] == t[k]):
            errors.append(f"t is not increasing at sample {k + 1}: {t[k]!r} -> {t[k + 1]!r}")
            break
    period = r["gait"]["period"]
    if abs(t[-1] - period) > PERIOD_TOLERANCE:
        errors.append(f"t ends at {t[-1]!r}, gait.period is {period!r} "
                      f"(off by {abs(t[-1] - period):.3g} > {PERIOD_TOLERANCE})")
    return errors


def _check_energy(text):
    errors = []
    m = measures(text)
    if m["power_error"] > POWER_TOLERANCE:
        errors.append(f"power differs from qd * tau by {m['power_error']:.3g} (relative) "
                      f"> {POWER_TOLERANCE}")
    for key, value, what in (("energy_error", "trapezoid_power_J", "trapezoid of trajectory.power"),
                             ("energy_error_qd_tau", "trapezoid_qd_tau_J", "trapezoid of qd * tau")):
        if not m[key] <= ENERGY_TOLERANCE:
            errors.append(f"{what} = {m[value]:.9g} J differs from metrics.energy_J "
                          f"= {m['energy_J']:.9g} J by {m[key]:.3g} of abs_work_J "
                          f"({m['abs_work_J']:.6g} J) > {ENERGY_TOLERANCE}")
    if not m["joint_sum_error"] <= JOINT_SUM_TOLERANCE:
        errors.append(f"the joints' mean powers times the period differ from metrics.energy_J by "
                      f"{m['joint_sum_error']:.3g} of abs_work_J > {JOINT_SUM_TOLERANCE}")
    if not m["impact_error"] <= IMPACT_TOLERANCE:
        errors.append(f"metrics.energy_J = {m['energy_J']:.9g} J differs from the impact loss by "
                      f"{m['impact_error']:.3g} of abs_work_J > {IMPACT_TOLERANCE}")
    if not m["abs_work_J"] > 0:
        errors.append(f"metrics.abs_work_J {m['abs_work_J']!r} is not positive")
    return errors
