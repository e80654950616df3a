"""Cable state from a mask and a depth image: 3D points, clustering, the ordered node chain.

1. The depth image, Gaussian-filtered within the mask (normalised convolution, so neither the
   table nor missing pixels bleed in), is registered to the mask and back-projected: the
   cable surface points P.
2. Euclidean clustering (cKDTree radius graph) drops noise; the cable is the cluster at the
   fixed-end marker plus the clusters within ``bridge_gap_m`` of it (missing depth can
   split the cloud), or on the far side of a known slot it runs through (a retaining clip's
   lips hide it there); everything else (look-alike pixels elsewhere) is dropped.
3. Where the cable lies on the table its axis runs at height r above the plane (first from the
   resting surface points' top height 2r, then refined by fitting the cylinder about the chain of
   step 4, :func:`cylinder_radius`); where a stretch is held up (a stiff cable standing out of
   a clip after a place), a radius below its local top (:func:`axis_heights`). Every pixel of the
   mask components holding the kept points, with or without depth, has its viewing ray cut at
   that axis height: for a cylinder these points spread symmetrically about the axis.
4. Reeb-graph-style chain: geodesic distance from the fixed end over a radius neighbour graph of
   the axis points seen in plan (scipy.sparse.csgraph.dijkstra), level sets every max(``level_spacing_m``, r), their
   centroids in order, closed at the clamp and at the (flat) free end; the length is the arc
   length of that polyline, and Q nodes are spaced equally along it from the fixed end. Before
   the level sets, the axis points farther than a diameter (+ 3 px) from the shortest path to the
   farthest point are dropped (:func:`near_main_path`): a side branch bridged to the cable, such as
   a clip's shaded faces that the colour test finds in a black cable's colour, would pull the
   centroids off the cable.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy import ndimage, sparse
from scipy.sparse import csgraph
from scipy.spatial import cKDTree

from nailkit.checks import Validated, require_positive
from nailkit.errors import DesignError
from nailkit.limits import MAX_TASK_NODES, check_count
from nailkit.camera_model import CameraModel
from nailkit.errors import PerceptionError
from nailkit.perception.plane import Plane
from nailkit.polyline import polyline_length, resample
from nailkit.tolerances import TOL
from nailkit.units import m_to_mm


BRANCH_MARGIN_PX = 3
"""Axis points farther than the cable's diameter and this many pixels from the chain's main path are a side branch,
not cable (:func:`near_main_path`), px."""


@dataclass(frozen=True)
class CableSettings(Validated):
    """Parameters of the cable estimate."""

    n_nodes: int = 20
    """Q, nodes of the chain (>= 3)."""
    filter_sigma_px: float = 1.5
    """Gaussian filter of the depth image, px."""
    cluster_tolerance_m: float = 0.004
    """Euclidean clustering distance, m."""
    min_cluster_points: int = 8
    """Clusters smaller than this are noise."""
    bridge_gap_m: float = 0.02
    """Clusters / graph pieces closer than this to the cable join it, m."""
    level_spacing_m: float = 0.004
    """Smallest spacing of the geodesic level sets (they are at least a cable radius apart), m."""
    min_pixels: int = 40
    """Fewer cable pixels than this: the cable is not visible."""
    max_height_m: float = 0.04
    """Surface points higher than this above the table do not rest on it: the cable's radius is measured below
    this, m."""
    max_raised_height_m: float = 0.3
    """Surface points higher than this above the table are not cable (a stiff stretch that a clip or its own
    bending holds up stands lower), m."""
    raised_margin_m: float = 0.008
    """Where the cable's local top stands more than this above a resting cable's top (2 r), the cable is held up
    there: its axis lies a radius below that top, not a radius above the table, m."""
    border_margin_px: int = 2
    """Cable pixels this close to the border mean the cable leaves the field of view, px."""

    def validate(self) -> "CableSettings":
        if self.n_nodes < 3:
            raise DesignError("n_nodes", self.n_nodes, "the node chain needs at least 3 nodes")
        check_count("n_nodes", self.n_nodes, MAX_TASK_NODES, "MAX_TASK_NODES", "the node chain")
        if not (isinstance(self.border_margin_px, (int, np.integer)) and self.border_margin_px >= 0):
            raise DesignError("border_margin_px", self.border_margin_px, "must be an integer >= 0")
        for attr in ("filter_sigma_px", "cluster_tolerance_m", "bridge_gap_m", "level_spacing_m", "max_height_m",
                     "max_raised_height_m", "raised_margin_m"):
            require_positive(attr, getattr(self, attr))
        if not self.max_raised_height_m >= self.max_height_m:
            raise DesignError("max_raised_height_m", self.max_raised_height_m,
                              f"must be at least max_height_m = {self.max_height_m:g} m")
        return self


@dataclass(frozen=True, eq=False)
class CableEstimate:
    """The perceived cable (world frame, m)."""

    nodes_m: np.ndarray
    """Q nodes from the fixed end, (Q, 3)."""
    polyline_m: np.ndarray
    """The fine level-set centreline the nodes are sampled from, (M, 3)."""
    fixed_end_m: np.ndarray
    """Axis point where the cable leaves the clamp, (3,)."""
    length_m: float
    """Estimated length, m."""
    diameter_m: float
    """Estimated diameter (twice the axis height above the table), m."""
    pixels: tuple[np.ndarray, np.ndarray]
    """Rows and columns of the pixels used (for overlays and for excluding the cable from slots)."""
    leaves_view_m: np.ndarray | None = None
    """Where the cable runs out of the image, on its axis plane, (3,) m; None when the whole cable is in view (the
    chain ends at its free end). When set, the chain ends before that point and ``length_m`` is a lower bound."""


def filtered_depth(depth_m: np.ndarray, support: np.ndarray, sigma_px: float) -> tuple[np.ndarray, np.ndarray]:
    """Gaussian-filtered depth over ``support`` (normalised convolution) and the filter weight, cropped-fast."""
    rows, cols = np.nonzero(support)
    pad = int(np.ceil(4 * sigma_px)) + 1
    r0, r1 = max(rows.min() - pad, 0), min(rows.max() + pad + 1, support.shape[0])
    c0, c1 = max(cols.min() - pad, 0), min(cols.max() + pad + 1, support.shape[1])
    w = support[r0:r1, c0:c1].astype(np.float64)
    num = ndimage.gaussian_filter(depth_m[r0:r1, c0:c1] * w, sigma_px, mode="constant")
    den = ndimage.gaussian_filter(w, sigma_px, mode="constant")
    depth, weight = np.zeros(support.shape), np.zeros(support.shape)
    weight[r0:r1, c0:c1] = den
    depth[r0:r1, c0:c1] = np.divide(num, den, out=np.zeros_like(num), where=den > TOL.weight)
    return depth, weight


def _components(points: np.ndarray, radius: float) -> np.ndarray:
    """Connected-component label per point of the radius graph."""
    pairs = cKDTree(points).query_pairs(radius, output_type="ndarray")
    graph = sparse.coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(len(points),) * 2)
    return csgraph.connected_components(graph, directed=False)[1]


def slot_of_points(points_m: np.ndarray, plane: Plane, slots: Sequence, margin_m: float) -> np.ndarray:
    """Per point (N, 3), the index of the known slot whose footprint, grown by ``margin_m`` on every side, holds it
    in the table plane; -1 where none does (``slots``: :class:`~nailkit.perception.task_config.SlotEstimate`)."""
    inside = np.full(len(points_m), -1)
    for index, slot in enumerate(slots):
        axis = np.asarray(slot.axis, dtype=float)
        across = np.cross(plane.n, axis)
        offset = np.asarray(points_m) - np.asarray(slot.centre_m, dtype=float)
        held = ((np.abs(offset @ axis) <= slot.length_m / 2 + margin_m)
                & (np.abs(offset @ across) <= slot.width_m / 2 + margin_m))
        inside[held & (inside < 0)] = index
    return inside


def _share_a_slot(slot_of: np.ndarray | None, first: np.ndarray, second: np.ndarray) -> bool:
    """True if the points ``first`` and ``second`` (boolean selections) both have points in one known slot."""
    if slot_of is None:
        return False
    return bool(set(slot_of[first].tolist()) & set(slot_of[second].tolist()) - {-1})


def _grow_from(labels: np.ndarray, points: np.ndarray, seeds: np.ndarray, gap: float, min_size: int,
               slot_of: np.ndarray | None = None) -> np.ndarray:
    """Boolean selection: the components holding ``seeds`` plus those within ``gap`` of the selection, or sharing a
    known slot with it (``slot_of``: per point, :func:`slot_of_points`; the cable runs on under a clip's lips)."""
    sizes = np.bincount(labels)
    selected = np.zeros(len(sizes), dtype=bool)
    selected[np.unique(labels[seeds])] = True
    candidates = [k for k in np.flatnonzero(sizes >= min_size) if not selected[k]]
    trees = {k: cKDTree(points[labels == k]) for k in candidates}
    grew = True
    while grew and candidates:
        grew = False
        chosen_points = selected[labels]
        chosen = cKDTree(points[chosen_points])
        for k in list(candidates):
            if (np.isfinite(trees[k].query(chosen.data, k=1, distance_upper_bound=gap)[0]).any()
                    or _share_a_slot(slot_of, labels == k, chosen_points)):
                selected[k] = True
                candidates.remove(k)
                grew = True
        # one pass per growth step keeps the chain of bridges honest
    return selected[labels]


def _slot_bridge(points: np.ndarray, piece: np.ndarray, main: np.ndarray, slot_of: np.ndarray | None):
    """The shortest bridge (length, piece point, main point) between points of ``piece`` and ``main`` (indices)
    inside one known slot, or None."""
    if slot_of is None:
        return None
    best = None
    for slot in set(slot_of[piece].tolist()) & set(slot_of[main].tolist()) - {-1}:
        ends, starts = piece[slot_of[piece] == slot], main[slot_of[main] == slot]
        dist, nearest = cKDTree(points[starts]).query(points[ends], k=1)
        i = int(np.argmin(dist))
        if best is None or dist[i] < best[0]:
            best = (dist[i], ends[i], starts[nearest[i]])
    return best


def _connect_pieces(points: np.ndarray, graph: sparse.coo_matrix, gap: float,
                    slot_of: np.ndarray | None = None) -> sparse.csr_matrix:
    """Add the shortest bridge between graph pieces, repeatedly, so gaps in the mask are crossed: one of at most
    ``gap``, or one inside a known slot (``slot_of``: per point, :func:`slot_of_points`), where lips hide it."""
    graph = graph.tocsr()
    count, labels = csgraph.connected_components(graph, directed=False)
    while count > 1:
        best = None
        main = labels == np.bincount(labels).argmax()
        tree = cKDTree(points[main])
        main_index = np.flatnonzero(main)
        for k in np.unique(labels[~main]):
            piece = np.flatnonzero(labels == k)
            dist, nearest = tree.query(points[piece], k=1)
            i = int(np.argmin(dist))
            bridge = (dist[i], piece[i], main_index[nearest[i]]) if dist[i] <= gap else _slot_bridge(
                points, piece, main_index, slot_of)
            if bridge is not None and (best is None or bridge[0] < best[0]):
                best = bridge
        if best is None:
            break
        graph = (graph + sparse.coo_matrix(([best[0]], ([best[1]], [best[2]])), shape=graph.shape)).tocsr()
        count, labels = csgraph.connected_components(graph, directed=False)
    return graph


def border_pixels(mask: np.ndarray, margin_px: int) -> np.ndarray:
    """``mask``'s pixels within ``margin_px`` of the image border (none for 0), as a mask."""
    height, width = mask.shape
    inner = np.zeros(mask.shape, dtype=bool)
    inner[margin_px:height - margin_px, margin_px:width - margin_px] = True
    return mask & ~inner


def touches_border(mask: np.ndarray, margin_px: int) -> bool:
    """True if ``mask`` has a pixel within ``margin_px`` of the image border (never for 0)."""
    return bool(border_pixels(mask, margin_px).any())


def _near_footprint(points_m: np.ndarray, plane: Plane, footprint: cKDTree, distance_m: float) -> np.ndarray:
    """Indices of the points whose in-plane distance to the marker footprint is at most ``distance_m``."""
    gap = footprint.query(points_m @ plane.basis().T, k=1, distance_upper_bound=distance_m)[0]
    return np.flatnonzero(np.isfinite(gap))


def _footprint_sources(points_m: np.ndarray, plane: Plane, footprint: cKDTree, distance_m: float,
                       tolerance_m: float) -> np.ndarray:
    """Indices of the axis points the chain starts from: those within ``distance_m`` of the marker footprint (in
    plane); if none, those within ``distance_m`` of the nearest one, when it lies within ``tolerance_m`` (the seeds'
    reach): where the cable rises into the clamp its axis height is underestimated, and an oblique view then casts
    its axis points a few millimetres off the footprint."""
    sources = _near_footprint(points_m, plane, footprint, distance_m)
    if len(sources) or not len(points_m):
        return sources
    nearest = float(footprint.query(points_m @ plane.basis().T, k=1)[0].min())
    return _near_footprint(points_m, plane, footprint, nearest + distance_m) if nearest <= tolerance_m else sources


def near_main_path(in_plan_m: np.ndarray, geodesic: np.ndarray, predecessors: np.ndarray, candidates: np.ndarray,
                   reach_m: float) -> np.ndarray:
    """Mask of the points (N, 3, seen in plan) within ``reach_m`` of the shortest path from the fixed end to the
    farthest of the ``candidates`` (a mask; ``geodesic`` and ``predecessors`` from the Dijkstra search, -9999 at a
    source). A side branch, such as a fixture's shaded edge in the cable's colour bridged to the cable, falls
    away; the cable itself lies within its diameter of the path (which hugs the inside of its bends). No candidate:
    none is near."""
    index = np.flatnonzero(candidates)
    if index.size == 0:
        return np.zeros(len(in_plan_m), dtype=bool)
    point = int(index[np.argmax(geodesic[index])])
    path = [point]
    while predecessors[point] >= 0:
        point = int(predecessors[point])
        path.append(point)
    return cKDTree(in_plan_m[path]).query(in_plan_m, k=1)[0] <= reach_m


def level_set_chain(axis_points: np.ndarray, geodesic: np.ndarray, radius: float, pixel_m: float,
                    footprint: cKDTree, plane: Plane, camera_m: np.ndarray, settings: CableSettings,
                    free_end: bool = True) -> np.ndarray:
    """Ordered centreline (M, 3) from the fixed end to the free end.

    Centroids of the geodesic level sets (spacing ``level_spacing_m`` or half a diameter,
    whichever is larger); the start is moved back along the first centroids to the marker
    footprint; the last few centroids (the level sets are skewed near the flat end) give way
    to a straight tail continuing the chain, ending at the farthest tail point plus half a
    pixel ``pixel_m``, corrected for the view from ``camera_m``. ``free_end`` False (the points
    stop where the cable leaves the image, not at its end): the chain ends at the last centroid.
    """
    spacing = max(settings.level_spacing_m, radius)
    level = np.floor(geodesic / spacing).astype(int)
    counts = np.bincount(level)
    used = counts > 0
    centroids = np.stack([np.bincount(level, axis_points[:, k])[used] / counts[used] for k in range(3)], axis=1)
    if len(centroids) < 4:
        raise PerceptionError("cable", "the visible cable is too short for a node chain")
    start_direction = centroids[2] - centroids[0]
    start_direction /= np.linalg.norm(start_direction)
    gap = footprint.query(centroids[0] @ plane.basis().T, k=1)[0]
    fixed_end = centroids[0] - gap * start_direction
    if not free_end:
        return np.vstack([fixed_end, centroids])
    # free end: the last ~max(2.5 r, 16 mm) is taken as straight, continuing the chain before it
    reference = max(len(centroids) - 1 - int(np.ceil(max(2.5 * radius, 0.016) / spacing)), 1)
    baseline = min(int(np.ceil(max(2 * radius, 0.012) / spacing)), reference)
    end_direction = centroids[reference] - centroids[reference - baseline]
    end_direction /= np.linalg.norm(end_direction)
    level_geodesic = np.bincount(level, geodesic)[used] / counts[used]
    tail_points = axis_points[geodesic >= level_geodesic[reference]]
    reach = float(((tail_points - centroids[reference]) @ end_direction).max())
    reach += 0.5 * pixel_m  # the last pixel centre lies half a pixel inside the end
    # the outermost ray grazes the end's rim 2r or 0 high, and is cut r off that: step back r tan(ray angle)
    ray = centroids[reference] + reach * end_direction - camera_m
    reach -= radius * abs(ray @ end_direction) / abs(ray @ plane.n)
    free_end = centroids[reference] + reach * end_direction
    return np.vstack([fixed_end, centroids[: reference + 1], free_end])


def cylinder_radius(points_m: np.ndarray, heights_m: np.ndarray, chain_m: np.ndarray, plane: Plane) -> float | None:
    """Radius of a cylinder lying on ``plane`` along ``chain_m`` through surface points (N, 3), m.

    A point at height h and in-plane distance d from the axis lies on the cylinder when
    d^2 + (h - r)^2 = r^2, i.e. r = (d^2 + h^2) / 2h; the median over the points well above
    the table is robust to stray table pixels at the mask edge and unbiased by depth noise
    (unlike a height percentile of smoothed depth on a few-pixel-wide cable). None if too few.
    """
    top = heights_m > 0.3 * np.percentile(heights_m, 95) if len(heights_m) else np.zeros(0, dtype=bool)
    if np.count_nonzero(top) < 10:
        return None
    basis = plane.basis()
    dense = resample(chain_m, max(int(polyline_length(chain_m) / 0.001), 2) + 1)
    d = cKDTree(dense @ basis.T).query(points_m[top] @ basis.T, k=1)[0]
    h = heights_m[top]
    return float(np.median((d**2 + h**2) / (2 * h)))


def move_along_rays(points_m: np.ndarray, camera_m: np.ndarray, plane: Plane, rise_m) -> np.ndarray:
    """Points (N, 3) moved along their viewing rays from ``camera_m`` so they rise by ``rise_m`` (m, one or one per
    point) above ``plane``."""
    rays = points_m - camera_m
    return points_m + rays * (rise_m / (rays @ plane.n))[:, None]


def axis_heights(shape: tuple[int, int], pixels: tuple[np.ndarray, np.ndarray],
                 surface: tuple[np.ndarray, np.ndarray, np.ndarray], radius: float, window_px: int,
                 margin_m: float) -> np.ndarray:
    """Height of the cable's axis above the table (m) at each of ``pixels`` (rows, cols) of an image of ``shape``.

    ``surface`` holds the rows, columns and heights above the table of the surface points seen. The cable's
    local top is the highest surface point within ``window_px`` (a square window); where it stands more than
    ``margin_m`` above a resting cable's top 2 ``radius``, the cable is held up and its axis lies ``radius``
    below that top; up to half the margin, the cable rests on the table, its axis ``radius`` above it; in
    between, the axis rises linearly from the one to the other (no step, so the chain's graph stays joined).
    """
    rows, cols, heights = surface
    pad = window_px
    r0, r1 = max(min(rows.min(), pixels[0].min()) - pad, 0), min(max(rows.max(), pixels[0].max()) + pad + 1, shape[0])
    c0, c1 = max(min(cols.min(), pixels[1].min()) - pad, 0), min(max(cols.max(), pixels[1].max()) + pad + 1, shape[1])
    top = np.full((r1 - r0, c1 - c0), -np.inf)
    top[rows - r0, cols - c0] = heights
    local = ndimage.maximum_filter(top, size=window_px, mode="constant", cval=-np.inf)[pixels[0] - r0, pixels[1] - c0]
    rise = np.clip(2 * (local - 2 * radius - margin_m / 2), 0.0, None)  # 0 up to half the margin, then ramps ...
    return radius + np.where(local >= 2 * radius + margin_m, local - 2 * radius, rise)  # ... to the top less r


def estimate_cable(mask: np.ndarray, depth_m: np.ndarray, camera: CameraModel, plane: Plane,
                   marker_footprint_m: np.ndarray, settings: CableSettings = CableSettings(),
                   known_slots: Sequence = (), cut_at_view_edge: bool = False) -> CableEstimate:
    """The node chain of the cable in ``mask`` starting at the fixed-end marker.

    ``marker_footprint_m`` (N, 3): points of the marker's footprint on the table plane; the
    cable starts where it leaves the footprint. ``known_slots``: the work cell's slots
    (:class:`~nailkit.perception.task_config.SlotEstimate`, from an earlier frame): the cable
    seen on both sides of one, its stretch under the clip's lips hidden, is one cable.
    ``cut_at_view_edge``: a cable running out of the image gives the chain of its stretch in view,
    ending a diameter short of where it first reaches the image border (``leaves_view_m`` set).

    Raises :class:`PerceptionError` when the cable is not visible, leaves the field of view
    (unless ``cut_at_view_edge``), is not attached to the fixed-end marker, or breaks into pieces.
    """
    if np.count_nonzero(mask) < settings.min_pixels:
        raise PerceptionError("cable", f"no cable visible ({np.count_nonzero(mask)} cable-coloured pixels)")
    valid = depth_m > 0
    depth, weight = filtered_depth(depth_m, mask & valid, settings.filter_sigma_px)
    has_depth = mask & (weight > 0.15)
    rows, cols = np.nonzero(has_depth)
    surface = camera.world_points(depth[rows, cols], rows, cols)
    heights = plane.height(surface)
    plausible = (heights > -0.005) & (heights < settings.max_raised_height_m)
    rows, cols, surface, heights = rows[plausible], cols[plausible], surface[plausible], heights[plausible]
    if len(surface) < settings.min_pixels:
        raise PerceptionError("cable", f"no cable visible ({len(surface)} cable pixels with depth on the table)")

    # seeds: cable points at the edge of the fixed-end marker's footprint
    footprint = cKDTree(np.asarray(marker_footprint_m) @ plane.basis().T)
    spacing = float(np.median(depth[rows, cols])) / camera.intrinsics.fx
    seed_distance = 2.5 * spacing
    seeds = _near_footprint(surface, plane, footprint, seed_distance + 0.5 * settings.max_height_m)
    if len(seeds) == 0:
        raise PerceptionError("cable", "the cable is not attached to the fixed-end marker in the image")
    labels = _components(surface, settings.cluster_tolerance_m)
    slot_of = slot_of_points(surface, plane, known_slots, settings.bridge_gap_m) if known_slots else None
    keep = _grow_from(labels, surface, seeds, settings.bridge_gap_m, settings.min_cluster_points, slot_of)
    rows, cols, surface, heights = rows[keep], cols[keep], surface[keep], heights[keep]
    resting = heights < settings.max_height_m
    if not resting.any():
        raise PerceptionError("cable", "no cable point rests on the table")
    radius = 0.5 * float(np.percentile(heights[resting], 90))  # first guess; refined on the chain below
    if radius <= 0:
        raise PerceptionError("cable", "cable points do not stand above the table")

    # the mask components holding kept points (with or without depth) -> rays cut at the axis height
    components, _ = ndimage.label(mask, structure=np.ones((3, 3)))
    attached = np.zeros(components.max() + 1, dtype=bool)
    attached[components[rows, cols]] = True
    attached[0] = False
    region = attached[components]
    edge = border_pixels(region, settings.border_margin_px)
    edge_rows, edge_cols = np.nonzero(edge)
    leaves = None
    if len(edge_rows):
        leaves = camera.ray_plane(edge_rows, edge_cols, plane.n, plane.offset_m + radius).mean(axis=0)
        if not cut_at_view_edge:
            raise PerceptionError("cable", "the cable runs out of the field of view", tuple(leaves.tolist()))
    region_rows, region_cols = np.nonzero(region)
    window_px = 2 * int(np.ceil(radius / spacing)) + 1  # a diameter: from its edge, a window reaches the top
    axis_height = axis_heights(mask.shape, (region_rows, region_cols), (rows, cols, heights), radius, window_px,
                               settings.raised_margin_m)
    axis_points = camera.ray_plane(region_rows, region_cols, plane.n, plane.offset_m + axis_height)

    # geodesic distance from the fixed end over a neighbour graph of the axis points dropped to a radius above the
    # table (a held-up stretch seen from above spreads its axis heights over neighbouring pixels; in plan it is one)
    link = 2.2 * spacing
    in_plan = axis_points - (axis_height - radius)[:, None] * plane.n
    pairs = cKDTree(in_plan).query_pairs(link, output_type="ndarray")
    lengths = np.linalg.norm(in_plan[pairs[:, 0]] - in_plan[pairs[:, 1]], axis=1)
    graph = sparse.coo_matrix((lengths, (pairs[:, 0], pairs[:, 1])), shape=(len(axis_points),) * 2)
    axis_slot_of = slot_of_points(axis_points, plane, known_slots, settings.bridge_gap_m) if known_slots else None
    graph = _connect_pieces(in_plan, graph, settings.bridge_gap_m, axis_slot_of)
    sources = _footprint_sources(axis_points, plane, footprint, seed_distance,
                                 seed_distance + 0.5 * settings.max_height_m)
    if len(sources) == 0:
        raise PerceptionError("cable", "the cable does not leave the fixed-end marker in the image")
    geodesic, predecessors, _ = csgraph.dijkstra(graph, directed=False, indices=sources, min_only=True,
                                                 return_predecessors=True)
    reached = np.isfinite(geodesic)
    if np.count_nonzero(~reached) > 0.05 * len(geodesic):
        raise PerceptionError(
            "cable",
            f"the cable mask breaks into pieces more than {m_to_mm(settings.bridge_gap_m):.0f} "
            f"mm apart ({np.count_nonzero(~reached)} of {len(geodesic)} pixels unreachable)",
        )
    kept = reached
    if leaves is not None:
        at_edge = edge[region_rows, region_cols] & reached
        if at_edge.any():  # the chain stops a diameter short of the first point at the border (its level sets cut)
            kept = reached & (geodesic < geodesic[at_edge].min() - 2 * radius)
        else:
            leaves = None  # only a stray piece, not on the chain, touches the border
    kept &= near_main_path(in_plan, geodesic, predecessors, kept, 2 * radius + BRANCH_MARGIN_PX * spacing)
    axis_points, geodesic = axis_points[kept], geodesic[kept]

    chain = level_set_chain(axis_points, geodesic, radius, spacing, footprint, plane, camera.t, settings,
                            free_end=leaves is None)
    raw = valid[rows, cols] & resting
    raw_points = camera.world_points(depth_m[rows, cols][raw], rows[raw], cols[raw])
    refined = cylinder_radius(raw_points, plane.height(raw_points), chain, plane)
    if refined is not None:
        held_up = plane.height(chain) > radius + settings.raised_margin_m  # the axis a radius below the top there
        chain = move_along_rays(chain, camera.t, plane, np.where(held_up, radius - refined, refined - radius))
        radius = refined
    return CableEstimate(
        nodes_m=resample(chain, settings.n_nodes),
        polyline_m=chain,
        fixed_end_m=chain[0],
        length_m=polyline_length(chain),
        diameter_m=2 * radius,
        pixels=(region_rows, region_cols),
        leaves_view_m=leaves,
    )
