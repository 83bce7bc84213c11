"""The values the ``marsflap`` command line accepts (:mod:`marsflap.cli`): a quantity as a number with
its unit (a mass, a flight time, a length, a frequency, an angle; a unit is required), a Mach number in (0, 1),
a fraction in [0, 1], a positive number and a lift margin (a number >= 1 or 'band'),
each refused with an error that names the option, the value and what is allowed."""

import argparse
import math
import re

_MASS_UNITS = {"mg": 1e-6, "g": 1e-3, "kg": 1.0}


def _parse_quantity(text, what, units, examples, positive=True):
    """'<number><unit>' -> value in SI (the units' factors); errors name the quantity, the value and the
    units allowed.  A number without a unit is refused (``--mass 10`` could mean 10 g or 10 kg), the
    hint naming ``examples`` (two of the units)."""
    allowed = ", ".join(units)
    m = re.fullmatch(r"\s*([-+0-9.eE]+)\s*([a-zA-Z]*)\s*", str(text))
    if not m:
        raise argparse.ArgumentTypeError(f"{what} {text!r} is not a number with a unit ({allowed})")
    value, unit = m.groups()
    unit = unit.lower()
    if not unit:
        raise argparse.ArgumentTypeError(f"{what} {text.strip()}: give a unit, e.g. "
                                         + " or ".join(f"{text.strip()}{u}" for u in examples))
    if unit not in units:
        raise argparse.ArgumentTypeError(f"{what} unit {unit!r} is unknown; allowed: {allowed}")
    try:
        x = float(value) * units[unit]
    except ValueError:
        raise argparse.ArgumentTypeError(f"{what} {text!r} is not a number") from None
    if not math.isfinite(x) or (positive and x <= 0):
        raise argparse.ArgumentTypeError(f"{what} = {text} must be a {'positive ' if positive else ''}finite value")
    return x


def parse_mass(text):
    """'10g', '0.5 kg', '250mg' -> kg (a unit is required).  Its range is not checked here: the model
    checks each mass once, where it enters (the variable table's range)."""
    return _parse_quantity(text, "mass", _MASS_UNITS, ("g", "kg"), positive=False)


_ANGLE_UNITS = {"deg": math.pi / 180.0, "rad": 1.0}


def parse_angle(text):
    """'40deg', '0.7 rad' -> rad (a unit is required: ``--pitch-amplitude 40`` could be degrees or
    radians).  Its range is not checked here: the model checks it where it enters (the variable table)."""
    return _parse_quantity(text, "angle", _ANGLE_UNITS, ("deg", "rad"), positive=False)


_TIME_UNITS = {"s": 1.0, "min": 60.0, "h": 3600.0}


def parse_time(text):
    """'30min', '90 s', '1.5h' -> s (a unit is required)."""
    return _parse_quantity(text, "flight time", _TIME_UNITS, ("s", "min"))


_LENGTH_UNITS = {"mm": 1e-3, "cm": 1e-2, "m": 1.0}


def parse_length(text):
    """'30cm', '0.3 m', '250mm' -> m (a unit is required)."""
    return _parse_quantity(text, "length", _LENGTH_UNITS, ("cm", "m"))


_FREQUENCY_UNITS = {"hz": 1.0, "khz": 1e3}


def parse_frequency(text):
    """'5Hz', '0.05 kHz' -> Hz (a unit is required)."""
    return _parse_quantity(text, "frequency", _FREQUENCY_UNITS, ("Hz", "kHz"))


def _mach(name):
    def parse(text):
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} {text!r} is not a number") from None
        if not 0.0 < v < 1.0:
            raise argparse.ArgumentTypeError(f"{name} = {text} is outside the allowed range (0, 1)")
        return v
    return parse


def _fraction(name):
    def parse(text):
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} {text!r} is not a number") from None
        if not 0.0 <= v <= 1.0:
            raise argparse.ArgumentTypeError(f"{name} = {text} is outside the allowed range [0, 1]")
        return v
    return parse


def _positive(name):
    def parse(text):
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} {text!r} is not a number") from None
        if not v > 0.0:
            raise argparse.ArgumentTypeError(f"{name} = {text} is outside the allowed range (0, inf)")
        return v
    return parse


def parse_lift_margin(text):
    """'1.1' -> 1.1 (a number >= 1), 'band' -> 'band' (:func:`marsflap.explore.uncertainty.lift_margin_factor`)."""
    from .explore.uncertainty import check_lift_margin
    try:
        m = check_lift_margin(text)
    except ValueError as err:
        raise argparse.ArgumentTypeError(str(err).replace("lift_margin", "lift-margin")) from None
    return m if isinstance(m, str) else float(m)


LIFT_MARGIN_HELP = ("size so that the lift at the surrogate's <CL> is M times the weight (the lift requirement x M, "
                    "i.e. sized with <CL>/M; M >= 1, default 1), or 'band': M = 1/(1 - e_CL), e_CL the <CL> error "
                    "(data precision and ensemble spread, root-sum-square) of the design sized without margin, so "
                    "that the vehicle still hovers at the lower end of the <CL> band")
