"""The paper's ablations and its proprioceptive baseline (Table II), each "Ours" less what the paper removes.

"Ours" is ``go2_traverse`` (teacher) and ``go2_traverse_student`` (student). Every class below changes only the
settings of the part the paper takes away, plus its ``experiment_name`` (so its runs get a log folder of their own);
``tests/test_variants.py`` checks that nothing else differs. docs/guides/ablations.md lists them with their train
commands.
"""

from __future__ import annotations

import os

from legged_traverse.envs.base_config import LeggedRobotCfg, LeggedRobotCfgPPO
from legged_traverse.paths import POLICIES_DIR
from legged_traverse.tasks.traverse.go2_traverse_config import Go2TraverseCfg, Go2TraverseCfgPPO
from legged_traverse.tasks.traverse.go2_traverse_student_config import Go2TraverseStudentCfgPPO


# --------------------------------------------------------------------------- w/o R.V
class Go2TraverseWoRvCfg(Go2TraverseCfg):
    """Variant "Ours w/o R.V": legged_gym's linear-velocity tracking reward instead of the heading-constrained one.

    Paper §III "Compared Method".

    ``goal_velocity`` (eq. 4-5) is off and ``tracking_lin_vel`` (exp(-|v_xy - v_cmd,xy|² / σ) in the base frame) takes
    its weight, so the robot is paid for its own forward speed whatever its heading. The heading command itself, the
    yaw-rate term and every other term stay as in "Ours".
    """

    class rewards(Go2TraverseCfg.rewards):
        class goal_velocity(Go2TraverseCfg.rewards.goal_velocity):
            weight = 0.0

        class tracking_lin_vel(LeggedRobotCfg.rewards.tracking_lin_vel):
            weight = Go2TraverseCfg.rewards.goal_velocity.weight


class Go2TraverseWoRvCfgPPO(Go2TraverseCfgPPO):
    """The teacher's training, unchanged, on the ``w/o R.V`` reward."""

    class runner(Go2TraverseCfgPPO.runner):
        experiment_name = "go2_traverse_wo_rv"


# --------------------------------------------------------------------------- w/o Col
class Go2TraverseWoColCfgPPO(Go2TraverseCfgPPO):
    """Variant "Ours w/o Col": trained without the collision estimator.

    The teacher's actor has no collision estimator (``actor.collision_estimate = False``): its policy MLP reads
    (o_t, p_t, e_t, v̂_t), without ĉ_t, and PPOAux has no BCE loss (``collision_coef = 0``). The env is unchanged
    (the collision labels are still computed; nothing learns from them). This is the teacher stage only: the student
    (``StudentModel``) takes the teacher's collision estimator and feeds ĉ_t to its GRU, so a "w/o Col" student would
    need a student without ĉ_t as well, which does not exist yet.
    """

    class runner(Go2TraverseCfgPPO.runner):
        experiment_name = "go2_traverse_wo_col"

    class algorithm(Go2TraverseCfgPPO.algorithm):
        aux_cfg = {**Go2TraverseCfgPPO.algorithm.aux_cfg, "collision_coef": 0.0}

    class actor(Go2TraverseCfgPPO.actor):
        collision_estimate = False


# --------------------------------------------------------------------------- w/o H.O
class Go2TraverseWoHoCfgPPO(Go2TraverseCfgPPO):
    """Variant "Ours w/o H.O": the collision estimator trained without history observation (paper §III's list).

    The estimator reads one step of proprioception instead of ten (``actor.collision_steps = 1``); the paper's
    discussion of this row is the value of history for estimating collisions from proprioception. Everything else,
    the privileged estimator's five steps included, is "Ours".
    """

    class runner(Go2TraverseCfgPPO.runner):
        experiment_name = "go2_traverse_wo_ho"

    class actor(Go2TraverseCfgPPO.actor):
        collision_steps = 1


class Go2TraverseStudentWoHoCfgPPO(Go2TraverseStudentCfgPPO):
    """The "w/o H.O" student, distilled from a ``go2_traverse_wo_ho`` teacher (its one-step collision estimator).

    The experiment name ends in ``_student`` so that train.py finds the teacher's runs under ``go2_traverse_wo_ho``.
    """

    class runner(Go2TraverseStudentCfgPPO.runner):
        experiment_name = "go2_traverse_wo_ho_student"

    class student(Go2TraverseStudentCfgPPO.student):
        collision_steps = Go2TraverseWoHoCfgPPO.actor.collision_steps

    class teacher(Go2TraverseWoHoCfgPPO.actor):
        """The w/o H.O teacher's actor, exactly (its checkpoint loads only into the same network)."""


# --------------------------------------------------------------------------- w/o imagination (not a Table II row)
class Go2TraverseStudentWoImaginationCfgPPO(Go2TraverseStudentCfgPPO):
    """The student without the hybrid imagination model: an extra ablation of the paper's Fig. 6 component.

    ``student.imagination = False``: no GRU and no p̂_t; the student's policy MLP reads (o_t, ĉ_t, ê_t, v̂_t) from the
    teacher's frozen estimators, is not recurrent, and starts fresh (its input is not the teacher's); the
    imagination loss is off (``latent_coef = 0``). It is distilled from the same teacher as "Ours".

    ``teacher_run`` names the shipped teacher's folder: train.py looks for a teacher of a student task under the
    student's experiment name less ``_student``, which this experiment name does not end in. ``--teacher_run`` takes a
    run folder's path or a ``.pt`` file.
    """

    class runner(Go2TraverseStudentCfgPPO.runner):
        experiment_name = "go2_traverse_student_wo_imagination"
        teacher_run = os.path.join(POLICIES_DIR, "go2_traverse_teacher")

    class algorithm(Go2TraverseStudentCfgPPO.algorithm):
        latent_coef = 0.0

    class student(Go2TraverseStudentCfgPPO.student):
        imagination = False


# --------------------------------------------------------------------------- baseline
class Go2TraverseBaselineCfgPPO(Go2TraverseCfgPPO):
    """Table II's "Baseline": "training directly with only proprioception" (§III).

    Read as: one PPO stage (no teacher, no distillation) whose actor is a plain MLP [512, 256, 128] on the
    proprioceptive observation o_t alone, with none of the paper's additions: no collision-domain encoder (p_t), no
    collision estimator (ĉ_t), no privileged encoder or its estimator (e_t), no velocity estimator (v̂_t), and so no
    auxiliary losses (every ``aux_cfg`` coefficient 0: PPOAux is then exactly rsl-rl's PPO). The paper does not say
    what its critic saw; the critic is kept as in "Ours" (asymmetric, privileged), since it is not part of the
    deployed policy. The env, the rewards and PPO's settings are those of "Ours".
    """

    class runner(Go2TraverseCfgPPO.runner):
        experiment_name = "go2_traverse_baseline"
        obs_groups = {**Go2TraverseCfgPPO.runner.obs_groups, "actor": ["policy"]}

    class algorithm(Go2TraverseCfgPPO.algorithm):
        aux_cfg = {
            **Go2TraverseCfgPPO.algorithm.aux_cfg,
            "collision_coef": 0.0,
            "velocity_coef": 0.0,
            "roa_estimator_coef": 0.0,
            "roa_regularizer": 0.0,
        }

    class actor(LeggedRobotCfgPPO.actor):
        """rsl-rl's MLPModel with the teacher's policy-MLP size.

        Not a subclass of the teacher's actor group, whose estimator settings an MLPModel does not take.
        """

        hidden_dims = Go2TraverseCfgPPO.actor.hidden_dims
