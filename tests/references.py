"""Published references the tests compare with, each defined once."""
import numpy as np

# Morsi & Alexander (1972): Cd = a1 + a2/Re + a3/Re^2 per Re range (upper bound, a1, a2, a3), SPEC.md §2
MA_TABLE = [(0.1, 0, 24, 0), (1, 3.69, 22.73, 0.0903), (10, 1.222, 29.1667, -3.8889), (100, 0.6167, 46.5, -116.67),
            (1000, 0.3644, 98.33, -2778), (5000, 0.357, 148.62, -47500), (1e4, 0.46, -490.546, 578700),
            (np.inf, 0.5191, -1662.5, 5416700)]


def cd_morsi_alexander(Re):
    for upper, a1, a2, a3 in MA_TABLE:
        if Re < upper:
            return a1 + a2 / Re + a3 / Re ** 2
    raise ValueError(f"Reynolds number {Re} outside the table")


def ergun_gradient(eps, Us, rho, mu, d):
    """Ergun (1952): dp/L = 150 mu (1-e)^2 U/(e^3 d^2) + 1.75 rho (1-e) U^2/(e^3 d)."""
    return 150 * mu * (1 - eps) ** 2 * Us / (eps ** 3 * d ** 2) + 1.75 * rho * (1 - eps) * Us ** 2 / (eps ** 3 * d)


def beetstra_gradient(eps, Us, rho, mu, d):
    """Pressure gradient through a random array of spheres from the lattice-Boltzmann drag of
    Beetstra, van der Hoef & Kuipers (2007), an independent reference for Ergun (not a closure
    of ours): normalised drag F = F_d / (3 pi mu d U_s), phi = 1 - eps, Re = rho U_s d / mu,
    F = 10 phi/eps^2 + eps^2 (1 + 1.5 phi^0.5)
        + 0.413 Re / (24 eps^2) (1/eps + 3 eps phi + 8.4 Re^-0.343) / (1 + 10^(3 phi) Re^-(1 + 4 phi)/2),
    and the bed's pressure gradient n F_d / eps (F_d excludes the buoyancy-like share phi of the
    total force), n = phi / V_p."""
    phi = 1 - eps
    Re = rho * Us * d / mu
    F = (10 * phi / eps ** 2 + eps ** 2 * (1 + 1.5 * np.sqrt(phi))
         + 0.413 * Re / (24 * eps ** 2) * (1 / eps + 3 * eps * phi + 8.4 * Re ** -0.343)
         / (1 + 10 ** (3 * phi) * Re ** (-(1 + 4 * phi) / 2)))
    return 18 * mu * phi * Us * F / (eps * d ** 2)


def cd_re_schiller_naumann(Re):
    """Schiller & Naumann (1933): Cd Re = 24 (1 + 0.15 Re^0.687) below Re = 1000, 0.44 Re above."""
    return 24 * (1 + 0.15 * Re ** 0.687) if Re < 1000 else 0.44 * Re


def drag_on_held_sphere(law, voidage, d, u, rho, mu, eps):
    """Drag [N] on a sphere at rest in fluid moving at u, fluid fraction eps, in the published
    forms: single sphere 0.5 Cd rho (pi d^2/4) u^2; Di Felice (1994) 0.5 Cd(eps Re) rho (pi d^2/4)
    eps^2 u^2 eps^-chi, chi = 3.7 - 0.65 exp(-(1.5 - log10(eps Re))^2 / 2); Gidaspow (1994), the
    exchange coefficient K per unit volume times V_p/(1 - eps): Ergun below eps = 0.8,
    K = 150 (1-eps)^2 mu/(eps d^2) + 1.75 (1-eps) rho u/d, Wen & Yu above,
    K = 3/4 Cd(eps Re) eps (1-eps) rho u/d eps^-2.65; blended (Lu Huilin & Gidaspow 2003, Chem. Eng.
    Sci. 58, 3777): psi K_Ergun + (1 - psi) K_WenYu, psi = 1/2 + arctan(150 x 1.75 (0.2 - (1 - eps)))/pi
    with the solid fraction 1 - eps (the source's phi_gs)."""
    cd = {"MorsiAlexanderDrag": cd_morsi_alexander,
          "SchillerNaumannDrag": lambda Re: cd_re_schiller_naumann(Re) / Re}[law]
    Re = rho * u * d / mu
    A, V = np.pi * d ** 2 / 4, np.pi * d ** 3 / 6
    if voidage == "none":
        return 0.5 * cd(Re) * rho * A * u ** 2
    if voidage == "DiFelice":
        chi = 3.7 - 0.65 * np.exp(-(1.5 - np.log10(eps * Re)) ** 2 / 2)
        return 0.5 * cd(eps * Re) * rho * A * eps ** 2 * u ** 2 * eps ** -chi
    ergun = 150 * (1 - eps) ** 2 * mu / (eps * d ** 2) + 1.75 * (1 - eps) * rho * u / d
    wen_yu = 0.75 * cd(eps * Re) * eps * (1 - eps) * rho * u / d * eps ** -2.65
    if voidage == "Gidaspow":
        return (ergun if eps < 0.8 else wen_yu) * V / (1 - eps) * u
    if voidage == "GidaspowBlended":
        psi = 0.5 + np.arctan(150 * 1.75 * ((1 - eps) - 0.2)) / np.pi
        return (psi * ergun + (1 - psi) * wen_yu) * V / (1 - eps) * u
    raise ValueError(voidage)


# Brenner (1961), Chem. Eng. Sci. 16, 242, Table 1 (also Happel & Brenner 1965): the drag on a sphere
# moving towards a plane wall over Stokes' drag, at h/a = cosh(alpha) (h the centre's distance).
BRENNER_1961 = [(1.1276, 9.2518), (1.5431, 3.0361), (2.3524, 1.8375), (3.7622, 1.4129), (6.1323, 1.2220),
                (10.068, 1.1253)]


def faxen_parallel(h_over_a):
    """Faxen (1923): drag on a sphere moving parallel to a plane wall over Stokes' drag, at h/a
    (method of reflections; within 1% of the exact values above h/a = 1.5)."""
    k = 1.0 / h_over_a
    return 1.0 / (1 - 9 / 16 * k + 1 / 8 * k ** 3 - 45 / 256 * k ** 4 - 1 / 16 * k ** 5)


def kozeny_carman_permeability(eps, d):
    """Carman-Kozeny permeability [m2] of a bed of spheres of diameter d at porosity eps:
    K = eps^3 d^2 / (180 (1 - eps)^2)."""
    return eps ** 3 * d ** 2 / (180 * (1 - eps) ** 2)


def brinkman_lined_tube_dp_ratio(R, h, K):
    """Laminar flow through a tube of radius R lined by a porous layer of thickness h and
    permeability K (Brinkman's equation in the layer, effective viscosity = mu; Stokes flow in the
    core; velocity and shear stress continuous at r = R - h, no slip at R): the pressure drop at a
    given flow rate over that of the clean tube. Solved in closed form with modified Bessel
    functions (scaled, so R/sqrt(K) in the hundreds does not overflow)."""
    from scipy.special import i0e, i1e, k0e, k1e
    lam = np.sqrt(K)
    b = R - h
    # unknowns per unit P/mu: core u = A - r^2/4; layer u = K + C I0(r/lam) + D K0(r/lam). With
    # I0 = i0e e^x, K0 = k0e e^-x, c = C e^(R/lam) and e = D e^(-b/lam) every term is O(1) or
    # carries s = e^(-h/lam) <= 1
    xb, xR = b / lam, R / lam
    s = np.exp(-(xR - xb))
    # rows: u(R) = 0; u continuous at b; u' continuous at b
    M = np.array([[0.0, i0e(xR), k0e(xR) * s],
                  [1.0, -i0e(xb) * s, -k0e(xb)],
                  [0.0, -i1e(xb) * s / lam, k1e(xb) / lam]])
    rhs = np.array([-K, K + b * b / 4, b / 2])
    A, c, e = np.linalg.solve(M, rhs)
    # Q/(2 pi P/mu): core integral + layer integral (int x I0 = x I1, int x K0 = -x K1)
    q_core = A * b * b / 2 - b ** 4 / 16
    q_layer = (K * (R * R - b * b) / 2 + c * lam * (R * i1e(xR) - b * i1e(xb) * s)
               - e * lam * (R * k1e(xR) * s - b * k1e(xb)))
    q_clean = R ** 4 / 16
    return q_clean / (q_core + q_layer)


def sphere_on_wall_in_shear(mu, a, G):
    """Goldman, Cox & Brenner (1967), O'Neill (1968): force and torque on a sphere of radius a
    resting on a plane wall in the shear flow u = G y: F = 1.7005 x 6 pi mu a^2 G (the Stokes
    drag at its centre's velocity G a, times 1.7005), T = 0.944 x 4 pi mu a^3 G."""
    return 1.7005 * 6 * np.pi * mu * a * a * G, 0.944 * 4 * np.pi * mu * a ** 3 * G


def cd_thick_orifice_idelchik(l_over_d):
    """Idelchik, Handbook of Hydraulic Resistance (3rd ed., 1996), diagram 4-11: a thick-edged
    orifice between two large volumes, quadratic regime (Re > 1e5): zeta = 0.5 + tau + 1 (+ the
    bore's friction, added by the caller), tau = (2.4 - l) 10^-phi, phi = 0.25 + 0.535 l^8/(0.05 + l^7)
    (the jet's contraction and re-expansion inside the orifice; l = length/diameter <= 2.4).
    Returns Cd = 1/sqrt(zeta)."""
    lb = min(l_over_d, 2.4)
    tau = (2.4 - lb) * 10 ** -(0.25 + 0.535 * lb ** 8 / (0.05 + lb ** 7))
    return 1 / np.sqrt(1.5 + tau)


def cd_long_orifice_lichtarowicz(l_over_d, Re):
    """Lichtarowicz, Duggins & Markland (1965), J. Mech. Eng. Sci. 7(2) 210-219: discharge
    coefficient of a square-edged long orifice fed from a plenum, 1/Cd = 1/Cdu + 20 (1 + 2.25 l)/Re
    - 0.0015 l/(1 + 7.5 log10(0.00015 Re)^2), Cdu = 0.827 - 0.0085 l (l = length/diameter; fitted
    on l from 2 to 10, Re from 10 to 2e4)."""
    cdu = 0.827 - 0.0085 * l_over_d
    inv = 1 / cdu + 20 * (1 + 2.25 * l_over_d) / Re - 0.0015 * l_over_d / (1 + 7.5 * np.log10(0.00015 * Re) ** 2)
    return 1 / inv


def blasius_f(Re):
    """Darcy friction factor of a smooth duct, Blasius (1913): 0.316 Re^-0.25 (turbulent,
    Re 4e3-1e5); 64/Re below 2300."""
    return 64 / Re if Re < 2300 else 0.316 * Re ** -0.25


def valve_port_loss(G, Q, rho, mu, cd, regain):
    """Static pressure drop [Pa] from entrance 1 (annulus, z = 0) to the duct's outlet of the valve
    (SPEC.md 3b, geometry dict G as in ssv.toml) at flow rate Q [m3/s], as a network of textbook
    losses: annulus friction to the rows (Blasius on the hydraulic diameter); the annulus's
    dividing flow regaining `regain` (0..1) of the Bernoulli pressure rise as it slows past each row
    (0: none, 1: all of it); each port row a plenum-fed orifice, dp = rho v^2 / (2 Cd^2) from the
    annulus's static pressure to the bore's; the bore a collecting header whose radial jets bring no
    axial momentum, so above a row its static pressure is p_sump - rho V^2 (momentum balance,
    uniform profile: Bajura & Jones 1976); friction in the bore to the ledge and in the duct
    (Blasius); the ledge a sudden expansion (Borda-Carnot: the pressure rises by rho V2 (V1 - V2)).
    The split between the two rows is what makes both paths' drops equal. Returns the total and
    its terms."""
    from scipy.optimize import brentq
    r_c, r_h = G["casing_id"] / 2, G["housing_od"] / 2
    r_b, r_d = G["bore_diameter"] / 2, G["duct_id"] / 2
    z1, z2 = sorted(G["row_z"])
    n = G["ports_per_row"]
    a_port = n * np.pi * G["port_diameter"] ** 2 / 4          # one row's ports
    a_ann, a_bore, a_duct = np.pi * (r_c ** 2 - r_h ** 2), np.pi * r_b ** 2, np.pi * r_d ** 2
    dh = 2 * (r_c - r_h)
    va, vb, vd = Q / a_ann, Q / a_bore, Q / a_duct

    def fric(v, length, d):
        return blasius_f(rho * v * d / mu) * length / d * rho * v * v / 2

    def mismatch(q):   # q: the fraction of Q through row 1; returns row 2's drop - row 1's
        p_a1 = -fric(va, z1, dh) + regain * rho * (va ** 2 - ((1 - q) * va) ** 2) / 2
        p_a2 = p_a1 - fric((1 - q) * va, z2 - z1, dh) + regain * rho * ((1 - q) * va) ** 2 / 2
        p_s = p_a1 - rho * (q * Q / a_port) ** 2 / (2 * cd ** 2)          # the sump's, at row 1's exit
        p_2 = p_s - rho * (q * vb) ** 2                                     # the bore at row 2
        return (p_a2 - p_2) - rho * ((1 - q) * Q / a_port) ** 2 / (2 * cd ** 2), p_a1, p_s

    q = brentq(lambda x: mismatch(x)[0], 1e-6, 1 - 1e-6)
    _, p_a1, p_s = mismatch(q)
    p_bore = p_s - rho * vb ** 2                                            # above row 2
    p_ledge = p_bore - fric(vb, G["ledge_z"] - z2, 2 * r_b)
    p_out = p_ledge + rho * vd * (vb - vd) - fric(vd, G["duct_top"] - G["ledge_z"], 2 * r_d)
    return dict(total=-p_out, row1_fraction=q, annulus=-p_a1, port_row1=p_a1 - p_s, collector=rho * vb ** 2,
                borda_rise=rho * vd * (vb - vd), port_head=rho * (Q / (2 * a_port)) ** 2 / 2)
