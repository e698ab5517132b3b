"""ARIAC 2018 scoring (``AriacScorer``): shipment, order and game scores and the end-of-trial report.

``score_shipment(targets, contents)`` scores what is in a shipping box against the ordered
products, exactly as ARIAC 2018's ``ScoreShippingBox``:

* product presence: per ordered type, min(ordered count, non-faulty count in the box), 1 each;
* all-products bonus: the number of ordered products, if no ordered type is short and the box
  holds exactly as many products as were ordered (faulty and unwanted ones included);
* product pose: each non-faulty product, in box order, is matched greedily to the first
  unmatched target of its type that passes all three checks: xy distance in the box frame
  <= 0.03 m (z ignored), |q . q_target| >= 0.95 (catches a flip), |yaw difference| <= 0.1 rad
  (2 pi wrap allowed); 1 point per match (position alone is worth 0, as in ARIAC);
* complete: every target was matched.

``Scorer`` follows orders and submissions over a run: ``announce_order`` (an
``<order>_update_<k>`` replaces the targets of ``<order>``'s shipments; already submitted
shipments keep their score), ``submit_shipment`` (unknown shipment types are recorded but not
scored; a shipment type is scored once, re-submissions are not re-scored), ``game_score``
(the plain sum over orders; an order's time runs from its announcement until all its shipments
are submitted, or until the end) and ``max_score``. Times are sim seconds since the start of
the competition. ``format_report`` prints ARIAC 2018's end-of-trial text, byte for byte as
``operator<<`` in ARIAC.hh writes it (numbers as C++ ``ostream`` prints doubles, i.e. ``%g``;
orders and shipments sorted by id as in a ``std::map``; each closing tag of an order or
shipment score followed by an empty line, as the code does).
"""
from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, replace
from enum import Enum
from typing import Dict, List, Optional, Sequence, Tuple

from agile_cell.cell.poses import Quat, Vec3
from agile_cell.sim.trial_model import OrderSpec, ProductSpec

from agile_cell.cell.pose_rules import (DISTANCE_THRESHOLD_M, QUATERNION_DOT_THRESHOLD,  # noqa: F401 (re-exported)
                                        YAW_THRESHOLD_RAD, orientation_ok, position_ok, yaw_difference_ok)
PRODUCT_PRESENCE_POINTS = 1.0
PRODUCT_POSITION_POINTS = 0.0
PRODUCT_ORIENTATION_POINTS = 1.0
ALL_PRODUCTS_BONUS_FACTOR = 1.0


@dataclass(frozen=True)
class BoxProduct:
    """A product in a shipping box: type, pose in the box frame, and the QC verdict."""
    type: str
    xyz: Vec3
    quat_xyzw: Quat
    is_faulty: bool = False


@dataclass(frozen=True)
class ShipmentScore:
    """Score of one shipment; ``total`` is ARIAC's "Completion score"."""
    shipment_type: str = ""
    product_presence: float = 0.0
    all_products_bonus: float = 0.0
    product_pose: float = 0.0
    is_complete: bool = False
    is_submitted: bool = False
    submit_time_s: Optional[float] = None

    @property
    def total(self) -> float:
        return self.product_presence + self.all_products_bonus + self.product_pose


@dataclass(frozen=True)
class OrderScore:
    """Score of one order: its shipments sorted by type, and the time spent on it."""
    order_id: str
    shipment_scores: Tuple[ShipmentScore, ...]
    time_taken_s: float = 0.0
    announce_time_s: float = 0.0

    @property
    def total(self) -> float:
        return sum(score.total for score in self.shipment_scores)

    @property
    def is_complete(self) -> bool:
        """ARIAC: every shipment submitted (False for an order without shipments)."""
        return bool(self.shipment_scores) and all(s.is_submitted for s in self.shipment_scores)

    def shipment(self, shipment_type: str) -> ShipmentScore:
        for score in self.shipment_scores:
            if score.shipment_type == shipment_type:
                return score
        raise KeyError(shipment_type)


@dataclass(frozen=True)
class GameScore:
    """Score of a run: the plain sum over orders (no priority factor in 2018)."""
    order_scores: Tuple[OrderScore, ...]
    total_process_time_s: float = 0.0
    product_travel_time_s: float = 0.0

    @property
    def total(self) -> float:
        return sum(score.total for score in self.order_scores)

    def order(self, order_id: str) -> OrderScore:
        for score in self.order_scores:
            if score.order_id == order_id:
                return score
        raise KeyError(order_id)


@dataclass(frozen=True)
class Submission:
    """One call of ``Scorer.submit_shipment``: ``scored`` False with ``reason`` when ignored."""
    shipment_type: str
    time_s: float
    scored: bool
    reason: str


class SubmitStatus(Enum):
    """How the cell took a development-mode submission (``/ariac/submit_shipment``)."""
    SCORED = "scored"                          # scored now
    ALREADY_SUBMITTED = "already submitted"    # scored before: that score is answered again
    UNKNOWN_SHIPMENT = "unknown shipment type"  # no announced order has it: scores 0
    UNKNOWN_BOX = "unknown shipping box"
    NOT_RUNNING = "competition not in 'go'"

    @property
    def box_taken(self) -> bool:
        """True if GEAR answers ``success``: the box was looked at (even if nothing scored)."""
        return self in (SubmitStatus.SCORED, SubmitStatus.ALREADY_SUBMITTED, SubmitStatus.UNKNOWN_SHIPMENT)


def model_type(name: str) -> str:
    """Product type of a model name, as ARIAC's DetermineModelType: strips a ``scope|`` prefix,
    a trailing ``_<digits>`` and a ``_clone`` suffix (``bin1|disk_part_3`` -> ``disk_part``)."""
    result = name.rsplit("|", 1)[-1]
    stripped = result.rstrip("0123456789")
    if stripped != result and len(stripped) > 2 and stripped.endswith("_"):
        result = stripped[:-1]
    clone = result.rfind("_clone")
    return result[:clone] if clone >= 0 else result


def position_matches(product: BoxProduct, target: ProductSpec) -> bool:
    """ARIAC's position check: xy distance in the box frame within 0.03 m; z is ignored."""
    return position_ok(product.xyz, target.xyz)


def orientation_matches(product: BoxProduct, target: ProductSpec) -> bool:
    """ARIAC's orientation checks: |q . q_target| >= 0.95 (no flip), then yaw within 0.1 rad."""
    return orientation_ok(product.quat_xyzw, target.quat_xyzw)


def pose_matches(product: BoxProduct, target: ProductSpec) -> bool:
    """All three ARIAC pose checks of a product against a target of the same type."""
    return position_matches(product, target) and orientation_matches(product, target)


def score_shipment(targets: Sequence[ProductSpec], contents: Sequence[BoxProduct],
                   shipment_type: str = "") -> ShipmentScore:
    """ARIAC 2018 ``ScoreShippingBox``: score box ``contents`` against the ordered ``targets``."""
    ordered = Counter(model_type(target.type) for target in targets)
    good_in_box = Counter(model_type(p.type) for p in contents if not p.is_faulty)
    presence = 0.0
    missing = False
    for product_type, count in ordered.items():
        presence += min(count, good_in_box[product_type]) * PRODUCT_PRESENCE_POINTS
        missing = missing or good_in_box[product_type] < count
    bonus = ALL_PRODUCTS_BONUS_FACTOR * len(targets) if not missing and len(contents) == len(targets) else 0.0

    pose = 0.0
    remaining = list(targets)
    for product in contents:
        if product.is_faulty:
            continue
        product_type = model_type(product.type)
        for index, target in enumerate(remaining):
            if model_type(target.type) != product_type:
                continue
            if not position_matches(product, target):
                continue
            pose += PRODUCT_POSITION_POINTS
            if not orientation_matches(product, target):
                continue
            pose += PRODUCT_ORIENTATION_POINTS
            del remaining[index]
            break
    return ShipmentScore(shipment_type=shipment_type, product_presence=presence,
                         all_products_bonus=bonus, product_pose=pose, is_complete=not remaining)


def max_shipment_score(targets: Sequence[ProductSpec]) -> float:
    """Score of a perfect shipment: presence + bonus + pose, 3 points per ordered product."""
    return len(targets) * (PRODUCT_PRESENCE_POINTS + ALL_PRODUCTS_BONUS_FACTOR + PRODUCT_ORIENTATION_POINTS
                           + PRODUCT_POSITION_POINTS)


class _OrderState:
    """Mutable bookkeeping of one announced (base) order."""

    def __init__(self, order_id: str, announce_time_s: float) -> None:
        self.order_id = order_id
        self.announce_time_s = announce_time_s
        self.shipments: Dict[str, ShipmentScore] = {}


class Scorer:
    """ARIAC 2018 AriacScorer over a run (pure python; the GEAR node feeds it).

    ``trial_orders`` (normally ``Trial.orders``) only serve ``max_score``.
    """

    def __init__(self, trial_orders: Sequence[OrderSpec] = ()) -> None:
        self._trial_orders: Tuple[OrderSpec, ...] = tuple(trial_orders)
        self._orders: Dict[str, _OrderState] = {}
        self._targets: Dict[str, Tuple[ProductSpec, ...]] = {}       # shipment type -> targets
        self._order_of_shipment: Dict[str, str] = {}                   # shipment type -> order id
        self._submissions: List[Submission] = []

    # -- events --

    def announce_order(self, order: OrderSpec, time_s: float) -> None:
        """Start scoring an order, or apply an update (``order_0_update_0`` changes ``order_0``).

        An update replaces the targets of every shipment of the base order; submitted shipments
        keep their score, unsubmitted shipment types the update no longer has are dropped, new
        ones are added. The order's time still counts from the base order's announcement."""
        base_id = order.base_order_id
        state = self._orders.get(base_id)
        if state is None:
            state = _OrderState(base_id, time_s)
            self._orders[base_id] = state
        new_types = order.shipment_types()
        for shipment_type in list(state.shipments):
            if shipment_type not in new_types and not state.shipments[shipment_type].is_submitted:
                del state.shipments[shipment_type]
                self._targets.pop(shipment_type, None)
                self._order_of_shipment.pop(shipment_type, None)
        for shipment_type in new_types:
            state.shipments.setdefault(shipment_type, ShipmentScore(shipment_type=shipment_type))
            self._targets[shipment_type] = order.products
            self._order_of_shipment[shipment_type] = base_id

    def submit_shipment(self, shipment_type: str, contents: Sequence[BoxProduct], time_s: float) -> bool:
        """Score a shipping box as ``shipment_type``; False (recorded, unscored) if the type is
        unknown or was already submitted."""
        order_id = self._order_of_shipment.get(shipment_type)
        if order_id is None:
            self._submissions.append(Submission(shipment_type, time_s, False, "unknown shipment type"))
            return False
        state = self._orders[order_id]
        if state.shipments[shipment_type].is_submitted:
            self._submissions.append(Submission(shipment_type, time_s, False, "already submitted"))
            return False
        score = score_shipment(self._targets[shipment_type], contents, shipment_type)
        state.shipments[shipment_type] = replace(score, is_submitted=True, submit_time_s=time_s)
        self._submissions.append(Submission(shipment_type, time_s, True, "scored"))
        return True

    # -- queries --

    def shipment_score(self, shipment_type: str) -> Optional[ShipmentScore]:
        """Current score of a known shipment type (unsubmitted: all zero); None if unknown."""
        order_id = self._order_of_shipment.get(shipment_type)
        return None if order_id is None else self._orders[order_id].shipments[shipment_type]

    def shipment_targets(self, shipment_type: str) -> Optional[Tuple[ProductSpec, ...]]:
        """The products a known shipment type must hold now (after updates); None if unknown."""
        return self._targets.get(shipment_type)

    def known_shipment_types(self) -> List[str]:
        return sorted(self._targets)

    def announced_order_ids(self) -> List[str]:
        return sorted(self._orders)

    def is_order_complete(self, order_id: str) -> bool:
        """True once every shipment of the announced order was submitted."""
        state = self._orders.get(order_id)
        return state is not None and bool(state.shipments) and all(
            score.is_submitted for score in state.shipments.values())

    @property
    def submissions(self) -> Tuple[Submission, ...]:
        return tuple(self._submissions)

    @property
    def submission_count(self) -> int:
        """How many submissions so far (every one is recorded, scored or not)."""
        return len(self._submissions)

    def current_total(self) -> float:
        """Sum of the submitted shipment scores so far (ARIAC's /ariac/current_score)."""
        return sum(score.total for state in self._orders.values() for score in state.shipments.values())

    def game_score(self, total_process_time_s: float, product_travel_time_s: float) -> GameScore:
        """Snapshot of the game score; unfinished orders count time until ``total_process_time_s``."""
        orders = []
        for order_id in sorted(self._orders):
            state = self._orders[order_id]
            shipments = tuple(state.shipments[t] for t in sorted(state.shipments))
            complete = bool(shipments) and all(s.is_submitted for s in shipments)
            if complete:
                end_s = max(s.submit_time_s for s in shipments if s.submit_time_s is not None)
            else:
                end_s = total_process_time_s
            orders.append(OrderScore(order_id, shipments, max(0.0, end_s - state.announce_time_s),
                                     state.announce_time_s))
        return GameScore(tuple(orders), total_process_time_s, product_travel_time_s)

    def max_score(self) -> float:
        """Best possible game score: every shipment of every order perfect, each order at the
        content of its last update. Uses the trial's orders, else the announced ones."""
        if self._trial_orders:
            final: Dict[str, OrderSpec] = {}
            for spec in self._trial_orders:
                final[spec.base_order_id] = spec
            return sum(max_shipment_score(spec.products) * spec.shipment_count for spec in final.values())
        return sum(max_shipment_score(targets) for targets in self._targets.values())

    @staticmethod
    def format_report(game: GameScore) -> str:
        """ARIAC 2018's end-of-trial printout (see ``format_report``)."""
        return format_report(game)


def _number(value: float) -> str:
    """A double as C++ ``std::ostream`` prints it by default (``%g``, 6 significant digits)."""
    return format(value, "g")


def _flag(value: bool) -> str:
    return "true" if value else "false"


def format_shipment_score(score: ShipmentScore) -> str:
    return (f"<shipment_score {score.shipment_type}>\n"
            f"Completion score: [{_number(score.total)}]\n"
            f"Complete: [{_flag(score.is_complete)}]\n"
            f"Submitted: [{_flag(score.is_submitted)}]\n"
            f"Product presence score: [{_number(score.product_presence)}]\n"
            f"All products bonus: [{_number(score.all_products_bonus)}]\n"
            f"Product pose score: [{_number(score.product_pose)}]\n"
            f"</shipment_score>\n")


def format_order_score(score: OrderScore) -> str:
    lines = (f"<order_score {score.order_id}>\n"
             f"Total order score: [{_number(score.total)}]\n"
             f"Time taken: [{_number(score.time_taken_s)}]\n"
             f"Complete: [{_flag(score.is_complete)}]\n")
    for shipment in sorted(score.shipment_scores, key=lambda s: s.shipment_type):
        lines += format_shipment_score(shipment) + "\n"
    return lines + "</order_score>\n"


def format_report(game: GameScore) -> str:
    """ARIAC 2018's end-of-trial text: "End of trial. Final score: X", "Score breakdown:" and
    the ``<game_score>`` block (Total game score, Total process time, Product travel time, then
    each order and its shipments)."""
    text = (f"End of trial. Final score: {_number(game.total)}\n"
            f"Score breakdown:\n"
            f"<game_score>\n"
            f"Total game score: [{_number(game.total)}]\n"
            f"Total process time: [{_number(game.total_process_time_s)}]\n"
            f"Product travel time: [{_number(game.product_travel_time_s)}]\n")
    for order in sorted(game.order_scores, key=lambda o: o.order_id):
        text += format_order_score(order) + "\n"
    return text + "</game_score>\n"
