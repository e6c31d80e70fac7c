"""Tuning on seeds >= 1000 only: candidate filter settings on the random-truth protocol (never the benchmark's seeds).

    ./multiscope diagnose tune [--sets 4] [--seeds 2] [--tools wrench,hex_key] [NAME ...]

Prints one row per candidate and tool, appends the result, stamped with commit and machine, to
``benchmarks/results/tuning.jsonl`` and rewrites BENCHMARKS.md (its tuning section lists every run). The
candidates below are every setting that was tried; the note of the change that adopts one names the run.
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

from multiscope_estimator.bench.provenance import append_stamped
from multiscope_estimator.core.filter.config import MultiScopeConfig
from multiscope_evaluation.tuning import run_tuning, tuning_table

BASE = MultiScopeConfig()
CANDIDATES = {
    "default": BASE,
    # the SCOPE reference's scale: distances in metres with contact_scaler 20, pen_scaler 0.005 (SCOPE_REFERENCE.md)
    "reference_scale": dataclasses.replace(
        BASE, losses=dataclasses.replace(BASE.losses, eta_c=20.0, eta_m=20.0, eta_p=0.005)
    ),
    # memory loss at a tenth of its weight: the truth loses to wrong estimates mostly on L_M (diagnosis)
    "memory_light": dataclasses.replace(BASE, losses=dataclasses.replace(BASE.losses, eta_m=200.0)),
    "more_opps_20": dataclasses.replace(BASE, n_opp=20),
    "reference_scale_summed": dataclasses.replace(
        BASE, memory_summed=True, losses=dataclasses.replace(BASE.losses, eta_c=20.0, eta_m=20.0, eta_p=0.005)
    ),
    "reference_scale_20": dataclasses.replace(
        BASE, n_opp=20, losses=dataclasses.replace(BASE.losses, eta_c=20.0, eta_m=20.0, eta_p=0.005)
    ),
    # epsilon_Gamma in noise units: with sigma_F about 0.02 N, eta_gamma 0.04 keeps a force error's weight as before
    "mahalanobis_0.04": dataclasses.replace(
        BASE, wrench_loss_mahalanobis=True, losses=dataclasses.replace(BASE.losses, eta_gamma=0.04)
    ),
    "mahalanobis_0.2": dataclasses.replace(
        BASE, wrench_loss_mahalanobis=True, losses=dataclasses.replace(BASE.losses, eta_gamma=0.2)
    ),
    # more search where the Mahalanobis score turned ambiguities into search failures
    "opps_30": dataclasses.replace(BASE, n_opp=30),
    "mahalanobis_0.2_opps_30": dataclasses.replace(
        BASE, n_opp=30, wrench_loss_mahalanobis=True, losses=dataclasses.replace(BASE.losses, eta_gamma=0.2)
    ),
    "reference_scale_20_summed": dataclasses.replace(
        BASE,
        n_opp=20,
        memory_summed=True,
        losses=dataclasses.replace(BASE.losses, eta_c=20.0, eta_m=20.0, eta_p=0.005),
    ),
    # with the turned tool (issue 13's observable pokes) at the 30-OPP reference-scale defaults
    "memory_summed": dataclasses.replace(BASE, memory_summed=True),
    "mahalanobis_0.1": dataclasses.replace(
        BASE, wrench_loss_mahalanobis=True, losses=dataclasses.replace(BASE.losses, eta_gamma=0.1)
    ),
    # the pair selection's temperature (diversity kept between steps), turned tool and re-planned sequences
    "temperature_2": dataclasses.replace(BASE, score_temperature=2.0),
    "temperature_0.5": dataclasses.replace(BASE, score_temperature=0.5),
    # the memory loss's weight (a poke that pulls a good estimate away: the earlier contacts held too weakly?)
    "memory_x3": dataclasses.replace(BASE, losses=dataclasses.replace(BASE.losses, eta_m=60.0)),
    "memory_x0.3": dataclasses.replace(BASE, losses=dataclasses.replace(BASE.losses, eta_m=6.0)),
    # the particle sets end 0.6-0.8 mm wide with errors 3-5 times that: a higher noise floor keeps them searching
    "noise_floor_0.5": dataclasses.replace(BASE, noise_min_scale=0.5),
    # the paper-protocol loss ablation at b11f769 (5 trials): L_P,L_C,L_F 0.16 cm, adding L_M 0.45, adding L_Gamma 0.34
    "no_memory": dataclasses.replace(BASE, losses=dataclasses.replace(BASE.losses, use_m=False)),
    "no_memory_no_gamma": dataclasses.replace(
        BASE, losses=dataclasses.replace(BASE.losses, use_m=False, use_gamma=False)
    ),
    # memory by re-scoring the earlier pokes (summed over all pokes the truth scored better than the estimate in
    # 6 of 6 wrench runs while L_M let the estimate win)
    "past_pokes": dataclasses.replace(BASE, past_pokes=True),
    # past_pokes turned ambiguities into search failures (the truth scores better, the set is 0.4-0.5 mm wide):
    # wider search
    "past_pokes_noise_floor_0.5": dataclasses.replace(BASE, past_pokes=True, noise_min_scale=0.5),
    "past_pokes_noise_x2": dataclasses.replace(
        BASE, past_pokes=True, noise_trans=2 * BASE.noise_trans, noise_rot=2 * BASE.noise_rot
    ),
    # (runs after bbcaae8: "default" is past_pokes with a noise floor of 0.5; earlier runs' "default" is L_M, 0.2)
    # memory dropout fires 0.6-1.4 times per 5-poke trial, and a dropped poke is not re-scored
    "past_pokes_noise_floor_0.5_no_dropout": dataclasses.replace(
        BASE, past_pokes=True, noise_min_scale=0.5, delta_c=1e9
    ),
    # the defaults before bbcaae8: the paper's L_M memory, noise floor 0.2
    "paper_memory": dataclasses.replace(BASE, past_pokes=False, noise_min_scale=0.2),
    # at the past_pokes defaults most failures are search failures (the truth scores better): more particles
    "opps_50": dataclasses.replace(BASE, n_opp=50),
    # opps_50 with the window bug (1-2 earlier pokes re-scored from the 4th poke on, e00c238) beat the fixed window
    # (4) on every tool: a shorter window
    "past_pokes_max_2": dataclasses.replace(BASE, past_pokes_max=2),
    "opps_50_past_pokes_max_2": dataclasses.replace(BASE, n_opp=50, past_pokes_max=2),
    # the default before 958b23e (after it, "default" re-scores the 2 most recent earlier pokes); its run against
    # "default" at b605193 was stopped for time, no record
    "past_pokes_max_4": dataclasses.replace(BASE, past_pokes_max=4),
    # search failures (the truth scores better, the set is 4x narrower than the error): every 5th OPP moves 4x wider
    "search_0.2": dataclasses.replace(BASE, search_fraction=0.2),
    # removed: "line", "line_past_pokes", "line_past_pokes_noise_floor_0.5" (the run at e9f2b26: CLPs on the wrench's
    # line of action instead of CPFGrasp, worse than the prior on every tool; the option was taken out again)
    # the earlier pokes' CLPs resampled and moved too (1: only re-weighted, so an earlier contact stays where it was
    # found under that poke's pose estimate while the diagnosis scores the truth with CLPs that follow it)
    "past_cpf_2": dataclasses.replace(BASE, past_cpf_steps=2),
    # more CPF steps per SCOPE step: is the pair score's noise (CLPs that have not settled) what lets a wrong pose
    # beat the truth during the search (the diagnosis scores both with the full schedule, best of 3)?
    "cpf_steps_8": dataclasses.replace(BASE, cpf_steps=8),
    # 16 of the 240 final estimates of the accuracy headline at 958b23e lie outside their object's prior box (a
    # probe 68-112 deg off, a tool at 53 deg) and they are among the worst: OPPs may not walk out of the prior
    "confine_to_prior": dataclasses.replace(BASE, confine_to_prior=True),
    # the n best of the n x n cross pairs hold 3-12 distinct tool poses (wrench, synthetic pokes): the tool search
    # descends from a few parents; a cap on the pairs per OPP keeps at least n / cap of each object
    "pairs_per_opp_2": dataclasses.replace(BASE, max_pairs_per_opp=2),
    "pairs_per_opp_4": dataclasses.replace(BASE, max_pairs_per_opp=4),
    # (runs after 499efee: "default" caps the pairs per OPP at 2; this is the default before)
    "uncapped": dataclasses.replace(BASE, max_pairs_per_opp=0),
    # search failures (the truth scores better) dominate: the first poke ranks more prior draws (cross pairs of them)
    "init_x4": dataclasses.replace(BASE, init_oversample=4),
    "init_x8": dataclasses.replace(BASE, init_oversample=8),
    # (74fd77f, sim seeds 1000-1009 x 2: neither adopted; against pairs_per_opp_2 at 92d85c6, the same default,
    # tool cm medians x4 0.31 / 0.11 / 0.29 / 0.21, x8 0.35 / 0.13 / 0.26 / 0.45 against 0.27 / 0.16 / 0.26 / 0.26)
    # fewer SCOPE steps per action (the update's cost is linear in them), and the time spent on more OPPs instead
    "steps_20": dataclasses.replace(BASE, n_scope_steps=20),
    "steps_20_opps_40": dataclasses.replace(BASE, n_scope_steps=20, n_opp=40),
    # late in an action 85-100 % of the selected pairs are the previous step's, kept with their (lucky) scores
    "fresh_selection": dataclasses.replace(BASE, keep_previous=False),
    # (62bdbff, sim seeds 1000-1009 x 2: 20 steps alone worse on three tools, 20 steps with 40 OPPs better on three
    # at about the same cost per update) fewer steps and more OPPs still
    "steps_15_opps_50": dataclasses.replace(BASE, n_scope_steps=15, n_opp=50),
    # the deterministic least-squares polish of the point estimate (core/polish/refine.py) off, and feeding the filter
    "no_refine": dataclasses.replace(BASE, refine=dataclasses.replace(BASE.refine, enabled=False)),
    "refine_inject": dataclasses.replace(BASE, refine=dataclasses.replace(BASE.refine, inject=True)),
    # where the polished cost says the data are not explained, polish again from wider tool starts
    "refine_retry_4": dataclasses.replace(BASE, refine=dataclasses.replace(BASE.refine, retry_starts=4)),
    "refine_retry_8": dataclasses.replace(BASE, refine=dataclasses.replace(BASE.refine, retry_starts=8)),
    # (runs after this line: "default" screens the wider starts by a short pass and polishes the best one in full)
    # every wider start polished in full, the default before (latency: up to 2-4 s per update on hard trials)
    "refine_retry_unscreened": dataclasses.replace(
        BASE, refine=dataclasses.replace(BASE.refine, retry_screen_evaluations=0)
    ),
    # (runs after this line: "default" keeps the polish to valid grasps and, where the wider starts leave the pokes
    # unexplained, polishes from 8 tool starts drawn from the whole prior) the same without the prior-wide starts
    "refine_no_global": dataclasses.replace(BASE, refine=dataclasses.replace(BASE.refine, global_starts=0)),
    # the polish without the prior-wide pair starts (and so without keeping the last accepted pair)
    "refine_no_pairs": dataclasses.replace(BASE, refine=dataclasses.replace(BASE.refine, global_pair_starts=0)),
    # the line tolerance widened by a 5 % contact wrench error (RefineConfig.sigma_line_rel)
    "refine_line_rel_0.05": dataclasses.replace(BASE, refine=dataclasses.replace(BASE.refine, sigma_line_rel=0.05)),
}


def main(argv: list[str] | None = None) -> int:
    """Run the named candidates (default: all) and print the table."""
    parser = argparse.ArgumentParser(prog="multiscope diagnose tune", description=__doc__.splitlines()[0])
    parser.add_argument("names", nargs="*", default=list(CANDIDATES), help=f"candidates ({', '.join(CANDIDATES)})")
    parser.add_argument("--sets", type=int, default=4, help="action sets per tool (sim seeds 1000..)")
    parser.add_argument("--first-set", type=int, default=0, help="the first action set is sim seed 1000 + this")
    parser.add_argument("--seeds", type=int, default=2, help="filter seeds per set (1000..)")
    parser.add_argument("--tools", default="wrench,hex_key,pawl,gear")
    parser.add_argument("--no-turn-tool", action="store_true", help="the planner never turns the tool (as before)")
    parser.add_argument("--flank-every", type=int, default=0, help="every n-th poke with the probe's flank (0: none)")
    args = parser.parse_args(argv)
    unknown = [n for n in args.names if n not in CANDIDATES]
    if unknown:
        parser.error(f"unknown candidates {unknown}")
    turn_tool = not args.no_turn_tool
    chosen = {n: CANDIDATES[n] for n in args.names}
    result = run_tuning(
        chosen, args.tools.split(","), args.sets, args.seeds, None, turn_tool, args.flank_every, args.first_set
    )
    print("\n".join(tuning_table(result)))
    planner = {"turn_tool": turn_tool, "flank_every": args.flank_every}
    fields = {"sets": args.sets, "seeds": args.seeds, **planner, "result": result}
    if args.first_set:
        fields["first_set"] = args.first_set  # sim seeds 1000 + first_set ... (absent: from 1000)
    out = Path("benchmarks/results/tuning.jsonl")
    doc = append_stamped(out, fields)
    print(f"appended {out} at {doc['commit']}")
    from multiscope_evaluation.tuning_doc import write_tuning_md  # noqa: PLC0415

    print(f"wrote {write_tuning_md(Path('docs/TUNING.md'), out.parent)} (its tuning runs)")
    return 0


if __name__ == "__main__":  # Dask spawns workers: the guard keeps them from running main()
    raise SystemExit(main())
