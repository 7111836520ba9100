"""Scenes: declarative TOML files read into frozen dataclasses (issue 2).

A scene file has the tables ``[scene]`` (name, description, duration), ``[tank]``,
``[liquid]``, ``[sph]``, ``[motion]`` (a prescribed motion) or ``[body]`` (a coupled tank,
see :mod:`slosh_fmu.rigid_body`), and ``[output]``. Every quantity is SI; unknown keys
are refused by name. Derived quantities (h, c0, particle lattice, masses) are computed
in one place, :func:`sph_config`.

Scenes shipped with the package live in ``slosh_fmu/scenes``; :func:`load_scene` takes a
scene name or a path.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from . import kernels, schemes
from .eos import auto_sound_speed
from .errors import ParameterError, check_choice, check_finite, check_positive, check_range

SCENE_DIR = Path(__file__).with_name("scenes")
WALLS = ("free-slip", "no-slip")
#: how the walls hold the hydrostatic pressure (SPEC §4; :mod:`slosh_fmu.wall_field`)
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


PRESETS = {
    # The paper's choices (SPEC §2, §7): Gaussian kernel, XSPH 0.3, inviscid, nothing else.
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


@dataclass(frozen=True)
class SPHSettings:
    """Numerical settings (SPEC §2, §4).

    ``dx`` particle spacing (m); ``kernel`` by name (:data:`slosh_fmu.kernels.KERNELS`);
    ``h_over_dx``; ``sound_speed`` c0 (m/s, 0 = automatic, SPEC §2); ``dt`` fixed time step
    (s, 0 = adaptive from ``cfl`` and ``force_factor``); ``xsph`` the factor of eq. 11;
    ``artificial_viscosity`` Monaghan's alpha; ``delta_sph`` the density-diffusion delta;
    ``scheme`` the pair terms by name (:data:`slosh_fmu.schemes.SCHEMES`: ``standard``,
    ``delta-sph``, ``delta-plus``, ``riemann``; docs/liquid.md); ``riemann_limiter`` the
    eta of the ``riemann`` scheme's dissipation limiter; ``shifting`` the factor of the
    ``delta-plus`` scheme's particle shifting (1: Sun et al. 2017); ``viscous_term`` the
    operator of the liquid's viscosity (``strain-rate``: eqs. 6-7; ``laplacian``: Morris
    et al. 1997); ``wall`` free-slip or no-slip; ``wall_pressure`` how the walls hold the hydrostatic
    pressure: ``ghost`` (SPEC §4's hydrostatic mirror ghosts) or ``field`` (plain mirror
    ghosts plus the conservative wall field of :mod:`slosh_fmu.wall_field`, which closes
    the inviscid energy budget); ``density_error_limit`` the blow-up check on
    max |rho/rho0 - 1|; ``preset`` names the defaults used for keys not given.
    """

    dx: float
    preset: str = "paper"
    kernel: str = "gaussian"
    h_over_dx: float = 1.3
    sound_speed: float = 0.0
    dt: float = 0.0
    cfl: float = 0.2
    force_factor: float = 0.25
    xsph: float = 0.3
    artificial_viscosity: float = 0.0
    delta_sph: float = 0.0
    wall: str = "free-slip"
    density_error_limit: float = 0.2
    wall_pressure: str = "ghost"
    scheme: str = "standard"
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
        """Apply the preset named in ``d`` (default ``paper``), then the keys given."""
        d = dict(d)
        preset = d.get("preset", "paper")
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
class Scene:
    """A whole scene. ``motion`` is the ``[motion]`` table (kind and its parameters) of a
    prescribed-motion scene; ``body`` the ``[body]`` table of a coupled one."""

    name: str
    duration: float
    tank: Tank
    liquid: Liquid
    sph: SPHSettings
    motion: dict = field(default_factory=lambda: {"kind": "rest"})
    body: dict | None = None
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


def scene_from_dict(d: dict) -> Scene:
    """Build a :class:`Scene` from the parsed TOML tables."""
    allowed = {"scene", "tank", "liquid", "sph", "motion", "body", "output"}
    unknown = sorted(set(d) - allowed)
    if unknown:
        raise ParameterError(f"scene has unknown table(s) {unknown}; allowed tables are {sorted(allowed)}")
    for req in ("scene", "tank", "liquid", "sph"):
        if req not in d:
            raise ParameterError(f"scene lacks the required table [{req}]")
    head = dict(d["scene"])
    name = head.pop("name", "unnamed")
    duration = head.pop("duration", None)
    if duration is None:
        raise ParameterError("[scene] lacks 'duration' (s)")
    description = head.pop("description", "")
    if head:
        raise ParameterError(f"[scene] has unknown key(s) {sorted(head)}; allowed keys are ['description', 'duration', 'name']")
    return Scene(name=name, duration=float(duration), description=description,
                 tank=build_section(Tank, d["tank"], "tank"), liquid=build_section(Liquid, d["liquid"], "liquid"),
                 sph=SPHSettings.from_dict(d["sph"]), motion=dict(d.get("motion", {"kind": "rest"})),
                 body=dict(d["body"]) if "body" in d else None,
                 output=build_section(Output, d.get("output", {}), "output"))


def available_scenes() -> list[str]:
    """Names of the scenes shipped with the package."""
    return sorted(p.stem for p in SCENE_DIR.glob("*.toml"))


def load_scene(name_or_path: str | Path) -> Scene:
    """Load a shipped scene by name, or any scene file by path."""
    p = Path(name_or_path)
    if not p.suffix:
        p = SCENE_DIR / f"{name_or_path}.toml"
        if not p.exists():
            raise ParameterError(f"scene {str(name_or_path)!r} is unknown; shipped scenes are "
                                 f"{available_scenes()} (or give a path to a .toml file)")
    elif not p.exists():
        raise ParameterError(f"scene file {str(p)!r} does not exist")
    with open(p, "rb") as f:
        return scene_from_dict(tomllib.load(f))


@dataclass(frozen=True)
class SPHConfig:
    """Everything the SPH solver needs, derived in one place from a scene (SPEC §2-4).

    Lengths in m; ``nx, ny`` the particle lattice (columns, rows) that fills the liquid
    rectangle exactly: the spacings ``dx_x = L/nx``, ``dx_y = d/ny`` with
    ``nx = round(L/dx)``, ``ny = round(d/dx)``, so the still level is the fill depth
    (tank B at dx = 0.01 m: 96 x 19 particles, dx_y = 10.1 mm).
    """

    length: float
    height: float
    fill_depth: float
    cm_x: float
    cm_y: float
    rho0: float
    viscosity: float
    gravity: float
    dx: float
    nx: int
    ny: int
    kernel: str
    kernel_id: int
    h: float
    support_radius: float
    c0: float
    dt: float
    cfl: float
    force_factor: float
    xsph: float
    artificial_viscosity: float
    delta_sph: float
    noslip: bool
    density_error_limit: float
    wall_pressure: str = "ghost"
    scheme: str = "standard"
    riemann_limiter: float = 3.0
    shifting: float = 1.0
    viscous_term: str = "strain-rate"

    @property
    def scheme_info(self) -> schemes.Scheme:
        return schemes.scheme_info(self.scheme)

    @property
    def dx_x(self) -> float:
        return self.length / self.nx

    @property
    def dx_y(self) -> float:
        return self.fill_depth / self.ny

    @property
    def p0(self) -> float:
        """Tait's P0 = rho0 c0^2 / gamma (eq. 12)."""
        return self.rho0 * self.c0**2 / 7.0


def sph_config(tank: Tank, liquid: Liquid, sph: SPHSettings, max_accel: float = 0.0,
               max_speed: float = 0.0) -> SPHConfig:
    """Derive the solver's :class:`SPHConfig`; c0 from SPEC §2 unless ``sph.sound_speed``."""
    info = kernels.kernel_info(sph.kernel)
    h = sph.h_over_dx * sph.dx
    c0 = sph.sound_speed or auto_sound_speed(liquid.gravity, liquid.fill_depth, tank.length,
                                             max_accel, max_speed)
    if c0 <= 0.0:
        raise ParameterError("sph.sound_speed: automatic c0 is 0 (no gravity, no motion); "
                             "give sph.sound_speed > 0")
    return SPHConfig(
        length=tank.length, height=tank.height, fill_depth=liquid.fill_depth,
        cm_x=tank.cm_x, cm_y=tank.cm_y, rho0=liquid.rho, viscosity=liquid.viscosity,
        gravity=liquid.gravity, dx=sph.dx, nx=max(int(round(tank.length / sph.dx)), 1),
        ny=max(int(round(liquid.fill_depth / sph.dx)), 1), kernel=sph.kernel,
        kernel_id=info.id, h=h, support_radius=info.support * h, c0=c0, dt=sph.dt,
        cfl=sph.cfl, force_factor=sph.force_factor, xsph=sph.xsph,
        artificial_viscosity=sph.artificial_viscosity, delta_sph=sph.delta_sph,
        noslip=sph.wall == "no-slip", density_error_limit=sph.density_error_limit,
        wall_pressure=sph.wall_pressure, scheme=sph.scheme, riemann_limiter=sph.riemann_limiter,
        shifting=sph.shifting, viscous_term=sph.viscous_term)


def natural_frequency_1(length: float, depth: float, gravity: float) -> float:
    """omega_1 = sqrt(g pi/L tanh(pi d/L)) (SPEC §8), for scene parameters such as
    ``omega_ratio``."""
    k = math.pi / length
    return math.sqrt(gravity * k * math.tanh(k * depth))
