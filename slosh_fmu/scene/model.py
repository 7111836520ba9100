"""A scene as frozen dataclasses: the tank, the liquid, the SPH settings, the prescribed
motion or the coupled tank's body, and what to record.

A scene file (:mod:`slosh_fmu.scene.loader`) has the tables ``[scene]`` (name, description,
duration), ``[tank]``, ``[liquid]``, ``[sph]``, ``[motion]`` (a prescribed motion) or
``[body]`` (a coupled tank, :class:`Body`), and ``[output]``. Every quantity is SI; unknown
keys are refused by name. Derived quantities (h, c0, particle lattice) are computed in one
place, :func:`slosh_fmu.scene.derive.sph_config`.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

from ..errors import ParameterError, check_choice, check_finite, check_positive, check_range
from ..mechanics.rigid_body import JOINTS
from ..sph import kernels, schemes
from .presets import DEFAULT_PRESET, PRESETS

WALLS = ("free-slip", "no-slip")
#: how the walls hold the hydrostatic pressure (theory.md §3; :mod:`slosh_fmu.sph.wall_field`)
WALL_PRESSURES = ("ghost", "field")


@dataclass(frozen=True)
class Tank:
    """The tank's inner rectangle: ``length`` x ``height`` (m); ``width`` (m) out of the
    plane, used only to report forces in N (1 = per unit width); the empty tank's centre
    of mass (``cm_x``, ``cm_y``) from the inner bottom-left corner (default: the centre)."""

    length: float
    height: float
    width: float = 1.0
    cm_x: float | None = None
    cm_y: float | None = None

    def __post_init__(self):
        check_positive("tank.length", self.length)
        check_positive("tank.height", self.height)
        check_positive("tank.width", self.width)
        if self.cm_x is None:
            object.__setattr__(self, "cm_x", 0.5 * self.length)
        if self.cm_y is None:
            object.__setattr__(self, "cm_y", 0.5 * self.height)
        check_finite("tank.cm_x", self.cm_x)
        check_finite("tank.cm_y", self.cm_y)


@dataclass(frozen=True)
class Liquid:
    """The liquid: ``fill_depth`` (m, still level above the floor), density ``rho``
    (kg/m^3), dynamic ``viscosity`` (Pa s; the paper's cases are inviscid), ``gravity``
    (m/s^2, acting along -y of the inertial frame)."""

    fill_depth: float
    rho: float = 1000.0
    viscosity: float = 0.0
    gravity: float = 9.81

    def __post_init__(self):
        check_positive("liquid.fill_depth", self.fill_depth)
        check_positive("liquid.rho", self.rho)
        check_range("liquid.viscosity", self.viscosity, 0.0, 1e6)
        check_range("liquid.gravity", self.gravity, 0.0, 1e3)




@dataclass(frozen=True)
class SPHSettings:
    """Numerical settings (theory.md §1, §4).

    ``dx`` particle spacing (m); ``kernel`` by name (:data:`slosh_fmu.sph.kernels.KERNELS`);
    ``h_over_dx``; ``sound_speed`` c0 (m/s, 0 = automatic, theory.md §1); ``dt`` fixed time step
    (s, 0 = adaptive from ``cfl`` and ``force_factor``); ``xsph`` the factor of theory.md eq. (11);
    ``artificial_viscosity`` Monaghan's alpha; ``delta_sph`` the density-diffusion delta;
    ``scheme`` the pair terms by name (:data:`slosh_fmu.sph.schemes.SCHEMES`: ``standard``,
    ``delta-sph``, ``delta-plus``, ``riemann``; docs/liquid.md); ``riemann_limiter`` the
    eta of the ``riemann`` scheme's dissipation limiter; ``shifting`` the factor of the
    ``delta-plus`` scheme's particle shifting (1: Sun et al. 2017); ``viscous_term`` the
    operator of the liquid's viscosity (``strain-rate``: theory.md eqs. (7)-(8); ``laplacian``: Morris
    et al. 1997); ``wall`` free-slip or no-slip; ``wall_pressure`` how the walls hold the hydrostatic
    pressure: ``ghost`` (theory.md §3's hydrostatic mirror ghosts) or ``field`` (plain mirror
    ghosts plus the conservative wall field of :mod:`slosh_fmu.sph.wall_field`, which closes
    the inviscid energy budget); ``density_error_limit`` the blow-up check on
    max |rho/rho0 - 1|; ``preset`` names the defaults used for keys not given (``robust``,
    the default chosen by measurement, docs/liquid.md; ``paper``: the paper's settings).
    """

    dx: float
    preset: str = DEFAULT_PRESET
    kernel: str = PRESETS[DEFAULT_PRESET]["kernel"]
    h_over_dx: float = PRESETS[DEFAULT_PRESET]["h_over_dx"]
    sound_speed: float = 0.0
    dt: float = 0.0
    cfl: float = 0.2
    force_factor: float = 0.25
    xsph: float = PRESETS[DEFAULT_PRESET]["xsph"]
    artificial_viscosity: float = PRESETS[DEFAULT_PRESET]["artificial_viscosity"]
    delta_sph: float = PRESETS[DEFAULT_PRESET]["delta_sph"]
    wall: str = "free-slip"
    density_error_limit: float = 0.2
    wall_pressure: str = "ghost"
    scheme: str = PRESETS[DEFAULT_PRESET]["scheme"]
    riemann_limiter: float = 3.0
    shifting: float = 1.0
    viscous_term: str = "strain-rate"

    def __post_init__(self):
        check_positive("sph.dx", self.dx)
        check_choice("sph.preset", self.preset, tuple(PRESETS))
        kernels.kernel_info(self.kernel)
        check_range("sph.h_over_dx", self.h_over_dx, 0.8, 3.0)
        check_range("sph.sound_speed", self.sound_speed, 0.0, 1e4)
        check_range("sph.dt", self.dt, 0.0, 1.0)
        check_range("sph.cfl", self.cfl, 0.0, 1.0, lo_open=True)
        check_range("sph.force_factor", self.force_factor, 0.0, 1.0, lo_open=True)
        check_range("sph.xsph", self.xsph, 0.0, 1.0)
        check_range("sph.artificial_viscosity", self.artificial_viscosity, 0.0, 10.0)
        check_range("sph.delta_sph", self.delta_sph, 0.0, 1.0)
        check_choice("sph.wall", self.wall, WALLS)
        check_choice("sph.wall_pressure", self.wall_pressure, WALL_PRESSURES)
        check_range("sph.density_error_limit", self.density_error_limit, 0.0, 1.0, lo_open=True)
        schemes.scheme_info(self.scheme)
        check_range("sph.riemann_limiter", self.riemann_limiter, 0.0, 1e3)
        check_range("sph.shifting", self.shifting, 0.0, 10.0)
        schemes.viscous_kind(self.viscous_term)

    @classmethod
    def from_dict(cls, d: dict) -> "SPHSettings":
        """Apply the preset named in ``d`` (default :data:`~slosh_fmu.scene.presets.
        DEFAULT_PRESET`, ``robust``), then the keys given."""
        d = dict(d)
        preset = d.get("preset", DEFAULT_PRESET)
        check_choice("sph.preset", preset, tuple(PRESETS))
        merged = {**PRESETS[preset], **d}
        return build_section(cls, merged, "sph")


@dataclass(frozen=True)
class Output:
    """What a run records: ``sample_interval`` (s) of the time series, ``probe_x`` (m from
    the left wall; default mid-tank), ``snapshot_times`` (s) of the free-surface plots."""

    sample_interval: float = 0.01
    probe_x: float | None = None
    snapshot_times: tuple = ()

    def __post_init__(self):
        check_positive("output.sample_interval", self.sample_interval)
        object.__setattr__(self, "snapshot_times", tuple(float(t) for t in self.snapshot_times))


@dataclass(frozen=True)
class Body:
    """The ``[body]`` table of a coupled scene: the empty tank's ``mass`` (kg/m) and
    ``inertia`` J_C about its centre of mass (kg m^2/m; None: that of a uniform rectangle
    of the tank's size, m (L^2 + H^2) / 12, :meth:`with_inertia`), the ``joint`` and its
    pivot (m, inertial), the initial state (m, rad, m/s, rad/s) and the built-in push
    F_x = ``push_amplitude`` sin(``push_omega`` t) (N/m, rad/s)."""

    mass: float
    inertia: float | None = None
    joint: str = "prismatic-x"
    pivot_x: float = 0.0
    pivot_y: float = 0.0
    x0: float = 0.0
    y0: float = 0.0
    phi0: float = 0.0
    vx0: float = 0.0
    vy0: float = 0.0
    omega0: float = 0.0
    push_amplitude: float = 0.0
    push_omega: float = math.pi

    def __post_init__(self):
        check_positive("body.mass", self.mass)
        if self.inertia is not None:
            check_positive("body.inertia", self.inertia)
        check_choice("body.joint", self.joint, tuple(JOINTS))
        for f in dataclasses.fields(self):
            if f.name not in ("joint", "inertia", "mass"):
                check_finite(f"body.{f.name}", getattr(self, f.name))

    def with_inertia(self, tank: "Tank") -> "Body":
        """This body with ``inertia`` given: the default m (L^2 + H^2) / 12 of ``tank``'s
        inner rectangle if it was None."""
        if self.inertia is not None:
            return self
        return dataclasses.replace(self, inertia=self.mass * (tank.length**2 + tank.height**2) / 12.0)


@dataclass(frozen=True)
class Scene:
    """A whole scene. ``motion`` is the ``[motion]`` table (kind and its parameters) of a
    prescribed-motion scene; ``body`` the :class:`Body` of a coupled one (None: the tank's
    motion is prescribed)."""

    name: str
    duration: float
    tank: Tank
    liquid: Liquid
    sph: SPHSettings
    motion: dict = field(default_factory=lambda: {"kind": "rest"})
    body: Body | None = None
    output: Output = Output()
    description: str = ""

    def __post_init__(self):
        check_positive("scene.duration", self.duration)
        if self.liquid.fill_depth >= self.tank.height:
            raise ParameterError(
                f"liquid.fill_depth = {self.liquid.fill_depth!r} must be below tank.height = "
                f"{self.tank.height!r}")
        layers = self.liquid.fill_depth / self.sph.dx
        if layers < 4.0:
            raise ParameterError(
                f"sph.dx = {self.sph.dx!r} is too coarse for liquid.fill_depth = "
                f"{self.liquid.fill_depth!r}: at least 4 particle layers are needed "
                f"(dx <= {self.liquid.fill_depth / 4:g})")
        if self.tank.length / self.sph.dx < 4.0:
            raise ParameterError(f"sph.dx = {self.sph.dx!r} is too coarse for tank.length = "
                                 f"{self.tank.length!r} (dx <= {self.tank.length / 4:g})")
        px = self.output.probe_x
        if px is not None:
            check_range("output.probe_x", px, 0.0, self.tank.length)

    @property
    def probe_x(self) -> float:
        return 0.5 * self.tank.length if self.output.probe_x is None else self.output.probe_x

    def replace(self, **sections) -> "Scene":
        """A copy with whole sections or fields replaced, e.g.
        ``scene.replace(sph={"dx": 0.02})`` merges into the ``[sph]`` table."""
        changes = {}
        for key, value in sections.items():
            current = getattr(self, key)
            if isinstance(value, dict) and dataclasses.is_dataclass(current):
                base = dataclasses.asdict(current)
                if key == "sph":
                    preset = PRESETS[value["preset"]] if "preset" in value else {}
                    changes[key] = SPHSettings.from_dict({**base, **preset, **value})
                else:
                    changes[key] = build_section(type(current), {**base, **value}, key)
            elif isinstance(value, dict) and isinstance(current, dict):
                changes[key] = {**current, **value}
            else:
                changes[key] = value
        return dataclasses.replace(self, **changes)


def build_section(cls, d: dict, section: str):
    """The dataclass ``cls`` from a scene table ``d``; unknown keys and missing ones are
    refused naming the ``[section]`` and the allowed keys."""
    names = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(d) - names)
    if unknown:
        raise ParameterError(f"[{section}] has unknown key(s) {unknown}; allowed keys are {sorted(names)}")
    try:
        return cls(**d)
    except TypeError as exc:
        raise ParameterError(f"[{section}]: {exc}") from None
