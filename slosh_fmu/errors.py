"""The package's small exception hierarchy.

A misuse (bad parameter, unknown name) raises a subclass of ``ValueError``; a physical
failure of a run (a blow-up detected by a step check) raises :class:`SimulationDiverged`,
which carries the time, the check that failed and the offending value.
"""


class SloshError(Exception):
    """Base class of every error this package raises on purpose."""


class ParameterError(SloshError, ValueError):
    """A parameter is out of range, non-finite or of the wrong kind."""


class SimulationDiverged(SloshError, RuntimeError):
    """A step check detected a blow-up (the health checks of theory.md §5.3)."""

    def __init__(self, time: float, check: str, value: float, detail: str = ""):
        self.time = float(time)
        self.check = check
        self.value = float(value)
        msg = f"simulation diverged at t = {time:.6g} s: {check} = {value:.6g}"
        super().__init__(msg + (f" ({detail})" if detail else ""))


class SoundSpeedWarning(UserWarning):
    """The Mach watch: the liquid runs faster, or compresses more, than its sound speed
    allows (theory.md eq. (79)); the message names the c0 it needs and the parameter."""


class CouplingWarning(UserWarning):
    """A co-simulation runs but its coupling misbehaves (the masters' ringing watch,
    :mod:`slosh_fmu.cosim.watch`); the message says what to change."""


class CouplingError(SloshError, RuntimeError):
    """A co-simulation could not continue (an FMU refused a step even with a smaller H)."""


class ComponentCallError(CouplingError):
    """A call into a co-simulation component failed (an FMU answered fmi2Error or
    fmi2Fatal); the message carries the component's last log messages."""


def check_finite(name: str, value: float) -> float:
    """Return ``float(value)`` or raise :class:`ParameterError` naming it if non-finite."""
    v = float(value)
    if v != v or v in (float("inf"), float("-inf")):
        raise ParameterError(f"{name} = {value!r} is not finite; a finite number is required")
    return v


def check_positive(name: str, value: float) -> float:
    """Return ``value`` if finite and > 0, else raise naming the parameter."""
    v = check_finite(name, value)
    if v <= 0.0:
        raise ParameterError(f"{name} = {value!r} must be > 0")
    return v


def check_range(name: str, value: float, lo: float, hi: float, *, lo_open=False, hi_open=False) -> float:
    """Return ``value`` if within [lo, hi] (open ends as asked), else raise naming it."""
    v = check_finite(name, value)
    below = v <= lo if lo_open else v < lo
    above = v >= hi if hi_open else v > hi
    if below or above:
        lb = "(" if lo_open else "["
        rb = ")" if hi_open else "]"
        raise ParameterError(f"{name} = {value!r} is outside the allowed range {lb}{lo:g}, {hi:g}{rb}")
    return v


def check_choice(name: str, value: str, choices) -> str:
    """Return ``value`` if it is one of ``choices``, else raise listing the valid names."""
    if value not in choices:
        valid = ", ".join(repr(c) for c in choices)
        raise ParameterError(f"{name} = {value!r} is unknown; valid names are {valid}")
    return value
