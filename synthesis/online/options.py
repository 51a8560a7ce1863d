"""The arranger's parameters: one frozen options object, checked once where it is made.

:class:`ArrangerOptions` holds every switch of :class:`synthesis.online.arrange.Arranger`
(``Arranger(priors, index, flush=False, ...)`` builds one from its keywords);
:meth:`ArrangerOptions.__post_init__` checks each parameter's type and range and
raises :class:`synthesis.errors.SynthesisError` naming the parameter, what it
expects, what it was given and how to fix it. Nothing else checks them.
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass, fields, replace

import numpy as np

from ..errors import SynthesisError

__all__ = ["ArrangerOptions", "PROXY_KINDS"]

#: the collision proxies an arranger can build (:func:`synthesis.online.items.resolve_items`)
PROXY_KINDS = ("mesh", "box")


@dataclass(frozen=True)
class ArrangerOptions:
    """Every parameter of the online stage but the priors and the index.

    Parameters
    ----------
    proxy : {"mesh", "box"}
        ``"mesh"`` (height bands of convex footprints) or ``"box"`` (bounding boxes).
    candidates : int, at least 1
        Dominant poses tried per group (:func:`~synthesis.online.placement.place_group`).
    iterations, settle, settle_extra : int, at least 0
        Solver iterations, how many of the last ones only resolve collisions,
        and the most further settling iterations while anything is still
        being pushed (:func:`synthesis.online.pbd.solve`).
    cutoff : float in [0, 1]
        Score a similar indexed model needs to lend its class to an unseen one.
    restarts : int, at least 0
        Whole draws tried at most (0 counts as 1): when the solver leaves two
        proxies overlapping or one out of the room, the stage is drawn again
        with the seeds ``[seed, k]`` and the cleanest draw is kept (the first
        clean one ends the search).
    repair : bool
        When even the cleanest draw leaves an overlap, move the objects
        concerned to free spots and settle again (:func:`~synthesis.online.repair.repair`;
        the objects moved are marked ``extra["repaired"]``).
    square : bool
        Hold objects of classes that stand square to their walls in the
        corpus square to their nearest wall (``solve(square=...)``); False
        leaves them at the angles templates and placement give.
    tops : bool
        Put objects of classes that stand on furniture on a top in the list
        when their templates find none (:func:`~synthesis.online.supports.top_fallbacks`).
    carry : bool
        Relate the support of an object on a top to the object's other
        partners (a sofa to the dresser carrying its TV:
        :func:`~synthesis.online.supports.carried_templates`).
    to_walls : bool
        Move a wall-standing object that solving left more than
        :data:`~synthesis.online.wallmoves.STRANDED_GAP` from every wall back
        to a free place along one (:func:`~synthesis.online.wallmoves.to_walls`;
        marked ``extra["repaired"]`` too).
    surfaces : bool
        Lower each object standing on another's top from the support's
        bounding-box top, where the solver puts it, straight down until its
        mesh meets the support's (:func:`~synthesis.online.surfaces.rest_on_surfaces`);
        the amount is ``extra["lowered"]``. Objects or supports without meshes
        stay. The solver's report is of the state before: once lowered, the
        object's proxy bands may reach into its support's top band (proxies
        are convex hulls), while its mesh rests on the support's, so that
        pair is no collision.
    walled_draws : bool
        Also draw again while the draws so far are clean but leave a
        wall-standing object (:func:`~synthesis.online.wallmoves.adrift`: a
        bed, a desk, a wardrobe) with its back more than ``STRANDED_GAP`` from
        every wall; of the clean draws the one with the fewest such objects is
        kept (within ``fault_draws``: by default 1, the first clean draw). The
        move back to the walls cannot move a group's dominant, which only a new
        draw places elsewhere.
    views : bool
        Keep the view from a sofa to the support of the TV it faces clear
        inside its own group too (:mod:`synthesis.online.groups` rule
        (c'')), not only of the groups placed after it.
    ceiling : bool
        Place a group led by a ceiling light
        (:data:`~synthesis.online.mounting.CEILING_LABELS`, hung from the
        ceiling) by :data:`~synthesis.online.mounting.CEILING_PRIOR`, out in
        the room, where its class's wall prior would put it against a wall; a
        learned prior that keeps it off the walls is kept.
    view_draws : bool
        Also draw again while the draws so far are clean and leave no
        wall-standing object adrift but leave a view from a sofa to its TV's
        support blocked or not faced (:func:`~synthesis.online.views.view_faults`);
        of those the draw with the fewest faulty views is kept (within ``fault_draws``).
    loose_relations : bool
        Let every related pair join its objects' groups (connected components
        of the related pairs). False: a related pair whose templates pin no
        layout down (:func:`~synthesis.online.supports.loose_pairs`: the
        partner anywhere over more than
        :data:`~synthesis.online.supports.LOOSE_SPREAD` metres of distance,
        never an object and what it may stand on) joins no group and has no
        template constraint.
    access : bool
        Keep the floor before the pieces used from the front (wardrobes,
        dressers, cookers, toilets, desks, sofas...:
        :data:`~synthesis.online.access.ACCESS_DEPTH`) free of the other
        groups and of the walls where the placement can
        (:mod:`synthesis.online.access`).
    revisit : bool
        With the access zones, take a second look at each front the
        placement left blocked (:func:`~synthesis.online.draw.revisit`): the
        groups standing in it, then its own group, placed once more with every
        other group in the room, each keeping its pose unless a drawn one
        costs less. False: one pass, in order.
    wall_labels : bool
        Place a floor piece whose own label stands against a wall
        (:data:`~synthesis.online.placement.WALL_LABELS`: wardrobes,
        dressers, kitchen cabinets, fridges, cookers, dishwashers,
        washbasins, toilets, bathtubs, bookcases, radiators...) against one
        even where the class it borrows its wall prior from does not stand
        there (:func:`~synthesis.online.placement.labelled_wall_prior`).
        Where no pose along the walls is clear the borrowed prior's draws are
        tried too (:func:`~synthesis.online.placement.place_group`). False:
        the borrowed prior alone.
    flush : bool
        After solving, push each wall-standing floor piece whose back is
        within :data:`~synthesis.online.wallmoves.FLUSH_REACH` of the wall
        behind it back onto that wall, square to it, where the move stands
        clear (:func:`~synthesis.online.wallmoves.flush`).
    square_up : bool
        After solving, turn each floor piece standing within
        :data:`~synthesis.online.wallmoves.SNAP_ANGLE` of square to its
        nearest wall exactly square, where the turn is clear
        (:func:`~synthesis.online.wallmoves.square_up`).
    runs : bool
        After solving, slide the kitchen units standing on one wall side by
        side where the gap between two is at most
        :data:`~synthesis.online.runs.RUN_REACH` and the move is clear
        (:func:`~synthesis.online.runs.close_runs`).
    lamps : bool
        After solving, set each desk lamp on a top that stands against a
        wall at the back of that top, turned toward the room, where it is
        clear (:func:`~synthesis.online.lamps.set_lamps`).
    armchairs : bool
        After solving, turn each armchair toward the other floor pieces of
        its group (or the middle of the floor), where the turn is clear
        (:func:`~synthesis.online.angles.turn_armchairs`).
    share_seats : bool
        Give each chair or stool related to several tables of the list to one of
        them, so that every table is seated and each forms its own group
        (:func:`~synthesis.online.tables.share_seats`). False: every seat related to
        every table, the tables and their seats one group.
    fault_draws : int
        Draws at most, of the ``restarts``, while the draws are clean but
        leave a wall-standing piece adrift (``walled_draws``) or a view
        faulty (``view_draws``); a draw that leaves an overlap is drawn
        again up to ``restarts`` times whatever this is. The default, 1,
        keeps the first clean draw (``walled_draws`` and ``view_draws`` act
        from 2).
    lights : bool
        After solving, hang each ceiling light (``ceiling``) over the middle
        of its share of the room, or over a table standing in that share,
        where it is clear (:func:`~synthesis.online.ceiling.hang_lights`).

    Raises
    ------
    SynthesisError
        A parameter of the wrong type or out of its range (the message names it).
    """

    proxy: str = "mesh"
    candidates: int = 48
    iterations: int = 40
    settle: int = 15
    cutoff: float = 0.95
    restarts: int = 4
    repair: bool = True
    settle_extra: int = 40
    square: bool = True
    tops: bool = True
    carry: bool = True
    to_walls: bool = True
    surfaces: bool = True
    walled_draws: bool = True
    views: bool = True
    ceiling: bool = True
    view_draws: bool = True
    loose_relations: bool = False
    access: bool = True
    revisit: bool = True
    wall_labels: bool = True
    flush: bool = True
    square_up: bool = True
    runs: bool = True
    lamps: bool = True
    lights: bool = True
    armchairs: bool = True
    share_seats: bool = True
    fault_draws: int = 1

    def __post_init__(self):
        if self.proxy not in PROXY_KINDS:
            raise _bad("proxy", f"one of {', '.join(map(repr, PROXY_KINDS))}", self.proxy)
        for name, least in (("candidates", 1), ("iterations", 0), ("settle", 0), ("settle_extra", 0), ("restarts", 0),
                            ("fault_draws", 1)):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < least:
                raise _bad(name, f"an integer of at least {least}", value)
        if isinstance(self.cutoff, bool) or not isinstance(self.cutoff, numbers.Real) or not 0.0 <= self.cutoff <= 1.0:
            raise _bad("cutoff", "a number from 0 to 1", self.cutoff)
        for f in fields(self):
            if f.type in ("bool", bool) and not isinstance(getattr(self, f.name), (bool, np.bool_)):
                raise _bad(f.name, "True or False", getattr(self, f.name))

    @classmethod
    def names(cls) -> tuple:
        """The parameter names, in order."""
        return tuple(f.name for f in fields(cls))

    @classmethod
    def from_keywords(cls, base: "ArrangerOptions | None" = None, **switches) -> "ArrangerOptions":
        """Options from keywords (``Arranger(priors, flush=False)``), over ``base`` (default: the defaults).

        Raises
        ------
        SynthesisError
            A keyword that is no parameter (naming it and the parameters there are), or a bad value.
        """
        unknown = [k for k in switches if k not in cls.names()]
        if unknown:
            raise SynthesisError(f"Arranger: unknown parameter {unknown[0]!r}; expected one of {', '.join(cls.names())}")
        return replace(base, **switches) if base is not None else cls(**switches)


def _bad(name: str, expected: str, found) -> SynthesisError:
    """The error for parameter ``name``: what it expects, what it was given and how to fix it."""
    return SynthesisError(f"Arranger parameter {name!r}: expected {expected}, found {found!r} "
                          f"({type(found).__name__}); pass {name}=... with such a value "
                          f"or leave it out for the default ({getattr(ArrangerOptions, name)!r})")
