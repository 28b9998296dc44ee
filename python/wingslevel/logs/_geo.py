"""Flat-earth conversion between latitude/longitude and local north/east metres."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

EARTH_RADIUS_M = 6_378_137.0
"""Equatorial radius (WGS-84) used for the flat-earth approximation."""


def to_local_ne(
    lat_deg: ArrayLike, lon_deg: ArrayLike, lat0_deg: float, lon0_deg: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Convert geodetic coordinates to flat-earth north/east metres about a home point.

    Parameters
    ----------
    lat_deg, lon_deg : array_like
        Latitude and longitude in degrees.
    lat0_deg, lon0_deg : float
        Home latitude and longitude in degrees.

    Returns
    -------
    north, east : ndarray
        Metres north and east of home.
    """
    lat = np.asarray(lat_deg, dtype=float)
    lon = np.asarray(lon_deg, dtype=float)
    north = np.radians(lat - lat0_deg) * EARTH_RADIUS_M
    dlon = (lon - lon0_deg + 180.0) % 360.0 - 180.0
    east = np.radians(dlon) * EARTH_RADIUS_M * np.cos(np.radians(lat0_deg))
    return north, east


def to_latlon(
    north_m: ArrayLike, east_m: ArrayLike, lat0_deg: float, lon0_deg: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Inverse of :func:`to_local_ne`.

    Parameters
    ----------
    north_m, east_m : array_like
        Metres north and east of home.
    lat0_deg, lon0_deg : float
        Home latitude and longitude in degrees.

    Returns
    -------
    lat, lon : ndarray
        Latitude and longitude in degrees.
    """
    n = np.asarray(north_m, dtype=float)
    e = np.asarray(east_m, dtype=float)
    lat = lat0_deg + np.degrees(n / EARTH_RADIUS_M)
    lon = lon0_deg + np.degrees(e / (EARTH_RADIUS_M * np.cos(np.radians(lat0_deg))))
    return lat, lon
