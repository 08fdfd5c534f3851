"""Dispersion statistics: prediction intervals, tolerance bounds, landing ellipses, map export.

* Prediction interval for one future run (thesis §4.3.1, O/F and max q), normal model:
  mean ± t(n − 1, (1 + level)/2) · s · √(1 + 1/n) — not the confidence interval of the mean.
* Distribution-free tolerance bounds from order statistics (Wilks 1941): the r-th smallest of n
  runs exceeds the q-quantile with probability P(Binomial(n, q) ≤ r − 1).
* Landing ellipses (thesis §4.3.1, Fig. 4.16) from the eigen-decomposition of the sample covariance
  of the landing points. In two dimensions the kσ ellipse holds 1 − exp(−k²/2) of a bivariate
  normal — 39.35 / 86.47 / 98.89 % for 1/2/3σ, not 68.3/95.4/99.7 % — and the radius for coverage q
  is √(−2 ln(1 − q)) (χ² with 2 degrees of freedom; 2.4477σ for 95 %). With few runs the estimated
  mean and covariance make that ellipse too small; Hotelling's T² prediction region for a future
  point, radius² = 2(n + 1)(n − 1)/(n(n − 2)) · F(q; 2, n − 2), keeps the stated coverage.
* GeoJSON (RFC 7946) and KML 2.2 export around the launch site. Landing points are in the flight
  core's flat East-North frame, so they map to latitude/longitude with the WGS 84 meridional and
  prime-vertical radii of curvature at the site (the local flat-Earth mapping consistent with it).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import asdict, dataclass

import numpy as np
from scipy import stats

from .risk import probability

__all__ = [
    "Ellipse",
    "ToleranceBound",
    "dispersion_ellipse",
    "ellipse_coverage",
    "enu_to_geodetic",
    "landing_ellipses",
    "prediction_interval",
    "sigma_coverage",
    "to_geojson",
    "to_kml",
    "tolerance_bound",
]

_WGS84_A = 6378137.0
_WGS84_E2 = 6.69437999014e-3


def _finite(samples: Sequence[float] | np.ndarray) -> np.ndarray:
    x = np.asarray(samples, dtype=float).ravel()
    return x[np.isfinite(x)]


def prediction_interval(samples: Sequence[float], level: float = 0.95) -> tuple[float, float]:
    """t-based interval holding one future run with probability ``level`` (normal model).

    NaN entries (errored runs) are dropped; needs at least 2 finite values (else NaNs). ``level``
    must lie in (0, 1): anything else raises ``ValueError`` (the t quantile would be NaN).
    """
    level = probability("level", level, open_interval=True)
    x = _finite(samples)
    n = x.size
    if n < 2:
        return math.nan, math.nan
    half = stats.t.ppf(0.5 * (1.0 + level), n - 1) * x.std(ddof=1) * math.sqrt(1.0 + 1.0 / n)
    return float(x.mean() - half), float(x.mean() + half)


@dataclass(frozen=True)
class ToleranceBound:
    """Order-statistic bound(s) covering ``coverage`` of the population with ``confidence``.

    ``low``/``high`` are None when one side is open or when n is too small for the confidence;
    ``order_low``/``order_high`` are 1-based ranks in the sorted sample.
    """

    low: float | None
    high: float | None
    coverage: float
    confidence: float
    achieved_confidence: float
    order_low: int | None
    order_high: int | None
    n: int

    def to_dict(self) -> dict:
        return asdict(self)


def tolerance_bound(
    samples: Sequence[float],
    coverage: float = 0.95,
    confidence: float = 0.90,
    side: str = "upper",
) -> ToleranceBound:
    """Distribution-free tolerance bound (Wilks 1941) from the sorted finite samples.

    ``side="upper"``: the smallest rank r with P(X_(r) ≥ ξ_coverage) = P(Bin(n, coverage) ≤ r − 1)
    ≥ confidence; ``"lower"`` mirrors it; ``"two-sided"``: the largest r with
    P(Bin(n, coverage) ≤ n − 2r) ≥ confidence for [X_(r), X_(n+1−r)]. An upper 95 %/90 % bound
    needs n ≥ 45 (0.95^45 < 0.1).
    """
    x = np.sort(_finite(samples))
    n = x.size
    none = ToleranceBound(None, None, coverage, confidence, 0.0, None, None, n)
    if side not in ("upper", "lower", "two-sided"):
        raise ValueError("side must be 'upper', 'lower' or 'two-sided'")
    if n == 0:
        return none
    ranks = np.arange(1, n + 1)
    if side == "two-sided":
        conf = stats.binom.cdf(n - 2 * ranks, n, coverage)
        valid = (conf >= confidence) & (n - 2 * ranks >= 0)
        if not valid.any():
            return none
        r = int(ranks[valid][-1])
        c = float(conf[r - 1])
        return ToleranceBound(
            float(x[r - 1]), float(x[n - r]), coverage, confidence, c, r, n + 1 - r, n
        )
    conf = stats.binom.cdf(ranks - 1, n, coverage)
    if not (conf >= confidence).any():
        return none
    r = int(np.argmax(conf >= confidence)) + 1
    c = float(conf[r - 1])
    if side == "upper":
        return ToleranceBound(None, float(x[r - 1]), coverage, confidence, c, None, r, n)
    return ToleranceBound(float(x[n - r]), None, coverage, confidence, c, n + 1 - r, None, n)


def sigma_coverage(n_sigma: float) -> float:
    """Probability inside the n-sigma ellipse of a bivariate normal, 1 − exp(−n²/2)."""
    return 1.0 - math.exp(-0.5 * n_sigma**2)


@dataclass(frozen=True)
class Ellipse:
    """Dispersion ellipse in the launch-site East-North frame (m).

    ``orientation_deg``: major axis counter-clockwise from east; ``azimuth_deg``: the same axis
    clockwise from north, in [0, 180). ``radius`` is the Mahalanobis radius used.
    """

    center_east_m: float
    center_north_m: float
    semi_major_m: float
    semi_minor_m: float
    orientation_deg: float
    azimuth_deg: float
    coverage: float
    radius: float
    label: str
    method: str
    n: int

    def _axes(self) -> tuple[np.ndarray, np.ndarray]:
        t = math.radians(self.orientation_deg)
        return np.array([math.cos(t), math.sin(t)]), np.array([-math.sin(t), math.cos(t)])

    def contains(self, east: np.ndarray, north: np.ndarray) -> np.ndarray:
        """Boolean mask of the points inside (or on) the ellipse."""
        major, minor = self._axes()
        d = np.stack(
            [np.asarray(east) - self.center_east_m, np.asarray(north) - self.center_north_m]
        )
        tiny = 1e-300  # a degenerate (zero-width) ellipse contains only its axis
        a = major @ d / max(self.semi_major_m, tiny)
        b = minor @ d / max(self.semi_minor_m, tiny)
        return a * a + b * b <= 1.0

    def boundary(self, n_points: int = 72) -> tuple[np.ndarray, np.ndarray]:
        """Closed counter-clockwise outline (east, north), first point repeated at the end."""
        t = np.linspace(0.0, 2.0 * math.pi, n_points + 1)
        major, minor = self._axes()
        pts = np.outer(self.semi_major_m * np.cos(t), major) + np.outer(
            self.semi_minor_m * np.sin(t), minor
        )
        pts[-1] = pts[0]
        return pts[:, 0] + self.center_east_m, pts[:, 1] + self.center_north_m

    def to_dict(self) -> dict:
        return asdict(self)


def dispersion_ellipse(
    east: Sequence[float],
    north: Sequence[float],
    coverage: float | None = None,
    n_sigma: float | None = None,
    method: str = "hotelling",
    label: str | None = None,
) -> Ellipse:
    """Ellipse around the landing points for a coverage (or an n-sigma level, coverage
    1 − exp(−n²/2)). ``method="chi2"``: large-sample radius √(χ²₂(q)); ``"hotelling"``: the
    F-based prediction region for one future landing (needs n ≥ 3). Non-finite points are dropped.
    """
    if (coverage is None) == (n_sigma is None):
        raise ValueError("give exactly one of coverage and n_sigma")
    q = sigma_coverage(n_sigma) if coverage is None else float(coverage)
    if not 0 < q < 1:
        raise ValueError("coverage must lie in (0, 1)")
    pts = np.column_stack([np.asarray(east, float), np.asarray(north, float)])
    pts = pts[np.isfinite(pts).all(axis=1)]
    n = pts.shape[0]
    if method == "chi2":
        if n < 2:
            raise ValueError("need at least 2 landing points")
        r2 = stats.chi2.ppf(q, 2)
    elif method == "hotelling":
        if n < 3:
            raise ValueError("Hotelling's ellipse needs at least 3 landing points")
        r2 = 2.0 * (n + 1) * (n - 1) / (n * (n - 2)) * stats.f.ppf(q, 2, n - 2)
    else:
        raise ValueError("method must be 'hotelling' or 'chi2'")
    mean = pts.mean(axis=0)
    values, vectors = np.linalg.eigh(np.cov(pts, rowvar=False))  # ascending eigenvalues
    values = np.clip(values, 0.0, None)
    major = vectors[:, 1] if vectors[0, 1] >= 0 else -vectors[:, 1]
    orientation = math.degrees(math.atan2(major[1], major[0]))
    radius = math.sqrt(r2)
    if label is None:
        label = f"{n_sigma:g}-sigma" if n_sigma is not None else f"{100 * q:g}%"
    return Ellipse(
        center_east_m=float(mean[0]),
        center_north_m=float(mean[1]),
        semi_major_m=float(radius * math.sqrt(values[1])),
        semi_minor_m=float(radius * math.sqrt(values[0])),
        orientation_deg=orientation,
        azimuth_deg=(90.0 - orientation) % 180.0,
        coverage=q,
        radius=radius,
        label=label,
        method=method,
        n=n,
    )


def landing_ellipses(
    east: Sequence[float],
    north: Sequence[float],
    sigmas: Sequence[float] = (1.0, 2.0, 3.0),
    coverages: Sequence[float] = (0.50, 0.95, 0.99),
    method: str = "hotelling",
) -> list[Ellipse]:
    """The standard set: 1/2/3-sigma and 50/95/99 % ellipses (see :func:`dispersion_ellipse`)."""
    out = [dispersion_ellipse(east, north, n_sigma=s, method=method) for s in sigmas]
    return out + [dispersion_ellipse(east, north, coverage=c, method=method) for c in coverages]


def ellipse_coverage(ellipse: Ellipse, east: Sequence[float], north: Sequence[float]) -> float:
    """Fraction of the given points inside the ellipse."""
    return float(np.mean(ellipse.contains(np.asarray(east, float), np.asarray(north, float))))


def enu_to_geodetic(
    east: np.ndarray, north: np.ndarray, lat0_deg: float, lon0_deg: float, alt0_m: float = 0.0
) -> tuple[np.ndarray, np.ndarray]:
    """Latitude and longitude (deg) of flat-Earth East/North offsets (m) from a site (WGS 84
    radii of curvature at the site: M = a(1 − e²)/W³, N = a/W, W = √(1 − e² sin²φ0))."""
    phi = math.radians(lat0_deg)
    w = math.sqrt(1.0 - _WGS84_E2 * math.sin(phi) ** 2)
    m_radius = _WGS84_A * (1.0 - _WGS84_E2) / w**3 + alt0_m
    n_radius = _WGS84_A / w + alt0_m
    lat = lat0_deg + np.degrees(np.asarray(north, float) / m_radius)
    lon = lon0_deg + np.degrees(np.asarray(east, float) / (n_radius * math.cos(phi)))
    return lat, lon


def _ring(ellipse: Ellipse, lat0: float, lon0: float, alt0: float) -> list[list[float]]:
    e, n = ellipse.boundary()
    lat, lon = enu_to_geodetic(e, n, lat0, lon0, alt0)
    return [[round(float(a), 8), round(float(b), 8)] for a, b in zip(lon, lat, strict=True)]


def to_geojson(
    east: Sequence[float],
    north: Sequence[float],
    ellipses: Sequence[Ellipse],
    site_lat_deg: float,
    site_lon_deg: float,
    site_alt_m: float = 0.0,
    point_properties: Sequence[dict] | None = None,
) -> dict:
    """GeoJSON FeatureCollection: the launch site, one Point per landing and one Polygon per
    ellipse (properties: label, coverage, axes, method). Coordinates are [longitude, latitude]."""
    lat, lon = enu_to_geodetic(east, north, site_lat_deg, site_lon_deg, site_alt_m)
    site = {"type": "Point", "coordinates": [site_lon_deg, site_lat_deg]}
    features = [{"type": "Feature", "geometry": site, "properties": {"kind": "launch_site"}}]
    for i, (la, lo) in enumerate(zip(lat, lon, strict=True)):
        if not (math.isfinite(la) and math.isfinite(lo)):
            continue
        props = {"kind": "landing", "index": i}
        if point_properties is not None:
            props.update(point_properties[i])
        geometry = {"type": "Point", "coordinates": [round(float(lo), 8), round(float(la), 8)]}
        features.append({"type": "Feature", "geometry": geometry, "properties": props})
    for ell in ellipses:
        ring = _ring(ell, site_lat_deg, site_lon_deg, site_alt_m)
        props = {"kind": "ellipse", **ell.to_dict()}
        geometry = {"type": "Polygon", "coordinates": [ring]}
        features.append({"type": "Feature", "geometry": geometry, "properties": props})
    return {"type": "FeatureCollection", "features": features}


def to_kml(
    east: Sequence[float],
    north: Sequence[float],
    ellipses: Sequence[Ellipse],
    site_lat_deg: float,
    site_lon_deg: float,
    site_alt_m: float = 0.0,
    name: str = "Karman landing dispersion",
) -> str:
    """KML 2.2 document with the same content as :func:`to_geojson` (ground-clamped)."""
    ns = "http://www.opengis.net/kml/2.2"
    ET.register_namespace("", ns)
    root = ET.Element(f"{{{ns}}}kml")
    doc = ET.SubElement(root, f"{{{ns}}}Document")
    ET.SubElement(doc, f"{{{ns}}}name").text = name

    def placemark(title: str, geometry: str, coords: str) -> None:
        pm = ET.SubElement(doc, f"{{{ns}}}Placemark")
        ET.SubElement(pm, f"{{{ns}}}name").text = title
        if geometry == "Point":
            ET.SubElement(ET.SubElement(pm, f"{{{ns}}}Point"), f"{{{ns}}}coordinates").text = coords
            return
        poly = ET.SubElement(pm, f"{{{ns}}}Polygon")
        ring = ET.SubElement(ET.SubElement(poly, f"{{{ns}}}outerBoundaryIs"), f"{{{ns}}}LinearRing")
        ET.SubElement(ring, f"{{{ns}}}coordinates").text = coords

    placemark("launch site", "Point", f"{site_lon_deg:.8f},{site_lat_deg:.8f},0")
    lat, lon = enu_to_geodetic(east, north, site_lat_deg, site_lon_deg, site_alt_m)
    for i, (la, lo) in enumerate(zip(lat, lon, strict=True)):
        if math.isfinite(la) and math.isfinite(lo):
            placemark(f"landing {i}", "Point", f"{lo:.8f},{la:.8f},0")
    for ell in ellipses:
        coords = " ".join(
            f"{lo:.8f},{la:.8f},0" for lo, la in _ring(ell, site_lat_deg, site_lon_deg, site_alt_m)
        )
        placemark(f"{ell.label} ellipse ({100 * ell.coverage:.2f} %)", "Polygon", coords)
    return ET.tostring(root, encoding="unicode", xml_declaration=True)
