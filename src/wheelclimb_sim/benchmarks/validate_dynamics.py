"""Figures of docs/validation.md: the dynamic model against the report's statements.

Usage: python src/wheelclimb_sim/benchmarks/validate_dynamics.py BLOCK [RIG_PARAMS], BLOCK one
of full, rig, map, ramp, yaw, converged, peaks, sensitivity, processc, outcomes, all
(outcomes takes WORKERS instead of RIG_PARAMS, default 0: this process; RIG_PARAMS, a
built-in name or YAML path, replaces scale_rig in rig and map). Prints one block per "Must
show" item of issues 4 and 11 (numbers only; the comparison is in the docs). The default
contact model is the rigid one (``contact.DEFAULT_CONTACT_MODEL``); every block names the
model it runs: full, rig, map, ramp and processc both, yaw the rigid one, converged, peaks and
sensitivity the elastic one.
"""

from __future__ import annotations

import dataclasses
import math
import sys
from collections import Counter

import numba
import numpy as np
from wheelclimb_sim.dynamics.elastic_limit import elastic_limit, ramp_departure_index
from wheelclimb_sim.dynamics.excitation import misalignment_bump, process_b_test, ramp, step
from wheelclimb_sim.dynamics.simulate import Scenario, simulate, simulate_ensemble
from wheelclimb_sim.identification.measure import held_step_run, rig_rows
from wheelclimb_sim.parameters import load_parameters
from wheelclimb_sim.rig.measurement_chain import PHASE_ONE, PHASE_TWO, chain_from_parameters
from wheelclimb_sim.rig.runs import scenario_for
from wheelclimb_sim.rig.summary import flange_contact_pause_s, pulse_duration_s, summarize

from wheelclimb_sim import quasisteady

G = 9.80665


def truck_step(force_n: float, **kw) -> Scenario:
    return Scenario(force=step(force_n, target="truck"), duration_s=0.6, process="C", **kw)


def peaks(signal: np.ndarray) -> np.ndarray:
    """Indices of local maxima."""
    return np.flatnonzero((signal[1:-1] > signal[:-2]) & (signal[1:-1] >= signal[2:])) + 1


def full_scale() -> None:
    """3.3.2: steps on the truck. The elastic model against the limit of its own balance
    (elastic_limit: wheel L/V at the limit) and the report's balance (eq 2.3, eta = 0), with
    the printed K_phi and with journal springs 2 m apart (K_z b^2 = 2e6 N m/rad)."""
    params = load_parameters("full_scale")
    stiff = dataclasses.replace(params, primary_roll_stiffness_nmprad=2.0e6)
    cases = (("elastic", params), ("elastic", stiff), ("rigid", params))
    for contact, case in cases:
        model = quasisteady.model_from_parameters(case, contact)
        limits = [float(quasisteady.derailment_limit(model, 0.0).wheel_lv_limit[0])]
        if contact == "elastic":
            own = elastic_limit(case)
            limits.append(own.wheel_lv)
            print(f"elastic contact, K_phi {case.primary_roll_stiffness_nmprad:g} N m/rad: "
                  f"limit of its own balance {own.end} ({own.mode}) at wheel L/V "
                  f"{own.wheel_lv:.3f}, F / F_z0 {own.load_factor:.3f}")  # fmt: skip
        print(f"{contact} contact: quasisteady wheel L/V limit (report's balance) at zero yaw "
              f"{limits[0]:.3f} (report: 2.0)")  # fmt: skip
        print(
            "force_kN outcome   t_contact_ms t_derail_ms ymax_mm min_Omega_ratio max_yaw_mrad "
            "peakLV t_LV>limits_ms N0_kN Npeak_kN loss(side,ms) truck_peaks_mm"
        )
        steps = (-2.5e4, -3.0e4, -3.5e4, -4.0e4, -5.0e4, -6.0e4, -6.5e4, -7.0e4, -1.0e5)
        for force in (*steps, -1.2e5, -1.4e5):
            run = simulate(truck_step(force, contact_model=contact), case)
            o = run.outcome
            lv = run.wheel_lv[:, 1]
            dt = 1.0 / run.scenario.sample_rate_hz
            above = [float(1e3 * dt * np.count_nonzero(lv > limit)) for limit in limits]
            truck = -run.truck_lateral_displacement_m
            tp = peaks(truck)
            loss = [(s, round(1e3 * t, 1)) for s, t in o.contact_loss_s][:3]
            print(
                f"{force / 1e3:8.0f} {o.outcome:13s} {1e3 * o.flange_contact_s:8.1f} "
                f"{1e3 * o.derailment_s:10.1f} "
                f"{1e3 * np.abs(run.lateral_displacement_m).max():7.2f} "
                f"{run.axle_speed_ratio.min():10.4f} {1e3 * np.abs(run.yaw_rad).max():10.3f} "
                f"{lv.max():7.2f} {above} "
                f"{run.normal_force_n[0, 1] / 1e3:6.1f} "
                f"{run.normal_force_n[:, 1].max() / 1e3:8.0f} "
                f"{loss} {np.round(1e3 * truck[tp][:3], 2)}"
            )
    base = simulate(truck_step(-3.0e4, contact_model="rigid"), params)
    fixed = simulate(truck_step(-3.0e4, contact_model="rigid", axle_speed="fixed"), params)
    no_gyro = simulate(truck_step(-3.0e4, contact_model="rigid", gyroscopic=False), params)
    tight = simulate(truck_step(-3.0e4, contact_model="rigid", rtol=1e-7), params)
    ymax = np.abs(base.lateral_displacement_m).max()
    for name, other in (("fixed axle speed", fixed), ("no gyroscopic", no_gyro),
                        ("rtol 1e-7 (base 1e-6)", tight)):  # fmt: skip
        change = np.abs(other.lateral_displacement_m).max() / ymax - 1.0
        nchange = other.normal_force_n[:, 1].max() / base.normal_force_n[:, 1].max() - 1.0
        print(
            f"rigid 30 kN, {name}: outcome {other.outcome.outcome}, max|y| change "
            f"{100 * change:+.3f} %, peak N change {100 * nchange:+.2f} %"
        )


def derailing_step_n(params, contact: str, low_n: float = 10.0, tolerance_n: float = 0.5):
    """Smallest held step (within ``tolerance_n``) whose run derails completely, by bisection
    between ``low_n`` and the actuator's limit; None if the limit does not derail."""
    high_n = params.actuator_max_force_n
    if held_step_run(params, high_n, contact).outcome.outcome != "complete":
        return None
    while high_n - low_n > tolerance_n:
        middle = 0.5 * (low_n + high_n)
        if held_step_run(params, middle, contact).outcome.outcome == "complete":
            high_n = middle
        else:
            low_n = middle
    return low_n, high_n


def _ms(seconds: float | None) -> str:
    return "-" if seconds is None or math.isnan(seconds) else f"{1e3 * seconds:.1f}"


def rig_case(params, force_n: float, contact: str) -> None:
    """One held-step run against 3.4.2: the pause (rig/summary.py: the displacement held at
    flange contact until the climb takes off), the pulse (the flange-contact period), peak L,
    the deceleration at contact and the L/V peaks, on the 100 Hz / 400 Hz chain."""
    run = held_step_run(params, force_n, contact)
    o = run.outcome
    rows = rig_rows(run, params, PHASE_TWO)
    t, in_contact = rows["t_s"], rows["right_flange_contact"]
    s = summarize(rows, "right", wheel_lv_limit=None)
    toward_m = -(rows["true_lateral_displacement_m"] - rows["track_lateral_m"])
    pauses = [flange_contact_pause_s(t, toward_m, in_contact, f) for f in (0.05, 0.2)]
    contact_t = t[in_contact]
    period = contact_t[-1] - contact_t[0] if contact_t.size else math.nan
    approach = float(np.max(-run.state[run.time_s <= o.flange_contact_s, 1]))
    lateral, toward = rows["right_lateral_n"], -rows["lateral_accel_mps2"]
    k = int(np.argmin(toward))
    pushed = float(np.max(toward[t <= o.flange_contact_s]))
    lv = rows["right_lv"]
    lv_peaks = peaks(lv)
    big = lv_peaks[lv[lv_peaks] > 0.3 * lv.max()][:4]
    pause = s["flange_contact_pause_ms"]
    print(
        f"{contact} {force_n:.1f} N: {o.outcome}, approach {1e3 * approach:.0f} mm/s, contact at "
        f"{_ms(o.flange_contact_s)} ms; pause {_ms(None if pause is None else pause / 1e3)} ms "
        f"(take-off 5 % / 20 %: {_ms(pauses[0])} / {_ms(pauses[1])}), climb to the max-angle "
        f"point {_ms(o.max_angle_passed_s - o.flange_contact_s)} ms; flange contact period "
        f"{_ms(period)} ms ({_ms(s['flange_contact_s'])} in contact), derailed "
        f"{_ms(o.derailment_s - o.flange_contact_s)} ms after contact"
    )
    print(
        f"   100 Hz: peak L {s['peak_lateral_force_n']:.1f} N, L above 50 % "
        f"{_ms(s['lateral_force_pulse_s'])} ms; acceleration toward the rail {pushed / G:+.2f}"
        f" g before contact, {s['peak_lateral_decel_g']:+.2f} g at contact (m a "
        f"{params.wheelset_mass_kg * toward[k]:+.1f} N) with L {lateral[k]:.1f} N, applied "
        f"{-rows['applied_force_n'][k]:.1f} N; L/V peaks at {np.round(1e3 * t[big], 1)} ms: "
        f"{np.round(lv[big], 2)}; V min {rows['right_vertical_n'].min():.1f} N at "
        f"{1e3 * t[np.argmin(rows['right_vertical_n'])]:.1f} ms"
    )
    phase_one = rig_rows(run, params, PHASE_ONE)
    print(
        f"   25 Hz/200 Hz: peak L {phase_one['right_lateral_n'].max():.1f} N, L above 50 % "
        f"{_ms(pulse_duration_s(phase_one['t_s'], phase_one['right_lateral_n'], 0.5))} ms"
    )


def rig(params_name: str = "scale_rig") -> None:
    """Report 3.4.2 (Figs 3.10-3.17, a derailing Process B run): held steps at 0 deg from the
    largest that does not derail up, each model named; then the elastic model with a softer
    lateral support in series (the rail's, a stand-in for compliance the report does not give)."""
    params = load_parameters(params_name)
    k_rail, m_rail = params.rail_lateral_stiffness_npm, params.rail_lateral_modal_mass_kg
    softer = dataclasses.replace(
        params,
        rail_lateral_stiffness_npm=0.1 * k_rail,
        rail_lateral_damping_nspm=0.2 * math.sqrt(0.1 * k_rail * m_rail),  # 10 % of critical
    )
    for label, contact, variant in (
        ("", "elastic", params),
        ("", "rigid", params),
        (f" (rail lateral stiffness x0.1: {0.1 * k_rail:.3g} N/m)", "elastic", softer),
    ):
        bracket = derailing_step_n(variant, contact)
        if bracket is None:
            print(f"{contact}{label}: no held step up to {variant.actuator_max_force_n} N derails")
            continue
        low, high = bracket
        print(
            f"{contact}{label}: held steps at 0 deg derail completely from {low:.1f}-{high:.1f} N"
        )
        top = variant.actuator_max_force_n
        for force in sorted({low, high, min(high + 10.0, top), top}):
            rig_case(variant, force, contact)
    # The approach speed's sensitivity to the start offset (a choice) and friction (App. B:
    # 0.3-0.52), at 45 N (1.5x the rigid limit) and 80 N (just above the elastic one).
    print("start offset/friction: approach speed, peak L, deceleration at contact, pause, period")
    for contact, force in (("rigid", 45.0), ("elastic", 80.0)):
        cells = []
        for offset, mu in ((o, f) for o in (0.5e-3, 1.5e-3, 2.0e-3) for f in (0.3, 0.52)):
            changed = dataclasses.replace(
                params, initial_lateral_offset_m=offset, friction_coefficient=mu
            )
            run = held_step_run(changed, force, contact)
            rows = rig_rows(run, changed, PHASE_TWO)
            approach = np.max(-run.state[run.time_s <= run.outcome.flange_contact_s, 1])
            s = summarize(rows, "right", wheel_lv_limit=None)
            pause = s["flange_contact_pause_ms"]
            contact_t = rows["t_s"][rows["right_flange_contact"]]
            cells.append(
                f"{1e3 * offset:.1f} mm/{mu}: {1e3 * approach:.0f} mm/s, L "
                f"{s['peak_lateral_force_n']:.0f} N, {s['peak_lateral_decel_g']:+.2f} g, pause "
                f"{_ms(None if pause is None else pause / 1e3)} ms, contact "
                f"{_ms(contact_t[-1] - contact_t[0])} ms"
            )
        print(f"{contact} {force:.0f} N: " + "; ".join(cells))


def outcome_map(params_name: str = "scale_rig") -> None:
    """Table 4.2: outcomes of both models at -3 / 0 / +3 deg over the actuator's forces (to
    its limit) and holds, and which of the three outcomes each angle gives."""
    params = load_parameters(params_name)
    forces = np.arange(20.0, params.actuator_max_force_n + 1.0, 5.0)
    holds = (0.05, 0.1, 0.15, 0.2, 0.3, 0.4)
    for contact, angle in ((c, a) for c in ("elastic", "rigid") for a in (-3.0, 0.0, 3.0)):
        scenarios = []
        for force in forces:
            for hold in holds:
                test = process_b_test(params, force, hold)
                scenarios.append(Scenario(
                    force=test.force, duration_s=1.2, process="B",
                    angle_of_attack_rad=math.radians(angle), contact_model=contact,
                    initial_lateral_m=test.initial_lateral_offset_m, sample_rate_hz=1000.0,
                ))  # fmt: skip
        runs = simulate_ensemble(scenarios, params)
        outcomes = [r.outcome.outcome for r in runs]
        tally = dict(sorted(Counter(outcomes).items()))
        print(f"{contact}, angle of attack {angle:+.0f} deg: {tally} (rows force N, columns hold "
              f"s {holds})")  # fmt: skip
        for i, force in enumerate(forces):
            cells = outcomes[i * len(holds) : (i + 1) * len(holds)]
            print(f"  {force:5.0f} " + " ".join(f"{o[:12]:>13}" for o in cells))


def _ramp_run(params, rate: float, contact: str):
    return simulate(Scenario(force=ramp(-rate, target="wheelset"),
                             duration_s=0.99 * params.actuator_max_force_n / rate, process="B",
                             initial_lateral_m=0.0, sample_rate_hz=1000.0,
                             contact_model=contact), params)  # fmt: skip


def elastic_ramp(params, rate: float) -> None:
    """The elastic ramp against the limit of its own balance (dynamics.elastic_limit) and the
    report's balance (quasisteady, eq 2.3, on the elastic branches)."""
    run = _ramp_run(params, rate, "elastic")
    k = ramp_departure_index(run)
    load = (run.lateral_force_n[k, 1] - run.lateral_force_n[k, 0]) / params.axle_load_n
    wheel, axle = float(run.wheel_lv[k, 1]), float(run.axle_lv[k])
    own = elastic_limit(params)
    print(
        f"{params.name} elastic ramp {rate:g} N/s (lateral_load_height_m "
        f"{params.lateral_load_height_m:g}, K_phi {params.primary_roll_stiffness_nmprad:g}): "
        f"{run.outcome.outcome} at "
        f"{run.outcome.derailment_s:.3f} s; departs at {run.time_s[k]:.3f} s: contact "
        f"lateral force / F_z0 {load:.3f}, axle L/V {axle:.3f}, wheel L/V {wheel:.3f}, "
        f"V (left, right) {np.round(run.vertical_force_n[k] / params.axle_load_n, 3)} F_z0"
    )
    print(f"  own balance: {own.end} ({own.mode}) at F / F_z0 {own.load_factor:.3f} "
          f"({100 * (load / own.load_factor - 1):+.1f} %), axle L/V {own.axle_lv:.3f} "
          f"({100 * (axle / own.axle_lv - 1):+.1f} %), wheel L/V {own.wheel_lv:.3f} "
          f"({100 * (wheel / own.wheel_lv - 1):+.1f} %); other wheel lifts at "
          f"{own.wheel_lift_load_factor:.3f}")  # fmt: skip
    plain = quasisteady.derailment_limit(quasisteady.model_from_parameters(params, "elastic"), 0.0)
    print(
        f"  report's balance (eq 2.3, eta = 0): axle {plain.axle_lv_limit[0]:.3f}, wheel "
        f"{plain.wheel_lv_limit[0]:.3f}"
    )


def elastic_limits() -> None:
    """The elastic model's quasisteady limits, its own balance and the report's (eq 2.3,
    eta = 0, on the same branches), beside the report's figures (3.3.2; 4.2, Fig 4.2)."""
    full = load_parameters("full_scale")
    rig = load_parameters("scale_rig")
    cases = (
        ("full_scale", full, 0.0, "wheel 2.0"),
        ("full_scale K_phi 2e6", dataclasses.replace(full, primary_roll_stiffness_nmprad=2e6),
         0.0, "wheel 2.0"),
        ("scale_rig", rig, 3.0, "axle 0.4"),
        ("scale_rig", rig, 0.0, "axle 0.6"),
        ("scale_rig", rig, -3.0, "axle 3.1"),
    )  # fmt: skip
    print(
        "set angle_deg | own balance: end mode F/F_z0 axle wheel | report's balance: axle "
        "wheel | report"
    )
    for name, params, angle, report in cases:
        psi = math.radians(angle)
        plain = quasisteady.derailment_limit(quasisteady.model_from_parameters(params, "elastic"),
                                             psi)  # fmt: skip
        try:
            own = elastic_limit(params, psi)
            mine = (f"{own.end} {own.mode} {own.load_factor:.3f} {own.axle_lv:.3f} "
                    f"{own.wheel_lv:.3f}")  # fmt: skip
        except ValueError as error:
            mine = f"none ({error})"
        print(
            f"{name} {angle:+.0f} | {mine} | {plain.axle_lv_limit[0]:.3f} "
            f"{plain.wheel_lv_limit[0]:.3f} | {report}"
        )


def slow_ramp() -> None:
    """Process A: a slow ramp on the wheelset at zero yaw. Elastic: where it leaves its
    equilibria against the limit of its own balance (elastic_ramp). Rigid: the climbing wheel's
    and the axle's L/V where the contact passes the maximum-contact-angle point, against the
    quasisteady limit at eta = 0 and at the roll moment the run's wheelset carries there
    (quasisteady.limit_at_roll_moment_of, levers of the rigid climb path at that point)."""
    elastic_limits()
    for name, rate in (("full_scale", 1.0e5), ("scale_rig", 30.0)):
        params = load_parameters(name)
        elastic_ramp(params, rate)
        if name == "scale_rig":  # the climb's lateral creep resists a faster ramp
            elastic_ramp(params, 0.1 * rate)
        if name == "full_scale":  # journal springs 2 m apart: K_phi = K_z b^2 (parameters.md)
            elastic_ramp(dataclasses.replace(params, primary_roll_stiffness_nmprad=2.0e6), rate)
        else:  # the force at the journals' height instead of the gimbal's roll axis
            elastic_ramp(dataclasses.replace(params, lateral_load_height_m=0.0), rate)
        model = quasisteady.model_from_parameters(params, "rigid")
        run = _ramp_run(params, rate, "rigid")
        if not math.isfinite(run.outcome.max_angle_passed_s):
            print(f"{name} rigid ramp {rate:g} N/s: {run.outcome.outcome}, never past the "
                  "maximum-angle point")  # fmt: skip
            continue
        k = int(np.searchsorted(run.time_s, run.outcome.max_angle_passed_s)) - 1
        wheel, axle = float(run.wheel_lv[k, 1]), float(run.axle_lv[k])
        levers = model.path.evaluate(np.atleast_1d(run.lateral_displacement_m[k]))
        eta, matched = quasisteady.limit_at_roll_moment_of(
            model, levers.contact_lateral_m[0], run.vertical_force_n[k]
        )
        plain = quasisteady.derailment_limit(model, 0.0)
        print(f"{name} rigid ramp {rate:g} N/s: {run.outcome.outcome}; past the max-angle "
              f"point at {run.outcome.max_angle_passed_s:.3f} s (applied force / F_z0 "
              f"{rate * run.outcome.max_angle_passed_s / params.axle_load_n:.3f}), wheel L/V "
              f"{wheel:.3f}, axle L/V {axle:.3f}")  # fmt: skip
        for label, limit in (("eta = 0", plain), (f"run's eta = {eta:.3f}", matched)):
            q_wheel, q_axle = float(limit.wheel_lv_limit[0]), float(limit.axle_lv_limit[0])
            print(f"  quasisteady at {label}: wheel {q_wheel:.3f} "
                  f"({100 * (wheel / q_wheel - 1):+.1f} %), axle {q_axle:.3f} "
                  f"({100 * (axle / q_axle - 1):+.1f} %)")  # fmt: skip


def yaw_ramp() -> None:
    """Report 3.3.3: the limit against yaw, by a slow ramp with the yaw locked (full scale)."""
    params = load_parameters("full_scale")
    model = quasisteady.model_from_parameters(params, "rigid")
    rate = 1.0e5
    for angle in (0.0, 0.01, 0.025, 0.05):
        limit = float(quasisteady.derailment_limit(model, angle).wheel_lv_limit[0])
        run = simulate(Scenario(force=ramp(-rate, target="wheelset"), duration_s=2.5,
                                process="B", angle_of_attack_rad=angle, initial_lateral_m=0.0,
                                sample_rate_hz=1000.0, contact_model="rigid"), params)  # fmt: skip
        peak = run.wheel_lv[run.time_s < run.outcome.derailment_s, 1].max()
        print(
            f"rigid, angle of attack {1e3 * angle:4.0f} mrad: {run.outcome.outcome}, derailed at "
            f"{run.outcome.derailment_s:.3f} s; peak wheel L/V {peak:.3f} vs quasisteady "
            f"{limit:.3f} ({100 * (peak / limit - 1):+.1f} %)"
        )


def _alarm_matrix():
    """(label, RunRequest) of validate_alarm.py's 540-run rig matrix (wheelclimb_diag.study)."""
    from wheelclimb_diag.study.matrix import GRIDS, TRUTH_CLASS, all_runs

    return list(all_runs(GRIDS["default"])), TRUTH_CLASS


def _matrix_runs(params, requests, **numerics):
    """The matrix's runs on the elastic contact model (the blocks of its section)."""
    numerics = {"contact_model": "elastic", **numerics}
    scenarios = [dataclasses.replace(scenario_for(r, params), **numerics) for _, r in requests]
    return simulate_ensemble(scenarios, params)


#: A run still rattling at its end: a wheel lost contact within this last part of the run.
RATTLE_WINDOW_S = 0.25
#: How many of the largest peak |y| moves the converged block lists per numerics change (the
#: half-step ones, with the runs that change class there, run again at quarter steps).
LARGEST_MOVES = 5


def _rattling_at_end(run) -> bool:
    end = run.scenario.duration_s - RATTLE_WINDOW_S
    return any(t > end for _, t in run.outcome.contact_loss_s)


def _peak_y_m(runs) -> np.ndarray:
    return np.array([np.abs(r.lateral_displacement_m).max() for r in runs])


def _moves(moved: np.ndarray) -> str:
    return (f"at most {100 * moved.max():.3f} % (median {100 * np.median(moved):.4f} %), "
            f"{np.count_nonzero(moved > 0.005)} over 0.5 %")  # fmt: skip


def _print_moves(labels, base, runs, classes, other, stop_m) -> tuple[list[int], np.ndarray]:
    """Class changes and peak |y| moves of ``runs`` against ``base``: the runs stopped at the
    rig's stop in both apart (their peak |y| is the last sample before the stop; the derailment
    time is what moves), then the others' largest moves. Returns (changed, largest) indices."""
    changed = [i for i, (a, b) in enumerate(zip(classes, other, strict=True)) if a != b]
    peak, other_peak = _peak_y_m(base), _peak_y_m(runs)
    moved = np.abs(other_peak / peak - 1)
    print(f"{len(changed)} of {len(base)} runs change class "
          f"({100 * len(changed) / len(base):.2f} %); peak |y| moves {_moves(moved)}")  # fmt: skip
    stopped = np.array([a == b == "complete" for a, b in zip(classes, other, strict=True)])
    late = [abs(r.outcome.derailment_s - b.outcome.derailment_s)
            for r, b, s in zip(runs, base, stopped, strict=True) if s] or [np.nan]  # fmt: skip
    print(f"    {stopped.sum()} runs complete in both (stopped at the {1e3 * stop_m:g} mm stop or "
          f"the flange tip; peak |y| their last sample): {_moves(moved[stopped])}; their "
          f"derailment time moves at most {1e3 * max(late):.2f} ms (median "
          f"{1e3 * np.median(late):.2f} ms)")  # fmt: skip
    free = np.flatnonzero(~stopped)
    print(f"    the other {free.size}: {_moves(moved[free])}; the largest:")
    largest = free[np.argsort(-moved[free], kind="stable")[:LARGEST_MOVES]]
    for i in largest:
        print(f"      {labels[i]}: {classes[i]} -> {other[i]}, peak |y| {1e3 * peak[i]:.4f} -> "
              f"{1e3 * other_peak[i]:.4f} mm ({100 * moved[i]:.3f} %)")  # fmt: skip
    return changed, largest


def converged_truth() -> None:
    """Issue 11: outcome classes and peak lateral displacement |y| of the 540-run matrix with the
    elastic contact at the default tables and tolerance, with the tables' steps halved and with
    rtol / 10 (:func:`_print_moves`); then the half-step largest moves and class changes at
    quarter steps, with each step's move (um). Each run there shows its class, when its flange
    contact first passed the maximum-angle point (s) and whether a wheel still lost contact in
    the run's last RATTLE_WINDOW_S (R: it rattles in flange contact to the end)."""
    params = load_parameters("scale_rig")
    requests, truth_class = _alarm_matrix()
    labels = [label for label, _ in requests]

    def classes_of(runs):
        return [truth_class.get(r.outcome.outcome, r.outcome.outcome) for r in runs]

    def tag(run):
        passed = run.outcome.max_angle_passed_s
        when = "-" if np.isnan(passed) else f"{passed:.3f}"
        return f"{classes_of([run])[0]} ({when}{' R' if _rattling_at_end(run) else ''})"

    base = _matrix_runs(params, requests)
    classes = classes_of(base)
    counts = dict(sorted(Counter(classes).items()))
    rattling = sum(_rattling_at_end(r) for r in base)
    print(f"540-run rig matrix, elastic contact, default tables and rtol: {counts}; "
          f"{rattling} runs still rattling in their last {RATTLE_WINDOW_S} s")  # fmt: skip
    stop_m = params.stop_lateral_displacement_m
    halved = _matrix_runs(params, requests, contact_step_scale=0.5)
    half_classes = classes_of(halved)
    print("  contact tables' steps halved: ", end="")
    changed, largest = _print_moves(labels, base, halved, classes, half_classes, stop_m)
    tight = _matrix_runs(params, requests, rtol=1e-7)
    print("  rtol tightened tenfold (1e-7): ", end="")
    _print_moves(labels, base, tight, classes, classes_of(tight), stop_m)
    subset = sorted({*largest, *changed})
    quarter = _matrix_runs(params, [requests[i] for i in subset], contact_step_scale=0.25)
    print(
        "  at quarter steps, the half-step largest moves and class changes: class (max-angle "
        "pass s) at x1 / x0.5 / x0.25; peak |y| at x1 / x0.5 / x0.25 and rtol 1e-7 (mm); "
        "|y_1 - y_0.5| then |y_0.5 - y_0.25| (um; the latter in %)"
    )
    for i, run in zip(subset, quarter, strict=True):
        y = _peak_y_m([base[i], halved[i], run, tight[i]])
        print(f"    {labels[i]}: {tag(base[i])} / {tag(halved[i])} / {tag(run)}; "
              f"{' / '.join(f'{1e3 * v:.4f}' for v in y[:3])}, {1e3 * y[3]:.4f}; "
              f"{1e6 * abs(y[0] - y[1]):.1f} then {1e6 * abs(y[1] - y[2]):.1f} "
              f"({100 * abs(y[2] / y[1] - 1):.3f} %)")  # fmt: skip
    quarter_classes = dict(zip(subset, classes_of(quarter), strict=True))
    agree = sum(quarter_classes[i] == half_classes[i] for i in changed)
    print(
        f"    {agree} of the {len(changed)} class changes keep the half-step class at quarter steps"
    )


#: Table 4.2: the report's 112 events per outcome at +3 / 0 / -3 deg (rows outcomes, columns yaw).
TABLE_4_2 = {"nonderailment": (10, 19, 1), "marginal": (9, 13, 17), "complete": (8, 21, 14)}
TABLE_4_2_YAWS_DEG = (3, 0, -3)


def outcome_definitions(workers: int = 0) -> None:
    """Issue 18, deliverable 5: the 540-run matrix on every family member (on ``workers``
    processes), each run classed under every definition of a marginal derailment
    (dynamics/outcome_definitions.py), per yaw beside Table 4.2's counts."""
    from wheelclimb_sim.dynamics.outcome_definitions import DEFINITIONS
    from wheelclimb_sim.dynamics.simulate import _model, geometry_step_m
    from wheelclimb_sim.identification.ensemble import family_runs, flange_radii_m

    requests, truth_class = _alarm_matrix()
    params = load_parameters("scale_rig")
    step_m = geometry_step_m(scenario_for(requests[0][1], params), params)
    geometry = _model(params, step_m).geometry
    r_touch, r_tip = flange_radii_m(geometry, 1)
    r_stop = float(geometry.evaluate(-params.stop_lateral_displacement_m).rolling_radius_m[1])
    print(f"scale_rig's right wheel: flange touch at |y| "
          f"{1e3 * -geometry.flange_contact_y_m[1]:.3f} mm, from the tread (radius "
          f"{1e3 * geometry.evaluate(0.0).rolling_radius_m[1]:.2f} mm centred) to "
          f"the flange's {1e3 * r_touch:.2f} mm, tip at |y| "
          f"{1e3 * -geometry.flange_tip_y_m[1]:.2f} mm (radius {1e3 * r_tip:.2f} mm): flange "
          f"height above the touch {1e3 * (r_tip - r_touch):.2f} mm; the rig's stop "
          f"{1e3 * params.stop_lateral_displacement_m:g} mm is "
          f"{(r_stop - r_touch) / (r_tip - r_touch):.2f} of it")  # fmt: skip
    yaws = [round(math.degrees(r.yaw_angle_of_attack_rad)) for _, r in requests]
    family, wall = family_runs([r for _, r in requests], workers=workers)
    simulated = sum(run.simulated_s for runs in family.values() for run in runs)
    print(f"{len(family)} members x {len(requests)} runs on {workers} worker processes (0: this "
          f"process, {numba.get_num_threads()} numba threads): wall "
          f"{wall:.1f} s, {simulated / wall:.1f} run-s per wall s")  # fmt: skip
    print("nonderailment / marginal / complete (+ undecided) per yaw +3 / 0 / -3 deg and all")
    report = [
        "/".join(str(TABLE_4_2[c][k]) for c in TABLE_4_2) for k in range(len(TABLE_4_2_YAWS_DEG))
    ]
    total = "/".join(str(sum(v)) for v in TABLE_4_2.values())
    print(f"  {'Table 4.2 (112 events)':34s} " + "  ".join(f"{c:>11s}" for c in report)
          + f"  {total:>11s}")  # fmt: skip
    for name, runs in family.items():
        fractions = np.array([run.climbed_fraction for run in runs])
        flange = np.array([run.classes[0] != "no_flange_contact" for run in runs])
        low, mid, high = np.percentile(fractions[flange], (25, 50, 75))
        kept = np.array([run.classes[0] in ("nonderailment", "marginal") for run in runs])
        today = np.array([run.classes[0] == "marginal" for run in runs])
        print(f"  {name}: climbed fraction of the flange height in flange contact: median "
              f"{mid:.2f}, quartiles {low:.2f}-{high:.2f}; tread lifted in "
              f"{sum(run.tread_lifted for run in runs)} runs; largest climb not derailing "
              f"{fractions[kept].max(initial=0.0):.2f}; today's marginal runs climbing >= 1/3: "
              f"{np.count_nonzero(fractions[today] >= 1 / 3)} of {today.sum()}")  # fmt: skip
        for d, definition in enumerate(DEFINITIONS):
            cells = []
            for yaw in (*TABLE_4_2_YAWS_DEG, None):
                tally = Counter(
                    truth_class.get(run.classes[d], run.classes[d])
                    for run, y in zip(runs, yaws, strict=True)
                    if yaw is None or y == yaw
                )
                cell = "/".join(str(tally[c]) for c in TABLE_4_2)
                cells.append(cell + (f"+{tally['undecided']}" if tally["undecided"] else ""))
            print(f"    {definition:32s} " + "  ".join(f"{c:>11s}" for c in cells))


def velocity_peaks(speed_mps: np.ndarray, end_at_return: bool) -> int | None:
    """Peaks of the lateral velocity toward the climbing rail (docs/validation.md, "The double
    peak"): local maxima above 25 % of the run's largest speed, two counted apart only when the
    speed between them falls below half the lower one. ``end_at_return``: by the report's words
    (4.6, "in a nonderailment the velocity returns to zero ... with only a single peak"), the
    count ends at the first return to zero (below 5 % of the largest speed) after the first
    peak; None when it never returns. 0: no local maximum (the speed still rising at the end)."""
    top = speed_mps.max()
    if top <= 0.0:
        return 0
    speed = speed_mps
    if end_at_return:
        start = int(np.argmax(speed_mps > 0.25 * top))
        back = np.flatnonzero(speed_mps[start:] < 0.05 * top)
        if back.size == 0:
            return None
        speed = speed_mps[: start + back[0] + 1]
    candidates = [k for k in peaks(speed) if speed[k] >= 0.25 * top]
    count, last = 0, None
    for k in candidates:
        if last is None:
            count, last = 1, k
        elif speed[last : k + 1].min() < 0.5 * min(speed[last], speed[k]):
            count, last = count + 1, k
        elif speed[k] > speed[last]:
            last = k
    return count


def _measured_velocity(run, params) -> np.ndarray:
    """The true lateral velocity through the rig's 100 Hz Bessel chain (report 3.4.2)."""
    chain = chain_from_parameters(params, 1, **PHASE_TWO)
    rows = chain.push(run.time_s, run.state[:, 1:2])[1]
    return rows[:, 0]


def double_peak(contact_model: str = "elastic") -> None:
    """Report 4.6: peaks of the lateral velocity toward the climbing rail per truth class on
    the 540-run matrix's forced runs, true and through the 100 Hz chain."""
    params = load_parameters("scale_rig")
    requests, _ = _alarm_matrix()
    runs = _matrix_runs(params, requests, contact_model=contact_model)
    tally: dict[tuple[str, str, bool], list[int | None]] = {}
    for run in runs:
        outcome = run.outcome.outcome
        if outcome not in ("nonderailment", "marginal", "complete"):
            continue
        sign = -1.0 if (run.outcome.climbing_side or "right") == "right" else 1.0
        views = (("true", run.state[:, 1]), ("100 Hz", _measured_velocity(run, params)))
        for view, speed in views:
            for rule in (False, True):
                counts = tally.setdefault((outcome, view, rule), [])
                counts.append(velocity_peaks(sign * speed, end_at_return=rule))
    print(f"{contact_model} contact; peaks of the lateral velocity toward the climbing rail")
    for (outcome, view, rule), counts in sorted(tally.items()):
        n = len(counts)
        label = f"{outcome} ({view}, {'to the return' if rule else 'whole run'})"
        share = {k: sum(c == k for c in counts) / n for k in (0, 1, 2, None)}
        more = sum(c is not None and c > 2 for c in counts) / n
        print(
            f"  {label:>42}: {n} runs; none {share[0]:.0%}, one peak {share[1]:.0%}, two "
            f"{share[2]:.0%}, more {more:.0%}, no return {share[None]:.0%}"
        )


def sensitivity() -> None:
    """The chosen track and contact parameters (parameters.md) varied one at a time on the rig's
    60 N / 0.1 s flange impact at 0 deg: outcome, peak lateral wheel force and its pulse width
    (truth), and the peak lateral displacement."""
    base = load_parameters("scale_rig")
    k_y, m_y, k_z, m_z = (
        base.rail_lateral_stiffness_npm,
        base.rail_lateral_modal_mass_kg,
        base.rail_vertical_stiffness_npm,
        base.rail_vertical_modal_mass_kg,
    )

    def damping(zeta: float, mass_scale: float = 1.0) -> dict[str, float]:
        return {
            "rail_lateral_damping_nspm": 2.0 * zeta * math.sqrt(k_y * m_y * mass_scale),
            "rail_vertical_damping_nspm": 2.0 * zeta * math.sqrt(k_z * m_z * mass_scale),
        }

    variants = [("chosen (0.5 kg, 10 %, e 0.8, stop 1e6)", {})]
    for scale in (0.25, 4.0):
        variants.append((f"rail modal masses x{scale:g}", {
            "rail_lateral_modal_mass_kg": m_y * scale, "rail_vertical_modal_mass_kg": m_z * scale,
            **damping(0.1, scale)}))  # fmt: skip
    for zeta in (0.03, 0.3):
        variants.append((f"rail damping {100 * zeta:g} % of critical", damping(zeta)))
    for e in (0.5, 0.95):
        variants.append((f"restitution {e:g}", {"contact_restitution": e}))
    variants.append(("stop stiffness 1e5", {"hold_stop_stiffness_npm": 1e5}))
    test = process_b_test(base, 60.0, 0.1)
    scenario = Scenario(force=test.force, duration_s=1.0, process="B", sample_rate_hz=4000.0,
                        contact_model="elastic")  # fmt: skip
    for label, changes in variants:
        run = simulate(scenario, dataclasses.replace(base, **changes))
        lateral = run.lateral_force_n[:, 1]
        print(
            f"{label:40s} {run.outcome.outcome:13s} peak L {lateral.max():6.1f} N, L pulse "
            f"{1e3 * pulse_duration_s(run.time_s, lateral, 0.5):5.1f} ms, max |y| "
            f"{1e3 * np.abs(run.lateral_displacement_m).max():.3f} mm"
        )


def process_c() -> None:
    """Report 4.4: yaw free on the soft yaw spring, 3 s, both contact models. A 30 N pulse held
    0.1 s at 3-11 m/s: outcome, the yaw's and the lateral displacement's amplitude over the last
    second (a limit cycle keeps them). No force, a 0.5 mm misalignment bump over 1 m at 3-12
    m/s, 5 s: the amplitudes 1-2 s and 4-5 s after the start (decay below the linear critical
    speed, the report's ~6 m/s; a limit cycle above it)."""
    params = load_parameters("scale_rig")
    test = process_b_test(params, 30.0, 0.1)
    for contact in ("elastic", "rigid"):
        for speed in (3.0, 5.0, 7.0, 9.0, 11.0):
            run = simulate(Scenario(force=test.force, duration_s=3.0, process="C",
                                    forward_speed_mps=speed, sample_rate_hz=1000.0,
                                    contact_model=contact), params)  # fmt: skip
            last = _amplitudes(run, run.final_time_s - 1.0)
            print(f"{contact:7s} {speed:4.1f} m/s, 30 N pulse: {run.outcome.outcome:13s} ended "
                  f"{run.final_time_s:.2f} s; last 1 s: {last}")  # fmt: skip
        for speed in (3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 10.0, 12.0):
            run = simulate(_bump_run(speed, contact), params)
            print(f"{contact:7s} {speed:4.1f} m/s, no force, bump: {run.outcome.outcome:17s} "
                  f"ended {run.final_time_s:.2f} s; 1-2 s: {_amplitudes(run, 1.0, 2.0)}; 4-5 s: "
                  f"{_amplitudes(run, 4.0, 5.0)}")  # fmt: skip
    speeds = (3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 10.0)
    for stiffness in (100.0, 200.0, 400.0):  # the chosen 50 N m/rad has no source (parameters.md)
        stiff = dataclasses.replace(params, primary_yaw_stiffness_nmprad=stiffness)
        runs = simulate_ensemble([_bump_run(speed, "elastic") for speed in speeds], stiff)
        pairs = zip(speeds, runs, strict=True)
        cells = [f"{speed:g} m/s {_amplitudes(run, 4.0, 5.0)}" for speed, run in pairs]
        print(f"elastic, K_psi {stiffness:g} N m/rad, no force, bump, 4-5 s: " + "; ".join(cells))


def _bump_run(speed_mps: float, contact: str) -> Scenario:
    """Process C, no force, a 0.5 mm misalignment bump over 1 m, 5 s (the critical speed)."""
    return Scenario(force=step(0.0, target="wheelset"), duration_s=5.0, process="C",
                    forward_speed_mps=speed_mps, sample_rate_hz=500.0, contact_model=contact,
                    track=misalignment_bump(0.5e-3, 1.0))  # fmt: skip


def _amplitudes(run, start_s: float, end_s: float = math.inf) -> str:
    """Peak-to-peak yaw and lateral displacement between two times ("-" past the run's end)."""
    inside = (run.time_s >= start_s) & (run.time_s <= end_s)
    if start_s >= run.final_time_s or not inside.any():
        return "-"
    return (f"yaw p-p {1e3 * np.ptp(run.yaw_rad[inside]):.2f} mrad, y p-p "
            f"{1e3 * np.ptp(run.lateral_displacement_m[inside]):.3f} mm")  # fmt: skip


if __name__ == "__main__":
    which = sys.argv[1] if len(sys.argv) > 1 else "all"
    rig_params = sys.argv[2] if len(sys.argv) > 2 else "scale_rig"
    jobs = (
        ("full", full_scale), ("rig", lambda: rig(rig_params)),
        ("map", lambda: outcome_map(rig_params)), ("ramp", slow_ramp), ("yaw", yaw_ramp),
        ("converged", converged_truth), ("peaks", double_peak), ("sensitivity", sensitivity),
        ("processc", process_c),
        ("outcomes", lambda: outcome_definitions(int(sys.argv[2]) if len(sys.argv) > 2 else 0)),
    )  # fmt: skip
    for key, job in jobs:
        if which in (key, "all"):
            job()
