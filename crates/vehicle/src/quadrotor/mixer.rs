//! Control allocation as PX4's `control_allocator` does it for a quadrotor: the inverse of
//! the rotors' effectiveness matrix, normalised like `ControlAllocationPseudoInverse`
//! (roll and pitch share one scale, yaw scaled by its largest entry, thrust to a mean of 1),
//! then `ControlAllocationSequentialDesaturation` with airmode off: thrust may only be
//! reduced, roll and pitch are desaturated before yaw is added, and yaw gives way first.
//! Two guards differ from PX4, both only at full saturation: a roll/pitch differential
//! wider than the actuator range is scaled down to fit (PX4 would stop all rotors), and
//! the yaw part is scaled back rather than clipped (PX4's clip can cut roll/pitch).
//!
//! Actuator values are relative rotor thrusts in [0, 1] (1 = static thrust at the maximum
//! rotor speed). PX4-SITL sends u in [0, 1] as rotor speed 1000 u + 100 rad/s, leaving
//! thrust quadratic in u; here the thrust is linear in u (rotor speed = max * sqrt(u)),
//! which is what a well-chosen THR_MDL_FAC (about 0.83 for that mapping) achieves.

use super::airframe::IrisAirframe;
use super::rate_control::Saturation;
use glam::{DMat4, DVec3, DVec4};

/// Yaw may use this much headroom above the maximum before it is desaturated (PX4: 15 %).
const YAW_HEADROOM: f64 = 0.15;

/// The allocation of a normalised (roll, pitch, yaw torque, collective thrust) command to
/// four relative rotor thrusts.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Mixer {
    /// Normalised allocation columns: roll, pitch, yaw and thrust, each over the 4 rotors.
    roll: DVec4,
    pitch: DVec4,
    yaw: DVec4,
    thrust: DVec4,
    /// Rotor thrusts -> normalised (roll, pitch, yaw, thrust), to find what was delivered.
    effectiveness: DMat4,
}

/// The mixer's output.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct MixOutput {
    /// Relative thrust of each rotor, in [0, 1].
    pub rel_thrust: [f64; 4],
    /// Torque axes the rotors could not deliver.
    pub saturation: Saturation,
}

impl Mixer {
    /// The allocation for the airframe's rotor geometry. A singular geometry (not a
    /// quadrotor that can produce roll, pitch, yaw and thrust independently) falls back to
    /// the allocation of the default Iris.
    pub(crate) fn new(airframe: &IrisAirframe) -> Self {
        Self::from_geometry(airframe)
            .or_else(|| Self::from_geometry(&IrisAirframe::default()))
            .unwrap_or(Self::ideal_x())
    }

    fn from_geometry(airframe: &IrisAirframe) -> Option<Self> {
        // Effectiveness of each rotor's relative thrust on (roll, pitch, yaw, thrust), in
        // units of the rotor's maximum thrust (the scale cancels in the normalisation).
        let cols: Vec<DVec4> = airframe
            .rotors
            .iter()
            .map(|r| {
                DVec4::new(
                    r.pos_body_m.y,
                    -r.pos_body_m.x,
                    -r.spin.sign() * airframe.moment_constant_m,
                    1.0,
                )
            })
            .collect();
        let b = DMat4::from_cols(cols[0], cols[1], cols[2], cols[3]);
        if b.determinant().abs() < 1e-12 {
            return None;
        }
        let mix = b.inverse();
        let (roll, pitch, yaw, thrust) = (mix.col(0), mix.col(1), mix.col(2), mix.col(3));

        let rms_scale = |c: DVec4| {
            let n = c.to_array().iter().filter(|v| v.abs() > 1e-9).count() as f64;
            if n > 0.0 {
                (c.length_squared() / (n / 2.0)).sqrt()
            } else {
                1.0
            }
        };
        let rp_scale = rms_scale(roll).max(rms_scale(pitch));
        let yaw_scale = yaw.max_element();
        let thrust_abs = thrust.abs();
        let n_thrust = thrust_abs.to_array().iter().filter(|v| **v > 1e-9).count() as f64;
        let thrust_scale = if n_thrust > 0.0 {
            thrust_abs.element_sum() / n_thrust
        } else {
            1.0
        };
        if rp_scale <= 0.0 || yaw_scale <= 0.0 || thrust_scale <= 0.0 {
            return None;
        }
        let roll = roll / rp_scale;
        let pitch = pitch / rp_scale;
        let yaw = yaw / yaw_scale;
        let thrust = thrust / thrust_scale;
        // Rotor thrusts = alloc * (roll, pitch, yaw, thrust).
        let alloc = DMat4::from_cols(roll, pitch, yaw, thrust);
        if alloc.determinant().abs() < 1e-12 {
            return None;
        }
        Some(Self {
            roll,
            pitch,
            yaw,
            thrust,
            effectiveness: alloc.inverse(),
        })
    }

    /// A symmetric X quadrotor in the Iris motor order.
    fn ideal_x() -> Self {
        let s = std::f64::consts::FRAC_1_SQRT_2;
        let roll = DVec4::new(-s, s, s, -s);
        let pitch = DVec4::new(-s, s, -s, s);
        let yaw = DVec4::new(-1.0, -1.0, 1.0, 1.0);
        let thrust = DVec4::ONE;
        let alloc = DMat4::from_cols(roll, pitch, yaw, thrust);
        Self {
            roll,
            pitch,
            yaw,
            thrust,
            effectiveness: alloc.inverse(),
        }
    }

    /// Allocates the normalised torque `torque` (roll, pitch, yaw) and the collective
    /// thrust fraction `thrust` (0..1).
    pub(crate) fn mix(&self, torque: DVec3, thrust: f64) -> MixOutput {
        let thrust = if thrust.is_finite() {
            thrust.clamp(0.0, 1.0)
        } else {
            0.0
        };
        let torque = if torque.is_finite() {
            torque
        } else {
            DVec3::ZERO
        };
        let (min, max) = (0.0, 1.0);

        // Guard (not in PX4): if the roll/pitch differential alone spans more than the
        // actuator range, scale it down to fit. PX4's sequential desaturation would
        // otherwise centre the outputs on zero and then cut roll/pitch, stopping all rotors.
        let rp = self.roll * torque.x + self.pitch * torque.y;
        let spread = rp.max_element() - rp.min_element();
        let rp = if spread > max - min {
            rp * ((max - min) / spread)
        } else {
            rp
        };
        let mut u = self.thrust * thrust + rp;
        desaturate(&mut u, self.thrust, min, max, true);
        desaturate(&mut u, self.roll, min, max, false);
        desaturate(&mut u, self.pitch, min, max, false);

        let lo = DVec4::splat(min);
        let hi = DVec4::splat(max);
        let u_rp = u.clamp(lo, hi);

        u = u_rp + self.yaw * torque.z;
        desaturate(
            &mut u,
            self.yaw,
            min,
            max + (max - min) * YAW_HEADROOM,
            false,
        );
        desaturate(&mut u, self.thrust, min, max, true);
        // Strict roll/pitch priority (PX4 clips here, which at full saturation lets yaw eat
        // into roll/pitch): keep the largest fraction of the yaw step that stays in range.
        let step = u - u_rp;
        let mut keep: f64 = 1.0;
        for (base, d) in u_rp.to_array().into_iter().zip(step.to_array()) {
            if d > 1e-12 && base + d > max {
                keep = keep.min((max - base) / d);
            } else if d < -1e-12 && base + d < min {
                keep = keep.min((min - base) / d);
            }
        }
        let u = (u_rp + step * keep.clamp(0.0, 1.0)).clamp(lo, hi);

        // Saturation flags from what was not delivered.
        let delivered = self.effectiveness * u;
        let requested = DVec4::new(torque.x, torque.y, torque.z, thrust);
        let missing = requested - delivered;
        let eps = 1e-6;
        let m = missing.to_array();
        let saturation = Saturation {
            positive: [m[0] > eps, m[1] > eps, m[2] > eps],
            negative: [m[0] < -eps, m[1] < -eps, m[2] < -eps],
        };
        MixOutput {
            rel_thrust: u.to_array(),
            saturation,
        }
    }
}

/// The gain k that, added as `k * vector`, best removes the saturation of `u` against
/// [min, max] (PX4 `computeDesaturationGain`).
fn desaturation_gain(u: DVec4, vector: DVec4, min: f64, max: f64) -> f64 {
    let mut k_min: f64 = 0.0;
    let mut k_max: f64 = 0.0;
    for (ui, vi) in u.to_array().into_iter().zip(vector.to_array()) {
        if vi.abs() < f64::EPSILON {
            continue;
        }
        let bound = if ui < min {
            Some(min)
        } else if ui > max {
            Some(max)
        } else {
            None
        };
        if let Some(b) = bound {
            let k = (b - ui) / vi;
            k_min = k_min.min(k);
            k_max = k_max.max(k);
        }
    }
    k_min + k_max
}

/// Moves `u` along `vector` to reduce its saturation, in two passes (the second by half),
/// as PX4 `desaturateActuators`. With `reduce_only` (used with the thrust vector) the
/// move may only lower the thrust.
fn desaturate(u: &mut DVec4, vector: DVec4, min: f64, max: f64, reduce_only: bool) {
    let gain = desaturation_gain(*u, vector, min, max);
    if reduce_only && gain > 0.0 {
        return;
    }
    *u += vector * gain;
    let gain = 0.5 * desaturation_gain(*u, vector, min, max);
    if reduce_only && gain > 0.0 {
        return;
    }
    *u += vector * gain;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn iris_allocation_is_normalised_like_px4() {
        let m = Mixer::new(&IrisAirframe::default());
        // Pure thrust: all rotors alike.
        assert!((m.thrust - DVec4::ONE).length() < 1e-12);
        // Pitch (the shorter arm, x = 0.13 m) sets the shared roll/pitch scale: +-0.7071.
        for v in m.pitch.to_array() {
            assert!((v.abs() - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-9);
        }
        // Roll arms 0.20/0.22 m: +-0.7071 * 0.52 / 0.84 = +-0.4377.
        for v in m.roll.to_array() {
            assert!(
                (v.abs() - std::f64::consts::FRAC_1_SQRT_2 * 0.52 / 0.84).abs() < 1e-9,
                "{v}"
            );
        }
        // Positive roll (about body +x: left side up) raises the left rotors 1 and 2.
        assert!(m.roll.y > 0.0 && m.roll.z > 0.0 && m.roll.x < 0.0 && m.roll.w < 0.0);
        // Positive pitch (about body +y: nose down) raises the rear rotors 1 and 3.
        assert!(m.pitch.y > 0.0 && m.pitch.w > 0.0);
        // Yaw: largest entry 1; positive yaw (CCW) speeds up the CW rotors 2 and 3.
        assert!((m.yaw.max_element() - 1.0).abs() < 1e-12);
        assert!(m.yaw.z > 0.0 && m.yaw.x < 0.0);
    }

    #[test]
    fn unsaturated_command_is_delivered_exactly() {
        let m = Mixer::new(&IrisAirframe::default());
        let out = m.mix(DVec3::new(0.1, -0.1, 0.05), 0.5);
        assert_eq!(out.saturation, Saturation::default());
        let u = DVec4::from_array(out.rel_thrust);
        let delivered = m.effectiveness * u;
        assert!((delivered - DVec4::new(0.1, -0.1, 0.05, 0.5)).length() < 1e-12);
    }

    #[test]
    fn an_oversized_pitch_command_keeps_the_rotors_turning() {
        let m = Mixer::new(&IrisAirframe::default());
        // -1.54 normalised pitch asks for +-1.09 per rotor, more than the [0, 1] range.
        let out = m.mix(DVec3::new(0.0, -1.54, 0.0), 1.0);
        let u = DVec4::from_array(out.rel_thrust);
        // Front rotors (0, 2) full, rear rotors (1, 3) stopped: the largest nose-up torque.
        assert!(
            (u - DVec4::new(1.0, 0.0, 1.0, 0.0)).length() < 1e-9,
            "{u:?}"
        );
        assert!(out.saturation.negative[1]);
    }

    #[test]
    fn airmode_off_keeps_roll_and_gives_up_yaw_first() {
        let m = Mixer::new(&IrisAirframe::default());
        // Near full thrust, a roll and a strong yaw command: thrust is reduced to fit the
        // roll, the yaw is cut, the outputs stay in [0, 1].
        let out = m.mix(DVec3::new(0.5, 0.0, 1.0), 0.95);
        let u = DVec4::from_array(out.rel_thrust);
        assert!(u.min_element() >= 0.0 && u.max_element() <= 1.0);
        let delivered = m.effectiveness * u;
        assert!((delivered.x - 0.5).abs() < 1e-9, "roll {}", delivered.x);
        assert!(delivered.z < 1.0);
        assert!(out.saturation.positive[2]);
        assert!(delivered.w < 0.95);
    }
}
