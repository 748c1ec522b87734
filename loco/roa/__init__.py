"""Safe regions of attraction of the A1's primitives, measured in the simulator.

:mod:`loco.roa.scenarios` draws the situations each primitive meets in practice (kicks,
pulls, lying, tosses, walking on stones); :mod:`loco.roa.trial` replays one and records the
tested primitive's run. The robot-agnostic statistics live in :mod:`mp_ompl.identify`.
"""

from dataclasses import replace
from pathlib import Path

import numpy as np

from control.roa_features import LEG_FOLD_INDEX, REST_FLOOR_FEATURES
from mp_ompl.errors import UnknownNameError
from mp_ompl.identify.estimate import SEARCHES, FitConfig
from robots import QuadrupedDescription

#: How the A1's safe RoAs are fitted: ε is 1.5 × the 90th percentile of the settled error
#: of safe runs, and the envelope (M, α) must bound 90 % of the safe runs' traces — the
#: robot's typical tracking, with a margin, rather than its worst run. A safe run that
#: never settles (feet that slid under a kick, a trot that keeps drifting from a command)
#: is then labelled a failure, which S must exclude to be certified, instead of loosening
#: ε or the envelope for every run; with the envelope over all runs, Walk's traces admit no
#: decaying exponential at all.
#:
#:
#: S is a box grown about the rest state (the default search); ``a1_fit(..., search="peel")``
#: peels it instead (``mp-ompl roa estimate NAME --search peel``).
#: The rest are the defaults: S certified at P(success | x0 ∈ S) >= 0.99 with a
#: one-sided 95 % Clopper–Pearson bound on held-out runs.
A1_FIT = FitConfig(epsilon_quantile=0.9, epsilon_margin=1.5, envelope_quantile=0.9)
#: Walk's ε margin: FitConfig's default of 2 (``fit_convergence`` argues it), not A1_FIT's
#: 1.5. With 1.5, Walk's starts from rest stay above ε for longer than their Δt_min and the
#: envelope fit finds no finite rate. The margin was chosen by trying others on the same
#: table, so its held-out certificate is optimistic; fresh starts measure it.
WALK_EPSILON_MARGIN = 2.0
#: Land's ε margin and envelope quantile, not A1_FIT's 1.5 and 0.9: ε = 2.5 × the 90th
#: percentile of the settled error, and an envelope over 95 % of the safe runs. Land
#: settles where its feet came down, and a toss or a kick that slides them leaves the
#: joints some way from x*'s footprint for good: with A1_FIT's values those safe, settled
#: runs are failures that S has to leave out with the fast starts around them. Chosen
#: among margins 1.5, 2, 2.5 × quantiles 0.9, 0.95 on held-out data, so fresh starts
#: measure the certificate.
LAND_EPSILON_MARGIN = 2.5
LAND_ENVELOPE_QUANTILE = 0.95
#: A third mode of Land's six-feature S (features as :mod:`control.roa_features`): crouched
#: at rest, the trunk 0.12 m up and the highest foot 0.12 m under its hip, where a robot
#: dragged by a long leg pull comes to rest. Without it that robot is in Stand's S only,
#: whose slow Δt_min brings Walk too late. Chosen on held-out data as the centre with the
#: highest lower bound whose upright box keeps its height face high (airborne starts stay
#: in S), so fresh starts measure the certificate.
LAND_CROUCHED_CENTER = (0.0, 0.12, 0.0, 0.0, 0.0, -0.12)
#: The primitives that end at rest, whose exit tubes about a prediction at rest bound the
#: states they hand the robot over in (see :func:`handover_minimums`).
AT_REST_PRIMITIVES = ("lie", "stand", "land")
#: How far a peeled S's upper faces reach beyond those tubes (× the widest): room for the
#: planner to pick a producer's arguments (Stand's tilt) and still hand over inside S.
HANDOVER_MARGIN = 1.5


def handover_minimums(
    primitive: str,
    description: QuadrupedDescription | None = None,
    data_dir: Path | None = None,
) -> tuple[tuple[int, float], ...]:
    """``FitConfig.upper_minimums`` for ``primitive``: on each rest-floor feature (tilt and
    speeds), :data:`HANDOVER_MARGIN` × the widest ``above`` of the installed exit tubes of
    the other :data:`AT_REST_PRIMITIVES`.

    A planned step into ``primitive`` tests its S shrunk by the previous primitive's tube
    at that primitive's prediction, which ends upright and at rest; a face inside the
    tube admits no prediction at all, so nothing could be planned into the primitive. A
    tube that is refitted changes these values: refit what they constrain.

    The files are read from ``data_dir`` (None: ``control/data/roa/<description name>``;
    description None: the A1).

    Raises:
        UnavailableError: an installed file of those primitives is missing.
    """
    from control.primitives.base import ROA_DATA_DIR
    from mp_ompl.identify import IdentifiedRoa

    if description is None:
        from robots import A1

        description = A1
    folder = ROA_DATA_DIR / description.name if data_dir is None else Path(data_dir)
    widest = dict.fromkeys(REST_FLOOR_FEATURES, 0.0)
    for name in AT_REST_PRIMITIVES:
        if name == primitive:
            continue
        tube = IdentifiedRoa.load(folder / f"{name}.json").exit_tube
        if tube is None:
            continue
        for i in widest:
            widest[i] = max(widest[i], float(tube.above[i]))
    return tuple((i, HANDOVER_MARGIN * v) for i, v in widest.items() if v > 0.0)


def a1_fit(
    primitive: str,
    description: QuadrupedDescription | None = None,
    search: str = "grow",
    leg_fold: bool = False,
    data_dir: Path | None = None,
) -> FitConfig:
    """How ``primitive``'s S is fitted: :data:`A1_FIT` with ``search`` (one of
    :data:`mp_ompl.identify.estimate.SEARCHES`: ``"grow"`` as the shipped sets, ``"peel"``
    with the rest floor, ``floor_features=REST_FLOOR_FEATURES``, and upper faces that
    admit what the primitives ending at rest hand over, :func:`handover_minimums`), plus,
    for the primitives whose samplers start them lying (:data:`loco.roa.scenarios.SAMPLERS`),
    a second mode of S: the robot resting on its belly, at rest.

    Lying starts (unactuated, the trunk on the ground) sit far from the upright ones in
    feature space, with nothing sampled between; one box about the upright centre must
    span that gap or leave them out, and at the certificate's common scale it leaves them
    out. The resting centre is (upright, base height = the trunk box's half height, no
    motion); its region is grown about the lying starts and certified with the other (see
    ``FitConfig.extra_centers``). Walk's ε margin is :data:`WALK_EPSILON_MARGIN`, Land's
    settings :data:`LAND_EPSILON_MARGIN` and :data:`LAND_ENVELOPE_QUANTILE`.

    ``leg_fold``: the features include the leg fold (:mod:`control.roa_features`); the
    resting centre takes the lying pose's, a peel floors its lower face, and Land gains a
    third mode, :data:`LAND_CROUCHED_CENTER`. ``data_dir``: where the installed exit tubes
    a peel reads are (:func:`handover_minimums`).

    Raises:
        UnknownNameError: ``primitive`` has no samplers, or ``search`` is not one of
            ``SEARCHES``.
    """
    from loco.roa.scenarios import SAMPLERS

    if primitive not in SAMPLERS:
        raise UnknownNameError("primitive", primitive, SAMPLERS)
    if search not in SEARCHES:
        raise UnknownNameError("search", search, SEARCHES)
    config = A1_FIT
    if search == "peel":
        # The leg fold's lower face is floored too: the failures it separates are all at
        # its top (a leg over the trunk), and a peel that cut its bottom would cut away
        # the standing poses (−0.25 m) for the failures of other features.
        floors = (*REST_FLOOR_FEATURES, LEG_FOLD_INDEX) if leg_fold else REST_FLOOR_FEATURES
        config = replace(
            A1_FIT,
            search="peel",
            floor_features=floors,
            upper_minimums=handover_minimums(primitive, description, data_dir),
        )
    if primitive == "walk":
        config = replace(config, epsilon_margin=WALK_EPSILON_MARGIN)
    if primitive == "land":
        config = replace(
            config,
            epsilon_margin=LAND_EPSILON_MARGIN,
            envelope_quantile=LAND_ENVELOPE_QUANTILE,
        )
    if "lying" not in SAMPLERS[primitive]:
        return config
    if description is None:
        from robots import A1

        description = A1
    resting = (0.0, float(description.trunk_half_extents_m()[2]), 0.0, 0.0, 0.0)
    if not leg_fold:
        return replace(config, extra_centers=(resting,))
    resting = (*resting, lying_leg_fold_m(description))  # the feet of the lying pose
    crouched = (LAND_CROUCHED_CENTER,) if primitive == "land" else ()
    return replace(config, extra_centers=(resting, *crouched))


def lying_leg_fold_m(description: QuadrupedDescription) -> float:
    """The leg-fold feature (m, :mod:`control.roa_features`) of the robot lying with every
    leg at ``description.lying_rad``."""
    from control.model import Robot
    from control.roa_features import QuadrupedRoaFeatures

    robot = Robot(description)
    x = np.zeros(robot.nx)
    x[6] = 1.0  # the identity quaternion (x, y, z, w)
    x[2] = description.trunk_half_extents_m()[2]
    x[7 : 7 + robot.nj] = np.tile(description.lying_rad, description.n_legs)
    return float(QuadrupedRoaFeatures(robot, "lying", 0.0, False, True).numeric(x, np.zeros(0))[-1])
