//! SimSpark's vision noise (facts §2.4): a calibration error fixed per robot, and Gaussian
//! noise on every reported value, from a seeded ChaCha stream per robot so the same seed and
//! command stream give the same noise.

use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use spark_protocol::agent::Polar;

/// Calibration error bound per axis, m (uniform in ±this).
pub const CALIBRATION: f64 = 0.005;
/// Distance noise σ in percent of the distance.
pub const SIGMA_DISTANCE_PERCENT: f64 = 0.0965;
/// Horizontal angle noise σ, degrees (the code's value; the manual swaps H and V).
pub const SIGMA_HORIZONTAL_DEG: f64 = 0.1480;
/// Vertical angle noise σ, degrees.
pub const SIGMA_VERTICAL_DEG: f64 = 0.1225;

/// One robot's noise source.
#[derive(Debug, Clone)]
pub struct Noise {
    rng: ChaCha8Rng,
    calibration: Vector3<f64>,
    spare: Option<f64>,
    enabled: bool,
}

impl Noise {
    /// The noise of one robot: stream `stream` of the ChaCha generator seeded with `seed`
    /// (the robot id as stream keeps robots independent of each other and of build order of
    /// others). With `enabled` false everything is exact.
    pub fn new(seed: u64, stream: u64, enabled: bool) -> Noise {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(stream);
        let calibration = if enabled {
            Vector3::from_fn(|_, _| rng.random_range(-CALIBRATION..=CALIBRATION))
        } else {
            Vector3::zeros()
        };
        Noise {
            rng,
            calibration,
            spare: None,
            enabled,
        }
    }

    /// The fixed calibration offset, added to camera-frame positions (zero without noise).
    pub fn calibration(&self) -> Vector3<f64> {
        self.calibration
    }

    /// Dynamic noise on one reported position (unchanged without noise).
    pub fn perturb(&mut self, p: Polar) -> Polar {
        if !self.enabled {
            return p;
        }
        let d = self.gaussian() * SIGMA_DISTANCE_PERCENT;
        let h = self.gaussian() * SIGMA_HORIZONTAL_DEG;
        let v = self.gaussian() * SIGMA_VERTICAL_DEG;
        Polar {
            distance: p.distance + d * p.distance / 100.0,
            horizontal: p.horizontal + h,
            vertical: p.vertical + v,
        }
    }

    /// A standard normal value (Box–Muller; both values of a pair are used).
    fn gaussian(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        // 1 − U is in (0, 1], so the logarithm is finite.
        let u1 = 1.0 - self.rng.random::<f64>();
        let u2 = self.rng.random::<f64>();
        let r = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (std::f64::consts::TAU * u2).sin_cos();
        self.spare = Some(r * s);
        r * c
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stats(xs: &[f64]) -> (f64, f64) {
        let n = xs.len() as f64;
        let mean = xs.iter().sum::<f64>() / n;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
        (mean, var.sqrt())
    }

    #[test]
    fn off_is_exact() {
        let mut n = Noise::new(1, 2, false);
        assert_eq!(n.calibration(), Vector3::zeros());
        let p = Polar {
            distance: 3.0,
            horizontal: 10.0,
            vertical: -20.0,
        };
        assert_eq!(n.perturb(p), p);
    }

    #[test]
    fn same_seed_same_noise_and_streams_differ() {
        let p = Polar {
            distance: 10.0,
            ..Polar::default()
        };
        let (mut a, mut b, mut c) = (
            Noise::new(7, 1, true),
            Noise::new(7, 1, true),
            Noise::new(7, 2, true),
        );
        assert_eq!(a.calibration(), b.calibration());
        assert_ne!(a.calibration(), c.calibration());
        for _ in 0..10 {
            assert_eq!(a.perturb(p), b.perturb(p));
        }
        assert_ne!(a.perturb(p), c.perturb(p));
        assert_ne!(Noise::new(8, 1, true).calibration(), b.calibration());
    }

    #[test]
    fn calibration_within_bounds_and_sigmas_as_configured() {
        for s in 0..200 {
            let c = Noise::new(s, 0, true).calibration();
            assert!(c.iter().all(|x| x.abs() <= CALIBRATION), "{c:?}");
        }
        let mut n = Noise::new(3, 0, true);
        let p = Polar {
            distance: 20.0,
            ..Polar::default()
        };
        let samples: Vec<Polar> = (0..20_000).map(|_| n.perturb(p)).collect();
        let count = samples.len() as f64;
        let d: Vec<f64> = samples.iter().map(|q| q.distance - 20.0).collect();
        let h: Vec<f64> = samples.iter().map(|q| q.horizontal).collect();
        let v: Vec<f64> = samples.iter().map(|q| q.vertical).collect();
        for (xs, sigma) in [
            (d, SIGMA_DISTANCE_PERCENT * 20.0 / 100.0),
            (h, SIGMA_HORIZONTAL_DEG),
            (v, SIGMA_VERTICAL_DEG),
        ] {
            let (mean, sd) = stats(&xs);
            // Mean within 5 standard errors, σ within 3 %.
            assert!(
                mean.abs() < 5.0 * sigma / count.sqrt(),
                "mean {mean} σ {sigma}"
            );
            assert!((sd / sigma - 1.0).abs() < 0.03, "sd {sd} σ {sigma}");
        }
    }
}
