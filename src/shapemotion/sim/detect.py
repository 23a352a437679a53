"""Detection: every contact of every mover, missing none deeper than the tolerance.

Proven when the tracks carry a ``speed_bound`` (docs/math.md, "Guarantees between
samples", which lists the floating-point and pymunk assumptions); resting on the
chord-sum estimate of :func:`~shapemotion.sim.bound.path_bound` otherwise.

The first grid holds every mover's own evenly spaced samples on the common
``s``. One ``shape_query`` per sample and convex piece, with the pieces grown by
``R >= δ/2`` (δ the motion bound of the neighbouring steps), proves both
neighbouring steps clear when it finds nothing; whatever it does find comes
with its exact distance. Then, per mover, :mod:`~shapemotion.sim.refine`
bisects the steps that could hide a contact, :mod:`~shapemotion.sim.intervals`
locates each contact interval and its deepest point, and
:mod:`~shapemotion.sim.clearance` bounds the clearance to the tolerance.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from shapemotion import model
from shapemotion.sim.bound import TravelBound
from shapemotion.sim.checks import check_limits, check_track, track_poses
from shapemotion.sim.clearance import search_clearance
from shapemotion.sim.contact import ContactGeometry, deepest_pair, placed, shape_core
from shapemotion.sim.intervals import contact_runs
from shapemotion.sim.query import Querier
from shapemotion.sim.records import Clearance, Contact, MoverCollision, Scene, Track
from shapemotion.sim.refine import MoverSearch
from shapemotion.sim.space import build

__all__ = ["Detector", "detect_contacts", "run_detection"]


class Detector:
    """Detection over a whole scene: the movers, their querier and the first grid.

    Other ids number the obstacles ``0 .. n_obs − 1``, then the movers.
    """

    def __init__(self, tracks, checked, scene: Scene, names: Sequence[str]):
        self.tracks = list(tracks)
        self.n_mov = len(tracks)
        self.n_obs = scene.n_obstacles
        self.r_max = [r for _, r in checked]
        self.tol = [float(t.tolerance) for t in tracks]
        self.tol_arr = np.asarray(self.tol)
        self.names = list(names) + [t.name for t in tracks]
        self.querier = Querier(self.tracks, checked, scene)
        self.space = scene.space
        self.static_bb = scene.static_bb
        self.r_cap = math.inf  # set by run(): no radius beyond it can find more
        self.travel: list[TravelBound] = []  # set by run(): per track, on the first grid

    def _scene_extent(self, poses: list) -> float:
        """A radius beyond which nothing else can be: twice the scene's diagonal."""
        lo = np.full(2, math.inf)
        hi = np.full(2, -math.inf)
        if self.static_bb is not None:
            lo = np.minimum(lo, self.static_bb[:2])
            hi = np.maximum(hi, self.static_bb[2:])
        for p, r in zip(poses, self.r_max, strict=True):
            lo = np.minimum(lo, p[:, :2].min(axis=0) - r)
            hi = np.maximum(hi, p[:, :2].max(axis=0) + r)
        return 2.0 * float(np.hypot(*(hi - lo))) + 4.0 * max(self.r_max)

    def _first_radii(self, searches: list, bounds: np.ndarray) -> list:
        """Query radius per mover and grid point: R >= δ/2 on both neighbouring steps."""
        radii = []
        for ms in searches:
            dc = ms.to_any(bounds)
            adj = np.maximum(np.concatenate([dc, [0.0]]), np.concatenate([[0.0], dc]))
            # Rounded up to a power of 2^(1/8): a larger radius is as safe, and a
            # steady motion then keeps one radius instead of paying for a radius
            # change at every sample.
            r = np.maximum(0.5 * adj * (1.0 + 1e-6), 1e-12)
            radii.append(np.exp2(np.ceil(np.log2(r) * 8.0) / 8.0).tolist())
        return radii

    def _first_grid(self, poses: list, radii: list, active: list) -> list:
        """Hits of every active mover at every grid point (None: nothing within R)."""
        q = self.querier
        n = len(poses[0])
        found = [[None] * n for _ in range(self.n_mov)]
        plist = [p.tolist() for p in poses]
        if self.n_mov == 1:
            if active:
                found[0] = q.sweep(plist[0], radii[0])
            return found
        for k in range(n):
            for j in range(self.n_mov):
                q.place(j, *plist[j][k])
            for i in active:
                x, y, th = plist[i][k]
                found[i][k] = q.query(i, x, y, th, radii[i][k])
        return found

    def run(self) -> list[MoverSearch]:
        """Detect and measure every mover; one finished :class:`MoverSearch` each."""
        s = np.unique(np.concatenate([np.linspace(0.0, 1.0, int(t.samples)) for t in self.tracks]))
        poses = [track_poses(t, s) for t in self.tracks]
        # one pass of the motion bound over the first grid; sub-steps reuse it
        self.travel = [TravelBound(t, s, r) for t, r in zip(self.tracks, self.r_max, strict=True)]
        bounds = np.stack([tb.steps for tb in self.travel])
        self.r_cap = self._scene_extent(poses)
        searches = [MoverSearch(self, i) for i in range(self.n_mov)]
        active = [i for i, ms in enumerate(searches) if ms.has_others]
        radii = self._first_radii(searches, bounds)
        found = self._first_grid(poses, radii, active)
        for i in active:
            ms = searches[i]
            ms.points.load_grid(s, bounds, np.asarray(radii[i]), found[i], ms.probe)
            ms.refine()
            if ms.has_targets:
                ms.found = contact_runs(ms)
            search_clearance(ms)
        return searches


def detect_contacts(
    tracks: Sequence[Track], obstacles: Sequence[model.Obstacle] = (), *, scene: Scene | None = None
) -> tuple[MoverCollision, ...]:
    """Every contact of every mover with the obstacles and with the other movers.

    Parameters
    ----------
    tracks : sequence of Track
    obstacles : sequence of model.Obstacle
    scene : Scene, optional
        A space built by :func:`~shapemotion.sim.build_space` from the same
        tracks and obstacles and **no props**; built here when omitted.

    Returns
    -------
    tuple of MoverCollision
        One per track, in order. Contacts between two movers are found once and
        reported to both (kind ``"mover"``, normal flipped for the second).

    Examples
    --------
    >>> from shapemotion.geometry import box_vertices
    >>> go = lambda s: np.outer(s, [2.0, 0.0, 0.0]) - [1.0, 0.0, 0.0]  # x from -1 to 1
    >>> t = Track("sq", (box_vertices(0.5, 0.5),), 0.36, go, 3, 1e-3)
    >>> (m,) = detect_contacts([t], [model.Obstacle("post", model.Circle((0.0, 0.5), 0.3))])
    >>> m.collided, round(m.max_depth, 3)  # the post's bottom is 0.05 below the top edge
    (True, 0.05)
    """
    tracks = list(tracks)
    check_limits(tracks, obstacles)
    return run_detection(tracks, [check_track(t) for t in tracks], obstacles, scene)


class _ContactGeometry:
    """Exact contact geometry of a mover against an other id, at one parameter s."""

    def __init__(self, det: Detector, checked, scene: Scene):
        self.det = det
        self.pieces = [p for p, _ in checked]
        self.scene = scene
        self._cores: dict | None = None

    def _obstacle(self, x_id: int) -> list:
        if self._cores is None:  # built once, only when some contact needs it
            self._cores = {}
            for shape, owner in self.scene.owner.items():
                if owner < self.det.n_obs:
                    self._cores.setdefault(owner, []).append(shape_core(shape))
        return self._cores[x_id]

    def _mover(self, j: int, s: float) -> list:
        pose = track_poses(self.det.tracks[j], np.array([s]))[0]
        return [placed(p, pose) for p in self.pieces[j]]

    def at(self, i: int, x_id: int, s: float) -> ContactGeometry:
        """Geometry of mover i against x_id at s (the deepest pair of pieces)."""
        n_obs = self.det.n_obs
        other = (
            self._obstacle(x_id)
            if x_id < n_obs
            else [(p, 0.0) for p in self._mover(x_id - n_obs, s)]
        )
        return deepest_pair(self._mover(i, s), other)


def _contacts_per_mover(det: Detector, tracks, searches, geometry) -> list[list[Contact]]:
    """Every mover's contacts, with their exact geometry at the deepest point."""
    n_obs = det.n_obs
    per: list[list[Contact]] = [[] for _ in tracks]
    for i, ms in enumerate(searches):
        if not ms.has_targets or ms.points.count == 0:
            continue
        for x_id, s0, s1, _d, sd, _rec in ms.found:
            g = geometry.at(i, x_id, float(sd))
            depth = max(0.0, -g.signed_distance)
            span = (float(s0), float(s1))
            if x_id < n_obs:
                per[i].append(
                    Contact(
                        det.names[x_id],
                        "obstacle",
                        *span,
                        depth,
                        float(sd),
                        g.point,
                        g.mover_point,
                        g.normal,
                    )
                )
            else:
                j = x_id - n_obs
                per[i].append(
                    Contact(
                        tracks[j].name,
                        "mover",
                        *span,
                        depth,
                        float(sd),
                        g.point,
                        g.mover_point,
                        g.normal,
                    )
                )
                # seen from the other mover: the roles of the points swap
                flipped = (-g.normal[0] + 0.0, -g.normal[1] + 0.0)
                per[j].append(
                    Contact(
                        tracks[i].name,
                        "mover",
                        *span,
                        depth,
                        float(sd),
                        g.mover_point,
                        g.point,
                        flipped,
                    )
                )
    return per


def _clearance(det: Detector, ms: MoverSearch, contacts) -> Clearance:
    """The probe's best distance, or, for a mover in contact, its deepest contact.

    Both searches are exact to the tolerance (on the bound's premises); the deepest
    contact's depth is exact at its parameter, while the probe's values carry pymunk's nudges
    (``NUDGE``, symmetric-overlap nudges). So ``clearance.min == −max_depth``
    whenever the mover collides, unless the probe saw an overlap deeper by more
    than the tolerance (which the motion bound rules out).
    """
    best = ms.probe.best
    if not (ms.has_others and math.isfinite(best[0])):
        return Clearance(None, None, None)
    deepest = max(contacts, key=lambda c: c.max_depth, default=None)
    if (
        deepest is not None
        and deepest.max_depth > 0.0
        and -float(best[0]) <= deepest.max_depth + ms.tolerance
    ):
        return Clearance(-deepest.max_depth, deepest.s_max_depth, deepest.with_)
    return Clearance(float(best[0]), float(best[1]), det.names[best[2]])


def run_detection(tracks, checked, obstacles, scene=None) -> tuple[MoverCollision, ...]:
    """:func:`detect_contacts` for tracks already checked, in ``scene`` if given."""
    if not tracks:
        return ()
    if scene is None:
        scene = build(tracks, checked, obstacles, (), (0.0, 0.0))
    det = Detector(tracks, checked, scene, [o.name for o in obstacles])
    searches = det.run()
    per = _contacts_per_mover(det, tracks, searches, _ContactGeometry(det, checked, scene))
    out = []
    for i, (t, ms) in enumerate(zip(tracks, searches, strict=True)):
        cs = tuple(sorted(per[i], key=lambda c: (c.s_start, c.s_end, c.kind, c.with_)))
        clear = _clearance(det, ms, cs)
        out.append(
            MoverCollision(
                name=t.name,
                collided=bool(cs),
                first_contact_s=min(c.s_start for c in cs) if cs else None,
                contact_fraction=union_length([(c.s_start, c.s_end) for c in cs]),
                max_depth=max((c.max_depth for c in cs), default=0.0),
                contacts=cs,
                clearance=clear,
                queries=int(det.querier.queries[i]),
            )
        )
    return tuple(out)


def union_length(intervals) -> float:
    """Total length of the union of intervals ``[(a, b), ...]``.

    >>> union_length([(0.0, 0.5), (0.25, 1.0), (2.0, 2.5)])
    1.5
    """
    total, end = 0.0, -math.inf
    for a, b in sorted(intervals):
        if b <= end:
            continue
        total += b - max(a, end)
        end = b
    return float(total)
