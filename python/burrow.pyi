# Type stub of the `burrow` module (python/burrow_module.cc and the files python/bindings.h
# names); tests/python/test_burrow.py checks that it names what the module has.
from os import PathLike
from typing import Any, Callable, Dict, Iterator, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

default_resolution: float

_Path = Union[str, PathLike[str]]

class ElevationMap:
    def __init__(
        self,
        resolution: float = 0.075,
        storage: str = "tiled",
        window_half_extent: Optional[float] = None,
        conflict_sigmas: float = 3.0,
        timing_clock: str = "wall",
        robot: Optional[str] = None,
    ) -> None: ...
    def integrate(
        self,
        points: npt.NDArray[Union[np.float32, np.float64]],
        sensor_pose: npt.NDArray[np.float64],
        robot_xy: Optional[Tuple[float, float]] = None,
        time: Optional[float] = None,
    ) -> None: ...
    def heights(
        self, region: Optional[Tuple[float, float, float, float]] = None
    ) -> Tuple[npt.NDArray[np.float32], Tuple[float, float]]: ...
    def variances(
        self, region: Optional[Tuple[float, float, float, float]] = None
    ) -> Tuple[npt.NDArray[np.float32], Tuple[float, float]]: ...
    @property
    def known_cells(self) -> int: ...
    @property
    def memory_bytes(self) -> int: ...
    @property
    def checksum(self) -> int: ...
    @property
    def storage(self) -> str: ...
    @property
    def resolution(self) -> float: ...
    @property
    def clouds(self) -> int: ...
    @property
    def last_timings(self) -> Dict[str, float]: ...
    def save(self, path: _Path) -> int: ...

def load(
    path: _Path,
    storage: str = "tiled",
    window_half_extent: Optional[float] = None,
    conflict_sigmas: float = 3.0,
    robot: Optional[str] = None,
) -> ElevationMap: ...

# burrow.costmap's and burrow.plan's dicts (python/terrain.cc).
_Layers = Dict[str, Any]  # traversable, grown, distance, cost, frontiers: arrays; clusters: list
_PlanResult = Dict[str, Any]  # found, cost, length_m, expansions, path, path_xy

def costmap(
    heights: npt.NDArray[np.floating[Any]],
    resolution: float,
    *,
    g_max: Optional[float] = None,
    robot_radius: Optional[float] = None,
    cost_weight: Optional[float] = None,
    influence: Optional[float] = None,
    cluster_size: Optional[int] = None,
    frontier_min_cells: Optional[int] = None,
    robot: Optional[str] = None,
) -> _Layers: ...
def plan(
    heights: npt.NDArray[np.floating[Any]],
    resolution: float,
    start: Tuple[int, int],
    goal: Tuple[int, int],
    *,
    origin: Tuple[float, float] = (0.0, 0.0),
    g_max: Optional[float] = None,
    robot_radius: Optional[float] = None,
    cost_weight: Optional[float] = None,
    influence: Optional[float] = None,
    max_expansions: Optional[int] = None,
    robot: Optional[str] = None,
) -> _PlanResult: ...

# Recorded data (python/recording.cc).
_Frame = Tuple[npt.NDArray[np.float32], npt.NDArray[np.float64], float]

class Recording:
    def __iter__(self) -> Iterator[_Frame]: ...
    def __next__(self) -> _Frame: ...
    def __len__(self) -> int: ...
    @property
    def frames(self) -> int: ...
    @property
    def description(self) -> str: ...
    @property
    def intrinsics(self) -> Optional[Dict[str, float]]: ...

def read_cloud(path: _Path, format: Optional[str] = None) -> npt.NDArray[np.float32]: ...
def read_pcd(path: _Path) -> npt.NDArray[np.float32]: ...
def read_ply(path: _Path) -> npt.NDArray[np.float32]: ...
def read_xyz(path: _Path) -> npt.NDArray[np.float32]: ...
def read_poses(path: _Path) -> Tuple[List[str], npt.NDArray[np.float64]]: ...
def read_cloud_folder(folder: _Path, poses: _Path, up: str = "+z") -> Recording: ...
def read_depth_folder(
    folder: _Path,
    depth_scale: float = 1000.0,
    max_depth: float = 10.0,
    pixel_stride: int = 1,
    up: str = "+z",
) -> Recording: ...

# Simulated missions (python/mission.cc): the report is report.json's content.
def explore(
    world: str = "demo_tunnel",
    robot: str = "wheeled",
    *,
    storage: str = "tiled",
    seed: int = 1,
    max_sim_time: float = 3600.0,
    out: Optional[_Path] = None,
    strategy: Optional[str] = None,
    smooth_paths: Optional[bool] = None,
    tour_close_looks: Optional[int] = None,
    early_decision: Optional[float] = None,
    lookahead: Optional[float] = None,
    two_way: bool = False,
    tour_price_turns: bool = False,
    perfect_localization: bool = False,
    drift_seed: Optional[int] = None,
    drift_scale: float = 1.0,
    conflict_sigmas: float = 3.0,
    g_max: Optional[float] = None,
    robot_radius: Optional[float] = None,
    approach_radius: Optional[float] = None,
    approach_wide_radius: Optional[float] = None,
    frontier_min_cells: Optional[int] = None,
    travel_min_cells: Optional[int] = None,
    local_only: bool = False,
    start: Optional[Sequence[float]] = None,
    up: str = "auto",
    resolution: float = 0.075,
    autosave_period: float = 0.0,
    resume: Optional[_Path] = None,
    progress: Optional[Callable[[Dict[str, float]], None]] = None,
) -> Dict[str, Any]: ...

# The 3D occupancy map (python/map3d.cc, docs/map3d.md).
class OccupancyMap3D:
    def __init__(self, resolution: float = 0.1, max_range: float = -1.0) -> None: ...
    def insert(
        self,
        points: npt.NDArray[Union[np.float32, np.float64]],
        origin: Sequence[float],
    ) -> Dict[str, int]: ...
    def log_odds(self, x: float, y: float, z: float) -> Optional[float]: ...
    def occupied(self, x: float, y: float, z: float) -> Optional[bool]: ...
    def surfaces(
        self, lo: Sequence[float], hi: Sequence[float], clearance: float
    ) -> npt.NDArray[np.int32]: ...
    def voxels(self) -> Tuple[npt.NDArray[np.int32], npt.NDArray[np.float32]]: ...
    @property
    def resolution(self) -> float: ...
    @property
    def known_voxels(self) -> int: ...
    @property
    def memory_bytes(self) -> int: ...
    @property
    def checksum(self) -> int: ...
    def save(self, path: _Path) -> int: ...
    def export_octomap(self, path: _Path) -> Dict[str, int]: ...

def load_map3d(path: _Path) -> OccupancyMap3D: ...
