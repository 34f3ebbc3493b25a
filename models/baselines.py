"""Baselines with no training: stationary, constant velocity and CTRA dead reckoning."""

import math

import torch

from models.geodesy import EARTH_RADIUS_M
from models.physics import ACCEL, COG, COG_RATE, LAT, LON, SOG

CTRA_SUBSTEPS = 12


def stationary(state: torch.Tensor, horizon: int, dt: float) -> torch.Tensor:
    """Positions (B, H, 2) in degrees: the vessel stays at its last observed position."""
    return state[:, None, LAT : LON + 1].expand(-1, horizon, -1).clone()


def constant_velocity(state: torch.Tensor, horizon: int, dt: float) -> torch.Tensor:
    """Positions (B, H, 2) in degrees along the rhumb line of the last course at the last speed."""
    phi0, lmb0 = torch.deg2rad(state[:, LAT : LAT + 1]), torch.deg2rad(state[:, LON : LON + 1])
    theta = torch.deg2rad(state[:, COG : COG + 1])
    steps = torch.arange(1, horizon + 1, dtype=state.dtype, device=state.device)
    delta = state[:, SOG : SOG + 1] * steps * dt / EARTH_RADIUS_M  # (B, H) angular distance
    phi = phi0 + delta * torch.cos(theta)
    stretch = torch.log(torch.tan(math.pi / 4 + phi / 2) / torch.tan(math.pi / 4 + phi0 / 2))
    flat = stretch.abs() < 1e-12  # due east or west: the ratio below is 0/0, its limit cos φ0
    ratio = torch.where(
        flat, torch.cos(phi0).expand_as(phi), (phi - phi0) / torch.where(flat, 1.0, stretch)
    )
    lmb = lmb0 + delta * torch.sin(theta) / ratio
    return torch.rad2deg(torch.stack([phi, lmb], dim=-1))


def _rates(
    t: torch.Tensor, lat: torch.Tensor, state: torch.Tensor
) -> tuple[torch.Tensor, torch.Tensor]:
    """dlat/dt, dlon/dt (rad/s) at elapsed time t with v = v0 + a t (≥ 0) and ψ = ψ0 + ψ̇ t."""
    v = torch.clamp(state[:, SOG] + state[:, ACCEL] * t, min=0.0)
    psi = torch.deg2rad(state[:, COG] + state[:, COG_RATE] * t)
    return v * torch.cos(psi) / EARTH_RADIUS_M, v * torch.sin(psi) / (
        EARTH_RADIUS_M * torch.cos(lat)
    )


def ctra(
    state: torch.Tensor, horizon: int, dt: float, substeps: int = CTRA_SUBSTEPS
) -> torch.Tensor:
    """Positions (B, H, 2) in degrees under constant turn rate and acceleration (RK4 sub-steps)."""
    lat, lon = torch.deg2rad(state[:, LAT]), torch.deg2rad(state[:, LON])
    h, t, out = dt / substeps, torch.zeros_like(lat), []
    for _ in range(horizon):
        for _ in range(substeps):
            k1 = _rates(t, lat, state)
            k2 = _rates(t + h / 2, lat + h / 2 * k1[0], state)
            k3 = _rates(t + h / 2, lat + h / 2 * k2[0], state)
            k4 = _rates(t + h, lat + h * k3[0], state)
            lat = lat + h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
            lon = lon + h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
            t = t + h
        out.append(torch.stack([lat, lon], dim=-1))
    return torch.rad2deg(torch.stack(out, dim=1))


BASELINES = {"stationary": stationary, "cv": constant_velocity, "ctra": ctra}
