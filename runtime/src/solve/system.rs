//! The equations as every method integrates them: the first-order system y = (q, q̇, z), its
//! right-hand side ẏ = (q̇, M⁻¹f, ż) with the forward sensitivities (s, ṡ, s_z) each, its
//! Jacobian blocks and root functions, the work counters, and the faults noted for the driver
//! to report. A model without first-order states (k = 0) has y = (q, q̇) and runs none of
//! their functions. Nothing here names a solver library.

use std::cell::{Cell, RefCell};

use super::linalg::Workspace;
use super::{Sensitivity, SolveError};
use crate::equations::cholesky::cholesky_solve;
use crate::equations::dynamics::{BaseInput, Direction, Dynamics, base_at};

/// What went wrong inside a right-hand side or Jacobian evaluation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Fault {
    NonFinite(f64),
    NotPositiveDefinite(f64, usize),
}

/// The equations of one solve.
pub(super) struct System<'m> {
    pub(super) dynamics: &'m dyn Dynamics,
    /// The base input (the pulse, or T1's motion) at t (s).
    pub(super) base: &'m dyn Fn(f64) -> BaseInput,
    pub(super) n: usize,
    /// Number of first-order states.
    pub(super) k: usize,
    /// Length of the state (q, q̇, z) and of each sensitivity's block: 2n + k.
    pub(super) len: usize,
    /// The forward sensitivities integrated with the state, each as (s, ṡ, s_z) after it.
    pub(super) sensitivities: &'m [Sensitivity<'m>],
    pub(super) nroots: usize,
    /// Expose the root functions to the solver's root finder.
    pub(super) use_roots: bool,
    pub(super) y0: &'m [f64],
    pub(super) work: RefCell<Workspace>,
    pub(super) rhs_evals: Cell<usize>,
    pub(super) jacobian_evals: Cell<usize>,
    pub(super) jac_mul_evals: Cell<usize>,
    pub(super) root_evals: Cell<usize>,
    /// The first fault since the last accepted step.
    pub(super) fault: Cell<Option<Fault>>,
}

impl System<'_> {
    pub(super) fn note_fault(&self, fault: Fault) {
        if self.fault.get().is_none() {
            self.fault.set(Some(fault));
        }
    }

    /// Number of states: 2n + k, and 2n + k more per sensitivity.
    pub(super) fn nstates(&self) -> usize {
        self.len * (1 + self.sensitivities.len())
    }

    /// The state's parts (q, q̇, z) of `y`.
    fn parts<'y>(&self, y: &'y [f64]) -> (&'y [f64], &'y [f64], &'y [f64]) {
        let n = self.n;
        (&y[..n], &y[n..2 * n], &y[2 * n..self.len])
    }

    /// M and f at (t, y = (q, q̇, z)), M factored in `work` and q̈ = M⁻¹f in `work.qdd`: the
    /// base input at t, and false (a fault noted, q̈ NaN) on a non-positive pivot.
    fn accelerations(&self, y: &[f64], t: f64, work: &mut Workspace) -> (BaseInput, bool) {
        let base = base_at(self.base, t);
        let (q, qd, z) = self.parts(y);
        match work.eval_qdd(self.dynamics, &base, q, qd, z) {
            Ok(()) => (base, true),
            Err(pivot) => {
                self.note_fault(Fault::NotPositiveDefinite(t, pivot));
                (base, false)
            }
        }
    }

    /// ẏ = (q̇, M⁻¹f, ż) at (t, y), and for each sensitivity (s, ṡ, s_z):
    /// (ṡ, M⁻¹·δR, δż).
    pub(super) fn rhs(&self, y: &[f64], t: f64, out: &mut [f64]) {
        self.rhs_evals.set(self.rhs_evals.get() + 1);
        let (n, k, len) = (self.n, self.k, self.len);
        let (q, qd, z) = self.parts(y);
        let mut work = self.work.borrow_mut();
        let (base, _) = self.accelerations(y, t, &mut work);
        out[..n].copy_from_slice(qd);
        out[n..2 * n].copy_from_slice(&work.qdd);
        if k > 0 {
            self.dynamics.rates(&base, q, qd, z, &mut out[2 * n..len]);
        }
        let Workspace { mass, qdd, tmp, .. } = &mut *work;
        for (j, sensitivity) in self.sensitivities.iter().enumerate() {
            let block = len * (j + 1);
            let (s, sd, sz) = self.parts(&y[block..block + len]);
            let direction = Direction {
                a_v: (sensitivity.pulse)(t),
                // the base input does not depend on the parameters, nor the time (δt = 0)
                base: BaseInput::default(),
                q: s,
                qd: sd,
                z: sz,
                qdd,
                params: &sensitivity.params,
            };
            self.dynamics
                .force_tangent(&base, q, qd, z, qdd, &direction, tmp);
            cholesky_solve(mass, n, tmp);
            out[block..block + n].copy_from_slice(sd);
            out[block + n..block + 2 * n].copy_from_slice(tmp);
            if k > 0 {
                let rates = &mut out[block + 2 * n..block + len];
                self.dynamics
                    .rate_tangent(&base, q, qd, z, &direction, rates);
            }
        }
        if out.iter().any(|v| !v.is_finite()) {
            self.note_fault(Fault::NonFinite(t));
        }
    }

    /// The second derivative of the state along the motion beyond ẏ's: q⃛ (rad/s³, into
    /// `out`'s first n values) and z̈ (its k after) at (t, y = (q, q̇, z)) whose rates are
    /// `ydot` (2n + k): the rate of M·q̈ = f along the motion, `M·q⃛ = ∂f/∂t + ∂f/∂a_v·ȧ_v +
    /// ∂(f − M·q̈)/∂q·q̇ + ∂f/∂q̇·q̈ + ∂f/∂z·ż` (the generated force tangent), and z̈ the rates'
    /// tangent along the same direction (δt = 1); the base input's rate (ȧ_v, or ḃ for the
    /// equations driven at T1) by a central difference over `dt` (s). `zero_params` holds a
    /// zero per parameter.
    pub(super) fn acceleration_rate(
        &self,
        y: &[f64],
        ydot: &[f64],
        t: f64,
        dt: f64,
        zero_params: &[f64],
        out: &mut [f64],
    ) {
        let (n, len) = (self.n, self.len);
        let (q, qd, z) = self.parts(y);
        let mut work = self.work.borrow_mut();
        let (base, factored) = self.accelerations(y, t, &mut work);
        if !factored {
            out.fill(f64::NAN);
            return;
        }
        let (after, before) = ((self.base)(t + dt), (self.base)(t - dt));
        let rate = |a: f64, b: f64| (a - b) / (2.0 * dt);
        let direction = Direction {
            a_v: rate(after.a_x, before.a_x),
            base: BaseInput {
                a_x: rate(after.a_x, before.a_x),
                a_y: rate(after.a_y, before.a_y),
                rot: rate(after.rot, before.rot),
                omega: rate(after.omega, before.omega),
                alpha: rate(after.alpha, before.alpha),
                t: 1.0,
            },
            q: qd,
            qd: &ydot[n..2 * n],
            z: &ydot[2 * n..len],
            qdd: &ydot[n..2 * n],
            params: zero_params,
        };
        let (jerk, rates) = out.split_at_mut(n);
        self.dynamics
            .force_tangent(&base, q, qd, z, &ydot[n..2 * n], &direction, jerk);
        cholesky_solve(&work.mass, n, jerk);
        if self.k > 0 {
            self.dynamics
                .rate_tangent(&base, q, qd, z, &direction, &mut rates[..self.k]);
        }
    }

    /// Evaluates q̈ and the blocks M⁻¹A (in `jac_q`) and M⁻¹B (in `jac_qd`), row-major; with
    /// first-order states also M⁻¹·∂f/∂z (`force_z`), ∂ż/∂q, ∂ż/∂q̇ and ∂ż/∂z.
    pub(super) fn jacobian_blocks(&self, y: &[f64], t: f64, work: &mut Workspace) {
        let (n, k) = (self.n, self.k);
        let (q, qd, z) = self.parts(y);
        let (base, factored) = self.accelerations(y, t, work);
        if !factored {
            work.jac_q.fill(f64::NAN);
            work.jac_qd.fill(f64::NAN);
            work.force_z.fill(f64::NAN);
            return;
        }
        let Workspace {
            mass,
            qdd,
            jac_q,
            jac_qd,
            force_z,
            rate_q,
            rate_qd,
            rate_z,
            tmp,
            ..
        } = work;
        self.dynamics.jacobian(&base, q, qd, z, qdd, jac_q, jac_qd);
        if k > 0 {
            self.dynamics
                .rate_jacobian(&base, q, qd, z, force_z, rate_q, rate_qd, rate_z);
        }
        // columns of M⁻¹A, M⁻¹B and M⁻¹·∂f/∂z, solved through the Cholesky factor in `mass`
        for (block, columns) in [(jac_q, n), (jac_qd, n), (force_z, k)] {
            for j in 0..columns {
                for i in 0..n {
                    tmp[i] = block[i * columns + j];
                }
                cholesky_solve(mass, n, tmp);
                for i in 0..n {
                    block[i * columns + j] = tmp[i];
                }
            }
        }
    }

    /// Writes the dense Jacobian ∂ẏ/∂y (column-major) into `jac`:
    /// `[[0, I, 0], [M⁻¹A, M⁻¹B, M⁻¹·∂f/∂z], [∂ż/∂q, ∂ż/∂q̇, ∂ż/∂z]]`.
    ///
    /// With sensitivities, the state's block is repeated down the diagonal and the coupling of
    /// the sensitivities to the state, which needs second derivatives, is left out: the
    /// matrix only serves the Newton iteration, which converges with it because the system is
    /// block lower-triangular (the state does not depend on the sensitivities).
    pub(super) fn jacobian(&self, y: &[f64], t: f64, jac: &mut [f64]) {
        self.jacobian_evals.set(self.jacobian_evals.get() + 1);
        let (n, k, len) = (self.n, self.k, self.len);
        let m = self.nstates();
        let mut work = self.work.borrow_mut();
        self.jacobian_blocks(y, t, &mut work);
        if m > len {
            jac.fill(0.0);
        }
        for block in (0..m).step_by(len) {
            for j in 0..n {
                // column j: ∂/∂q_j = (0, M⁻¹A[:, j], ∂ż/∂q[:, j])
                let col = &mut jac[(block + j) * m + block..(block + j) * m + block + len];
                col[..n].fill(0.0);
                for i in 0..n {
                    col[n + i] = work.jac_q[i * n + j];
                }
                for i in 0..k {
                    col[2 * n + i] = work.rate_q[i * n + j];
                }
                // column n + j: ∂/∂q̇_j = (e_j, M⁻¹B[:, j], ∂ż/∂q̇[:, j])
                let at = (block + n + j) * m + block;
                let col = &mut jac[at..at + len];
                col[..n].fill(0.0);
                col[j] = 1.0;
                for i in 0..n {
                    col[n + i] = work.jac_qd[i * n + j];
                }
                for i in 0..k {
                    col[2 * n + i] = work.rate_qd[i * n + j];
                }
            }
            for j in 0..k {
                // column 2n + j: ∂/∂z_j = (0, M⁻¹·∂f/∂z[:, j], ∂ż/∂z[:, j])
                let at = (block + 2 * n + j) * m + block;
                let col = &mut jac[at..at + len];
                col[..n].fill(0.0);
                for i in 0..n {
                    col[n + i] = work.force_z[i * k + j];
                }
                for i in 0..k {
                    col[2 * n + i] = work.rate_z[i * k + j];
                }
            }
        }
        if jac.iter().any(|v| !v.is_finite()) {
            self.note_fault(Fault::NonFinite(t));
        }
    }

    /// (∂ẏ/∂y)·v, from a fresh Jacobian evaluation.
    pub(super) fn jac_mul(&self, y: &[f64], t: f64, v: &[f64], out: &mut [f64]) {
        self.jac_mul_evals.set(self.jac_mul_evals.get() + 1);
        let (n, k, len) = (self.n, self.k, self.len);
        let mut work = self.work.borrow_mut();
        self.jacobian_blocks(y, t, &mut work);
        // block-diagonal, as `jacobian`
        for (v, out) in v.chunks_exact(len).zip(out.chunks_exact_mut(len)) {
            let (vq, rest) = v.split_at(n);
            let (vqd, vz) = rest.split_at(n);
            out[..n].copy_from_slice(vqd);
            for i in 0..n {
                let mut s = 0.0;
                for j in 0..n {
                    s += work.jac_q[i * n + j] * vq[j] + work.jac_qd[i * n + j] * vqd[j];
                }
                for (j, v) in vz.iter().enumerate() {
                    s += work.force_z[i * k + j] * v;
                }
                out[n + i] = s;
            }
            for i in 0..k {
                let mut s = 0.0;
                for j in 0..n {
                    s += work.rate_q[i * n + j] * vq[j] + work.rate_qd[i * n + j] * vqd[j];
                }
                for (j, v) in vz.iter().enumerate() {
                    s += work.rate_z[i * k + j] * v;
                }
                out[2 * n + i] = s;
            }
        }
    }

    /// The root functions at the state `y` at time `t` (s), whose base input they may read.
    pub(super) fn roots(&self, y: &[f64], t: f64, out: &mut [f64]) {
        let (q, qd, z) = self.parts(y);
        self.dynamics.roots(&base_at(self.base, t), q, qd, z, out);
    }
}

impl System<'_> {
    /// The equations of `dynamics` under the base input `base` (at t in s), with the state
    /// followed by each sensitivity's (s, ṡ, s_z); `y0` the initial state.
    pub(super) fn new<'m>(
        dynamics: &'m dyn Dynamics,
        base: &'m dyn Fn(f64) -> BaseInput,
        sensitivities: &'m [Sensitivity<'m>],
        use_roots: bool,
        y0: &'m [f64],
    ) -> System<'m> {
        let (n, k) = (dynamics.layout().n(), dynamics.layout().k());
        System {
            dynamics,
            base,
            n,
            k,
            len: 2 * n + k,
            sensitivities,
            nroots: dynamics.layout().roots.len(),
            use_roots,
            y0,
            work: RefCell::new(Workspace::with_states(n, k)),
            rhs_evals: Cell::new(0),
            jacobian_evals: Cell::new(0),
            jac_mul_evals: Cell::new(0),
            root_evals: Cell::new(0),
            fault: Cell::new(None),
        }
    }

    /// The first fault noted since the last call, as the error it is, and cleared.
    pub(super) fn take_fault(&self) -> Option<SolveError> {
        self.fault.take().map(|fault| match fault {
            Fault::NonFinite(t) => SolveError::NonFinite {
                t,
                what: "right-hand side",
            },
            Fault::NotPositiveDefinite(t, pivot) => {
                SolveError::MassNotPositiveDefinite { t, pivot }
            }
        })
    }
}
