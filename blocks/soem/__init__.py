"""SOEM interfacing: the components between the EtherCAT slaves' messages and the control
loop's vectors of doubles (encoders, analog outputs and inputs, digital outputs)."""
from . import analog_ins_generic, analog_outs_generic, digital_outs, read_encoders

__all__ = ["analog_ins_generic", "analog_outs_generic", "digital_outs", "read_encoders"]
