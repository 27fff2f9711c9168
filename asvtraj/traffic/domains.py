"""Ship domains: the water around another vessel that own ship's hull keeps out of, larger
ahead of a fast, long vessel's bow than astern of it, and larger to its starboard than to
its port.

A domain is four hull-to-hull distances from the vessel's footprint (its length x width
rectangle along its velocity): ``ahead`` of its bow, ``astern``, to its ``starboard`` and to
its ``port``. Its region is the footprint grown by them, the corners rounded by the least of
the four (:attr:`ShipDomain.least`), so that everywhere it keeps at least that much and
exactly the four distances straight ahead, astern and abeam. ``colregs.safety_distance: 3``
is the round domain of 3 m all round (the footprint grown by 3 m); ``auto``, the default, is
:func:`auto_domain`.

**The auto domain** is Wang's quaternion ship domain (QSD; N. Wang, "An intelligent spatial
collision risk based on the quaternion ship domain", J. Navigation 63, 2010; the radii as in
Szlapczynski & Szlapczynska's review, Ocean Eng. 145, 2017), whose four radii from the
vessel's centre grow with its length L and speed V (knots) through Kijima's advance and
tactical diameter, A_D = L 10^(0.3591 log V + 0.0952) and D_T = L 10^(0.5441 log V - 0.0795):

    R_fore = L (1 + 1.34 sqrt(k_AD^2 + (k_DT / 2)^2)),  R_aft = L (1 + 0.67 sqrt(...)),
    R_starb = L (0.2 + k_DT),                          R_port = L (0.2 + 0.75 k_DT),

scaled to a harbour as Fujii and Tanaka's domains are (their harbour ellipse, 6L x 1.6L,
against the open sea's 8L x 3.2L: :data:`HARBOUR_ALONG` of the speed-dependent length
along and :data:`HARBOUR_ACROSS` across), less the vessel's own half length or half
width (a radius from the centre becomes a distance from the hull), plus the distance the two
close in :data:`CLOSING_S` (a plan that passes a second early or late is still clear), and
never less than own ship's round safety distance (own length + 1 m: water to manoeuvre in
and what the tracking controller may stray). A 15 x 5 m ferry at 6 m/s crossing own ship's
0.74 m/s course is then kept 39 m astern, 65 m ahead, 30 m to its starboard and 24 m to its
port; a 3 x 1.2 m launch meeting it head-on at the same speed 7.5 m ahead, 5.3 m astern and
3.0 m and 2.6 m abeam; a still boat own ship's round distance.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely
from numpy.typing import ArrayLike, NDArray

from asvtraj.scenario.records import ColregsSettings, TrafficVessel
from asvtraj.scenario.tracks import positions, velocities
from asvtraj.scenario.vessel import Vessel

Array = NDArray[np.float64]
KNOT = 1852.0 / 3600.0  # m/s
HARBOUR_ALONG = 0.75  # Fujii and Tanaka: harbour / open-sea domain, along (3L / 4L)
HARBOUR_ACROSS = 0.5  # and across (0.8L / 1.6L)
CLOSING_S = 1.0  # s of closing speed added on every side


@dataclass(frozen=True)
class ShipDomain:
    """Hull-to-hull distances (m) own hull keeps from one vessel's footprint: ahead of its
    bow, astern, to its starboard and to its port (see the module docstring)."""

    ahead: float
    astern: float
    starboard: float
    port: float
    model: str = "round"  # round (a given distance) | auto (:func:`auto_domain`)

    @staticmethod
    def round(distance: float) -> ShipDomain:
        return ShipDomain(distance, distance, distance, distance)

    @property
    def least(self) -> float:
        """The least of the four: what the domain keeps in every direction."""
        return min(self.ahead, self.astern, self.starboard, self.port)

    def inner(self, length: float, width: float) -> tuple[float, float, float, float]:
        """The rectangle (x_min, x_max, y_min, y_max; x ahead, y to port, from the vessel's
        centre) whose points within :attr:`least` make the domain: the footprint grown by
        each distance less the least."""
        r = self.least
        return (-0.5 * length - (self.astern - r), 0.5 * length + (self.ahead - r),
                -0.5 * width - (self.starboard - r), 0.5 * width + (self.port - r))

    def distance(self, local: Array, length: float, width: float,
                 stretch: float = 0.0) -> Array:
        """(N,) m: how far each of ``local`` ((N, 2), in the vessel's frame) lies outside the
        domain's inner rectangle (that rectangle lengthened by ``stretch`` at both ends):
        below :attr:`least` it is inside the domain; negative inside the rectangle."""
        x0, x1, y0, y1 = self.inner(length, width)
        cx, cy = 0.5 * (x0 + x1), 0.5 * (y0 + y1)
        hx, hy = 0.5 * (x1 - x0) + stretch, 0.5 * (y1 - y0)
        qa = np.abs(local[:, 0] - cx if cx else local[:, 0]) - hx
        qc = np.abs(local[:, 1] - cy if cy else local[:, 1]) - hy
        outside = np.hypot(np.maximum(qa, 0.0), np.maximum(qc, 0.0))
        return outside + np.minimum(np.maximum(qa, qc), 0.0)

    def corners(self, length: float, width: float) -> Array:
        """(4, 2) the inner rectangle's corners in the vessel's frame, anticlockwise."""
        x0, x1, y0, y1 = self.inner(length, width)
        return np.array([[x1, y1], [x0, y1], [x0, y0], [x1, y0]])

    def outline(self, length: float, width: float, quad_segs: int = 8) -> Array:
        """(K, 2) the domain's boundary in the vessel's frame (x ahead, y to port): the
        points :attr:`least` from its inner rectangle, a rounded rectangle (for drawing)."""
        x0, x1, y0, y1 = self.inner(length, width)
        ring = shapely.box(x0, y0, x1, y1).buffer(self.least, quad_segs=quad_segs).exterior
        return np.asarray(ring.coords, dtype=float)

    def as_dict(self) -> dict[str, object]:
        return {"model": self.model, "ahead": self.ahead, "astern": self.astern,
                "starboard": self.starboard, "port": self.port}


def qsd_radii(length: float, speed: float) -> tuple[float, float, float, float]:
    """Wang's quaternion ship domain for a vessel ``length`` m long at ``speed`` m/s: the
    radii (m) from its centre fore, aft, to starboard and to port (module docstring)."""
    knots = speed / KNOT
    if knots <= 0.0:
        return length, length, 0.2 * length, 0.2 * length
    k_ad = 10.0 ** (0.3591 * math.log10(knots) + 0.0952)
    k_dt = 10.0 ** (0.5441 * math.log10(knots) - 0.0795)
    reach = math.hypot(k_ad, 0.5 * k_dt)
    return (length * (1.0 + 1.34 * reach), length * (1.0 + 0.67 * reach),
            length * (0.2 + k_dt), length * (0.2 + 0.75 * k_dt))


def auto_domain(vessel: TrafficVessel, speed: float, closing: float, floor: float
                ) -> ShipDomain:
    """The harbour domain of ``vessel`` at ``speed`` m/s, own ship closing on it at
    ``closing`` m/s, never under ``floor`` m (module docstring)."""
    length, width = vessel.length, vessel.width
    fore, aft, starb, port = qsd_radii(length, speed)
    # Fujii and Tanaka's harbour scale on what the QSD adds beyond the still vessel's radii
    # (L fore and aft, 0.2 L abeam).
    fore = length + HARBOUR_ALONG * (fore - length)
    aft = length + HARBOUR_ALONG * (aft - length)
    starb = 0.2 * length + HARBOUR_ACROSS * (starb - 0.2 * length)
    port = 0.2 * length + HARBOUR_ACROSS * (port - 0.2 * length)
    extra = CLOSING_S * max(closing, 0.0)
    return ShipDomain(max(fore - 0.5 * length + extra, floor),
                      max(aft - 0.5 * length + extra, floor),
                      max(starb - 0.5 * width + extra, floor),
                      max(port - 0.5 * width + extra, floor), "auto")


def domain_for(settings: ColregsSettings, own: Vessel, vessel: TrafficVessel, speed: float,
               closing: float) -> ShipDomain:
    """The domain own ship keeps from ``vessel``: round (a given safety distance) or auto."""
    floor = settings.distance(own.length)
    if not settings.auto:
        return ShipDomain.round(floor)
    return auto_domain(vessel, speed, closing, floor)


def closing_speed(own_velocity: ArrayLike, vessel_velocity: ArrayLike) -> float:
    """m/s: how fast two vessels of these velocities ((2,) each) close, at most."""
    return float(np.hypot(*(np.asarray(vessel_velocity, float) -
                            np.asarray(own_velocity, float))))


def nominal_domain(settings: ColregsSettings, own: Vessel, vessel: TrafficVessel,
                   nominal_t: Array, nominal_xy: Array) -> ShipDomain:
    """``vessel``'s domain for own ship sailing ``nominal_xy`` ((N, 2)) at ``nominal_t``
    ((N,) s; its route with no traffic, at its cruise speed): the vessel's speed, and how fast
    the two close, where the nominal passage comes closest to it."""
    if not settings.auto:
        return ShipDomain.round(settings.distance(own.length))
    gap = np.hypot(*(positions(vessel, nominal_t) - nominal_xy).T)
    k = int(np.argmin(gap))
    w = velocities(vessel, nominal_t[k:k + 1])[0]
    j = min(k, len(nominal_t) - 2)
    mine = (nominal_xy[j + 1] - nominal_xy[j]) / max(nominal_t[j + 1] - nominal_t[j], 1e-9) \
        if len(nominal_t) > 1 else np.zeros(2)
    return domain_for(settings, own, vessel, float(np.hypot(*w)), closing_speed(mine, w))
