"""The report of a surrogate trained on the NS database (``runs/train_ns_surrogate.py``): the eq. 7 errors
of the held-out cases against the paper's (:func:`metrics_markdown`) and of the phase-resolved model
(:func:`phase_metrics_markdown`)."""

from .designs import N_GRID


#: the paper's eq. 7 errors of its <CL> network on 25 held-out cases (Pohly et al. 2021, sec. 2.4.1)
PAPER = {"max_percent": 8.8, "min_percent": 0.14, "mean_percent": 2.5}


def metrics_markdown(metrics, dataset):
    """The eq. 7 errors per output (``surrogate.build.train_model``'s metrics) as a markdown table."""
    src = dataset.source
    lines = ["# NS-trained surrogate: eq. 7 errors on the held-out cases",
             "",
             f"Data set `{dataset.name}`: {dataset.n_cases} of {N_GRID} grid cases "
             f"({'complete' if dataset.n_cases == N_GRID else 'PARTIAL'}), {src.get('label', '')}; "
             f"split: {dataset.split.get('rule', '')} "
             f"(seed {dataset.split.get('seed')}, {len(dataset.split.get('test_case_ids', []))} held out).",
             f"Means: {src.get('averaging', 'averaging window not stated')}.",
             "",
             "| output | n test | max % | min % | mean % | train mean % |",
             "|---|---|---|---|---|---|",
             f"| paper <CL> (Pohly et al. 2021, sec. 2.4.1) | 25 | {PAPER['max_percent']} | "
             f"{PAPER['min_percent']} | {PAPER['mean_percent']} | |"]
    for o, m in metrics.items():
        t, tr = m["test_eq7"], m["train_eq7"]
        lines.append(f"| {o} | {t['n_cases']} | {t['max_percent']:.2f} | {t['min_percent']:.2f} | "
                     f"{t['mean_percent']:.2f} | {tr['mean_percent']:.2f} |")
    return "\n".join(lines) + "\n"


def phase_metrics_markdown(test):
    """One paragraph on the phase-resolved model's held-out errors (its manifest's ``metrics['test']``)."""
    t = test
    return ("\nPhase-resolved model (held-out cases): <CL> from a_0 eq. 7 max/mean "
            f"{t['CL_mean_eq7']['max_percent']:.2f}/{t['CL_mean_eq7']['mean_percent']:.2f} %; C_P from the "
            f"histories max {t['CP_aero_flap_from_histories_eq7']['max_percent']:.2f} % (flap), "
            f"{t['CP_aero_pitch_from_histories_eq7']['max_percent']:.2f} % (pitch); history rms / amplitude max "
            + ", ".join(f"{q} {t[q + '_history_rms_over_amplitude']['max']:.3f}" for q in ("CL", "CM_flap", "CM_pitch"))
            + ".\n")
