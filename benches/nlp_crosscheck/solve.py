#!/usr/bin/env python3
"""Independent minimum-time, jerk-limited path-following solve (direct transcription in time).

States (s, sd, sdd) on K equal intervals of length h = T/K, control u = s''' piecewise constant,
exact triple-integrator propagation, path constraints at tau in TAUS of every interval.
theta', theta'', theta''' from casadi bspline interpolants of the tabulated analytic derivatives.
Verification: numpy only, exact per-interval polynomials resampled at 100 kHz, table linearly
interpolated (np.interp), independent of the casadi interpolants.
"""

import argparse
import contextlib
import json
import os
import time
from pathlib import Path as FsPath

import casadi as ca
import numpy as np

#: Where the path tables are read and the solutions written (`NLP_DIR`, default ./nlp_out).
DATA = FsPath(os.environ.get("NLP_DIR", "nlp_out"))
A_LIM = 70.0
CASES = {1: dict(file=DATA / "path_case1.csv", V=4.0), 2: dict(file=DATA / "path_case2.csv", V=3.0)}


def load(case):
    d = np.genfromtxt(CASES[case]["file"], delimiter=",", names=True)
    s = np.asarray(d["s"], float)
    D1 = np.c_[d["d1_1"], d["d1_2"], d["d1_3"]]
    D2 = np.c_[d["d2_1"], d["d2_2"], d["d2_3"]]
    D3 = np.c_[d["d3_1"], d["d3_2"], d["d3_3"]]
    return s, D1, D2, D3


class Path:
    def __init__(self, case):
        self.case = case
        self.s, self.D1, self.D2, self.D3 = load(case)
        self.L = float(self.s[-1])
        self.V = CASES[case]["V"]
        vals = np.hstack([self.D1, self.D2, self.D3])  # N x 9
        self.f = ca.interpolant("th", "bspline", [self.s], vals.ravel(order="C"))
        self.d1max = np.abs(self.D1).max()

    # numpy table lookup (linear) for verification
    def table(self, sq):
        sq = np.clip(sq, 0.0, self.L)
        out = []
        for M in (self.D1, self.D2, self.D3):
            out.append(np.stack([np.interp(sq, self.s, M[:, i]) for i in range(3)], axis=1))
        return out


def poly_eval(x, u, t):
    """x=(s,sd,sdd) at interval start, constant jerk u, local time t (arrays broadcast)."""
    s, sd, sdd = x
    return (s + sd * t + sdd * t**2 / 2 + u * t**3 / 6, sd + sdd * t + u * t**2 / 2, sdd + u * t)


# ----------------------------------------------------------------------------------------------
# NLP
# ----------------------------------------------------------------------------------------------
def build_and_solve(
    P, J, K, guess, taus=(0.0, 0.25, 0.5, 0.75, 1.0), shrink=1.0, max_iter=3000, print_level=0, hess="exact", tol=1e-8, max_cpu=150.0
):
    """guess: dict(T, X (K+1 x 3), U (K,)). J=None -> no jerk limit.
    shrink<1 tightens all limits (V, A, J) by that factor."""
    L, V = P.L, P.V * shrink
    A = A_LIM * shrink
    Jl = None if J is None else J * shrink
    # scales
    Ss, Sv, Sa = L, P.V / P.d1max, A_LIM / P.d1max
    Sj = (J if J is not None else 3e4) / P.d1max
    T0 = guess["T"]

    # one-interval constraint function
    xs = ca.SX.sym("x", 3)  # scaled
    us = ca.SX.sym("u")
    hs = ca.SX.sym("h")
    x = ca.vertcat(xs[0] * Ss, xs[1] * Sv, xs[2] * Sa)
    u = us * Sj
    g = []
    for tau in taus:
        t = tau * hs
        s, sd, sdd = poly_eval((x[0], x[1], x[2]), u, t)
        th = P.f(s)
        d1, d2, d3 = th[0:3], th[3:6], th[6:9]
        qd = d1 * sd / V
        qdd = (d1 * sdd + d2 * sd**2) / A
        row = [qd, qdd]
        if Jl is not None:
            qddd = (d1 * u + 3 * d2 * sd * sdd + d3 * sd**3) / Jl
            row.append(qddd)
        row.append(sd / Sv)  # >= 0
        g.append(ca.vertcat(*row))
    g = ca.vertcat(*g)
    s1, sd1, sdd1 = poly_eval((x[0], x[1], x[2]), u, hs)
    xnext = ca.vertcat(s1 / Ss, sd1 / Sv, sdd1 / Sa)
    F = ca.Function("F", [xs, us, hs], [g, xnext])
    FM = F.map(K, "serial")

    opti = ca.Opti()
    X = opti.variable(3, K + 1)
    U = opti.variable(1, K)
    Tsc = opti.variable()
    T = Tsc * T0
    h = T / K
    G, XN = FM(X[:, :K], U, ca.repmat(h, 1, K))
    opti.subject_to(X[:, 1:] == XN)
    ng = 3 if Jl is not None else 2
    for i in range(len(taus)):
        blk = G[i * (3 * ng + 1) : (i + 1) * (3 * ng + 1), :]
        opti.subject_to(opti.bounded(-1, blk[: 3 * ng, :], 1))
        opti.subject_to(blk[3 * ng, :] >= 0)
    opti.subject_to(X[:, 0] == ca.DM([0, 0, 0]))
    opti.subject_to(X[:, K] == ca.DM([1, 0, 0]))
    opti.subject_to(opti.bounded(0, X[0, :], 1))
    opti.subject_to(X[1, :] >= 0)
    opti.subject_to(Tsc >= 0.05)
    opti.minimize(Tsc)

    opti.set_initial(X, np.c_[guess["X"][:, 0] / Ss, guess["X"][:, 1] / Sv, guess["X"][:, 2] / Sa].T)
    opti.set_initial(U, guess["U"][None, :] / Sj)
    opti.set_initial(Tsc, 1.0)
    opts = {
        "ipopt.max_iter": max_iter,
        "ipopt.print_level": print_level,
        "print_time": False,
        "ipopt.tol": tol,
        "ipopt.constr_viol_tol": 1e-9,
        "ipopt.acceptable_iter": 0,
        "ipopt.mu_strategy": "adaptive",
        "ipopt.sb": "yes",
        "ipopt.max_cpu_time": max_cpu,
    }
    if hess != "exact":
        opts["ipopt.hessian_approximation"] = "limited-memory"
    opti.solver("ipopt", opts)
    t0 = time.time()
    try:
        sol = opti.solve()
        ok = True
    except RuntimeError:
        sol = opti.debug
        ok = False
    wall = time.time() - t0
    st = opti.stats()
    Xv = np.array(sol.value(X)).T
    Uv = np.array(sol.value(U)).ravel()
    Tv = float(sol.value(T))
    res = dict(
        T=Tv,
        X=np.c_[Xv[:, 0] * Ss, Xv[:, 1] * Sv, Xv[:, 2] * Sa],
        U=Uv * Sj,
        status=st.get("return_status", "?"),
        iters=st.get("iter_count", -1),
        wall=wall,
        ok=ok,
        K=K,
    )
    return res


# ----------------------------------------------------------------------------------------------
# verification (numpy only)
# ----------------------------------------------------------------------------------------------
def verify(P, sol, J, fs=100e3):
    T, X, U, K = sol["T"], sol["X"], sol["U"], len(sol["U"])
    h = T / K
    t = np.arange(0.0, T, 1.0 / fs)
    t = np.append(t, T)
    k = np.minimum((t / h).astype(int), K - 1)
    tl = t - k * h
    s, sd, sdd = poly_eval((X[k, 0], X[k, 1], X[k, 2]), U[k], tl)
    sddd = U[k]
    # also evaluate at both sides of every knot (jerk is discontinuous there)
    kk = np.arange(K)
    sL, sdL, sddL = poly_eval((X[kk, 0], X[kk, 1], X[kk, 2]), U[kk], h)  # end of interval k
    s = np.concatenate([s, X[:K, 0], sL])
    sd = np.concatenate([sd, X[:K, 1], sdL])
    sdd = np.concatenate([sdd, X[:K, 2], sddL])
    sddd = np.concatenate([sddd, U, U])
    d1, d2, d3 = P.table(s)
    qd = d1 * sd[:, None]
    qdd = d1 * sdd[:, None] + d2 * sd[:, None] ** 2
    qddd = d1 * sddd[:, None] + 3 * d2 * (sd * sdd)[:, None] + d3 * sd[:, None] ** 3
    out = dict(
        v=np.abs(qd).max() / P.V,
        a=np.abs(qdd).max() / A_LIM,
        j=np.abs(qddd).max() / J if J is not None else np.abs(qddd).max(),
        sd_min=sd.min(),
        s_end=abs(X[-1, 0] - P.L),
        sdd_end=abs(X[-1, 2]),
        defect=0.0,
    )
    if J is not None:
        iarg = np.argmax(np.abs(qddd).max(axis=1))
        out["j_at_s"] = float(s[iarg])
    # continuity defect of the stored states vs exact propagation
    sn, sdn, sddn = poly_eval((X[:-1, 0], X[:-1, 1], X[:-1, 2]), U, h)
    out["defect"] = float(max(np.abs(sn - X[1:, 0]).max() / P.L, np.abs(sdn - X[1:, 1]).max(), np.abs(sddn - X[1:, 2]).max()))
    return out


# ----------------------------------------------------------------------------------------------
# initial guesses
# ----------------------------------------------------------------------------------------------
def guess_from_dense(t, s, sd, sdd, K):
    T = t[-1]
    tk = np.linspace(0, T, K + 1)
    Xk = np.c_[np.interp(tk, t, s), np.interp(tk, t, sd), np.interp(tk, t, sdd)]
    h = T / K
    # control that reproduces the sdd samples
    U = np.diff(Xk[:, 2]) / h
    return dict(T=T, X=Xk, U=U)


def guess_from_solution(sol, K, tscale=1.0):
    """Resample an existing piecewise-cubic solution on a new grid K, time scaled by tscale."""
    T, X, U, K0 = sol["T"], sol["X"], sol["U"], len(sol["U"])
    h0 = T / K0
    t = np.linspace(0, T, 20 * max(K, K0) + 1)
    k = np.minimum((t / h0).astype(int), K0 - 1)
    s, sd, sdd = poly_eval((X[k, 0], X[k, 1], X[k, 2]), U[k], t - k * h0)
    return guess_from_dense(t * tscale, s, sd / tscale, sdd / tscale**2, K)


def limit_ratio(P, t, s, sd, sdd, sddd, J):
    d1, d2, d3 = P.table(s)
    rv = np.abs(d1 * sd[:, None]).max() / P.V
    ra = np.abs(d1 * sdd[:, None] + d2 * sd[:, None] ** 2).max() / A_LIM
    rj = 0.0
    if J is not None:
        rj = np.abs(d1 * sddd[:, None] + 3 * d2 * (sd * sdd)[:, None] + d3 * sd[:, None] ** 3).max() / J
    return rv, ra, rj


def scale_to_feasible(P, t, s, sd, sdd, sddd, J, margin=1.0):
    rv, ra, rj = limit_ratio(P, t, s, sd, sdd, sddd, J)
    c = max(rv, np.sqrt(ra), np.cbrt(rj)) * margin  # time stretch factor
    return t * c, s, sd / c, sdd / c**2, sddd / c**3


def quintic(P, T=1.0, n=20001):
    t = np.linspace(0, T, n)
    x = t / T
    L = P.L
    s = L * (10 * x**3 - 15 * x**4 + 6 * x**5)
    sd = L * (30 * x**2 - 60 * x**3 + 30 * x**4) / T
    sdd = L * (60 * x - 180 * x**2 + 120 * x**3) / T**2
    sddd = L * (60 - 360 * x + 360 * x**2) / T**3
    return t, s, sd, sdd, sddd


def seven_segment(L, vm, am, jm, n=20001):
    """Classical symmetric 7-segment jerk-limited rest-to-rest profile in s with scalar limits."""
    # reduce limits until the profile fits into L
    for _ in range(200):
        Tj = am / jm
        if vm < am * Tj:  # cannot reach am
            Tj = np.sqrt(vm / jm)
            jm * Tj
            Ta = 2 * Tj
        else:
            Ta = Tj + vm / am  # accel phase duration
        sacc = vm * Ta / 2  # symmetric accel phase distance
        if 2 * sacc <= L:
            break
        vm *= 0.95
    Tv = (L - 2 * sacc) / vm
    T = 2 * Ta + Tv
    t = np.linspace(0, T, n)
    # jerk profile
    Tc = Ta - 2 * Tj
    edges = np.cumsum([0, Tj, Tc, Tj, Tv, Tj, Tc, Tj])
    jerks = [jm, 0, -jm, 0, -jm, 0, jm]
    j = np.zeros_like(t)
    for a, b, jj in zip(edges[:-1], edges[1:], jerks, strict=False):
        j[(t >= a) & (t < b)] = jj
    dt = t[1] - t[0]
    # integrate exactly-ish (fine grid, trapezoid)
    sdd = np.concatenate([[0], np.cumsum((j[1:] + j[:-1]) / 2 * dt)])
    sd = np.concatenate([[0], np.cumsum((sdd[1:] + sdd[:-1]) / 2 * dt)])
    s = np.concatenate([[0], np.cumsum((sd[1:] + sd[:-1]) / 2 * dt)])
    fac = L / s[-1]
    s *= fac
    sd *= fac
    sdd *= fac
    j = j * fac
    return t, s, sd, sdd, j


def make_guesses(P, J, K, nojerk_sol=None):
    gs = {}
    # (a) slow feasible: quintic stretched to exact feasibility (x1.05)
    t, s, sd, sdd, sddd = scale_to_feasible(P, *quintic(P), J, margin=1.05)
    gs["slow_quintic"] = guess_from_dense(t, s, sd, sdd, K)
    # (b) 7-segment-like with nominal scalar limits (ignoring curvature; infeasible in blends)
    vm, am = P.V / P.d1max, A_LIM / P.d1max
    jm = (J if J is not None else 3e4) / P.d1max
    t, s, sd, sdd, sddd = seven_segment(P.L, vm, am, jm)
    # stretch so that it is roughly feasible in the blends too -> 'slow 7-seg'; keep nominal too
    gs["7seg_nominal"] = guess_from_dense(t, s, sd, sdd, K)
    t2, s2, sd2, sdd2, _ = scale_to_feasible(P, t, s, sd, sdd, sddd, J, margin=1.0)
    gs["7seg_feasible"] = guess_from_dense(t2, s2, sd2, sdd2, K)
    # (c) scaled no-jerk optimum
    if nojerk_sol is not None and J is not None:
        for c in (1.1, 1.4):
            gs[f"nojerk_x{c:.1f}"] = guess_from_solution(nojerk_sol, K, tscale=c)
    return gs


def fmt(r, v):
    return "T=%.6f K=%d status=%s it=%d wall=%.1fs | v=%.4f a=%.4f j=%.4f sdmin=%.2e defect=%.1e" % (
        r["T"],
        r["K"],
        r["status"],
        r["iters"],
        r["wall"],
        v["v"],
        v["a"],
        v["j"],
        v["sd_min"],
        v["defect"],
    )


def save(sol, fn):
    np.savez(fn, T=sol["T"], X=sol["X"], U=sol["U"])


def load_sol(fn):
    d = np.load(fn)
    return dict(T=float(d["T"]), X=d["X"], U=d["U"])


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--case", type=int, required=True)
    ap.add_argument("--J", type=float, default=0.0, help="0 = no jerk limit")
    ap.add_argument("--K", type=int, nargs="+", default=[150, 250, 400])
    ap.add_argument("--guesses", nargs="*", default=None)
    ap.add_argument("--hess", default="exact")
    ap.add_argument("--shrink", type=float, default=1.0)
    ap.add_argument("--log", default=None)
    a = ap.parse_args()
    J = None if a.J == 0 else a.J
    P = Path(a.case)
    tag = "c%d_J%s" % (a.case, "inf" if J is None else "%d" % J)
    nj = None
    with contextlib.suppress(Exception):
        nj = load_sol(DATA / f"sol_c{a.case}_Jinf_best.npz")
    K0 = a.K[0]
    gs = make_guesses(P, J, K0, nj)
    if a.guesses:
        gs = {k: v for k, v in gs.items() if k in a.guesses}
    records = []
    best = None
    for name, g in gs.items():
        r = build_and_solve(P, J, K0, g, hess=a.hess, shrink=a.shrink)
        v = verify(P, r, J)
        print("[%s] guess=%-14s T0=%.4f -> %s" % (tag, name, g["T"], fmt(r, v)), flush=True)
        records.append(
            dict(guess=name, K=K0, T=r["T"], status=r["status"], wall=r["wall"], iters=r["iters"], **{k: float(x) for k, x in v.items()})
        )
        if (r["ok"] or v.get("j", 0) < 1.01) and (best is None or r["T"] < best["T"]):
            best = r
            best["guess"] = name
    # refine K from the best
    chain = [best]
    for K in a.K[1:]:
        g = guess_from_solution(chain[-1], K)
        r = build_and_solve(P, J, K, g, hess=a.hess, shrink=a.shrink)
        v = verify(P, r, J)
        print("[%s] refine from K=%d -> %s" % (tag, chain[-1]["K"], fmt(r, v)), flush=True)
        records.append(
            dict(
                guess="refine({})".format(best["guess"]),
                K=K,
                T=r["T"],
                status=r["status"],
                wall=r["wall"],
                iters=r["iters"],
                **{k: float(x) for k, x in v.items()},
            )
        )
        if r["ok"]:
            chain.append(r)
    save(chain[-1], DATA / f"sol_{tag}_best.npz")
    for c in chain:
        save(c, DATA / f"sol_{tag}_K{c['K']}.npz")
    with open(a.log or DATA / ("rec_{}{}.json".format(tag, "" if a.shrink == 1 else f"_shr{a.shrink:.4f}")), "w") as f:
        json.dump(records, f, indent=1)
