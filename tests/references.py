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
    K = 3/4 Cd(eps Re) eps (1-eps) rho u/d eps^-2.65."""
    cd = {"MorsiAlexanderDrag": cd_morsi_alexander,
          "SchillerNaumannDrag": lambda Re: cd_re_schiller_naumann(Re) / Re}[law]
    Re = rho * u * d / mu
    A, V = np.pi * d ** 2 / 4, np.pi * d ** 3 / 6
    if voidage == "none":
        return 0.5 * cd(Re) * rho * A * u ** 2
    if voidage == "DiFelice":
        chi = 3.7 - 0.65 * np.exp(-(1.5 - np.log10(eps * Re)) ** 2 / 2)
        return 0.5 * cd(eps * Re) * rho * A * eps ** 2 * u ** 2 * eps ** -chi
    if voidage == "Gidaspow":
        if eps < 0.8:
            K = 150 * (1 - eps) ** 2 * mu / (eps * d ** 2) + 1.75 * (1 - eps) * rho * u / d
        else:
            K = 0.75 * cd(eps * Re) * eps * (1 - eps) * rho * u / d * eps ** -2.65
        return K * V / (1 - eps) * u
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
