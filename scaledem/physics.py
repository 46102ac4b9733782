"""The formulas and constants the code uses in more than one place, each once (a test fails on
their literals elsewhere: tests/test_constants.py). Plain python3, no package imports: every
layer may use it. Independent forms of the same physics for the tests: tests/references.py."""
import math

# standard gravity [m/s2]: the seed's g of F_adh = f_adh g min(m_i, m_j), the scenes' gravity
# vectors' magnitude; the plugin's value is generated from this one (toolchain/build_plugin.sh)
STANDARD_GRAVITY = 9.81

# Goldman, Cox & Brenner (1967): a sphere of radius a resting on a plane wall in a linear shear
# flow of rate G feels F = 1.7005 x 6 pi mu a^2 G along the flow and T = 0.944 x 4 pi mu a^3 G
GCB_FORCE_FACTOR = 1.7005
GCB_TORQUE_FACTOR = 0.944


def relaxation_time(rho_p, d, mu):
    """Stokes relaxation time rho_p d^2 / (18 mu) of a sphere [s] (m/beta as Re_p -> 0)."""
    return rho_p * d ** 2 / (18 * mu)


def settling_velocity(rho_p, rho_f, d, mu, g=STANDARD_GRAVITY):
    """Stokes terminal settling velocity (rho_p - rho_f) g d^2 / (18 mu) [m/s]."""
    return (rho_p - rho_f) * g * d ** 2 / (18 * mu)


def wall_drag(mu, a, G):
    """(force [N], torque [N m]) of a shear flow of rate G [1/s] on a sphere of radius a [m]
    resting on a wall (Goldman, Cox & Brenner 1967)."""
    return GCB_FORCE_FACTOR * 6 * math.pi * mu * a * a * G, GCB_TORQUE_FACTOR * 4 * math.pi * mu * a ** 3 * G


def sticking_edge(F_adh, delta, M, e):
    """Approach speed at the adhesive range's edge above which a body of mass M bounces out of a
    constant-adhesion contact [m/s]: adhesion F_adh pulls it in over delta, the impact keeps e of
    the speed, adhesion must then stop it within delta: sqrt(2 F_adh delta / M) sqrt(1 - e^2) / e."""
    return math.sqrt(2 * F_adh * delta / M) * math.sqrt(1 - e * e) / e


# the values the C++ plugin needs too: its header is generated from these at build time
# (yade_plugin/Makefile -> <build>/gen/ScaledemPhysics.hpp), never copied by hand
CPP_CONSTANTS = {"standardGravity": STANDARD_GRAVITY}


def cpp_header():
    """ScaledemPhysics.hpp: CPP_CONSTANTS as constexpr Reals in namespace yade."""
    rows = "".join(f"constexpr Real {k} = {v!r};\n" for k, v in CPP_CONSTANTS.items())
    return ("// Generated from scaledem/physics.py by yade_plugin/Makefile: do not edit.\n#pragma once\n\n"
            f"namespace yade {{\n{rows}}} // namespace yade\n")


if __name__ == "__main__":
    print(cpp_header(), end="")
