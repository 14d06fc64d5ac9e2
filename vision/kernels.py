"""Compiled arithmetic of Flo's tracker (numba): the per-frame work on ten points that
numpy's small-array calls and Python's loops make slow, and the ten template
correlations over their small search windows.

Each kernel works on small arrays in place or returns new ones. Those that replaced
plain-float or numpy code keep its operations in their order: the projection and pose
fit, the match gating, the consistency test, the band tangents and `track_updates` (a
frame's own and network filter updates in one call, the same kernels in the same order
as the tracker called them one by one) give the same results to the bit; the
acquisition's candidate scores (`pattern_scores`) sum in float64 where numpy summed
float32; the Kalman bank and leave-one-out sum their small matrix products in another
order than numpy's batched products did, and agree with them to about 1e-13. The
template correlation (`match_templates`) agrees with `cv2.matchTemplate` to about 1e-5
(OpenCV correlates through the Fourier transform), the template geometry with the lens
model's closed form and the homographies' products.
`NUMBA_DISABLE_JIT=1` runs the kernels as Python, for debugging. The callers
(`vision.pattern_fit`, `vision.kalman_bank`, `vision.flo_tracker`) keep the API, check
the shapes where the kernels do not (numba does not check bounds) and hold the
explanations; tests/vision checks each kernel against filterpy, OpenCV, a numpy
reference or values worked out by hand.

Compiled on first use (`vision.jit.kernel`: about 15 s for the vision's kernels in all)
and cached where numba can write (this package's `__pycache__`, else the user's cache
folder); `warm_up` loads them when a tracker is built, not mid-episode.
"""

from __future__ import annotations

import math

import numpy as np

from vision.jit import kernel


@kernel
def project_posed(h: np.ndarray, f: float, cx: float, cy: float, k: float,
                  model: np.ndarray, px: float, py: float, th: float, pix: np.ndarray,
                  jac: np.ndarray, want_jac: bool) -> bool:
    """Model points (n, 2) at pose (px, py, th) on the plane of homography `h` to
    distorted pixels `pix` (n, 2), and with `want_jac` their Jacobians `jac` (n, 6: u
    row, v row) with respect to the pose; returns whether a point is behind the camera
    (its row is NaN). The lens model r_d (1 + k r_d^2) = r_u is inverted by two Newton
    steps from its first-order inverse."""
    c, s = math.cos(th), math.sin(th)
    inv_f = 1.0 / f
    behind = False
    for i in range(model.shape[0]):
        mx, my = model[i, 0], model[i, 1]
        rx, ry = c * mx - s * my, s * mx + c * my
        wx, wy = px + rx, py + ry
        w = h[2, 0] * wx + h[2, 1] * wy + h[2, 2]
        if w <= 1e-9:
            behind = True
            pix[i, 0] = pix[i, 1] = np.nan
            if want_jac:
                jac[i, :] = np.nan
            continue
        iw = 1.0 / w
        ix = (h[0, 0] * wx + h[0, 1] * wy + h[0, 2]) * iw
        iy = (h[1, 0] * wx + h[1, 1] * wy + h[1, 2]) * iw
        ux, uy = (ix - cx) * inv_f, (iy - cy) * inv_f
        ru2 = ux * ux + uy * uy
        sc = 1.0 - k * ru2                     # r_d / r_u
        for _ in range(2):
            s2 = sc * sc * ru2
            sc -= (sc * (1.0 + k * s2) - 1.0) / (1.0 + 3.0 * k * s2)
        dx, dy = ux * sc, uy * sc
        pix[i, 0] = dx * f + cx
        pix[i, 1] = dy * f + cy
        if not want_jac:
            continue
        # d(ideal)/d(plane) of the homography, then d(distorted)/d(ideal): the inverse
        # of the lens model's (1 + k r^2) I + 2 k d d'
        a00, a01 = (h[0, 0] - ix * h[2, 0]) * iw, (h[0, 1] - ix * h[2, 1]) * iw
        a10, a11 = (h[1, 0] - iy * h[2, 0]) * iw, (h[1, 1] - iy * h[2, 1]) * iw
        r2 = dx * dx + dy * dy
        a = 1.0 + k * r2
        coef = 2.0 * k / (a + 2.0 * k * r2)
        d00, d01 = (1.0 - coef * dx * dx) / a, -coef * dx * dy / a
        d11 = (1.0 - coef * dy * dy) / a
        j00, j01 = d00 * a00 + d01 * a10, d00 * a01 + d01 * a11
        j10, j11 = d01 * a00 + d11 * a10, d01 * a01 + d11 * a11
        jac[i, 0], jac[i, 1], jac[i, 2] = j00, j01, j01 * rx - j00 * ry
        jac[i, 3], jac[i, 4], jac[i, 5] = j10, j11, j11 * rx - j10 * ry
    return behind


@kernel
def _normal(rows: np.ndarray, w: np.ndarray, out: np.ndarray) -> None:
    """out (9,) = sum_i J_i' W_i J_i, row by row, of Jacobian rows (n, 6) and
    information matrices w (n, 4: w00, w01, w10, w11)."""
    out[:] = 0.0
    for i in range(rows.shape[0]):
        a0, a1, a2, b0, b1, b2 = rows[i, 0], rows[i, 1], rows[i, 2], rows[i, 3], \
            rows[i, 4], rows[i, 5]
        w00, w01, w10, w11 = w[i, 0], w[i, 1], w[i, 2], w[i, 3]
        # J' W: column u (p) and column v (q) of the 3 x 2 product
        p0, p1, p2 = a0 * w00 + b0 * w10, a1 * w00 + b1 * w10, a2 * w00 + b2 * w10
        q0, q1, q2 = a0 * w01 + b0 * w11, a1 * w01 + b1 * w11, a2 * w01 + b2 * w11
        out[0] += p0 * a0 + q0 * b0
        out[1] += p0 * a1 + q0 * b1
        out[2] += p0 * a2 + q0 * b2
        out[3] += p1 * a0 + q1 * b0
        out[4] += p1 * a1 + q1 * b1
        out[5] += p1 * a2 + q1 * b2
        out[6] += p2 * a0 + q2 * b0
        out[7] += p2 * a1 + q2 * b1
        out[8] += p2 * a2 + q2 * b2


@kernel
def gauss_newton(h: np.ndarray, f: float, cx: float, cy: float, k: float,
                 model: np.ndarray, pose: np.ndarray, pixels: np.ndarray, info: np.ndarray,
                 iterations: int, tol: float, chord: np.ndarray, use_chord: bool
                 ) -> tuple[bool, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The pose fit of `pattern_fit.fit_in_image`: (ok, pose (3,), pixels (n, 2),
    Jacobian rows (n, 6), normal matrix (9,)); ok is False when a point is behind the
    camera or the normal matrix is (near) singular. NaN pixels count as 0 (their
    information is zero). With `use_chord`, the Jacobian `chord` (n, 6) serves every
    iteration."""
    n = model.shape[0]
    w = info.reshape(n, 4)
    pred = np.empty((n, 2))
    rows = np.empty((n, 6))
    normal = np.zeros(9)
    x = pose.copy()
    target = np.where(pixels == pixels, pixels, 0.0)
    if use_chord:
        rows[:] = chord
        _normal(rows, w, normal)
    for it in range(iterations + 1):
        if project_posed(h, f, cx, cy, k, model, x[0], x[1], x[2], pred, rows,
                         not use_chord):
            return False, x, pred, rows, normal
        if not use_chord:
            _normal(rows, w, normal)
        if it == iterations:
            break
        g0 = g1 = g2 = 0.0                     # sum J' W r
        for i in range(n):
            ru, rv = target[i, 0] - pred[i, 0], target[i, 1] - pred[i, 1]
            wu, wv = w[i, 0] * ru + w[i, 1] * rv, w[i, 2] * ru + w[i, 3] * rv
            g0 += rows[i, 0] * wu + rows[i, 3] * wv
            g1 += rows[i, 1] * wu + rows[i, 4] * wv
            g2 += rows[i, 2] * wu + rows[i, 5] * wv
        # the 3 x 3 solve by Cramer's rule
        a00, a01, a02, a10, a11, a12, a20, a21, a22 = normal[0], normal[1], normal[2], \
            normal[3], normal[4], normal[5], normal[6], normal[7], normal[8]
        c0 = a11 * a22 - a12 * a21
        c1 = a12 * a20 - a10 * a22
        c2 = a10 * a21 - a11 * a20
        det = a00 * c0 + a01 * c1 + a02 * c2
        if abs(det) < 1e-9:
            return False, x, pred, rows, normal
        s0 = (g0 * c0 + a01 * (a12 * g2 - g1 * a22) + a02 * (g1 * a21 - a11 * g2)) / det
        s1 = (a00 * (g1 * a22 - a12 * g2) + g0 * c1 + a02 * (a10 * g2 - g1 * a20)) / det
        s2 = (a00 * (a11 * g2 - g1 * a21) + a01 * (g1 * a20 - a10 * g2) + g0 * c2) / det
        x[0] += s0
        x[1] += s1
        x[2] += s2
        if abs(s0) + abs(s1) + abs(s2) < tol:
            # the last linearisation serves: the step was tiny
            for i in range(n):
                u = pred[i, 0] + rows[i, 0] * s0 + rows[i, 1] * s1 + rows[i, 2] * s2
                v = pred[i, 1] + rows[i, 3] * s0 + rows[i, 4] * s1 + rows[i, 5] * s2
                pred[i, 0], pred[i, 1] = u, v
            break
    return True, x, pred, rows, normal


@kernel
def leave_one_out(jac: np.ndarray, info: np.ndarray, residual: np.ndarray,
                  fit_pixels: np.ndarray, normal: np.ndarray, floor_px2: float
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """`pattern_fit.leave_one_out` of a fit's Jacobians (n, 2, 3), information (n, 2,
    2), residuals (n, 2), pixels (n, 2) and normal matrix (3, 3): one Gauss-Newton step
    from the fit with point i's own term taken out, for every i."""
    n = jac.shape[0]
    jw = np.empty((n, 3, 2))                   # J' W
    b_all = np.zeros(3)
    own_b = np.empty((n, 3))
    for i in range(n):
        for a in range(3):
            for c in range(2):
                jw[i, a, c] = jac[i, 0, a] * info[i, 0, c] + jac[i, 1, a] * info[i, 1, c]
            own_b[i, a] = jw[i, a, 0] * residual[i, 0] + jw[i, a, 1] * residual[i, 1]
            b_all[a] += own_b[i, a]
    z = np.empty((n, 2))
    cov = np.empty((n, 2, 2))
    ok = np.empty(n, dtype=np.bool_)
    m = np.empty((3, 3))
    inv = np.empty((3, 3))
    for i in range(n):
        for a in range(3):
            for c in range(3):
                m[a, c] = normal[a, c] - (jw[i, a, 0] * jac[i, 0, c] + jw[i, a, 1] * jac[i, 1, c])
        inv[0, 0] = m[1, 1] * m[2, 2] - m[1, 2] * m[2, 1]
        inv[0, 1] = m[0, 2] * m[2, 1] - m[0, 1] * m[2, 2]
        inv[0, 2] = m[0, 1] * m[1, 2] - m[0, 2] * m[1, 1]
        inv[1, 0] = m[1, 2] * m[2, 0] - m[1, 0] * m[2, 2]
        inv[1, 1] = m[0, 0] * m[2, 2] - m[0, 2] * m[2, 0]
        inv[1, 2] = m[0, 2] * m[1, 0] - m[0, 0] * m[1, 2]
        inv[2, 0] = m[1, 0] * m[2, 1] - m[1, 1] * m[2, 0]
        inv[2, 1] = m[0, 1] * m[2, 0] - m[0, 0] * m[2, 1]
        inv[2, 2] = m[0, 0] * m[1, 1] - m[0, 1] * m[1, 0]
        det = m[0, 0] * inv[0, 0] + m[0, 1] * inv[1, 0] + m[0, 2] * inv[2, 0]
        ok[i] = abs(det) > 1e-9
        if ok[i]:
            for a in range(3):
                for c in range(3):
                    inv[a, c] /= det
        else:                                   # the others do not fix the pose
            inv[:] = 0.0
            for a in range(3):
                inv[a, a] = 1.0
        delta = np.empty(3)
        for a in range(3):
            delta[a] = (inv[a, 0] * (b_all[0] - own_b[i, 0]) + inv[a, 1] * (b_all[1] - own_b[i, 1])
                        + inv[a, 2] * (b_all[2] - own_b[i, 2]))
        for r in range(2):
            z[i, r] = fit_pixels[i, r] + (jac[i, r, 0] * delta[0] + jac[i, r, 1] * delta[1]
                                          + jac[i, r, 2] * delta[2])
            for c in range(2):
                acc = 0.0
                for a in range(3):
                    acc += jac[i, r, a] * (inv[a, 0] * jac[i, c, 0] + inv[a, 1] * jac[i, c, 1]
                                           + inv[a, 2] * jac[i, c, 2])
                cov[i, r, c] = acc + (floor_px2 if r == c else 0.0)
    return z, cov, ok


@kernel
def _congruence(a: np.ndarray, p: np.ndarray, tmp: np.ndarray) -> None:
    """p = a p a' in place (square matrices; `tmp` holds a p)."""
    d = p.shape[0]
    for r in range(d):
        for c in range(d):
            acc = 0.0
            for j in range(d):
                acc += a[r, j] * p[j, c]
            tmp[r, c] = acc
    for r in range(d):
        for c in range(d):
            acc = 0.0
            for j in range(d):
                acc += tmp[r, j] * a[c, j]
            p[r, c] = acc


@kernel
def kalman_predict(x: np.ndarray, p: np.ndarray, f: np.ndarray, q: np.ndarray) -> None:
    """x = F x, P = F P F' + Q for every filter of a bank (x (n, 4), P (n, 4, 4)), in
    place."""
    n, d = x.shape
    xi = np.empty(d)
    fp = np.empty((d, d))
    for i in range(n):
        for a in range(d):
            acc = 0.0
            for b in range(d):
                acc += f[a, b] * x[i, b]
            xi[a] = acc
        x[i, :] = xi
        _congruence(f, p[i], fp)
        for a in range(d):
            for b in range(d):
                p[i, a, b] += q[a, b]


@kernel
def kalman_update(x: np.ndarray, p: np.ndarray, z: np.ndarray, r: np.ndarray,
                  use: np.ndarray) -> None:
    """The filters `use` of a bank (x (n, 4), P (n, 4, 4)) updated in place by position
    measurements z (n, 2) of covariances r (n, 2, 2) (H = [I 0]), with the Joseph form
    (I - K H) P (I - K H)' + K R K' of filterpy's `KalmanFilter.update`."""
    n, d = x.shape
    k = np.empty((d, 2))
    ikh = np.empty((d, d))
    t = np.empty((d, d))
    kr = np.empty((d, 2))
    for i in range(n):
        if not use[i]:
            continue
        s00, s01 = p[i, 0, 0] + r[i, 0, 0], p[i, 0, 1] + r[i, 0, 1]
        s10, s11 = p[i, 1, 0] + r[i, 1, 0], p[i, 1, 1] + r[i, 1, 1]
        inv_det = 1.0 / (s00 * s11 - s01 * s10)
        i00, i01, i10, i11 = s11 * inv_det, -s01 * inv_det, -s10 * inv_det, s00 * inv_det
        for a in range(d):                     # K = P H' S^-1
            k[a, 0] = p[i, a, 0] * i00 + p[i, a, 1] * i10
            k[a, 1] = p[i, a, 0] * i01 + p[i, a, 1] * i11
        y0, y1 = z[i, 0] - x[i, 0], z[i, 1] - x[i, 1]
        for a in range(d):
            x[i, a] += k[a, 0] * y0 + k[a, 1] * y1
        for a in range(d):
            for b in range(d):
                ikh[a, b] = (1.0 if a == b else 0.0) - (k[a, b] if b < 2 else 0.0)
        for a in range(d):
            kr[a, 0] = k[a, 0] * r[i, 0, 0] + k[a, 1] * r[i, 1, 0]
            kr[a, 1] = k[a, 0] * r[i, 0, 1] + k[a, 1] * r[i, 1, 1]
        _congruence(ikh, p[i], t)              # (I - K H) P (I - K H)'
        for a in range(d):                     # ... + K R K'
            for b in range(d):
                p[i, a, b] += kr[a, 0] * k[b, 0] + kr[a, 1] * k[b, 1]


@kernel
def image_tangents(tangents: np.ndarray, jac: np.ndarray, heading: float) -> np.ndarray:
    """Unit image directions (n, 2) of the model's band directions `tangents` (n, 2;
    zero for corners), turned by `heading` and taken through each point's
    plane-to-pixel Jacobian (the first two columns of `jac`, n x 2 x 3)."""
    c, s = math.cos(heading), math.sin(heading)
    out = np.zeros((tangents.shape[0], 2))
    for i in range(tangents.shape[0]):
        tx, ty = tangents[i, 0], tangents[i, 1]
        ax, ay = tx * c - ty * s, tx * s + ty * c
        dx = jac[i, 0, 0] * ax + jac[i, 0, 1] * ay
        dy = jac[i, 1, 0] * ax + jac[i, 1, 1] * ay
        norm = math.sqrt(dx * dx + dy * dy)
        if norm > 1e-9:
            out[i, 0], out[i, 1] = dx / norm, dy / norm
    return out


@kernel
def gate_matches(meas: np.ndarray, pred: np.ndarray, t: np.ndarray, scores: np.ndarray,
                 min_score: float, gate_px: float, own_var: float, along_var: float
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Each template's match against its prediction: the measurement it gives its filter
    (n, 2: the match across the band `t`, the prediction along it), that measurement's
    covariance (n, 2, 2: `own_var` across, `along_var` along), and whether it is a
    candidate (n,: strong, found, and within `gate_px` across the band). A corner
    (t = 0) is measured whole, with `own_var` both ways."""
    n = meas.shape[0]
    z = np.empty((n, 2))
    r = np.empty((n, 2, 2))
    candidate = np.zeros(n, dtype=np.bool_)
    for i in range(n):
        t0, t1 = t[i, 0], t[i, 1]
        e0, e1 = meas[i, 0] - pred[i, 0], meas[i, 1] - pred[i, 1]
        found = e0 == e0 and e1 == e1
        if not found:
            e0 = e1 = 1e9                 # unmatched: never gated in
        along = e0 * t0 + e1 * t1
        c0, c1 = e0 - along * t0, e1 - along * t1
        candidate[i] = scores[i] >= min_score and found and math.hypot(c0, c1) <= gate_px
        z[i, 0], z[i, 1] = pred[i, 0] + c0, pred[i, 1] + c1
        extra = along_var - own_var            # own_var I + extra t t'
        r[i, 0, 0] = own_var + extra * (t0 * t0)
        r[i, 0, 1] = r[i, 1, 0] = extra * (t0 * t1)
        r[i, 1, 1] = own_var + extra * (t1 * t1)
    return z, r, candidate


@kernel
def consistent_matches(h: np.ndarray, f: float, cx: float, cy: float, k: float,
                       model: np.ndarray, pose: np.ndarray, meas: np.ndarray,
                       candidate: np.ndarray, scores: np.ndarray, t: np.ndarray,
                       chord: np.ndarray, weak: float, iterations: int, within_px: float,
                       min_points: int) -> tuple[np.ndarray, np.ndarray]:
    """`FloTracker._consistent`: the candidates that agree with one pose of the rigid
    pattern, and that pose (3,). The pose is fitted to them in the image (chord
    `gauss_newton`), sides across the band only, each weighted by ((score - weak) /
    (1 - weak))^2 clipped to [0, 1]; those more than `within_px` off it (across the
    band) are dropped and the pose fitted again, at most twice. `meas` has no NaN."""
    n = meas.shape[0]
    keep = candidate.copy()
    if candidate.sum() <= min_points:
        return keep, pose
    nn = np.empty((n, 2, 2))                 # across-band projectors
    base = np.empty((n, 2, 2))
    for i in range(n):
        t0, t1 = t[i, 0], t[i, 1]
        nn[i, 0, 0], nn[i, 0, 1] = 1.0 - t0 * t0, -t0 * t1
        nn[i, 1, 0], nn[i, 1, 1] = -t1 * t0, 1.0 - t1 * t1
        wgt = min(max((scores[i] - weak) / (1.0 - weak), 0.0), 1.0)
        wgt = wgt * wgt
        for a in range(2):
            for b in range(2):
                base[i, a, b] = (nn[i, a, b] + (1e-3 if a == b else 0.0)) * wgt
    info = np.empty((n, 2, 2))
    now = keep.copy()
    for _ in range(2):
        for i in range(n):
            info[i] = base[i] * (1.0 if keep[i] else 0.0)
        ok, x, pix, _, _ = gauss_newton(h, f, cx, cy, k, model, pose, meas, info,
                                        iterations, 1e-4, chord, True)
        if not ok:
            return keep, pose
        pose = x
        for i in range(n):
            r0, r1 = meas[i, 0] - pix[i, 0], meas[i, 1] - pix[i, 1]
            d0 = nn[i, 0, 0] * r0 + nn[i, 0, 1] * r1
            d1 = nn[i, 1, 0] * r0 + nn[i, 1, 1] * r1
            now[i] = candidate[i] and math.hypot(d0, d1) <= within_px
        if (now == keep).all() or now.sum() < min_points:
            return now, pose
        keep = now.copy()
    return keep, pose


@kernel
def track_updates(x: np.ndarray, p: np.ndarray, meas: np.ndarray, scores: np.ndarray,
                  chord: np.ndarray, pose: np.ndarray, tangents: np.ndarray, h: np.ndarray,
                  f: float, cx: float, cy: float, k: float, model: np.ndarray,
                  min_score: float, gate_px: float, own_var: float, along_var: float,
                  weak: float, consistent_iterations: int, consistent_px: float,
                  min_points: int, fit_iterations: int, tol: float, floor_px2: float
                  ) -> tuple[np.ndarray, bool, np.ndarray, np.ndarray]:
    """One frame's filter updates of Flo's tracker (`FloTracker._step` after the
    matching), on the bank (x, P) in place, in one call: the band tangents at `pose`
    (through the first fit's Jacobian rows `chord`), each match gated
    (`gate_matches`), the consistent ones (`consistent_matches`) updating their own
    filters, then the network's update: the pose fitted to all ten filters
    (`gauss_newton`, from the consistent matches' pose, weighted by the filters'
    `position_information`) and each filter updated by where the other nine put it
    (`leave_one_out`). The same kernels in the same order as the tracker's methods
    called them one by one, so the same results to the bit.

    Returns the matches used (n,), whether the network's fit held, and that fit's pose
    (3,) and pixels (n, 2)."""
    n = x.shape[0]
    t = image_tangents(tangents, chord.reshape(n, 2, 3), pose[2])
    z, r, candidate = gate_matches(meas, x[:, :2].copy(), t, scores, min_score, gate_px,
                                   own_var, along_var)
    found = np.where(meas == meas, meas, 0.0)
    matched, consistent = consistent_matches(h, f, cx, cy, k, model, pose, found, candidate,
                                             scores, t, chord, weak, consistent_iterations,
                                             consistent_px, min_points)
    kalman_update(x, p, z, r, matched)
    info = position_information(p)
    positions = x[:, :2].copy()
    ok, fit, pixels, rows, normal = gauss_newton(h, f, cx, cy, k, model, consistent.copy(),
                                                 positions, info, fit_iterations, tol,
                                                 np.zeros((0, 6)), False)
    if not ok:
        return matched, False, fit, pixels
    residual = np.where(positions == positions, positions, 0.0) - pixels
    z2, cov, fixed = leave_one_out(rows.reshape(n, 2, 3), info, residual, pixels,
                                   normal.reshape(3, 3), floor_px2)
    kalman_update(x, p, z2, cov, fixed)
    return matched, True, fit, pixels


_WARM = False


@kernel
def match_templates(image: np.ndarray, templates: np.ndarray, centres: np.ndarray,
                    usable: np.ndarray, half_w: int, half_h: int, search: np.ndarray,
                    meas: np.ndarray, scores: np.ndarray) -> None:
    """Each template i (n, 2 half_h + 1, 2 half_w + 1) correlated with `image` over the
    window of +-`search[i]` px about its centre `centres[i]` (integer u, v), the window
    cut to the image: `scores[i]` is the best normalised correlation coefficient
    (OpenCV's TM_CCOEFF_NORMED; 0 for a flat window, as there; the first best in row
    order, as `cv2.minMaxLoc` takes it) and `meas[i]` (u, v) where it lies, refined by a
    parabola through its neighbours along each axis. Templates not `usable`, or whose
    centre does not leave them whole in the image, get NaN and 0.

    The correlation of the zero-mean template runs in float32 (numba vectorises it);
    the window sums for the normalisation come from integral images in float64.
    `cv2.matchTemplate` takes the Fourier path whatever the size, about 15 us a call
    however small the window; this is 4-5 us for a +-5 px window."""
    rows, cols = image.shape
    h, w = 2 * half_h + 1, 2 * half_w + 1
    n = templates.shape[0]
    if (templates.shape[1] != h or templates.shape[2] != w or centres.shape[0] != n
            or usable.shape[0] != n or search.shape[0] != n or meas.shape[0] != n
            or scores.shape[0] != n or centres.shape[1] != 2 or meas.shape[1] != 2):
        raise ValueError("match_templates: the arrays' shapes disagree")
    n_pix = h * w
    side = 2 * search.max() + 1
    size = (side + h) * (side + w)
    win = np.empty(size, np.float32)
    acc = np.empty(size, np.float32)
    res = np.empty((side, side))
    s1 = np.empty((side + h, side + w))
    s2 = np.empty((side + h, side + w))
    zero = np.empty((h, w), np.float32)
    for i in range(n):
        cu, cv = centres[i, 0], centres[i, 1]
        meas[i, 0] = meas[i, 1] = np.nan
        scores[i] = 0.0
        if not (usable[i] and half_w <= cu < cols - half_w and half_h <= cv < rows - half_h):
            continue
        sr = search[i]
        x0, y0 = max(cu - half_w - sr, 0), max(cv - half_h - sr, 0)
        x1, y1 = min(cu + half_w + sr + 1, cols), min(cv + half_h + sr + 1, rows)
        wh, ww = y1 - y0, x1 - x0
        rh, rw = wh - h + 1, ww - w + 1
        mean = 0.0
        for a in range(h):
            for b in range(w):
                mean += templates[i, a, b]
        mean /= n_pix
        t2 = 0.0
        for a in range(h):
            for b in range(w):
                z = templates[i, a, b] - mean
                zero[a, b] = z
                t2 += z * z
        # the window as one row, so that each template pixel's products are one long
        # loop over it (the columns past the last position are worked out and dropped)
        for y in range(wh):
            win[y * ww:(y + 1) * ww] = image[y0 + y, x0:x1]
        n_acc = (rh - 1) * ww + rw
        _correlate(win, zero, ww, n_acc, acc[:n_acc])
        # integral images of the window's values and squares
        for x in range(ww + 1):
            s1[0, x] = s2[0, x] = 0.0
        for y in range(wh):
            r1 = r2 = 0.0
            s1[y + 1, 0] = s2[y + 1, 0] = 0.0
            for x in range(ww):
                v = np.float64(win[y * ww + x])
                r1 += v
                r2 += v * v
                s1[y + 1, x + 1] = s1[y, x + 1] + r1
                s2[y + 1, x + 1] = s2[y, x + 1] + r2
        best, bx, by = -math.inf, 0, 0
        for y in range(rh):
            for x in range(rw):
                sw = s1[y + h, x + w] - s1[y, x + w] - s1[y + h, x] + s1[y, x]
                sq = s2[y + h, x + w] - s2[y, x + w] - s2[y + h, x] + s2[y, x]
                var = sq - sw * sw / n_pix
                # a flat window's variance is rounding noise: no correlation (as OpenCV)
                t = math.sqrt(var * t2) if var > 1e-10 * sq else 0.0
                # |c| <= t but for rounding (Cauchy-Schwarz)
                c = min(max(np.float64(acc[y * ww + x]) / t, -1.0), 1.0) if t > 0.0 else 0.0
                res[y, x] = c
                if c > best:
                    best, bx, by = c, x, y
        scores[i] = best
        du = dv = 0.0
        if 0 < bx < rw - 1:
            l, m, r = res[by, bx - 1], res[by, bx], res[by, bx + 1]
            den = l - 2.0 * m + r
            if abs(den) > 1e-9:
                du = 0.5 * (l - r) / den
        if 0 < by < rh - 1:
            l, m, r = res[by - 1, bx], res[by, bx], res[by + 1, bx]
            den = l - 2.0 * m + r
            if abs(den) > 1e-9:
                dv = 0.5 * (l - r) / den
        meas[i, 0] = x0 + half_w + bx + du
        meas[i, 1] = y0 + half_h + by + dv


@kernel
def _correlate(win: np.ndarray, zero: np.ndarray, ww: int, n_acc: int, out: np.ndarray
               ) -> None:
    """out[k] = sum over (a, b) of zero[a, b] win[a ww + b + k], added in row order of
    (a, b) (so rounding is that of one product at a time), five template pixels a pass
    over `out`: a pass loads and stores `out` once, not five times (~1.4x faster)."""
    h, w = zero.shape
    out[:] = 0.0
    for a in range(h):
        b = 0
        while b + 5 <= w:
            z0, z1, z2 = zero[a, b], zero[a, b + 1], zero[a, b + 2]
            z3, z4 = zero[a, b + 3], zero[a, b + 4]
            o = a * ww + b
            # slices: no index checks, so numba vectorises
            s0, s1, s2 = win[o:o + n_acc], win[o + 1:o + 1 + n_acc], win[o + 2:o + 2 + n_acc]
            s3, s4 = win[o + 3:o + 3 + n_acc], win[o + 4:o + 4 + n_acc]
            for k in range(n_acc):
                t = out[k]
                t += z0 * s0[k]
                t += z1 * s1[k]
                t += z2 * s2[k]
                t += z3 * s3[k]
                t += z4 * s4[k]
                out[k] = t
            b += 5
        while b < w:
            z = zero[a, b]
            src = win[a * ww + b:a * ww + b + n_acc]
            for k in range(n_acc):
                out[k] += z * src[k]
            b += 1


@kernel
def pattern_scores(roi: np.ndarray, values: np.ndarray, mids: np.ndarray,
                   heads: np.ndarray, codes: np.ndarray, table_w: int, table_h: int,
                   centre_col: float, centre_row: float, inv_res: float, min_pixels: int,
                   out: np.ndarray) -> None:
    """Flo's acquisition (`flo_acquire.PatternFinder._scores`): for each candidate pose j
    (board centre `mids[j]`, heading `heads[j]`), the Pearson correlation of the frame
    with the black-and-white pattern model over the frame's pixels the board covers,
    sign flipped (black is dark), or -1 where fewer than `min_pixels` are on it.

    `roi` holds each pixel's plane point as (x, y, 1) rows, `values` its grey level as
    (v, v^2, 1) rows (float32); `codes` is the pattern's texel table (`table_w` x
    `table_h`, 0 off the board, 1 white, 2 black) with the board's centre at texel
    (`centre_col`, `centre_row`), `inv_res` texels per metre. A pixel's texel comes from
    the candidate's affine map in float32, truncated after clipping onto the table, as
    numpy's products did; the sums are in float64 (numpy's float32 products rounded
    them, to about 1e-6)."""
    m, n = roi.shape[0], heads.shape[0]
    if (values.shape[0] != m or roi.shape[1] < 2 or values.shape[1] < 2
            or mids.shape[0] != n or out.shape[0] != n
            or codes.shape[0] != table_w * table_h):
        raise ValueError("pattern_scores: the arrays' shapes disagree")
    top_col, top_row = np.float32(table_w - 1), np.float32(table_h - 1)
    zero = np.float32(0.0)
    for j in range(n):
        c, s = math.cos(heads[j]), math.sin(heads[j])
        mx, my = mids[j, 0], mids[j, 1]
        # texel column (c (x - mx) + s (y - my)) / res + centre; row centre - (c (y - my)
        # - s (x - mx)) / res
        a0, a1 = np.float32(c * inv_res), np.float32(s * inv_res)
        a2 = np.float32(centre_col - (c * mx + s * my) * inv_res)
        b0, b1 = np.float32(s * inv_res), np.float32(-c * inv_res)
        b2 = np.float32(centre_row + (c * my - s * mx) * inv_res)
        si = sii = cnt = sb = nb = 0.0
        for i in range(m):
            x, y = roi[i, 0], roi[i, 1]
            col = min(max(x * a0 + y * a1 + a2, zero), top_col)
            row = min(max(x * b0 + y * b1 + b2, zero), top_row)
            code = codes[int(row) * table_w + int(col)]
            if code == 0:
                continue
            v = np.float64(values[i, 0])
            si += v
            sii += np.float64(values[i, 1])
            cnt += 1.0
            if code == 2:
                sb += v
                nb += 1.0
        if cnt < min_pixels:
            out[j] = -1.0
            continue
        # model: 1 on black, 0 on white (the correlation is the same for any two levels)
        cov = sb - nb * si / cnt
        vm = nb - nb * nb / cnt
        vi = sii - si * si / cnt
        out[j] = -cov / math.sqrt(max(vm * vi, 1e-12))


@kernel
def template_sample_points(centres: np.ndarray, half_w: int, half_h: int, cx: float,
                           cy: float, k_over_f2: float, ideal: np.ndarray, box: np.ndarray
                           ) -> None:
    """Where the pixels of the templates about `centres` (n, 2: distorted, u v) lie in
    the ideal image: `ideal` (n (2 half_h + 1), 2 half_w + 1, 2; float32, a
    `cv2.remap` map) by the lens model's closed form (`CameraModel.undistort`), and
    `box` (4: x0, y0, x1, y1, int) the ideal pixels that hold them and their
    interpolation's neighbours, 2 px to spare; `ideal` is then made relative to
    (x0, y0)."""
    h, w = 2 * half_h + 1, 2 * half_w + 1
    if ideal.shape[0] != centres.shape[0] * h or ideal.shape[1] != w or box.shape[0] != 4:
        raise ValueError("template_sample_points: the arrays' shapes disagree")
    lo_x = lo_y = math.inf
    hi_x = hi_y = -math.inf
    for i in range(centres.shape[0]):
        for a in range(h):
            ey = centres[i, 1] + (a - half_h) - cy
            for b in range(w):
                ex = centres[i, 0] + (b - half_w) - cx
                g = 1.0 + k_over_f2 * (ex * ex + ey * ey)
                ux, uy = ex * g + cx, ey * g + cy
                ideal[i * h + a, b, 0], ideal[i * h + a, b, 1] = ux, uy
                lo_x, hi_x = min(lo_x, ux), max(hi_x, ux)
                lo_y, hi_y = min(lo_y, uy), max(hi_y, uy)
    x0, y0 = math.floor(lo_x) - 2, math.floor(lo_y) - 2
    box[0], box[1] = x0, y0
    box[2], box[3] = math.ceil(hi_x) + 3, math.ceil(hi_y) + 3
    for r in range(ideal.shape[0]):
        for b in range(w):
            ideal[r, b, 0] -= x0
            ideal[r, b, 1] -= y0


@kernel
def flo_patch_geometry(x: float, y: float, heading: float, x0: float, y0: float,
                       plane_top: np.ndarray, plane_floor: np.ndarray, outline: np.ndarray,
                       scale: float, ring: np.ndarray, top: np.ndarray) -> None:
    """Flo at (x, y, heading) drawn into the ideal image's patch from (x0, y0): `top`
    (3, 3) the homography of Flo's frame on its top's plane into the patch, and `ring`
    (2 k, 2; int32, fixed point `scale`) its `outline` (k, 2, Flo's frame) on its top
    and on the floor, rounded as the renderer rounds a prism's vertices. `plane_top`
    and `plane_floor` take those planes' points (camera at the origin) to ideal pixels."""
    k = outline.shape[0]
    if ring.shape[0] != 2 * k or ring.shape[1] != 2 or top.shape[0] != 3 or top.shape[1] != 3:
        raise ValueError("flo_patch_geometry: the arrays' shapes disagree")
    c, s = math.cos(heading), math.sin(heading)
    for layer in range(2):
        hm = plane_top if layer == 0 else plane_floor
        # move @ hm @ flo, with flo = [[c, -s, x], [s, c, y], [0, 0, 1]] and move the shift
        # by (-x0, -y0)
        m = np.empty((3, 3))
        for r in range(3):
            a0, a1, a2 = hm[r, 0], hm[r, 1], hm[r, 2]
            m[r, 0] = a0 * c + a1 * s
            m[r, 1] = a1 * c - a0 * s
            m[r, 2] = a0 * x + a1 * y + a2
        for col in range(3):
            m[0, col] -= x0 * m[2, col]
            m[1, col] -= y0 * m[2, col]
        if layer == 0:
            top[:, :] = m
        for i in range(k):
            ox, oy = outline[i, 0], outline[i, 1]
            w = m[2, 0] * ox + m[2, 1] * oy + m[2, 2]
            u = (m[0, 0] * ox + m[0, 1] * oy + m[0, 2]) / w
            v = (m[1, 0] * ox + m[1, 1] * oy + m[1, 2]) / w
            ring[layer * k + i, 0] = np.int32(np.rint(u * scale))
            ring[layer * k + i, 1] = np.int32(np.rint(v * scale))


@kernel
def image_blocks(half: np.ndarray, block: int, out: np.ndarray) -> None:
    """The image `half` as its `block` x `block` blocks, one row each (rows * cols,
    block * block: block by block along the rows of blocks, each row by row), for the
    free-space matrix product; `out` is (rows * cols, block * block) with rows, cols
    the whole blocks that fit."""
    rows, cols = half.shape[0] // block, half.shape[1] // block
    if out.shape[0] != rows * cols or out.shape[1] != block * block:
        raise ValueError("image_blocks: the arrays' shapes disagree")
    for br in range(rows):
        for bc in range(cols):
            o = out[br * cols + bc]
            for y in range(block):
                src = half[br * block + y, bc * block:(bc + 1) * block]
                for x in range(block):
                    o[y * block + x] = src[x]


@kernel
def window_stats(planes: np.ndarray, bsq: np.ndarray, rows: int, cols: int, k: int,
                 n_pix: int, dots: np.ndarray, means: np.ndarray, sq: np.ndarray,
                 ratio: np.ndarray, flattest: np.ndarray) -> None:
    """The free-space windows from their blocks: `planes` (rows * cols, 4 k + 1) is each
    block's product with the templates' four quarters and a row of ones (its sum),
    `bsq` (rows * cols) its squared norm. A window is the 2 x 2 blocks from (r, c):
    `dots` (k, cells) its product with each template (quarter 0 from the top left
    block, 1 top right, 2 bottom left, 3 bottom right), `sq` its squared norm, `means`
    its mean, `ratio` its contrast std / mean and `flattest` the least contrast of its
    four blocks, cells = (rows - 1) (cols - 1), all in float32 and summed in the order
    numpy summed the shifted planes."""
    cw = cols - 1
    cells = (rows - 1) * cw
    if (planes.shape[0] != rows * cols or planes.shape[1] != 4 * k + 1
            or bsq.shape[0] != rows * cols or dots.shape[0] != k or dots.shape[1] != cells
            or means.shape[0] != cells or sq.shape[0] != cells or ratio.shape[0] != cells
            or flattest.shape[0] != cells):
        raise ValueError("window_stats: the arrays' shapes disagree")
    inv_n = np.float32(1.0 / n_pix)
    inv_b = np.float32(4.0 / n_pix)
    tiny = np.float32(1e-6)
    zero = np.float32(0.0)
    s = 4 * k
    block_ratio = np.empty(rows * cols, np.float32)
    for b in range(rows * cols):
        bm = planes[b, s] * inv_b
        block_ratio[b] = np.sqrt(max(bsq[b] * inv_b - bm * bm, zero)) / max(bm, tiny)
    for r in range(rows - 1):
        for c in range(cw):
            i = r * cw + c
            tl, tr = r * cols + c, r * cols + c + 1
            bl, br = tl + cols, tr + cols
            for t in range(k):
                dots[t, i] = ((planes[tl, t] + planes[tr, k + t]) + planes[bl, 2 * k + t]) \
                    + planes[br, 3 * k + t]
            total = ((planes[tl, s] + planes[tr, s]) + planes[bl, s]) + planes[br, s]
            q = ((bsq[tl] + bsq[tr]) + bsq[bl]) + bsq[br]
            m = total * inv_n
            sq[i] = q
            means[i] = m
            std = np.sqrt(max(q * inv_n - m * m, zero))
            ratio[i] = std / max(m, tiny)
            flattest[i] = min(min(block_ratio[tl], block_ratio[tr]),
                              min(block_ratio[bl], block_ratio[br]))


@kernel
def position_information(p: np.ndarray) -> np.ndarray:
    """The inverses (n, 2, 2) of the filters' position covariances, the top left 2 x 2
    of each covariance `p` (n, 4, 4), in closed form (never singular)."""
    n = p.shape[0]
    if p.shape[1] < 2 or p.shape[2] < 2:
        raise ValueError("position_information: the arrays' shapes disagree")
    out = np.empty((n, 2, 2))
    for i in range(n):
        a, b, c, d = p[i, 0, 0], p[i, 0, 1], p[i, 1, 0], p[i, 1, 1]
        det = a * d - b * c
        out[i, 0, 0], out[i, 0, 1] = d / det, -b / det
        out[i, 1, 0], out[i, 1, 1] = -c / det, a / det
    return out


def warm_up() -> None:
    """Compile (or load from the cache) every kernel for the argument types the vision
    passes, once per process: called when a tracker is built, so the first frame of an
    episode does not pay for it (a third of a second with the cache)."""
    global _WARM
    if _WARM:
        return
    n = 10
    h, pix, rows = np.eye(3), np.empty((n, 2)), np.empty((n, 6))
    model = np.column_stack([np.linspace(-0.1, 0.1, n), np.zeros(n)])
    project_posed(h, 300.0, 160.0, 120.0, 0.0, model, 1.0, 0.0, 0.0, pix, rows, True)
    info = np.tile(np.eye(2), (n, 1, 1))
    for chord in (False, True):
        gauss_newton(h, 300.0, 160.0, 120.0, 0.0, model, np.array([1.0, 0.0, 0.0]), pix,
                     info, 1, 1e-4, rows, chord)
    leave_one_out(rows.reshape(n, 2, 3), info, np.zeros((n, 2)), pix, np.eye(3), 0.0)
    x, p = np.zeros((n, 4)), np.tile(np.eye(4), (n, 1, 1))
    kalman_predict(x, p, np.eye(4), np.eye(4))
    position_information(p)
    kalman_update(x, p, np.zeros((n, 2)), info, np.ones(n, dtype=np.bool_))
    t = image_tangents(model, rows.reshape(n, 2, 3), 0.0)
    _, _, candidate = gate_matches(pix, pix, t, np.ones(n), 0.5, 8.0, 0.5, 400.0)
    consistent_matches(h, 300.0, 160.0, 120.0, 0.0, model, np.array([1.0, 0.0, 0.0]), pix,
                       candidate, np.ones(n), t, rows, 0.5, 1, 2.5, 4)
    track_updates(x, p, pix.copy(), np.ones(n), rows, np.array([1.0, 0.0, 0.0]), model, h,
                  300.0, 160.0, 120.0, 0.0, model, 0.5, 8.0, 0.5, 400.0, 0.5, 1, 2.5, 4, 1,
                  1e-4, 0.0)
    match_templates(np.zeros((40, 40), np.float32), np.zeros((n, 11, 15), np.float32),
                    np.full((n, 2), 20, np.int64), np.ones(n, dtype=np.bool_), 7, 5,
                    np.full(n, 10, np.int64), pix,
                    np.zeros(n))
    template_sample_points(pix, 7, 5, 160.0, 120.0, 1e-6, np.empty((n * 11, 15, 2), np.float32),
                           np.empty(4, np.int64))
    flo_patch_geometry(1.0, 0.0, 0.0, 0.0, 0.0, h, h, pix, 16.0,
                       np.empty((2 * n, 2), np.int32), np.empty((3, 3)))
    f32 = np.float32
    pattern_scores(np.ones((4, 3), f32), np.ones((4, 3), f32), np.zeros((2, 2)), np.zeros(2),
                   np.zeros(9, np.uint8), 3, 3, 1.5, 1.5, 10.0, 30, np.empty(2))
    image_blocks(np.zeros((8, 8), f32), 4, np.empty((4, 16), f32))
    window_stats(np.zeros((4, 9), f32), np.zeros(4, f32), 2, 2, 2, 64, np.empty((2, 1), f32),
                 np.empty(1, f32), np.empty(1, f32), np.empty(1, f32), np.empty(1, f32))
    _WARM = True
