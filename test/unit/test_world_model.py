"""The population's CellModel message: plain types -> message -> plain types is lossless."""
from agile_cell.actions.messages import cell_model_msg, world_model_of
from agile_cell.actions.orders import Slot
from agile_cell.actions.part_registry import PartRecord
from agile_cell.actions.world_model import BoxInfo, WorldModel


def _model() -> WorldModel:
    part = PartRecord("disk_part_bin1_0", "disk_part", "bin1", (-0.775, -0.49, 0.76), (0.0, 0.0, 0.0, 1.0))
    slot = Slot("order_0_shipment_0_p0", "shipping_box_0", "order_0_shipment_0", "disk_part",
                (0.1, -0.1, 0.0), (0.0, 0.0, 0.7071067811865476, 0.7071067811865476))
    boxes = {"shipping_box_0": BoxInfo("shipping_box_0", "order_0_shipment_0", "bin2"),
             "shipping_box_1": BoxInfo("shipping_box_1", "", "bin1")}
    return WorldModel({part.name: part}, {slot.name: slot}, boxes, ("belt_offset_m1", "belt_offset_0"))


def test_the_message_carries_parts_slots_and_boxes_unchanged():
    model = _model()
    assert world_model_of(cell_model_msg(model)) == model


def test_lookups_answer_none_or_empty_for_what_is_not_there():
    model = _model()
    assert model.part("gear_part_bin1_0") is None
    assert model.slot("order_9_shipment_0_p0") is None
    assert model.shipment_of("shipping_box_1") == ""
    assert model.shipment_of("shipping_box_0") == "order_0_shipment_0"
    assert WorldModel().shipment_of("shipping_box_0") == ""
