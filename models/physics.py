"""Finite-difference kinematic physics losses (DESIGN.md §5): expected vs predicted displacement."""

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

import torch
from torch.nn import functional as F

from models.geodesy import EARTH_RADIUS_M

DEG = 180.0 / math.pi
# Column order of the raw last observed state, as the window datasets yield it.
LAT, LON, SOG, COG, ACCEL, COG_RATE = range(6)


def _rates(
    lat: torch.Tensor, v: torch.Tensor, psi_deg: torch.Tensor
) -> tuple[torch.Tensor, torch.Tensor]:
    """f(s): dlat/dt and dlon/dt in degrees per second."""
    psi = torch.deg2rad(psi_deg)
    return v * torch.cos(psi) / EARTH_RADIUS_M * DEG, v * torch.sin(psi) / (
        EARTH_RADIUS_M * torch.cos(torch.deg2rad(lat))
    ) * DEG


def _first_order_step(
    lat: torch.Tensor,
    v: torch.Tensor,
    psi_deg: torch.Tensor,
    a: torch.Tensor,
    rate: torch.Tensor,
    dt: float,
    earth: str,
) -> tuple[torch.Tensor, torch.Tensor]:
    """Forward Euler with the Taylor midpoint of COG: one step's (Δlat, Δlon) in degrees."""
    d = (v + 0.5 * a * dt) * dt
    if earth == "small_angle":  # the differential form with distance d in place of speed
        return _rates(lat, d, psi_deg + 0.5 * rate * dt)
    psi_mid = torch.deg2rad(psi_deg + 0.5 * rate * dt)
    phi1 = torch.deg2rad(lat)
    delta = d / EARTH_RADIUS_M
    phi2 = torch.asin(
        torch.sin(phi1) * torch.cos(delta) + torch.cos(phi1) * torch.sin(delta) * torch.cos(psi_mid)
    )
    dlon = torch.atan2(
        torch.sin(psi_mid) * torch.sin(delta) * torch.cos(phi1),
        torch.cos(delta) - torch.sin(phi1) * torch.sin(phi2),
    )
    return (phi2 - phi1) * DEG, dlon * DEG


def _heun_step(
    lat: torch.Tensor,
    v: torch.Tensor,
    psi_deg: torch.Tensor,
    a: torch.Tensor,
    rate: torch.Tensor,
    dt: float,
) -> tuple[torch.Tensor, torch.Tensor]:
    """Heun predictor–corrector: one step's (Δlat, Δlon) in degrees, a and ψ̇ held over the step."""
    dlat0, dlon0 = _rates(lat, v, psi_deg)
    dlat1, dlon1 = _rates(lat + dlat0 * dt, v + a * dt, psi_deg + rate * dt)
    return 0.5 * (dlat0 + dlat1) * dt, 0.5 * (dlon0 + dlon1) * dt


def expected_displacements(
    state: torch.Tensor,
    horizon: int,
    dt: float,
    order: int,
    earth: str = "small_angle",
    kinematics: str = "hold",
) -> torch.Tensor:
    """Expected per-step displacement (B, H, 2) in degrees from the raw last state (B, 6)."""
    lat, v, psi = state[:, LAT], state[:, SOG], state[:, COG]
    a, rate = state[:, ACCEL], state[:, COG_RATE]
    steps = []
    for _ in range(horizon if kinematics == "propagate" else 1):
        if order == 1:
            dlat, dlon = _first_order_step(lat, v, psi, a, rate, dt, earth)
        else:
            dlat, dlon = _heun_step(lat, v, psi, a, rate, dt)
        steps.append(torch.stack([dlat, dlon], dim=-1))  # (B, 2)
        lat, v, psi = lat + dlat, torch.clamp(v + a * dt, min=0.0), psi + rate * dt
    stacked = torch.stack(steps, dim=1)  # (B, 1 or H, 2)
    return stacked.expand(-1, horizon, -1) if kinematics == "hold" else stacked


class LatLonScaler(Protocol):
    """Anything with per-feature `minimum` and `range`, lat and lon first (the prepared scaler)."""

    minimum: Sequence[float]
    range: Sequence[float]


@dataclass(frozen=True)
class PhysicsTargets:
    """Per window, computed once: what each predicted step must move by, in prediction units.

    For absolute targets `offsets[:, 0]` is the scaled last observed position plus the first
    expected step, and `offsets[:, i]` the i-th expected step, so the residual is
    `pred − previous pred − offsets`; relative targets start at 0, so `offsets[:, 0]` is a step.
    """

    offsets: torch.Tensor  # (B, H, 2)

    def select(self, rows: torch.Tensor, device: str = "cpu") -> "PhysicsTargets":
        """The targets of some windows, on a device."""
        return PhysicsTargets(self.offsets[rows].to(device))


def physics_targets(
    state: torch.Tensor,
    horizon: int,
    dt: float,
    order: int,
    earth: str,
    kinematics: str,
    scaler: LatLonScaler,
) -> PhysicsTargets:
    """Absolute targets: what the loss needs from observed inputs only, once per window."""
    lo = torch.tensor(scaler.minimum[:2], dtype=torch.float64)
    span = torch.tensor(scaler.range[:2], dtype=torch.float64)
    state = state.to(torch.float64)
    expected = expected_displacements(state, horizon, dt, order, earth, kinematics)  # (B, H, 2)
    offsets = expected / span  # (B, H, 2)
    offsets[:, 0] += (state[:, :2] - lo) / span
    return PhysicsTargets(offsets.float())


def displacements(pred: torch.Tensor) -> torch.Tensor:
    """Each predicted step minus the one before (the first keeps its position): (B, H, 2)."""
    return pred - F.pad(pred[:, :-1], (0, 0, 1, 0))


def scaled_residual(pred: torch.Tensor, targets: PhysicsTargets) -> torch.Tensor:
    """Predicted minus expected displacement per step, in the units of the predictions (B, H, 2)."""
    return displacements(pred) - targets.offsets


def physics_loss(pred: torch.Tensor, targets: PhysicsTargets) -> torch.Tensor:
    """L_phy = mean over batch and steps of r_x² + r_y²: the function the training loop calls.

    `pred` (B, H, 2) and `targets` are in the same units: scaled lat/lon for the paper's
    `absolute` target, metres / loss scale for `offset` and `residual` (tasks.dataset.encoding).
    """
    # 2 × the mean over batch, steps and coordinates = the mean over batch and steps of r_x² + r_y²
    return 2 * F.mse_loss(displacements(pred), targets.offsets)
