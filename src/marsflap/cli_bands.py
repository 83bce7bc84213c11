"""The bands (+-) of the ``marsflap size`` and ``marsflap mission`` tables: the text of one band
(:func:`band_text`) and the rows that say how the bands are made and the lift margin used
(:func:`band_footer`), from the records of :mod:`marsflap.explore.uncertainty`."""


def band_text(band, scale=1.0, unit=""):
    """'  +- 0.96 cm (4.2 %, from <CL>)' for a band of :func:`marsflap.explore.uncertainty.band_record`
    (``scale`` converts its units to the shown ``unit``)."""
    if not band["from"]:
        return "  (exact: no coefficient error moves it)"
    import numpy as np
    u = f" {unit}" if unit else ""
    sig = lambda x: np.format_float_positional(x * scale, precision=2, unique=False, fractional=False,  # noqa: E731
                                               trim="k").rstrip(".")
    src = ", ".join(band["from"])
    if "plus" in band:          # asymmetric band ends (a mission's re-solves)
        if band["plus"] is None or band["minus"] is None:
            return f"  band reaches a mission that does not close (from {src})"
        y = abs(band["high"] - band["plus"]) or 1.0
        return (f"  +{sig(band['plus'])}/-{sig(band['minus'])}{u} (+{100 * band['plus'] / y:.2g} %/"
                f"-{100 * band['minus'] / y:.2g} %, from {src})")
    return f"  +- {sig(band['plus_minus'])}{u} ({100 * band['relative']:.2g} %, from {src})"


def band_footer(rec):
    """Table rows that say how the bands are made, what errors went in and the lift margin used."""
    from .explore.uncertainty import QUANTITIES, source_text
    rows = []
    lm = rec.get("lift_margin")
    if lm is not None:
        M = lm["M"] if isinstance(lm, dict) else lm
        given = lm.get("given") if isinstance(lm, dict) else M
        text = (f"{M:.4g}: the lift at the surrogate's <CL> is {M:.4g} x the weight (sized with <CL>/{M:.4g})"
                if M != 1.0 else "1 (lift = weight at the surrogate's <CL>)")
        if given == "band":
            text += "; 'band': hovers with <CL> at the lower end of its band"
        rows.append(("lift margin (--lift-margin)", text))
    rows.append(("bands (+-)", rec.get("band_method", "")))
    for q, src in (rec.get("band_errors") or {}).items():
        rows.append((f"{QUANTITIES[q][1]} error in the bands", source_text(q, src)))
    return rows
