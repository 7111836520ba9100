"""Named sets of SPH settings: a scene's ``[sph] preset`` fills the keys it does not give;
:data:`DEFAULT_PRESET` is the one used when it names none."""

PRESETS = {
    # The paper's choices (theory.md §1, §7): Gaussian kernel, XSPH 0.3, inviscid, nothing else.
    # Measured limit (docs/liquid.md): at rest the liquid's spurious kinetic energy grows
    # with an e-folding time of 1.5-2 s (benchmarks/results/long_runs.md); paper-b stops on
    # the density check at t = 5.3-5.6 s of 15 s, paper-c-30N-1000kg at 5.5 s of 10 s.
    "paper": dict(kernel="gaussian", h_over_dx=1.3, xsph=0.3, artificial_viscosity=0.0,
                  delta_sph=0.0, wall="free-slip", scheme="standard"),
    # What the field relies on for clean pressure: Wendland C2, delta-SPH, a little
    # artificial viscosity, no XSPH. h = 1.5 dx: at 1.3 dx (about 21 neighbours) the
    # inviscid case A grows an interior instability after ~1 s; 1.45 dx is stable.
    "clean": dict(kernel="wendland-c2", h_over_dx=1.5, xsph=0.0, artificial_viscosity=0.01,
                  delta_sph=0.1, wall="free-slip", scheme="standard"),
    # The default, chosen by measurement (docs/liquid.md, benchmarks/liquid_schemes.py):
    # Wendland C2 at h = 1.5 dx, the renormalised density diffusion of Antuono et al.
    # (delta 0.1), no artificial viscosity, no XSPH.
    "robust": dict(kernel="wendland-c2", h_over_dx=1.5, xsph=0.0, artificial_viscosity=0.0,
                   delta_sph=0.1, wall="free-slip", scheme="delta-sph"),
}

#: the preset of a scene that names none (and the defaults of :class:`~slosh_fmu.scene.model.SPHSettings`)
DEFAULT_PRESET = "robust"
