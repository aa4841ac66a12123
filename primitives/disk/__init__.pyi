from .herding import (
    SpiralHerd,
    approach_exponent,
    critical_beta,
    critical_distance,
    critical_radius,
    eq32,
    herding_radii,
    limiting_radius,
    revolutions_to,
    spiral_gap,
)
from .push_aside import PushAside, PushAsideBound, encounter_range, kind_I_onset, neglected_effects, push_aside_bounds
from .rates import BETA_MIN, RatesAt, RateTable, eq23, rate_table, sketch_rates
