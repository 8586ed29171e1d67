//! The Iris airframe: every physical parameter with its value and its source.
//!
//! Sources: PX4-SITL_gazebo(-classic) `models/iris/iris.sdf.jinja` (the `base_link`
//! inertial block, the `rotor_N_joint` poses and the four `gazebo_motor_model`
//! plugin blocks) and `src/gazebo_motor_model.cpp` (the force model).

use glam::DVec3;

/// Spin direction of a rotor seen from above (along body +z).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SpinDirection {
    /// Counter-clockwise seen from above (SDF `turningDirection` = `ccw`). Its drag
    /// (reaction) torque on the body is clockwise, about body -z.
    Ccw,
    /// Clockwise seen from above (SDF `turningDirection` = `cw`). Its drag torque is
    /// about body +z.
    Cw,
}

impl SpinDirection {
    /// `gazebo_motor_model`'s `turning_direction_`: +1 for CCW, -1 for CW (dimensionless).
    pub fn sign(self) -> f64 {
        match self {
            SpinDirection::Ccw => 1.0,
            SpinDirection::Cw => -1.0,
        }
    }
}

/// One rotor: where it sits on the body and which way it spins.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RotorSpec {
    /// Rotor hub position in the body FLU frame, m (the SDF `rotor_N_joint` pose; its
    /// spin axis is body +z).
    pub pos_body_m: DVec3,
    /// Spin direction seen from above.
    pub spin: SpinDirection,
}

/// Physical parameters of the Iris quadrotor (Gazebo model), in SI units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IrisAirframe {
    /// Mass, kg. iris.sdf `base_link` `<mass>` 1.5 (the rotor, IMU and GPS links add
    /// 0.045 kg in Gazebo; they are left out, as the brief's 1.5 kg says).
    pub mass_kg: f64,
    /// Principal moments of inertia about body x, y, z, kg m^2. iris.sdf `base_link`
    /// `ixx` = `iyy` = 0.029125, `izz` = 0.055225 (products of inertia are 0).
    pub inertia_kgm2: DVec3,
    /// The four rotors, in the SDF's (and PX4 mixer's) motor order 0..3.
    /// iris.sdf: rotor_0 (0.13, -0.22, 0.023) ccw (front right), rotor_1 (-0.13, 0.20,
    /// 0.023) ccw (back left), rotor_2 (0.13, 0.22, 0.023) cw (front left), rotor_3
    /// (-0.13, -0.20, 0.023) cw (back right).
    pub rotors: [RotorSpec; 4],
    /// Thrust per squared rotor speed, N/(rad/s)^2. SDF `motorConstant` 5.84e-06.
    pub motor_constant_n_per_radps2: f64,
    /// Drag-torque arm: yaw torque = moment constant * thrust, m. SDF `momentConstant` 0.06.
    pub moment_constant_m: f64,
    /// Rotor-speed lag time constant when speeding up, s. SDF `timeConstantUp` 0.0125.
    pub time_constant_up_s: f64,
    /// Rotor-speed lag time constant when slowing down, s. SDF `timeConstantDown` 0.025.
    pub time_constant_down_s: f64,
    /// Maximum rotor speed, rad/s. SDF `maxRotVelocity` 1100.
    pub max_rot_velocity_radps: f64,
    /// Rotor drag: force = -|w| * coefficient * v_perp, N/((rad/s)(m/s)).
    /// SDF `rotorDragCoefficient` 8.06428e-05 (the value of the sitl_gazebo iris model
    /// the brief names; the newest `iris.sdf.jinja` has 1.75e-04).
    pub rotor_drag_coefficient: f64,
    /// Rolling moment: torque = -|w| * coefficient * v_perp, N m/((rad/s)(m/s)).
    /// SDF `rollingMomentCoefficient` 1e-06.
    pub rolling_moment_coefficient: f64,
    /// Axial air speed at which a rotor's thrust vanishes, m/s: thrust is scaled by
    /// clamp(1 - |v_axial| / this, 0, 1). Hard-coded 25.0 in `gazebo_motor_model.cpp`.
    pub thrust_zero_axial_speed_mps: f64,
    /// Quadratic body (fuselage) drag: force = -coefficient * |v_air| * v_air, N/(m/s)^2.
    /// The Gazebo Iris has no body drag (0.0, the default); rotor drag alone lets it hold
    /// 20 m/s, so none is added.
    pub body_drag_coefficient_n_per_mps2: f64,
}

impl Default for IrisAirframe {
    fn default() -> Self {
        let rotor = |x: f64, y: f64, spin| RotorSpec {
            pos_body_m: DVec3::new(x, y, 0.023),
            spin,
        };
        Self {
            mass_kg: 1.5,
            inertia_kgm2: DVec3::new(0.029125, 0.029125, 0.055225),
            rotors: [
                rotor(0.13, -0.22, SpinDirection::Ccw),
                rotor(-0.13, 0.20, SpinDirection::Ccw),
                rotor(0.13, 0.22, SpinDirection::Cw),
                rotor(-0.13, -0.20, SpinDirection::Cw),
            ],
            motor_constant_n_per_radps2: 5.84e-06,
            moment_constant_m: 0.06,
            time_constant_up_s: 0.0125,
            time_constant_down_s: 0.025,
            max_rot_velocity_radps: 1100.0,
            rotor_drag_coefficient: 8.06428e-05,
            rolling_moment_coefficient: 1e-06,
            thrust_zero_axial_speed_mps: 25.0,
            body_drag_coefficient_n_per_mps2: 0.0,
        }
    }
}

impl IrisAirframe {
    /// Static thrust of one rotor at its maximum speed, N (7.07 N for the Iris).
    pub fn max_rotor_thrust_n(&self) -> f64 {
        self.motor_constant_n_per_radps2 * self.max_rot_velocity_radps.powi(2)
    }

    /// Collective thrust fraction (0..1 of four rotors' static maximum) that balances
    /// gravity in still air: 0.521 for the Iris (PX4's default MPC_THR_HOVER is 0.5).
    pub fn hover_thrust(&self) -> f64 {
        let total_n = 4.0 * self.max_rotor_thrust_n();
        if total_n > 0.0 {
            (self.mass_kg * crate::GRAVITY_MPS2 / total_n).clamp(0.0, 1.0)
        } else {
            1.0
        }
    }
}
