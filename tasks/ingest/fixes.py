"""SOG and COG derived from consecutive position fixes, for sources that report positions only."""

import polars as pl

from models.geodesy import EARTH_RADIUS_M, KNOT_MPS


def _haversine_m(lat1: pl.Expr, lon1: pl.Expr, lat2: pl.Expr, lon2: pl.Expr) -> pl.Expr:
    phi1, phi2 = lat1.radians(), lat2.radians()
    dphi, dlmb = phi2 - phi1, (lon2 - lon1).radians()
    a = (dphi / 2).sin() ** 2 + phi1.cos() * phi2.cos() * (dlmb / 2).sin() ** 2
    return 2 * EARTH_RADIUS_M * a.sqrt().arcsin()


def _bearing_deg(lat1: pl.Expr, lon1: pl.Expr, lat2: pl.Expr, lon2: pl.Expr) -> pl.Expr:
    phi1, phi2, dlmb = lat1.radians(), lat2.radians(), (lon2 - lon1).radians()
    y = dlmb.sin() * phi2.cos()
    x = phi1.cos() * phi2.sin() - phi1.sin() * phi2.cos() * dlmb.cos()
    return pl.arctan2(y, x).degrees() % 360.0


def _step(shift: int, max_gap_s: float) -> tuple[pl.Expr, pl.Expr, pl.Expr]:
    """Usable flag, SOG (kn) and COG (deg) of the move from the fix `shift` rows away."""
    here = (pl.col("lat"), pl.col("lon"))
    there = tuple(pl.col(c).shift(shift).over("mmsi") for c in ("lat", "lon"))
    start, end = (there, here) if shift > 0 else (here, there)
    seconds = (pl.col("ts") - pl.col("ts").shift(shift).over("mmsi")).dt.total_microseconds() / 1e6
    seconds = seconds.abs()
    usable = ((seconds > 0) & (seconds <= max_gap_s)).fill_null(False)
    sog_kn = _haversine_m(*start, *end) / seconds / KNOT_MPS
    return usable, sog_kn, _bearing_deg(*start, *end)


def derive_kinematics(frame: pl.DataFrame, max_gap_s: float) -> pl.DataFrame:
    """Fill `sog_kn`/`cog_deg` from the fix before (else after), within `max_gap_s`; flag them."""
    back_ok, back_sog, back_cog = _step(1, max_gap_s)
    fwd_ok, fwd_sog, fwd_cog = _step(-1, max_gap_s)
    sog = pl.when(back_ok).then(back_sog).when(fwd_ok).then(fwd_sog).otherwise(None)
    cog = pl.when(back_ok).then(back_cog).when(fwd_ok).then(fwd_cog).otherwise(None)
    return frame.sort("mmsi", "ts").with_columns(
        sog.alias("sog_kn"), cog.alias("cog_deg"), pl.lit(True).alias("kinematics_derived")
    )
