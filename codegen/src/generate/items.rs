//! The items of a model's module around the emitted bodies: the equations' functions with
//! their signatures and doc comments, and the `Dynamics` glue that the runtime calls.

use super::{BaseTokens, Bodies};
use crate::derive::Equations;
use proc_macro2::TokenStream;
use quote::quote;

/// The equations' functions, then the parts split off the large ones.
pub(super) fn functions(eq: &Equations, bodies: &Bodies) -> TokenStream {
    let BaseTokens {
        param: base,
        state_param: state_base,
        tangent_param,
        root_tangent_param,
        lanes_param,
        ..
    } = BaseTokens::of(eq);
    let Bodies {
        mass_and_force,
        jacobian,
        channels,
        roots,
        energy,
        force_tangent,
        channel_tangent,
        root_tangent,
        sample,
        sample_lanes,
        parts,
        ..
    } = bodies;
    let sample_lanes = sample_lanes.as_ref().map(|body| {
        quote! {
            /// [`sample`] for four samples at once, one per lane, each lane bit for bit what
            /// `sample` gives for its sample. Returns the index of a non-positive pivot of any
            /// lane's M.
            pub fn sample_lanes(
                #lanes_param,
                q: &[F64x4; N],
                qd: &[F64x4; N],
                p: &Params,
                h: &Hoisted,
                qdd: &mut [F64x4; N],
                out: &mut [F64x4; NC],
            ) -> Result<(), usize> {
                #body
            }
        }
    });
    quote! {
        /// Mass matrix M(q) and generalised forces f(a_v, q, q̇): `M·q̈ = f`.
        pub fn mass_and_force(
            #base,
            q: &[f64; N],
            qd: &[f64; N],
            p: &Params,
            h: &Hoisted,
            mass: &mut [f64; N * N],
            force: &mut [f64; N],
        ) {
            #mass_and_force
        }

        /// `∂f/∂q − ∂(M·q̈)/∂q` and `∂f/∂q̇`, at the accelerations `qdd`.
        pub fn jacobian(
            #base,
            q: &[f64; N],
            qd: &[f64; N],
            qdd: &[f64; N],
            p: &Params,
            h: &Hoisted,
            jac_q: &mut [f64; N * N],
            jac_qd: &mut [f64; N * N],
        ) {
            #jacobian
        }

        /// Output channels at one instant, in the order of [`CHANNEL_NAMES`].
        pub fn channels(
            #base,
            q: &[f64; N],
            qd: &[f64; N],
            qdd: &[f64; N],
            p: &Params,
            h: &Hoisted,
            out: &mut [f64; NC],
        ) {
            #channels
        }

        /// Root functions, in the order of [`ROOT_NAMES`].
        pub fn roots(#state_base q: &[f64; N], qd: &[f64; N], p: &Params, h: &Hoisted, out: &mut [f64; NR]) {
            #roots
        }

        /// Total mechanical energy: kinetic, gravity, springs and preload (J).
        pub fn energy(#state_base q: &[f64; N], qd: &[f64; N], p: &Params, h: &Hoisted) -> f64 {
            #energy
        }

        /// The tangent of `f − M·q̈` at fixed `qdd` along `(da_v, dq, dqd, dp)`.
        pub fn force_tangent(
            #base,
            q: &[f64; N],
            qd: &[f64; N],
            qdd: &[f64; N],
            p: &Params,
            h: &Hoisted,
            #tangent_param,
            dq: &[f64; N],
            dqd: &[f64; N],
            dp: &[f64; NP],
            out: &mut [f64; N],
        ) {
            #force_tangent
        }

        /// The tangent of every channel along `(da_v, dq, dqd, dqdd, dp)`.
        pub fn channel_tangent(
            #base,
            q: &[f64; N],
            qd: &[f64; N],
            qdd: &[f64; N],
            p: &Params,
            h: &Hoisted,
            #tangent_param,
            dq: &[f64; N],
            dqd: &[f64; N],
            dqdd: &[f64; N],
            dp: &[f64; NP],
            out: &mut [f64; NC],
        ) {
            #channel_tangent
        }

        /// One sample: q̈ = M⁻¹f into `qdd` and every channel into `out`, the numbers of
        /// `mass_and_force`, the Cholesky solve and `channels`, from one set of shared values,
        /// its sines and cosines the runtime's polynomial (`sample_lanes`'s in every lane).
        /// Returns the index of a non-positive pivot of M.
        pub fn sample(
            #base,
            q: &[f64; N],
            qd: &[f64; N],
            p: &Params,
            h: &Hoisted,
            qdd: &mut [f64; N],
            out: &mut [f64; NC],
        ) -> Result<(), usize> {
            #sample
        }

        #sample_lanes

        /// The tangent of every root function along `(dq, dqd, dp)`.
        pub fn root_tangent(
            #state_base
            #root_tangent_param
            q: &[f64; N],
            qd: &[f64; N],
            p: &Params,
            h: &Hoisted,
            dq: &[f64; N],
            dqd: &[f64; N],
            dp: &[f64; NP],
            out: &mut [f64; NR],
        ) {
            #root_tangent
        }

        #(#parts)*
    }
}

/// The model behind the runtime's `Dynamics` interface: the same for every model.
pub(super) fn dynamics_glue(eq: &Equations, lanes: bool) -> TokenStream {
    let BaseTokens {
        from_glue: base,
        state_from_glue: state_base,
        tangent_from_glue: tangent,
        root_tangent_from_glue: root_tangent_base,
        lanes_from_glue,
        ..
    } = BaseTokens::of(eq);
    let sample_lanes = lanes.then(|| {
        quote! {
            fn sample_lanes(&self, base: &crate::equations::lanes::BaseLanes, q: &[F64x4], qd: &[F64x4], qdd: &mut [F64x4], rows: &mut [f64]) -> Result<(), usize> {
                let mut out = [F64x4::default(); NC];
                sample_lanes(
                    #lanes_from_glue,
                    q.try_into().expect("n angles"),
                    qd.try_into().expect("n rates"),
                    &self.params,
                    &self.hoisted,
                    qdd.try_into().expect("n accelerations"),
                    &mut out,
                )?;
                crate::equations::lanes::store_rows(&out, rows);
                Ok(())
            }
        }
    });
    let driven_fn = match eq.driven {
        Some(_) => quote! {
            fn driven(&self) -> bool {
                true
            }
        },
        None => TokenStream::new(),
    };
    quote! {
        /// Every channel's name, unit, kind and whether it is auxiliary, in column order.
        pub fn channel_infos() -> Vec<crate::equations::dynamics::ChannelInfo> {
            (0..NC)
                .map(|i| crate::equations::dynamics::ChannelInfo {
                    name: CHANNEL_NAMES[i].to_string(),
                    unit: CHANNEL_UNITS[i].to_string(),
                    kind: CHANNEL_KINDS[i],
                    auxiliary: CHANNEL_AUXILIARY[i],
                })
                .collect()
        }

        /// This model behind the runtime's `Dynamics` interface.
        pub struct Compiled {
            params: Params,
            hoisted: Hoisted,
            layout: crate::equations::dynamics::Layout,
        }

        impl Compiled {
            /// The model at the given parameters.
            pub fn new(params: Params) -> Self {
                let strings = |names: &[&str]| names.iter().map(|s| s.to_string()).collect();
                let layout = crate::equations::dynamics::Layout {
                    name: NAME.to_string(),
                    links: strings(&LINKS),
                    pivots: strings(&PIVOTS),
                    channels: channel_infos(),
                    roots: strings(&ROOT_NAMES),
                    parameters: strings(&PARAMETER_PATHS),
                };
                Compiled { hoisted: Hoisted::new(&params), params, layout }
            }

            /// The model at parameter values in the order of [`PARAMETER_PATHS`].
            pub fn boxed(values: &[f64; NP]) -> Box<dyn crate::equations::dynamics::Dynamics> {
                Box::new(Compiled::new(Params::from_array(values)))
            }
        }

        impl crate::equations::dynamics::Dynamics for Compiled {
            fn layout(&self) -> &crate::equations::dynamics::Layout {
                &self.layout
            }
            #driven_fn
            fn mass_and_force(&self, base: &crate::equations::dynamics::BaseInput, q: &[f64], qd: &[f64], mass: &mut [f64], force: &mut [f64]) {
                mass_and_force(
                    #base,
                    q.try_into().expect("n angles"),
                    qd.try_into().expect("n rates"),
                    &self.params,
                    &self.hoisted,
                    mass.try_into().expect("n*n mass matrix"),
                    force.try_into().expect("n forces"),
                )
            }
            fn jacobian(&self, base: &crate::equations::dynamics::BaseInput, q: &[f64], qd: &[f64], qdd: &[f64], jac_q: &mut [f64], jac_qd: &mut [f64]) {
                jacobian(
                    #base,
                    q.try_into().expect("n angles"),
                    qd.try_into().expect("n rates"),
                    qdd.try_into().expect("n accelerations"),
                    &self.params,
                    &self.hoisted,
                    jac_q.try_into().expect("n*n jacobian"),
                    jac_qd.try_into().expect("n*n jacobian"),
                )
            }
            fn channels(&self, base: &crate::equations::dynamics::BaseInput, q: &[f64], qd: &[f64], qdd: &[f64], out: &mut [f64]) {
                channels(
                    #base,
                    q.try_into().expect("n angles"),
                    qd.try_into().expect("n rates"),
                    qdd.try_into().expect("n accelerations"),
                    &self.params,
                    &self.hoisted,
                    out.try_into().expect("NC channels"),
                )
            }
            fn roots(&self, base: &crate::equations::dynamics::BaseInput, q: &[f64], qd: &[f64], out: &mut [f64]) {
                roots(
                    #state_base
                    q.try_into().expect("n angles"),
                    qd.try_into().expect("n rates"),
                    &self.params,
                    &self.hoisted,
                    out.try_into().expect("NR roots"),
                )
            }
            fn energy(&self, base: &crate::equations::dynamics::BaseInput, q: &[f64], qd: &[f64]) -> f64 {
                energy(#state_base q.try_into().expect("n angles"), qd.try_into().expect("n rates"), &self.params, &self.hoisted)
            }
            fn parameters(&self) -> Vec<f64> {
                self.params.to_array().to_vec()
            }
            fn force_tangent(&self, base: &crate::equations::dynamics::BaseInput, q: &[f64], qd: &[f64], qdd: &[f64], direction: &crate::equations::dynamics::Direction<'_>, out: &mut [f64]) {
                force_tangent(
                    #base,
                    q.try_into().expect("n angles"),
                    qd.try_into().expect("n rates"),
                    qdd.try_into().expect("n accelerations"),
                    &self.params,
                    &self.hoisted,
                    #tangent,
                    direction.q.try_into().expect("n angle tangents"),
                    direction.qd.try_into().expect("n rate tangents"),
                    direction.params.try_into().expect("NP parameter tangents"),
                    out.try_into().expect("n residual tangents"),
                )
            }
            fn channel_tangent(&self, base: &crate::equations::dynamics::BaseInput, q: &[f64], qd: &[f64], qdd: &[f64], direction: &crate::equations::dynamics::Direction<'_>, out: &mut [f64]) {
                channel_tangent(
                    #base,
                    q.try_into().expect("n angles"),
                    qd.try_into().expect("n rates"),
                    qdd.try_into().expect("n accelerations"),
                    &self.params,
                    &self.hoisted,
                    #tangent,
                    direction.q.try_into().expect("n angle tangents"),
                    direction.qd.try_into().expect("n rate tangents"),
                    direction.qdd.try_into().expect("n acceleration tangents"),
                    direction.params.try_into().expect("NP parameter tangents"),
                    out.try_into().expect("NC channel tangents"),
                )
            }
            fn sample(&self, base: &crate::equations::dynamics::BaseInput, q: &[f64], qd: &[f64], qdd: &mut [f64], out: &mut [f64]) -> Result<(), usize> {
                sample(
                    #base,
                    q.try_into().expect("n angles"),
                    qd.try_into().expect("n rates"),
                    &self.params,
                    &self.hoisted,
                    qdd.try_into().expect("n accelerations"),
                    out.try_into().expect("NC channels"),
                )
            }
            #sample_lanes
            fn root_tangent(&self, base: &crate::equations::dynamics::BaseInput, q: &[f64], qd: &[f64], direction: &crate::equations::dynamics::Direction<'_>, out: &mut [f64]) {
                root_tangent(
                    #state_base
                    #root_tangent_base
                    q.try_into().expect("n angles"),
                    qd.try_into().expect("n rates"),
                    &self.params,
                    &self.hoisted,
                    direction.q.try_into().expect("n angle tangents"),
                    direction.qd.try_into().expect("n rate tangents"),
                    direction.params.try_into().expect("NP parameter tangents"),
                    out.try_into().expect("NR root tangents"),
                )
            }
        }
    }
}
