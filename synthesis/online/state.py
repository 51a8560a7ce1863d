"""What the arranger's passes hand each other: the list's setup and one draw's outcome.

:class:`Setup` holds what every draw of one furniture list in one room shares
(:func:`synthesis.online.draw.prepare` makes it); :class:`Draw` holds what one
draw of the whole stage left (:func:`synthesis.online.draw.draw_once` makes it).
The repair (:mod:`synthesis.online.repair`), the moves back to the walls
(:mod:`synthesis.online.wallmoves`) and the orchestrator
(:class:`synthesis.online.arrange.Arranger`) read both. ``n`` is the number of
items, in the list's order, throughout.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from .groups import TemplateLookup
from .pbd import SolveReport


@dataclass
class Setup:
    """What every draw of one list in one room shares.

    Attributes
    ----------
    keys : list of str
        Each item's class key (``n``).
    sizes : (n, 3) float
        Item sizes (width, height, depth), metres.
    proxies : list of CollisionProxy
        Each item's collision proxy.
    walls : list of dict or None
        Each item's wall prior (:func:`~synthesis.online.placement.labelled_wall_prior`; None: none).
    look : TemplateLookup
        The templates between the items, the carried and fallback ones included.
    templates : dict {(key, key): (m, 4) float}
        The templates the list adds to the priors' (:func:`~synthesis.online.supports.top_fallbacks`,
        :func:`~synthesis.online.supports.carried_templates`).
    watched : set of (str, str)
        Class-key pairs ``(q, j)`` where q (a sofa) faces j (the support of its TV): the views kept clear.
    adj : (n, n) bool
        The related pairs that tie groups together (``M_adj``, loose pairs cut).
    rest : (n, n) bool or None
        ``rest[i, j]``: i may stand on j (:func:`~synthesis.online.supports.top_fallbacks`; None without it).
    obstacles : list of (y0, y1, (4, 2) float)
        The openings' clearances (:func:`~synthesis.online.collide.obstacles_for_room`).
    mount : (n,) float
        Each item's bottom above the floor before any draw, metres (a mounting height; a fixed item's as given).
    hung : (n,) bool
        Items hung on a wall (a mounting height of their own, not a ceiling light's, not fixed).
    bases : (n, 4) float
        Each item's base box (:func:`~synthesis.online.resting.base_box`).
    square : (n,) bool
        Items held square to their nearest wall.
    passage : float
        Metres free-standing groups keep from the furniture placed before them (0: none).
    access : (n,) float
        Depth of the floor kept free before each item, metres (0: none).
    fixed : (n,) bool
        Items that stand where given and never move.
    fixed_pos : (n, 3) float
        The fixed items' positions (zeros elsewhere).
    fixed_yaw : (n,) float
        The fixed items' yaws, radians (zeros elsewhere).
    ceiling : (n,) bool
        Items hung from the ceiling (placed out in the room).
    walled : (n,) bool
        Free floor items whose wall prior (or label) stands them against a wall: one that
        finds no top is placed by that prior, not beside its would-be support
        (:func:`~synthesis.online.supports.attach_supported`).
    fixed_on : list of (int, int)
        ``(i, j)``: fixed item i stands on fixed item j as given (:func:`~synthesis.online.fixed.fixed_supports`).
    """

    keys: list
    sizes: np.ndarray
    proxies: list
    walls: list
    look: TemplateLookup
    templates: dict
    watched: set
    adj: np.ndarray
    rest: Optional[np.ndarray]
    obstacles: list
    mount: np.ndarray
    hung: np.ndarray
    bases: np.ndarray
    square: np.ndarray
    passage: float
    access: np.ndarray
    fixed: np.ndarray
    fixed_pos: np.ndarray
    fixed_yaw: np.ndarray
    ceiling: np.ndarray
    walled: np.ndarray
    fixed_on: list


@dataclass
class Draw:
    """What one draw of the stage (groups, placement, solver) left.

    Attributes
    ----------
    pos : (n, 3) float
        Positions after solving (footprint centre, y at the bottom).
    yaw : (n,) float
        Yaws after solving, radians.
    rep : SolveReport
        The solver's report of that state.
    heights : (n,) float
        Each bottom's height above the floor: 0 on the floor, the mounting height, or its support's top.
    supports : list of (int, int)
        ``(i, j)``: i stands on j's top.
    templates : list of TemplateConstraint
        The template constraints the solver matched.
    walls : list of WallConstraint
        The wall constraints the solver kept.
    layouts : list of (GroupLayout, (k,) int, (k, 4) float)
        Per group: its layout, its members (the dominant first) and their poses relative to the dominant.
    on : (n,) int or None
        The object each one was attached to (:func:`~synthesis.online.supports.attach_supported`; -1: none).
    group_of : (n,) int or None
        Each object's group (an index into ``layouts``).
    watch : list of (int, int)
        The views: ``(q, j)``, object q (a sofa) watches j (the support of the TV it faces).
    timings_ms : dict
        ``groups``, ``placement``, ``solve``: milliseconds the draw spent on each.
    attempt : int
        Which draw this was (0: the first).
    bad : float
        Metres of the deepest overlap plus the deepest reach out of the room, 0 when clean.
    adrift : int
        Wall-standing objects left off the walls (:func:`~synthesis.online.wallmoves.adrift`).
    views : int
        Views left blocked or not faced (:func:`~synthesis.online.views.view_faults`).
    """

    pos: np.ndarray
    yaw: np.ndarray
    rep: SolveReport
    heights: np.ndarray
    supports: list = field(default_factory=list)
    templates: list = field(default_factory=list)
    walls: list = field(default_factory=list)
    layouts: list = field(default_factory=list)
    on: Optional[np.ndarray] = None
    group_of: Optional[np.ndarray] = None
    watch: list = field(default_factory=list)
    timings_ms: dict = field(default_factory=dict)
    attempt: int = 0
    bad: float = 0.0
    adrift: int = 0
    views: int = 0
