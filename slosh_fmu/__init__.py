"""slosh-fmu: liquid sloshing in a rigid tank as FMI co-simulation components.

The physics core (this package) follows Zhang & Liu (2020) as restated in SPEC.md:
2D weakly-compressible SPH of the liquid in the tank's non-inertial frame (SPEC §2-4),
the slosh force and torque by d'Alembert (SPEC §5) and a constrained rigid tank (SPEC §6).
It holds plain numpy arrays and numba kernels and knows nothing of FMI.
"""

__version__ = "0.1.0"
