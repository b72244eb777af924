"""The viser scene of the preview: sky, ground, home grid, drones, overlays and trails.

A night sky seen from the audience: a dark gradient sky with faint stars, the ground
plane with the home grid (each home slot in its own square), every drone as a bright
point in its LED colour, halos on the drones of near misses (red closer than
``min_separation``, amber inside the warning margin) with a line per pair, a white
diamond on the drones of the finding last jumped to, and optional fading trails.
``Scene`` builds the nodes once and updates them per frame; the caller groups a frame's
updates in one ``server.atomic()`` block.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Literal

import numpy as np

from showc.model.spacing import nearest_spacing
from showc.preview.nearmiss import NearMisses

if TYPE_CHECKING:
    import viser

__all__ = ["DANGER_RGB", "FOCUS_RGB", "WARNING_RGB", "Scene", "home_spacing", "sky_image"]

DANGER_RGB = (255, 40, 40)  # pairs closer than min_separation
WARNING_RGB = (255, 176, 0)  # pairs closer than the warning margin
FOCUS_RGB = (255, 255, 255)  # drones of the finding last jumped to
MAX_DRAWN_PAIRS = 5000  # closest pairs drawn as lines; every flagged drone gets a halo
TRAIL_SEGMENT_BUDGET = 120_000  # trail segments per frame: big fleets get fewer per drone
HALO = {"danger": 2.2, "warning": 2.0, "focus": 3.0}  # halo diameter / drone diameter


def sky_image(height: int = 256) -> np.ndarray:
    """(height, 2, 3) uint8 night-sky gradient: near black at the top, dusk blue low down."""
    s = np.linspace(0.0, 1.0, height)[:, None] ** 2.2
    top, horizon = np.array([2.0, 3.0, 9.0]), np.array([20.0, 26.0, 48.0])
    rows = top + s * (horizon - top)
    return np.repeat(rows[:, None, :], 2, axis=1).astype(np.uint8)


def home_spacing(home: np.ndarray) -> float:
    """Typical distance between neighbouring home slots (N, 3) in the ground plane, m."""
    if len(home) < 2:
        return 3.0
    spacing = float(np.median(nearest_spacing(home[:, :2])))
    return spacing if spacing > 0 else 3.0


class Scene:
    """The scene nodes of one preview on ``server``.

    ``n_drones`` N, ``lo``/``hi`` (3,) m bound the show, ``span`` m is the audience
    camera's distance, ``home`` (N, 3) m the home slots, ``drone_size`` m the drawn diameter, ``stars`` how
    many stars, ``trail_samples`` segments per drone's trail (fewer for big fleets).
    """

    def __init__(
        self,
        server: viser.ViserServer,
        *,
        n_drones: int,
        lo: np.ndarray,
        hi: np.ndarray,
        span: float,
        home: np.ndarray,
        drone_size: float,
        stars: int,
        trail_samples: int,
    ) -> None:
        scene = server.scene
        n = self.n_drones = int(n_drones)
        self.trail_segments = max(1, min(int(trail_samples), TRAIL_SEGMENT_BUDGET // n))
        self._sent_colors: np.ndarray | None = None
        self._trail_colors_for: np.ndarray | None = None
        self._trail_colors_len = 0
        scene.set_up_direction("+z")
        scene.set_background_image(sky_image(), format="png")
        center = (lo + hi) / 2.0
        self.ground, self.home = self._add_grids(scene, lo, hi, span, home)
        if stars > 0:
            self.stars = self._add_stars(scene, stars, 6.0 * span, center)
        blank_seg = np.zeros((1, 2, 3), dtype=np.float32)
        self.pair_lines = scene.add_line_segments(
            "/safety/pairs",
            points=blank_seg,
            colors=np.zeros((1, 2, 3), dtype=np.uint8),
            thickness=2.5,
            thickness_units="screen",
            visible=False,
        )
        blank = np.zeros((1, 3), dtype=np.float32)

        def halo(
            name: str, rgb: tuple[int, int, int], shape: Literal["circle", "diamond"]
        ) -> viser.PointCloudHandle:
            return scene.add_point_cloud(
                f"/safety/{name}",
                points=blank,
                colors=rgb,
                point_size=drone_size * HALO[name],
                point_shape=shape,
                point_shading="flat",
                precision="float32",
                visible=False,
            )

        self.danger_cloud = halo("danger", DANGER_RGB, "circle")
        self.warning_cloud = halo("warning", WARNING_RGB, "circle")
        self.focus_cloud = halo("focus", FOCUS_RGB, "diamond")
        # Created after the overlay halos: three.js draws equal-depth sprites in creation
        # order with a less-or-equal depth test, so each LED stays visible over its halo.
        self.cloud = scene.add_point_cloud(
            "/drones",
            points=np.zeros((n, 3), dtype=np.float32),
            colors=np.zeros((n, 3), dtype=np.uint8),
            point_size=drone_size,
            point_shape="circle",
            point_shading="flat",
            precision="float32",
        )
        self.trail_lines = scene.add_line_segments(
            "/trails",
            points=blank_seg,
            colors=np.zeros((1, 2, 3), dtype=np.uint8),
            thickness=max(drone_size * 0.35, 0.1),
            visible=False,
        )

    @staticmethod
    def _add_grids(
        scene: viser.SceneApi, lo: np.ndarray, hi: np.ndarray, span: float, home: np.ndarray
    ) -> tuple[viser.GridHandle, viser.GridHandle]:
        """The ground plane under the whole show and the home grid, one square per slot."""
        center = (lo + hi) / 2.0
        size = float(2.0 * max(hi[0] - lo[0], hi[1] - lo[1], span) + 50.0)
        cell = float(10 ** math.floor(math.log10(max(size / 60.0, 1.0))))
        ground = scene.add_grid(
            "/ground",
            width=size,
            height=size,
            cell_size=cell,
            section_size=cell * 5,
            cell_color=(28, 34, 48),
            section_color=(52, 62, 86),
            plane_color=(6, 8, 14),
            fade_distance=3.0 * span,
            position=(float(center[0]), float(center[1]), -0.15),
            plane="xy",
            plane_opacity=1.0,
            shadow_opacity=0.0,
        )
        spacing = home_spacing(home)
        h_lo, h_hi = home[:, :2].min(axis=0) - spacing / 2, home[:, :2].max(axis=0) + spacing / 2
        # Grid lines fall at multiples of the cell size from the grid's centre, so put
        # the centre on a cell boundary (h_lo + k * spacing): then every slot sits in the
        # middle of its own square.
        h_mid = h_lo + np.round((h_hi - h_lo) / 2 / spacing) * spacing
        h_half = np.maximum(h_mid - h_lo, h_hi - h_mid)
        homes = scene.add_grid(
            "/home_grid",
            width=float(2 * h_half[0]),
            height=float(2 * h_half[1]),
            cell_size=spacing,
            section_size=spacing,
            cell_color=(50, 60, 88),
            section_color=(50, 60, 88),
            plane_color=(12, 15, 26),
            fade_distance=6.0 * span,
            position=(float(h_mid[0]), float(h_mid[1]), float(home[:, 2].min()) - 0.05),
            plane="xy",
            plane_opacity=1.0,
            shadow_opacity=0.0,
        )
        return ground, homes

    @staticmethod
    def _add_stars(
        scene: viser.SceneApi, count: int, r: float, center: np.ndarray
    ) -> viser.PointCloudHandle:
        """``count`` faint stars on a dome of radius ``r`` m over ``center`` (fixed seed)."""
        rng = np.random.default_rng(20260101)  # cosmetic, fixed so scenes are identical
        az = rng.uniform(0, 2 * np.pi, count)
        el = np.arcsin(rng.uniform(0.05, 1.0, count))
        stars = np.stack([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)], axis=1)
        stars = (stars * r + [center[0], center[1], 0.0]).astype(np.float32)
        shade = rng.uniform(35, 95, (count, 1))
        return scene.add_point_cloud(
            "/stars",
            points=stars,
            colors=(shade * [0.9, 0.95, 1.0]).astype(np.uint8),
            point_size=r * 0.0025,
            point_shape="circle",
            point_shading="flat",
            precision="float32",
        )

    # ----------------------------------------------------------------- per frame
    def draw(
        self, pos: np.ndarray, rgb: np.ndarray, near: NearMisses | None, focus: Sequence[int]
    ) -> None:
        """Drones at ``pos`` (N, 3) float32 m in ``rgb`` (N, 3) uint8 (sent only when they
        change), halos and pair lines of ``near`` (None: overlay off), the ``focus`` drones."""
        self.cloud.points = pos
        if self._sent_colors is None or not np.array_equal(self._sent_colors, rgb):
            self.cloud.colors = rgb
            self._sent_colors = rgb
        show = near is not None and len(near.pairs) > 0
        if near is not None and show:
            drawn = near.pairs[:MAX_DRAWN_PAIRS]  # sorted closest first
            seg = pos[drawn]  # (P, 2, 3)
            col = np.where(near.danger[: len(drawn), None, None], DANGER_RGB, WARNING_RGB)
            self.pair_lines.points = seg
            self.pair_lines.colors = np.broadcast_to(col, seg.shape).astype(np.uint8)
        self.pair_lines.visible = show
        for cloud, ids in (
            (self.danger_cloud, near.danger_drones if near is not None else ()),
            (self.warning_cloud, near.warning_drones if near is not None else ()),
            (self.focus_cloud, np.asarray(focus, dtype=np.int64)),
        ):
            ids = np.asarray(ids, dtype=np.int64)
            if len(ids):
                cloud.points = pos[ids]
            cloud.visible = bool(len(ids))

    def draw_trails(self, frames: np.ndarray | None) -> None:
        """Trails through ``frames`` (S, N, 3) m, newest first, fading from 80 % of the LED
        colour at the drone to black at the tail; None hides them."""
        if frames is None:
            self.trail_lines.visible = False
            return
        seg = np.stack([frames[:-1], frames[1:]], axis=2).reshape(-1, 2, 3)  # ((S-1)*N, 2, 3)
        self.trail_lines.points = seg
        n, samples = self.n_drones, len(frames)
        rgb = self._sent_colors if self._sent_colors is not None else np.zeros((n, 3), np.uint8)
        if self._trail_colors_for is not rgb or self._trail_colors_len != samples:
            # Fading colours change only with the LEDs (or the trail length): not every frame.
            fade = np.linspace(0.8, 0.0, samples)  # brightness at each sample, newest first
            col = np.stack([fade[:-1], fade[1:]], axis=1)[:, None, :, None] * rgb[None, :, None, :]
            self.trail_lines.colors = col.reshape(-1, 2, 3).astype(np.uint8)
            self._trail_colors_for, self._trail_colors_len = rgb, samples
        self.trail_lines.visible = True

    # ----------------------------------------------------------------- view options
    def set_drone_size(self, size: float) -> None:
        """Drawn diameter of the drones' lights (and, in proportion, their halos), m."""
        self.cloud.point_size = size
        self.danger_cloud.point_size = size * HALO["danger"]
        self.warning_cloud.point_size = size * HALO["warning"]
        self.focus_cloud.point_size = size * HALO["focus"]

    def set_ground(self, on: bool) -> None:
        """Show or hide the ground and the home grid."""
        self.ground.visible = bool(on)
        self.home.visible = bool(on)

    def points(self) -> np.ndarray:
        """(N, 3) float32 drone positions currently in the scene, m."""
        return np.asarray(self.cloud.points)

    def colors(self) -> np.ndarray:
        """(N, 3) uint8 drone colours currently in the scene."""
        return np.asarray(self.cloud.colors)
