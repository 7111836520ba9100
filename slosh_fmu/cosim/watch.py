"""The ringing watch of the masters (theory.md eq. (84), §8.4): the tank's acceleration
oscillating from one communication point to the next.

A light tank's tank-wall mode (the tank rattling against the liquid's wall layer at
omega_w, eq. (77)) is a mode of the coupled model, not of the sloshing. The monolithic
solver and the iterative masters take it implicitly; an explicit master (``jacobi``,
``gauss-seidel``) exchanges the load one step late, which feeds the mode energy at a rate
that grows with H. Whether the liquid's own damping of the mode wins depends on the
liquid scheme: the renormalised density diffusion of the default (``delta-sph``) damps long
acoustic waves little (docs/liquid.md measures a damping ratio of about 0.25 % at 32 mm), so
under an explicit master the mode can grow even with the tank-wall limit's substeps.

The watch samples the tank's accelerations a = (ax, ay, alpha) every ``stride``
communication points, stride = max(1, round(5 ms / H)) (so that the sampling interval
H_s = stride H is near 5 ms whatever H: a mode of some 60-130 Hz, the tank-wall mode's
range, then shows as a step-to-step oscillation), and measures over the last ``window``
samples the ratio

    R = rms(a_n - 2 a_n-1 + a_n-2) / (4 max rms(a_n))

(max: the largest window rms of a so far in the run, so that a motion passing through
a = 0 does not make R large), which is sin^2(omega H_s / 2) for a steady oscillation of
frequency omega: 1 at the Nyquist frequency of the sampling, 2.5e-4 for sloshing at 1 Hz
(a mode at a whole multiple of 1 / H_s, 200 Hz, would alias to zero and go unseen). The liquid's acoustic noise on a light tank gives about 0.01 (paper
case C at 48 mm under IQN-ILS); a fed tank-wall mode grows past 0.1 within a second or
two. It warns once when R exceeds ``threshold``.
"""

from __future__ import annotations

from collections import deque

import numpy as np

#: samples the ratio is taken over
RINGING_WINDOW = 40
#: the sampling interval the watch aims at (s): every round(RINGING_SAMPLE / H) points
RINGING_SAMPLE = 0.005
#: the ratio above which the watch warns (smooth motions sit orders of magnitude below)
RINGING_THRESHOLD = 0.1
#: accelerations below this rms (m/s^2, rad/s^2) are a tank at rest: no ratio
RINGING_FLOOR = 1e-6


class RingingWatch:
    """Feed it the tank's accelerations at each communication point (:meth:`push`);
    :meth:`push` returns the warning text once, when the ringing ratio first exceeds the
    threshold, and "" otherwise."""

    def __init__(self, master: str, step: float, window: int = RINGING_WINDOW,
                 threshold: float = RINGING_THRESHOLD):
        self.master, self.step = master, float(step)
        self.window, self.threshold = int(window), float(threshold)
        self.stride = max(1, round(RINGING_SAMPLE / self.step))
        self._count = 0
        self.samples: deque = deque(maxlen=self.window)
        self.warning = ""
        self.ratio = 0.0
        self.peak = None

    def push(self, t: float, accelerations) -> str:
        self._count += 1
        if (self._count - 1) % self.stride:
            return ""
        self.samples.append(np.asarray(accelerations, dtype=float))
        if self.warning or len(self.samples) < self.window:
            return ""
        a = np.array(self.samples)
        d2 = a[2:] - 2.0 * a[1:-1] + a[:-2]
        size = np.sqrt(np.mean(a[2:] ** 2, axis=0))
        self.peak = size if self.peak is None else np.maximum(self.peak, size)
        ring = np.sqrt(np.mean(d2 ** 2, axis=0))
        moving = self.peak > RINGING_FLOOR
        if not moving.any():
            return ""
        self.ratio = float(np.max(ring[moving] / (4.0 * self.peak[moving])))
        if self.ratio <= self.threshold:
            return ""
        advice = ("use an iterative master (master = 'iqn-ils'), which takes the tank-wall "
                  "mode implicitly" if self.master in ("jacobi", "gauss-seidel") else
                  "shorten the communication step H")
        self.warning = (f"ringing watch: at t = {t:.6g} s the tank's acceleration oscillates "
                        f"from one communication point to the next (ratio {self.ratio:.2f}, "
                        f"threshold {self.threshold:g}): the {self.master} exchange at "
                        f"H = {self.step:g} s is feeding the tank-wall mode; {advice}")
        return self.warning
