"""Units and geodesy for every stage: Earth radius, knots, great-circle distance, tangent plane."""

import numpy as np

EARTH_RADIUS_M = 6_371_000.0
KNOT_MPS = 1852.0 / 3600.0  # one knot in metres per second
KNOTS_PER_MPS = 3600.0 / 1852.0


def haversine_m(
    lat1: np.ndarray, lon1: np.ndarray, lat2: np.ndarray, lon2: np.ndarray
) -> np.ndarray:
    """Great-circle distance in metres between points given in degrees (broadcasting)."""
    p1, p2 = np.radians(lat1), np.radians(lat2)
    a = (
        np.sin((p2 - p1) / 2) ** 2
        + np.cos(p1) * np.cos(p2) * np.sin(np.radians(lon2 - lon1) / 2) ** 2
    )
    return 2 * EARTH_RADIUS_M * np.arcsin(np.sqrt(np.clip(a, 0.0, 1.0)))


def to_local_m(
    lat: np.ndarray, lon: np.ndarray, lat0: np.ndarray, lon0: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Metres north and east of (lat0, lon0): azimuthal equidistant, so distances from it are exact.

    The inverse is `from_local_m`; the round trip is exact to float64 rounding (nanometres at
    50 km, any latitude short of the poles).
    """
    p0, p1 = np.radians(lat0), np.radians(lat)
    dlon = np.radians(lon - lon0)
    distance = haversine_m(lat0, lon0, lat, lon)
    bearing = np.arctan2(
        np.sin(dlon) * np.cos(p1), np.cos(p0) * np.sin(p1) - np.sin(p0) * np.cos(p1) * np.cos(dlon)
    )
    return distance * np.cos(bearing), distance * np.sin(bearing)


def from_local_m(
    north: np.ndarray, east: np.ndarray, lat0: np.ndarray, lon0: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Latitude and longitude (degrees) of points given in metres north and east of (lat0, lon0)."""
    p0 = np.radians(lat0)
    delta = np.hypot(north, east) / EARTH_RADIUS_M
    bearing = np.arctan2(east, north)
    p1 = np.arcsin(np.sin(p0) * np.cos(delta) + np.cos(p0) * np.sin(delta) * np.cos(bearing))
    dlon = np.arctan2(
        np.sin(bearing) * np.sin(delta) * np.cos(p0), np.cos(delta) - np.sin(p0) * np.sin(p1)
    )
    lon = np.degrees(np.radians(lon0) + dlon)
    return np.degrees(p1), (lon + 180.0) % 360.0 - 180.0
