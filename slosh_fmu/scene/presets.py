"""Named sets of SPH settings: a scene's ``[sph] preset`` fills the keys it does not give."""

PRESETS = {
    # The paper's choices (theory.md §1, §7): Gaussian kernel, XSPH 0.3, inviscid, nothing else.
    "paper": dict(kernel="gaussian", h_over_dx=1.3, xsph=0.3, artificial_viscosity=0.0,
                  delta_sph=0.0, wall="free-slip"),
    # What the field relies on for clean pressure: Wendland C2, delta-SPH, a little
    # artificial viscosity, no XSPH. h = 1.5 dx: at 1.3 dx (about 21 neighbours) the
    # inviscid case A grows an interior instability after ~1 s; 1.45 dx is stable.
    "clean": dict(kernel="wendland-c2", h_over_dx=1.5, xsph=0.0, artificial_viscosity=0.01,
                  delta_sph=0.1, wall="free-slip"),
    # The default chosen by measurement (docs/liquid.md, benchmarks/liquid_schemes.py):
    # Wendland C2 at h = 1.5 dx, the renormalised density diffusion of Antuono et al.
    # (delta 0.1), no artificial viscosity, no XSPH.
    "robust": dict(kernel="wendland-c2", h_over_dx=1.5, xsph=0.0, artificial_viscosity=0.0,
                   delta_sph=0.1, wall="free-slip", scheme="delta-sph"),
}
