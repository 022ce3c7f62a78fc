//! The compiled models behind the [`Dynamics`] trait: each generated module implements
//! [`Generated`] with its constants and its maths, and [`Compiled`] is the one `Dynamics` of
//! them all, written here by hand.
//!
//! The generated functions take slices as the trait must (a module's sizes are constants of
//! its own, which no generic signature can name) and convert them to its fixed-size arrays
//! first; `Compiled<G>` is monomorphised per model, so each call reaches the model's code
//! directly, as inlinable as a call within the module.

use super::dynamics::{BaseInput, ChannelInfo, ChannelKind, Direction, Dynamics, Layout};
use super::lanes::{BaseLanes, F64x4};

/// A generated model's constants and equations at parameters `Self::Params`, with the
/// parameter-only values `Self::Hoisted` computed once; the seat-driven equations read the
/// base input's `a_x` alone, those driven at T1 all of it. The functions are those of
/// [`Dynamics`] (whose documentation they follow), given the parameters and hoisted values.
#[allow(clippy::too_many_arguments)]
pub trait Generated: 'static {
    /// The model's run-time values, one field per parameter path (SI).
    type Params: Copy + Send + 'static;
    /// The values of the parameters alone that the functions use.
    type Hoisted: Copy + Send + 'static;

    /// Model name: the YAML file's stem.
    const NAME: &'static str;
    /// Whether these are the equations driven at T1.
    const DRIVEN: bool;
    /// The structural fingerprint of the model they were generated from
    /// (`whiplash_codegen::fingerprint`).
    const FINGERPRINT: u64;
    /// Link names of the coordinates, from the seat up.
    const LINKS: &'static [&'static str];
    /// Pivot names below those links, from the seat up.
    const PIVOTS: &'static [&'static str];
    /// Parameter paths, in the order of the parameter vector.
    const PARAMETER_PATHS: &'static [&'static str];
    /// Channel names, in column order.
    const CHANNEL_NAMES: &'static [&'static str];
    /// Channel units.
    const CHANNEL_UNITS: &'static [&'static str];
    /// What each channel measures.
    const CHANNEL_KINDS: &'static [ChannelKind];
    /// Whether each channel is auxiliary.
    const CHANNEL_AUXILIARY: &'static [bool];
    /// Names of the root functions.
    const ROOT_NAMES: &'static [&'static str];

    /// The parameters from values in the order of [`Generated::PARAMETER_PATHS`].
    fn params(values: &[f64]) -> Self::Params;
    /// The values of `p`, in the order of [`Generated::PARAMETER_PATHS`].
    fn values(p: &Self::Params) -> Vec<f64>;
    /// The hoisted values at `p`.
    fn hoist(p: &Self::Params) -> Self::Hoisted;

    /// [`Dynamics::mass_and_force`].
    fn mass_and_force(
        b: &BaseInput,
        q: &[f64],
        qd: &[f64],
        z: &[f64],
        p: &Self::Params,
        h: &Self::Hoisted,
        mass: &mut [f64],
        force: &mut [f64],
    );
    /// [`Dynamics::jacobian`].
    fn jacobian(
        b: &BaseInput,
        q: &[f64],
        qd: &[f64],
        z: &[f64],
        qdd: &[f64],
        p: &Self::Params,
        h: &Self::Hoisted,
        jac_q: &mut [f64],
        jac_qd: &mut [f64],
    );
    /// [`Dynamics::channels`].
    fn channels(
        b: &BaseInput,
        q: &[f64],
        qd: &[f64],
        z: &[f64],
        qdd: &[f64],
        p: &Self::Params,
        h: &Self::Hoisted,
        out: &mut [f64],
    );
    /// [`Dynamics::roots`].
    fn roots(
        b: &BaseInput,
        q: &[f64],
        qd: &[f64],
        z: &[f64],
        p: &Self::Params,
        h: &Self::Hoisted,
        out: &mut [f64],
    );
    /// [`Dynamics::energy`].
    fn energy(
        b: &BaseInput,
        q: &[f64],
        qd: &[f64],
        z: &[f64],
        p: &Self::Params,
        h: &Self::Hoisted,
    ) -> f64;
    /// [`Dynamics::force_tangent`].
    fn force_tangent(
        b: &BaseInput,
        q: &[f64],
        qd: &[f64],
        z: &[f64],
        qdd: &[f64],
        p: &Self::Params,
        h: &Self::Hoisted,
        d: &Direction<'_>,
        out: &mut [f64],
    );
    /// [`Dynamics::channel_tangent`].
    fn channel_tangent(
        b: &BaseInput,
        q: &[f64],
        qd: &[f64],
        z: &[f64],
        qdd: &[f64],
        p: &Self::Params,
        h: &Self::Hoisted,
        d: &Direction<'_>,
        out: &mut [f64],
    );
    /// [`Dynamics::root_tangent`].
    fn root_tangent(
        b: &BaseInput,
        q: &[f64],
        qd: &[f64],
        z: &[f64],
        p: &Self::Params,
        h: &Self::Hoisted,
        d: &Direction<'_>,
        out: &mut [f64],
    );
    /// [`Dynamics::sample`].
    fn sample(
        b: &BaseInput,
        q: &[f64],
        qd: &[f64],
        z: &[f64],
        p: &Self::Params,
        h: &Self::Hoisted,
        qdd: &mut [f64],
        out: &mut [f64],
    ) -> Result<(), usize>;
    /// [`Dynamics::sample_lanes`]: the four lanes computed together by a model small enough
    /// for one function, or (this default) one sample after the other.
    fn sample_lanes(
        b: &BaseLanes,
        q: &[F64x4],
        qd: &[F64x4],
        z: &[F64x4],
        p: &Self::Params,
        h: &Self::Hoisted,
        qdd: &mut [F64x4],
        rows: &mut [f64],
    ) -> Result<(), usize> {
        let nc = Self::CHANNEL_NAMES.len();
        super::dynamics::sample_each_lane(nc, b, q, qd, z, qdd, rows, |b, q, qd, z, qdd, row| {
            Self::sample(b, q, qd, z, p, h, qdd, row)
        })
    }

    /// Names of the first-order states; none (this default) for a model without any.
    const STATES: &'static [&'static str] = &[];

    /// [`Dynamics::rates`]; nothing (this default) for a model without first-order states.
    fn rates(
        b: &BaseInput,
        q: &[f64],
        qd: &[f64],
        z: &[f64],
        p: &Self::Params,
        h: &Self::Hoisted,
        out: &mut [f64],
    ) {
        let _ = (b, q, qd, z, p, h, out);
    }
    /// [`Dynamics::rate_jacobian`]; nothing (this default) without first-order states.
    fn rate_jacobian(
        b: &BaseInput,
        q: &[f64],
        qd: &[f64],
        z: &[f64],
        p: &Self::Params,
        h: &Self::Hoisted,
        force_z: &mut [f64],
        rate_q: &mut [f64],
        rate_qd: &mut [f64],
        rate_z: &mut [f64],
    ) {
        let _ = (b, q, qd, z, p, h, force_z, rate_q, rate_qd, rate_z);
    }
    /// [`Dynamics::rate_tangent`]; nothing (this default) without first-order states.
    fn rate_tangent(
        b: &BaseInput,
        q: &[f64],
        qd: &[f64],
        z: &[f64],
        p: &Self::Params,
        h: &Self::Hoisted,
        d: &Direction<'_>,
        out: &mut [f64],
    ) {
        let _ = (b, q, qd, z, p, h, d, out);
    }
    /// [`Dynamics::initial_states`]; nothing (this default) without first-order states.
    fn initial_states(p: &Self::Params, h: &Self::Hoisted, out: &mut [f64]) {
        let _ = (p, h, out);
    }
    /// [`Dynamics::initial_state_tangent`]; nothing (this default) without first-order
    /// states.
    fn initial_state_tangent(p: &Self::Params, h: &Self::Hoisted, dp: &[f64], out: &mut [f64]) {
        let _ = (p, h, dp, out);
    }
}

/// Every channel of `G`: name, unit, kind and whether it is auxiliary, in column order.
pub fn channel_infos<G: Generated>() -> Vec<ChannelInfo> {
    (0..G::CHANNEL_NAMES.len())
        .map(|i| ChannelInfo {
            name: G::CHANNEL_NAMES[i].to_string(),
            unit: G::CHANNEL_UNITS[i].to_string(),
            kind: G::CHANNEL_KINDS[i],
            auxiliary: G::CHANNEL_AUXILIARY[i],
        })
        .collect()
}

/// The generated model `G` at fixed parameters, behind the runtime's [`Dynamics`].
pub struct Compiled<G: Generated> {
    params: G::Params,
    hoisted: G::Hoisted,
    layout: Layout,
}

impl<G: Generated> Compiled<G> {
    /// The model at parameter values in the order of [`Generated::PARAMETER_PATHS`].
    pub fn new(values: &[f64]) -> Self {
        let strings = |names: &[&str]| names.iter().map(|s| s.to_string()).collect();
        let layout = Layout {
            name: G::NAME.to_string(),
            links: strings(G::LINKS),
            pivots: strings(G::PIVOTS),
            channels: channel_infos::<G>(),
            roots: strings(G::ROOT_NAMES),
            parameters: strings(G::PARAMETER_PATHS),
            states: strings(G::STATES),
        };
        let params = G::params(values);
        Compiled {
            hoisted: G::hoist(&params),
            params,
            layout,
        }
    }
}

/// [`Compiled::new`] boxed, the registry's [`super::registry::Build`] of every model.
pub fn boxed<G: Generated>(values: &[f64]) -> Box<dyn Dynamics> {
    Box::new(Compiled::<G>::new(values))
}

impl<G: Generated> Dynamics for Compiled<G> {
    fn layout(&self) -> &Layout {
        &self.layout
    }

    fn driven(&self) -> bool {
        G::DRIVEN
    }

    fn mass_and_force(
        &self,
        base: &BaseInput,
        q: &[f64],
        qd: &[f64],
        z: &[f64],
        mass: &mut [f64],
        force: &mut [f64],
    ) {
        G::mass_and_force(base, q, qd, z, &self.params, &self.hoisted, mass, force)
    }

    fn jacobian(
        &self,
        base: &BaseInput,
        q: &[f64],
        qd: &[f64],
        z: &[f64],
        qdd: &[f64],
        jac_q: &mut [f64],
        jac_qd: &mut [f64],
    ) {
        let (p, h) = (&self.params, &self.hoisted);
        G::jacobian(base, q, qd, z, qdd, p, h, jac_q, jac_qd)
    }

    fn channels(
        &self,
        base: &BaseInput,
        q: &[f64],
        qd: &[f64],
        z: &[f64],
        qdd: &[f64],
        out: &mut [f64],
    ) {
        G::channels(base, q, qd, z, qdd, &self.params, &self.hoisted, out)
    }

    fn sample(
        &self,
        base: &BaseInput,
        q: &[f64],
        qd: &[f64],
        z: &[f64],
        qdd: &mut [f64],
        out: &mut [f64],
    ) -> Result<(), usize> {
        G::sample(base, q, qd, z, &self.params, &self.hoisted, qdd, out)
    }

    fn sample_lanes(
        &self,
        base: &BaseLanes,
        q: &[F64x4],
        qd: &[F64x4],
        z: &[F64x4],
        qdd: &mut [F64x4],
        rows: &mut [f64],
    ) -> Result<(), usize> {
        G::sample_lanes(base, q, qd, z, &self.params, &self.hoisted, qdd, rows)
    }

    fn roots(&self, base: &BaseInput, q: &[f64], qd: &[f64], z: &[f64], out: &mut [f64]) {
        G::roots(base, q, qd, z, &self.params, &self.hoisted, out)
    }

    fn energy(&self, base: &BaseInput, q: &[f64], qd: &[f64], z: &[f64]) -> f64 {
        G::energy(base, q, qd, z, &self.params, &self.hoisted)
    }

    fn parameters(&self) -> Vec<f64> {
        G::values(&self.params)
    }

    fn force_tangent(
        &self,
        base: &BaseInput,
        q: &[f64],
        qd: &[f64],
        z: &[f64],
        qdd: &[f64],
        direction: &Direction<'_>,
        out: &mut [f64],
    ) {
        let (p, h) = (&self.params, &self.hoisted);
        G::force_tangent(base, q, qd, z, qdd, p, h, direction, out)
    }

    fn root_tangent(
        &self,
        base: &BaseInput,
        q: &[f64],
        qd: &[f64],
        z: &[f64],
        direction: &Direction<'_>,
        out: &mut [f64],
    ) {
        G::root_tangent(base, q, qd, z, &self.params, &self.hoisted, direction, out)
    }

    fn channel_tangent(
        &self,
        base: &BaseInput,
        q: &[f64],
        qd: &[f64],
        z: &[f64],
        qdd: &[f64],
        direction: &Direction<'_>,
        out: &mut [f64],
    ) {
        let (p, h) = (&self.params, &self.hoisted);
        G::channel_tangent(base, q, qd, z, qdd, p, h, direction, out)
    }

    fn rates(&self, base: &BaseInput, q: &[f64], qd: &[f64], z: &[f64], out: &mut [f64]) {
        G::rates(base, q, qd, z, &self.params, &self.hoisted, out)
    }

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
        let (p, h) = (&self.params, &self.hoisted);
        G::rate_jacobian(base, q, qd, z, p, h, force_z, rate_q, rate_qd, rate_z)
    }

    fn rate_tangent(
        &self,
        base: &BaseInput,
        q: &[f64],
        qd: &[f64],
        z: &[f64],
        direction: &Direction<'_>,
        out: &mut [f64],
    ) {
        G::rate_tangent(base, q, qd, z, &self.params, &self.hoisted, direction, out)
    }

    fn initial_states(&self, out: &mut [f64]) {
        G::initial_states(&self.params, &self.hoisted, out)
    }

    fn initial_state_tangent(&self, params: &[f64], out: &mut [f64]) {
        G::initial_state_tangent(&self.params, &self.hoisted, params, out)
    }
}
