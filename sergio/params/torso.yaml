# SERGIO torso (legs and trunk lead screws): every physical parameter of sergio.models.torso:Torso.
# Each entry: value, unit, source. "thesis" = T.M.C. Peters, MSc thesis TU/e (section);
# "tue-interfaces" = /work/shared/reference/tue-interfaces.md (the real robot's settings).
# Vectors are [legs, trunk]. Geometry constants C1..C14: sergio/models/torso_geometry.py.
# Derivations: docs/sergio-models.md, section "Torso".

model:
  value: identified
  choices: [identified, design]
  unit: "-"
  source: "identified = thesis 3.4.3-3.4.5 (gravity P1..P3 and friction fitted on the robot); design = thesis 3.4.1 design estimate (masses at the link middles, no friction)"

geometry:
  gravity:
    value: 9.81
    unit: "m/s^2"
    source: "thesis table B.1"
  l1:
    value: 0.39
    unit: m
    source: "thesis table B.1: lower leg"
  l2:
    value: 0.4115
    unit: m
    source: "thesis table B.1: upper leg"
  l3:
    value: 0.47
    unit: m
    source: "thesis table B.1: trunk (hip to shoulder)"

drive:
  lead:
    value: 0.002
    unit: "m/rev"
    source: "thesis table B.1: lead of the lead screws"
  gear_ratio:
    value: [2.5, 4.333333333333333]
    unit: "motor rev / screw rev"
    source: "thesis table B.1: 5/2 legs, 13/3 trunk (0.101 Nm then gives the thesis's +-793 N and +-1375 N, 3.5.1)"
  inertia_gain:
    value: [0.15, 0.15]
    unit: "Nm per m/s^2 (motor torque per lead-screw acceleration)"
    source: "thesis 3.4.3/3.4.4: K_a,1 = K_a,2 = 0.15 (drive train dominates; average link inertia included); used by both models"
  motor_torque_max:
    value: 1.2
    unit: "Nm (motor shaft)"
    source: "thesis 2.1 / table A.1: same motors as the base, maximum 1.2 Nm (0.101 Nm nominal)"

identified:
  P1:
    value: 6.5754
    unit: "kg m"
    source: "thesis eq. 3.47 (legs fit)"
  P2:
    value: 4.3237
    unit: "kg m"
    source: "thesis eq. 3.47 (legs fit)"
  P3:
    value: 2.47
    unit: "kg m"
    source: "thesis 3.4.3 (trunk fit; 10.5 kg at mid-link)"
  trunk_com_offset:
    value: 0.034907
    unit: rad
    source: "thesis 3.4.3: trunk centre of mass 2 deg off the hip-shoulder line (fig. B.4); sign not given, chosen +: the trunk balances 2 deg before it is upright"
  coulomb:
    value: [0.0075, 0.0291]
    unit: "Nm (motor shaft)"
    source: "thesis eq. 3.47 K_coul,1 = 0.0075 and 3.4.3 K_coul,2 = 0.0291"
  direction:
    value: [0.0, 0.0096]
    unit: "Nm (motor shaft)"
    source: "thesis eq. 3.39: K_dir,2 = 0.0096 (friction K_coul sign(v) + K_dir while moving); not identified for the legs (3.4.4)"
  proportional:
    value: [0.2881, 0.0]
    unit: "- (per unit of gravity load torque)"
    source: "thesis eq. 3.44-3.47: K_prop = 0.2881, friction K_prop |g1| sign(q0'), legs only"

design:
  m1:
    value: 3.5
    unit: kg
    source: "thesis 3.4.1: design estimate, lower leg"
  m2:
    value: 5.0
    unit: kg
    source: "thesis 3.4.1: design estimate, upper leg"
  m3:
    value: 10.0
    unit: kg
    source: "thesis 3.4.1: design estimate, trunk"
  com_fraction:
    value: [0.5, 0.5, 0.5]
    unit: "- (of each link length, from its lower joint)"
    source: "thesis 3.4.1: centres of mass at the link middles"

arms:
  mass:
    value: 0.0
    unit: kg
    source: "thesis 3.4.1: m4 = 20 kg with both arms (point mass at the shoulder), 0 for now"

gas_springs:
  count:
    value: [0.0, 0.0]
    unit: "-"
    source: "thesis 3.3.2/3.5: N_gs = 0 at present (unloaded springs), 2 per joint when fitted"
  load:
    value: [575.0, 350.0]
    unit: "N per spring (extended)"
    source: "thesis 3.5.4 / table 3.2: final advice legs 575 N, trunk 350 N (with the advised 8.75:1 / 12:1 gearboxes; set drive.gear_ratio too)"
  progression:
    value: [60.0, 60.0]
    unit: "N per spring, extra when fully compressed"
    source: "thesis 3.5.2: the design springs supply an additional 60 N when compressed; linear over the stroke between the end stops"

brakes:
  holding_torque:
    value: [0.5, 0.5]
    unit: "Nm (motor shaft)"
    source: "chosen: a motor brake of this size class holds ~0.4-0.5 Nm, 4x the largest gravity load (0.12 Nm)"
  initially_engaged:
    value: true
    unit: "-"
    source: "chosen: fail-safe brakes hold while unpowered (thesis 3.7: brakes hold the torso when the loop is off)"

endstops:
  min:
    value: [0.251, 0.357]
    unit: m
    source: "tue-interfaces, SERGIO's real settings: endstops (0.251, 0.357, 0.397, 0.459)"
  max:
    value: [0.397, 0.459]
    unit: m
    source: "tue-interfaces, SERGIO's real settings: endstops (0.251, 0.357, 0.397, 0.459)"
  stiffness:
    value: [59218.0, 59218.0]
    unit: "Nm per m (motor torque per m of penetration)"
    source: "chosen: a 100 Hz stop with K_a (0.15 (2 pi 100)^2): 20 um deep at the peak motor torque"
  damping:
    value: [94.0, 94.0]
    unit: "Nm s per m"
    source: "chosen: relative damping 0.5 of that stop"

callipers:
  offset:
    value: [-0.22312, -0.22986]
    unit: m
    source: "tue-interfaces: calliper offsets (-0.22986, -0.22312) in the board's channel order [trunk, leg] (the callipers are wired swapped; see docs/components/sergiocustom.md), here [leg, trunk]: gas-spring length = reading + offset (InitCalipherToSpindle)"

initial:
  spindle_lengths:
    value: [0.26, 0.40]
    unit: m
    source: "chosen: nearly kneeled (the software limits are 0.259..0.394 and 0.360..0.456), trunk near the centre line"

integration:
  max_substep:
    value: 5.0e-4
    unit: s
    source: "chosen: resolves the 100 Hz end stops (omega h = 0.31); friction is implicit"
