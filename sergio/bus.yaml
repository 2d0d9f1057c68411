# SERGIO's EtherCAT bus, as the simulated SOEM master (soem_master::SoemMasterComponent,
# blocks/sim) builds it. Schema: docs/components/soem_master.md.
# Every number gives its unit and its source: "interfaces" = /work/shared/reference/
# tue-interfaces.md ("SOEM"), "thesis" = Peters' MSc thesis (section or table), or
# "chosen: plausible, because ...".

process_data:
  # [cycles] the inputs received in cycle k were latched by the boards when the frame of
  # cycle k-1 passed them. Chosen: plausible for SOEM's receive-then-send cycle; the
  # thesis (2.3) blames the EtherCAT round trip for phase loss but gives no number.
  delay_sensors: 1
  # [cycles] commands read in cycle k are sent at the end of that cycle and act at once.
  # Chosen: plausible, same reason.
  delay_commands: 0
  # [1/cycle] chance that a burst of lost frames starts. Chosen: plausible; the thesis
  # (3.6.3, 4.2) reports bursts "at random moments" without a rate; 1e-5 at 1 kHz is one
  # burst per ~100 s, so most experiments are clean but long runs see some.
  frame_loss_probability: 1.0e-5
  # [cycles] burst length, uniform in [min, max]. Thesis 3.6.3: four consecutive missed
  # packets at 9 s.
  frame_loss_burst: [1, 4]
  # [s] no frame for longer than this and the boards switch their outputs off (drives 0,
  # enables and digital outputs false: brakes engage) until a frame arrives. Chosen:
  # the EtherCAT slave controller's process-data watchdog at its reset value (ET1100:
  # 1000 x 100 us); neither the thesis nor the interfaces say the boards change it.
  # 0 turns it off (the boards keep their last commands however long the loss).
  watchdog: 0.1

emergency:
  # An emergency line pressed cuts the amplifier power and the brakes engage. Chosen:
  # plausible, the usual wiring of a robot's emergency stop.
  cuts_power: true
  released_volts: 3.0   # [V] interfaces: "a released emergency button reads above 2 V"; chosen 3.0
  pressed_volts: 0.0    # [V] chosen: the line is pulled to ground

fault_magnitudes:       # used when injectFault gets no magnitude
  encoder_jump: 1000    # [counts] chosen: half a motor revolution, clearly visible
  amplifier_offset: 100 # [bits] chosen: 0.24 V -> 2.4 A -> 0.07 Nm, about the nominal torque
  calliper_wrong: 0.02  # [m] chosen: 2 cm, well beyond the torso's 1.5 mm error limit

plants:
  base:
    class: "sergio.models.base:MecanumBase"
    params: "params/base.yaml"          # relative to this file
    fallback:                           # blocks.sim.plants.InertiaPlant, if the class is missing
      n_motors: 4
      # [kg m^2] at the motor shaft: 20 kg per wheel (chosen: plausible, an 80 kg robot) at
      # r = 0.0761 m (interfaces: 0.075*1.0147) through 9/169 (thesis table A.1), plus a
      # rotor of ~1.3e-5 (chosen: plausible for a 150 W DC motor).
      inertia: 3.4e-4
      viscous: 3.4e-4      # [Nm s/rad] chosen: plausible, 1 s mechanical time constant
      coulomb: 0.01        # [Nm] chosen: plausible, 10 % of the 0.101 Nm nominal torque (thesis A.1)
      lifted_ratio: 0.05   # [-] chosen: a lifted wheel keeps only its own drive train
      targets: {wheel1: 0, wheel2: 1, wheel3: 2, wheel4: 3}
  torso:
    class: "sergio.models.torso:Torso"
    params: "params/torso.yaml"
    fallback:
      n_motors: 2          # legs, trunk
      # [kg m^2] from the identified acceleration gain K_a = 0.15 Nm per m/s^2 of lead
      # screw (thesis 3.4.3-3.4.4) times the screw travel per motor radian,
      # 0.002 m / (2 pi r_gear): r_gear 5/2 legs, 13/3 trunk (thesis table B.1).
      inertia: [1.9e-5, 1.1e-5]
      viscous: 0.0                 # [Nm s/rad] thesis 3.4: viscous friction negligible
      coulomb: [0.0075, 0.0291]    # [Nm] thesis 3.4.3-3.4.4: K_coul,1 and K_coul,2
      load_torque: [0.03, 0.02]    # [Nm] gravity at the motor; chosen: plausible, below 0.101 Nm nominal
      targets: {legs: 0, trunk: 1}
      sensors:
        calipers:                  # [m] gas-spring lengths as the callipers show them
          motors: [0, 1]
          # [m/rad] chosen: the screw travel per motor radian (see inertia), the spring
          # following the screw one to one in this linear stand-in
          gain: [1.273e-4, 7.35e-5]
          # [m] chosen: mid-range after InitCalipherToSpindle's offsets (-0.22986, -0.22312)
          offset: [0.63, 0.623]

targets:   # fault targets and wiring points; motor and calliper are 0-based plant indices
  wheel1: {plant: base, motor: 0}   # interfaces: Slave_1001 drives wheels 1 and 2
  wheel2: {plant: base, motor: 1}
  wheel3: {plant: base, motor: 2}   # interfaces: Slave_1002 drives wheels 3 and 4
  wheel4: {plant: base, motor: 3}
  legs:   {plant: torso, motor: 0, calliper: 0}   # plant order: [legs, trunk] (q = [q0, q2])
  trunk:  {plant: torso, motor: 1, calliper: 1}   # calliper: index in the plant's calipers sensor

defaults:
  TUeES030:
    analog_out:
      full_scale_volts: 5.0     # [V] interfaces / thesis table A.1: +-5 V
      full_scale_bits: 2046     # [bits] interfaces: +-5 V at +-2046 bits (0.0024 V/bit)
      clamp_bits: 2000          # [bits] interfaces: analogOuts clamped to +-2000
    pwm:
      full_scale_volts: 5.0     # [V] interfaces: PWM bits = -1023/5 per volt
      full_scale_bits: -1023    # [bits] (negative: the torso drive is inverted)
      clamp_bits: 1000          # [bits] interfaces: pwmDutyMotors clamped to +-1000
    amplifier:
      gain: 10.0                # [A/V] thesis table A.1 / interfaces
      limit: 50.0               # [A] thesis table A.1
    motor:
      torque_constant: 0.0292   # [Nm/A] thesis table A.1 / interfaces
    encoder:
      counts_per_rev: 2000      # [counts per motor revolution] thesis table A.1
      bits: 16                  # [bits] thesis table A.1: 16-bit counter, wraps
    calliper:
      sensor: calipers          # plant sensor the callipers read
      resolution: 1.0e-5        # [m/bit] interfaces: 1 bit = 0.01 mm
      bits: 16                  # [bits] interfaces: wraps at 0.65536 m
    adc:
      full_scale: 3.3           # [V] interfaces: volts = raw/4095*3.3
      bits: 12                  # [bits] interfaces
      noise: 0.0008             # [V rms] chosen: plausible, one LSB of a 12-bit 3.3 V ADC
    current_noise: 0.05         # [A rms] chosen: plausible current-sense noise

slaves:
  Slave_1001:                   # interfaces: base wheels 1 and 2
    device: TUeES030
    drives:
      # offset_bits [bits]: the amplifier reference offset. Interfaces: the real scripts
      # compensate (-18, -14, -8, -8) bits on wheels 1..4, so the amplifiers add the opposite.
      - {output: analogOuts, channel: 0, target: wheel1, offset_bits: 18}
      - {output: analogOuts, channel: 1, target: wheel2, offset_bits: 14}
    encoders: [wheel1, wheel2, null]       # encoder1..3
    force_sensors:                         # interfaces: battery, thermistor, emergency line
      # [V] 24.5 V battery (chosen: plausible, a 24 V pack charged) through a 1:10
      # divider (chosen: plausible, keeps up to 33 V inside the 3.3 V ADC) -> 2.45 V
      - {kind: battery, volts: 24.5, divider: 0.1}
      # wheel 1's motor winding temperature, read by the base script with the polynomial
      # (128.1, -36.73, 1.465) (interfaces). ambient [degC] chosen 22: the ADC saturates
      # at 3.3 V = 22.85 degC, so at rest it reads "about 3.3 V, 23 C" (interfaces).
      # winding_resistance [ohm], thermal_resistance [K/W], time_constant [s]: chosen:
      # plausible for a 24 V, 0.03 Nm/A, 150 W DC motor; continuous nominal current
      # (3.5 A) then passes the script's 30 degC trip after about two minutes.
      - {kind: thermistor, target: wheel1, ambient: 22.0, winding_resistance: 0.3,
         thermal_resistance: 6.6, time_constant: 300.0}
      - {kind: emergency, line: ebutton1}
  Slave_1002:                   # interfaces: base wheels 3 and 4
    device: TUeES030
    drives:
      - {output: analogOuts, channel: 0, target: wheel3, offset_bits: 8}
      - {output: analogOuts, channel: 1, target: wheel4, offset_bits: 8}
    encoders: [wheel3, wheel4, null]
    force_sensors:                         # interfaces: three more emergency lines
      - {kind: emergency, line: ebutton2}
      - {kind: emergency, line: ebutton3}
      - {kind: emergency, line: ebutton4}
  Slave_1003:                   # interfaces: torso motors (legs, trunk) and callipers
    device: TUeES030
    drives:
      # offset_bits: chosen 0, no torso compensation is given in the scripts
      - {output: pwmDutyMotors, channel: 0, target: legs, offset_bits: 0}
      - {output: pwmDutyMotors, channel: 1, target: trunk, offset_bits: 0}
    encoders: [legs, trunk, null]
    caliphers: [trunk, legs]    # interfaces: the two callipers are wired swapped
  Slave_1004:                   # interfaces: Beckhoff 8-bit digital outputs, torso brakes
    device: EL2008
    bits: 8
    # bit -> target; true powers (releases) that brake: the brakes hold when unpowered
    # (thesis 3.7: brakes hold the torso when the loop is off). Which bit is which:
    # chosen, bit 0 legs, bit 1 trunk.
    brakes: {0: legs, 1: trunk}
  Slave_1005:                   # interfaces: Dynamixel bridge (a stand-in here)
    device: DynamixelBridge
    servos: [head_pan, head_tilt, laser_tilt]   # chosen: SERGIO's head and laser servos
    max_speed: 1.0              # [rad/s] chosen: plausible servo speed
    initial: [0.0, 0.0, 0.0]    # [rad]
