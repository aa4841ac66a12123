from .animate import animate_plan
from .attack import AttackReport, Violation, attack_cor_sketch, attack_fence, attack_herding, attack_push_aside
from .fence import FencePushRun, FenceSpec, simulate_fence_push
from .integrate import FenceRun, PointRun, simulate_fence, simulate_point
from .plan_data import PlanSpec, read_plan_data
from .quasistatic import Mode, Motion, cor_of_twist, solve_motion
from .replay import VerifyReport, replay_trial, replay_world, verify_plan
from .sampling import region, sample_supports
from .shape import PartShape, part_shape, rotational_symmetry
