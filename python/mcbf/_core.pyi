"""
mcbf C++ core: models, integration, linearisation, geometry, QP, barriers, MPC, controller
"""
from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import typing
__all__: list[str] = ['BackupSettings', 'BackupSpec', 'BackupVerdict', 'BarrierPointSpec', 'Body', 'BodyGains', 'CampaignRange', 'Controller', 'ControllerMsttr', 'ControllerSsttr', 'ControllerStatus', 'CoveringKind', 'CoveringSpec', 'Footprint', 'GainForm', 'GainWarning', 'Gains', 'InitialSpec', 'IntegrateStatus', 'LinearizeStatus', 'LtvMpc', 'LtvMpcMsttr20', 'LtvMpcMsttr5', 'LtvMpcSsttr20', 'LtvMpcSsttr5', 'MinClearance', 'ModelKind', 'MpcResult', 'MpcSpec', 'MpcStatus', 'MpcWeights', 'Msttr', 'MsttrDiscreteLtv', 'MsttrLimits', 'MsttrParams', 'Obstacle', 'PathSegment', 'PathSegmentSpec', 'PointBarrier', 'Pose2', 'QpResult', 'QpSolver', 'QpStatus', 'Reference', 'ReferenceMsttr', 'ReferenceSpec', 'ReferenceSsttr', 'SafetyFilter', 'SafetyFilterConfig', 'SafetyFilterMsttr', 'SafetyFilterSsttr', 'SafetyResultMsttr', 'SafetyResultSsttr', 'SafetyScheme', 'SafetySpec', 'SafetyStatus', 'Scenario', 'ScenarioError', 'SimulationSpec', 'Ssttr', 'SsttrDiscreteLtv', 'SsttrLimits', 'SsttrParams', 'StateLimit', 'backup_outcome_names', 'benchmark_qp', 'body_corners', 'clearance', 'controller_status_names', 'covering_disc_count', 'default_safety_config', 'default_tractor_footprint', 'default_trailer_footprint', 'ecbf_config', 'filter_points', 'find_scenario', 'footprint_corners', 'footprint_covering', 'integrate', 'judge_trajectory', 'lcm_obstacle_shapes', 'lcm_obstacles', 'lcm_wire_problem', 'linearize', 'load_scenario', 'min_clearance', 'paper_safety_config', 'parse_scenario', 'point_barrier_derivatives', 'rk4_step', 'scenario_dirs', 'scenario_to_toml', 'shipped_scenarios', 'signed_distance', 'simulate', 'solve_qp', 'state_limit_derivatives', 'stop_distance', 'stop_jerk', 'substep_count', 'toml_dumps', 'toml_loads', 'uncovered_point']
class Body:
    """
    A body of the tractor-trailer.
    
    Members:
    
      TRACTOR
    
      TRAILER
    """
    TRACTOR: typing.ClassVar[Body]
    TRAILER: typing.ClassVar[Body]
    __members__: typing.ClassVar[dict[str, Body]]
    @typing.overload
    def __eq__(self, other: Body) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: Body) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class Pose2:
    """
    Planar pose: position [m] and heading [rad].
    """
    def __getstate__(self) -> tuple[float, float, float]:
        ...
    def __init__(self, x: typing.SupportsFloat | typing.SupportsIndex = 0.0, y: typing.SupportsFloat | typing.SupportsIndex = 0.0, heading: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: tuple) -> None:
        ...
    def to_array(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        [x, y, heading]
        """
    @property
    def heading(self) -> float:
        ...
    @heading.setter
    def heading(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def x(self) -> float:
        ...
    @x.setter
    def x(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def y(self) -> float:
        ...
    @y.setter
    def y(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class Footprint:
    """
    A body's rectangle about its reference point, aligned with its axis [m].
    """
    def __getstate__(self) -> tuple[float, float, float]:
        ...
    def __init__(self, ahead: typing.SupportsFloat | typing.SupportsIndex = 3.5, behind: typing.SupportsFloat | typing.SupportsIndex = 1.0, width: typing.SupportsFloat | typing.SupportsIndex = 2.0) -> None:
        """
        Raises ValueError naming the field when the rectangle is degenerate.
        """
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: tuple) -> None:
        ...
    @property
    def ahead(self) -> float:
        ...
    @ahead.setter
    def ahead(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def behind(self) -> float:
        ...
    @behind.setter
    def behind(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def width(self) -> float:
        ...
    @width.setter
    def width(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class MsttrLimits:
    """
    Magnitude limits of the MSTTR (paper Table 1); all > 0.
    """
    def __getstate__(self) -> tuple[float, float, float, float, float, float, float, float]:
        ...
    def __init__(self, v_max: typing.SupportsFloat | typing.SupportsIndex = 20.0, a_max: typing.SupportsFloat | typing.SupportsIndex = 1.0, psi_max: typing.SupportsFloat | typing.SupportsIndex = 0.784, delta1_max: typing.SupportsFloat | typing.SupportsIndex = 0.784, delta2_max: typing.SupportsFloat | typing.SupportsIndex = 0.784, jerk_max: typing.SupportsFloat | typing.SupportsIndex = 2.5, omega1_max: typing.SupportsFloat | typing.SupportsIndex = 1.5, omega2_max: typing.SupportsFloat | typing.SupportsIndex = 0.5) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: tuple) -> None:
        ...
    @property
    def a_max(self) -> float:
        ...
    @a_max.setter
    def a_max(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def delta1_max(self) -> float:
        ...
    @delta1_max.setter
    def delta1_max(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def delta2_max(self) -> float:
        ...
    @delta2_max.setter
    def delta2_max(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def jerk_max(self) -> float:
        ...
    @jerk_max.setter
    def jerk_max(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def omega1_max(self) -> float:
        ...
    @omega1_max.setter
    def omega1_max(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def omega2_max(self) -> float:
        ...
    @omega2_max.setter
    def omega2_max(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def psi_max(self) -> float:
        ...
    @psi_max.setter
    def psi_max(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def v_max(self) -> float:
        ...
    @v_max.setter
    def v_max(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class SsttrLimits:
    """
    Magnitude limits of the SSTTR; all > 0.
    """
    def __getstate__(self) -> tuple[float, float, float, float, float]:
        ...
    def __init__(self, v_max: typing.SupportsFloat | typing.SupportsIndex = 20.0, a_max: typing.SupportsFloat | typing.SupportsIndex = 1.0, psi_max: typing.SupportsFloat | typing.SupportsIndex = 0.784, delta1_max: typing.SupportsFloat | typing.SupportsIndex = 0.784, omega1_max: typing.SupportsFloat | typing.SupportsIndex = 1.5) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: tuple) -> None:
        ...
    @property
    def a_max(self) -> float:
        ...
    @a_max.setter
    def a_max(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def delta1_max(self) -> float:
        ...
    @delta1_max.setter
    def delta1_max(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def omega1_max(self) -> float:
        ...
    @omega1_max.setter
    def omega1_max(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def psi_max(self) -> float:
        ...
    @psi_max.setter
    def psi_max(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def v_max(self) -> float:
        ...
    @v_max.setter
    def v_max(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class MsttrParams:
    """
    Geometry [m] and limits of an MSTTR; defaults are the paper's.
    """
    limits: MsttrLimits
    tractor: Footprint
    trailer: Footprint
    def __getstate__(self) -> tuple[float, float, MsttrLimits, Footprint, Footprint]:
        ...
    def __init__(self, l1: typing.SupportsFloat | typing.SupportsIndex = 2.5, l2: typing.SupportsFloat | typing.SupportsIndex = 5.5, limits: MsttrLimits = ..., tractor: Footprint = ..., trailer: Footprint = ...) -> None:
        """
        Raises ValueError naming the key when a value is invalid.
        """
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: tuple) -> None:
        ...
    def validate(self) -> None:
        """
        Raises ValueError naming the first invalid key.
        """
    @property
    def l1(self) -> float:
        ...
    @l1.setter
    def l1(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def l2(self) -> float:
        ...
    @l2.setter
    def l2(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class SsttrParams:
    """
    Geometry [m] and limits of an SSTTR; defaults are the paper's.
    """
    limits: SsttrLimits
    tractor: Footprint
    trailer: Footprint
    def __getstate__(self) -> tuple[float, float, SsttrLimits, Footprint, Footprint]:
        ...
    def __init__(self, l1: typing.SupportsFloat | typing.SupportsIndex = 2.5, l2: typing.SupportsFloat | typing.SupportsIndex = 5.5, limits: SsttrLimits = ..., tractor: Footprint = ..., trailer: Footprint = ...) -> None:
        """
        Raises ValueError naming the key when a value is invalid.
        """
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: tuple) -> None:
        ...
    def validate(self) -> None:
        """
        Raises ValueError naming the first invalid key.
        """
    @property
    def l1(self) -> float:
        ...
    @l1.setter
    def l1(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def l2(self) -> float:
        ...
    @l2.setter
    def l2(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class Msttr:
    """
    Multi-steering tractor-trailer, paper eq. (23)-(24): x = [x1, y1, v, a, theta, psi, delta1, delta2], u = [jerk, omega1, omega2]; the affine input is u itself.
    """
    A: typing.ClassVar[int] = 3
    DELTA1: typing.ClassVar[int] = 6
    DELTA2: typing.ClassVar[int] = 7
    JERK: typing.ClassVar[int] = 0
    OMEGA1: typing.ClassVar[int] = 1
    OMEGA2: typing.ClassVar[int] = 2
    PSI: typing.ClassVar[int] = 5
    THETA: typing.ClassVar[int] = 4
    V: typing.ClassVar[int] = 2
    X1: typing.ClassVar[int] = 0
    Y1: typing.ClassVar[int] = 1
    input_index: typing.ClassVar[dict] = {'jerk': 0, 'omega1': 1, 'omega2': 2}
    input_names: typing.ClassVar[tuple] = ('jerk', 'omega1', 'omega2')
    name: typing.ClassVar[str] = 'msttr'
    nu: typing.ClassVar[int] = 3
    nx: typing.ClassVar[int] = 8
    state_index: typing.ClassVar[dict] = {'x1': 0, 'y1': 1, 'v': 2, 'a': 3, 'theta': 4, 'psi': 5, 'delta1': 6, 'delta2': 7}
    state_names: typing.ClassVar[tuple] = ('x1', 'y1', 'v', 'a', 'theta', 'psi', 'delta1', 'delta2')
    def __getstate__(self) -> tuple[MsttrParams]:
        ...
    def __init__(self, params: MsttrParams = ...) -> None:
        """
        Raises ValueError naming the parameter when one is invalid.
        """
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: tuple) -> None:
        ...
    def affine_input(self, u: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        The affine input w = phi(u).
        """
    def affine_input_max(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        |w_i| <= affine_input_max()[i].
        """
    def body_point(self, x: typing.Any, body: Body, offset: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        """
        [x, y] of the point `offset` metres ahead of the body's reference point, shape (2,).
        """
    def drift(self, x: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[8, 1]"]:
        """
        f(x) of the input-affine form, shape (nx,).
        """
    def dynamics(self, x: typing.Any, u: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[8, 1]"]:
        """
        F(x, u) for the physical input u, shape (nx,).
        """
    def footprint(self, body: Body) -> Footprint:
        """
        A copy of the body's footprint rectangle.
        """
    def input_matrix(self, x: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[8, 3]"]:
        """
        G(x) of the input-affine form (for the affine input w), shape (nx, nu).
        """
    def input_max(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        |u_i| <= input_max()[i].
        """
    def jacobians(self, x: typing.Any, u: typing.Any) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[8, 8]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[8, 3]"]]:
        """
        (dF/dx, dF/du) at (x, u), shapes (nx, nx) and (nx, nu).
        """
    def physical_input(self, w: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        The physical input u = phi^-1(w).
        """
    def pose(self, x: typing.Any, body: Body) -> Pose2:
        """
        Pose2 of the body's reference point (midpoint of its rear axle).
        """
    def state_max(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[8, 1]"]:
        """
        |x_i| <= state_max()[i] (inf: unbounded).
        """
    @property
    def params(self) -> MsttrParams:
        """
        A copy of the parameters.
        """
class Ssttr:
    """
    Single-steering tractor-trailer (the MSTTR with delta2 = 0): x = [x1, y1, v, theta, psi], physical input u = [accel, delta1], affine input w = [accel, tan delta1].
    """
    ACCEL: typing.ClassVar[int] = 0
    DELTA1: typing.ClassVar[int] = 1
    PSI: typing.ClassVar[int] = 4
    TAN_DELTA1: typing.ClassVar[int] = 1
    THETA: typing.ClassVar[int] = 3
    V: typing.ClassVar[int] = 2
    X1: typing.ClassVar[int] = 0
    Y1: typing.ClassVar[int] = 1
    input_index: typing.ClassVar[dict] = {'accel': 0, 'delta1': 1}
    input_names: typing.ClassVar[tuple] = ('accel', 'delta1')
    name: typing.ClassVar[str] = 'ssttr'
    nu: typing.ClassVar[int] = 2
    nx: typing.ClassVar[int] = 5
    state_index: typing.ClassVar[dict] = {'x1': 0, 'y1': 1, 'v': 2, 'theta': 3, 'psi': 4}
    state_names: typing.ClassVar[tuple] = ('x1', 'y1', 'v', 'theta', 'psi')
    def __getstate__(self) -> tuple[SsttrParams]:
        ...
    def __init__(self, params: SsttrParams = ...) -> None:
        """
        Raises ValueError naming the parameter when one is invalid.
        """
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: tuple) -> None:
        ...
    def affine_input(self, u: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        """
        The affine input w = phi(u).
        """
    def affine_input_max(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        """
        |w_i| <= affine_input_max()[i].
        """
    def body_point(self, x: typing.Any, body: Body, offset: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        """
        [x, y] of the point `offset` metres ahead of the body's reference point, shape (2,).
        """
    def drift(self, x: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[5, 1]"]:
        """
        f(x) of the input-affine form, shape (nx,).
        """
    def dynamics(self, x: typing.Any, u: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[5, 1]"]:
        """
        F(x, u) for the physical input u, shape (nx,).
        """
    def footprint(self, body: Body) -> Footprint:
        """
        A copy of the body's footprint rectangle.
        """
    def input_matrix(self, x: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[5, 2]"]:
        """
        G(x) of the input-affine form (for the affine input w), shape (nx, nu).
        """
    def input_max(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        """
        |u_i| <= input_max()[i].
        """
    def jacobians(self, x: typing.Any, u: typing.Any) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[5, 5]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[5, 2]"]]:
        """
        (dF/dx, dF/du) at (x, u), shapes (nx, nx) and (nx, nu).
        """
    def physical_input(self, w: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        """
        The physical input u = phi^-1(w).
        """
    def pose(self, x: typing.Any, body: Body) -> Pose2:
        """
        Pose2 of the body's reference point (midpoint of its rear axle).
        """
    def state_max(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[5, 1]"]:
        """
        |x_i| <= state_max()[i] (inf: unbounded).
        """
    @property
    def params(self) -> SsttrParams:
        """
        A copy of the parameters.
        """
class Obstacle:
    """
    An obstacle: a disc, box, segment (a wall) or convex polygon, i.e. a convex core of 1 to 8 vertices (counter-clockwise, in its own frame) grown by `radius`, posed at (x, y, heading) when observed and moving at (vx, vy) [m/s], turning at yaw_rate [rad/s]. Obstacle(x, y, radius, vx, vy) is a disc; Obstacle.box, .segment and .polygon make the others.
    """
    @staticmethod
    def box(x: typing.SupportsFloat | typing.SupportsIndex, y: typing.SupportsFloat | typing.SupportsIndex, heading: typing.SupportsFloat | typing.SupportsIndex, length: typing.SupportsFloat | typing.SupportsIndex, width: typing.SupportsFloat | typing.SupportsIndex, vx: typing.SupportsFloat | typing.SupportsIndex = 0.0, vy: typing.SupportsFloat | typing.SupportsIndex = 0.0, yaw_rate: typing.SupportsFloat | typing.SupportsIndex = 0.0, radius: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> Obstacle:
        """
        A box of length × width [m] centred on (x, y), its length along heading [rad]; radius rounds it.
        """
    @staticmethod
    def polygon(vertices: typing.Any, radius: typing.SupportsFloat | typing.SupportsIndex = 0.0, vx: typing.SupportsFloat | typing.SupportsIndex = 0.0, vy: typing.SupportsFloat | typing.SupportsIndex = 0.0, yaw_rate: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> Obstacle:
        """
        A convex polygon of its world vertices [[x, y], ...], counter-clockwise, posed at their mean.
        """
    @staticmethod
    def segment(x0: typing.SupportsFloat | typing.SupportsIndex, y0: typing.SupportsFloat | typing.SupportsIndex, x1: typing.SupportsFloat | typing.SupportsIndex, y1: typing.SupportsFloat | typing.SupportsIndex, thickness: typing.SupportsFloat | typing.SupportsIndex = 0.0, vx: typing.SupportsFloat | typing.SupportsIndex = 0.0, vy: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> Obstacle:
        """
        A wall from (x0, y0) to (x1, y1), thickness [m] thick (0: a line).
        """
    def __getstate__(self) -> tuple[float, float, float, float, float, int, float, float, list]:
        ...
    def __init__(self, x: typing.SupportsFloat | typing.SupportsIndex = 0.0, y: typing.SupportsFloat | typing.SupportsIndex = 0.0, radius: typing.SupportsFloat | typing.SupportsIndex = 1.0, vx: typing.SupportsFloat | typing.SupportsIndex = 0.0, vy: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        """
        A disc. Raises ValueError naming the field when one is not finite or radius <= 0.
        """
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: tuple) -> None:
        ...
    def advanced(self, dt: typing.SupportsFloat | typing.SupportsIndex) -> Obstacle:
        """
        The obstacle moved on by its velocity (and turned by its yaw rate) for dt seconds.
        """
    def bounding_radius(self) -> float:
        """
        radius of the smallest disc about (x, y) holding it [m]
        """
    def distance(self, point: typing.Any, dt: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> float:
        """
        Signed distance [m] from the point [x, y] to the obstacle dt seconds after it was observed (< 0: inside).
        """
    def is_valid(self) -> bool:
        ...
    def validate(self, where: str = 'obstacle') -> None:
        """
        Raises ValueError naming `where` and the field when it is not valid.
        """
    def world_vertices(self, dt: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 2]"]:
        """
        the core's vertices in the world dt seconds after it was observed, (n, 2)
        """
    @property
    def heading(self) -> float:
        """
        [rad]
        """
    @heading.setter
    def heading(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def kind(self) -> str:
        """
        "disc", "box", "segment" or "polygon"
        """
    @property
    def position_error(self) -> float:
        """
        its own declared bound on |centre reported - true| [m]; negative: the controller's default ([safety.uncertainty] obstacle_position)
        """
    @position_error.setter
    def position_error(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def radius(self) -> float:
        """
        a disc's radius; the growth of any other shape's core (0: its polygon itself) [m]
        """
    @radius.setter
    def radius(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def radius_error(self) -> float:
        """
        its own declared bound on |radius reported - true| [m]; negative: the controller's default
        """
    @radius_error.setter
    def radius_error(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def vertices(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 2]"]:
        """
        the core's vertices in the obstacle's own frame, (n, 2)
        """
    @property
    def vx(self) -> float:
        ...
    @vx.setter
    def vx(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def vy(self) -> float:
        ...
    @vy.setter
    def vy(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def x(self) -> float:
        ...
    @x.setter
    def x(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def y(self) -> float:
        ...
    @y.setter
    def y(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def yaw_rate(self) -> float:
        """
        [rad/s]
        """
    @yaw_rate.setter
    def yaw_rate(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class MinClearance:
    """
    The closest body-obstacle pair.
    """
    def __repr__(self) -> str:
        ...
    @property
    def body(self) -> Body:
        ...
    @property
    def distance(self) -> float:
        """
        signed distance [m]; inf when there are no obstacles
        """
    @property
    def obstacle(self) -> int:
        """
        index into the obstacles, -1 when there are none
        """
class IntegrateStatus:
    """
    Outcome of a checked integration in C++.
    
    Members:
    
      OK
    
      NON_FINITE_STATE
    
      NON_FINITE_INPUT
    
      INVALID_DURATION
    
      INVALID_SUBSTEP
    
      TOO_MANY_SUBSTEPS
    
      NON_FINITE_RESULT
    """
    INVALID_DURATION: typing.ClassVar[IntegrateStatus]
    INVALID_SUBSTEP: typing.ClassVar[IntegrateStatus]
    NON_FINITE_INPUT: typing.ClassVar[IntegrateStatus]
    NON_FINITE_RESULT: typing.ClassVar[IntegrateStatus]
    NON_FINITE_STATE: typing.ClassVar[IntegrateStatus]
    OK: typing.ClassVar[IntegrateStatus]
    TOO_MANY_SUBSTEPS: typing.ClassVar[IntegrateStatus]
    __members__: typing.ClassVar[dict[str, IntegrateStatus]]
    @typing.overload
    def __eq__(self, other: IntegrateStatus) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: IntegrateStatus) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class LinearizeStatus:
    """
    Outcome of a checked linearisation in C++.
    
    Members:
    
      OK
    
      NON_FINITE_STATE
    
      NON_FINITE_INPUT
    
      INVALID_SAMPLE_TIME
    
      NON_FINITE_RESULT
    """
    INVALID_SAMPLE_TIME: typing.ClassVar[LinearizeStatus]
    NON_FINITE_INPUT: typing.ClassVar[LinearizeStatus]
    NON_FINITE_RESULT: typing.ClassVar[LinearizeStatus]
    NON_FINITE_STATE: typing.ClassVar[LinearizeStatus]
    OK: typing.ClassVar[LinearizeStatus]
    __members__: typing.ClassVar[dict[str, LinearizeStatus]]
    @typing.overload
    def __eq__(self, other: LinearizeStatus) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: LinearizeStatus) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class MsttrDiscreteLtv:
    """
    x_next = A x + B u + c (unpacks as A, B, c).
    """
    def __iter__(self) -> collections.abc.Iterator:
        ...
    def __repr__(self) -> str:
        ...
    def predict(self, x: typing.Any, u: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[8, 1]"]:
        """
        A x + B u + c
        """
    @property
    def A(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[8, 8]"]:
        """
        shape (nx, nx)
        """
    @property
    def B(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[8, 3]"]:
        """
        shape (nx, nu)
        """
    @property
    def c(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[8, 1]"]:
        """
        shape (nx,)
        """
class SsttrDiscreteLtv:
    """
    x_next = A x + B u + c (unpacks as A, B, c).
    """
    def __iter__(self) -> collections.abc.Iterator:
        ...
    def __repr__(self) -> str:
        ...
    def predict(self, x: typing.Any, u: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[5, 1]"]:
        """
        A x + B u + c
        """
    @property
    def A(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[5, 5]"]:
        """
        shape (nx, nx)
        """
    @property
    def B(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[5, 2]"]:
        """
        shape (nx, nu)
        """
    @property
    def c(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[5, 1]"]:
        """
        shape (nx,)
        """
class ScenarioError(ValueError):
    """
    A scenario file that cannot be used; the message names the file, the key and the problem.
    """
class ModelKind:
    """
    The vehicle model of a scenario (str() gives its name in files).
    
    Members:
    
      MSTTR
    
      SSTTR
    """
    MSTTR: typing.ClassVar[ModelKind]
    SSTTR: typing.ClassVar[ModelKind]
    __members__: typing.ClassVar[dict[str, ModelKind]]
    @typing.overload
    def __eq__(self, other: ModelKind) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: ModelKind) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @typing.overload
    def __str__(self) -> str:
        """
        The name used in scenario files.
        """
    @typing.overload
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class SafetyScheme:
    """
    The safety layer of a scenario (str(): "multi-cbf", ...).
    
    Members:
    
      MULTI_CBF
    
      ECBF
    
      NONE
    """
    ECBF: typing.ClassVar[SafetyScheme]
    MULTI_CBF: typing.ClassVar[SafetyScheme]
    NONE: typing.ClassVar[SafetyScheme]
    __members__: typing.ClassVar[dict[str, SafetyScheme]]
    @typing.overload
    def __eq__(self, other: SafetyScheme) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: SafetyScheme) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @typing.overload
    def __str__(self) -> str:
        """
        The name used in scenario files.
        """
    @typing.overload
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class GainForm:
    """
    How barrier gains are read: nested class-K gains or polynomial coefficients.
    
    Members:
    
      NESTED
    
      COEFFICIENTS
    """
    COEFFICIENTS: typing.ClassVar[GainForm]
    NESTED: typing.ClassVar[GainForm]
    __members__: typing.ClassVar[dict[str, GainForm]]
    @typing.overload
    def __eq__(self, other: GainForm) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: GainForm) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @typing.overload
    def __str__(self) -> str:
        """
        The name used in scenario files.
        """
    @typing.overload
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class PathSegmentSpec:
    """
    A straight line (line > 0) or an arc (arc_radius > 0, turn_deg).
    """
    def __repr__(self) -> str:
        ...
    @property
    def arc_radius(self) -> float:
        """
        radius of an arc [m] (0 for a line)
        """
    @property
    def is_arc(self) -> bool:
        ...
    @property
    def line(self) -> float:
        """
        length of a straight segment [m]
        """
    @property
    def turn_deg(self) -> float:
        """
        signed turn of an arc [deg], positive = left
        """
class ReferenceSpec:
    """
    The reference path and speed ([reference]).
    """
    @property
    def initial_speed(self) -> float:
        """
        speed at t = 0 [m/s]
        """
    @property
    def segments(self) -> list[PathSegmentSpec]:
        ...
    @property
    def speed(self) -> float:
        """
        cruise speed [m/s]
        """
    @property
    def start(self) -> typing.Annotated[list[float], "FixedSize(3)"]:
        """
        [x m, y m, heading rad]
        """
    @property
    def stop_at_end(self) -> bool:
        ...
    @property
    def transition_length(self) -> float:
        """
        clothoid length [m]; 0 = automatic
        """
class InitialSpec:
    """
    The initial state relative to the reference's start ([initial]).
    """
    @property
    def heading_offset(self) -> float:
        """
        [rad]
        """
    @property
    def lateral_offset(self) -> float:
        """
        [m], positive = left
        """
    @property
    def longitudinal_offset(self) -> float:
        """
        [m] along the start heading
        """
    @property
    def psi(self) -> float | None:
        """
        [rad] or None (= 0)
        """
    @property
    def speed(self) -> float | None:
        """
        [m/s] or None (= reference.initial_speed)
        """
class MpcWeights:
    """
    Diagonals of the MPC's Q, P, R for one model.
    """
    @property
    def p(self) -> list[float]:
        ...
    @property
    def q(self) -> list[float]:
        ...
    @property
    def r(self) -> list[float]:
        ...
class MpcSpec:
    """
    The LTV-MPC's settings ([mpc]).
    """
    def weights(self, model: ModelKind) -> MpcWeights:
        ...
    @property
    def horizon(self) -> int:
        ...
    @property
    def msttr(self) -> MpcWeights:
        ...
    @property
    def qp_max_iterations(self) -> int:
        ...
    @property
    def ssttr(self) -> MpcWeights:
        ...
    @property
    def ts(self) -> float:
        """
        sampling time [s]
        """
class BarrierPointSpec:
    """
    A point on a body with one barrier per obstacle.
    """
    @property
    def body(self) -> Body:
        ...
    @property
    def clearance(self) -> float:
        """
        rho [m]: h = |p - o|^2 - (rho + r)^2
        """
    @property
    def offset(self) -> float:
        """
        ahead of the body's reference point [m]
        """
class BodyGains:
    """
    Barrier gains of one model: per body, {relative degree: gains} (r gains for degree r).
    """
    @property
    def tractor(self) -> dict[int, list[float]]:
        ...
    @property
    def trailer(self) -> dict[int, list[float]]:
        ...
class CoveringKind:
    """
    Where the barrier points come from ([safety] covering).
    
    Members:
    
      footprint
    
      paper
    
      points
    """
    __members__: typing.ClassVar[dict[str, CoveringKind]]
    footprint: typing.ClassVar[CoveringKind]
    paper: typing.ClassVar[CoveringKind]
    points: typing.ClassVar[CoveringKind]
    @typing.overload
    def __eq__(self, other: CoveringKind) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: CoveringKind) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class CoveringSpec:
    """
    [safety] covering: how each body's box is covered by discs.
    """
    @property
    def kind(self) -> CoveringKind:
        ...
    @property
    def margin(self) -> float:
        """
        rho = covering radius + margin [m]
        """
    @property
    def tolerance(self) -> float:
        """
        automatic count: radius <= (1 + tolerance) x half the box's width
        """
    @property
    def tractor_discs(self) -> int:
        """
        0 = automatic
        """
    @property
    def trailer_discs(self) -> int:
        """
        0 = automatic
        """
class BackupSpec:
    """
    The backup check's settings ([safety.backup]).
    """
    @property
    def enabled(self) -> bool:
        """
        off: the paper's filter
        """
    @property
    def horizon(self) -> float:
        """
        [s] the longest manoeuvre checked
        """
    @property
    def stop_speed(self) -> float:
        """
        [m/s]
        """
    @property
    def substep(self) -> float:
        """
        [s]; 0 = simulation.substep
        """
class SafetySpec:
    """
    The safety filter's settings ([safety]).
    """
    def gains(self, model: ModelKind) -> BodyGains:
        ...
    @property
    def backup(self) -> BackupSpec:
        ...
    @property
    def covering(self) -> CoveringSpec:
        ...
    @property
    def ecbf_gains(self) -> list[float]:
        ...
    @property
    def gain_form(self) -> GainForm:
        ...
    @property
    def msttr_gains(self) -> BodyGains:
        ...
    @property
    def period(self) -> float:
        """
        [s]; 0 = the MPC's ts
        """
    @property
    def points(self) -> list[BarrierPointSpec]:
        """
        the [[safety.points]] given (covering kind points; empty otherwise). The points in use:
        Scenario.barrier_points
        """
    @property
    def qp_max_iterations(self) -> int:
        ...
    @property
    def scheme(self) -> SafetyScheme:
        ...
    @property
    def slack_weight(self) -> float:
        ...
    @property
    def speed_weight(self) -> float:
        """
        gamma [s^2] of h - gamma v^2 on the points whose rows could steer but not brake
        """
    @property
    def ssttr_gains(self) -> BodyGains:
        ...
    @property
    def state_limit_gains(self) -> list[float]:
        ...
    @property
    def state_limits(self) -> bool:
        ...
class SimulationSpec:
    """
    The closed-loop simulation's settings ([simulation]).
    """
    @property
    def duration(self) -> float:
        """
        [s]
        """
    @property
    def seed(self) -> int:
        """
        of the simulated world's noise ([sensing])
        """
    @property
    def substep(self) -> float:
        """
        plant integration step and recording grid [s]
        """
class CampaignRange:
    """
    A [campaign] range: key = [low, high].
    """
    def __repr__(self) -> str:
        ...
    @property
    def high(self) -> float:
        ...
    @property
    def key(self) -> str:
        ...
    @property
    def low(self) -> float:
        ...
class Scenario:
    """
    A validated scenario (docs/scenario-format.md). Read-only: change a scenario through mcbf.scenario.load(name, overrides), which validates the result.
    """
    def __getstate__(self) -> tuple[str, str]:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: tuple) -> None:
        ...
    def covering_summary(self, scheme: typing.Any = None) -> str:
        """
        One line saying what keeps each body clear under the scheme (the scenario's own by default)
        """
    def to_toml(self) -> str:
        """
        The scenario as TOML with every key written; parse_scenario(s.to_toml()) reproduces it exactly.
        """
    @property
    def barrier_points(self) -> list[BarrierPointSpec]:
        """
        list of BarrierPointSpec: the covering resolved against the vehicle's boxes (safety.covering, or the
        [[safety.points]] given), each box ([vehicle] grown by safety.uncertainty.footprint, and [plant]'s)
        proved inside its body's discs
        """
    @property
    def campaign(self) -> list[CampaignRange]:
        """
        list of CampaignRange
        """
    @property
    def declares_uncertainty(self) -> bool:
        """
        [safety.uncertainty] or an obstacle's own error declares some uncertainty: the filter's clearances carry margins
        """
    @property
    def description(self) -> str:
        ...
    @property
    def ecbf_points(self) -> list[BarrierPointSpec]:
        """
        list of BarrierPointSpec: the points of the paper's ECBF baseline (the tractor's only)
        """
    @property
    def initial(self) -> InitialSpec:
        ...
    @property
    def model(self) -> ModelKind:
        ...
    @property
    def mpc(self) -> MpcSpec:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def obstacles(self) -> list[Obstacle]:
        """
        list of Obstacle
        """
    @property
    def plant_vehicle(self) -> MsttrParams:
        """
        MsttrParams of the simulated vehicle: vehicle with the [plant] table's differences
        """
    @property
    def realistic(self) -> bool:
        """
        the simulated world differs from the controller's model ([plant], [sensing], [actuation])
        """
    @property
    def reference(self) -> ReferenceSpec:
        ...
    @property
    def safety(self) -> SafetySpec:
        ...
    @property
    def simulation(self) -> SimulationSpec:
        ...
    @property
    def source(self) -> str:
        """
        the file it came from
        """
    @property
    def ssttr_params(self) -> SsttrParams:
        """
        SsttrParams: the matching subset of vehicle
        """
    @property
    def vehicle(self) -> MsttrParams:
        """
        MsttrParams: l1, l2, limits, footprints
        """
class QpStatus:
    """
    Outcome of a QP solve
    
    Members:
    
      OPTIMAL
    
      INFEASIBLE
    
      ITERATION_LIMIT
    
      NUMERICAL_FAILURE
    
      INVALID_INPUT
    """
    INFEASIBLE: typing.ClassVar[QpStatus]
    INVALID_INPUT: typing.ClassVar[QpStatus]
    ITERATION_LIMIT: typing.ClassVar[QpStatus]
    NUMERICAL_FAILURE: typing.ClassVar[QpStatus]
    OPTIMAL: typing.ClassVar[QpStatus]
    __members__: typing.ClassVar[dict[str, QpStatus]]
    @typing.overload
    def __eq__(self, other: QpStatus) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: QpStatus) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class QpResult:
    """
    Result of a QP solve. Multipliers y satisfy H x + g + y_bounds + C^T y_rows = 0, y >= 0 on an active upper side, y <= 0 on an active lower side. Sides: -1 lower, 0 inactive, 1 upper, 2 equality.
    """
    def __repr__(self) -> str:
        ...
    @property
    def active_set(self) -> list[tuple[str, int, int]]:
        """
        [("bound"|"row", index, side)] of the working set
        """
    @property
    def blocking(self) -> tuple[str, int, int]:
        """
        after INFEASIBLE: the constraint that could not be added
        """
    @property
    def bound_sides(self) -> numpy.typing.NDArray[numpy.int32]:
        ...
    @property
    def iterations(self) -> int:
        ...
    @property
    def objective(self) -> float:
        ...
    @property
    def row_sides(self) -> numpy.typing.NDArray[numpy.int32]:
        ...
    @property
    def status(self) -> QpStatus:
        ...
    @property
    def status_name(self) -> str:
        ...
    @property
    def x(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def y_bounds(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def y_rows(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
class QpSolver:
    """
    A persistent QP solver that warm-starts from its previous active set.
    """
    def __init__(self, max_iterations: typing.SupportsInt | typing.SupportsIndex = 200, tolerance: typing.SupportsFloat | typing.SupportsIndex = 1e-09, warm_start: bool = True) -> None:
        ...
    def reset_warm_start(self) -> None:
        ...
    def solve(self, H: typing.Any, g: typing.Any, lb: typing.Any = None, ub: typing.Any = None, C: typing.Any = None, l: typing.Any = None, u: typing.Any = None) -> QpResult:
        ...
class Gains:
    """
    Linear gains of a barrier of relative degree r = len(values): nested class-K gains
    m^j = dm^(j-1)/dt + k_j m^(j-1) (Gains.nested, the default and Theorem 2's form) or raw
    coefficients of h^(r) + sum c_j h^(j) >= 0 (Gains.coefficients, paper eq. 27/28).
    """
    class Form:
        """
        Members:
        
          NESTED
        
          COEFFICIENTS
        """
        COEFFICIENTS: typing.ClassVar[Gains.Form]
        NESTED: typing.ClassVar[Gains.Form]
        __members__: typing.ClassVar[dict[str, Gains.Form]]
        @typing.overload
        def __eq__(self, other: Gains.Form) -> bool:
            ...
        @typing.overload
        def __eq__(self, other: typing.Any) -> bool:
            ...
        def __getstate__(self) -> int:
            ...
        def __hash__(self) -> int:
            ...
        def __index__(self) -> int:
            ...
        def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
            ...
        def __int__(self) -> int:
            ...
        @typing.overload
        def __ne__(self, other: Gains.Form) -> bool:
            ...
        @typing.overload
        def __ne__(self, other: typing.Any) -> bool:
            ...
        def __repr__(self) -> str:
            ...
        def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
            ...
        def __str__(self) -> str:
            ...
        @property
        def name(self) -> str:
            ...
        @property
        def value(self) -> int:
            ...
    @staticmethod
    def coefficients(c: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex]) -> Gains:
        """
        Coefficients c_0..c_(r-1). theorem_backed is False unless s^r + sum c_j s^j has real negative roots.
        """
    @staticmethod
    def nested(k: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex]) -> Gains:
        """
        Per-level gains k_1..k_r, all > 0. Gains.nested([1, 2, 2]).polynomial == [4, 8, 5].
        """
    def __repr__(self) -> str:
        ...
    def describe(self) -> str:
        ...
    @property
    def degree(self) -> int:
        ...
    @property
    def form(self) -> Gains.Form:
        ...
    @property
    def level_gains(self) -> list[float]:
        """
        k_1..k_r of the level sets (empty if undefined).
        """
    @property
    def polynomial(self) -> list[float]:
        """
        c_0..c_(r-1) of the monic characteristic polynomial s^r + sum c_j s^j.
        """
    @property
    def roots(self) -> list[complex]:
        ...
    @property
    def theorem_backed(self) -> bool:
        """
        All roots real and negative.
        """
    @property
    def values(self) -> list[float]:
        """
        The numbers as given.
        """
class PointBarrier:
    """
    A point on a body kept away from every obstacle: h = |p - o|^2 - (clearance + r)^2.
    """
    body: Body
    gains: Gains
    def __init__(self, body: Body, offset: typing.SupportsFloat | typing.SupportsIndex = 0.0, clearance: typing.SupportsFloat | typing.SupportsIndex = 1.0, gains: Gains = ..., declared_degree: typing.SupportsInt | typing.SupportsIndex = 0, speed_weight: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        """
        offset [m] along the body's axis from its reference point; clearance rho [m]; declared_degree 0 = found by AD; speed_weight gamma [s^2]: the barrier is h - gamma v^2.
        """
    def __repr__(self) -> str:
        ...
    @property
    def clearance(self) -> float:
        ...
    @clearance.setter
    def clearance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def declared_degree(self) -> int:
        ...
    @declared_degree.setter
    def declared_degree(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def offset(self) -> float:
        ...
    @offset.setter
    def offset(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def speed_weight(self) -> float:
        ...
    @speed_weight.setter
    def speed_weight(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class StateLimit:
    """
    |x[index]| <= limit as two one-sided barriers (upper, lower).
    """
    gains: Gains
    def __init__(self, index: typing.SupportsInt | typing.SupportsIndex, limit: typing.SupportsFloat | typing.SupportsIndex = ..., gains: Gains = ..., declared_degree: typing.SupportsInt | typing.SupportsIndex = 0) -> None:
        """
        limit NaN (default): the model's state_max()[index].
        """
    def __repr__(self) -> str:
        ...
    @property
    def declared_degree(self) -> int:
        ...
    @declared_degree.setter
    def declared_degree(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def index(self) -> int:
        ...
    @index.setter
    def index(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def limit(self) -> float:
        ...
    @limit.setter
    def limit(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class GainWarning(UserWarning):
    """
    Barrier gains outside Theorem 2: the characteristic polynomial has roots that are not real and negative (e.g. the paper's K1 = [1, 2, 2] read as coefficients).
    """
class SafetyStatus:
    """
    Outcome of a safety-filter step, by severity.
    
    Members:
    
      OK
    
      RELAXED
    
      INVALID_NOMINAL
    
      INVALID_OBSTACLE
    
      TOO_MANY_OBSTACLES
    
      RELATIVE_DEGREE_MISMATCH
    
      QP_FAILURE
    
      INVALID_STATE
    
      BACKUP
    """
    BACKUP: typing.ClassVar[SafetyStatus]
    INVALID_NOMINAL: typing.ClassVar[SafetyStatus]
    INVALID_OBSTACLE: typing.ClassVar[SafetyStatus]
    INVALID_STATE: typing.ClassVar[SafetyStatus]
    OK: typing.ClassVar[SafetyStatus]
    QP_FAILURE: typing.ClassVar[SafetyStatus]
    RELATIVE_DEGREE_MISMATCH: typing.ClassVar[SafetyStatus]
    RELAXED: typing.ClassVar[SafetyStatus]
    TOO_MANY_OBSTACLES: typing.ClassVar[SafetyStatus]
    __members__: typing.ClassVar[dict[str, SafetyStatus]]
    @typing.overload
    def __eq__(self, other: SafetyStatus) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: SafetyStatus) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class BackupSettings:
    """
    The backup check (an input is applied only if holding it for
    one period and braking to a stop after it are verified safe).
    """
    def __init__(self) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def enabled(self) -> bool:
        """
        off: the paper's filter
        """
    @enabled.setter
    def enabled(self, arg0: bool) -> None:
        ...
    @property
    def horizon(self) -> float:
        """
        [s] the longest manoeuvre checked
        """
    @horizon.setter
    def horizon(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def period(self) -> float:
        """
        [s] the input is held this long (the filter's period)
        """
    @period.setter
    def period(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def stop_speed(self) -> float:
        """
        [m/s] the manoeuvre counts as stopped below this
        """
    @stop_speed.setter
    def stop_speed(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def substep(self) -> float:
        """
        [s] RK4 step of the check (the plant's)
        """
    @substep.setter
    def substep(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class BackupVerdict:
    """
    The backup check's verdict on one trajectory.
    """
    def __repr__(self) -> str:
        ...
    @property
    def manoeuvre(self) -> str:
        """
        the manoeuvre that verified it (hold_steering, straighten, turn_left, turn_right)
        """
    @property
    def min_margin(self) -> float:
        """
        [m] least obstacle margin met
        """
    @property
    def obstacle(self) -> int:
        """
        the caller's obstacle index (obstacle)
        """
    @property
    def point(self) -> int:
        """
        covering point (obstacle) or state index (state_limit)
        """
    @property
    def safe(self) -> bool:
        ...
    @property
    def substeps(self) -> int:
        """
        RK4 steps taken
        """
    @property
    def time(self) -> float:
        """
        [s] of the violation, or of the stop when safe
        """
    @property
    def violation(self) -> str:
        """
        none, obstacle, state_limit, not_stopped, non_finite, reversal
        """
class SafetyFilterConfig:
    """
    Configuration of the multi-CBF safety filter.
    """
    qp_warm_start: bool
    def __init__(self) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def authority_threshold(self) -> float:
        ...
    @authority_threshold.setter
    def authority_threshold(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def backup(self) -> BackupSettings:
        """
        the backup check's settings (BackupSettings)
        """
    @backup.setter
    def backup(self, arg0: BackupSettings) -> None:
        ...
    @property
    def degree_tolerance(self) -> float:
        ...
    @degree_tolerance.setter
    def degree_tolerance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def points(self) -> list[PointBarrier]:
        """
        list of PointBarrier (assign a new list to change)
        """
    @points.setter
    def points(self, arg0: collections.abc.Sequence[PointBarrier]) -> None:
        ...
    @property
    def protected_bodies(self) -> list[bool]:
        """
        [tractor, trailer]: the bodies whose boxes the points must cover (the filter refuses points that leave
        part of such a box outside every disc of its body); False: that body is kept clear of nothing
        """
    @protected_bodies.setter
    def protected_bodies(self, arg1: collections.abc.Sequence[bool]) -> None:
        ...
    @property
    def qp_max_iterations(self) -> int:
        ...
    @qp_max_iterations.setter
    def qp_max_iterations(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def qp_tolerance(self) -> float:
        ...
    @qp_tolerance.setter
    def qp_tolerance(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def slack_penalty(self) -> float:
        ...
    @slack_penalty.setter
    def slack_penalty(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def state_limits(self) -> list[StateLimit]:
        """
        list of StateLimit
        """
    @state_limits.setter
    def state_limits(self, arg0: collections.abc.Sequence[StateLimit]) -> None:
        ...
    @property
    def weights(self) -> list[float]:
        """
        diagonal cost weights on w (empty: ones)
        """
    @weights.setter
    def weights(self, arg0: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex]) -> None:
        ...
class SafetyResultMsttr:
    """
    One safety-filter step: status, safe input, per-barrier and QP diagnostics.
    """
    def __repr__(self) -> str:
        ...
    @property
    def A(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        rows a_i: a_i . w <= b_i (a = -L_g L_f^(r-1) h)
        """
    @property
    def active(self) -> numpy.typing.NDArray[numpy.bool]:
        ...
    @property
    def authority(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def authority_lost(self) -> bool:
        ...
    @property
    def b(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def backup(self) -> str:
        """
        what the backup check did: off, answer, blend, manoeuvre, committed, unverified, not_run
        """
    @property
    def backup_blend(self) -> float:
        """
        lambda of w = w_next + lambda (w_qp - w_next) applied (1: the QP's answer, 0: the plan's next input)
        """
    @property
    def backup_checks(self) -> int:
        """
        trajectories integrated at this step (at most two)
        """
    @property
    def backup_plan_age(self) -> int:
        """
        periods since the applied plan was verified (0: at this step)
        """
    @property
    def backup_rejected(self) -> BackupVerdict:
        """
        the check's verdict on the QP's answer when it was not applied as is
        """
    @property
    def backup_time(self) -> float:
        """
        [s] in the backup check
        """
    @property
    def barrier_authority_lost(self) -> numpy.typing.NDArray[numpy.bool]:
        ...
    @property
    def barrier_degree_ok(self) -> numpy.typing.NDArray[numpy.bool]:
        ...
    @property
    def barrier_in_level_sets(self) -> numpy.typing.NDArray[numpy.bool]:
        ...
    @property
    def bound_sides(self) -> numpy.typing.NDArray[numpy.int32]:
        """
        per input: -1 lower bound active, 1 upper, 0 inactive
        """
    @property
    def degree_ok(self) -> bool:
        ...
    @property
    def degrees(self) -> numpy.typing.NDArray[numpy.int32]:
        ...
    @property
    def derivatives(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        h^(j) along the drift, j = 0..r (NaN above r); shape (num_barriers, MaxDegree + 1)
        """
    @property
    def filtered(self) -> bool:
        ...
    @property
    def gains_theorem_backed(self) -> bool:
        ...
    @property
    def guarantee_holds(self) -> bool:
        ...
    @property
    def h(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def in_level_sets(self) -> bool:
        ...
    @property
    def inside(self) -> numpy.typing.NDArray[numpy.bool]:
        ...
    @property
    def inside_safety_distance(self) -> bool:
        ...
    @property
    def is_state_limit(self) -> numpy.typing.NDArray[numpy.bool]:
        ...
    @property
    def m(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        level functions m^j, j < r (drift); m^r = margin at w_safe; NaN elsewhere
        """
    @property
    def margins(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        b - a.w_safe
        """
    @property
    def multipliers(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def names(self) -> list[str]:
        """
        stable barrier names, e.g. 'tractor[0]:obstacle[3]', 'psi_max:upper'
        """
    @property
    def nominal_invalid(self) -> bool:
        ...
    @property
    def num_active_rows(self) -> int:
        ...
    @property
    def num_barriers(self) -> int:
        ...
    @property
    def num_obstacles_used(self) -> int:
        ...
    @property
    def num_rows_dropped(self) -> int:
        """
        barrier rows left out of the QP: every input within the bounds satisfies them
        """
    @property
    def obstacle_index(self) -> numpy.typing.NDArray[numpy.int32]:
        """
        -1 for state limits
        """
    @property
    def obstacles_relaxed(self) -> bool:
        """
        the relaxation reached the obstacle rows (the state limits alone could not make it feasible)
        """
    @property
    def qp_iterations(self) -> int:
        ...
    @property
    def qp_status(self) -> QpStatus:
        ...
    @property
    def qp_time(self) -> float:
        """
        [s] in the QP solver(s)
        """
    @property
    def relaxed(self) -> bool:
        ...
    @property
    def slack(self) -> float:
        ...
    @property
    def spec_index(self) -> numpy.typing.NDArray[numpy.int32]:
        """
        index into config.points (obstacle barriers) or config.state_limits
        """
    @property
    def status(self) -> SafetyStatus:
        ...
    @property
    def status_name(self) -> str:
        ...
    @property
    def total_time(self) -> float:
        """
        [s] the whole filter step
        """
    @property
    def u_safe(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        physical input to apply
        """
    @property
    def w_nom(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        affine nominal input
        """
    @property
    def w_safe(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        affine input of the QP
        """
class SafetyFilterMsttr:
    """
    Multi-CBF safety filter (see mcbf.SafetyFilter).
    """
    def __repr__(self) -> str:
        ...
    def evaluate(self, x: typing.Any, obstacles: typing.Any) -> SafetyResultMsttr:
        """
        Every barrier's values, level sets and rows, without the QP.
        """
    def filter(self, x: typing.Any, obstacles: typing.Any, u_nom: typing.Any, u_last: typing.Any = None) -> SafetyResultMsttr:
        """
        The safe input closest to the physical nominal u_nom, and diagnostics. obstacles: list of Obstacle
        or array (n, 3)/(n, 5) [x, y, radius(, vx, vy)], positions now. u_last: the input applied over the
        period before (the backup manoeuvre holds the SSTTR's steering from it); None: the filter's last answer.
        """
    def forget_plan(self) -> None:
        """
        Forget the committed plan: the next step verifies from scratch.
        """
    def reset(self) -> None:
        """
        Forget the QP warm start and the committed plan.
        """
    def rows(self, x: typing.Any, obstacles: typing.Any) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]]:
        """
        (A, b) of the barrier rows A w <= b in the affine input w (raw, not normalised): for each point,
        each obstacle; then each state limit (upper, lower).
        """
    def verify_backup(self, x: typing.Any, u: typing.Any, manoeuvre: typing.Any = None) -> BackupVerdict:
        """
        The backup check's verdict on holding the physical input u at x for one period and braking to a stop
        after it (by any manoeuvre, or the one named), against the obstacles and clearances of the last
        filter() or evaluate() call.
        """
    @property
    def backup_enabled(self) -> bool:
        ...
    @property
    def capacity(self) -> int:
        ...
    @property
    def config(self) -> SafetyFilterConfig:
        ...
    @property
    def gain_warnings(self) -> list[str]:
        ...
    @property
    def gains_theorem_backed(self) -> bool:
        ...
    @property
    def model(self) -> Msttr:
        ...
    @property
    def point_degrees(self) -> list[int]:
        ...
    @property
    def slack_penalty(self) -> float:
        ...
    @property
    def state_limit_degrees(self) -> list[int]:
        ...
    @property
    def state_limit_values(self) -> list[float]:
        ...
class SafetyResultSsttr:
    """
    One safety-filter step: status, safe input, per-barrier and QP diagnostics.
    """
    def __repr__(self) -> str:
        ...
    @property
    def A(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        rows a_i: a_i . w <= b_i (a = -L_g L_f^(r-1) h)
        """
    @property
    def active(self) -> numpy.typing.NDArray[numpy.bool]:
        ...
    @property
    def authority(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def authority_lost(self) -> bool:
        ...
    @property
    def b(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def backup(self) -> str:
        """
        what the backup check did: off, answer, blend, manoeuvre, committed, unverified, not_run
        """
    @property
    def backup_blend(self) -> float:
        """
        lambda of w = w_next + lambda (w_qp - w_next) applied (1: the QP's answer, 0: the plan's next input)
        """
    @property
    def backup_checks(self) -> int:
        """
        trajectories integrated at this step (at most two)
        """
    @property
    def backup_plan_age(self) -> int:
        """
        periods since the applied plan was verified (0: at this step)
        """
    @property
    def backup_rejected(self) -> BackupVerdict:
        """
        the check's verdict on the QP's answer when it was not applied as is
        """
    @property
    def backup_time(self) -> float:
        """
        [s] in the backup check
        """
    @property
    def barrier_authority_lost(self) -> numpy.typing.NDArray[numpy.bool]:
        ...
    @property
    def barrier_degree_ok(self) -> numpy.typing.NDArray[numpy.bool]:
        ...
    @property
    def barrier_in_level_sets(self) -> numpy.typing.NDArray[numpy.bool]:
        ...
    @property
    def bound_sides(self) -> numpy.typing.NDArray[numpy.int32]:
        """
        per input: -1 lower bound active, 1 upper, 0 inactive
        """
    @property
    def degree_ok(self) -> bool:
        ...
    @property
    def degrees(self) -> numpy.typing.NDArray[numpy.int32]:
        ...
    @property
    def derivatives(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        h^(j) along the drift, j = 0..r (NaN above r); shape (num_barriers, MaxDegree + 1)
        """
    @property
    def filtered(self) -> bool:
        ...
    @property
    def gains_theorem_backed(self) -> bool:
        ...
    @property
    def guarantee_holds(self) -> bool:
        ...
    @property
    def h(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def in_level_sets(self) -> bool:
        ...
    @property
    def inside(self) -> numpy.typing.NDArray[numpy.bool]:
        ...
    @property
    def inside_safety_distance(self) -> bool:
        ...
    @property
    def is_state_limit(self) -> numpy.typing.NDArray[numpy.bool]:
        ...
    @property
    def m(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        level functions m^j, j < r (drift); m^r = margin at w_safe; NaN elsewhere
        """
    @property
    def margins(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        b - a.w_safe
        """
    @property
    def multipliers(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def names(self) -> list[str]:
        """
        stable barrier names, e.g. 'tractor[0]:obstacle[3]', 'psi_max:upper'
        """
    @property
    def nominal_invalid(self) -> bool:
        ...
    @property
    def num_active_rows(self) -> int:
        ...
    @property
    def num_barriers(self) -> int:
        ...
    @property
    def num_obstacles_used(self) -> int:
        ...
    @property
    def num_rows_dropped(self) -> int:
        """
        barrier rows left out of the QP: every input within the bounds satisfies them
        """
    @property
    def obstacle_index(self) -> numpy.typing.NDArray[numpy.int32]:
        """
        -1 for state limits
        """
    @property
    def obstacles_relaxed(self) -> bool:
        """
        the relaxation reached the obstacle rows (the state limits alone could not make it feasible)
        """
    @property
    def qp_iterations(self) -> int:
        ...
    @property
    def qp_status(self) -> QpStatus:
        ...
    @property
    def qp_time(self) -> float:
        """
        [s] in the QP solver(s)
        """
    @property
    def relaxed(self) -> bool:
        ...
    @property
    def slack(self) -> float:
        ...
    @property
    def spec_index(self) -> numpy.typing.NDArray[numpy.int32]:
        """
        index into config.points (obstacle barriers) or config.state_limits
        """
    @property
    def status(self) -> SafetyStatus:
        ...
    @property
    def status_name(self) -> str:
        ...
    @property
    def total_time(self) -> float:
        """
        [s] the whole filter step
        """
    @property
    def u_safe(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        physical input to apply
        """
    @property
    def w_nom(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        affine nominal input
        """
    @property
    def w_safe(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        affine input of the QP
        """
class SafetyFilterSsttr:
    """
    Multi-CBF safety filter (see mcbf.SafetyFilter).
    """
    def __repr__(self) -> str:
        ...
    def evaluate(self, x: typing.Any, obstacles: typing.Any) -> SafetyResultSsttr:
        """
        Every barrier's values, level sets and rows, without the QP.
        """
    def filter(self, x: typing.Any, obstacles: typing.Any, u_nom: typing.Any, u_last: typing.Any = None) -> SafetyResultSsttr:
        """
        The safe input closest to the physical nominal u_nom, and diagnostics. obstacles: list of Obstacle
        or array (n, 3)/(n, 5) [x, y, radius(, vx, vy)], positions now. u_last: the input applied over the
        period before (the backup manoeuvre holds the SSTTR's steering from it); None: the filter's last answer.
        """
    def forget_plan(self) -> None:
        """
        Forget the committed plan: the next step verifies from scratch.
        """
    def reset(self) -> None:
        """
        Forget the QP warm start and the committed plan.
        """
    def rows(self, x: typing.Any, obstacles: typing.Any) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]]:
        """
        (A, b) of the barrier rows A w <= b in the affine input w (raw, not normalised): for each point,
        each obstacle; then each state limit (upper, lower).
        """
    def verify_backup(self, x: typing.Any, u: typing.Any, manoeuvre: typing.Any = None) -> BackupVerdict:
        """
        The backup check's verdict on holding the physical input u at x for one period and braking to a stop
        after it (by any manoeuvre, or the one named), against the obstacles and clearances of the last
        filter() or evaluate() call.
        """
    @property
    def backup_enabled(self) -> bool:
        ...
    @property
    def capacity(self) -> int:
        ...
    @property
    def config(self) -> SafetyFilterConfig:
        ...
    @property
    def gain_warnings(self) -> list[str]:
        ...
    @property
    def gains_theorem_backed(self) -> bool:
        ...
    @property
    def model(self) -> Ssttr:
        ...
    @property
    def point_degrees(self) -> list[int]:
        ...
    @property
    def slack_penalty(self) -> float:
        ...
    @property
    def state_limit_degrees(self) -> list[int]:
        ...
    @property
    def state_limit_values(self) -> list[float]:
        ...
class PathSegment:
    """
    A line (line > 0) or an arc (arc_radius > 0, turn [rad], + = left).
    """
    def __init__(self, line: typing.SupportsFloat | typing.SupportsIndex = 0.0, arc_radius: typing.SupportsFloat | typing.SupportsIndex = 0.0, turn: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        ...
    @property
    def arc_radius(self) -> float:
        ...
    @arc_radius.setter
    def arc_radius(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def curvature(self) -> float:
        ...
    @property
    def length(self) -> float:
        ...
    @property
    def line(self) -> float:
        ...
    @line.setter
    def line(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def turn(self) -> float:
        ...
    @turn.setter
    def turn(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class ReferenceMsttr:
    """
    A planned reference trajectory: the model integrated under a piecewise-constant input (see reference.hpp). Built by mcbf.Reference(model, ...).
    """
    def input(self, t: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        u_r(t), shape (nu,).
        """
    def path_curvature(self, s: typing.SupportsFloat | typing.SupportsIndex) -> float:
        """
        curvature of the planned path at arc length s [1/m]
        """
    def path_heading(self, s: typing.SupportsFloat | typing.SupportsIndex) -> float:
        """
        heading of the planned path at arc length s [rad]
        """
    def sample(self, t: typing.SupportsFloat | typing.SupportsIndex) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[8, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]]:
        """
        (x_r(t), u_r(t)); the start before t = 0, the held final pose after the end.
        """
    def state(self, t: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[8, 1]"]:
        """
        x_r(t), shape (nx,).
        """
    @property
    def duration(self) -> float:
        """
        time at which the reference comes to rest [s]
        """
    @property
    def grid_distance(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        planned distance along the path at t_i [m]
        """
    @property
    def grid_inputs(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"]:
        """
        u_r over cell i (held on [t_i, t_i+1)), shape (num_cells, nu)
        """
    @property
    def grid_states(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 8]"]:
        """
        x_r(t_i), shape (num_cells + 1, nx)
        """
    @property
    def grid_step(self) -> float:
        """
        cell of the piecewise-constant input [s]
        """
    @property
    def grid_times(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        t_i = i * grid_step, shape (num_cells + 1,)
        """
    @property
    def model(self) -> Msttr:
        ...
    @property
    def num_cells(self) -> int:
        ...
    @property
    def path_length(self) -> float:
        """
        [m]
        """
    @property
    def transition_lengths(self) -> list[float]:
        """
        clothoid length between segment i and i+1 [m]
        """
class ReferenceSsttr:
    """
    A planned reference trajectory: the model integrated under a piecewise-constant input (see reference.hpp). Built by mcbf.Reference(model, ...).
    """
    def input(self, t: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        """
        u_r(t), shape (nu,).
        """
    def path_curvature(self, s: typing.SupportsFloat | typing.SupportsIndex) -> float:
        """
        curvature of the planned path at arc length s [1/m]
        """
    def path_heading(self, s: typing.SupportsFloat | typing.SupportsIndex) -> float:
        """
        heading of the planned path at arc length s [rad]
        """
    def sample(self, t: typing.SupportsFloat | typing.SupportsIndex) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[5, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]]:
        """
        (x_r(t), u_r(t)); the start before t = 0, the held final pose after the end.
        """
    def state(self, t: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[5, 1]"]:
        """
        x_r(t), shape (nx,).
        """
    @property
    def duration(self) -> float:
        """
        time at which the reference comes to rest [s]
        """
    @property
    def grid_distance(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        planned distance along the path at t_i [m]
        """
    @property
    def grid_inputs(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 2]"]:
        """
        u_r over cell i (held on [t_i, t_i+1)), shape (num_cells, nu)
        """
    @property
    def grid_states(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 5]"]:
        """
        x_r(t_i), shape (num_cells + 1, nx)
        """
    @property
    def grid_step(self) -> float:
        """
        cell of the piecewise-constant input [s]
        """
    @property
    def grid_times(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        t_i = i * grid_step, shape (num_cells + 1,)
        """
    @property
    def model(self) -> Ssttr:
        ...
    @property
    def num_cells(self) -> int:
        ...
    @property
    def path_length(self) -> float:
        """
        [m]
        """
    @property
    def transition_lengths(self) -> list[float]:
        """
        clothoid length between segment i and i+1 [m]
        """
class MpcStatus:
    """
    Outcome of an MPC step (mpc.hpp).
    
    Members:
    
      OK
    
      STATE_BOUNDS_RELAXED
    
      FALLBACK_PREVIOUS
    
      FALLBACK_REFERENCE
    
      INVALID_STATE
    
      INVALID_ARGUMENT
    """
    FALLBACK_PREVIOUS: typing.ClassVar[MpcStatus]
    FALLBACK_REFERENCE: typing.ClassVar[MpcStatus]
    INVALID_ARGUMENT: typing.ClassVar[MpcStatus]
    INVALID_STATE: typing.ClassVar[MpcStatus]
    OK: typing.ClassVar[MpcStatus]
    STATE_BOUNDS_RELAXED: typing.ClassVar[MpcStatus]
    __members__: typing.ClassVar[dict[str, MpcStatus]]
    @typing.overload
    def __eq__(self, other: MpcStatus) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: MpcStatus) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class MpcResult:
    """
    One MPC step: u (the input to apply), the plan and the reference tracked.
    """
    def __repr__(self) -> str:
        ...
    @property
    def cost(self) -> float:
        """
        eq. (31) at the plan (NaN for a fallback)
        """
    @property
    def duration_us(self) -> float:
        """
        wall time of the C++ step [us]
        """
    @property
    def inputs(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        planned u_0..u_{N-1}, shape (N, nu)
        """
    @property
    def qp_iterations(self) -> int:
        ...
    @property
    def qp_status(self) -> QpStatus:
        ...
    @property
    def reference_inputs(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        u_r at t + k ts, shape (N, nu)
        """
    @property
    def reference_states(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        x_r at t + k ts, shape (N+1, nx)
        """
    @property
    def states(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        predicted x_0..x_N, shape (N+1, nx)
        """
    @property
    def status(self) -> MpcStatus:
        ...
    @property
    def status_name(self) -> str:
        ...
    @property
    def u(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        u_nom, shape (nu,)
        """
class LtvMpcMsttr5:
    """
    LTV-MPC of eq. (31) (mpc.hpp); build it with mcbf.LtvMpc(model, ...).
    """
    horizon: typing.ClassVar[int] = 5
    def ltv(self, k: typing.SupportsInt | typing.SupportsIndex) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[8, 8]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[8, 3]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[8, 1]"]]:
        """
        (A_k, B_k, c_k) of the last step's linearisation.
        """
    def qp(self) -> dict:
        """
        The condensed QP of the last step as solved: min 1/2 z'Hz + g'z, lb <= z <= ub, l <= C z <= u, with z = [u_0; ...; u_{N-1}]. Rows: the rate rows first, then the state bounds (dropped after a relaxation).
        """
    def reset(self) -> None:
        """
        Forget the previous plan and the QP warm start.
        """
    def step(self, t: typing.SupportsFloat | typing.SupportsIndex, x: typing.Any, reference: ReferenceMsttr, u_prev: typing.Any = None) -> MpcResult:
        """
        One control period from the measured state x at time t. u_prev: the input applied over the last period (the SSTTR's rate limit; None at the first step). A non-finite x gives status INVALID_STATE.
        """
    def step_with(self, x: typing.Any, x_ref: typing.Any, u_ref: typing.Any, u_prev: typing.Any = None) -> MpcResult:
        """
        step() with the reference given: x_ref (N+1, nx) at t + k ts, u_ref (N, nu).
        """
    def time_steps(self, times: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], states: typing.Any, reference: ReferenceMsttr, u_prevs: typing.Any = None, repeats: typing.SupportsInt | typing.SupportsIndex = 1) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        Replays step() over recorded (t, x[, u_prev]) and returns the wall time of each call [us], shape (repeats, len(times)), measured in C++ with the steady clock (linearise + condense + solve). u_prevs[i] is the input applied before step i.
        """
class LtvMpcMsttr20:
    """
    LTV-MPC of eq. (31) (mpc.hpp); build it with mcbf.LtvMpc(model, ...).
    """
    horizon: typing.ClassVar[int] = 20
    def ltv(self, k: typing.SupportsInt | typing.SupportsIndex) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[8, 8]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[8, 3]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[8, 1]"]]:
        """
        (A_k, B_k, c_k) of the last step's linearisation.
        """
    def qp(self) -> dict:
        """
        The condensed QP of the last step as solved: min 1/2 z'Hz + g'z, lb <= z <= ub, l <= C z <= u, with z = [u_0; ...; u_{N-1}]. Rows: the rate rows first, then the state bounds (dropped after a relaxation).
        """
    def reset(self) -> None:
        """
        Forget the previous plan and the QP warm start.
        """
    def step(self, t: typing.SupportsFloat | typing.SupportsIndex, x: typing.Any, reference: ReferenceMsttr, u_prev: typing.Any = None) -> MpcResult:
        """
        One control period from the measured state x at time t. u_prev: the input applied over the last period (the SSTTR's rate limit; None at the first step). A non-finite x gives status INVALID_STATE.
        """
    def step_with(self, x: typing.Any, x_ref: typing.Any, u_ref: typing.Any, u_prev: typing.Any = None) -> MpcResult:
        """
        step() with the reference given: x_ref (N+1, nx) at t + k ts, u_ref (N, nu).
        """
    def time_steps(self, times: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], states: typing.Any, reference: ReferenceMsttr, u_prevs: typing.Any = None, repeats: typing.SupportsInt | typing.SupportsIndex = 1) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        Replays step() over recorded (t, x[, u_prev]) and returns the wall time of each call [us], shape (repeats, len(times)), measured in C++ with the steady clock (linearise + condense + solve). u_prevs[i] is the input applied before step i.
        """
class LtvMpcSsttr5:
    """
    LTV-MPC of eq. (31) (mpc.hpp); build it with mcbf.LtvMpc(model, ...).
    """
    horizon: typing.ClassVar[int] = 5
    def ltv(self, k: typing.SupportsInt | typing.SupportsIndex) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[5, 5]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[5, 2]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[5, 1]"]]:
        """
        (A_k, B_k, c_k) of the last step's linearisation.
        """
    def qp(self) -> dict:
        """
        The condensed QP of the last step as solved: min 1/2 z'Hz + g'z, lb <= z <= ub, l <= C z <= u, with z = [u_0; ...; u_{N-1}]. Rows: the rate rows first, then the state bounds (dropped after a relaxation).
        """
    def reset(self) -> None:
        """
        Forget the previous plan and the QP warm start.
        """
    def step(self, t: typing.SupportsFloat | typing.SupportsIndex, x: typing.Any, reference: ReferenceSsttr, u_prev: typing.Any = None) -> MpcResult:
        """
        One control period from the measured state x at time t. u_prev: the input applied over the last period (the SSTTR's rate limit; None at the first step). A non-finite x gives status INVALID_STATE.
        """
    def step_with(self, x: typing.Any, x_ref: typing.Any, u_ref: typing.Any, u_prev: typing.Any = None) -> MpcResult:
        """
        step() with the reference given: x_ref (N+1, nx) at t + k ts, u_ref (N, nu).
        """
    def time_steps(self, times: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], states: typing.Any, reference: ReferenceSsttr, u_prevs: typing.Any = None, repeats: typing.SupportsInt | typing.SupportsIndex = 1) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        Replays step() over recorded (t, x[, u_prev]) and returns the wall time of each call [us], shape (repeats, len(times)), measured in C++ with the steady clock (linearise + condense + solve). u_prevs[i] is the input applied before step i.
        """
class LtvMpcSsttr20:
    """
    LTV-MPC of eq. (31) (mpc.hpp); build it with mcbf.LtvMpc(model, ...).
    """
    horizon: typing.ClassVar[int] = 20
    def ltv(self, k: typing.SupportsInt | typing.SupportsIndex) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[5, 5]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[5, 2]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[5, 1]"]]:
        """
        (A_k, B_k, c_k) of the last step's linearisation.
        """
    def qp(self) -> dict:
        """
        The condensed QP of the last step as solved: min 1/2 z'Hz + g'z, lb <= z <= ub, l <= C z <= u, with z = [u_0; ...; u_{N-1}]. Rows: the rate rows first, then the state bounds (dropped after a relaxation).
        """
    def reset(self) -> None:
        """
        Forget the previous plan and the QP warm start.
        """
    def step(self, t: typing.SupportsFloat | typing.SupportsIndex, x: typing.Any, reference: ReferenceSsttr, u_prev: typing.Any = None) -> MpcResult:
        """
        One control period from the measured state x at time t. u_prev: the input applied over the last period (the SSTTR's rate limit; None at the first step). A non-finite x gives status INVALID_STATE.
        """
    def step_with(self, x: typing.Any, x_ref: typing.Any, u_ref: typing.Any, u_prev: typing.Any = None) -> MpcResult:
        """
        step() with the reference given: x_ref (N+1, nx) at t + k ts, u_ref (N, nu).
        """
    def time_steps(self, times: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], states: typing.Any, reference: ReferenceSsttr, u_prevs: typing.Any = None, repeats: typing.SupportsInt | typing.SupportsIndex = 1) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        Replays step() over recorded (t, x[, u_prev]) and returns the wall time of each call [us], shape (repeats, len(times)), measured in C++ with the steady clock (linearise + condense + solve). u_prevs[i] is the input applied before step i.
        """
class ControllerStatus:
    """
    Status of one controller step (most severe wins).
    
    Members:
    
      OK
    
      MPC_FALLBACK
    
      RELAXED
    
      INVALID_OBSTACLE
    
      TOO_MANY_OBSTACLES
    
      FILTER_FAILURE
    
      INVALID_STATE
    
      STALE_STATE
    
      BLOCKED
    
      BACKUP
    """
    BACKUP: typing.ClassVar[ControllerStatus]
    BLOCKED: typing.ClassVar[ControllerStatus]
    FILTER_FAILURE: typing.ClassVar[ControllerStatus]
    INVALID_OBSTACLE: typing.ClassVar[ControllerStatus]
    INVALID_STATE: typing.ClassVar[ControllerStatus]
    MPC_FALLBACK: typing.ClassVar[ControllerStatus]
    OK: typing.ClassVar[ControllerStatus]
    RELAXED: typing.ClassVar[ControllerStatus]
    STALE_STATE: typing.ClassVar[ControllerStatus]
    TOO_MANY_OBSTACLES: typing.ClassVar[ControllerStatus]
    __members__: typing.ClassVar[dict[str, ControllerStatus]]
    @typing.overload
    def __eq__(self, other: ControllerStatus) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: ControllerStatus) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class ControllerMsttr:
    """
    Reference + LTV-MPC + multi-CBF safety filter for one model (see mcbf.Controller).
    """
    capacity: typing.ClassVar[int] = 32
    def __init__(self, scenario: Scenario, scheme: SafetyScheme) -> None:
        ...
    def fail_safe_command(self) -> dict:
        """
        The fail-safe command a watchdog sends when the state stream is stale (brake to a stop, steering held).
        """
    def initial_state(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        The scenario's initial state (the reference at t = 0 moved by its [initial] offsets).
        """
    def plan(self) -> int:
        """
        With detour.deferred (the default): the look-ahead (detour check and candidates) of the last step, once
        its command is out; returns the samples examined (0: nothing new to answer, or not deferred). Call it
        after every step, on this thread or one other.
        """
    def reference_input(self, t: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    def reference_state(self, t: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    def reset(self) -> None:
        """
        Forget warm starts, the held nominal input and the last applied input.
        """
    def step(self, t: typing.SupportsFloat | typing.SupportsIndex, x: typing.Any, obstacles: typing.Any = None, strict: bool = True) -> dict:
        """
        One control step at time t [s] with state x and obstacles (a list of Obstacle or an (n, 3) / (n, 5)
        array). Returns the command as a dict (u_safe, u_nom, status, statuses, iterations, times, barrier
        values and margins). strict=True refuses a non-finite t or x, and an obstacle that is not finite, has
        radius <= 0 or is beyond the capacity, with ValueError; strict=False hands them to the controller as a
        vehicle would: a bad state gets the fail-safe command (INVALID_STATE), bad obstacles are ignored
        (INVALID_OBSTACLE), too many are filtered against the nearest (TOO_MANY_OBSTACLES).
        """
    @property
    def mpc_period(self) -> float:
        """
        the MPC's T_s [s]
        """
    @property
    def period(self) -> float:
        """
        the period step() should be called at [s]
        """
    @property
    def reference_duration(self) -> float:
        ...
class ControllerSsttr:
    """
    Reference + LTV-MPC + multi-CBF safety filter for one model (see mcbf.Controller).
    """
    capacity: typing.ClassVar[int] = 32
    def __init__(self, scenario: Scenario, scheme: SafetyScheme) -> None:
        ...
    def fail_safe_command(self) -> dict:
        """
        The fail-safe command a watchdog sends when the state stream is stale (brake to a stop, steering held).
        """
    def initial_state(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        The scenario's initial state (the reference at t = 0 moved by its [initial] offsets).
        """
    def plan(self) -> int:
        """
        With detour.deferred (the default): the look-ahead (detour check and candidates) of the last step, once
        its command is out; returns the samples examined (0: nothing new to answer, or not deferred). Call it
        after every step, on this thread or one other.
        """
    def reference_input(self, t: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    def reference_state(self, t: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    def reset(self) -> None:
        """
        Forget warm starts, the held nominal input and the last applied input.
        """
    def step(self, t: typing.SupportsFloat | typing.SupportsIndex, x: typing.Any, obstacles: typing.Any = None, strict: bool = True) -> dict:
        """
        One control step at time t [s] with state x and obstacles (a list of Obstacle or an (n, 3) / (n, 5)
        array). Returns the command as a dict (u_safe, u_nom, status, statuses, iterations, times, barrier
        values and margins). strict=True refuses a non-finite t or x, and an obstacle that is not finite, has
        radius <= 0 or is beyond the capacity, with ValueError; strict=False hands them to the controller as a
        vehicle would: a bad state gets the fail-safe command (INVALID_STATE), bad obstacles are ignored
        (INVALID_OBSTACLE), too many are filtered against the nearest (TOO_MANY_OBSTACLES).
        """
    @property
    def mpc_period(self) -> float:
        """
        the MPC's T_s [s]
        """
    @property
    def period(self) -> float:
        """
        the period step() should be called at [s]
        """
    @property
    def reference_duration(self) -> float:
        ...
def Controller(scenario: Scenario, model: typing.Any = None, scheme: typing.Any = None) -> typing.Any:
    """
    The controller of a scenario (mcbf._core.Scenario) for its model and scheme, or the ones given
    (ModelKind, SafetyScheme). Call .step(t, x, obstacles) every .period seconds.
    """
@typing.overload
def LtvMpc(model: Msttr, horizon: typing.SupportsInt | typing.SupportsIndex = 5, ts: typing.SupportsFloat | typing.SupportsIndex = 0.2, q: typing.Any = None, p: typing.Any = None, r: typing.Any = None, state_bounds: bool = True, consistent_offsets: bool = False, max_iterations: typing.SupportsInt | typing.SupportsIndex = 200, tolerance: typing.SupportsFloat | typing.SupportsIndex = 1e-09, warm_start: bool = True) -> typing.Any:
    """
    The LTV-MPC of eq. (31) for `model` (Msttr or Ssttr). q, p, r: diagonals (1-D) or matrices (2-D); None = the paper's. consistent_offsets=True uses c_k from the exact reference (no Euler bias; mpc.hpp).
    """
@typing.overload
def LtvMpc(model: Ssttr, horizon: typing.SupportsInt | typing.SupportsIndex = 5, ts: typing.SupportsFloat | typing.SupportsIndex = 0.2, q: typing.Any = None, p: typing.Any = None, r: typing.Any = None, state_bounds: bool = True, consistent_offsets: bool = False, max_iterations: typing.SupportsInt | typing.SupportsIndex = 200, tolerance: typing.SupportsFloat | typing.SupportsIndex = 1e-09, warm_start: bool = True) -> typing.Any:
    """
    The LTV-MPC of eq. (31) for `model` (Msttr or Ssttr). q, p, r: diagonals (1-D) or matrices (2-D); None = the paper's. consistent_offsets=True uses c_k from the exact reference (no Euler bias; mpc.hpp).
    """
@typing.overload
def Reference(model: Msttr, start: typing.Any, segments: typing.Any, speed: typing.SupportsFloat | typing.SupportsIndex = 4.0, initial_speed: typing.SupportsFloat | typing.SupportsIndex = 4.0, transition_length: typing.SupportsFloat | typing.SupportsIndex = 0.0, stop_at_end: bool = True, run_out_time: typing.SupportsFloat | typing.SupportsIndex = 20.0, grid_step: typing.SupportsFloat | typing.SupportsIndex = 0.01, substeps: typing.SupportsInt | typing.SupportsIndex = 2, steering_rate_fraction: typing.SupportsFloat | typing.SupportsIndex = 0.5, accel_fraction: typing.SupportsFloat | typing.SupportsIndex = 0.5, jerk_fraction: typing.SupportsFloat | typing.SupportsIndex = 0.5) -> ReferenceMsttr:
    """
    Plans a reference for `model` (Msttr or Ssttr): start = [x, y, heading], segments = [{'line': 30}, {'arc_radius': 15, 'turn_deg': 90}, ...]. Raises ValueError naming the key.
    """
@typing.overload
def Reference(model: Ssttr, start: typing.Any, segments: typing.Any, speed: typing.SupportsFloat | typing.SupportsIndex = 4.0, initial_speed: typing.SupportsFloat | typing.SupportsIndex = 4.0, transition_length: typing.SupportsFloat | typing.SupportsIndex = 0.0, stop_at_end: bool = True, run_out_time: typing.SupportsFloat | typing.SupportsIndex = 20.0, grid_step: typing.SupportsFloat | typing.SupportsIndex = 0.01, substeps: typing.SupportsInt | typing.SupportsIndex = 2, steering_rate_fraction: typing.SupportsFloat | typing.SupportsIndex = 0.5, accel_fraction: typing.SupportsFloat | typing.SupportsIndex = 0.5, jerk_fraction: typing.SupportsFloat | typing.SupportsIndex = 0.5) -> ReferenceSsttr:
    """
    Plans a reference for `model` (Msttr or Ssttr): start = [x, y, heading], segments = [{'line': 30}, {'arc_radius': 15, 'turn_deg': 90}, ...]. Raises ValueError naming the key.
    """
@typing.overload
def SafetyFilter(model: Msttr, config: typing.Any = None) -> SafetyFilterMsttr:
    """
    SafetyFilter(model, config=None): the multi-CBF safety filter for an Msttr or Ssttr (config None = the
    default configuration of the model, its own boxes covered). Capacity: 32 obstacles. Warns (GainWarning)
    when a gain polynomial has roots that are not real and negative. Raises ValueError naming a bad key, or
    the body, box and corner that points leave outside their discs.
    """
@typing.overload
def SafetyFilter(model: Ssttr, config: typing.Any = None) -> SafetyFilterSsttr:
    """
    SafetyFilter(model, config=None): the multi-CBF safety filter for an Msttr or Ssttr (config None = the
    default configuration of the model, its own boxes covered). Capacity: 32 obstacles. Warns (GainWarning)
    when a gain polynomial has roots that are not real and negative. Raises ValueError naming a bad key, or
    the body, box and corner that points leave outside their discs.
    """
def backup_outcome_names() -> list[str]:
    """
    What the backup check did at a step, by its index in a log's `backup` column.
    """
def benchmark_qp(problems: list, repeats: typing.SupportsInt | typing.SupportsIndex = 1, warm_start: bool = False, reuse_factorization: bool = False, max_iterations: typing.SupportsInt | typing.SupportsIndex = 200, tolerance: typing.SupportsFloat | typing.SupportsIndex = 1e-09) -> dict:
    """
    Time QpSolver::solve in C++ (steady clock) over a list of problems given as dicts with keys H, g, lb, ub, C, l, u. Returns a dict: times_us, iterations, status (arrays), max_vars, max_rows.
    """
@typing.overload
def body_corners(model: Msttr, x: typing.Any, body: Body) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 2]"]:
    """
    Corners of the body's footprint at state x, shape (4, 2), counter-clockwise from front-left.
    """
@typing.overload
def body_corners(model: Ssttr, x: typing.Any, body: Body) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 2]"]:
    """
    Corners of the body's footprint at state x, shape (4, 2), counter-clockwise from front-left.
    """
@typing.overload
def clearance(model: Msttr, x: typing.Any, body: Body, obstacle: Obstacle) -> float:
    """
    Signed distance [m] between the body's footprint at state x and the obstacle (< 0: overlap).
    """
@typing.overload
def clearance(model: Ssttr, x: typing.Any, body: Body, obstacle: Obstacle) -> float:
    """
    Signed distance [m] between the body's footprint at state x and the obstacle (< 0: overlap).
    """
def controller_status_names() -> list[str]:
    ...
def covering_disc_count(footprint: Footprint, tolerance: typing.SupportsFloat | typing.SupportsIndex) -> int:
    """
    The fewest equal discs whose covering radius is <= (1 + tolerance) x half the width.
    """
@typing.overload
def default_safety_config(model: Msttr) -> SafetyFilterConfig:
    """
    The default multi-CBF configuration for the MSTTR: the model's own boxes covered by equal discs (the
    footprint covering), gains per relative degree (tractor [1, 2] off its axle, trailer [4, 4]), the speed
    term where a row cannot brake, the state limits.
    """
@typing.overload
def default_safety_config(model: Ssttr) -> SafetyFilterConfig:
    """
    The default multi-CBF configuration for the SSTTR: the model's own boxes covered by equal discs, gains
    per relative degree (tractor [1] off its axle, trailer [0.5, 0.5]), the speed term, the psi and v limits.
    """
def default_tractor_footprint() -> Footprint:
    ...
def default_trailer_footprint() -> Footprint:
    ...
def ecbf_config(model: Ssttr) -> SafetyFilterConfig:
    """
    The paper's ECBF baseline for the SSTTR: one tractor barrier (rho 3.6 m), coefficients K'1 = [1, 2];
    the trailer is not protected.
    """
def filter_points(scenario: Scenario, model: typing.Any = None, scheme: typing.Any = None) -> list[tuple]:
    """
    The barrier points the safety filter of a scenario keeps clear for its model and scheme (or the ones
    given): [(body, offset [m], clearance rho [m], speed_weight gamma [s^2])], the filter's own
    configuration (the ECBF's one tractor disc, no points for scheme none).
    """
def find_scenario(name_or_path: str, extra_dirs: collections.abc.Sequence[str] = []) -> str:
    """
    The file a scenario argument means (a file, or a shipped name looked up in extra_dirs first, then scenario_dirs()); raises ScenarioError listing the shipped names for an unknown one.
    """
def footprint_corners(pose: Pose2, footprint: Footprint) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 2]"]:
    """
    Corners of the footprint rectangle at pose, shape (4, 2), counter-clockwise from front-left.
    """
def footprint_covering(footprint: Footprint, n: typing.SupportsInt | typing.SupportsIndex) -> list[tuple[float, float]]:
    """
    n equal discs on the body's axis that cover the footprint: [(offset ahead of the reference point, radius)].
    """
@typing.overload
def integrate(model: Msttr, x: typing.Any, u: typing.Any, duration: typing.SupportsFloat | typing.SupportsIndex, substep: typing.SupportsFloat | typing.SupportsIndex, max_substeps: typing.SupportsInt | typing.SupportsIndex = 100000) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[8, 1]"]:
    """
    The state after `duration` seconds with u held, in RK4 steps of `substep` (the last one shortened so that the steps add up to duration exactly).
    """
@typing.overload
def integrate(model: Ssttr, x: typing.Any, u: typing.Any, duration: typing.SupportsFloat | typing.SupportsIndex, substep: typing.SupportsFloat | typing.SupportsIndex, max_substeps: typing.SupportsInt | typing.SupportsIndex = 100000) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[5, 1]"]:
    """
    The state after `duration` seconds with u held, in RK4 steps of `substep` (the last one shortened so that the steps add up to duration exactly).
    """
def judge_trajectory(scenario: Scenario, model: ModelKind, t: typing.Any, x: typing.Any, obstacles: typing.Any) -> dict:
    """
    Judges a recorded trajectory as the simulator judges its own: t (K,) [s], x (K, nx), obstacles
    (K, no, 5) [x, y, radius, vx, vy] at each t (discs), or K lists of no Obstacles (any shape). Returns a dict with the Run's judged fields (x_ref,
    poses, barrier, barrier_names, clearance, clearance_per_obstacle, obstacles, reference_path, ...).
    """
def lcm_obstacle_shapes(data: bytes) -> list[Obstacle]:
    """
    The obstacles of an obstacle_shapes_t message (its bytes as LCM delivers them), checked as
    mcbf-controller checks them (mcbf::lcm_io::read_obstacle_shapes); raises ValueError with the
    daemon's reason and words ("invalid_shape: obstacles[1].vertices[2]: ...") when it would refuse them.
    """
def lcm_obstacles(data: bytes) -> list[Obstacle]:
    """
    The discs of an obstacles_t message (its bytes as LCM delivers them), with their declared errors,
    checked as mcbf-controller checks them (mcbf::lcm_io::read_obstacles); raises ValueError with the
    daemon's reason and words ("non_finite: x[2] = nan: expected a finite number") when it would refuse them.
    """
def lcm_wire_problem(type_name: str, data: bytes) -> typing.Any:
    """
    None when `data` is exactly one well-formed message of the type (fingerprint, every count >= 0 and
    within the bytes, strings NUL-terminated UTF-8, nothing left over), else why not, naming the field
    and the byte: the check mcbf-controller and mcbf-plant make (mcbf::lcm_io::decode).
    """
@typing.overload
def linearize(model: Msttr, x_r: typing.Any, u_r: typing.Any, ts: typing.SupportsFloat | typing.SupportsIndex) -> MsttrDiscreteLtv:
    """
    The discrete LTV model of paper eq. (26_3) about (x_r, u_r) with sample time ts: A = I + dF/dx ts, B = dF/du ts, c = (F - dF/dx x_r - dF/du u_r) ts.
    """
@typing.overload
def linearize(model: Ssttr, x_r: typing.Any, u_r: typing.Any, ts: typing.SupportsFloat | typing.SupportsIndex) -> SsttrDiscreteLtv:
    """
    The discrete LTV model of paper eq. (26_3) about (x_r, u_r) with sample time ts: A = I + dF/dx ts, B = dF/du ts, c = (F - dF/dx x_r - dF/du u_r) ts.
    """
def load_scenario(path: str) -> Scenario:
    """
    Reads and validates a scenario file (or a shipped name); raises ScenarioError naming the file, key and problem.
    """
@typing.overload
def min_clearance(model: Msttr, x: typing.Any, obstacles: collections.abc.Sequence[Obstacle]) -> MinClearance:
    """
    The closest (body, obstacle) pair at state x: MinClearance(distance, body, obstacle index).
    """
@typing.overload
def min_clearance(model: Ssttr, x: typing.Any, obstacles: collections.abc.Sequence[Obstacle]) -> MinClearance:
    """
    The closest (body, obstacle) pair at state x: MinClearance(distance, body, obstacle index).
    """
@typing.overload
def paper_safety_config(model: Msttr) -> SafetyFilterConfig:
    """
    The paper's multi-CBF configuration for the MSTTR: the rear axles at rho 3.6 m (nested [1, 2, 2]) and
    2.0 m (nested [4, 4]), the state limits. Its discs cover only small boxes: SafetyFilter refuses it for a
    model whose boxes stick out of them.
    """
@typing.overload
def paper_safety_config(model: Ssttr) -> SafetyFilterConfig:
    """
    The paper's multi-CBF configuration for the SSTTR (tractor nested [1, 2], trailer [4, 4], psi and v limits).
    """
def parse_scenario(text: str, source: str = '<string>') -> Scenario:
    """
    Parses scenario TOML text; `source` names it in error messages.
    """
@typing.overload
def point_barrier_derivatives(model: Msttr, x: typing.Any, obstacle: Obstacle, body: Body, offset: typing.SupportsFloat | typing.SupportsIndex = 0.0, clearance: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> dict:
    """
    h = |p - o|^2 - (clearance + radius)^2 for a body point and a (moving) obstacle, differentiated by the
    Taylor/dual AD: dict(degree=r found by AD, derivatives=[h, h', ..., L_f^r h] along the drift,
    lg_lf=L_g L_f^(r-1) h (per affine input), leak=max |dh^(j)/dw| for j < r).
    """
@typing.overload
def point_barrier_derivatives(model: Ssttr, x: typing.Any, obstacle: Obstacle, body: Body, offset: typing.SupportsFloat | typing.SupportsIndex = 0.0, clearance: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> dict:
    """
    h = |p - o|^2 - (clearance + radius)^2 for a body point and a (moving) obstacle, differentiated by the
    Taylor/dual AD: dict(degree=r found by AD, derivatives=[h, h', ..., L_f^r h] along the drift,
    lg_lf=L_g L_f^(r-1) h (per affine input), leak=max |dh^(j)/dw| for j < r).
    """
@typing.overload
def rk4_step(model: Msttr, x: typing.Any, u: typing.Any, dt: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[8, 1]"]:
    """
    One RK4 step of dt seconds with the physical input u held; returns the next state.
    """
@typing.overload
def rk4_step(model: Ssttr, x: typing.Any, u: typing.Any, dt: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[5, 1]"]:
    """
    One RK4 step of dt seconds with the physical input u held; returns the next state.
    """
def scenario_dirs(extra_dirs: collections.abc.Sequence[str] = []) -> list[str]:
    """
    The folders searched for shipped scenarios, in order (those that exist).
    """
def scenario_to_toml(scenario: Scenario) -> str:
    """
    The scenario as TOML with every key written out.
    """
def shipped_scenarios(extra_dirs: collections.abc.Sequence[str] = []) -> list[str]:
    """
    Names of the shipped scenarios in extra_dirs and scenario_dirs(), sorted.
    """
@typing.overload
def signed_distance(pose: Pose2, footprint: Footprint, obstacle: Obstacle) -> float:
    """
    Signed distance [m] between the footprint rectangle at pose and the obstacle (as observed): > 0 apart, < 0 overlap (minus the penetration depth, the shortest translation that separates them).
    """
@typing.overload
def signed_distance(pose: Pose2, footprint: Footprint, point: typing.Any) -> float:
    """
    Signed distance [m] from a point [x, y] to the footprint rectangle at pose (< 0 inside).
    """
def simulate(scenario: Scenario, model: ModelKind, scheme: SafetyScheme) -> dict:
    """
    Simulates a scenario in closed loop (controller + RK4 plant at the scenario's sub-step; the plant,
    sensing and actuation of its [plant], [sensing], [actuation] tables) and returns
    the log as a dict of numpy arrays (see mcbf.simulation.simulate for the Run built from it).
    """
def solve_qp(H: typing.Any, g: typing.Any, lb: typing.Any = None, ub: typing.Any = None, C: typing.Any = None, l: typing.Any = None, u: typing.Any = None, max_iterations: typing.SupportsInt | typing.SupportsIndex = 200, tolerance: typing.SupportsFloat | typing.SupportsIndex = 1e-09) -> QpResult:
    """
    Solve min 1/2 x^T H x + g^T x s.t. lb <= x <= ub, l <= C x <= u (Goldfarb-Idnani, cold start).
    """
@typing.overload
def state_limit_derivatives(model: Msttr, x: typing.Any, index: typing.SupportsInt | typing.SupportsIndex, limit: typing.SupportsFloat | typing.SupportsIndex, upper: bool = True) -> dict:
    """
    h = limit - x[index] (upper) or x[index] + limit (lower), differentiated like point_barrier_derivatives.
    """
@typing.overload
def state_limit_derivatives(model: Ssttr, x: typing.Any, index: typing.SupportsInt | typing.SupportsIndex, limit: typing.SupportsFloat | typing.SupportsIndex, upper: bool = True) -> dict:
    """
    h = limit - x[index] (upper) or x[index] + limit (lower), differentiated like point_barrier_derivatives.
    """
def stop_distance(v: typing.SupportsFloat | typing.SupportsIndex, a: typing.SupportsFloat | typing.SupportsIndex, period: typing.SupportsFloat | typing.SupportsIndex = 0.2, jerk_max: typing.SupportsFloat | typing.SupportsIndex = 2.5, accel_max: typing.SupportsFloat | typing.SupportsIndex = 1.0) -> float:
    """
    The distance [m] the jerk-limited stop still travels from (v, a), signed along v.
    """
def stop_jerk(v: typing.SupportsFloat | typing.SupportsIndex, a: typing.SupportsFloat | typing.SupportsIndex, period: typing.SupportsFloat | typing.SupportsIndex = 0.2, jerk_max: typing.SupportsFloat | typing.SupportsIndex = 2.5, accel_max: typing.SupportsFloat | typing.SupportsIndex = 1.0) -> float:
    """
    The jerk-limited stop's jerk for the period at (v, a): the fastest stop within |J| <= jerk_max,
    |a| <= accel_max, jerk held per period, that never reverses and ends at v = a = 0 (cbf/stop_law.hpp).
    """
def substep_count(duration: typing.SupportsFloat | typing.SupportsIndex, substep: typing.SupportsFloat | typing.SupportsIndex, max_substeps: typing.SupportsInt | typing.SupportsIndex = 100000) -> int:
    """
    How many RK4 steps integrate() takes (-1: more than max_substeps).
    """
def toml_dumps(doc: dict) -> str:
    """
    A dict as TOML text, numbers in their shortest exact form, keys in the order of docs/scenario-format.md.
    """
def toml_loads(text: str, source: str = '<string>') -> typing.Any:
    """
    TOML text to a dict with toml++ (the scenario parser's reader); syntax errors raise ScenarioError.
    """
def uncovered_point(footprint: Footprint, discs: collections.abc.Sequence[tuple[typing.SupportsFloat | typing.SupportsIndex, typing.SupportsFloat | typing.SupportsIndex]]) -> typing.Any:
    """
    None when the discs [(offset, radius)] on the body's axis cover the footprint (exact), else (along, across, description) of a boundary point in the body frame that no disc contains.
    """
__version__: str = '0.1.0'
