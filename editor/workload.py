"""What one frame of a project will draw, counted from the project before anything is rendered
(SPEC "Limits and trust"), against the ``views``, ``transparent``, ``draws`` and
``drawn_triangles`` budgets.

The GL chain multiplies: every *view* (the camera's, and each mirror's reflection, mirrors seen
in mirrors up to ``passes.reflection.bounces``) draws the scene again; in each view every
object is drawn once (a transparent one twice when sorted, ``peel_layers`` times when the
pass may peel: ``depth_peel``, or ``auto`` in the physical model, :func:`may_peel`), and for every shadow receiver and light each caster's shadow is drawn (an
area light: once per sample), with the receiver drawn to mark and to clear. The counts are
upper bounds: with M mirrors a view of level k can see at most M - 1 others, so there are at
most 1 + M + M(M-1) + ... + M(M-1)^(bounces-1) views (the pass culls those it cannot see, the
budget does not count on it). A disabled pass draws nothing; a texture counts as transparent
(it may have alpha).

:func:`frame_work` counts, :func:`check_workload` refuses.
"""
from __future__ import annotations

from dataclasses import dataclass

from planefx.passes.builtin_settings import may_peel
from planefx.passes.limits import Limits
from planefx.passes.validate import At

__all__ = ["Work", "frame_work", "check_workload"]


@dataclass(frozen=True)
class Work:
    """One frame's counts: ``views``; per view ``draws`` and ``triangles`` (object draws and
    the triangles they send), of which ``shadow_draws`` are shadows; the ``transparent``
    objects (each drawn on its own: costlier than a draw of a batch); and the whole frame's
    ``draws`` and ``triangles`` (times ``views``)."""

    views: int
    view_draws: int
    view_triangles: int
    shadow_draws: int
    transparent: int = 0

    @property
    def draws(self) -> int:
        return self.views * self.view_draws

    @property
    def triangles(self) -> int:
        return self.views * self.view_triangles


def _views(mirrors: int, bounces: int) -> int:
    """1 + M + M(M-1) + ... + M(M-1)^(bounces-1): the camera's and the reflections' views."""
    views, level = 1, mirrors
    for _ in range(bounces):
        views += level
        level *= max(mirrors - 1, 0)
        if level == 0:
            break
    return views


def frame_work(project, triangles: list[int]) -> Work:
    """The :class:`Work` of ``project`` (an :class:`~editor.project.Project`) whose objects
    have ``triangles`` triangles each."""
    passes = project.passes
    objects = project.objects
    draws = tris = shadow = 0
    glass = [passes.transparent.enabled and not obj.mirror
             and (obj.material.alpha < 1.0 or obj.material.texture is not None)
             for obj in objects]
    transparent = sum(glass)
    peels = may_peel(passes.transparent.sort, project.light_model == "physical", transparent)
    peel = passes.transparent.peel_layers if peels else 2
    for is_glass, n in zip(glass, triangles):
        k = peel if is_glass else 1
        draws, tris = draws + k, tris + k * n
    if passes.shadow.enabled and project.lights:
        samples = sum(light.samples if light.area else 1 for light in project.lights)
        casters = [n for obj, n in zip(objects, triangles) if obj.casts_shadow_effective]
        cast_tris = sum(casters)
        for obj, n in zip(objects, triangles):
            if not obj.shadow_receiver:
                continue
            own = obj.casts_shadow_effective
            c, t = len(casters) - own, cast_tris - (n if own else 0)
            if c == 0:
                continue
            shadow += samples * c
            draws += samples * c + 2 * len(project.lights)
            tris += samples * t + 2 * len(project.lights) * n
    views = 1
    if passes.reflection.enabled:
        views = _views(sum(1 for obj in objects if obj.mirror), passes.reflection.bounces)
    return Work(views, draws, tris, shadow, transparent)


def check_workload(root: At, project, triangles: list[int], limits: Limits) -> None:
    """Refuse ``project`` (its document at ``root``) when one frame would take more than the
    ``views``, ``transparent``, ``draws`` or ``drawn_triangles`` budget of ``limits``."""
    w = frame_work(project, triangles)
    bounces = project.passes.reflection.bounces
    if w.views > limits.views:
        at = root.at("passes", None).at("reflection", None).at("bounces", bounces)
        mirrors = sum(1 for obj in project.objects if obj.mirror)
        at.fail(limits.over("views", f"{mirrors} mirrors reflecting each other up to "
                                     f"{bounces} bounce(s) make up to {w.views} views"))
    objects = root.at("objects", None)
    if w.transparent > limits.transparent:
        objects.fail(limits.over("transparent", f"{w.transparent} transparent objects (alpha "
                                                f"below 1 or a texture)"))
    per_view = "" if w.views == 1 else f" ({w.views} views x {w.view_draws})"
    shadows = f", {w.shadow_draws} of them shadows" if w.shadow_draws else ""
    if w.draws > limits.draws:
        objects.fail(limits.over("draws", f"one frame draws {w.draws} objects{per_view}"
                                          f"{shadows}"))
    if w.triangles > limits.drawn_triangles:
        per_view = "" if w.views == 1 else f" ({w.views} views x {w.view_triangles})"
        objects.fail(limits.over("drawn_triangles", f"one frame draws {w.triangles} "
                                                    f"triangles{per_view}"))
