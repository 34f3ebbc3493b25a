"""The results file `bench/accuracy.py` writes: splits, then per part its results, paired
comparisons, skill by stratum and config, as Markdown tables."""


def _target(r: dict) -> str:
    context = r.get("context") or "none"
    return r["target"] + ("" if context == "none" else f" + {context}")


def _strata_row(r: dict) -> str:
    names = {0: "none", 1: "first", 2: "second"}
    if r["kind"] in ("model", "ensemble"):
        mean = ", seed mean" if r["kind"] == "ensemble" else ""
        name = f"lstm {r['context']}, {names[r['physics_order']]}{mean}"
    else:
        name = r["run_id"] if r["kind"] == "oracle" else r["architecture"]
    return (
        f"| {r['dimension']} | {r['stratum']} | {name} | {r['windows']:,} | {r['vessels']} | "
        f"{r['seeds']} | {r['ade_m']:,.0f} | {r['fde_m']:,.0f} |"
    )


def _row(r: dict) -> str:
    names = {0: "none", 1: "first", 2: "second"}
    model = r["kind"] != "baseline"  # a model or a seed ensemble (its seeds: 1, their mean)
    spread = f"{r['ade_lo']:,.0f}–{r['ade_hi']:,.0f}" if model and r["seeds"] > 1 else ""
    skill = "" if r["skill_pct"] is None else f"{r['skill_pct']:+.1f} %"
    lam = f"{r['lam']:g}" if model else ""
    return (
        f"| {r['kind']} | {r['architecture']} | {_target(r) if model else ''} | "
        f"{names[r['physics_order']] if model else ''} | {lam} | "
        f"{r['case']} | {r['windows']:,} | {r['seeds']} | {r['ade_m']:,.0f} | {spread} | "
        f"{r['fde_m']:,.0f} | {skill} |"
    )


def _comparison(c: dict) -> str:
    lam = {
        name + mean: f" (λ {c['treatment_lam']:g})"
        for name in ("first order", "second order")
        for mean in ("", ", seed mean")
    }
    power = " †" if c["low_power"] else ""
    return (
        f"| {c['case']} | {c['architecture']} | {_target(c)} | "
        f"{c['treatment']}{lam.get(c['treatment'], '')} | {c['control']} | "
        f"{c['mean_diff_m']:+,.1f} | [{c['ci_low_m']:+,.1f}, {c['ci_high_m']:+,.1f}]{power} | "
        f"{c['p_value']:.2g} | {c['p_holm']:.2g} | {c['vessels']} | "
        f"{c['vessels_improved_pct']:.0f} % | {c['seeds']} | {c['verdict']} |"
    )


def _strata(strata: list[dict]) -> list[str]:
    return [
        "Skill by stratum (`fct_strata`, Case 1 test windows): each selected model (mean over "
        "seeds), each baseline, and the per-window oracle of the baselines (the best of them "
        "for each window, chosen with hindsight: a ceiling for picking the right simple rule).",
        "",
        "| dimension | stratum | run | windows | vessels | seeds | ADE | FDE |",
        "|---|---|---|---:|---:|---:|---:|---:|",
        *(_strata_row(r) for r in strata),
        "",
    ]


def _strata_comparisons(rows: list[dict]) -> list[str]:
    names = {0: "none", 1: "first", 2: "second"}
    return [
        "Each selected model against the best baseline within each stratum "
        "(`fct_strata_comparisons`: model − baseline ADE, 95 % interval over vessels; † fewer "
        "than 10 vessels).",
        "",
        "| dimension | stratum | model | baseline | Δ ADE (m) | 95 % interval | vessels |",
        "|---|---|---|---|---:|---:|---:|",
        *(
            f"| {r['dimension']} | {r['stratum']} | {r['architecture']} {_target(r)}, "
            f"{names[r['physics_order']]} | {r['control']} | {r['mean_diff_m']:+,.1f} | "
            f"[{r['ci_low_m']:+,.1f}, {r['ci_high_m']:+,.1f}]{' †' if r['low_power'] else ''} | "
            f"{r['vessels']} |"
            for r in rows
        ),
        "",
    ]


def _section(part: str, outcome: dict, titles: dict[str, str]) -> list[str]:
    rows = outcome["rows"]
    return [
        f"## Part `{part}`: {titles.get(part, part)}",
        "",
        f"Best baseline (chosen on validation): {rows[0]['best_baseline'] if rows else '—'}. "
        f"{outcome['runs']} runs; their training took {outcome['trained_s'] / 60:.0f} min in all "
        f"(summed over runs, 2 worker processes on 2 cores); this invocation took "
        f"{outcome['wall_s'] / 60:.1f} min (runs already trained are reused). "
        f"Report: `{outcome['report']}`.",
        "",
        "| kind | model | target | physics | λ | case | windows | seeds | ADE | seed range | FDE "
        "| skill |",
        "|---|---|---|---|---:|---|---:|---:|---:|---:|---:|---:|",
        *(_row(r) for r in rows),
        "",
        "`fct_comparisons` (ADE): treatment − control on the windows both scored, seed k "
        "against seed k (a baseline against every seed); each vessel's mean difference, "
        "averaged over seeds, weighted by its windows (Δ is the difference of the two ADEs); "
        "95 % bootstrap interval resampling vessels, not adjusted for multiplicity; Wilcoxon "
        "signed-rank p over vessels (each counts once), Holm-adjusted over every comparison of "
        "this part's report (ADE and FDE, both cases); the verdict at p (Holm) < 0.05.",
        "",
        "| case | model | target | treatment | control | Δ ADE (m) | 95 % interval | p | p (Holm) "
        "| vessels | improved | seeds | verdict |",
        "|---|---|---|---|---|---:|---:|---:|---:|---:|---:|---:|---|",
        *(_comparison(c) for c in outcome["comparisons"]),
        "",
        *_strata(outcome["strata"]),
        *_strata_comparisons(outcome["strata_comparisons"]),
        "```toml",
        outcome["config"].strip(),
        "```",
        "",
    ]


def markdown(title: str, outcomes: dict[str, dict], commit: str, titles: dict[str, str]) -> str:
    """The results file: splits, then one table per part."""
    parts = next(iter(outcomes.values()))["splits"]
    lines = [
        f"# {title}: trained models against the stationary, CV, CTRA and lanes baselines",
        "",
        "Case 1 is every test window, Case 2 the first, middle and last window of each test "
        "segment. ADE/FDE in metres: the mean over seeds of each seed's mean over windows; "
        "“seed range” is the lowest and highest per-seed ADE. λ is chosen on validation ADE, "
        "and so is the best baseline every skill (100 · (1 − ADE / its ADE)) is measured "
        f"against. Commit `{commit}`; `python bench/accuracy.py` reproduces it.",
        "",
        "| split | vessels | segments | windows |",
        "|---|---:|---:|---:|",
        *(f"| {r['split']} | {r['vessels']} | {r['segments']} | {r['windows']:,} |" for r in parts),
        "",
    ]
    for part, outcome in outcomes.items():
        lines += _section(part, outcome, titles)
    return "\n".join(lines)
