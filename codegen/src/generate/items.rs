//! The items of a model's module around the emitted bodies: its `Equations`, the runtime's
//! `Generated` (`runtime/src/equations/compiled.rs`), whose functions take the trait's slices,
//! make them the module's arrays and run the emitted maths; the runtime's one hand-written
//! `Dynamics` of every compiled model calls them.

use super::{Bodies, ident};
use crate::derive::Equations;
use proc_macro2::TokenStream;
use quote::quote;

/// How a function's preamble binds its inputs: the slices as the module's arrays, and the base
/// input's and its tangent's names that the emitted bodies read.
struct Preamble {
    /// The pulse `a_v` of the seat-driven equations, from the base input `b` (the driven ones
    /// read `b`'s fields).
    pulse: TokenStream,
    /// The same over lanes.
    pulse_lanes: TokenStream,
    /// The pulse's tangent `da_v`, or the base input's `db`, from the direction `d`.
    tangent: TokenStream,
    /// What `root_tangent` reads of `d`'s base input (the seat-driven roots do not read it).
    root_tangent: TokenStream,
}

impl Preamble {
    /// The preamble's bindings, the time's `time` and `dtime` with them when the equations
    /// read it.
    fn of(eq: &Equations) -> Preamble {
        let mut preamble = Self::base(eq);
        if eq.time.is_some() {
            preamble.pulse.extend(quote! { let time = b.t; });
            preamble.pulse_lanes.extend(quote! { let time = b.t; });
            preamble.tangent.extend(quote! { let dtime = d.base.t; });
            preamble
                .root_tangent
                .extend(quote! { let dtime = d.base.t; });
        }
        preamble
    }

    fn base(eq: &Equations) -> Preamble {
        match eq.driven {
            Some(_) => Preamble {
                pulse: TokenStream::new(),
                pulse_lanes: TokenStream::new(),
                tangent: quote! { let db = &d.base; },
                root_tangent: quote! { let db = &d.base; },
            },
            None => Preamble {
                pulse: quote! { let a_v = b.a_x; },
                pulse_lanes: quote! { let a_v = b.a_x; },
                tangent: quote! { let da_v = d.a_v; },
                root_tangent: TokenStream::new(),
            },
        }
    }
}

/// `let name: &[element; len] = from.try_into().expect(..);`: the trait's slice as the
/// module's array.
fn array(name: &str, from: TokenStream, len: TokenStream, element: TokenStream) -> TokenStream {
    let name = ident(name);
    let what = format!("{name} of {len}");
    quote! { let #name: &[#element; #len] = #from.try_into().expect(#what); }
}

/// `let name: &mut [f64; len] = name.try_into().expect(..);`, an output's array.
fn array_mut(name: &str, len: TokenStream) -> TokenStream {
    let name = ident(name);
    let what = format!("{name} of {len}");
    quote! { let #name: &mut [f64; #len] = #name.try_into().expect(#what); }
}

/// The state's arrays: `q`, `qd`, `z` (with `states`) and `qdd` with `accelerations`.
fn state(accelerations: bool, states: bool) -> TokenStream {
    let f64 = quote! { f64 };
    let n = quote! { N };
    let q = array("q", quote! { q }, n.clone(), f64.clone());
    let qd = array("qd", quote! { qd }, n.clone(), f64.clone());
    let z = states.then(|| array("z", quote! { z }, quote! { K }, f64.clone()));
    let qdd = accelerations.then(|| array("qdd", quote! { qdd }, n, f64));
    quote! { #q #qd #z #qdd }
}

/// The direction's arrays `dq`, `dqd`, `dz` (with `states`), `dqdd` (with `accelerations`)
/// and `dp`.
fn direction(accelerations: bool, states: bool) -> TokenStream {
    let f64 = quote! { f64 };
    let dq = array("dq", quote! { d.q }, quote! { N }, f64.clone());
    let dqd = array("dqd", quote! { d.qd }, quote! { N }, f64.clone());
    let dz = states.then(|| array("dz", quote! { d.z }, quote! { K }, f64.clone()));
    let dqdd = accelerations.then(|| array("dqdd", quote! { d.qdd }, quote! { N }, f64.clone()));
    let dp = array("dp", quote! { d.params }, quote! { NP }, f64);
    quote! { #dq #dqd #dz #dqdd #dp }
}

/// The module's `Equations` and its `Generated` implementation: the constants, the
/// parameters, and each function its preamble and its emitted body.
pub(super) fn generated(eq: &Equations, bodies: &Bodies) -> TokenStream {
    let Preamble {
        pulse,
        pulse_lanes,
        tangent,
        root_tangent: root_tangent_base,
    } = Preamble::of(eq);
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
        states,
        parts,
        ..
    } = bodies;
    let driven = eq.driven.is_some();
    let k = !eq.states.is_empty();
    // what the functions that take no pulse read of the base input: the time, if anything
    let time = eq.time.map(|_| quote! { let time = b.t; });
    let (state2, state3) = (state(false, k), state(true, k));
    let (direction2, direction3) = (direction(false, k), direction(true, k));
    let (mass, force) = (
        array_mut("mass", quote! { N * N }),
        array_mut("force", quote! { N }),
    );
    let (jac_q, jac_qd) = (
        array_mut("jac_q", quote! { N * N }),
        array_mut("jac_qd", quote! { N * N }),
    );
    let (out_n, out_nc, out_nr) = (
        array_mut("out", quote! { N }),
        array_mut("out", quote! { NC }),
        array_mut("out", quote! { NR }),
    );
    let qdd_mut = array_mut("qdd", quote! { N });
    let sample_lanes = sample_lanes.as_ref().map(|body| {
        let lanes = quote! { F64x4 };
        let q = array("q", quote! { q }, quote! { N }, lanes.clone());
        let qd = array("qd", quote! { qd }, quote! { N }, lanes.clone());
        quote! {
            fn sample_lanes(b: &BaseLanes, q: &[F64x4], qd: &[F64x4], z: &[F64x4], p: &Params, h: &Hoisted, qdd: &mut [F64x4], rows: &mut [f64]) -> Result<(), usize> {
                #pulse_lanes
                #q #qd
                let qdd: &mut [F64x4; N] = qdd.try_into().expect("qdd of N");
                let mut lanes = [F64x4::default(); NC];
                let out = &mut lanes;
                #body
            }
        }
    });
    let states = states.as_ref().map(|bodies| {
        let super::StateBodies {
            rates,
            rate_jacobian,
            rate_tangent,
            initial_states,
            initial_state_tangent,
        } = bodies;
        let out_k = array_mut("out", quote! { K });
        let blocks = [
            array_mut("force_z", quote! { N * K }),
            array_mut("rate_q", quote! { K * N }),
            array_mut("rate_qd", quote! { K * N }),
            array_mut("rate_z", quote! { K * K }),
        ];
        let dp = array("dp", quote! { dp }, quote! { NP }, quote! { f64 });
        quote! {
            const STATES: &'static [&'static str] = &STATE_NAMES;

            fn rates(b: &BaseInput, q: &[f64], qd: &[f64], z: &[f64], p: &Params, h: &Hoisted, out: &mut [f64]) {
                #pulse #state2 #out_k
                #rates
            }

            fn rate_jacobian(b: &BaseInput, q: &[f64], qd: &[f64], z: &[f64], p: &Params, h: &Hoisted, force_z: &mut [f64], rate_q: &mut [f64], rate_qd: &mut [f64], rate_z: &mut [f64]) {
                #pulse #state2 #(#blocks)*
                #rate_jacobian
            }

            fn rate_tangent(b: &BaseInput, q: &[f64], qd: &[f64], z: &[f64], p: &Params, h: &Hoisted, d: &Direction<'_>, out: &mut [f64]) {
                #pulse #tangent #state2 #direction2 #out_k
                #rate_tangent
            }

            fn initial_states(p: &Params, h: &Hoisted, out: &mut [f64]) {
                #out_k
                #initial_states
            }

            fn initial_state_tangent(p: &Params, h: &Hoisted, dp: &[f64], out: &mut [f64]) {
                #dp #out_k
                #initial_state_tangent
            }
        }
    });
    quote! {
        /// This model's equations, as the runtime's `Generated`.
        pub struct Equations;

        impl Generated for Equations {
            type Params = Params;
            type Hoisted = Hoisted;
            const NAME: &'static str = NAME;
            const DRIVEN: bool = #driven;
            const FINGERPRINT: u64 = FINGERPRINT;
            const LINKS: &'static [&'static str] = &LINKS;
            const PIVOTS: &'static [&'static str] = &PIVOTS;
            const PARAMETER_PATHS: &'static [&'static str] = &PARAMETER_PATHS;
            const CHANNEL_NAMES: &'static [&'static str] = &CHANNEL_NAMES;
            const CHANNEL_UNITS: &'static [&'static str] = &CHANNEL_UNITS;
            const CHANNEL_KINDS: &'static [ChannelKind] = &CHANNEL_KINDS;
            const CHANNEL_AUXILIARY: &'static [bool] = &CHANNEL_AUXILIARY;
            const ROOT_NAMES: &'static [&'static str] = &ROOT_NAMES;

            fn params(values: &[f64]) -> Params {
                Params::from_array(values.try_into().expect("one value per parameter"))
            }

            fn values(p: &Params) -> Vec<f64> {
                p.to_array().to_vec()
            }

            fn hoist(p: &Params) -> Hoisted {
                Hoisted::new(p)
            }

            fn mass_and_force(b: &BaseInput, q: &[f64], qd: &[f64], z: &[f64], p: &Params, h: &Hoisted, mass: &mut [f64], force: &mut [f64]) {
                #pulse #state2 #mass #force
                #mass_and_force
            }

            fn jacobian(b: &BaseInput, q: &[f64], qd: &[f64], z: &[f64], qdd: &[f64], p: &Params, h: &Hoisted, jac_q: &mut [f64], jac_qd: &mut [f64]) {
                #pulse #state3 #jac_q #jac_qd
                #jacobian
            }

            fn channels(b: &BaseInput, q: &[f64], qd: &[f64], z: &[f64], qdd: &[f64], p: &Params, h: &Hoisted, out: &mut [f64]) {
                #pulse #state3 #out_nc
                #channels
            }

            fn roots(b: &BaseInput, q: &[f64], qd: &[f64], z: &[f64], p: &Params, h: &Hoisted, out: &mut [f64]) {
                #time #state2 #out_nr
                #roots
            }

            fn energy(b: &BaseInput, q: &[f64], qd: &[f64], z: &[f64], p: &Params, h: &Hoisted) -> f64 {
                #time #state2
                #energy
            }

            fn force_tangent(b: &BaseInput, q: &[f64], qd: &[f64], z: &[f64], qdd: &[f64], p: &Params, h: &Hoisted, d: &Direction<'_>, out: &mut [f64]) {
                #pulse #tangent #state3 #direction2 #out_n
                #force_tangent
            }

            fn channel_tangent(b: &BaseInput, q: &[f64], qd: &[f64], z: &[f64], qdd: &[f64], p: &Params, h: &Hoisted, d: &Direction<'_>, out: &mut [f64]) {
                #pulse #tangent #state3 #direction3 #out_nc
                #channel_tangent
            }

            fn root_tangent(b: &BaseInput, q: &[f64], qd: &[f64], z: &[f64], p: &Params, h: &Hoisted, d: &Direction<'_>, out: &mut [f64]) {
                #time #root_tangent_base #state2 #direction2 #out_nr
                #root_tangent
            }

            fn sample(b: &BaseInput, q: &[f64], qd: &[f64], z: &[f64], p: &Params, h: &Hoisted, qdd: &mut [f64], out: &mut [f64]) -> Result<(), usize> {
                #pulse #state2 #qdd_mut #out_nc
                #sample
            }

            #sample_lanes

            #states
        }

        #(#parts)*
    }
}
