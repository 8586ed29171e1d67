//! Geodetic positions and the local frame: PX4's azimuthal equidistant map
//! projection (`lib/geo`, also what ArduPilot's EKF origin offsets amount to
//! at these distances) around the local origin.

use glam::DVec3;

/// Earth radius PX4 uses for its map projection, m.
pub const EARTH_RADIUS_M: f64 = 6_371_000.0;

/// A geodetic position: latitude and longitude in degrees, altitude above mean sea level in m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LatLonAlt {
    /// Latitude, deg (WGS84), positive north.
    pub lat_deg: f64,
    /// Longitude, deg (WGS84), positive east.
    pub lon_deg: f64,
    /// Altitude above mean sea level, m.
    pub alt_m: f64,
}

impl LatLonAlt {
    /// From MAVLink integers: degE7 latitude and longitude, altitude in mm.
    pub fn from_int(lat_e7: i32, lon_e7: i32, alt_mm: i32) -> LatLonAlt {
        LatLonAlt {
            lat_deg: f64::from(lat_e7) * 1e-7,
            lon_deg: f64::from(lon_e7) * 1e-7,
            alt_m: f64::from(alt_mm) * 1e-3,
        }
    }

    /// Latitude and longitude as MAVLink degE7 integers (rounded, saturating).
    pub fn lat_lon_e7(&self) -> (i32, i32) {
        let e7 = |d: f64| {
            let v = (d * 1e7).round();
            if v.is_finite() {
                v.clamp(f64::from(i32::MIN), f64::from(i32::MAX)) as i32
            } else {
                0
            }
        };
        (e7(self.lat_deg), e7(self.lon_deg))
    }

    /// Altitude as MAVLink mm (rounded, saturating).
    pub fn alt_mm(&self) -> i32 {
        let v = (self.alt_m * 1e3).round();
        if v.is_finite() {
            v.clamp(f64::from(i32::MIN), f64::from(i32::MAX)) as i32
        } else {
            0
        }
    }

    /// Whether this is a usable position (finite, latitude within +-90, longitude within +-180).
    pub fn is_valid(&self) -> bool {
        self.lat_deg.is_finite()
            && self.lon_deg.is_finite()
            && self.alt_m.is_finite()
            && self.lat_deg.abs() <= 90.0
            && self.lon_deg.abs() <= 180.0
    }
}

/// The geodetic point of the local frame's origin, and the projection between
/// the two.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalOrigin {
    origin: LatLonAlt,
    lat_rad: f64,
    lon_rad: f64,
    sin_lat: f64,
    cos_lat: f64,
}

impl LocalOrigin {
    /// The local frame whose origin (ENU 0, 0, 0) is `origin`.
    pub fn new(origin: LatLonAlt) -> LocalOrigin {
        let lat_rad = origin.lat_deg.to_radians();
        LocalOrigin {
            origin,
            lat_rad,
            lon_rad: origin.lon_deg.to_radians(),
            sin_lat: lat_rad.sin(),
            cos_lat: lat_rad.cos(),
        }
    }

    /// The origin's geodetic position.
    pub fn origin(&self) -> LatLonAlt {
        self.origin
    }

    /// A geodetic position in the local ENU frame, m (z is the altitude above the origin's).
    ///
    /// ```
    /// use escapefield_mavlink::geodetic::{LatLonAlt, LocalOrigin};
    /// let o = LocalOrigin::new(LatLonAlt { lat_deg: 47.397742, lon_deg: 8.545594, alt_m: 488.0 });
    /// let p = glam::DVec3::new(120.0, -35.0, 12.0);
    /// let back = o.to_local(o.to_geodetic(p));
    /// assert!((back - p).length() < 1e-6);
    /// ```
    pub fn to_local(&self, p: LatLonAlt) -> DVec3 {
        let lat = p.lat_deg.to_radians();
        let lon = p.lon_deg.to_radians();
        let (sin_lat, cos_lat) = lat.sin_cos();
        let d_lon = lon - self.lon_rad;
        let cos_d_lon = d_lon.cos();
        let arg = (self.sin_lat * sin_lat + self.cos_lat * cos_lat * cos_d_lon).clamp(-1.0, 1.0);
        let c = arg.acos();
        let k = if c.abs() > 0.0 { c / c.sin() } else { 1.0 };
        let north =
            k * (self.cos_lat * sin_lat - self.sin_lat * cos_lat * cos_d_lon) * EARTH_RADIUS_M;
        let east = k * cos_lat * d_lon.sin() * EARTH_RADIUS_M;
        DVec3::new(east, north, p.alt_m - self.origin.alt_m)
    }

    /// A local ENU position, m, as a geodetic position.
    pub fn to_geodetic(&self, p_m: DVec3) -> LatLonAlt {
        let x = p_m.y / EARTH_RADIUS_M; // north
        let y = p_m.x / EARTH_RADIUS_M; // east
        let c = (x * x + y * y).sqrt();
        let (lat, lon) = if c > 0.0 {
            let (sin_c, cos_c) = c.sin_cos();
            let lat = (cos_c * self.sin_lat + x * sin_c * self.cos_lat / c)
                .clamp(-1.0, 1.0)
                .asin();
            let lon = self.lon_rad
                + (y * sin_c).atan2(c * self.cos_lat * cos_c - x * self.sin_lat * sin_c);
            (lat, lon)
        } else {
            (self.lat_rad, self.lon_rad)
        };
        LatLonAlt {
            lat_deg: lat.to_degrees(),
            lon_deg: lon.to_degrees(),
            alt_m: self.origin.alt_m + p_m.z,
        }
    }
}
