"""Index layout of the flat arrays shared by the kernels and their wrappers.

The kernels receive :meth:`slipadapt.params.SLIPParams.as_array` and write
their results into preallocated float64 arrays; these constants name the
slots, so that no kernel carries a literal index.
"""

from ..params import PARAM_FIELDS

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
N_OUT = 10

# Columns of a trajectory array.
T_TIME, T_X, T_Y, T_VX, T_VY, T_PHASE = range(6)
N_TRAJ = 6
