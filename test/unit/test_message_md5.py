"""ARIAC's and ROSPlan's message packages are drop-ins: every message and service of GEAR 2.1.7's
osrf_gear (ariac_2018 branch) and of ROSPlan master's rosplan_knowledge_msgs / rosplan_dispatch_msgs
(actions included) exists under its original package and name, with the MD5 sum of the original definition. ROS 1
compares type name and MD5 when a topic or service connects, so an ARIAC or ROSPlan client built
against the originals talks to this cell and this planning system unchanged.

The expected sums were computed (genmsg) from the original .msg/.srv files; they are values, not
copies of the definitions. The generated Python classes come from the bootstrap's catkin build.
"""
import importlib

import pytest

ORIGINAL_MD5 = {
    "osrf_gear/ConveyorBeltState": "c0b232b8dd148cb7c71d4df1ea72012c",
    "osrf_gear/DetectedProduct": "c1078dfbc537fe0a742246656582af4f",
    "osrf_gear/LogicalCameraImage": "8d82d9667c3484c611dd31e2f750668a",
    "osrf_gear/Model": "a85d66a9bab1444dfa98ed432ed88734",
    "osrf_gear/Order": "7b1fae2b1b5b865669288ed4d65f96fc",
    "osrf_gear/PopulationState": "2815464f55ab63684cc1bc38072d0b9b",
    "osrf_gear/Product": "a85d66a9bab1444dfa98ed432ed88734",
    "osrf_gear/Proximity": "7ba3dd0f5ec6df7b148eb145074dcc63",
    "osrf_gear/Shipment": "57006507607aaac4f92f60b55c0758d6",
    "osrf_gear/ShippingBox": "53782ca48920c2015fda721bf54da752",
    "osrf_gear/ShippingBoxContents": "84e32b7066f69c6919d8d27ea7fea923",
    "osrf_gear/StorageUnit": "65485572bdec5ec0a1af089b1cfe78c7",
    "osrf_gear/VacuumGripperState": "60714eed20fb6d744d2c10a1fb15dc69",
    "osrf_gear/ConveyorBeltControl": "8b0e8e2d213d4fc4d0fcb5152aec2d9d",
    "osrf_gear/DroneControl": "5df8ff5f4552660de2945f5478b39f6b",
    "osrf_gear/GetMaterialLocations": "cbf263a50360138b80b1bdd46f5ff56f",
    "osrf_gear/PopulationControl": "02058b7d55716526fae62eb68abd6f31",
    "osrf_gear/SubmitShipment": "4cd8ef98ab9d0276679dc92b8db2aac6",
    "osrf_gear/VacuumGripperControl": "6a0b406242562fc416b2c9c8a3efb051",
    "rosplan_dispatch_msgs/ActionDispatch": "9d0c5c1ebcb48d5f31ecc568f41bc70b",
    "rosplan_dispatch_msgs/ActionFeedback": "6efa68a42d1d10ddf52cc6b649317f64",
    "rosplan_dispatch_msgs/CompletePlan": "18e478092c6dc720696935108af2bf4d",
    "rosplan_dispatch_msgs/EsterelPlan": "1e103f349c0e055ed599b6701e869ea7",
    "rosplan_dispatch_msgs/EsterelPlanEdge": "1d2c55d97ec5947580a42b9057d254ce",
    "rosplan_dispatch_msgs/EsterelPlanNode": "56c4d424c0ed136cc9c74dbcf89f9977",
    "rosplan_dispatch_msgs/DispatchService": "7e14a3412cb82ba736fcf0fad2853ed3",
    "rosplan_dispatch_msgs/GetPlanningParams": "b809da7a1aeeaa475218aad83ae1b3c4",
    "rosplan_dispatch_msgs/ParsingService": "30a7fd003c9a74d70dc3c96bf0a9476f",
    "rosplan_dispatch_msgs/PlanningService": "b620a1e7a07d465aa5a10fe0ee615756",
    "rosplan_dispatch_msgs/ProblemService": "61fb3e0dd88c35b2c75cf0b688f40ee8",
    "rosplan_knowledge_msgs/DomainAssignment": "608e2cda022aeb305ce8f279edb74325",
    "rosplan_knowledge_msgs/DomainFormula": "b9c7cfc3aa64764d3a82f96d3671bab1",
    "rosplan_knowledge_msgs/DomainInequality": "f37701458d82c14a53dcc25df39cacaa",
    "rosplan_knowledge_msgs/DomainOperator": "169396bd4c8278ca06550ef5a062c243",
    "rosplan_knowledge_msgs/ExprBase": "5d33d1b51272864ef936be512369146f",
    "rosplan_knowledge_msgs/ExprComposite": "9633231342c31ed233d306d6bf5cb1d3",
    "rosplan_knowledge_msgs/KnowledgeItem": "eb1f72eba0c2c67ff10276f88d435a64",
    "rosplan_knowledge_msgs/ProbabilisticEffect": "38057e6bf125b030ee96bd190e741d81",
    "rosplan_knowledge_msgs/StatusUpdate": "184cadf1052e240c262af1a764339990",
    "rosplan_knowledge_msgs/GenerateProblemService": "691992df67730037ceca53e2831f2e82",
    "rosplan_knowledge_msgs/GetAttributeService": "3cc82ef324f36bd679ecec445033047e",
    "rosplan_knowledge_msgs/GetDomainAttributeService": "900aa034059a0ceeaa146f6ab4b7e066",
    "rosplan_knowledge_msgs/GetDomainNameService": "60174b39a7780212f0384c8d050df5a0",
    "rosplan_knowledge_msgs/GetDomainOperatorDetailsService": "ea304d01d151ad19fdb0e9adb942df1a",
    "rosplan_knowledge_msgs/GetDomainOperatorService": "01315931b687093b9f4ca53107f02d57",
    "rosplan_knowledge_msgs/GetDomainPredicateDetailsService": "a802ceff5ba44f69f622d31862a51d40",
    "rosplan_knowledge_msgs/GetDomainTypeService": "8cb6e21c43cdf2ec143646b3aeb9fd3d",
    "rosplan_knowledge_msgs/GetEnumerableTypeService": "620e0db27dedf37a3e89c5aaa3324d1b",
    "rosplan_knowledge_msgs/GetInstanceService": "72fcbb7309926c5129a3fae2ecc031b8",
    "rosplan_knowledge_msgs/GetMetricService": "2a717b6a70afe64acb5dfd82f017c6e7",
    "rosplan_knowledge_msgs/GetRDDLFluentType": "8b1465b2af1b2d6bd749f28c18e9cc8e",
    "rosplan_knowledge_msgs/GetRDDLImmediateReward": "837ccfec14d9d69a332bf7294d27c502",
    "rosplan_knowledge_msgs/GetRDDLParams": "0cf0ef8b4c4b342e8f951535dfe54dba",
    "rosplan_knowledge_msgs/KnowledgeQueryService": "91db8a76313a655a28845a16ca034c12",
    "rosplan_knowledge_msgs/KnowledgeUpdateService": "d060e04949a9983be27b1c491c4edf7c",
    "rosplan_knowledge_msgs/KnowledgeUpdateServiceArray": "87adfe9fbf9cea1700562caba17464f6",
    "rosplan_knowledge_msgs/ReloadRDDLDomainProblem": "46f5005f9ac31164db24c532bfe60e3b",
    "rosplan_knowledge_msgs/SetFloat": "47e426851263ec40954663841ebdb36b",
    "rosplan_knowledge_msgs/SetInt": "bc437afb45673379bdb9f299f9cbbc9e",
    "rosplan_knowledge_msgs/SetNamedBool": "c7f243f8c6655aded1b4e1f571c7cee3",
    # ROSPlan's two actions, as actionlib_msgs' genaction expands them
    "rosplan_dispatch_msgs/NonBlockingDispatchAction": "2b19b905d937c7f85dffd06ae1609586",
    "rosplan_dispatch_msgs/NonBlockingDispatchActionFeedback": "921db2a2208639b9e4023cde00df0f98",
    "rosplan_dispatch_msgs/NonBlockingDispatchActionGoal": "a60dfc14b207ac75b14e883f79f64a44",
    "rosplan_dispatch_msgs/NonBlockingDispatchActionResult": "28adc64a33bb912694894eb99f48ad5b",
    "rosplan_dispatch_msgs/NonBlockingDispatchFeedback": "b0e54af8f023d5f87ea17158522ba89a",
    "rosplan_dispatch_msgs/NonBlockingDispatchGoal": "e470da16a00a40cddd225949002a7485",
    "rosplan_dispatch_msgs/NonBlockingDispatchResult": "7e14a3412cb82ba736fcf0fad2853ed3",
    "rosplan_dispatch_msgs/PlanAction": "d66266e3421d67a76aefe7a42bc8853a",
    "rosplan_dispatch_msgs/PlanActionFeedback": "f06ec5fbcc6a7668724052a6ea109f75",
    "rosplan_dispatch_msgs/PlanActionGoal": "021acace174dad0740f723d15cd7717f",
    "rosplan_dispatch_msgs/PlanActionResult": "76b9f4272133e5928a8d54e9ce17a32a",
    "rosplan_dispatch_msgs/PlanFeedback": "791f3441963c8bf65c82e3e2bc873576",
    "rosplan_dispatch_msgs/PlanGoal": "ec56e034bdab5d47c02286cf335fd906",
    "rosplan_dispatch_msgs/PlanResult": "313411de2c1c77ce96678865cae2f3a7",
}


def _generated_class(type_name: str):
    package, name = type_name.split("/")
    for kind in ("msg", "srv"):
        module = importlib.import_module(f"{package}.{kind}")
        if hasattr(module, name):
            return getattr(module, name)
    raise AssertionError(f"{type_name} is not generated (neither {package}.msg nor {package}.srv has it)")


@pytest.mark.parametrize("type_name", sorted(ORIGINAL_MD5))
def test_each_type_has_its_original_name_and_md5(type_name):
    generated = _generated_class(type_name)
    assert generated._type == type_name
    assert generated._md5sum == ORIGINAL_MD5[type_name], f"{type_name}: definition differs from the original"


def test_every_original_package_is_complete():
    packages = {name.split("/")[0] for name in ORIGINAL_MD5}
    assert packages == {"osrf_gear", "rosplan_knowledge_msgs", "rosplan_dispatch_msgs"}
    assert len(ORIGINAL_MD5) == 74  # 60 messages and services, 2 actions of 7 messages each
