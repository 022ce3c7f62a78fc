//! Small dense linear algebra: on the mass matrix, buffers allocated once per solve around
//! the equations' Cholesky ([`crate::equations::cholesky`]); and the LU with partial pivoting
//! of the default BDF's n×n Newton matrix.

use super::SolveError;
use crate::equations::cholesky::{cholesky_solve, factor_and_solve};
use crate::equations::dynamics::{BaseInput, Dynamics, base_at};
use crate::equations::lanes::{BaseLanes, F64x4, LANES};

/// Preallocated buffers for one model of n coordinates: mass matrix and its Cholesky factor,
/// forces, accelerations and the two Jacobian blocks.
#[derive(Clone, Debug)]
pub struct Workspace {
    pub(super) n: usize,
    /// M (n·n, row-major); after `eval_qdd` its lower triangle holds L, M = L·Lᵀ.
    pub(super) mass: Vec<f64>,
    pub(super) force: Vec<f64>,
    pub(super) qdd: Vec<f64>,
    pub(super) jac_q: Vec<f64>,
    pub(super) jac_qd: Vec<f64>,
    /// The first-order states' blocks: M⁻¹·∂f/∂z (n·k), ∂ż/∂q, ∂ż/∂q̇ (k·n), ∂ż/∂z (k·k);
    /// empty for k = 0.
    pub(super) force_z: Vec<f64>,
    pub(super) rate_q: Vec<f64>,
    pub(super) rate_qd: Vec<f64>,
    pub(super) rate_z: Vec<f64>,
    pub(super) tmp: Vec<f64>,
}

impl Workspace {
    /// Buffers for a model of `n` coordinates and no first-order states.
    pub fn new(n: usize) -> Self {
        Self::with_states(n, 0)
    }

    /// Buffers for a model of `n` coordinates and `k` first-order states.
    pub fn with_states(n: usize, k: usize) -> Self {
        Self {
            n,
            mass: vec![0.0; n * n],
            force: vec![0.0; n],
            qdd: vec![0.0; n],
            jac_q: vec![0.0; n * n],
            jac_qd: vec![0.0; n * n],
            force_z: vec![0.0; n * k],
            rate_q: vec![0.0; k * n],
            rate_qd: vec![0.0; k * n],
            rate_z: vec![0.0; k * k],
            tmp: vec![0.0; n],
        }
    }

    /// Number of coordinates.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Evaluates M and f, factors M and leaves q̈ = M⁻¹f in `self.qdd`.
    /// On a non-positive pivot, returns its index and fills `qdd` with NaN.
    pub(super) fn eval_qdd(
        &mut self,
        dynamics: &dyn Dynamics,
        base: &BaseInput,
        q: &[f64],
        qd: &[f64],
        z: &[f64],
    ) -> Result<(), usize> {
        dynamics.mass_and_force(base, q, qd, z, &mut self.mass, &mut self.force);
        self.qdd.copy_from_slice(&self.force);
        factor_and_solve(&mut self.mass, &mut self.qdd).inspect_err(|_| self.qdd.fill(f64::NAN))
    }
}

/// Accelerations q̈ (rad/s²) = M(q)⁻¹·f(b, q, q̇, z) at one instant, for the output channels.
///
/// `base` is the base input (the pulse or T1's motion), `t` the time (s, used only in the error), `q` (rad),
/// `qd` (rad/s) and `qdd` have length n = `work.n()`, `z` the k first-order states. Does not
/// allocate.
#[allow(clippy::too_many_arguments)]
pub fn accelerations(
    dynamics: &dyn Dynamics,
    t: f64,
    base: &BaseInput,
    q: &[f64],
    qd: &[f64],
    z: &[f64],
    qdd: &mut [f64],
    work: &mut Workspace,
) -> Result<(), SolveError> {
    let result = work.eval_qdd(dynamics, base, q, qd, z);
    qdd.copy_from_slice(&work.qdd);
    checked(result, t, qdd)
}

/// One output sample through [`Dynamics::sample`]: q̈ into `qdd` and every channel into `out`,
/// with the errors of [`accelerations`]. Does not allocate.
#[allow(clippy::too_many_arguments)]
pub fn sample(
    dynamics: &dyn Dynamics,
    t: f64,
    base: &BaseInput,
    q: &[f64],
    qd: &[f64],
    z: &[f64],
    qdd: &mut [f64],
    out: &mut [f64],
) -> Result<(), SolveError> {
    let result = dynamics.sample(base, q, qd, z, qdd, out);
    checked(result, t, qdd)
}

/// Every channel at each of the samples at `times` (s) into `rows` (row-major, the model's nc
/// channels a sample, from its start), from `states` (q, q̇ then z of each sample, 2n + k
/// values a sample) and the base input `base(t)` (with its time): four samples at a time
/// through [`Dynamics::sample_lanes`], the rest one at a time through [`sample`], every row
/// bit for bit what [`sample`] gives. A sample whose M is not positive definite or whose q̈ is
/// not finite gives the first such sample's error, as [`sample`] gives it.
pub fn sample_rows(
    dynamics: &dyn Dynamics,
    times: &[f64],
    base: &dyn Fn(f64) -> BaseInput,
    states: &[f64],
    rows: &mut [f64],
) -> Result<(), SolveError> {
    let layout = dynamics.layout();
    let (n, k, nc) = (layout.n(), layout.k(), layout.channels.len());
    let len = layout.state_len();
    let rows = &mut rows[..times.len() * nc];
    let states = &states[..times.len() * len];
    let mut qdd = vec![0.0; n];
    let (mut q4, mut qd4) = (vec![F64x4::default(); n], vec![F64x4::default(); n]);
    let mut z4 = vec![F64x4::default(); k];
    let mut qdd4 = vec![F64x4::default(); n];
    let whole = times.len() / LANES * LANES;
    let one = |k: usize| {
        let y = &states[k * len..(k + 1) * len];
        let (q, rest) = y.split_at(n);
        let (qd, z) = rest.split_at(n);
        (q, qd, z)
    };
    for s in (0..whole).step_by(LANES) {
        let bases: [BaseInput; LANES] = std::array::from_fn(|l| base_at(base, times[s + l]));
        for l in 0..LANES {
            let (q, qd, z) = one(s + l);
            for i in 0..n {
                (q4[i].0[l], qd4[i].0[l]) = (q[i], qd[i]);
            }
            for i in 0..k {
                z4[i].0[l] = z[i];
            }
        }
        let group = &mut rows[s * nc..(s + LANES) * nc];
        let lanes = BaseLanes::new(bases);
        let solved = dynamics.sample_lanes(&lanes, &q4, &qd4, &z4, &mut qdd4, group);
        if solved.is_err() || !qdd4.iter().all(|v| v.is_finite()) {
            // which sample failed, and how, is the scalar function's to say
            for (l, row) in group.chunks_exact_mut(nc.max(1)).enumerate() {
                let (q, qd, z) = one(s + l);
                let (t, b) = (times[s + l], &bases[l]);
                sample(dynamics, t, b, q, qd, z, &mut qdd, &mut row[..nc])?;
            }
        }
    }
    for s in whole..times.len() {
        let (q, qd, z) = one(s);
        let row = &mut rows[s * nc..(s + 1) * nc];
        let t = times[s];
        sample(dynamics, t, &base_at(base, t), q, qd, z, &mut qdd, row)?;
    }
    Ok(())
}

/// The error of accelerations `qdd` at time `t` (s) whose solve gave `result`.
fn checked(result: Result<(), usize>, t: f64, qdd: &[f64]) -> Result<(), SolveError> {
    match result {
        Err(pivot) => Err(SolveError::MassNotPositiveDefinite { t, pivot }),
        Ok(()) if qdd.iter().any(|v| !v.is_finite()) => Err(SolveError::NonFinite {
            t,
            what: "acceleration",
        }),
        Ok(()) => Ok(()),
    }
}

/// The sensitivity accelerations `s̈ = M⁻¹·δR` along `direction` (see
/// [`Dynamics::force_tangent`]), after [`accelerations`] at the same instant, whose factor
/// of M in `work` it reuses; `qdd` are those accelerations. Does not allocate.
#[allow(clippy::too_many_arguments)]
pub fn tangent_accelerations(
    dynamics: &dyn Dynamics,
    base: &BaseInput,
    q: &[f64],
    qd: &[f64],
    z: &[f64],
    qdd: &[f64],
    direction: &crate::equations::dynamics::Direction<'_>,
    sdd: &mut [f64],
    work: &Workspace,
) {
    dynamics.force_tangent(base, q, qd, z, qdd, direction, sdd);
    cholesky_solve(&work.mass, work.n, sdd);
}

/// LU factorisation with partial pivoting of the row-major n·n `a` in place; false if a pivot
/// is zero or not finite.
#[inline(always)]
pub(super) fn lu_in_place(a: &mut [f64], n: usize, pivots: &mut [usize]) -> bool {
    for k in 0..n {
        let mut p = k;
        for i in k + 1..n {
            if a[i * n + k].abs() > a[p * n + k].abs() {
                p = i;
            }
        }
        pivots[k] = p;
        if p != k {
            for j in 0..n {
                a.swap(k * n + j, p * n + j);
            }
        }
        let pivot = a[k * n + k];
        if pivot == 0.0 || !pivot.is_finite() {
            return false;
        }
        let inv = 1.0 / pivot;
        for i in k + 1..n {
            let l = a[i * n + k] * inv;
            a[i * n + k] = l;
            for j in k + 1..n {
                a[i * n + j] -= l * a[k * n + j];
            }
        }
    }
    true
}

/// Solves A·x = b in place with the factors of [`lu_in_place`].
#[inline(always)]
pub(super) fn lu_solve(lu: &[f64], n: usize, pivots: &[usize], b: &mut [f64]) {
    for (k, &p) in pivots[..n].iter().enumerate() {
        b.swap(k, p);
    }
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= lu[i * n + k] * b[k];
        }
        b[i] = s;
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= lu[i * n + k] * b[k];
        }
        b[i] = s / lu[i * n + i];
    }
}
