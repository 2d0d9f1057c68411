# SERGIO base (mecanum platform): every physical parameter of sergio.models.base:MecanumBase.
# Each entry: value, unit, source. "thesis" = T.M.C. Peters, MSc thesis TU/e (section);
# "tue-interfaces" = /work/shared/reference/tue-interfaces.md (the real robot's settings).
# Derivations of the chosen values: docs/sergio-models.md, section "Base".

config:
  value: floor
  choices: [floor, air]
  unit: "-"
  source: "thesis 2.3.2: 'air' = platform on blocks, wheels turn freely (identification); 'floor' = driving"

kinematics:
  wheel_radius:
    value: 0.0761025
    unit: m
    source: "tue-interfaces, SERGIO's real settings: 0.075*1.0147"
  centre_factor:
    value: 0.540
    unit: m
    source: "tue-interfaces: wheel-to-centre factor l = l_x + l_y (thesis eq. 2.2); l/r_w = 7.096 agrees with the clue of thesis 2.3.3 (0.14 rad/s base rotation = 1.0 rad/s wheel speed: 7.1)"
  half_wheelbase:
    value: 0.28667
    unit: m
    source: "chosen: l_x (centre to front axle) so that the per-wheel roller friction reproduces K_c,phi = 28 Nm of thesis 2.5: 28 = 20 l + 60 l_x (docs); then l_y = l - l_x = 0.253 m, a 0.57 m x 0.51 m wheel base, plausible for SERGIO"

drive:
  gear_ratio:
    value: 18.777777777777779
    unit: "motor rad / wheel rad"
    source: "thesis table A.1: gearbox motor -> wheel 9/169 (169/9 = (13/3)^2, two planetary stages)"
  motor_inertia:
    value: 8.0e-6
    unit: "kg m^2 (motor shaft)"
    source: "chosen: rotor of a Maxon motor of this class (0.0292 Nm/A, 0.101 Nm nominal; ~7e-6) plus the gearbox's input stage (~1e-6); 352.6 x 8e-6 = 2.82e-3 kg m^2 at the wheel"
  wheel_inertia:
    value: 5.3331e-3
    unit: "kg m^2 (wheel axle)"
    source: "chosen: (11/8)^2 x the reflected motor inertia, so the drive train's anti-resonance in the air is at 8 Hz (thesis 2.3.2) and the mass line on the floor changes near 11 Hz (thesis 2.3.3); plausible for a 152 mm, ~2 kg mecanum wheel (0.5 m r^2 = 5.8e-3)"
  stiffness:
    value: 13.4748
    unit: "Nm/rad (wheel side)"
    source: "chosen: k = J_w (2 pi 8 Hz)^2, the compliance at 8 Hz of thesis 2.3.2 (play in gearbox/shaft; air resonance then at 13.6 Hz, floor mass-line change at sqrt(k/(n^2 J_m)) = 11 Hz)"
  damping:
    value: 0.25
    unit: "Nm s/rad (wheel side)"
    source: "chosen: with it the thesis's Table 2.1 controller gets on this plant PM 44 deg / max|S| 4.6 dB in x and 38 deg / 3.7 dB in phi (thesis: 40 deg / 4.8, 33 deg / 4.8) and the platform's bounce on the drive trains (~2 Hz) settles; the air mode is then well damped (zero at 8 Hz: 0.47, pole at 13.6 Hz: 0.79)"
  motor_coulomb:
    value: 0.005
    unit: "Nm (motor shaft)"
    source: "chosen: motor brushes + gearbox no-load friction (~0.17 A x 0.0292 Nm/A); at the wheel 0.094 Nm, a quarter of the forward friction K_c,x = 20 N of thesis 2.5, present in the air too"
  motor_viscous:
    value: 2.0e-6
    unit: "Nm s/rad (motor shaft)"
    source: "chosen: small (thesis 2.5: viscous friction not visible); 0.03 Nm at the wheel at 1 m/s"
  motor_torque_max:
    value: 1.2
    unit: "Nm (motor shaft)"
    source: "thesis 2.1 / table A.1: maximum motor torque 1.2 Nm"

platform:
  mass:
    value: 64.37
    unit: kg
    source: "chosen (thesis gives none): K_a,x = 70 kg of thesis 2.5 is the mass equivalent seen by the wheels, = M + 4 (J_w + n^2 J_m) / r_w^2 = M + 5.63 kg"
  inertia:
    value: 5.358
    unit: "kg m^2"
    source: "chosen (thesis gives none): K_a,phi = 7 kg m^2 of thesis 2.5 = I + 4 (J_w + n^2 J_m) l^2 / r_w^2 = I + 1.64 kg m^2; plausible for 64 kg over ~0.7 m x 0.7 m"

floor:
  contact_stiffness:
    value: 245.0
    unit: "Nm/rad (wheel side, along the rolling direction)"
    source: "chosen: tyre, roller and suspension compliance along the drive direction (42 kN/m at the contact) so that the wheel, decoupled from its motor above 11 Hz, resonates near 35 Hz on the floor (thesis 2.3.3)"
  contact_damping:
    value: 1.5
    unit: "Nm s/rad (wheel side)"
    source: "chosen: relative damping ~0.6 of that 35 Hz mode (thesis 2.3.3: off-diagonal terms weak through damping of floor, plastic rollers and suspension)"
  traction_coefficient:
    value: 0.6
    unit: "-"
    source: "chosen: rubber-like tyre on a floor; the wheel slips beyond mu M g / 4 (93 N a wheel)"
  gravity:
    value: 9.81
    unit: "m/s^2"
    source: "thesis table B.1"
  rolling_coulomb:
    value: 0.2866
    unit: "Nm (wheel axle)"
    source: "chosen: with motor_coulomb (0.094 Nm at the wheel) the wheel-direction friction is 0.3805 Nm a wheel = K_c,x r_w / 4, K_c,x = 20 N (thesis 2.5)"
  roller_coulomb:
    value: 15.0
    unit: "N per wheel, against the hub's sideways velocity"
    source: "chosen: K_c,y - K_c,x = 80 - 20 = 60 N of thesis 2.5 over four wheels; rollers turn only in sideways and rotational motion"
  roller_viscous:
    value: 2.0
    unit: "N s/m per wheel"
    source: "chosen: small roller damping (thesis 2.3.3: damping of floor and plastic rollers; 2.5: viscous friction hardly visible): 8 N at 1 m/s sideways against 80 N Coulomb"

initial:
  pose:
    value: [0.0, 0.0, 0.0]
    unit: "m, m, rad (world)"
    source: "chosen: start at the origin"

variation:
  wheel_radius_std:
    value: 0.0
    unit: "- (relative)"
    source: "chosen: off; e.g. 0.005 draws each wheel radius once from the plant's rng"
  misalignment_std:
    value: 0.0
    unit: rad
    source: "chosen: off; e.g. 0.005 yaws each wheel once (thesis 2.6.2: sideways driving arcs, probably wheel misalignment)"

integration:
  max_substep:
    value: 1.0e-3
    unit: s
    source: "chosen: the smooth part is integrated exactly, so one substep per 1 kHz bus cycle suffices (friction impulses are O(h); a 0.1 ms substep changes velocities by < 0.1 %, tests)"
  roller_velocity_eps:
    value: 1.0e-3
    unit: "m/s"
    source: "chosen: the roller Coulomb friction is linear below this sideways hub speed (a regularisation; integrated implicitly)"
