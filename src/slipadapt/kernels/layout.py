"""Index layout of the flat arrays shared by the kernels and their wrappers.

The kernels receive :meth:`slipadapt.params.SLIPParams.as_array` and write
their results into preallocated float64 arrays; these constants name the
slots, so that no kernel carries a literal index.
"""

from ..model.environment import GROUND_FIELDS
from ..model.interpretation import INTERPRETATION_FIELDS
from ..model.params import PARAM_FIELDS

# Slots of the parameter array (SLIPParams.as_array order).
P_MASS = PARAM_FIELDS.index("mass")
P_REST_LENGTH = PARAM_FIELDS.index("rest_length")
P_GRAVITY = PARAM_FIELDS.index("gravity")
P_DT = PARAM_FIELDS.index("dt")
P_DURATION = PARAM_FIELDS.index("duration")
P_X0 = PARAM_FIELDS.index("x0")
P_Y0 = PARAM_FIELDS.index("y0")
P_VX0 = PARAM_FIELDS.index("vx0")
P_VY0 = PARAM_FIELDS.index("vy0")

# Slots of an episode's output record.
O_DISTANCE = 0  # horizontal position x of the body at the end, m
O_DURATION = 1  # time at the end, s
O_STEPS = 2  # integration steps taken
O_STANCE_PHASES = 3  # number of touchdowns
O_X = 4  # final state: x, y, vx, vy (m, m/s)
O_Y = 5
O_VX = 6
O_VY = 7
O_STANCE = 8  # 1.0 if the episode ended in stance, else 0.0
O_FOOT_X = 9  # foot position of the last stance phase, m (NaN if none)
O_PATH = 10  # horizontal path length, sum of |Δx| over the steps, m (Euler only)
N_OUT = 11

# Columns of a trajectory array.
T_TIME, T_X, T_Y, T_VX, T_VY, T_PHASE = range(6)
N_TRAJ = 6

# Slots of a rule-set array (RuleSet.as_array order).
R_DIRECTION = 0  # +1.0 Increase, -1.0 Decrease (R1)
R_INCREASE_FIXED = 1  # 1.0 Fixed, 0.0 Unfixed (R2)
R_DECREASE_FIXED = 2  # 1.0 Fixed, 0.0 Unfixed (R3)
R_R4 = 3
R_R5 = 4
N_RULE = 5

# Slots of the interpretation array (Interpretation.as_array order).
I_FIRST_DELTA = INTERPRETATION_FIELDS.index("first_delta")
I_ZERO_DELTA = INTERPRETATION_FIELDS.index("zero_delta")
I_EQ1_DENOMINATOR = INTERPRETATION_FIELDS.index("eq1_denominator")
I_AMOUNT_PAIRING = INTERPRETATION_FIELDS.index("amount_pairing")
I_ANGLE_UNIT = INTERPRETATION_FIELDS.index("angle_unit")
I_SUCCESS = INTERPRETATION_FIELDS.index("success")
I_DISTANCE = INTERPRETATION_FIELDS.index("distance")
I_UNFIXED_SCALING = INTERPRETATION_FIELDS.index("unfixed_scaling")
I_JOINT_UPDATE = INTERPRETATION_FIELDS.index("joint_update")
I_STIFFNESS_FACTOR = INTERPRETATION_FIELDS.index("stiffness_factor")
I_MAX_EPISODES = INTERPRETATION_FIELDS.index("max_episodes")
I_ALPHA_MIN = INTERPRETATION_FIELDS.index("alpha_min")
I_ALPHA_MAX = INTERPRETATION_FIELDS.index("alpha_max")
# After the interpretation's own slots: the learner's sensing noise (kernels/sensing.py).
I_SENSE_SIGMA = len(INTERPRETATION_FIELDS)  # σ of the noise on the D the learner sees, m (0: none)
I_SENSE_SEED = I_SENSE_SIGMA + 1  # seed of its draws, a whole number below 2**53
I_HOLD_STABLE = I_SENSE_SEED + 1  # 1.0: no learning step after a stable episode (the parameters are kept)
N_INTERP = I_HOLD_STABLE + 1

# Slots of a lifetime's output record.
L_EPISODES = 0  # episodes run
L_ALPHA = 1  # attack angle at the end, deg (the out-of-range value if unsuitable)
L_STIFFNESS = 2  # stiffness at the end, N/m (likewise)
L_DISTANCE = 3  # D of the last episode, m
N_LIFE = 4

# Columns of a lifetime's per-episode log.
E_ALPHA = 0  # attack angle of the episode, deg
E_STIFFNESS = 1  # stiffness of the episode, N/m
E_DISTANCE = 2  # D_i, m
E_DELTA = 3  # ΔD_i = D_i - D_{i-1}, m (NaN where the interpretation has none)
E_STABLE = 4  # 1.0 if the episode was stable
N_LOG = 5

# Slots of a ground row (Ground.row order): the profile, then its segment heights from G_CELL0 on.
G_KIND = GROUND_FIELDS.index("kind")  # a GroundKind code
G_X = GROUND_FIELDS.index("x")  # X of a step or of the stairs, m
G_LENGTH = GROUND_FIELDS.index("length")  # L of the stairs or of the rough segments, m
G_HEIGHT = GROUND_FIELDS.index("height")  # H of a step or of each stair, m
G_CELLS = GROUND_FIELDS.index("cells")  # number of rough segments
G_TOP = GROUND_FIELDS.index("top")  # the highest the ground gets, m (inf for climbing stairs)
G_CELL0 = len(GROUND_FIELDS)

# Slots of a stride's record (kernels/stride.py): one apex to the next.
S_APEX_Y = 0  # apex height of the next apex, m
S_APEX_VX = 1  # forward speed there, m/s
S_TIME = 2  # duration of the stride, s
S_ADVANCE = 3  # forward distance of the stride, m
S_SLOPE = 4  # d(next apex height)/d(apex height) along the given dvx/dy (exact only; NaN for Euler)
S_STEPS = 5  # accepted stance integration steps (exact) or Euler steps
N_STRIDE = 6
