"""Right-hand side of the 22 states (20 of Table 5 + contact and drag work), energies, initial state.

docs/theory-shoulder.md §2-5: rotation (eqs 88-90, [G14]), penetration and its velocity (sections 4.3.5,
4.3.8), contact area (eqs 91-93, from :mod:`core.shoulder.geometry`), contact point (section 4.3.7),
friction [G6], ship equations (eq 71), floe equations (eqs 80-82), drag (eq 85). SI units.
"""

from __future__ import annotations

import numpy as np

from ..geometry import angular_edge_area_m2, circular_edge_area_m2
from .case import N_ALL

__all__ = ["FRICTION_V_EPS_M_S", "rhs", "energy_j", "initial_state"]

FRICTION_V_EPS_M_S = 0.01  # regularisation of the slip direction [m/s]


def rhs(Y: np.ndarray, p: dict, aux: bool = False):
    """Derivatives of the 22 states, shape (22, N). docs/theory-shoulder.md §2-5.

    Returns dY (and, with aux=True, a dict with the force, penetration, contact point, ...).
    """
    (_, xd, ys, yd, zs, zd, ph, phd, th, thd, ps, psd, u, ud, w, wd, Ph, Phd, zm) = Y[:19]
    x = Y[0]
    cf, sf = np.cos(ph), np.sin(ph)
    ct, st = np.cos(th), np.sin(th)
    cp, sp = np.cos(ps), np.sin(ps)
    # rotation R = Rz(psi) Ry(theta) Rx(phi) (eqs 88-90 and [G14])
    spsf = st * sf
    stcf = st * cf
    r00 = cp * ct
    r01 = cp * spsf - sp * cf
    r02 = cp * stcf + sp * sf
    r10 = sp * ct
    r11 = sp * spsf + cp * cf
    r12 = sp * stcf - cp * sf
    r20 = -st
    r21 = ct * sf
    r22 = ct * cf
    nbx, nby, nbz = p["nbx"], p["nby"], p["nbz"]
    nx = r00 * nbx + r01 * nby + r02 * nbz
    ny = r10 * nbx + r11 * nby + r12 * nbz
    nz = r20 * nbx + r21 * nby + r22 * nbz
    pbx, pby, pbz = p["pbx"], p["pby"], p["pbz"]
    Px = x + r00 * pbx + r01 * pby + r02 * pbz
    Py = ys + r10 * pbx + r11 * pby + r12 * pbz
    Pz = zs + r20 * pbx + r21 * pby + r22 * pbz
    # ship angular velocity from the Euler rates (exact for R_z R_y R_x)
    ct_phd = ct * phd
    wx = cp * ct_phd - sp * thd
    wy = sp * ct_phd + cp * thd
    wz = psd - st * phd
    # floe: CG, axis a = cos(Phi) z + sin(Phi) e_u, pitch axis e_Phi = z x e_u
    eux, euy = p["eux"], p["euy"]
    rix = p["ri0x"] + u * eux
    riy = p["ri0y"] + u * euy
    riz = p["ri0z"] + w
    sPh = np.sin(Ph)
    az = np.cos(Ph)
    ax = sPh * eux
    ay = sPh * euy
    na = nx * ax + ny * ay + nz * az
    abs_na = np.abs(na)
    s_perp = np.sqrt(np.maximum(1.0 - na * na, 1e-24))
    R, half_h = p["R"], p["half_h"]
    # minpen: support distance of the floe cylinder along -n (section 4.3.5)
    minpen = R * s_perp + half_h * abs_na
    dist = nx * (rix - Px) + ny * (riy - Py) + nz * (riz - Pz)
    zeta = minpen - dist
    # deepest floe point p* = r_i - R n_perp/|n_perp| - (h/2) sign(n.a) a
    inv_sp = 1.0 / s_perp
    npx = (nx - na * ax) * inv_sp
    npy = (ny - na * ay) * inv_sp
    npz = (nz - na * az) * inv_sp
    sg = np.where(na < 0.0, half_h, -half_h)
    qx = -R * npx + sg * ax  # p* - r_i
    qy = -R * npy + sg * ay
    qz = -R * npz + sg * az
    # relative normal velocity at p* (velpen = d(minpen)/dt - dv/dt, section 4.3.8)
    rsx = rix + qx - x
    rsy = riy + qy - ys
    rsz = riz + qz - zs
    vsx = xd + wy * rsz - wz * rsy
    vsy = yd + wz * rsx - wx * rsz
    vsz = zd + wx * rsy - wy * rsx
    # floe angular velocity Phi' e_Phi, e_Phi = (-euy, eux, 0)
    oix = -Phd * euy
    oiy = Phd * eux
    vix = ud * eux + oiy * qz
    viy = ud * euy - oix * qz
    viz = wd + oix * qy - oiy * qx
    velpen = nx * (vsx - vix) + ny * (vsy - viy) + nz * (vsz - viz)
    dzm = np.where((zeta >= zm) & (velpen > 0.0), velpen, 0.0)

    # contact area (eqs 91-93) from the crushed depth y18 [G8]
    if p["_any_onset"]:
        zeta_a = np.where(p["onset"], np.maximum(zeta, 0.0), zm)
    else:
        zeta_a = zm
    h_l = np.minimum(np.maximum(zeta_a * inv_sp, 0.0), R)
    # sin(beta_n) of eq 91 -> its current geometric value: |n.a| (beta_n from the vertical) or
    # sqrt(1 - (n.a)^2) (beta_n from the horizontal), identical to the input at t = 0
    sin_b = np.where(p["horiz"], s_perp, abs_na) if p["_any_horiz"] else abs_na
    if p["_any_lit"]:
        sin_b = np.where(p["literal"], p["sin_b_lit"], sin_b)
    sin_b = np.maximum(sin_b, 1e-6)
    area = circular_edge_area_m2(h_l, R, sin_b)  # eq 91
    if p["_any_ang"]:
        area = np.where(p["angular"], angular_edge_area_m2(h_l, p["k_ang"], sin_b), area)  # eqs 92-93
    if p["_any_tcap"]:
        # plane through a cylinder: where the crushed depth down the side zeta/|n.a| exceeds h,
        # the patch is the strip between the top-face chord (h_l) and the bottom-face chord (h_b)
        h_b = np.minimum(np.maximum((zeta_a - p["h"] * abs_na) * inv_sp, 0.0), R)
        a_b = circular_edge_area_m2(h_b, R, sin_b)
        if p["_any_ang"]:
            a_b = np.where(p["angular"], angular_edge_area_m2(h_b, p["k_ang"], sin_b), a_b)
        area = np.where(p["tcap"], area - a_b, area)
    if p["_any_pa"]:
        f_full = np.where(p["use_pa"], p["c1"] * np.power(area, p["one_m_c2"]), p["pcr"] * area)
    else:
        f_full = p["pcr"] * area
    inv_el = p["inv_el"]
    factor = np.clip((zeta - zm) * inv_el + 1.0, 0.0, 1.0)
    if p["_any_onset"]:
        factor = np.where(p["onset"], np.clip(zeta * inv_el, 0.0, 1.0), factor)
    F = f_full * factor

    # contact point (section 4.3.7): axis point at the patch-centroid depth [G7], then along n'
    d_c = np.minimum(p["kc"] * zeta_a / np.maximum(abs_na, 1e-6), half_h)
    off = half_h - d_c
    cgx = rix + off * ax
    cgy = riy + off * ay
    cgz = riz + off * az
    vprime = nx * (cgx - Px) + ny * (cgy - Py) + nz * (cgz - Pz)
    tt = vprime * inv_sp
    cx_ = cgx - tt * npx
    cy_ = cgy - tt * npy
    cz_ = cgz - tt * npz
    arx = cx_ - x  # ship arm
    ary = cy_ - ys
    arz = cz_ - zs
    if p["_any_aft"]:
        xb = r00 * arx + r10 * ary + r20 * arz  # body x of the contact point
        F = np.where(p["aft"] & (xb < p["x_sh"]), 0.0, F)
    # force on the ship: -F n (plus friction opposing the slip of the ship over the ice)
    fsx = -F * nx
    fsy = -F * ny
    fsz = -F * nz
    aix = cx_ - rix  # floe arm
    aiy = cy_ - riy
    aiz = cz_ - riz
    if p["_any_mu"]:
        vrx = (xd + wy * arz - wz * ary) - (ud * eux + oiy * aiz)
        vry = (yd + wz * arx - wx * arz) - (ud * euy - oix * aiz)
        vrz = (zd + wx * ary - wy * arx) - (wd + oix * aiy - oiy * aix)
        vn = nx * vrx + ny * vry + nz * vrz
        vtx = vrx - vn * nx
        vty = vry - vn * ny
        vtz = vrz - vn * nz
        g = p["mu"] * F / np.sqrt(vtx * vtx + vty * vty + vtz * vtz + FRICTION_V_EPS_M_S**2)
        fsx = fsx - g * vtx
        fsy = fsy - g * vty
        fsz = fsz - g * vtz
    # moments about the ship CG, earth axes [G13]
    mx = ary * fsz - arz * fsy
    my = arz * fsx - arx * fsz
    mz = arx * fsy - ary * fsx
    # floe: F_ice = -F_ship; generalised forces on u, w, Phi (eqs 80-82)
    f_u = -(fsx * eux + fsy * euy)
    f_w = -fsz
    # M_Phi = (a_i x F_ice) . e_Phi, e_Phi = (-euy, eux, 0)
    m_Phi = -((aiy * fsz - aiz * fsy) * (-euy) + (aiz * fsx - aix * fsz) * eux)

    drag_y = p["dy"] * np.abs(yd) * yd
    drag_psi = p["dpsi"] * np.abs(psd) * psd
    drag_u = p["du"] * np.abs(ud) * ud

    dY = np.empty_like(Y)
    dY[0] = xd
    dY[1] = fsx * p["inv_mx"]  # eq 71
    dY[2] = yd
    dY[3] = (fsy - drag_y) * p["inv_my"]
    dY[4] = zd
    dY[5] = (fsz - p["k_heave"] * zs) * p["inv_mz"]
    dY[6] = phd
    dY[7] = (mx - p["k_roll"] * ph) * p["inv_ix"]
    dY[8] = thd
    dY[9] = (my - p["k_pitch"] * th) * p["inv_iy"]
    dY[10] = psd
    dY[11] = (mz - drag_psi) * p["inv_iz"]
    dY[12] = ud
    dY[13] = (f_u - drag_u) * p["inv_mu"]  # eq 80
    dY[14] = wd
    dY[15] = (f_w - p["k_floe_heave"] * w) * p["inv_mw"]  # eq 81
    dY[16] = Phd
    dY[17] = (m_Phi - p["k_floe_pitch"] * Ph) * p["inv_iphi"]  # eq 82
    dY[18] = dzm
    dY[19] = 0.0
    # contact work = - power of the contact force on all generalised coordinates [J/s]
    dY[20] = -(fsx * xd + fsy * yd + fsz * zd + mx * phd + my * thd + mz * psd + f_u * ud + f_w * wd + m_Phi * Phd)
    dY[21] = drag_y * yd + drag_psi * psd + drag_u * ud
    if not aux:
        return dY
    # contact point in hull (body) axes: R^T (c - r_ship)
    hx = r00 * arx + r10 * ary + r20 * arz
    hy = r01 * arx + r11 * ary + r21 * arz
    hz = r02 * arx + r12 * ary + r22 * arz
    side = np.where(F > 0.0, zeta_a / (p["h"] * np.maximum(abs_na, 1e-9)), 0.0)  # crushed depth down the side / h
    return dY, dict(force=F, zeta=zeta, velpen=velpen, hull=(hx, hy, hz), roll=ph, side=side)


def energy_j(Y: np.ndarray, p_inv: dict) -> tuple[np.ndarray, np.ndarray]:
    """Kinetic and hydrostatic (restoring) energy [J] of states Y (22, N)."""
    p = p_inv
    ek = 0.5 * (
        Y[1] ** 2 / p["inv_mx"]
        + Y[3] ** 2 / p["inv_my"]
        + Y[5] ** 2 / p["inv_mz"]
        + Y[7] ** 2 / p["inv_ix"]
        + Y[9] ** 2 / p["inv_iy"]
        + Y[11] ** 2 / p["inv_iz"]
        + Y[13] ** 2 / p["inv_mu"]
        + Y[15] ** 2 / p["inv_mw"]
        + Y[17] ** 2 / p["inv_iphi"]
    )
    ep = 0.5 * (p["k_heave"] * Y[4] ** 2 + p["k_roll"] * Y[6] ** 2 + p["k_pitch"] * Y[8] ** 2 + p["k_floe_heave"] * Y[14] ** 2 + p["k_floe_pitch"] * Y[16] ** 2)
    return ek, ep


def initial_state(p: dict) -> np.ndarray:
    """States (22, N) at t = 0: at rest except the ship surging at v0 [G4]."""
    Y = np.zeros((N_ALL, p["v0"].shape[0]))
    Y[1] = p["v0"]  # ship surging at v0 (G4)
    return Y

