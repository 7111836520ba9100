"""Drive the slosh FMU with a motion signal, as a vehicle model or a measurement would.

A tank truck's tank (tank B's size here) brakes from 10 m/s to rest with a smooth
deceleration pulse of 3 m/s^2, then stands. The signal (position, velocity, acceleration
of the tank's centre of mass) goes into ``SloshTank.fmu`` through fmpy's ``simulate_fmu``;
the slosh force comes back and is plotted against the rigid-liquid estimate -m_liquid a_x,
which the sloshing departs from once the tank stops. No import of slosh_fmu.

    python build_fmu.py --out dist --only SloshTank --no-ssd
    python examples/motion_signal.py [--duration 6] [--dx 0.024] [--out out/examples]
"""

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from fmpy import simulate_fmu  # noqa: E402

L, D, RHO = 0.96, 0.192, 1000.0       # tank length, fill depth (m), water (kg/m^3)


def braking_signal(duration, t_brake=0.5, v0=10.0, decel=3.0, dt=1e-3):
    """x, vx, ax of a tank braking from v0 with a smooth (sin^2-edged) pulse of peak
    ``decel``; the time integrals by the trapezoidal rule on a fine grid."""
    t = np.arange(0.0, duration + dt / 2, dt)
    t_stop = t_brake + v0 / decel                      # the pulse's length at full decel
    ramp = 0.3                                         # s, length of each edge
    shape = np.clip((t - t_brake) / ramp, 0, 1) ** 2 * np.clip((t_stop + ramp - t) / ramp, 0, 1) ** 2
    ax = -decel * np.sin(0.5 * np.pi * np.clip(shape, 0, 1)) ** 2
    vx = v0 + np.concatenate(([0.0], np.cumsum(0.5 * (ax[1:] + ax[:-1]) * dt)))
    stop = np.argmax(vx <= 0.0) if np.any(vx <= 0.0) else len(t)
    ax[stop:], vx[stop:] = 0.0, 0.0                    # at rest once stopped
    x = np.concatenate(([0.0], np.cumsum(0.5 * (vx[1:] + vx[:-1]) * dt)))
    names = ("x", "y", "phi", "vx", "vy", "omega", "ax", "ay", "alpha")   # the FMU's inputs
    signal = np.zeros(len(t), dtype=[("time", "f8")] + [(n, "f8") for n in names])
    signal["time"], signal["x"], signal["vx"], signal["ax"] = t, x, vx, ax
    return signal


def main(duration=6.0, dx=0.024, out="out/examples", fmu="dist/SloshTank.fmu", step=0.005):
    signal = braking_signal(duration)
    result = simulate_fmu(fmu, stop_time=duration, output_interval=step, input=signal,
                          start_values={"dx": dx, "max_accel": 3.0},
                          output=["slosh_Fx", "slosh_Fx_mean", "liquid_px", "eta_left", "eta_right"])
    m_liq = RHO * L * D
    rigid = -m_liq * np.interp(result["time"], signal["time"], signal["ax"])
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    fig, (a1, a2) = plt.subplots(2, 1, sharex=True, figsize=(7, 5))
    a1.plot(result["time"], result["slosh_Fx"], label="slosh FMU (SPH)")
    a1.plot(result["time"], rigid, "--", label="rigid liquid, -m a_x")
    a1.set_ylabel("slosh force F_x (N/m)")
    a1.legend()
    a2.plot(result["time"], 1e3 * result["eta_left"], label="left wall")
    a2.plot(result["time"], 1e3 * result["eta_right"], label="right wall")
    a2.set_xlabel("time (s)")
    a2.set_ylabel("surface elevation (mm)")
    a2.legend()
    fig.suptitle("Tank B braking from 10 m/s at 3 m/s$^2$")
    fig.tight_layout()
    fig.savefig(out / "motion_signal.png", dpi=120)
    print(f"t = {result['time'][-1]:.2f} s reached; max |F_x| = {np.max(np.abs(result['slosh_Fx'])):.1f} N/m; "
          f"wrote {out / 'motion_signal.png'}")
    return result, rigid


if __name__ == "__main__":
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--duration", type=float, default=6.0, help="simulated time (s)")
    p.add_argument("--dx", type=float, default=0.024, help="particle spacing (m)")
    p.add_argument("--out", default="out/examples", help="folder of the plot")
    p.add_argument("--fmu", default="dist/SloshTank.fmu", help="path of SloshTank.fmu")
    a = p.parse_args()
    main(a.duration, a.dx, a.out, a.fmu)
