"""ARIAC's announcement conditions (wanted / unwanted products) and shipment_count > 1, end to end in
the simulated cell's order queue and in the action layer's OrderBook."""
from agile_cell.actions.orders import OrderBook
from agile_cell.actions.orders import OrderSpec as AnnouncedOrder
from agile_cell.actions.orders import ProductSpec as AnnouncedProduct
from agile_cell.actions.orders import ShipmentSpec
from agile_cell.sim.cell import OrderAnnouncer, product_counts
from agile_cell.sim.scorer import Scorer
from agile_cell.sim.trial_model import OrderSpec, ProductSpec
from agile_cell.sim.world import ContentItem


def products(*types):
    return tuple(ProductSpec(f"p{i}", t, (0.1 * i, 0.0, 0.0), (0.0, 0.0, 0.0)) for i, t in enumerate(types))


def item(part_type, faulty=False, name="x"):
    return ContentItem(name, part_type, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0), faulty)


ORDER_0 = OrderSpec("order_0", "time", 0.0, 1, products("disk_part", "disk_part", "gear_part"))


def announcer(*later):
    queue = OrderAnnouncer([ORDER_0, *later], Scorer())
    assert [o.order_id for o in queue.update(0.0, [[]])] == ["order_0"]
    return queue


def test_a_wanted_products_order_comes_once_one_box_holds_that_many_of_its_products():
    order_1 = OrderSpec("order_1", "wanted_products", 2, 1, products("disk_part", "pulley_part"))
    queue = announcer(order_1)
    assert queue.update(5.0, [[item("disk_part"), item("gear_part")], [item("pulley_part")]]) == []
    assert queue.update(6.0, [[item("disk_part"), item("pulley_part")], []]) == [order_1]


def test_faulty_products_and_surplus_copies_are_not_wanted():
    order_1 = OrderSpec("order_1", "wanted_products", 2, 1, products("disk_part", "pulley_part"))
    queue = announcer(order_1)
    assert queue.update(5.0, [[item("disk_part"), item("disk_part"), item("pulley_part", faulty=True)]]) == []


def test_an_unwanted_products_order_counts_what_it_does_not_ask_for():
    order_1 = OrderSpec("order_1", "unwanted_products", 2, 1, products("pulley_part"))
    queue = announcer(order_1)
    assert queue.update(5.0, [[item("disk_part"), item("pulley_part")]]) == []
    assert queue.update(6.0, [[item("disk_part"), item("gear_part"), item("pulley_part")]]) == [order_1]


def test_wanted_products_count_every_shipment_of_the_next_order():
    # ARIAC's task manager lists the products of all shipments: 2 shipments of one disk want 2 disks
    order_1 = OrderSpec("order_1", "wanted_products", 2, 2, products("disk_part"))
    assert product_counts(order_1, [item("disk_part"), item("disk_part")]) == (2, 0)
    queue = announcer(order_1)
    assert queue.update(5.0, [[item("disk_part"), item("disk_part")]]) == [order_1]


def test_a_condition_order_comes_at_once_when_no_order_is_in_progress():
    order_1 = OrderSpec("order_1", "wanted_products", 5, 1, products("pulley_part"))
    queue = OrderAnnouncer([order_1], Scorer())
    assert queue.update(0.1, [[]]) == [order_1]


def test_an_update_on_a_condition_keeps_its_base_orders_shipment_types():
    update = OrderSpec("order_0_update_0", "wanted_products", 1, 2, products("disk_part"))
    queue = announcer(update)
    assert queue.update(3.0, [[item("disk_part")]]) == [update]
    assert update.shipment_types() == ["order_0_shipment_0", "order_0_shipment_1"]
    assert queue.in_progress() == ["order_0"]


def announced(order_id, shipment_types, *types):
    items = tuple(AnnouncedProduct(t, (0.1 * i, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0)) for i, t in enumerate(types))
    return AnnouncedOrder(order_id, tuple(ShipmentSpec(s, items) for s in shipment_types))


def test_each_shipment_of_an_order_gets_its_own_box_right_to_left():
    book = OrderBook(["shipping_box_1", "shipping_box_0"])
    added, _ = book.add_order(announced("order_0", ["order_0_shipment_0", "order_0_shipment_1"], "disk_part", "gear_part"))
    assert book.box_of_shipment == {"order_0_shipment_0": "shipping_box_1", "order_0_shipment_1": "shipping_box_0"}
    assert len(added) == 4 and len({slot.name for slot in added}) == 4
    assert [s.type for s in book.slots_of_box("shipping_box_0")] == ["disk_part", "gear_part"]


def test_a_shipment_without_a_free_box_waits_unassigned():
    book = OrderBook(["shipping_box_0"])
    book.add_order(announced("order_0", ["order_0_shipment_0", "order_0_shipment_1"], "disk_part"))
    assert book.unassigned == ["order_0_shipment_1"]


def test_an_update_replaces_the_products_of_both_shipments_in_their_boxes():
    book = OrderBook(["shipping_box_1", "shipping_box_0"])
    book.add_order(announced("order_0", ["order_0_shipment_0", "order_0_shipment_1"], "disk_part", "gear_part"))
    added, removed = book.add_order(announced("order_0_update_0", ["order_0_shipment_0", "order_0_shipment_1"],
                                              "pulley_part"))
    assert len(removed) == 4 and [(s.box, s.type) for s in added] == [("shipping_box_1", "pulley_part"),
                                                                      ("shipping_box_0", "pulley_part")]
