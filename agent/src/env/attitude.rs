//! The torso's tilt estimated from what SimSpark's perceptors give: the gyro (GYR, torso angular
//! velocity in the torso frame, deg/s) and the accelerometer (ACC, specific force in the torso
//! frame, m/s², about (0, 0, 9.81) at rest). A complementary filter on the up axis:
//!
//! * the gyro turns it: the world's up axis seen from a torso turning at ω turns at −ω
//!   (`u ← R(−ω·dt)·u`);
//! * the accelerometer pulls it back where the torso is not accelerating much (its reading within
//!   [`STILL_BAND`] of g is then mostly gravity): `u ← normalise(u + GAIN·(a/|a| − u))`, which
//!   removes the gyro's drift with a time constant of 1 / (GAIN · 50 Hz) = 1 s.
//!
//! Only the up axis is estimated (roll and pitch): nothing SimSpark sends tells the heading.

use nalgebra::{UnitQuaternion, Vector3};

/// Share of the way to the accelerometer's direction per cycle.
const GAIN: f64 = 0.02;
/// Standard gravity, m/s².
const G: f64 = 9.81;
/// An accelerometer reading within this share of g counts as gravity.
const STILL_BAND: f64 = 0.2;

/// The up axis estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Attitude {
    /// The world's up axis in the torso frame (unit).
    up: Vector3<f64>,
}

impl Attitude {
    /// The estimate of a torso known to have this orientation (world frame): after a reset the
    /// agent knows the pose it asked for.
    pub fn of_orientation(rotation: &UnitQuaternion<f64>) -> Attitude {
        Attitude {
            up: rotation.inverse() * Vector3::z(),
        }
    }

    /// The estimate from one accelerometer reading of a torso at rest (upright if the reading
    /// is no use).
    pub fn from_acc(acc: [f64; 3]) -> Attitude {
        let a = Vector3::from(acc);
        Attitude {
            up: a.try_normalize(1e-6).unwrap_or_else(Vector3::z),
        }
    }

    /// Advances the estimate by one perception: `gyro` in deg/s, `acc` in m/s² (both torso
    /// frame), `dt` seconds since the last.
    pub fn update(&mut self, gyro: [f64; 3], acc: [f64; 3], dt: f64) {
        let w = Vector3::from(gyro).map(f64::to_radians);
        let turn = UnitQuaternion::from_scaled_axis(-w * dt);
        self.up = turn * self.up;
        let a = Vector3::from(acc);
        let n = a.norm();
        if (n - G).abs() < STILL_BAND * G {
            self.up += (a / n - self.up) * GAIN;
        }
        self.up = self.up.try_normalize(1e-9).unwrap_or_else(Vector3::z);
    }

    /// The world's up axis in the torso frame.
    pub fn up(&self) -> Vector3<f64> {
        self.up
    }

    /// Angle between the torso's up axis and the vertical, degrees.
    pub fn tilt_deg(&self) -> f64 {
        self.up.z.clamp(-1.0, 1.0).acos().to_degrees()
    }

    /// A torso orientation with this tilt (heading unknown: the one that turns the torso's up
    /// axis straight onto the vertical).
    pub fn orientation(&self) -> UnitQuaternion<f64> {
        // R with R⁻¹·z = up, i.e. R·up = z.
        UnitQuaternion::rotation_between(&self.up, &Vector3::z()).unwrap_or_else(|| {
            UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_steady_roll_is_followed_by_the_gyro_and_held_by_gravity() {
        // Roll about the torso's forward (y) axis at 30 deg/s for 1 s, the accelerometer reading
        // the gravity of the tilted torso all along.
        let mut a = Attitude::from_acc([0.0, 0.0, G]);
        let mut truth = UnitQuaternion::identity();
        for _ in 0..50 {
            truth *= UnitQuaternion::from_scaled_axis(Vector3::y() * 30f64.to_radians() * 0.02);
            let g_torso = truth.inverse() * Vector3::z() * G;
            a.update([0.0, 30.0, 0.0], g_torso.into(), 0.02);
        }
        let want = truth.inverse() * Vector3::z();
        assert!((a.up() - want).norm() < 1e-3, "{:?} vs {want:?}", a.up());
        assert!((a.tilt_deg() - 30.0).abs() < 0.1);
        // The orientation it reports has that up axis.
        assert!((a.orientation().inverse() * Vector3::z() - want).norm() < 1e-9);
    }

    #[test]
    fn a_biased_gyro_drifts_only_as_far_as_gravity_lets_it() {
        // Standing still with a gyro reading 2 deg/s of roll that is not there.
        let mut a = Attitude::from_acc([0.0, 0.0, G]);
        for _ in 0..500 {
            a.update([0.0, 2.0, 0.0], [0.0, 0.0, G], 0.02);
        }
        // Pure integration would be at 20°; the pull towards gravity holds it near 2°.
        assert!(a.tilt_deg() < 3.0, "{}", a.tilt_deg());
    }
}
