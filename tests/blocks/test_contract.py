"""The component library against THE CONTRACT: the interface page, ``reference/tue-interfaces.md``
of the project's shared material (beside the checkout, not shipped with it).

The tables below are transcribed from that page, not from our code: when a test here
fails, the component deviates from the interface the real scripts are written against,
and the component (not the table) is what to fix. Each entry carries only what the page
says: a port's type or event-ness is ``None`` (unchecked) where the page leaves it open.
Two conventions of the page's introduction are applied throughout: "Signals are vectors
of doubles" (a signal port is ``doubles``), and "Some ports and properties only exist
after configure (their number depends on properties)", so the others exist as soon as
the component is loaded. Ports whose number depends on properties are checked after
configure with the properties that make them (``DYNAMIC``), with their exact count.

The last test deploys a small chain from two scripts written in the style of the real
ones (the quirks of the page's "Scripting features" section) on our deployer.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from deployer.core import State, component_type
from deployer.core.component import TaskContext
from deployer.core.types import lookup_type


# -- the expectation records ----------------------------------------------------------------
@dataclass(frozen=True)
class P:
    """A port the page names: direction ``in``/``out``; ``event`` and ``type`` None when
    the page does not say."""
    name: str
    direction: str
    type: str | None = None
    event: bool | None = None


def In(name: str, type: str | None = None, event: bool | None = None) -> P:  # noqa: N802
    return P(name, "in", type, event)


def EvIn(name: str, type: str | None = None) -> P:  # noqa: N802
    return P(name, "in", type, True)


def Out(name: str, type: str | None = None) -> P:  # noqa: N802
    return P(name, "out", type)


D = "doubles"  # "Signals are vectors of doubles"


@dataclass
class Spec:
    """One component as the page lists it."""
    properties: list[str]
    ports: list[P] = field(default_factory=list)
    #: operation name -> number of arguments (None: the page gives no signature)
    operations: dict[str, int | None] = field(default_factory=dict)
    aliases: dict[str, str] = field(default_factory=dict)
    defaults: dict[str, Any] = field(default_factory=dict)
    units: dict[str, str] = field(default_factory=dict)
    #: property -> script type, where the page says (``arrays``, ``ints``, ``strings``, ...)
    types: dict[str, str] = field(default_factory=dict)


A = "array"
CONTRACT: dict[str, Spec] = {
    # ---- Sources
    "SOURCES::ConstantSignal": Spec(["vector_size", "value"], [Out("out", D)]),
    "SOURCES::ConstantBool": Spec(["value"], [Out("out", "bool")]),
    "SOURCES::StepSignal": Spec(["vector_size", "step_time", "init_value", "final_value"],
                                [Out("out", D)],
                                types={"step_time": A, "init_value": A, "final_value": A}),
    "SOURCES::SineWave": Spec(["vector_size", "frequency", "amplitude", "phase", "bias"],
                              [Out("out", D)],
                              types={"frequency": A, "amplitude": A, "phase": A, "bias": A}),
    "SOURCES::UniformRandomNumber": Spec(["vector_size", "minimum", "maximum"], [Out("out", D)],
                                         types={"minimum": A, "maximum": A}),
    "SOURCES::ReferenceGenerator": Spec(
        ["vector_size", "number_of_inports", "inport_sizes", "InterpolatorDt", "InterpolatorEps",
         "minPosition", "maxPosition", "maxVelocity", "maxAcceleration"],
        [In("initial_pos", D), Out("posout", D), Out("velout", D), Out("accout", D)],
        operations={"resetReference": 0}, types={"inport_sizes": "ints"}),
    # ---- Math
    "MATH::Gain": Spec(["vectorsize", "gain"], [EvIn("in", D), Out("out", D)]),
    "MATH::Addition": Spec(["vectorsize", "numberofinputs"]),  # every port made at configure
    "MATH::MatrixTransform": Spec(["Nrows", "Ncolumns"]),      # ports and rows after configure
    "MATH::SmallerLarger": Spec(["numberofinports", "input_sizes", "bound_values", "smaller",
                                 "direct_to_ROS"], types={"smaller": "ints"}),
    "MATH::Integrator": Spec(["vector_size"], [In("in", D), In("reset"), In("initial", D),
                                               Out("out", D)]),
    # ---- Filters: the single filters' ports are the library's usual main `in`/`out`
    "FILTERS::SecondOrderLowPasses": Spec(
        ["vector_size", "sampling_time", "pole_frequency", "pole_damping"],
        [In("in", D), Out("out", D)], units={"pole_frequency": "Hz"}),
    "FILTERS::LeadLag": Spec(["zero_frequency", "pole_frequency"], [In("in", D), Out("out", D)]),
    "FILTERS::WeakIntegrators": Spec(["zero_frequency"], [In("in", D), Out("out", D)]),
    "FILTERS::SkewedNotch": Spec(["zero_frequency", "zero_damping", "pole_frequency", "pole_damping"],
                                 [In("in", D), Out("out", D)]),
    "FILTERS::Polynomials": Spec(["vector_size", "orders"], [In("in", D), Out("out", D)],
                                 types={"orders": "ints"}),
    "FILTERS::FeedForward": Spec(
        ["vector_size", "coulomb_gain", "viscous_gain", "acceleration_gain", "direction_gain"],
        [In("vel_in", D), In("acc_in", D), Out("out", D)]),
    "FILTERS::Controller": Spec(
        ["vector_size", "sampling_time", "number_of_refports", "refinport_sizes",
         "number_of_ffwports", "controllers", "gains", "zero_freq_WeakIntegrator",
         "zero_freq_LeadLag", "pole_freq_LeadLag", "zero_freq_Notch", "zero_damp_Notch",
         "pole_freq_Notch", "pole_damp_Notch", "pole_freq_LowPass", "pole_damp_LowPass"],
        [EvIn("pos_in", D), In("enable", "bool"), Out("out", D), Out("jointErrors", D),
         Out("references", D)],
        types={"refinport_sizes": "ints", "controllers": "strings"}),
    # ---- SOEM interfacing
    "SOEM::ReadEncoders": Spec(
        ["encoderbits", "enc2SI", "offset"],
        [Out("out", D), Out("vel", D), Out("out_enc", D), In("in_reNull", "bool"),
         In("in_init", "doubles")],
        operations={"ResetEncoders": 1}, defaults={"encoderbits": 65536}),
    "SOEM::AnalogOutsGeneric": Spec(["numberofinports", "numberofoutports", "input_sizes",
                                     "output_sizes", "output_positions"]),
    "SOEM::AnalogInsGeneric": Spec(["inport_dimensions", "outport_dimensions", "from_which_inport",
                                    "from_which_entry"]),
    "SOEM::DigitalOuts": Spec(["number_of_bits"], [Out("digital_out", "DigitalMsg")],
                              defaults={"number_of_bits": 2}),
    # ---- Supervisory
    "SUPERVISORY::Safety": Spec(
        ["Nj", "Nm", "maxJointErrors", "motorSaturations", "maxConSatTime", "additional_safeties"],
        # enable is wired to Controller.enable (bool) and the boards' enablePort (bool)
        [In("jointErrors", D), EvIn("controlEffort", D), Out("enable", "bool"), Out("error")],
        aliases={"NJ": "Nj", "NM": "Nm"}, units={"maxConSatTime": "s"},
        types={"maxJointErrors": A, "motorSaturations": A, "maxConSatTime": "double",
               "additional_safeties": "strings"}),
    "SUPERVISORY::Supervisor": Spec(
        ["ebuttonorder", "restart_aftererror"],
        [In("rosshutdown"), In("rosetherCATenabled"), In("serialRunning", "EncoderMsg"),
         In("dashboardCmd"), Out("hardware_status"), Out("ebutton_status")],
        operations={"CreateRobotObject": 2, "AddBodyPart": 5, "AddAllwaysOnPeer": 1,
                    "AddEnabledPeer": 2, "AddOpOnlyPeer": None, "AddHomingOnlyPeer": None,
                    "StartBodyPart": 1, "StopBodyPart": 1},
        types={"ebuttonorder": "strings"}),
    # ---- ROS side
    "ROS::ReadTwistMsg": Spec(["max_start_vel", "max_vel", "max_acc", "max_interval"],
                              [EvIn("cmd_vel", "geometry_msgs/Twist"), Out("out", D),
                               Out("out_acc", D)],
                              units={"max_interval": "s"}, types={"max_vel": A, "max_acc": A}),
    "ROS::JointStateToDoubles": Spec(["vector_size"],
                                     [In("in", "sensor_msgs/JointState"), Out("pos_out", D),
                                      Out("vel_out", D), Out("eff_out", D)]),
    "ROS::DoublesToROS": Spec(["NumberOfDoublesInVector"], [In("in", D)]),
    "ROS::PublishOdometry": Spec(["base_link_frame", "odom_frame"],
                                 [In("pos", D), In("reset"), Out("odom", "nav_msgs/Odometry")]),
    "ROS::RosDiagnostics": Spec(["statusname", "NumberOfVectorPorts", "NumberOfBoolPorts"],
                                [Out("diagnostics")]),
    # ---- SERGIO-specific
    "SERGIOCUSTOM::ConversionSpindleAngle": Spec(
        ["spindle_to_angle", "output_joint_states", "JointNames"], [EvIn("in", D), Out("out", D)],
        types={"spindle_to_angle": "bool", "JointNames": "strings"}),
    "SERGIOCUSTOM::TorsoFeedForward": Spec(["mass_arms"],
                                           [EvIn("ref_in", D), In("vel_in", D), Out("ffw_out", D)]),
    "SERGIOCUSTOM::InitCalipherToSpindle": Spec(
        ["offset_caliphers"],
        [In("in_calipher", "AnalogMsg"), Out("out", D), Out("out_reset", D),
         Out("out_safe", "std_msgs/Bool")], types={"offset_caliphers": A}),
    # ---- Tracing (the ports come at configure: DYNAMIC)
    "Signal::TraceCrash": Spec(["vector_sizes", "buffersize", "filename", "Ts"],
                               defaults={"buffersize": 16384, "filename": "data.txt", "Ts": 0.001},
                               types={"vector_sizes": A, "buffersize": "int", "filename": "string",
                                      "Ts": "double"}),
    # ---- SOEM (the services come at configure: test_soem_master_services)
    "soem_master::SoemMasterComponent": Spec(["ifname"], defaults={"ifname": "eth0"},
                                             types={"ifname": "string"}),
}


@dataclass
class Dynamic:
    """Ports/properties that exist after configure with ``setup`` (plus ``calls``, operations
    run after configure); ``absent``: names that must NOT exist (the count is exact)."""
    id: str
    type: str
    setup: dict[str, Any]
    ports: list[P] = field(default_factory=list)
    properties: list[str] = field(default_factory=list)
    absent: list[str] = field(default_factory=list)
    calls: list[tuple[str, tuple]] = field(default_factory=list)


DYNAMIC: list[Dynamic] = [
    Dynamic("reference-generator-posin", "SOURCES::ReferenceGenerator",
            {"vector_size": 3, "number_of_inports": 2, "inport_sizes": [1, 2]},
            ports=[In("posin1", D), In("posin2", D)], absent=["posin3"]),
    Dynamic("addition-3-inputs", "MATH::Addition", {"vectorsize": 2, "numberofinputs": 3},
            ports=[EvIn("in1_ev", D), In("in2", D), In("in3", D), Out("out", D)],
            absent=["in1", "in4"]),
    Dynamic("matrix-transform-rows", "MATH::MatrixTransform", {"Nrows": 3, "Ncolumns": 4},
            ports=[EvIn("in", D), Out("out", D)],
            properties=["function1", "function2", "function3"], absent=["function4"]),
    Dynamic("smaller-larger-bool", "MATH::SmallerLarger",
            {"numberofinports": 2, "input_sizes": [1, 2]},
            ports=[EvIn("in1", D), EvIn("in2", D), Out("out1", "bool"), Out("out2", "bool"),
                   Out("out3", "bool")], absent=["in3", "out4", "outmsg1"]),
    Dynamic("smaller-larger-ros", "MATH::SmallerLarger",
            {"numberofinports": 1, "input_sizes": [2], "direct_to_ROS": True},
            ports=[EvIn("in1", D), Out("outmsg1", "std_msgs/Bool"), Out("outmsg2", "std_msgs/Bool")],
            absent=["out1", "outmsg3"]),
    Dynamic("polynomials-coefficients", "FILTERS::Polynomials", {"vector_size": 2, "orders": [1, 2]},
            properties=["coefficients1", "coefficients2"], absent=["coefficients3"]),
    Dynamic("controller-ref-ffw", "FILTERS::Controller",
            {"vector_size": 3, "number_of_refports": 2, "refinport_sizes": [1, 2],
             "number_of_ffwports": 2, "gains": [1.0, 1.0, 1.0]},
            ports=[In("ref_in1", D), In("ref_in2", D), In("ffw_in1", D), In("ffw_in2", D)],
            absent=["ref_in3", "ffw_in3"]),
    Dynamic("read-encoders-3", "SOEM::ReadEncoders", {"enc2SI": [1.0, 1.0, 1.0]},
            ports=[EvIn("enc1_in", "EncoderMsg"), In("enc2_in", "EncoderMsg"),
                   In("enc3_in", "EncoderMsg")], absent=["enc4_in", "enc0_in"]),
    Dynamic("analog-outs-generic", "SOEM::AnalogOutsGeneric",
            {"numberofinports": 2, "numberofoutports": 2, "input_sizes": [1, 2],
             "output_sizes": [2, 2], "output_positions": [1, 0, 1, 1]},
            ports=[EvIn("in1", D), EvIn("in2", D), Out("out1", "AnalogMsg"), Out("out2", "AnalogMsg")],
            absent=["in3", "out3"]),
    Dynamic("analog-ins-generic", "SOEM::AnalogInsGeneric",
            {"inport_dimensions": [3, 2], "outport_dimensions": [2, 1],
             "from_which_inport": [1, 2, 1], "from_which_entry": [1, 2, 3]},
            ports=[In("beckhoffmsg_in_1", "AnalogMsg"), In("beckhoffmsg_in_2", "AnalogMsg"),
                   Out("stdvect_out_1", D), Out("stdvect_out_2", D),
                   Out("rosmsg_out_1", "std_msgs/Float32MultiArray"),
                   Out("rosmsg_out_2", "std_msgs/Float32MultiArray")],
            absent=["beckhoffmsg_in_3", "stdvect_out_3", "rosmsg_out_3"]),
    Dynamic("digital-outs-default", "SOEM::DigitalOuts", {},
            ports=[EvIn("in1", "bool"), EvIn("in2", "bool")], absent=["in3"]),
    Dynamic("digital-outs-3", "SOEM::DigitalOuts", {"number_of_bits": 3},
            ports=[EvIn("in1", "bool"), EvIn("in2", "bool"), EvIn("in3", "bool")], absent=["in4"]),
    Dynamic("safety-additional", "SUPERVISORY::Safety",
            {"additional_safeties": ["calipher_ok", "temperature_ok"]},
            ports=[In("calipher_ok", "std_msgs/Bool"), In("temperature_ok", "std_msgs/Bool")]),
    Dynamic("supervisor-buttons-parts", "SUPERVISORY::Supervisor",
            {"ebuttonorder": ["Wireless", "Wired", "Reset", "Endswitch"]},
            ports=[In("ebuttonWireless", "std_msgs/Bool"), In("ebuttonWired", "std_msgs/Bool"),
                   In("ebuttonReset", "std_msgs/Bool"), In("ebuttonEndswitch", "std_msgs/Bool"),
                   In("base_error"), In("base_homingfinished"),
                   In("spindle_error"), In("spindle_homingfinished")],
            calls=[("CreateRobotObject", ("sergio", ["base", "spindle"])),
                   ("AddBodyPart", (1, "base", False, False, True)),
                   ("AddBodyPart", (2, "spindle", True, False, True))]),
    Dynamic("doubles-to-ros", "ROS::DoublesToROS", {"NumberOfDoublesInVector": 3},
            ports=[Out("out1", "std_msgs/Float64"), Out("out2", "std_msgs/Float64"),
                   Out("out3", "std_msgs/Float64")], absent=["out4", "out0"]),
    Dynamic("ros-diagnostics", "ROS::RosDiagnostics",
            {"statusname": "base", "NumberOfVectorPorts": 2, "NumberOfBoolPorts": 1},
            ports=[In("vec1"), In("vec2"), In("bool1")], properties=["vecname1", "vecname2", "boolname1"],
            absent=["vec3", "bool2", "vecname3", "boolname2"]),
    Dynamic("conversion-joint-states", "SERGIOCUSTOM::ConversionSpindleAngle",
            {"output_joint_states": True, "JointNames": ["ankle", "knee", "hip"]},
            ports=[Out("out_joints", "sensor_msgs/JointState")]),
    Dynamic("trace-crash-inputs", "Signal::TraceCrash", {"vector_sizes": [3.0, 3.0, 4.0]},
            ports=[EvIn("in1", D), In("in2", D, event=False), In("in3", D, event=False)],
            absent=["in4", "in0"]),
    # Signal::Tracing is not on the page; the brief names it: vector_sizes makes in1.. (in1 triggers)
    Dynamic("tracing-inputs", "Signal::Tracing", {"vector_sizes": [2.0, 3.0]},
            ports=[EvIn("in1", D), In("in2", D)], absent=["in3"]),
]


# -- helpers ----------------------------------------------------------------------------------
def canonical(type_name: str) -> str:
    """The registered name of a type (``EncoderMsg`` is ``soem_beckhoff_drivers/EncoderMsg``)."""
    return lookup_type(type_name).name


def make(type_name: str, name: str = "Comp") -> TaskContext:
    return component_type(type_name)(name)


def check_port(owner: Any, where: str, expected: P) -> list[str]:
    """What is wrong with ``expected`` on ``owner`` (a component or a service)."""
    port = owner.ports.get(expected.name)
    if port is None:
        return [f"{where}: no port {expected.name!r} (has {sorted(owner.ports)})"]
    problems = []
    if port.direction != expected.direction:
        problems.append(f"{where}.{expected.name}: direction {port.direction}, page: {expected.direction}")
    if expected.type is not None and port.type != canonical(expected.type):
        problems.append(f"{where}.{expected.name}: type {port.type}, page: {expected.type}")
    if expected.event is not None and bool(getattr(port, "event", False)) != expected.event:
        problems.append(f"{where}.{expected.name}: event {getattr(port, 'event', False)}, "
                        f"page: {expected.event}")
    return problems


def arity(op: Any) -> int:
    return len(op.params)


# -- the static interface ---------------------------------------------------------------------
def test_every_component_of_the_page_is_registered() -> None:
    missing = []
    for type_name in CONTRACT:
        try:
            component_type(type_name)
        except Exception as exc:  # the registry's "not found, did you mean"
            missing.append(f"{type_name}: {exc}")
    assert not missing, "\n".join(missing)


@pytest.mark.parametrize("type_name", sorted(CONTRACT))
def test_properties_exist_before_configure(type_name: str) -> None:
    spec = CONTRACT[type_name]
    comp = make(type_name)
    assert comp.state == State.PreOperational  # "Every component is created PreOperational"
    missing = [p for p in spec.properties if p not in comp.properties]
    assert not missing, f"{type_name}: missing properties {missing}; has {sorted(comp.properties)}"
    for alias, target in spec.aliases.items():
        assert comp.property(alias) is comp.property(target), f"{type_name}: {alias} is not {target}"
    for prop, value in spec.defaults.items():
        assert comp.property(prop).get() == value, f"{type_name}.{prop} default"
    for prop, kind in spec.types.items():
        assert comp.property(prop).type == kind, f"{type_name}.{prop} is {comp.property(prop).type}"
    for prop, unit in spec.units.items():
        assert comp.property(prop).decl.unit == unit, f"{type_name}.{prop} unit"


@pytest.mark.parametrize("type_name", sorted(t for t, s in CONTRACT.items() if s.ports))
def test_ports_exist_when_loaded(type_name: str) -> None:
    comp = make(type_name)
    problems = [p for port in CONTRACT[type_name].ports for p in check_port(comp, type_name, port)]
    assert not problems, "\n".join(problems)


@pytest.mark.parametrize("type_name", sorted(t for t, s in CONTRACT.items() if s.operations))
def test_operations(type_name: str) -> None:
    comp = make(type_name)
    problems = []
    for name, n in CONTRACT[type_name].operations.items():
        if name not in comp.operations:
            problems.append(f"{type_name}: no operation {name!r}")
        elif n is not None and arity(comp.operations[name]) != n:
            problems.append(f"{type_name}.{name}: {arity(comp.operations[name])} arguments, page: {n} "
                            f"({comp.operations[name].signature()})")
    assert not problems, "\n".join(problems)


def test_property_aliases_write_the_property() -> None:
    """Scripts sometimes write ``NJ``, ``NM``: they must set ``Nj``, ``Nm``."""
    safety = make("SUPERVISORY::Safety")
    safety.property("NJ").set(3)
    safety.property("NM").set(4)
    assert (safety.Nj, safety.Nm) == (3, 4)
    assert safety.property("Nj").get() == 3


# -- what configure makes -----------------------------------------------------------------------
@pytest.mark.parametrize("case", DYNAMIC, ids=[c.id for c in DYNAMIC])
def test_made_at_configure(case: Dynamic) -> None:
    comp = make(case.type)
    for prop, value in case.setup.items():
        comp.property(prop).set(value)
    assert comp.configure(), f"{case.type}: configure refused: {comp.last_error}"
    for op, args in case.calls:
        comp.operations[op](*args)
    static = CONTRACT.get(case.type, Spec([])).ports
    problems = [p for port in [*static, *case.ports] for p in check_port(comp, case.id, port)]
    problems += [f"{case.id}: no property {p!r} (has {sorted(comp.properties)})"
                 for p in case.properties if p not in comp.properties]
    problems += [f"{case.id}: {n!r} exists, but the page's count says it should not"
                 for n in case.absent if n in comp.ports or n in comp.properties]
    assert not problems, "\n".join(problems)


def test_reconfigure_does_not_duplicate_or_keep_stale_ports() -> None:
    add = make("MATH::Addition")
    add.numberofinputs = 4
    assert add.configure()
    assert add.cleanup()
    add.numberofinputs = 2
    assert add.configure()
    assert {"in1_ev", "in2", "out"} <= set(add.ports) and not {"in3", "in4"} & set(add.ports)


def test_controller_refuses_unknown_controllers() -> None:
    """``controllers``: "anything else fails configure"."""
    c = make("FILTERS::Controller", "BaseController")
    c.refinport_sizes = [1]
    c.gains = np.array([1.0])
    c.zero_freq_WeakIntegrator = np.array([10.0])
    c.controllers = ["WeakIntegrator", "Lowpass"]
    assert not c.configure()
    assert c.state == State.PreOperational
    assert "BaseController" in c.last_error and "controllers" in c.last_error
    assert "Lowpass" in c.last_error


def test_controller_start_needs_enable() -> None:
    """``enable (bool, mandatory)``; "start fails when a mandatory input is not connected"."""
    c = make("FILTERS::Controller")
    c.refinport_sizes = [1]
    c.gains = np.array([1.0])
    assert c.configure(), c.last_error
    assert not c.start()
    assert "enable" in c.last_error



def _controller(refports: int = 1, ffwports: int = 0) -> dict[str, Any]:
    return {"vector_size": refports, "refinport_sizes": [1] * refports, "gains": [1.0] * refports,
            "number_of_refports": refports, "number_of_ffwports": ffwports}


LIMITS = [  # (type, properties at the largest accepted count, the same at the first refused)
    ("MATH::Addition", {"numberofinputs": 10}, {"numberofinputs": 11}),
    ("SOEM::DigitalOuts", {"number_of_bits": 8}, {"number_of_bits": 9}),
    ("FILTERS::Controller", _controller(refports=3), _controller(refports=4)),
    ("FILTERS::Controller", _controller(ffwports=3), _controller(ffwports=4)),
]


@pytest.mark.parametrize("type_name, ok, bad", LIMITS,
                         ids=["Addition.numberofinputs", "DigitalOuts.number_of_bits",
                              "Controller.number_of_refports", "Controller.number_of_ffwports"])
def test_count_limits_of_the_page(type_name: str, ok: dict[str, Any], bad: dict[str, Any]) -> None:
    """``numberofinputs`` (<= 10), ``number_of_bits`` (<= 8), ``number_of_refports`` (1..3),
    ``number_of_ffwports`` (0..3)."""
    changed = next(k for k in bad if bad[k] != ok[k] and k.startswith(("number", "numberof")))
    for props, accepted in ((ok, True), (bad, False)):
        comp = make(type_name, "Limited")
        for k, v in props.items():
            comp.property(k).set(v)
        assert comp.configure() is accepted, f"{type_name} {props}: {comp.last_error}"
        if not accepted:
            assert "Limited" in comp.last_error and changed in comp.last_error, comp.last_error


def test_read_encoders_takes_at_most_ten_encoders() -> None:
    """``enc2SI`` (size = number of encoders, <= 10)."""
    enc = make("SOEM::ReadEncoders", "Encoders")
    enc.enc2SI = np.ones(10)
    assert enc.configure(), enc.last_error
    assert "enc10_in" in enc.ports
    enc = make("SOEM::ReadEncoders", "Encoders")
    enc.enc2SI = np.ones(11)
    assert not enc.configure()
    assert "Encoders" in enc.last_error and "enc2SI" in enc.last_error


def test_gain_start_fails_unless_gain_has_vectorsize_entries() -> None:
    from deployer.testing import Harness
    h = Harness(component_type("MATH::Gain"), {"vectorsize": 3, "gain": [1.0, 2.0]}, name="Conversion")
    assert h.configured and not h.started
    assert "Conversion" in h.comp.last_error and "gain" in h.comp.last_error

# -- the SOEM master ------------------------------------------------------------------------------
TUEES030 = [Out("encoder1", "EncoderMsg"), Out("encoder2", "EncoderMsg"), Out("encoder3", "EncoderMsg"),
            Out("digitalIns", "DigitalMsg"), Out("currents"), Out("caliphers", "AnalogMsg"),
            Out("forceSensors", "AnalogMsg"), Out("positionSensors", "AnalogMsg"), Out("analogIns"),
            Out("timeStamp"),
            In("digitalOuts", "DigitalMsg"), In("pwmDutyMotors", "AnalogMsg"),
            In("analogOuts", "AnalogMsg"), In("enablePort", "bool")]
SLAVES: dict[str, list[P]] = {
    "Slave_1001": TUEES030, "Slave_1002": TUEES030, "Slave_1003": TUEES030,
    "Slave_1004": [In("bits", "DigitalMsg")],
    "Slave_1005": [],  # the Dynamixel bridge: the page names no ports ("may be a stand-in")
}


@pytest.fixture(scope="module")
def soem() -> TaskContext:
    comp = make("soem_master::SoemMasterComponent", "Soem")
    comp.property("ifname").set("enp3s0")  # later SERGIO scripts; no master opens it here
    assert comp.configure(), comp.last_error
    return comp


def test_soem_master_services(soem: TaskContext) -> None:
    assert set(SLAVES) <= set(soem.services), sorted(soem.services)
    problems = [p for slave, ports in SLAVES.items() for port in ports
                for p in check_port(soem.services[slave], f"Soem.{slave}", port)]
    assert not problems, "\n".join(problems)


def test_soem_nested_ports_resolve_as_scripts_name_them(soem: TaskContext) -> None:
    from deployer.core.engine import Engine
    from deployer.deployment import Deployer
    d = Deployer("HARDWARE", Engine())
    d.engine_components["Soem"] = soem
    assert d.find_port("Soem.Slave_1001.encoder1") is soem.services["Slave_1001"].ports["encoder1"]
    assert d.find_port("Soem.Slave_1004.bits").full_name == "Soem.Slave_1004.bits"



def test_tuees030_sample_sizes() -> None:
    """``digitalIns`` (DigitalMsg, 4); ``caliphers`` (AnalogMsg, 2 values)."""
    from deployer.testing import Harness
    h = Harness(component_type("soem_master::SoemMasterComponent"), name="Soem", period=0.001)
    assert h.configured and h.started, h.comp.last_error
    for slave in ("Slave_1001", "Slave_1002", "Slave_1003"):
        h.feed(f"{slave}.enablePort", True)
    h.step(3)
    for slave in ("Slave_1001", "Slave_1002", "Slave_1003"):
        assert len(h.output(f"{slave}.digitalIns").values) == 4, slave
        assert len(h.output(f"{slave}.caliphers").values) == 2, slave


def test_simulated_bus_is_announced_once(caplog: pytest.LogCaptureFixture) -> None:
    """"the simulated bus stands in and the deployer says so once"."""
    soem = make("soem_master::SoemMasterComponent", "Soem")
    with caplog.at_level("WARNING", logger="deployer"):
        assert soem.configure() and soem.cleanup() and soem.configure()
    said = [r for r in caplog.records if "simulated bus" in r.getMessage()]
    assert len(said) == 1, [r.getMessage() for r in said]


#: Connections between components that the real scripts make (sergio-notes, the base and
#: torso scripts), by the page's port names: connect() checks that the types agree.
WIRING = [
    ("Soem.Slave_1003.encoder1", "Encoders.enc1_in"),
    ("Soem.Slave_1003.caliphers", "Calipers.in_calipher"),
    ("Calipers.out_reset", "Encoders.in_init"),
    ("Calipers.out_reset", "Reference.initial_pos"),
    ("Calipers.out_safe", "Safety.initialised"),
    ("Encoders.out", "Controller.pos_in"),
    ("Encoders.out", "Spindles.in"),
    ("Reference.posout", "Controller.ref_in1"),
    ("Reference.posout", "FeedForward.ref_in"),
    ("Reference.velout", "FeedForward.vel_in"),
    ("FeedForward.ffw_out", "Controller.ffw_in1"),
    ("Controller.jointErrors", "Safety.jointErrors"),
    ("Controller.out", "Safety.controlEffort"),
    ("Controller.out", "Motor.in1"),
    ("Motor.out1", "Soem.Slave_1003.pwmDutyMotors"),
    ("Safety.enable", "Controller.enable"),
    ("Safety.enable", "Soem.Slave_1003.enablePort"),
    ("Safety.enable", "Brakes.in1"),
    ("Brakes.digital_out", "Soem.Slave_1004.bits"),
    ("Safety.error", "Supervisor.torso_error"),
    ("Soem.Slave_1001.timeStamp", "Supervisor.serialRunning"),
    ("Soem.Slave_1001.forceSensors", "AnalogIns.beckhoffmsg_in_1"),
    ("AnalogIns.stdvect_out_1", "Lines.in1"),
    ("Lines.outmsg1", "Supervisor.ebuttonWireless"),
    ("Spindles.out_joints", "Joints.in"),
    ("Twist.out", "BaseController.ref_in1"),
]


def test_the_real_wiring_connects() -> None:
    from deployer.core.engine import Engine
    from deployer.deployment import Deployer
    d = Deployer("HARDWARE", Engine())
    setups: dict[str, tuple[str, dict[str, Any]]] = {
        "Soem": ("soem_master::SoemMasterComponent", {}),
        "Encoders": ("SOEM::ReadEncoders", {"enc2SI": [1e-6, 1e-6]}),
        "Calipers": ("SERGIOCUSTOM::InitCalipherToSpindle", {}),
        "Spindles": ("SERGIOCUSTOM::ConversionSpindleAngle",
                     {"spindle_to_angle": True, "output_joint_states": True}),
        "Joints": ("ROS::JointStateToDoubles", {"vector_size": 3}),
        "Reference": ("SOURCES::ReferenceGenerator", {"vector_size": 2, "inport_sizes": [2]}),
        "FeedForward": ("SERGIOCUSTOM::TorsoFeedForward", {}),
        "Controller": ("FILTERS::Controller", {"vector_size": 2, "refinport_sizes": [2],
                                               "number_of_ffwports": 1, "gains": [1.0, 1.0]}),
        "Motor": ("SOEM::AnalogOutsGeneric", {"input_sizes": [2], "output_sizes": [2],
                                              "output_positions": [1, 1]}),
        "Safety": ("SUPERVISORY::Safety", {"NJ": 2, "NM": 2, "maxJointErrors": [1.0, 1.0],
                                           "motorSaturations": [1.0, 1.0],
                                           "additional_safeties": ["initialised"]}),
        "Brakes": ("SOEM::DigitalOuts", {}),
        "Supervisor": ("SUPERVISORY::Supervisor", {"ebuttonorder": ["Wireless"]}),
        "AnalogIns": ("SOEM::AnalogInsGeneric", {"inport_dimensions": [3], "outport_dimensions": [1],
                                                 "from_which_inport": [1], "from_which_entry": [3]}),
        "Lines": ("MATH::SmallerLarger", {"input_sizes": [1], "bound_values": [2.0], "smaller": [1],
                                          "direct_to_ROS": True}),
        "Twist": ("ROS::ReadTwistMsg", {}),
        "BaseController": ("FILTERS::Controller", {"vector_size": 3, "refinport_sizes": [3],
                                                   "gains": [1.0] * 3}),
    }
    for name, (type_name, props) in setups.items():
        d.load_component(name, type_name)
        comp = d.get_component(name)
        for k, v in props.items():
            comp.property(k).set(v)
        assert comp.configure(), f"{name}: {comp.last_error}"
    d.get_component("Supervisor").operations["AddBodyPart"](1, "torso", False, False, True)
    failures = []
    for a, b in WIRING:
        try:
            d.connect_ports(a, b)
        except Exception as exc:
            failures.append(f"{a} -> {b}: {exc}")
    assert not failures, "\n".join(failures)


MESSAGES = {  # "Message types on ports": the fields scripts and components rely on
    "EncoderMsg": ["value"], "AnalogMsg": ["values"], "DigitalMsg": ["values"],
    "std_msgs/Bool": ["data"], "std_msgs/Float64": ["data"], "std_msgs/Float32": ["data"],
    "std_msgs/Float32MultiArray": ["data"], "std_msgs/UInt8MultiArray": ["data"],
    "geometry_msgs/Twist": ["linear", "angular"],
    "sensor_msgs/JointState": ["name", "position", "velocity", "effort"],
    "nav_msgs/Odometry": [], "diagnostic_msgs/DiagnosticArray": [],
}


@pytest.mark.parametrize("type_name", sorted(MESSAGES))
def test_message_types(type_name: str) -> None:
    sample = lookup_type(type_name).default()
    missing = [f for f in MESSAGES[type_name] if not hasattr(sample, f)]
    assert not missing, f"{type_name}: no field {missing}"
    if type_name == "geometry_msgs/Twist":
        assert all(hasattr(getattr(sample, part), axis) for part in ("linear", "angular") for axis in "xyz")


def test_connecting_different_types_is_an_error_at_connect() -> None:
    from deployer.core import ConnectionError_, connect
    safety, supervisor = make("SUPERVISORY::Safety", "Safety"), make("SUPERVISORY::Supervisor", "Sup")
    with pytest.raises(ConnectionError_, match="types differ"):
        connect(safety.ports["enable"], supervisor.ports["serialRunning"])  # bool vs EncoderMsg

# -- a script in the style of the real ones -------------------------------------------------------
SOEM_OPS = """\
# soem.ops: the bus, as SERGIO's launch files start it (deployer -s soem.ops -s ... --DeployerName HARDWARE)
import("rtt_ros")
ros.import("soem_master")
import("rtt_control_components");;
loadService("HARDWARE","os")
var double TS = 0.001 ;
var string BASE_SLAVE_1 = "Soem.Slave_1001"

loadComponent("Soem","soem_master::SoemMasterComponent")
Soem.ifname = "enp3s0"
setActivity("Soem", TS, HighestPriority, ORO_SCHED_RT)
Soem.configure
os.setenv("BASE_SLAVE_1", BASE_SLAVE_1)
os.setenv("SOEM_TS", TS)
"""

CHAIN_OPS = """\
# base.ops-like: a chain on the bus of the first script; os variables cross over
require("print")
var string BASE_SLAVE_1 = os.getenv("BASE_SLAVE_1")
var double BITS2WHEELTORQUE = 4.0
var double noise_level = 2.5
var int wheel = 2
var array NOISE_MIN = array (0.0, 0.0)
NOISE_MIN[wheel-1] = -noise_level
var array CONV = array (1.0/BITS2WHEELTORQUE, 1.0/BITS2WHEELTORQUE)
var double TWOPI = 2.0*3.141592
var ints SIZES = ints(2, 2)
var strings PARTS = strings ("base")
var bool HOMEABLE = false

loadComponent("Encoders","SOEM::ReadEncoders")
setActivity("Encoders", 0.0, HighestPriority, ORO_SCHED_RT)
Encoders.encoderbits = 65536
Encoders.enc2SI = array (1.0e-9, 1.0e-9)
Encoders.configure;;
connect("Encoders.enc1_in", BASE_SLAVE_1 + ".encoder1", ConnPolicy())
connect("Soem.Slave_1001.encoder2", "Encoders.enc2_in", ConnPolicy())

loadComponent("Noise","SOURCES::ConstantSignal")
setActivity("Noise", 0.5*0.001, LowestPriority, ORO_SCHED_OTHER)
Noise.vector_size = 2
Noise.value = array (NOISE_MIN)
Noise.configure()

HARDWARE.loadComponent("Sum","MATH::Addition")
setActivity("Sum", 0.0, HighestPriority, ORO_SCHED_RT)
Sum.vectorsize = 2
Sum.numberofinputs = 2
Sum.configure
connect("Sum.in1_ev", "Encoders.out", ConnPolicy())
connect("Sum.in2", "Noise.out", ConnPolicy())
Sum.in2.disconnect()
connect("Noise.out", "Sum.in2", ConnPolicy())

loadComponent("Conversion","MATH::Gain")
setActivity("Conversion", 0.0, HighestPriority, ORO_SCHED_RT)
Conversion.vectorsize = 2
Conversion.gain = CONV
Conversion.configure
connect("Sum.out", "Conversion.in", ConnPolicy())
stream("Conversion.out", ros.topic("/conversion"))

loadComponent("Safety","SUPERVISORY::Safety")
setActivity("Safety", 0.0, HighestPriority, ORO_SCHED_RT)
Safety.NJ = 0
Safety.NM = 2
Safety.motorSaturations = array (2000.0, 2000.0)
Safety.maxConSatTime = 1.0
Safety.configure
connect("Conversion.out", "Safety.controlEffort", ConnPolicy())
connect("Soem.Slave_1001.enablePort", "Safety.enable", ConnPolicy())

loadComponent("Supervisor","SUPERVISORY::Supervisor")
setActivity("Supervisor", 0.01, LowestPriority, ORO_SCHED_OTHER)
Supervisor.configure
addPeer("Supervisor", "Soem")
Supervisor.CreateRobotObject("sergio", PARTS)
Supervisor.AddBodyPart(1, "base", HOMEABLE, false, true)
connect("Safety.error", "Supervisor.base_error", ConnPolicy())
Supervisor.AddAllwaysOnPeer("Soem")
Supervisor.AddAllwaysOnPeer("Encoders")
Supervisor.AddAllwaysOnPeer("Noise")
Supervisor.AddEnabledPeer("Sum", "base")
Supervisor.AddEnabledPeer("Conversion", "base")
Supervisor.AddEnabledPeer("Safety", "base")
Supervisor.start
Supervisor.StartBodyPart("base")

waitForInterrupt()
print.ln("slave=", os.getenv("BASE_SLAVE_1"), " ts=", os.getenv("SOEM_TS"))
print.ln("sum=", Sum.out.last())
print.ln("conversion=", Conversion.out.last())
print.ln("enable=", Safety.enable.last(), " base=", Supervisor.GetBodyPartState("base"))
"""


def test_real_style_scripts_deploy_a_chain(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from deployer.cli import main
    (tmp_path / "soem.ops").write_text(SOEM_OPS)
    (tmp_path / "chain.ops").write_text(CHAIN_OPS)
    status = main(["-s", str(tmp_path / "soem.ops"), "-s", str(tmp_path / "chain.ops"),
                   "--DeployerName", "HARDWARE", "--duration", "0.05", "--quiet"])
    out, err = capsys.readouterr()
    assert status == 0, err
    lines = {line.split("=", 1)[0]: line for line in out.splitlines() if "=" in line}
    assert lines["slave"].startswith("slave=Soem.Slave_1001 ts=0.001"), out
    sums = _numbers(lines["sum"])
    assert sums == pytest.approx([0.0, -2.5], abs=1e-3), out  # NOISE_MIN[wheel-1] = -noise_level
    assert _numbers(lines["conversion"]) == pytest.approx([0.0, -2.5 / 4.0], abs=1e-3), out
    assert lines["enable"] == "enable=true base=Operational", out


def _numbers(line: str) -> list[float]:
    import re
    return [float(x) for x in re.findall(r"-?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?", line.split("=", 1)[1])]


def test_os_variables_are_strings_shared_across_scripts(tmp_path: Path,
                                                        capsys: pytest.CaptureFixture[str]) -> None:
    """``os.setenv``/``os.getenv``: string values, shared across scripts run by one deployer."""
    from deployer.cli import main
    (tmp_path / "a.ops").write_text('loadService("HARDWARE","os")\nos.setenv("N", 3)\n'
                                    'os.setenv("NAME", "base" + "_" + "x")\n')
    (tmp_path / "b.ops").write_text('require("print")\nprint.ln(os.getenv("NAME"), "|", os.getenv("N") + "1", "|",'
                                    ' os.getenv("UNSET_CONTRACT_VAR"), "|")\n')
    status = main([str(tmp_path / "a.ops"), str(tmp_path / "b.ops"),
                   "--DeployerName", "HARDWARE", "--quiet"])
    out, err = capsys.readouterr()
    assert status == 0, err
    assert "base_x|31||" in out, out
