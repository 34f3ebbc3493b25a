"""Windows as seen from their last observed position: metres, course frames and CV offsets."""

import numpy as np

from models.geodesy import EARTH_RADIUS_M, to_local_m

LAT, LON, SOG, COG, ACCEL, COG_RATE = range(6)
FRAMES = ("north_east", "course")
BASE_FEATURES = {
    "north_east": (
        "north_m",
        "east_m",
        "sog_mps",
        "cog_sin",
        "cog_cos",
        "accel_mps2",
        "cog_rate_dps",
    ),
    "course": (
        "along_m",
        "across_m",
        "sog_mps",
        "dcog_sin",
        "dcog_cos",
        "accel_mps2",
        "cog_rate_dps",
    ),
}
STEP_FEATURES = {
    "north_east": ("step_north_m", "step_east_m"),
    "course": ("step_along_m", "step_across_m"),
}
POSITION_FEATURES = {
    "north_east": ("lat", "lon"),
    "course": ("lat", "lon", "cog_sin", "cog_cos"),
}


def all_features(frame: str) -> tuple[str, ...]:
    """Every relative input feature of a frame, in the column order of `relative_inputs`."""
    return BASE_FEATURES[frame] + STEP_FEATURES[frame] + POSITION_FEATURES[frame]


def feature_names(frame: str, step_inputs: bool, position_inputs: bool) -> tuple[str, ...]:
    """The model's input features for relative targets, in column order."""
    steps = STEP_FEATURES[frame] if step_inputs else ()
    return BASE_FEATURES[frame] + steps + (POSITION_FEATURES[frame] if position_inputs else ())


def local_m(raw: np.ndarray, origin: np.ndarray) -> np.ndarray:
    """Positions of `raw` (B, T, ≥2) as metres north/east of `origin` (B, ≥2): (B, T, 2)."""
    lat0, lon0 = origin[:, None, LAT], origin[:, None, LON]
    north, east = to_local_m(raw[..., LAT], raw[..., LON], lat0, lon0)
    return np.stack([north, east], axis=-1)


def to_frame(north_east: np.ndarray, cog_deg: np.ndarray, frame: str) -> np.ndarray:
    """(B, T, 2) north/east metres into `frame`: `course` is along / across (to starboard)."""
    if frame == "north_east":
        return north_east
    psi = np.radians(cog_deg)[:, None]
    n, e = north_east[..., 0], north_east[..., 1]
    return np.stack([n * np.cos(psi) + e * np.sin(psi), e * np.cos(psi) - n * np.sin(psi)], -1)


def from_frame(vectors: np.ndarray, cog_deg: np.ndarray, frame: str) -> np.ndarray:
    """The inverse of `to_frame`: (B, T, 2) in `frame` back to north/east metres."""
    if frame == "north_east":
        return vectors
    psi = np.radians(cog_deg)[:, None]
    a, c = vectors[..., 0], vectors[..., 1]
    return np.stack([a * np.cos(psi) - c * np.sin(psi), a * np.sin(psi) + c * np.cos(psi)], -1)


def cv_positions_deg(origin: np.ndarray, horizon: int, step_s: float) -> np.ndarray:
    """`models.baselines.constant_velocity` in numpy, so preparing needs no torch: positions
    (B, H, 2) in degrees along the rhumb line of the last course at the last speed, in float64
    whatever `origin` holds (in float32 the rhumb line's stretch loses most of its digits)."""
    origin = np.asarray(origin, dtype=np.float64)
    phi0, lmb0 = np.radians(origin[:, LAT : LAT + 1]), np.radians(origin[:, LON : LON + 1])
    theta = np.radians(origin[:, COG : COG + 1])
    steps = np.arange(1, horizon + 1, dtype=np.float64)
    delta = origin[:, SOG : SOG + 1] * steps * step_s / EARTH_RADIUS_M  # (B, H) angular distance
    phi = phi0 + delta * np.cos(theta)
    stretch = np.log(np.tan(np.pi / 4 + phi / 2) / np.tan(np.pi / 4 + phi0 / 2))
    flat = np.abs(stretch) < 1e-12  # due east or west: the ratio below is 0/0, its limit cos φ0
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(flat, np.cos(phi0), (phi - phi0) / np.where(flat, 1.0, stretch))
    lmb = lmb0 + delta * np.sin(theta) / ratio
    return np.degrees(np.stack([phi, lmb], axis=-1))


def cv_offsets_m(origin: np.ndarray, horizon: int, step_s: float) -> np.ndarray:
    """The constant-velocity extrapolation from the last state, in metres north/east: (B, H, 2)."""
    return local_m(cv_positions_deg(origin, horizon, step_s), origin)


def relative_inputs(
    raw_in: np.ndarray, frame: str, north_east: np.ndarray | None = None
) -> np.ndarray:
    """Every relative input feature (B, W_in, 11 or 13) of raw input steps (B, W_in, 6);
    `north_east` is `local_m(raw_in, raw_in[:, -1])` when the caller already has it."""
    origin = raw_in[:, -1]
    cog = np.radians(raw_in[..., COG])
    turned = cog - np.radians(origin[:, None, COG]) if frame == "course" else cog
    north_east = local_m(raw_in, origin) if north_east is None else north_east
    positions = to_frame(north_east, origin[:, COG], frame)  # (B, W_in, 2)
    columns = [
        positions,
        raw_in[..., SOG : SOG + 1],
        np.sin(turned)[..., None],
        np.cos(turned)[..., None],
        raw_in[..., ACCEL : COG_RATE + 1],
        np.diff(positions, axis=1, prepend=positions[:, :1]),  # the first step moved 0
        raw_in[..., LAT : LON + 1],
    ]
    if frame == "course":
        columns += [np.sin(cog)[..., None], np.cos(cog)[..., None]]
    return np.concatenate(columns, axis=-1)


def target_m(target: str, raw: np.ndarray, input_steps: int, step_s: float) -> np.ndarray:
    """The `offset` or `residual` target in north/east metres (B, H, 2) of raw windows."""
    offset = local_m(raw[:, input_steps:], raw[:, input_steps - 1])
    return offset if target == "offset" else residual_m(offset, raw, input_steps, step_s)


def residual_m(offset: np.ndarray, raw: np.ndarray, input_steps: int, step_s: float) -> np.ndarray:
    """The residual target (B, H, 2) from the offset one: what constant velocity leaves."""
    return offset - cv_offsets_m(raw[:, input_steps - 1], offset.shape[1], step_s)
