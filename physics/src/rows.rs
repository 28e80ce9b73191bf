//! Constraint rows as ODE's joints produce them (`getInfo2`): a Jacobian row per body, the
//! right-hand side `c` (a velocity), the constraint force mixing `cfm` and the force bounds.
//!
//! A row asks `J₁·v₁ + J₂·v₂ = c − cfm·λ` of the velocities after the step, with the row's
//! force `λ` inside `[lo, hi]`; at a bound the equation becomes an inequality (ODE's boxed
//! LCP, solved exactly by [`super::solve`]).

/// One constraint row.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Row {
    /// Jacobian for the first body: linear (0..3) and angular (3..6) parts.
    pub j1: [f64; 6],
    /// Jacobian for the second body (ignored when the constraint has none).
    pub j2: [f64; 6],
    /// Right-hand side, a velocity (ODE's `c`, already multiplied by the frame rate).
    pub c: f64,
    /// Constraint force mixing (unscaled, as ODE's `cfm`).
    pub cfm: f64,
    /// Lower force bound (`-∞` for none).
    pub lo: f64,
    /// Upper force bound (`+∞` for none).
    pub hi: f64,
}

impl Row {
    /// An equality row (unbounded force).
    pub fn equality(j1: [f64; 6], j2: [f64; 6], c: f64, cfm: f64) -> Row {
        Row {
            j1,
            j2,
            c,
            cfm,
            lo: f64::NEG_INFINITY,
            hi: f64::INFINITY,
        }
    }

    /// Whether the force is unbounded both ways (always an equality).
    pub fn is_free(&self) -> bool {
        self.lo == f64::NEG_INFINITY && self.hi == f64::INFINITY
    }
}

/// Where a bounded row's force stands in the active-set solve.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Status {
    /// Inside its bounds: the row holds as an equation.
    #[default]
    Free,
    /// At its lower bound.
    AtLo,
    /// At its upper bound.
    AtHi,
}

/// The rows between one or two bodies (one joint or one contact point).
#[derive(Debug, Clone, PartialEq)]
pub struct Constraint {
    /// Index of the first body (ODE's body1).
    pub b1: usize,
    /// The second body, `None` for the static world.
    pub b2: Option<usize>,
    /// First row in the row list.
    pub first: usize,
    /// Number of rows.
    pub len: usize,
}

/// A step's constraint rows and, after the solve, their forces.
#[derive(Debug, Clone, Default)]
pub struct RowSet {
    /// All rows, each constraint's contiguous.
    pub rows: Vec<Row>,
    /// The constraints.
    pub constraints: Vec<Constraint>,
    /// Per row: the warm-start status going in, the solved one coming out.
    pub status: Vec<Status>,
    /// Per row: the solved force λ (N or N·m).
    pub lambda: Vec<f64>,
}

impl RowSet {
    /// Clears everything, keeping the allocations.
    pub fn clear(&mut self) {
        self.rows.clear();
        self.constraints.clear();
        self.status.clear();
        self.lambda.clear();
    }

    /// Adds a constraint made of `rows` with their warm-start statuses; returns its index.
    pub fn push(
        &mut self,
        b1: usize,
        b2: Option<usize>,
        rows: impl IntoIterator<Item = (Row, Status)>,
    ) -> usize {
        let first = self.rows.len();
        for (r, s) in rows {
            self.rows.push(r);
            // A warm start may not hold a row at a bound it does not have.
            let s = match s {
                Status::AtLo if r.lo == f64::NEG_INFINITY => Status::Free,
                Status::AtHi if r.hi == f64::INFINITY => Status::Free,
                s => s,
            };
            self.status.push(s);
            self.lambda.push(0.0);
        }
        self.constraints.push(Constraint {
            b1,
            b2,
            first,
            len: self.rows.len() - first,
        });
        self.constraints.len() - 1
    }
}

/// `a · b` over six components.
#[inline]
pub(crate) fn dot6(a: &[f64; 6], b: &[f64; 6]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3] + a[4] * b[4] + a[5] * b[5]
}
