//! The interface between a model's equations and the solver: generated or interpreted.
//!
//! A model is `M(q)·q̈ = f(b(t), q, q̇, z)` with n link angles q, the base input b
//! ([`BaseInput`]: the seat's acceleration for the seat-driven equations, T1's motion for
//! the equations driven at T1, and the time) and k first-order states z (a muscle's
//! activation, a reflex's lag) with rates `ż = g(b(t), q, q̇, z)`: the state is y = (q, q̇, z).
//! A model without first-order states (k = 0) reads none and needs none of their functions,
//! whose defaults are for it.
//! Matrices are row-major slices; nothing here allocates but the default `sample_lanes`
//! (the interpreter's).

use super::lanes::{BaseLanes, F64x4, LANES};

/// Names and units of a model's coordinates, channels and root functions.
#[derive(Clone, Debug, PartialEq)]
pub struct Layout {
    /// The model's name.
    pub name: String,
    /// Link names, from the seat up; one coordinate θ (rad) each.
    pub links: Vec<String>,
    /// Pivot names, from the seat up.
    pub pivots: Vec<String>,
    /// Output channels, in the order `channels` writes them.
    pub channels: Vec<ChannelInfo>,
    /// Names of the root functions, in the order `roots` writes them.
    pub roots: Vec<String>,
    /// Parameter paths, in the order of the parameter vector.
    pub parameters: Vec<String>,
    /// Names of the first-order states z, in the order of the state vector after q and q̇;
    /// none for a model without muscles.
    pub states: Vec<String>,
}

/// What a channel measures, as codegen derives it (and gives its unit): the runtime tells a
/// channel's kind by this, never by its name; the one list is codegen's.
pub use whiplash_codegen::ChannelKind;

/// One output channel.
#[derive(Clone, Debug, PartialEq)]
pub struct ChannelInfo {
    /// Snake-case name (`moment_oc`).
    pub name: String,
    /// Unit (`N*m`), the kind's.
    pub unit: String,
    /// What it measures.
    pub kind: ChannelKind,
    /// Auxiliary channels feed the criteria and are not written to `channels.csv`.
    pub auxiliary: bool,
}

impl ChannelInfo {
    /// Whether the channel is a 0/1 flag (`hr_contact`): never filtered, never differentiated.
    pub fn is_flag(&self) -> bool {
        self.kind == ChannelKind::Flag
    }
}

impl Layout {
    /// Number of coordinates.
    pub fn n(&self) -> usize {
        self.links.len()
    }

    /// Number of first-order states.
    pub fn k(&self) -> usize {
        self.states.len()
    }

    /// Length of the state y = (q, q̇, z): 2n + k.
    pub fn state_len(&self) -> usize {
        2 * self.links.len() + self.states.len()
    }

    /// Index of the channel `name`.
    pub fn channel(&self, name: &str) -> Option<usize> {
        self.channels.iter().position(|c| c.name == name)
    }
}

/// A direction in the inputs of the equations, along which [`Dynamics::force_tangent`] and
/// [`Dynamics::channel_tangent`] differentiate: for the sensitivities to parameter j, the
/// state's sensitivities and the unit vector e_j (scaled as the caller likes).
#[derive(Clone, Copy, Debug)]
pub struct Direction<'a> {
    /// δa_v, the pulse's change (m/s² per unit of the direction); the equations driven at T1
    /// ignore it (their base input does not depend on the parameters).
    pub a_v: f64,
    /// δb, the base input's change, which the equations driven at T1 read in place of δa_v
    /// (the seat-driven ones ignore it but for its `t`): zero along a parameter, the base
    /// input's rate along time; its `t` is δt, zero along a parameter and one along time,
    /// read by every equation that reads the time.
    pub base: BaseInput,
    /// δq (n).
    pub q: &'a [f64],
    /// δq̇ (n).
    pub qd: &'a [f64],
    /// δz (k), the first-order states' change; empty for a model without them.
    pub z: &'a [f64],
    /// δq̈ (n); `force_tangent` holds q̈ fixed and ignores it.
    pub qdd: &'a [f64],
    /// δp, in the order of [`Layout::parameters`].
    pub params: &'a [f64],
}

/// A model's equations at fixed parameters.
pub trait Dynamics: Send {
    /// Names and sizes.
    fn layout(&self) -> &Layout;

    /// Whether these are the equations driven at T1, which read the whole [`BaseInput`]
    /// (the seat-driven ones read its `a_x` alone, and their force tangent its rate).
    fn driven(&self) -> bool {
        false
    }

    /// Mass matrix M(q) (n·n, row-major) and generalised forces f (n).
    fn mass_and_force(
        &self,
        base: &BaseInput,
        q: &[f64],
        qd: &[f64],
        z: &[f64],
        mass: &mut [f64],
        force: &mut [f64],
    );

    /// `∂f/∂q − ∂(M·q̈)/∂q` and `∂f/∂q̇` (each n·n, row-major) at accelerations `qdd`.
    #[allow(clippy::too_many_arguments)]
    fn jacobian(
        &self,
        base: &BaseInput,
        q: &[f64],
        qd: &[f64],
        z: &[f64],
        qdd: &[f64],
        jac_q: &mut [f64],
        jac_qd: &mut [f64],
    );

    /// Every channel at one instant.
    fn channels(
        &self,
        base: &BaseInput,
        q: &[f64],
        qd: &[f64],
        z: &[f64],
        qdd: &[f64],
        out: &mut [f64],
    );

    /// One sample: the accelerations q̈ = M⁻¹f (into `qdd`) and every channel (into `out`),
    /// the numbers of `mass_and_force`, a Cholesky solve and `channels`, from one set of
    /// shared values (a compiled model's with its polynomial sine and cosine,
    /// [`crate::equations::trig`], where the solver's functions take libm's: the two agree
    /// within an ulp's consequences). Returns the index of a non-positive pivot of M (then
    /// `out` is unset).
    fn sample(
        &self,
        base: &BaseInput,
        q: &[f64],
        qd: &[f64],
        z: &[f64],
        qdd: &mut [f64],
        out: &mut [f64],
    ) -> Result<(), usize>;

    /// [`Dynamics::sample`] for four samples at once, one per lane: their accelerations into
    /// `qdd` and their channels into `rows` (four rows of every channel, row-major), every lane
    /// bit for bit what `sample` gives for its sample. Returns a non-positive pivot's index if
    /// any lane's M has one (then which sample is `sample`'s to tell). This default calls
    /// `sample` lane by lane; the compiled models compute the four together.
    fn sample_lanes(
        &self,
        base: &BaseLanes,
        q: &[F64x4],
        qd: &[F64x4],
        z: &[F64x4],
        qdd: &mut [F64x4],
        rows: &mut [f64],
    ) -> Result<(), usize> {
        let nc = self.layout().channels.len();
        sample_each_lane(nc, base, q, qd, z, qdd, rows, |b, q, qd, z, qdd, row| {
            self.sample(b, q, qd, z, qdd, row)
        })
    }

    /// Root functions: their sign changes mark kinks of the right-hand side.
    fn roots(&self, base: &BaseInput, q: &[f64], qd: &[f64], z: &[f64], out: &mut [f64]);

    /// Total mechanical energy (J).
    fn energy(&self, base: &BaseInput, q: &[f64], qd: &[f64], z: &[f64]) -> f64;

    /// The parameter values, in the order of [`Layout::parameters`].
    fn parameters(&self) -> Vec<f64>;

    /// The directional derivative of the residual `f − M·q̈`, at fixed q̈, along `direction`
    /// (n values): the forcing of the sensitivity equations `M·s̈ = δR`.
    #[allow(clippy::too_many_arguments)]
    fn force_tangent(
        &self,
        base: &BaseInput,
        q: &[f64],
        qd: &[f64],
        z: &[f64],
        qdd: &[f64],
        direction: &Direction<'_>,
        out: &mut [f64],
    );

    /// The directional derivative of every root function along `direction` (δq, δq̇, δz, δp).
    fn root_tangent(
        &self,
        base: &BaseInput,
        q: &[f64],
        qd: &[f64],
        z: &[f64],
        direction: &Direction<'_>,
        out: &mut [f64],
    );

    /// The directional derivative of every channel along `direction`, q̈'s change included.
    #[allow(clippy::too_many_arguments)]
    fn channel_tangent(
        &self,
        base: &BaseInput,
        q: &[f64],
        qd: &[f64],
        z: &[f64],
        qdd: &[f64],
        direction: &Direction<'_>,
        out: &mut [f64],
    );

    /// The first-order states' rates ż (k values, into `out`). None for k = 0 (this default).
    fn rates(&self, base: &BaseInput, q: &[f64], qd: &[f64], z: &[f64], out: &mut [f64]) {
        let _ = (base, q, qd, z, out);
    }

    /// The Jacobian blocks of the first-order states, row-major: `∂f/∂z` (n·k), `∂ż/∂q` and
    /// `∂ż/∂q̇` (k·n each) and `∂ż/∂z` (k·k). None for k = 0 (this default).
    #[allow(clippy::too_many_arguments)]
    fn rate_jacobian(
        &self,
        base: &BaseInput,
        q: &[f64],
        qd: &[f64],
        z: &[f64],
        force_z: &mut [f64],
        rate_q: &mut [f64],
        rate_qd: &mut [f64],
        rate_z: &mut [f64],
    ) {
        let _ = (base, q, qd, z, force_z, rate_q, rate_qd, rate_z);
    }

    /// The directional derivative of the rates ż along `direction` (δt, δb, δq, δq̇, δz, δp;
    /// k values): the forcing of the states' sensitivities `ṡ_z`. None for k = 0 (this
    /// default).
    fn rate_tangent(
        &self,
        base: &BaseInput,
        q: &[f64],
        qd: &[f64],
        z: &[f64],
        direction: &Direction<'_>,
        out: &mut [f64],
    ) {
        let _ = (base, q, qd, z, direction, out);
    }

    /// The first-order states' initial values z₀ at the parameters (k values). None for
    /// k = 0 (this default).
    fn initial_states(&self, out: &mut [f64]) {
        let _ = out;
    }

    /// The directional derivative of z₀ along the parameters' direction `params` (k values):
    /// the initial sensitivities of the states. None for k = 0 (this default).
    fn initial_state_tangent(&self, params: &[f64], out: &mut [f64]) {
        let _ = (params, out);
    }
}

/// [`Dynamics::sample_lanes`] one lane after the other through `sample`, a one-sample function
/// of `nc` channels: the default of the models that do not compute the lanes together.
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
pub fn sample_each_lane(
    nc: usize,
    base: &BaseLanes,
    q: &[F64x4],
    qd: &[F64x4],
    z: &[F64x4],
    qdd: &mut [F64x4],
    rows: &mut [f64],
    mut sample: impl FnMut(
        &BaseInput,
        &[f64],
        &[f64],
        &[f64],
        &mut [f64],
        &mut [f64],
    ) -> Result<(), usize>,
) -> Result<(), usize> {
    let (n, k) = (q.len(), z.len());
    let (mut q1, mut qd1, mut qdd1) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut z1 = vec![0.0; k];
    for lane in 0..LANES {
        for i in 0..n {
            (q1[i], qd1[i]) = (q[i].0[lane], qd[i].0[lane]);
        }
        for i in 0..k {
            z1[i] = z[i].0[lane];
        }
        let row = &mut rows[lane * nc..(lane + 1) * nc];
        sample(&base.lane(lane), &q1, &qd1, &z1, &mut qdd1, row)?;
        for (value, lanes) in qdd1.iter().zip(qdd.iter_mut()) {
            lanes.0[lane] = *value;
        }
    }
    Ok(())
}

/// What moves the base of the chain at one instant: the equations' inputs besides the state
/// and the parameters.
/// A run driven by a pulse uses `a_x` alone (the seat's acceleration, a_v); a run driven by a
/// T1 motion uses all of them, for the pivot T1 and the links below it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BaseInput {
    /// The base pivot's acceleration relative to the ground along x, forward (m/s²).
    pub a_x: f64,
    /// The base pivot's acceleration relative to the ground along y, up (m/s²).
    pub a_y: f64,
    /// The prescribed links' rotation from their initial angles (rad, forward positive).
    pub rot: f64,
    /// Their angular velocity (rad/s).
    pub omega: f64,
    /// Their angular acceleration (rad/s²).
    pub alpha: f64,
    /// The time (s), which the equations read where they depend on it besides through the
    /// base input (an excitation's table); in a direction, δt: zero along a parameter, one
    /// along time.
    pub t: f64,
}

/// The base input `base(t)` with its time `t` (s): what the equations read at t.
pub fn base_at(base: &dyn Fn(f64) -> BaseInput, t: f64) -> BaseInput {
    BaseInput { t, ..base(t) }
}
