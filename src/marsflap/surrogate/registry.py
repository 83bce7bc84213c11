"""Shipped surrogate models and how to find them by name.

A model is a directory holding one ensemble per output (``CL.npz`` + ``CL.json``,
``CP_aero_flap.*`` ...) and, usually, the data set that trained them.  ``name`` is either a
registered name or the path of such a directory (e.g. one ``marsflap train`` wrote).
"""

import functools
from pathlib import Path

from ..physics.wing import R2_HAT, k_convention_factor
from .gaussian_process import load_surrogate
from .network import ModelFileError  # noqa: F401  (ModelFileError: re-exported)

DATA_DIR = Path(__file__).with_name("data")

#: registered models: name -> directory.  Means of the NS models: 'navier-stokes' averages periods 2..n
#: of each run (the periodic state); 'navier-stokes-first-two-periods' (<CL> only) the first two
#: periods, as the paper's eq. 2 states (start-up included).  'navier-stokes' (HIGH FIDELITY): trained on marsflap's
#: own 125-case 3D Navier-Stokes set (OpenFOAM, runs/results/ns_database/, written by
#: runs/train_ns_surrogate.py --install).  'quasi-steady' (LOW FIDELITY): trained on the
#: blade-element model of marsflap.physics.quasi_steady; cheap to regenerate, no k dependence.
NS_MODEL_DIR = DATA_DIR / "navier_stokes"
MODELS = {
    "navier-stokes": NS_MODEL_DIR,
    "quasi-steady": DATA_DIR / "quasi_steady",
    "navier-stokes-first-two-periods": DATA_DIR / "navier_stokes_first_two_periods",
}

#: models registered once their directory ships: 'navier-stokes-v2' (HIGH FIDELITY, issue 13): the v2
#: database (medium mesh with phase-binned histories) times the mesh correction learned from the
#: resolution studies, with the phase-resolved networks (runs/train_ns_surrogate.py --mesh-correction
#: --phase --install --install-as navier-stokes-v2); 'navier-stokes-v3' (HIGH FIDELITY, issue 19): the
#: same database times the correction refit with the interior ladders (--install-as navier-stokes-v3)
OPTIONAL_MODELS = {"navier-stokes-v2": DATA_DIR / "navier_stokes_v2",
                   "navier-stokes-v3": DATA_DIR / "navier_stokes_v3",
                   # LOW FIDELITY, issue 22: the quasi-steady model over (AR, k, Re, A, delta), the first model
                   # whose networks take the pitch amplitude and rotation shape as inputs
                   # (marsflap.surrogate.quasi_steady_kinematics.build_model)
                   "quasi-steady-kinematics": DATA_DIR / "quasi_steady_kinematics",
                   # HIGH FIDELITY, issue 22: the five-input NS campaign's model (runs/ns_kinematics_campaign.py
                   # export --install, refused until its held-out stopping test is met)
                   "navier-stokes-kinematics": DATA_DIR / "navier_stokes_kinematics"}
MODELS.update({name: path for name, path in OPTIONAL_MODELS.items() if (path / "CL.json").exists()})

#: the model used when none is named: the v3 model (issue 19; v2 and the medium models stay selectable by name)
DEFAULT_MODEL = "navier-stokes-v3"


def model_directory(name="default"):
    """Directory of the model called ``name`` (a registered name, 'default', or a path)."""
    if name in (None, "default"):
        name = DEFAULT_MODEL
    if name in MODELS:
        return MODELS[name]
    path = Path(name)
    if path.is_dir():
        return path
    raise ValueError(f"surrogate model {name!r} is unknown; registered models: "
                     f"{', '.join(sorted(MODELS))} (or give the path of a trained-model directory)")


#: the kinematic inputs a model may take beyond (AR, k, Re), named and in the units of the variable
#: table (pitch_amplitude in rad, delta dimensionless): A and delta of eq. 4 (Pohly et al. 2021)
KINEMATIC_INPUTS = ("pitch_amplitude", "delta")


def takes_kinematics(ensemble):
    """True when a network's inputs include both :data:`KINEMATIC_INPUTS` (a five-input model); a
    ValueError naming the network when it takes only one of them."""
    names = list(ensemble.input_names)
    have = [k for k in KINEMATIC_INPUTS if k in names]
    if len(have) == 1:
        raise ValueError(f"network {ensemble.output_name!r} takes {have[0]!r} but not "
                         f"{[k for k in KINEMATIC_INPUTS if k not in have][0]!r}; a model takes both or neither")
    return len(have) == 2


def kinematic_models():
    """The registered models whose <CL> network takes the pitch amplitude and delta (sorted), read from
    their manifests (no weights loaded)."""
    import json
    out = []
    for name, path in MODELS.items():
        try:
            names = json.loads((Path(path) / "CL.json").read_text()).get("input_names", [])
        except (OSError, ValueError):
            continue
        if all(k in names for k in KINEMATIC_INPUTS):
            out.append(name)
    return sorted(out)


def available_outputs(name="default"):
    """The outputs model ``name`` has a network for (sorted), e.g. ['CL', 'CP_aero_flap', ...]."""
    return sorted(p.stem for p in model_directory(name).glob("*.npz"))


def missing_output_message(name, outputs, needed_by):
    """None when model ``name`` has a network for every one of ``outputs``; else a one-line message
    that names the model, the missing outputs, what needs them (``needed_by``) and what it has."""
    have = available_outputs(name)
    missing = [o for o in outputs if o not in have]
    if not missing:
        return None
    return (f"surrogate model {name!r} ({model_directory(name)}) has no network for output "
            f"{', '.join(repr(o) for o in missing)}, which {needed_by} needs; it has: {', '.join(have) or 'none'}")


@functools.lru_cache(maxsize=32)
def _load_cached(directory, output, stamp):
    return load_surrogate(Path(directory) / output)


def file_stamp(path):
    """(mtime_ns, size) of the weights and manifest: the cache key that notices a retrained model."""
    out = []
    for p in (path.with_suffix(".npz"), path.with_suffix(".json")):
        try:
            st = p.stat()
            out.append((st.st_mtime_ns, st.st_size))
        except OSError:
            out.append(None)
    return tuple(out)


def check_model_files(directory):
    """Load every network of a model directory (each ``*.npz`` with its manifest), so that a corrupt,
    truncated or edited file is reported, naming it (:class:`ModelFileError`), when the model is first
    used, not when a later option happens to need that output.  Cached per file version."""
    for npz in sorted(Path(directory).glob("*.npz")):
        path = npz.with_suffix("")
        _load_cached(str(directory), path.name, file_stamp(path))


def _load(directory, output):
    path = Path(directory) / output
    if not path.with_suffix(".npz").exists():
        available = sorted(p.stem for p in Path(directory).glob("*.npz"))
        raise ValueError(f"surrogate model in {directory} has no network for output {output!r}; "
                         f"it has: {', '.join(available) or 'none'}")
    check_model_files(directory)
    return _load_cached(str(directory), output, file_stamp(path))


def load_ensemble(name="default", output="CL"):
    """The trained ensemble of ``output`` in model ``name``.  Cached per file version: a model
    directory retrained (rewritten) in the same process is read again.  Raises
    :class:`~marsflap.surrogate.network.ModelFileError` (a ValueError naming the file) for a
    corrupt, truncated or edited model file."""
    return _load(str(model_directory(name)), output)


def k_to_model_factor(ensemble, k_convention, r2=R2_HAT):
    """The factor that maps a sizing reduced frequency in ``k_convention`` onto the one the
    network was trained in (same flapping amplitude, eq. 13): k_model = factor * k_sizing;
    1 when they agree, r2 for a 'consistent' k on a 'paper' network, 1/r2 the other way."""
    return k_convention_factor(k_convention, ensemble.k_convention, r2)


def training_domain(name="default", output="CL", k_convention=None):
    """The training domain {input: (low, high)} of ``output`` in model ``name``; with
    ``k_convention`` the reduced-frequency bounds are given in that form of eq. 13 (the same
    motions as the model's own bounds)."""
    ens = load_ensemble(name, output)
    dom = dict(ens.domain)
    if k_convention is not None and "reduced_frequency" in dom:
        f = k_to_model_factor(ens, k_convention)
        dom["reduced_frequency"] = tuple(v / f for v in dom["reduced_frequency"])
    return dom


def model_label(name="default", output="CL"):
    """The label of the data a model's ``output`` network was trained on, fidelity included
    (e.g. 'Navier-Stokes (OpenFOAM, medium mesh; high fidelity)'), for figure titles."""
    return load_ensemble(name, output).manifest.get("label", "unknown data")


#: measured distance of a shipped data set to an independent reference (a finer mesh), shown wherever the
#: model's label is (docs/ns_database.md, "v2: resolution over the training box"; issue 13)
KNOWN_ACCURACY = {
    "navier_stokes": ("accuracy: medium-mesh <CL> is 4-14 % below the fine mesh at 8 of the 9 corners and "
                      "centre of the training box, 1.9 % above at AR 6 / k 0.2 / Re 100 "
                      "(runs/results/resolution_study/box_gci.md)"),
    "navier_stokes_first_two_periods": ("accuracy: medium-mesh <CL> (periods 2..n) is 4-14 % below the fine mesh "
                                        "at 8 of the 9 corners and centre of the training box "
                                        "(runs/results/resolution_study/box_gci.md)"),
}


#: distance of marsflap's Navier-Stokes set-up (cfd.case: the one every NS data set here comes from)
#: to an independent published flapping-wing computation: Li & Nabawy (2022), Insects 13(5):459,
#: OpenFOAM-7 pimpleFoam at 3 M cells, reproduced with their planform and kinematics at the medium
#: level (the level of the NS databases) by runs/validate_li_nabawy.py.  The numbers are those of
#: runs/results/validation/li_nabawy.json (a test keeps them equal).  Unlike KNOWN_ACCURACY and the
#: mesh correction's combined error (our own finer meshes: precision), this is accuracy against a
#: reference outside marsflap.
NS_SETUP_VALIDATION = {
    "reference": "Li & Nabawy 2022 (Insects 13(5):459), 3D NS, OpenFOAM-7, 3 M cells",
    "level": "medium",
    "CL_diff_pct": {"AR3_Re100": 13.0, "AR1.5_Re100": 20.0, "AR3_Re1000": 7.0},
    "record": "runs/results/validation/li_nabawy.md",
}


def validation(name="default"):
    """The NS set-up's distance to the published reference (:data:`NS_SETUP_VALIDATION`) for a model
    trained on marsflap's NS data, else None (the quasi-steady model's data are not NS)."""
    dataset = load_ensemble(name, "CL").manifest["trained_on"]["dataset"]
    return dict(NS_SETUP_VALIDATION) if dataset.startswith("navier_stokes") else None


def validation_text(record):
    """One line for a :func:`validation` record, e.g. for ``describe``."""
    points = ", ".join(f"{d:+.0f} % at {p.replace('_', ' / ').replace('AR', 'AR ').replace('Re', 'Re ')}"
                       for p, d in record["CL_diff_pct"].items())
    return (f"accuracy (validation of the NS set-up, {record['level']} mesh, against {record['reference']}): "
            f"<CL> {points} ({record['record']})")


#: the low-fidelity (quasi-steady) models' distance to marsflap's NS data: the rms over the 125 grid
#: cases of the eq. 7 difference (NS - QS)/NS of the quasi-steady data set against the medium-mesh NS
#: data (runs/results/compare_qs_ns/compare_qs_ns.csv; a test keeps these equal to it).  Measured at
#: the paper's kinematics (A 45 deg, delta 2); for the five-input model away from them it is the best
#: estimate there is, not a measurement.  This is the band a low-fidelity number carries.
LOW_FIDELITY_ERROR = {
    "datasets": ("quasi_steady", "quasi_steady_kinematics"),
    "rms_pct": {"CL": 44.7, "CP_aero_flap": 18.6, "CP_aero_pitch": 71.0},
    "basis": ("low-fidelity model: rms difference to marsflap's medium-mesh NS data over the 125 grid cases, "
              "at A 45 deg and delta 2 (runs/results/compare_qs_ns), taken as half-width"),
    "record": "runs/results/compare_qs_ns/compare_qs_ns.csv",
}

#: the uncorrected medium-mesh NS models' distance to the finer meshes: the rms over the 13 resolution
#: ladders of (target - medium)/target, target the Richardson (or finest-level) value of each ladder
#: (runs/results/mesh_correction_v3/correction.json, ``quantities.*.points[].r`` = target/medium; a test
#: keeps these equal to it).  Mostly a bias: medium <CL> is on average 9.3 % below the target (the mesh
#: correction of the v2/v3 models removes it).  This is the band an uncorrected medium number carries.
MEDIUM_MESH_ERROR = {
    "datasets": ("navier_stokes", "navier_stokes_first_two_periods"),
    "rms_pct": {"CL": 11.8, "CP_aero_flap": 10.7, "CP_aero_pitch": 3.3},
    "basis": ("uncorrected medium-mesh NS data: rms of (target - medium)/target over the 13 resolution ladders "
              "(mostly a bias, medium below the finer meshes; runs/results/mesh_correction_v3), taken as half-width"),
    "record": "runs/results/mesh_correction_v3/correction.json",
}

#: what the precision of corrected NS data is (the text beside a band)
CORRECTED_NS_BASIS = "stated combined rms error against finer meshes, taken as half-width"


def _trained_on(name):
    return load_ensemble(name, "CL").manifest.get("trained_on") or {}


def stated_precision(name="default"):
    """{quantity: relative error} the band of model ``name`` rests on: for mesh-corrected NS data the
    combined error (an rms relative error against marsflap's finer meshes, campaign.mesh_correction)
    from the manifest of its <CL> network; for the low-fidelity quasi-steady models their rms
    difference to the NS data (:data:`LOW_FIDELITY_ERROR`); for the uncorrected medium-mesh NS models
    their rms distance to the finer meshes (:data:`MEDIUM_MESH_ERROR`); {} where nothing is stated."""
    trained_on = _trained_on(name)
    for table in (LOW_FIDELITY_ERROR, MEDIUM_MESH_ERROR):
        if trained_on.get("dataset") in table["datasets"]:
            return {q: v / 100.0 for q, v in table["rms_pct"].items()}
    source = trained_on.get("source") or {}
    return {q: float(e) for q, e in ((source.get("mesh_correction") or {}).get("combined_error") or {}).items()}


def precision_basis(name="default"):
    """What :func:`stated_precision` of model ``name`` measures (a phrase for band texts), None if nothing."""
    for table in (LOW_FIDELITY_ERROR, MEDIUM_MESH_ERROR):
        if _trained_on(name).get("dataset") in table["datasets"]:
            return table["basis"]
    return CORRECTED_NS_BASIS if stated_precision(name) else None


#: what the spread of a model's <CL> is, by its family (a network ensemble unless the manifest says otherwise)
SPREAD_LABELS = {"network": "ensemble spread (network disagreement)",
                 "gaussian-process": "posterior std (Gaussian process)"}


def spread_label(name="default"):
    """What model ``name``'s <CL> spread is (:data:`SPREAD_LABELS`), for tables and band sources."""
    return SPREAD_LABELS.get(load_ensemble(name, "CL").manifest.get("family", "network"), SPREAD_LABELS["network"])


def describe(name="default"):
    """A one-line label of the model's provenance (fidelity included, the measured accuracy of its
    data where :data:`KNOWN_ACCURACY` or its mesh correction has it, and for NS data the set-up's
    distance to the published reference, :func:`validation`), for tables and plots."""
    ens = load_ensemble(name, "CL")
    m = ens.manifest
    dataset = m["trained_on"]["dataset"]
    accuracy = KNOWN_ACCURACY.get(dataset)
    corrected = stated_precision(name)
    if dataset in LOW_FIDELITY_ERROR["datasets"]:
        accuracy = (f"accuracy: {LOW_FIDELITY_ERROR['basis'].replace(', taken as half-width', '')}: "
                    + ", ".join(f"{q} {v:.1f} %" for q, v in LOW_FIDELITY_ERROR["rms_pct"].items()))
    elif dataset in MEDIUM_MESH_ERROR["datasets"]:
        accuracy = (f"{accuracy}; precision: rms distance to the finer meshes over the 13 resolution ladders "
                    + ", ".join(f"{q} {v:.1f} %" for q, v in MEDIUM_MESH_ERROR["rms_pct"].items()))
    elif corrected:     # the corrected data carry their own measured error (campaign.mesh_correction)
        accuracy = ("precision (against marsflap's own finer meshes): mesh-corrected medium data, "
                    "combined error (leave-one-out and target uncertainty) " + ", ".join(f"{q} {100 * e:.1f} %" for q, e in corrected.items()))
    checked = validation(name)
    return (f"{m.get('label', '?')}, trained on data set '{dataset}'; "
            f"means: {averaging(ens.manifest)}" + (f"; {accuracy}" if accuracy else "")
            + (f"; {validation_text(checked)}" if checked else ""))


def averaging(manifest):
    """The averaging window of the means a network was trained on, as its manifest (or its data
    set's source) states it, e.g. 'cycle means over periods 2..n (...)'."""
    text = manifest.get("averaging")
    if text in (None, "not stated by the data set"):
        text = ((manifest.get("trained_on") or {}).get("source") or {}).get("averaging", text)
    return text or "averaging window not stated"
