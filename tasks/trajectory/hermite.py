"""Piecewise cubic Hermite curves of many trips at once, equal to the last bit to scipy's."""

from dataclasses import dataclass

import numpy as np

# scipy's PchipInterpolator costs ~0.8 ms of Python per trip to build and evaluate; here every
# trip's slopes, coefficients and grid values come from whole-array operations in the same
# floating-point order as scipy 1.17 (`_cubic.py`, then `PPoly`'s c3 + c2·s + c1·s² + c0·s³).


@dataclass(frozen=True)
class Knots:
    """The points of many trips, trip after trip: times from each trip's start, and offsets."""

    x: np.ndarray  # (n,) seconds since the trip's first point, increasing within a trip
    first: np.ndarray  # (k,) index of each trip's first point
    count: np.ndarray  # (k,) points per trip, at least 2

    def has_next(self) -> np.ndarray:
        """Whether each point is followed by another of its trip (n,)."""
        has_next = np.ones(len(self.x), dtype=bool)
        has_next[self.first + self.count - 1] = False
        return has_next

    def steps(self) -> np.ndarray:
        """Each point's step to the next one of its trip, 0 at a trip's last point (n,)."""
        dx = np.zeros(len(self.x))
        dx[:-1] = self.x[1:] - self.x[:-1]
        return np.where(self.has_next(), dx, 0.0)


def _edge_slopes(h0: np.ndarray, h1: np.ndarray, m0: np.ndarray, m1: np.ndarray) -> np.ndarray:
    """PCHIP's one-sided three-point end slopes, kept shape-preserving (scipy's `_edge_case`)."""
    d = ((2 * h0 + h1) * m0 - h0 * m1) / (h0 + h1)
    mask = np.sign(d) != np.sign(m0)
    mask2 = (np.sign(m0) != np.sign(m1)) & (np.abs(d) > 3.0 * np.abs(m0))
    mmm = (~mask) & mask2
    d[mask] = 0.0
    d[mmm] = 3.0 * m0[mmm]
    return d


def secants(knots: Knots, y: np.ndarray, dx: np.ndarray) -> np.ndarray:
    """The slope from each point to the next of its trip (n, C); 0 at a trip's last point."""
    mk = np.zeros_like(y)
    with np.errstate(divide="ignore", invalid="ignore"):  # a trip's last point: dx = 0
        mk[:-1] = (y[1:] - y[:-1]) / dx[:-1, None]
    mk[~knots.has_next()] = 0.0
    return mk


def pchip_slopes(knots: Knots, mk: np.ndarray, dx: np.ndarray) -> np.ndarray:
    """The PCHIP derivative at every point (n, C): weighted harmonic means of the `secants`,
    0 where they change sign or vanish, one-sided at a trip's ends (straight for 2 points)."""
    m_prev, m_next = mk[:-2], mk[1:-1]  # about points 1 … n-2; trip ends are set below
    h_prev, h_next = dx[:-2, None], dx[1:-1, None]
    same = ((m_next > 0) & (m_prev > 0)) | ((m_next < 0) & (m_prev < 0))
    w1, w2 = 2 * h_next + h_prev, h_next + 2 * h_prev
    d = np.zeros_like(mk)
    with np.errstate(divide="ignore", invalid="ignore"):
        whmean = (w1 / m_prev + w2 / m_next) / (w1 + w2)
        d[1:-1] = np.where(same, 1.0 / whmean, 0.0)
    last = knots.first + knots.count - 1
    two, more = knots.count == 2, knots.count > 2
    d[knots.first[two]] = d[last[two]] = mk[knots.first[two]]
    a, z = knots.first[more], last[more]
    d[a] = _edge_slopes(dx[a][:, None], dx[a + 1][:, None], mk[a], mk[a + 1])
    d[z] = _edge_slopes(dx[z - 1][:, None], dx[z - 2][:, None], mk[z - 1], mk[z - 2])
    return d


def grid_intervals(knots: Knots, sizes: np.ndarray, step_s: float) -> np.ndarray:
    """For grid time j·step_s of each trip (0 ≤ j < size), the index of the point that starts
    its interval: the last point at or before it, never a trip's last point (as `PPoly`)."""
    offsets = np.concatenate(([0], np.cumsum(sizes)))  # (k+1,)
    count = np.ceil(knots.x / step_s).astype(np.int64)  # grid times before each point, ±1
    count -= (count > 0) & ((count - 1) * step_s >= knots.x)
    count += count * step_s < knots.x
    size = np.repeat(sizes, knots.count)
    lands = count < size  # a point after the trip's last grid time starts no grid interval
    slot = np.repeat(offsets[:-1], knots.count) + count
    marks = np.concatenate(([0], np.cumsum(np.bincount(slot[lands], minlength=offsets[-1]))))
    started = marks[1:] - np.repeat(marks[offsets[:-1]], sizes)  # points at or before, ≥ 1
    local = np.minimum(started - 1, np.repeat(knots.count - 2, sizes))
    return np.repeat(knots.first, sizes) + local


def hermite_values(
    y: np.ndarray,
    mk: np.ndarray,
    slopes: np.ndarray,
    dx: np.ndarray,
    at: np.ndarray,
    s: np.ndarray,
) -> np.ndarray:
    """The cubic Hermite curve through `y` (n, C), its `secants` `mk` and `slopes`, at offset
    `s` past point `at` (G,): Horner-free, as `PPoly` sums c3 + c2·s + c1·s² + c0·s³."""
    step, s = dx[at][:, None], s[:, None]  # (G, 1) each
    secant, c2, t = mk[at], slopes[at], slopes[at + 1]  # (G, C) each; in place from here on
    t += c2
    t -= 2 * secant
    t /= step
    c1 = secant
    c1 -= c2
    c1 /= step
    c1 -= t
    c0 = t
    c0 /= step
    value = y[at]  # c3
    c2 *= s
    value += c2
    z2 = s * s
    c1 *= z2
    value += c1
    c0 *= z2 * s
    value += c0
    return value
