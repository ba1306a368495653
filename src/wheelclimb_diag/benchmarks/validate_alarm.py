"""Validation of the lateral-velocity alarm on the simulated rig (issue 5 "Must show").

Run: ``.venv/bin/python src/wheelclimb_diag/benchmarks/validate_alarm.py [--quick]`` (with
``src/wheelclimb_sim`` and ``src/wheelclimb_diag`` on PYTHONPATH, or after ``. ./env.sh``).

Every run is a Process B test of the one-fifth scale rig (``load_parameters("scale_rig")``,
report 3.4.2): the simulator's dynamic model (``wheelclimb_sim.rig.runs.run``) and the rig's
measurement chain (3-pole 100 Hz Bessel, 400 Hz, the parameter set's accelerometer noise),
across angles of attack -3, 0, +3 deg, force amplitudes, pulse durations and forward speeds,
plus runs with track irregularity only (a lateral misalignment bump, no applied force): the
matrix of the criteria study (``wheelclimb_diag.study.matrix``, 540 runs; ``--quick`` 30). The rig
holds the wheelset against stops until the actuator fires, so each record is preceded by
``--rest-s`` of samples at rest (noise only, ``wheelclimb_diag.study.runs.with_rest``). The
detector runs with its defaults (``wheelclimb_diag.detection.detect``): a known bias of 0
(``scale_rig``'s accelerometer bias is 0), not one learnt from the lead-in; the lead-in covers its
warm-up (the sample rate from the first samples), so the velocity estimate is running when the
actuator fires. All runs go through one detector as one stream, as through the diagnostics node:
each run (with its lead-in) starts ``RUN_GAP_S`` after the previous one ended, the gap restarts
the detector, and a run's alarms are the transitions stamped from its first to its last sample
(runs by stamps, issue 13).

Printed: the confusion matrix (truth from the physics, ``wheelclimb_sim.dynamics.outcomes``:
nonderailment including no flange contact / marginal / complete; "undecided" runs are counted
apart) against the alarm's classification (``detection.classify``), the MARGINAL or DERAILING
alarms raised on nonderailment and irregularity-only runs, and for complete derailments the
warning time from the first CLIMBING or DERAILING alarm to the wheel reaching its flange tip.

The truth is then checked for convergence in the contact geometry table's step: every run is
simulated again (truth only) at each of ``--truth-step-factors`` times the pair's default step
(default half and twice it; the rigid geometry table's step, 0.05 and 0.2 mm on the rig, or the
elastic branch tables' step scale), and the matrix is printed again over
the runs whose truth is the same at every step.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import time

import numpy as np
from wheelclimb_diag.detection import Transition, classify, detect
from wheelclimb_diag.peak_counter import AlarmState, PeakCounter
from wheelclimb_diag.study.matrix import CLASSES, GRIDS, TRUTH_CLASS, all_runs
from wheelclimb_diag.study.runs import with_rest

WARNING_AIM_S = 0.05
RUN_GAP_S = 0.5  # the rig node's default run_gap_s


def scenarios(quick: bool):
    """(label, RunRequest) of the study's matrix (:mod:`wheelclimb_diag.study.matrix`)."""
    return all_runs(GRIDS["quick" if quick else "default"])


def ideal_classification(t_s: np.ndarray, velocity_mps: np.ndarray) -> str:
    """The peak counter on the simulator's true lateral velocity (no sensor, no filter)."""
    counter = PeakCounter()
    transitions = [Transition(float(t_s[0]), AlarmState.NORMAL, "")]
    for t, v in zip(t_s.tolist(), velocity_mps.tolist(), strict=True):
        if counter.update(t, v) != transitions[-1].state:
            transitions.append(Transition(t, counter.state, counter.reason))
    return classify(transitions)


def print_matrix(title: str, matrix: dict[str, dict[str, int]]) -> None:
    total = sum(sum(row.values()) for row in matrix.values())
    correct = sum(matrix[c][c] for c in CLASSES)
    print(f"{title} (rows: simulation truth, columns: alarm classification)")
    print(f"  {'':<15}" + "".join(f"{c:>15}" for c in CLASSES))
    for truth in CLASSES:
        print(f"  {truth:<15}" + "".join(f"{matrix[truth][c]:>15}" for c in CLASSES))
    print(
        f"  correct: {correct} of {total} = {100.0 * correct / max(total, 1):.1f} % (aim >= 95 %)"
    )


def first_warning_s(transitions: list[Transition]) -> float:
    """Stamp of the first CLIMBING or DERAILING alarm, NaN without one."""
    for transition in transitions:
        if transition.state in (AlarmState.CLIMBING, AlarmState.DERAILING):
            return transition.t_s
    return math.nan


def main() -> None:
    from wheelclimb_sim.contact import CONTACT_MODELS, DEFAULT_CONTACT_MODEL
    from wheelclimb_sim.parameters import load_parameters
    from wheelclimb_sim.rig.runs import run

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="a small grid (a smoke test)")
    parser.add_argument("--rest-s", type=float, default=0.25, help="rest before the trigger [s]")
    parser.add_argument("--seed", type=int, default=5, help="noise seed of the first run")
    parser.add_argument("--list-wrong", type=int, default=15, help="misclassified runs to list")
    parser.add_argument(
        "--params", default="scale_rig", help="parameter set: built-in name or YAML path"
    )
    parser.add_argument(
        "--truth-step-factors", type=float, nargs="*", default=[0.5, 2.0],
        help="geometry table steps, as factors of the default, the truth is checked at "
        "(none: skip the check)",
    )  # fmt: skip
    parser.add_argument(
        "--contact-model", choices=CONTACT_MODELS, default=DEFAULT_CONTACT_MODEL,
        help="the simulator's contact model, the truth's (default %(default)s)",
    )  # fmt: skip
    args = parser.parse_args()
    params = load_parameters(args.params)
    model = args.contact_model
    truth_changes = step_changes(args.quick, params, model, args.truth_step_factors)
    matrix = {truth: dict.fromkeys(CLASSES, 0) for truth in CLASSES}
    ideal = {truth: dict.fromkeys(CLASSES, 0) for truth in CLASSES}
    undecided = 0
    false_alarms: list[str] = []
    irregular = {"runs": 0, "flange_contact": 0, "false_alarms": 0}
    warnings_s: list[float] = []
    missed_warnings: list[str] = []
    wrong: list[str] = []
    verdicts: list[tuple[int, str, str]] = []  # (scenario index, truth, alarm), decided runs
    start = time.perf_counter()
    runs, stream_t_s, stream_accel = [], [], []
    clock_s = 0.0  # the stream's clock runs on from run to run, as the rig node's
    for index, (label, request) in enumerate(scenarios(args.quick)):
        seed = args.seed + index
        rig_run = run(request, params, noise=True, seed=seed, numerics={"contact_model": model})
        t_s, accel = with_rest(
            rig_run.rows, args.rest_s, params.sample_rate_hz,
            params.accelerometer_noise_std_mps2, seed,
        )  # fmt: skip
        offset_s = clock_s - t_s[0]  # stream stamp minus the run's own time
        t_s = t_s + offset_s
        stream_t_s.append(t_s)
        stream_accel.append(accel)
        runs.append((label, request, rig_run, offset_s, (t_s[0], t_s[-1])))
        clock_s = t_s[-1] + RUN_GAP_S
    stream = detect(np.concatenate(stream_t_s), np.concatenate(stream_accel))
    for index, (label, request, rig_run, offset_s, (first_s, last_s)) in enumerate(runs):
        outcome = rig_run.result.outcome
        transitions = [tr for tr in stream.transitions if first_s <= tr.t_s <= last_s]
        states = {tr.state for tr in transitions}
        raised = sorted(s.name for s in states & {AlarmState.MARGINAL, AlarmState.DERAILING})
        if request.force_amplitude_n == 0.0:
            irregular["runs"] += 1
            irregular["flange_contact"] += outcome.outcome != "no_flange_contact"
            if raised and outcome.outcome in ("no_flange_contact", "nonderailment"):
                irregular["false_alarms"] += 1
                false_alarms.append(f"{label}: {', '.join(raised)} ({outcome.outcome})")
        if outcome.outcome == "undecided":
            undecided += 1
            continue
        truth = TRUTH_CLASS[outcome.outcome]
        verdict = classify(transitions)
        matrix[truth][verdict] += 1
        verdicts.append((index, truth, verdict))
        rows = rig_run.rows
        ideal[truth][ideal_classification(rows["t_s"], rows["true_lateral_velocity_mps"])] += 1
        if truth != verdict:
            wrong.append(f"{label}: truth {outcome.outcome}, alarm {verdict}")
        if truth == "nonderailment" and raised and request.force_amplitude_n != 0.0:
            false_alarms.append(f"{label}: {', '.join(raised)} on a nonderailment")
        if truth == "complete":
            warned_s = first_warning_s(transitions) - offset_s  # in the run's own time
            lead_s = outcome.derailment_s - warned_s
            if math.isfinite(lead_s) and lead_s > 0.0:
                warnings_s.append(lead_s)
            else:
                missed_warnings.append(label)
    elapsed_s = time.perf_counter() - start
    total = sum(sum(row.values()) for row in matrix.values())
    print(
        f"{params.name}, {model} contact, {total + undecided} runs in {elapsed_s:.0f} s "
        f"({undecided} undecided)"
    )
    print_matrix("alarm through the measurement chain", matrix)
    print_matrix("the same peak counter on the true lateral velocity", ideal)
    print(
        f"irregularity-only runs: {irregular['runs']} ({irregular['flange_contact']} reached the "
        f"flange), MARGINAL or DERAILING on a nonderailment: {irregular['false_alarms']}"
    )
    print(f"MARGINAL or DERAILING on nonderailment runs (all): {len(false_alarms)} (aim 0)")
    for line in false_alarms[: args.list_wrong]:
        print(f"    {line}")
    if warnings_s:
        lead = np.array(warnings_s) * 1e3
        print(
            f"complete derailments: warning before the flange tip in {lead.size} of "
            f"{lead.size + len(missed_warnings)}: min {lead.min():.0f} ms, median "
            f"{np.median(lead):.0f} ms, max {lead.max():.0f} ms; >= 50 ms in "
            f"{np.count_nonzero(lead >= WARNING_AIM_S * 1e3)}"
        )
    print(f"complete derailments without a warning before the flange tip: {len(missed_warnings)}")
    print(f"misclassified runs (first {args.list_wrong} of {len(wrong)}):")
    for line in wrong[: args.list_wrong]:
        print(f"    {line}")
    if truth_changes:
        print_step_convergence(args.quick, params, model, verdicts, truth_changes)


def step_changes(quick: bool, params, model: str, factors: list[float]) -> list[dict]:
    """Scenario fields that put the contact tables at ``factors`` x their default steps
    (``contact_step_scale``, which scales either model's tables), each checked by Scenario
    before the study (ValueError)."""
    from wheelclimb_sim.rig.runs import scenario_for

    _, request = next(iter(scenarios(quick)))
    scenario = dataclasses.replace(scenario_for(request, params), contact_model=model)
    changes = [{"contact_step_scale": factor} for factor in factors]
    for change in changes:
        dataclasses.replace(scenario, **change)
    return changes


def step_truths(quick: bool, params, model: str, change: dict) -> list[str]:
    """The truth class of every run of the study with the contact tables changed."""
    from wheelclimb_sim.dynamics.simulate import simulate
    from wheelclimb_sim.rig.runs import scenario_for

    truths = []
    for _, request in scenarios(quick):
        scenario = scenario_for(request, params)
        scenario = dataclasses.replace(scenario, contact_model=model, **change)
        outcome = simulate(scenario, params).outcome.outcome
        truths.append(TRUTH_CLASS.get(outcome, outcome))
    return truths


def print_step_convergence(quick: bool, params, model: str, verdicts, changes: list[dict]) -> None:
    """Truth counts at each table step, and the matrix over the runs whose truth holds at all."""
    names = [", ".join(f"{k} {v:g}" for k, v in change.items()) for change in changes]
    other = {
        name: step_truths(quick, params, model, c) for name, c in zip(names, changes, strict=True)
    }
    counts = [("default", [truth for _, truth, _ in verdicts])]
    counts += list(other.items())
    print("truth against the contact geometry table step (nonderailment / marginal / complete):")
    for name, truths in counts:
        print(f"  {name:>24}: " + " / ".join(str(truths.count(c)) for c in CLASSES))
    converged = {truth: dict.fromkeys(CLASSES, 0) for truth in CLASSES}
    changed = 0
    for index, truth, verdict in verdicts:
        if all(truths[index] == truth for truths in other.values()):
            converged[truth][verdict] += 1
        else:
            changed += 1
    print(f"runs whose truth changes with the step: {changed} of {len(verdicts)}")
    print_matrix("alarm on the runs whose truth holds at every step", converged)


if __name__ == "__main__":
    main()
