//! Spark-RS's ground-truth predicates, `(mypos X Y Z)(myorien DEG)(myquat W X Y Z)` at the top
//! level of a perception (the server's training option). They stay [`Percept::Other`] in the
//! percept list, so a perception is written back byte for byte; this module reads them.

use super::perception::{Percept, Perception};
use crate::number::parse_f64;
use crate::sexp::Sexp;

/// The torso's true pose, as the server reports it with ground truth on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GroundTruth {
    /// Torso centre in the world frame, m.
    pub position: [f64; 3],
    /// Heading of the robot's forward axis counter-clockwise from world +x, degrees.
    pub heading_deg: f64,
    /// Torso orientation as a unit quaternion `[w, x, y, z]`.
    pub orientation: [f64; 4],
}

/// The numbers of `(NAME N...)` if `sexp` is that predicate with exactly `N` finite numbers.
fn numbers<const N: usize>(sexp: &Sexp, name: &str) -> Option<[f64; N]> {
    let items = sexp.as_list()?;
    let (head, rest) = items.split_first()?;
    if head.as_atom()? != name || rest.len() != N {
        return None;
    }
    let mut out = [0.0; N];
    for (slot, item) in out.iter_mut().zip(rest) {
        *slot = parse_f64(item.as_atom()?).filter(|v| v.is_finite())?;
    }
    Some(out)
}

impl Perception {
    /// The ground-truth pose, when the perception carries all three predicates.
    pub fn ground_truth(&self) -> Option<GroundTruth> {
        let (mut position, mut heading, mut orientation) = (None, None, None);
        for p in &self.percepts {
            let Percept::Other(sexp) = p else { continue };
            position = position.or_else(|| numbers::<3>(sexp, "mypos"));
            heading = heading.or_else(|| numbers::<1>(sexp, "myorien").map(|[h]| h));
            orientation = orientation.or_else(|| numbers::<4>(sexp, "myquat"));
        }
        Some(GroundTruth {
            position: position?,
            heading_deg: heading?,
            orientation: orientation?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_the_three_predicates_and_keeps_the_bytes() {
        let msg = "(time (now 1.00))(GS (t 0.00) (pm BeforeKickOff))(mypos 0.1000 -1.0000 0.3850)\
                   (myorien 90.0000)(myquat 1.0000 0.0000 0.0000 0.0000)(HJ (n hj1) (ax 0.00))";
        let p = Perception::parse(msg.as_bytes()).unwrap();
        let gt = p.ground_truth().unwrap();
        assert_eq!(gt.position, [0.1, -1.0, 0.385]);
        assert_eq!(gt.heading_deg, 90.0);
        assert_eq!(gt.orientation, [1.0, 0.0, 0.0, 0.0]);
        assert_eq!(p.to_string(), msg);
    }

    #[test]
    fn missing_or_malformed_is_none() {
        for msg in [
            "(time (now 1.00))(mypos 0 0 0)(myorien 0)",
            "(mypos 0 0)(myorien 0)(myquat 1 0 0 0)",
            "(mypos 0 0 nan)(myorien 0)(myquat 1 0 0 0)",
        ] {
            let p = Perception::parse(msg.as_bytes()).unwrap();
            assert_eq!(p.ground_truth(), None, "{msg}");
        }
    }
}
