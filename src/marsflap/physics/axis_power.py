"""Eq. 15-18 applied to the summed axis power: inertial + aerodynamic moment times angular rate, per axis.

Pohly et al. (2021), section 3.4:

* eq. 15, per axis i (flap phi, pitch alpha) of one wing, p_i(t) = i_dot (I_i i_ddot - M_i^aero):
  the drive supplies the inertial moment and counters the moment of the air on the wing;
* eq. 16-17, the positive part of that axis power, Xi(p_i) (negative work is not recovered);
* eq. 2, its cycle mean; eq. 18, the vehicle sum over axes and wings.

:mod:`marsflap.physics.power` (``power_model="upper-bound"``) only knows the aerodynamic term as the
cycle mean of its own positive part and sums four positive parts, <Xi(p_in)> + <Xi(p_aero)>, per
axis; since Xi(a + b) <= Xi(a) + Xi(b) that is an upper bound of eq. 16-18.  This module takes the
positive part of the summed axis power, which needs the aerodynamic moment as a function of the phase:
its Fourier series up to harmonic H (:mod:`marsflap.physics.moment_harmonics`, which also turns the
NS records' phase-binned histories into harmonics).

The cycle mean is the average over N uniform samples of one period (both the eq. 3-4 kinematics and
the phase-averaged aerodynamic moments are periodic, so one period is the mean of eq. 2), with the
inertial moments of :mod:`marsflap.physics.inertial_power` (either inertia model) and the same
sample count (:data:`~marsflap.physics.inertial_power.SAMPLES_PER_PERIOD`).  The set of samples with
positive power now depends on every parameter (the two moments compete), so the mean is continuous and
piecewise smooth with O(1/N) kinks, as with the rigid-body inertia; its partials are the exact ones of
the discrete mean (each sample counts where its power is > 0, as casadi's ``if_else`` differentiates).

Evaluation in bulk
------------------
With tau_j = j/N fixed in phase, every per-sample axis power of eq. 15 is a sum of design coefficients
times shape functions of the phase that depend only on the waveform shape theta = (kappa, delta, A):
with G(tau) = arcsin(kappa cos 2 pi tau)/arcsin kappa and H(tau) = tanh(delta sin 2 pi tau)/tanh delta
(eq. 3-4), phi_dot = f Phi G', phi_ddot = f^2 Phi G'', alpha_dot = f A H', alpha_ddot = f^2 A H'', so

    p_flap(tau_j)  = f^3 Phi^2 (m_w R^2/4) G'G''   - f Phi M_ref G'  sum_k cm_flap,k  B_k(tau_j)
    p_pitch(tau_j) = f^3 (m_w c_root^2/4) A^2 H'H''  - f M_ref   A H'  sum_k cm_pitch,k B_k(tau_j)

(the paper's inertia; the rigid-body Q_phi, Q_alpha add two terms each, :data:`_INERTIAL_TERMS`).  A
block of designs is then one matrix product, coefficients (designs x J) times basis rows (J x N), and
the masked row sums Y = [p > 0] @ rows^T (another product) give every partial: the coefficients are
monomials in f, Phi, R, c_root, m_w, M_ref, cm, so d<Xi(p)>/dx = sum_j (d coef_j/dx) Y_j / N exactly,
and d/dtheta = sum_j coef_j ([p > 0] @ d rows_j/dtheta^T) / N with the rows' theta-derivatives by casadi
AD of eq. 3-4 (built once per theta and cached).  Designs are grouped by theta and taken in chunks of
:data:`CHUNK_ELEMENTS` / N designs, so the cost per design does not grow with the number of designs
and the memory of a call stays that of its inputs and outputs.  The casadi graph of the same discrete
means, :func:`mean_axis_power_function` (one symbolic Jacobian per design, evaluated by ``map``), is
kept as the reference the tests compare with (values and Jacobian equal to round-off); it took 25-32 s
for the 10^4 designs of ``HoverVehicle(num_nodes=10000)``, the numpy form under a second
(``bench/bench_vehicle.py``).

Sample count
------------
The means converge as O(N^-2) (the kinks of Xi).  Against N = 20000 samples per period, on 36 designs
as HoverVehicle sizes them with the default NS phase networks (mass 1 g-1 kg x AR 2-6 x k 0.2-0.6,
``tests/physics/data/axis_power_designs.npz``), the largest relative error over the designs and the
six means (and P_total) was, measured 2026-12-20::

    N per period   paper      rigid-body    (P_total alone, paper)
        400        3.7e-04    6.1e-04       1.9e-04
        500        2.4e-04    3.9e-04       1.7e-04
        600        1.6e-04    2.0e-04       9.4e-05
        800        9.2e-05    1.4e-04       4.9e-05
       1000        5.9e-05    8.9e-05       4.0e-05
       2000        1.5e-05    2.0e-05       9.2e-06

so the inertial sample count, N = 1000, is also the smallest of these that keeps every mean of both
inertia models within :data:`~marsflap.physics.inertial_power.SAMPLE_TOLERANCE` = 1e-4 (the
largest errors are the inertial pitch terms; the aerodynamic ones stay below 1.1e-5);
``tests/physics/test_axis_power.py`` asserts the bound.

The flexible wing (section 3.4, before eq. 21) keeps the aerodynamic part alone, per axis:
<Xi(-i_dot M_i^aero)>, from the same histories (``P_aero_flap``, ``P_aero_pitch`` here).
"""

import threading
from functools import lru_cache

import casadi as ca
import numpy as np

from . import inertial_power as ip
from . import waveforms
from .moment_harmonics import N_HARMONICS_DEFAULT, basis, n_coefficients
from .validation import check_range

#: outputs of :func:`mean_axis_power_function` (one wing, W): the rigid wing per axis (inertial +
#: aerodynamic, eq. 16-17 on the sum), the aerodynamic part alone (flexible wing) and the inertial part
#: alone (the same means as :func:`marsflap.physics.inertial_power.mean_positive_inertial_power`, here
#: from the one period the moment series describe, so one casadi call gives all six)
OUTPUTS = ("P_flap", "P_pitch", "P_aero_flap", "P_aero_pitch", "P_inertial_flap", "P_inertial_pitch")


@lru_cache(maxsize=None)
def mean_axis_power_function(n_harmonics=N_HARMONICS_DEFAULT, samples_per_period=ip.SAMPLES_PER_PERIOD,
                             inertia="paper"):
    """casadi Function ``mean_axis_power(p, M_ref, cm_flap, cm_pitch) -> (P_flap, P_pitch, P_aero_flap,
    P_aero_pitch, P_inertial_flap, P_inertial_pitch, jacobians)`` of ONE wing (W).

    p = :data:`marsflap.physics.inertial_power.PARAMS` (8 x 1), M_ref = 0.5 rho U_ref^2 S c (N m),
    cm_* the Fourier coefficients (2 H + 1) of the aerodynamic moment coefficients.  P_flap, P_pitch =
    <Xi(i_dot (M_in,i - M_ref C_M,i))> (eq. 15-17 on the summed axis power), P_aero_* = <Xi(-i_dot
    M_ref C_M,i)> (the flexible wing's aerodynamic power per axis), P_inertial_* = <Xi(i_dot M_in,i)>
    (eq. 16-17 on the inertial term alone, one period); then their exact Jacobians with
    respect to the stacked inputs [p, M_ref, cm_flap, cm_pitch]."""
    ip.check_inertia(inertia)
    nc = n_coefficients(n_harmonics)
    p = ca.SX.sym("p", len(ip.PARAMS))
    M_ref = ca.SX.sym("M_ref")
    cf = ca.SX.sym("cm_flap", nc)
    cp = ca.SX.sym("cm_pitch", nc)
    tau = np.arange(int(samples_per_period)) / float(samples_per_period)
    ex = ip._inertial_moment_power_expressions(p, tau, inertia)
    dphi, dalpha, M_phi, M_alpha = ex[1], ex[4], ex[10], ex[11]
    B = ca.DM(basis(tau, n_harmonics))                       # nc x N
    Ma_flap = M_ref * (cf.T @ B)                             # 1 x N, air on wing
    Ma_pitch = M_ref * (cp.T @ B)
    N = float(len(tau))
    outs = [ca.sum2(ip._positive(dphi * (M_phi - Ma_flap))) / N,
            ca.sum2(ip._positive(dalpha * (M_alpha - Ma_pitch))) / N,
            ca.sum2(ip._positive(-dphi * Ma_flap)) / N,
            ca.sum2(ip._positive(-dalpha * Ma_pitch)) / N,
            ca.sum2(ip._positive(dphi * M_phi)) / N,
            ca.sum2(ip._positive(dalpha * M_alpha)) / N]
    x = ca.vertcat(p, M_ref, cf, cp)
    jacs = [ca.jacobian(o, x) for o in outs]
    return ca.Function("mean_axis_power", [p, M_ref, cf, cp], outs + jacs,
                       ["p", "M_ref", "cm_flap", "cm_pitch"],
                       list(OUTPUTS) + [f"d{o}" for o in OUTPUTS])


#: designs x samples evaluated at once by :func:`mean_axis_power` (chunks of the design axis): about
#: 8 MB per (chunk x samples) float array, a handful of which are alive at a time, so the memory of a
#: call does not grow with the number of designs beyond its inputs and outputs
CHUNK_ELEMENTS = 2 ** 20


class _Workspace:
    """(chunk x samples) buffers of :func:`mean_axis_power`, reused by every chunk and call of a thread
    (``get(name, rows)``: the first rows); fresh 8 MB temporaries made the cost per design depend on
    glibc's allocator (10^6 designs 1.7x cheaper per design than 10^3, bench/results, 2026-12-21)."""

    def __init__(self, rows, samples):
        self.shape, self._buffers = (int(rows), int(samples)), {}

    def get(self, name, rows):
        if name not in self._buffers:
            self._buffers[name] = np.empty(self.shape)
        return self._buffers[name][:rows]


_WORKSPACES = threading.local()


def _workspace(rows, samples):
    """This thread's :class:`_Workspace` for chunks of up to ``rows`` designs of ``samples`` samples."""
    work = getattr(_WORKSPACES, "work", None)
    if work is None or work.shape[1] != samples or work.shape[0] < rows:
        work = _WORKSPACES.work = _Workspace(rows, samples)
    return work


#: per inertia model and axis: the inertial basis rows of the eq. 15 power (names of
#: :func:`_shape_basis_function`'s rows) and their design coefficients as monomials
#: (constant, exponents of f, Phi, R, c_root, m_w); p_in,i(tau) = sum_j coef_j e_j(tau)
_COEF_PARAMS = ("f", "Phi", "R", "c_root", "m_w")
_INERTIAL_TERMS = {
    # paper: p_phi = phi_dot I_phi phi_ddot = f^3 Phi^2 (m_w R^2/4) G' G''
    #        p_alpha = alpha_dot I_alpha alpha_ddot = f^3 (m_w c_root^2/4) (A H')(A H'')
    "paper": {"flap": ((0.25, (3, 2, 2, 0, 1)),),
              "pitch": ((0.25, (3, 0, 0, 2, 1)),)},
    # rigid-body (inertial_power, Q_phi, Q_alpha): I_yy = m_w R^2/4, I_xx = m_w c_root^2/4,
    # I_xy = m_w c_root R/(2 pi); phi_dot Q_phi = f^3 [Phi^2 I_yy e1 + Phi^2 I_xx e2 + Phi I_xy e3],
    # alpha_dot Q_alpha = f^3 [I_xx e1 + Phi I_xy e2 + Phi^2 I_xx e3]
    "rigid-body": {"flap": ((0.25, (3, 2, 2, 0, 1)), (0.25, (3, 2, 0, 2, 1)), (0.5 / np.pi, (3, 1, 1, 1, 1))),
                   "pitch": ((0.25, (3, 0, 0, 2, 1)), (0.5 / np.pi, (3, 1, 1, 1, 1)), (0.25, (3, 2, 0, 2, 1)))},
}
#: the shape parameters of the waveforms (eq. 3-4), per-sample basis functions depend on them
_SHAPE = ("kappa", "delta", "A")


@lru_cache(maxsize=None)
def _shape_basis_function(inertia):
    """casadi Function ``(tau, theta) -> (E_flap, u_flap, E_pitch, u_pitch, dE_flap, du_flap, dE_pitch,
    du_pitch)`` of the shape functions at ONE phase tau = t f, theta = (kappa, delta, A) (f = Phi = 1, so
    phi_dot = G'(tau), alpha_dot = A H'(tau), ...; eq. 3-4 and their tau-derivatives by casadi AD, as in
    :func:`marsflap.physics.inertial_power.waveform_function`):

    * ``E_*`` (J x 1) the inertial basis rows of :data:`_INERTIAL_TERMS` (paper: G' G'' and
      A^2 H' H''; rigid-body: the three terms each of phi_dot Q_phi and alpha_dot Q_alpha);
    * ``u_*`` the rate shape of the axis (G', A H'); the aerodynamic rows are u times the Fourier basis;
    * ``d*`` their exact Jacobians with respect to theta, (J x 3) and (1 x 3)."""
    ip.check_inertia(inertia)
    tau = ca.SX.sym("tau")
    th = ca.SX.sym("theta", 3)
    _, dphi, ddphi, alpha, dalpha, ddalpha = ip.waveform_function()(tau, 1.0, 1.0, th[0], th[1], th[2])
    if inertia == "paper":
        rows_f = [dphi * ddphi]
        rows_p = [dalpha * ddalpha]
    else:
        s, c = ca.sin(alpha), ca.cos(alpha)
        rows_f = [dphi * ddphi, s ** 2 * dphi * ddphi + 2.0 * s * c * dalpha * dphi ** 2,
                  c * dphi * ddalpha - s * dphi * dalpha ** 2]
        rows_p = [dalpha * ddalpha, c * dalpha * ddphi, -s * c * dalpha * dphi ** 2]
    outs = [ca.vertcat(*rows_f), dphi, ca.vertcat(*rows_p), dalpha]
    return ca.Function("axis_power_shape_basis", [tau, th], outs + [ca.jacobian(o, th) for o in outs])


@lru_cache(maxsize=256)
def _shape_basis(samples_per_period, inertia, kappa, delta, A):
    """Numeric rows of :func:`_shape_basis_function` at tau_j = j/N, j = 0 .. N-1, for one (kappa,
    delta, A): {(axis, 'E' | 'u'): (J, N) array, (axis, 'dE' | 'du'): [three (J, N) arrays or ``None``
    where the derivative is identically zero]} (read-only, cached)."""
    N = int(samples_per_period)
    tau = np.arange(N) / float(N)
    fun = _shape_basis_function(inertia).map(N)
    res = [np.asarray(r) for r in fun(tau[None, :], np.repeat([[kappa], [delta], [A]], N, axis=1))]
    out = {}
    for k, (axis, key) in enumerate((("flap", "E"), ("flap", "u"), ("pitch", "E"), ("pitch", "u"))):
        val = res[k]
        d = res[4 + k].reshape(val.shape[0], N, 3).transpose(2, 0, 1)   # map: sample s -> columns 3s..3s+2
        out[axis, key] = val
        out[axis, "d" + key] = [np.ascontiguousarray(d[i]) if np.any(d[i]) else None for i in range(3)]
    for v in out.values():
        for arr in (v if isinstance(v, list) else [v]):
            if arr is not None:
                arr.setflags(write=False)
    return out


@lru_cache(maxsize=16)
def _sample_basis(samples_per_period, n_harmonics):
    """:func:`basis` at tau_j = j/N of one period (read-only, cached)."""
    N = int(samples_per_period)
    B = basis(np.arange(N) / float(N), n_harmonics)
    B.setflags(write=False)
    return B


def _monomials(terms, kin):
    """Coefficients (n, J) of :data:`_INERTIAL_TERMS` ``terms`` and the exponent matrix (5, J)."""
    expo = np.array([e for _, e in terms], dtype=float).T               # (5, J) over _COEF_PARAMS
    coef = np.column_stack([k * np.prod([kin[p] ** e for p, e in zip(_COEF_PARAMS, ex)], axis=0)
                            for k, ex in terms])
    return coef, expo


def _axis_means(a_in, a_ae, E_in, u, B, N, partials, work, dE_in=None, du=None):
    """The three positive-part means (eq. 16-17, one period, eq. 2) of one axis for a chunk of designs
    sharing the waveform shape: inertial p_in = a_in @ E_in, aerodynamic p_ae = a_ae @ (u B), summed
    p = p_in + p_ae (rows: designs, columns: samples), in the reused buffers of ``work``
    (:class:`_Workspace`).  Returns (values, sums): values {'sum', 'aero', 'inertial'} (nb,); sums
    (partials) per mean the masked row sums Y = mask @ E.T over the mean's basis rows and, per shape
    parameter with a non-zero derivative, D_theta = mask @ dE_theta.T."""
    nb = len(a_in)
    E_ae = u * B                                                        # (nc, N) aerodynamic rows
    E = np.vstack([E_in, E_ae])
    p_ae = np.matmul(a_ae, E_ae, out=work.get("p_ae", nb))
    p = np.matmul(np.hstack([a_in, a_ae]), E, out=work.get("p", nb))   # p_in + p_ae in one product
    if partials:                       # the float masks, before the positive parts overwrite p, p_ae
        mf = np.greater(p, 0.0, out=work.get("mask", nb))
        mf_ae = np.greater(p_ae, 0.0, out=work.get("mask_ae", nb))
    values = {"sum": np.maximum(p, 0.0, out=p).sum(axis=1) / N,
              "aero": np.maximum(p_ae, 0.0, out=p_ae).sum(axis=1) / N}
    one_in = E_in.shape[0] == 1                     # paper inertia: the inertial sign set is the shape's
    if one_in:
        # a_in > 0, so Xi(a_in e) = a_in Xi(e): the inertial mean needs no per-design samples
        m_in_row = E_in[0] > 0.0
        Y_in_row = np.array([np.sum(E_in[0][m_in_row])])
        values["inertial"] = a_in[:, 0] * Y_in_row[0] / N
    else:
        p_in = np.matmul(a_in, E_in, out=work.get("p_in", nb))
        if partials:
            mf_in = np.greater(p_in, 0.0, out=work.get("mask_in", nb))
        values["inertial"] = np.maximum(p_in, 0.0, out=p_in).sum(axis=1) / N
    if not partials:
        return values, None
    sums = {"sum": {"Y": mf @ E.T}, "aero": {"Y": mf_ae @ E_ae.T}}
    if one_in:
        sums["inertial"] = {"Y": np.broadcast_to(Y_in_row, (len(a_in), 1))}
    else:
        sums["inertial"] = {"Y": mf_in @ E_in.T}
    for i in range(3):
        dEi = dE_in[i] if dE_in is not None else None
        dui = du[i] if du is not None else None
        if dEi is None and dui is None:
            continue
        dEi = np.zeros_like(E_in) if dEi is None else dEi
        dE_ae = np.zeros_like(E_ae) if dui is None else dui * B
        sums["sum"][i] = mf @ np.vstack([dEi, dE_ae]).T
        if dui is not None:
            sums["aero"][i] = mf_ae @ dE_ae.T
        if dE_in[i] is not None:
            if one_in:
                sums["inertial"][i] = np.broadcast_to(np.array([np.sum(dEi[0][m_in_row])]), (len(a_in), 1))
            else:
                sums["inertial"][i] = mf_in @ dEi.T
    return values, sums


def _chunk_axis_power(kin, Mr, cmf, cmp_, shape, samples_per_period, inertia, partials, shape_partials, B, work):
    """:func:`mean_axis_power` on one chunk of designs sharing the waveform shape (kappa, delta, A), in the
    buffers of ``work`` (:class:`_Workspace`)."""
    N = int(samples_per_period)
    basis_ = _shape_basis(N, inertia, *shape)
    values, d = {}, {}
    for axis, cm in (("flap", cmf), ("pitch", cmp_)):
        terms = _INERTIAL_TERMS[inertia][axis]
        a_in, expo_in = _monomials(terms, kin)
        expo_ae = {"f": 1.0, "Phi": 1.0 if axis == "flap" else 0.0}
        g = kin["f"] * Mr * (kin["Phi"] if axis == "flap" else 1.0)      # rate x moment scale
        a_ae = -g[:, None] * cm
        dE = basis_[axis, "dE"] if shape_partials else None
        du = basis_[axis, "du"] if shape_partials else None
        v, sums = _axis_means(a_in, a_ae, basis_[axis, "E"], basis_[axis, "u"], B, N, partials, work, dE, du)
        names = {"sum": f"P_{axis}", "aero": f"P_aero_{axis}", "inertial": f"P_inertial_{axis}"}
        for key, out in names.items():
            values[out] = v[key]
        if not partials:
            continue
        J_in = a_in.shape[1]
        other = "cm_pitch" if axis == "flap" else "cm_flap"
        for key, out in names.items():
            s = sums[key]
            cols_in = key in ("sum", "inertial")
            cols_ae = key in ("sum", "aero")
            Y = s["Y"]
            z_in = a_in * Y[:, :J_in] if cols_in else None
            Y_ae = Y[:, J_in:] if key == "sum" else (Y if key == "aero" else None)
            z_ae = np.sum(a_ae * Y_ae, axis=1) if cols_ae else np.zeros(len(g))
            dd = {}
            for j, x in enumerate(_COEF_PARAMS):
                acc = z_in @ expo_in[j] if cols_in else 0.0
                acc = acc + z_ae * expo_ae.get(x, 0.0)
                dd[x] = acc / (N * kin[x])
            dd["M_ref"] = z_ae / (N * Mr)
            dd[f"cm_{axis}"] = (-g[:, None] * Y_ae / N) if cols_ae else None
            dd[other] = None
            for i, th in enumerate(_SHAPE):
                D = s.get(i)
                if D is None:
                    dd[th] = np.zeros(len(g))
                    continue
                acc = np.zeros(len(g))
                if cols_in:
                    acc = acc + np.sum(a_in * D[:, :J_in], axis=1)
                if key == "sum":
                    acc = acc + np.sum(a_ae * D[:, J_in:], axis=1)
                elif key == "aero":
                    acc = acc + np.sum(a_ae * D, axis=1)
                dd[th] = acc / N
            d[out] = dd
    return values, (d if partials else None)


def _mean_axis_power_numpy(P, Mr, cmf, cmp_, samples_per_period, inertia, partials, shape_partials):
    """Vectorised core of :func:`mean_axis_power`: P (8, n) over :data:`ip.PARAMS`, Mr (n,), cm (n, nc).
    Designs are grouped by their waveform shape (kappa, delta, A) and taken in chunks of
    :data:`CHUNK_ELEMENTS` / N designs."""
    n, nc = cmf.shape
    N = int(samples_per_period)
    B = _sample_basis(N, (nc - 1) // 2)
    shape_rows = P[5:8]
    if np.all(shape_rows == shape_rows[:, :1]):
        groups = [(tuple(float(x) for x in shape_rows[:, 0]), None)]
    else:
        uniq, inv = np.unique(shape_rows.T, axis=0, return_inverse=True)
        order = np.argsort(inv := inv.ravel(), kind="stable")
        bounds = np.searchsorted(inv[order], np.arange(len(uniq) + 1))
        groups = [(tuple(float(x) for x in uniq[g]), order[bounds[g]:bounds[g + 1]]) for g in range(len(uniq))]
    chunk = max(1, CHUNK_ELEMENTS // N)
    work = _workspace(min(chunk, n), N)
    values = {o: np.empty(n) for o in OUTPUTS}
    d = None
    if partials:
        # a mean's partials with respect to the other axis' series (and the inertial means' with respect
        # to either) are zero: read-only broadcast views, no (n, nc) memory
        zero = np.broadcast_to(0.0, (n, nc))
        names = list(ip.PARAMS) + ["M_ref"]
        d = {o: {**{x: np.zeros(n) for x in names},
                 "cm_flap": np.zeros((n, nc)) if o in ("P_flap", "P_aero_flap") else zero,
                 "cm_pitch": np.zeros((n, nc)) if o in ("P_pitch", "P_aero_pitch") else zero}
             for o in OUTPUTS}
    for shape, idx in groups:
        for start in range(0, n if idx is None else len(idx), chunk):
            sl = slice(start, start + chunk) if idx is None else idx[start:start + chunk]
            kin = {x: P[ip.PARAMS.index(x), sl] for x in _COEF_PARAMS}
            v, dd = _chunk_axis_power(kin, Mr[sl], cmf[sl], cmp_[sl], shape, N, inertia, partials,
                                      shape_partials, B, work)
            for o in OUTPUTS:
                values[o][sl] = v[o]
                if partials:
                    for x, val in dd[o].items():
                        if val is not None:
                            d[o][x][sl] = val
    return values, d


def moment_reference(rho, U_ref, S, c):
    """M_ref = 0.5 rho U_ref^2 S c (N m): the normalisation of the moment coefficients (one wing)."""
    return 0.5 * rho * U_ref ** 2 * S * c


def mean_axis_power(f, Phi, R, c_root, m_w, rho, U_ref, S, c, cm_flap, cm_pitch,
                    kappa=waveforms.KAPPA_DEFAULT, delta=waveforms.DELTA_DEFAULT,
                    A=waveforms.PITCH_AMPLITUDE_DEFAULT, samples_per_period=ip.SAMPLES_PER_PERIOD,
                    inertia="paper", partials=True, shape_partials=True, error=ValueError):
    """Eq. 15-17 per axis of one wing from phase-resolved aerodynamic moments, vectorised over designs.

    Scalars/arrays (n,) for the kinematic and flow parameters, ``cm_flap``, ``cm_pitch`` (n, 2 H + 1)
    Fourier coefficients (module docstring).  Returns ``(values, partials)``: values P_flap, P_pitch
    (rigid wing, positive part of inertial + aerodynamic axis power), P_aero_flap, P_aero_pitch
    (aerodynamic part alone, the flexible wing), P_inertial_flap, P_inertial_pitch (inertial part
    alone), W, arrays (n,); partials[output][input] over the
    arguments (``cm_flap``/``cm_pitch``: (n, 2 H + 1); those that are identically zero, e.g. of a flap
    mean with respect to ``cm_pitch``, are read-only broadcast views), or None with ``partials=False``;
    ``shape_partials=False`` leaves out the partials with respect to kappa, delta and A (a caller whose
    waveform is fixed saves their products).

    Evaluated in bulk with numpy (module docstring, "Evaluation in bulk"): values and partials equal
    those of the casadi graph :func:`mean_axis_power_function` to round-off."""
    cm_flap = np.atleast_2d(np.asarray(cm_flap, dtype=float))
    cm_pitch = np.atleast_2d(np.asarray(cm_pitch, dtype=float))
    if cm_flap.shape != cm_pitch.shape:
        raise error(f"cm_flap {cm_flap.shape} and cm_pitch {cm_pitch.shape} must have the same shape")
    nc = cm_flap.shape[1]
    h = (nc - 1) // 2
    if nc != n_coefficients(h):
        raise error(f"coefficient vectors must have odd length 2 H + 1; got {nc}")
    for name, v, units in (("rho", rho, "kg/m**3"), ("U_ref", U_ref, "m/s"), ("S", S, "m**2"), ("c", c, "m")):
        check_range(name, v, 0.0, None, low_inclusive=False, error=error, units=units)
    ip.check_parameters(error, f=f, Phi=Phi, R=R, c_root=c_root, m_w=m_w, kappa=kappa, delta=delta, A=A)
    for name, v in (("cm_flap", cm_flap), ("cm_pitch", cm_pitch)):
        if not np.all(np.isfinite(v)):
            raise error(f"{name} must be finite")
    P = ip._stack(f, Phi, R, c_root, m_w, kappa, delta, A)
    n = max(P.shape[1], cm_flap.shape[0])
    P = np.broadcast_to(P, (P.shape[0], n)) if P.shape[1] == 1 else P
    cmf = np.broadcast_to(cm_flap, (n, nc))
    cmp_ = np.broadcast_to(cm_pitch, (n, nc))
    Mr = np.broadcast_to(np.atleast_1d(moment_reference(rho, U_ref, S, c)).astype(float), (n,))
    values, d = _mean_axis_power_numpy(P, Mr, cmf, cmp_, samples_per_period, inertia, partials, shape_partials)
    if not partials:
        return values, None
    for o in OUTPUTS:
        dd = d[o]
        dMr = dd.pop("M_ref")
        for name, v in (("rho", rho), ("U_ref", U_ref), ("S", S), ("c", c)):
            power = 2.0 if name == "U_ref" else 1.0
            dd[name] = dMr * power * Mr / np.broadcast_to(np.asarray(v, dtype=float), (n,))
        if not shape_partials:
            for th in _SHAPE:
                del dd[th]
    return values, d
