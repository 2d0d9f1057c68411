"""The SOURCES family: constants, steps, sines, noise, reference profiles, trajectories."""
from . import (constant_bool, constant_signal, gaussian_random_number, reference_generator,
               sine_wave, step_signal, trajectory_player, uniform_random_number)
from .seeding import global_seed, rng_for, run_seed_of, set_global_seed
from .trajectory_player import lookup_trajectory, register_trajectory, trajectory_names

__all__ = ["constant_bool", "constant_signal", "gaussian_random_number", "reference_generator",
           "sine_wave", "step_signal", "trajectory_player", "uniform_random_number",
           "global_seed", "rng_for", "run_seed_of", "set_global_seed", "lookup_trajectory",
           "register_trajectory", "trajectory_names"]
