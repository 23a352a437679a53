"""Playback in pymunk: collision detection between samples, and a physics pass for props.

Movers are **kinematic** bodies made of their convex pieces; obstacles are static
shapes; props are dynamic bodies that the movers push. Every mover moves on the
common parameter ``s ∈ [0, 1]`` (simulated time is ``s × duration``).

Detection (:func:`detect_contacts`) misses no contact deeper than the tolerance,
whatever the sample count, *proven* for tracks that carry a ``speed_bound`` (the
pipeline's movers) under the assumptions of docs/math.md ("Guarantees between
samples": IEEE 754 doubles, the libm's cos/sin accuracy, pymunk's query distances up
to its nudges); for a track without one it rests on an estimate:

* Between two parameters ``a < b`` every point of a body travels at most ``δ``
  (:mod:`.bound`: proven from the track's ``speed_bound``, else the chord-sum
  estimate :func:`path_bound`). A signed distance ``d`` to anything
  else then changes by at most ``δ`` (by ``δ_i + δ_j`` between two movers), so
  on ``[a, b]`` it stays above ``(d(a) + d(b) − δ) / 2``.
* One ``Space.shape_query`` per sample and convex piece, with the pieces grown by
  ``R ≥ δ/2`` (:mod:`.query`, with pymunk's traps), proves both neighbouring
  steps clear when it finds nothing; whatever it does find comes with its exact
  distance. Only steps where the bound fails are bisected (:mod:`.refine`).
* Contact intervals are located by bisection in ``s`` and the deepest point of
  each by branch and bound plus a polish (:mod:`.intervals`).
* The clearance, the minimum of the signed distance over the whole motion, has
  its own branch and bound on the same lower bound (:mod:`.clearance`).

The physics pass (:func:`simulate_props`, :mod:`.props`) steps the space with the
props added. The modules: :mod:`.records` (Track and the results), :mod:`.checks`,
:mod:`.bound`, :mod:`.space`, :mod:`.query`, :mod:`.points`, :mod:`.refine`,
:mod:`.intervals`, :mod:`.clearance`, :mod:`.detect`, :mod:`.props`, :mod:`.culling`,
:mod:`.prop_contacts` (the movers' contacts with the props), :mod:`.playback`.
"""

from __future__ import annotations

from shapemotion.sim.bound import path_bound
from shapemotion.sim.checks import check_limits
from shapemotion.sim.detect import detect_contacts
from shapemotion.sim.playback import play
from shapemotion.sim.props import physics_steps, simulate_props
from shapemotion.sim.records import (
    Clearance,
    Contact,
    MoverCollision,
    PlaybackResult,
    PropResult,
    Scene,
    Track,
)
from shapemotion.sim.space import build_space

__all__ = [
    "Clearance",
    "Contact",
    "MoverCollision",
    "PlaybackResult",
    "PropResult",
    "Scene",
    "Track",
    "build_space",
    "check_limits",
    "detect_contacts",
    "path_bound",
    "physics_steps",
    "play",
    "simulate_props",
]
