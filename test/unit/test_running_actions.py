"""Which strays a finished action took out of their box (the population forgets their reports)."""
from agile_cell.actions.population.running_actions import taken_out_strays


def test_a_take_out_and_a_slot_clearing_take_their_stray_out():
    assert taken_out_strays("ur_take_out", ("ur10", "station_bin1", "stray_1", "disk_part", "shipping_box_0",
                                            "belt_offset_0")) == ["stray_1"]
    assert taken_out_strays("ur_clear_slot", ("ur10", "station_bin3", "stray_2", "faulty", "order_0_shipment_0_p3",
                                              "shipping_box_1", "belt_offset_m1")) == ["stray_2"]


def test_other_actions_take_nothing_out():
    assert taken_out_strays("ur_place", ("ur10", "station_bin3", "disk_part", "order_0_shipment_0_p3",
                                         "shipping_box_1", "belt_offset_m1")) == []
    assert taken_out_strays("ur_discard", ("ur10", "station_bin3", "faulty")) == []
