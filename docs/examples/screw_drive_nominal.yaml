# Nominal model of a screw drive seen from its motor: inertia only, no friction.
# Units: motor torque [N m] per motor acceleration [rad/s^2], i.e. kg m^2.
# 1e-6 kg m^2 is a plausible rotor-plus-screw inertia for a small Maxon motor
# (rotor inertias of 13-22 mm motors are 0.1-10 g cm^2); the steady-state runs
# hardly accelerate, so its exact value does not matter there.
inertia: 1.0e-6
