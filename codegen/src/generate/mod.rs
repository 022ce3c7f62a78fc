//! Rust source of a model's equations: one module per model, formatted, deterministic.

use crate::derive::{Equations, derive, derive_driven};
use crate::emit::{Trig, emit_block, emit_lane_phases, emit_phases, f64_literal, format_file};
use crate::error::CodegenError;
use crate::expr::{Id, OpCount};
use crate::hoist::{Hoisting, hoist};
pub use crate::readable::equations_text;
use proc_macro2::{Ident, Span, TokenStream};
use quote::quote;
use whiplash_spec::Model;

mod items;

use items::{dynamics_glue, functions};

/// Largest number of operations in one generated function before it is split in parts.
pub const MAX_OPS_PER_FUNCTION: usize = 4000;

/// The generated code of one model, as strings: the generator does no I/O.
#[derive(Clone, Debug, PartialEq)]
pub struct GeneratedModel {
    /// The model's name (the YAML stem, `four-segment`).
    pub name: String,
    /// The Rust module name (`four_segment`).
    pub module: String,
    /// Number of coordinates (link angles): the module's `N`, a size the solver specialises.
    pub n: usize,
    /// The formatted Rust source, starting with its `@generated` line.
    pub source: String,
    /// The equations in readable mathematical form.
    pub equations: String,
    /// Number of coordinates of the equations driven at T1 (the module `t1`), when the
    /// model's anatomy has the lower-neck pivot.
    pub driven_n: Option<usize>,
    /// Operation counts of each generated function (`t1::` before those driven at T1).
    pub op_counts: Vec<(String, OpCount)>,
}

/// Rust module name of a model name: `four-segment` → `four_segment`.
pub fn module_name(name: &str) -> String {
    let mut module: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_lowercase()
            } else {
                '_'
            }
        })
        .collect();
    if !module.starts_with(|c: char| c.is_ascii_alphabetic()) {
        module.insert_str(0, "model_");
    }
    module
}

fn ident(name: &str) -> Ident {
    Ident::new(name, Span::call_site())
}

/// Generate the Rust module of `model`; `source_path` names its YAML in the header.
pub fn generate(model: &Model, source_path: &str) -> Result<GeneratedModel, CodegenError> {
    // the sine and cosine of `sample` and `sample_lanes`, and the latter's lane values (the
    // solver's functions take libm's, cheaper one value at a time)
    let imports = quote! {
        use crate::equations::lanes::{F64x4, if_nonneg, max};
        use crate::equations::trig::{cos, sin, sin_cos};
    };
    let mut eq = derive(model);
    // the readable equations are those derived, before the parameter-only values are hoisted
    let readable_equations = equations_text(&eq);
    let hoisting = hoist(&mut eq);
    let bodies = Bodies::emit(&eq, &hoisting);
    let constants = constants(&eq);
    let params = params_struct(model, &eq);
    let hoisted = hoisted_struct(&eq, &hoisting);
    let functions = functions(&eq, &bodies);
    let glue = dynamics_glue(&eq, bodies.sample_lanes.is_some());
    let driven = derive_driven(model).map(|mut driven| {
        let text = equations_text(&driven);
        let hoisting = hoist(&mut driven);
        (driven, hoisting, text)
    });
    let mut driven_counts = Vec::new();
    let mut driven_text = String::new();
    let mut driven_n = None;
    let driven_module = match &driven {
        Some((driven, hoisting, text)) => {
            assert!(
                driven
                    .params
                    .iter()
                    .map(|p| &p.path)
                    .eq(eq.params.iter().map(|p| &p.path)),
                "the driven equations have the seat-driven parameters"
            );
            let bodies = Bodies::emit(driven, hoisting);
            let constants = self::constants(driven);
            let hoisted = hoisted_struct(driven, hoisting);
            let functions = self::functions(driven, &bodies);
            let glue = dynamics_glue(driven, bodies.sample_lanes.is_some());
            driven_counts = bodies.op_counts;
            driven_text = text.clone();
            driven_n = Some(driven.n);
            quote! {
                /// The equations driven at T1: the lower-neck pivot moves with a given
                /// acceleration and the links below it turn with a given rotation; the
                /// coordinates are the links above it.
                pub mod t1 {
                    pub use super::Params;
                    #imports
                    #constants #hoisted #functions #glue
                }
            }
        }
        None => TokenStream::new(),
    };
    let body = format_file(
        quote! { #imports #constants #params #hoisted #functions #glue #driven_module },
    )?;
    let count_lines = |counts: &[(String, OpCount)], prefix: &str| -> String {
        counts
            .iter()
            .map(|(function, count)| format!("//   {prefix}{function}: {count}\n"))
            .collect()
    };
    let counts = count_lines(&bodies.op_counts, "");
    let t1_counts = count_lines(&driven_counts, "t1::");
    let source = format!(
        "// @generated by whiplash-codegen from {source_path}. Do not edit: edit the YAML and rebuild.\n// Operations per call:\n{counts}{t1_counts}{body}"
    );
    let mut equations = format!(
        "{readable_equations}\noperations per call of the generated functions:\n{}",
        counts.replace("//", "")
    );
    if driven.is_some() {
        equations.push_str(&format!(
            "\n\ndriven at T1 (module t1):\n\n{driven_text}\noperations per call of the generated functions:\n{}",
            count_lines(&driven_counts, "").replace("//", "")
        ));
    }
    let mut op_counts = bodies.op_counts;
    op_counts.extend(
        driven_counts
            .into_iter()
            .map(|(function, count)| (format!("t1::{function}"), count)),
    );
    Ok(GeneratedModel {
        name: eq.name.clone(),
        module: module_name(&eq.name),
        n: eq.n,
        driven_n,
        source,
        equations,
        op_counts,
    })
}

/// How the generated functions take the equations' base input: the pulse `a_v: f64` of the
/// seat-driven equations, or the `BaseInput` of the driven ones, which the root functions and
/// the energy read too.
struct BaseTokens {
    /// The parameter of the functions of the state and its rates.
    param: TokenStream,
    /// The argument passing it on.
    arg: TokenStream,
    /// The leading parameter of `roots`, `energy` and `root_tangent` (empty when they do
    /// not read it).
    state_param: TokenStream,
    /// What the `Dynamics` glue passes from its `base: &BaseInput`.
    from_glue: TokenStream,
    /// What the glue passes to the functions of the state alone.
    state_from_glue: TokenStream,
    /// The tangent functions' parameter of the base input's tangent.
    tangent_param: TokenStream,
    /// The argument passing it on.
    tangent_arg: TokenStream,
    /// What the glue passes for it from its `direction`.
    tangent_from_glue: TokenStream,
    /// The base input tangent's leading parameter of `root_tangent` (empty when it does not
    /// read it).
    root_tangent_param: TokenStream,
    /// What the glue passes for it.
    root_tangent_from_glue: TokenStream,
    /// The parameter of `sample_lanes`, the base input of four samples.
    lanes_param: TokenStream,
    /// What the glue passes to it from its `base: &BaseLanes`.
    lanes_from_glue: TokenStream,
}

impl BaseTokens {
    fn of(eq: &Equations) -> BaseTokens {
        if eq.driven.is_some() {
            BaseTokens {
                param: quote! { b: &crate::equations::dynamics::BaseInput },
                arg: quote! { b },
                state_param: quote! { b: &crate::equations::dynamics::BaseInput, },
                from_glue: quote! { base },
                state_from_glue: quote! { base, },
                tangent_param: quote! { db: &crate::equations::dynamics::BaseInput },
                tangent_arg: quote! { db },
                tangent_from_glue: quote! { &direction.base },
                root_tangent_param: quote! { db: &crate::equations::dynamics::BaseInput, },
                root_tangent_from_glue: quote! { &direction.base, },
                lanes_param: quote! { b: &crate::equations::lanes::BaseLanes },
                lanes_from_glue: quote! { base },
            }
        } else {
            BaseTokens {
                param: quote! { a_v: f64 },
                arg: quote! { a_v },
                state_param: TokenStream::new(),
                from_glue: quote! { base.a_x },
                state_from_glue: TokenStream::new(),
                tangent_param: quote! { da_v: f64 },
                tangent_arg: quote! { da_v },
                tangent_from_glue: quote! { direction.a_v },
                root_tangent_param: TokenStream::new(),
                root_tangent_from_glue: TokenStream::new(),
                lanes_param: quote! { a_v: F64x4 },
                lanes_from_glue: quote! { base.a_x },
            }
        }
    }
}

/// How output `i` of a function is written: a store `name[i] = expr;`, or the value itself.
type Store<'s> = &'s dyn Fn(usize, &TokenStream) -> TokenStream;

/// The store into the array argument `name`.
fn store(name: &str) -> impl Fn(usize, &TokenStream) -> TokenStream {
    let name = ident(name);
    move |i: usize, e: &TokenStream| quote! { #name[#i] = #e; }
}

/// Outputs `0..len` stored into `first`, the rest into `second` from its index 0.
fn store_split(
    len: usize,
    first: &str,
    second: &str,
) -> impl Fn(usize, &TokenStream) -> TokenStream {
    let (first, second) = (store(first), store(second));
    move |i: usize, e: &TokenStream| {
        if i < len {
            first(i, e)
        } else {
            second(i - len, e)
        }
    }
}

/// Function bodies emitted from the graph of one model's equations.
struct Emitter<'e> {
    eq: &'e Equations,
    hoisting: &'e Hoisting,
    /// The functions split off the large ones, in the order they were split.
    parts: Vec<TokenStream>,
    /// Operations per call of each split function, its parts together.
    split_counts: Vec<(String, OpCount)>,
}

impl Emitter<'_> {
    /// `outputs` computed with their shared subexpressions, output `i` stored by
    /// `assign(first + i, ..)`.
    fn block(&self, outputs: &[Id], first: usize, assign: Store) -> TokenStream {
        let (lets, exprs) = emit_block(&self.eq.graph, outputs, &|id, _name| {
            variable(self.eq, self.hoisting, id)
        });
        let stores: Vec<TokenStream> = exprs
            .iter()
            .enumerate()
            .map(|(i, e)| assign(first + i, e))
            .collect();
        quote! { #lets #(#stores)* }
    }

    /// The body of the function `name`. Large functions are split into parts of at most
    /// `MAX_OPS_PER_FUNCTION` operations, each with its own shared subexpressions, so rustc
    /// stays fast on large models; the body then calls the parts with `arguments`.
    fn function(
        &mut self,
        name: &str,
        signature: TokenStream,
        arguments: TokenStream,
        outputs: &[Id],
        assign: Store,
    ) -> TokenStream {
        let graph = &self.eq.graph;
        if graph.count_ops(outputs).total() <= MAX_OPS_PER_FUNCTION {
            return self.block(outputs, 0, assign);
        }
        let mut calls = TokenStream::new();
        let mut total = OpCount::default();
        let mut start = 0;
        while start < outputs.len() {
            let mut end = start + 1;
            while end < outputs.len()
                && graph.count_ops(&outputs[start..=end]).total() <= MAX_OPS_PER_FUNCTION
            {
                end += 1;
            }
            let part = ident(&format!("{name}_part{}", self.parts.len()));
            let body = self.block(&outputs[start..end], start, assign);
            let doc = format!("Outputs {start} to {} of `{name}`.", end - 1);
            self.parts.push(quote! {
                #[doc = #doc]
                #[inline(never)]
                fn #part(#signature) { #body }
            });
            calls.extend(quote! { #part(#arguments); });
            total = total + graph.count_ops(&outputs[start..end]);
            start = end;
        }
        self.split_counts.push((name.to_string(), total));
        calls
    }
}

impl Emitter<'_> {
    /// The body of `sample`: M and f, the Cholesky solve for q̈, then the channels, in one
    /// scope so the channels reuse the sines, cosines and kinematics of M and f; a model too
    /// large for one function ([`MAX_OPS_PER_FUNCTION`]) calls the three functions instead.
    fn sample(&self, mass_force: &[Id], channels: &[Id]) -> TokenStream {
        let graph = &self.eq.graph;
        let arg = BaseTokens::of(self.eq).arg;
        let all: Vec<Id> = mass_force.iter().chain(channels).copied().collect();
        let solve = quote! {
            crate::equations::cholesky::factor_and_solve(&mut mass, &mut force)?;
            *qdd = force;
        };
        if graph.count_ops(&all).total() > MAX_OPS_PER_FUNCTION {
            return quote! {
                let (mut mass, mut force) = ([0.0; N * N], [0.0; N]);
                mass_and_force(#arg, q, qd, p, h, &mut mass, &mut force);
                #solve
                channels(#arg, q, qd, qdd, p, h, out);
                Ok(())
            };
        }
        let phases = emit_phases(
            graph,
            &[mass_force, channels],
            &|id, _name| variable(self.eq, self.hoisting, id),
            "t",
            Trig::Polynomial,
        );
        let n2 = self.eq.n * self.eq.n;
        let (first, second) = (&phases[0], &phases[1]);
        let (lets1, lets2) = (&first.0, &second.0);
        let mass = &first.1[..n2];
        let force = &first.1[n2..];
        let out = &second.1;
        let out_index = 0..out.len();
        quote! {
            #lets1
            let mut mass = [#(#mass),*];
            let mut force = [#(#force),*];
            #solve
            #lets2
            #(out[#out_index] = #out;)*
            Ok(())
        }
    }
}

impl Emitter<'_> {
    /// The body of `sample_lanes`: `sample`'s over lanes of four samples, its bindings the
    /// same, the Cholesky solve over lanes; `None` for a model too large for one function,
    /// whose samples the runtime then takes one at a time.
    fn sample_lanes(&self, mass_force: &[Id], channels: &[Id]) -> Option<TokenStream> {
        let graph = &self.eq.graph;
        let all: Vec<Id> = mass_force.iter().chain(channels).copied().collect();
        if graph.count_ops(&all).total() > MAX_OPS_PER_FUNCTION {
            return None;
        }
        let phases = emit_lane_phases(
            graph,
            &[mass_force, channels],
            &|id, _name| variable(self.eq, self.hoisting, id),
            &|id| per_sample(self.eq, id),
            "t",
        );
        let n2 = self.eq.n * self.eq.n;
        let (first, second) = (&phases[0], &phases[1]);
        let (lets1, lets2) = (&first.0, &second.0);
        let mass = &first.1[..n2];
        let force = &first.1[n2..];
        let out = &second.1;
        let out_index = 0..out.len();
        Some(quote! {
            #lets1
            let mut mass = [#(#mass),*];
            let mut force = [#(#force),*];
            crate::equations::lanes::factor_and_solve(&mut mass, &mut force)?;
            *qdd = force;
            #lets2
            #(out[#out_index] = #out;)*
            Ok(())
        })
    }
}

/// Whether the variable `id` differs from sample to sample: the state, its accelerations and
/// the base input, not the parameters.
fn per_sample(eq: &Equations, id: Id) -> bool {
    let driven = eq
        .driven
        .as_ref()
        .is_some_and(|d| [d.a_x, d.a_y, d.rot, d.omega, d.alpha].contains(&id));
    driven || id == eq.pulse || eq.q.contains(&id) || eq.qd.contains(&id) || eq.qdd.contains(&id)
}

/// The bodies of the generated functions.
struct Bodies {
    mass_and_force: TokenStream,
    jacobian: TokenStream,
    channels: TokenStream,
    roots: TokenStream,
    energy: TokenStream,
    force_tangent: TokenStream,
    channel_tangent: TokenStream,
    root_tangent: TokenStream,
    sample: TokenStream,
    /// `sample_lanes`, for a model small enough for one function.
    sample_lanes: Option<TokenStream>,
    /// The functions split off the large ones.
    parts: Vec<TokenStream>,
    /// Operations per call of each function.
    op_counts: Vec<(String, OpCount)>,
}

impl Bodies {
    /// The bodies of `eq`'s functions, in the order of the module (the parts are numbered
    /// in it).
    fn emit(eq: &Equations, hoisting: &Hoisting) -> Bodies {
        let n = eq.n;
        let BaseTokens {
            param,
            arg,
            tangent_param,
            tangent_arg,
            ..
        } = BaseTokens::of(eq);
        let mut emitter = Emitter {
            eq,
            hoisting,
            parts: Vec::new(),
            split_counts: Vec::new(),
        };
        let mass_force_outputs: Vec<Id> = eq.mass.iter().chain(&eq.force).copied().collect();
        let mass_and_force = emitter.function(
            "mass_and_force",
            quote! { #param, q: &[f64; N], qd: &[f64; N], p: &Params, h: &Hoisted, mass: &mut [f64; N * N], force: &mut [f64; N] },
            quote! { #arg, q, qd, p, h, mass, force },
            &mass_force_outputs,
            &store_split(n * n, "mass", "force"),
        );
        let jac_outputs: Vec<Id> = eq.jac_q.iter().chain(&eq.jac_qd).copied().collect();
        let jacobian = emitter.function(
            "jacobian",
            quote! { #param, q: &[f64; N], qd: &[f64; N], qdd: &[f64; N], p: &Params, h: &Hoisted, jac_q: &mut [f64; N * N], jac_qd: &mut [f64; N * N] },
            quote! { #arg, q, qd, qdd, p, h, jac_q, jac_qd },
            &jac_outputs,
            &store_split(n * n, "jac_q", "jac_qd"),
        );
        let channel_outputs: Vec<Id> = eq.channels.iter().map(|c| c.expr).collect();
        let channels = emitter.function(
            "channels",
            quote! { #param, q: &[f64; N], qd: &[f64; N], qdd: &[f64; N], p: &Params, h: &Hoisted, out: &mut [f64; NC] },
            quote! { #arg, q, qd, qdd, p, h, out },
            &channel_outputs,
            &store("out"),
        );
        let root_outputs: Vec<Id> = eq.roots.iter().map(|r| r.1).collect();
        let roots = emitter.block(&root_outputs, 0, &store("out"));
        let energy = emitter.block(&[eq.energy], 0, &|_, e| quote! { #e });
        let force_tangent = emitter.function(
            "force_tangent",
            quote! { #param, q: &[f64; N], qd: &[f64; N], qdd: &[f64; N], p: &Params, h: &Hoisted, #tangent_param, dq: &[f64; N], dqd: &[f64; N], dp: &[f64; NP], out: &mut [f64; N] },
            quote! { #arg, q, qd, qdd, p, h, #tangent_arg, dq, dqd, dp, out },
            &eq.tangents.residual,
            &store("out"),
        );
        let channel_tangent = emitter.function(
            "channel_tangent",
            quote! { #param, q: &[f64; N], qd: &[f64; N], qdd: &[f64; N], p: &Params, h: &Hoisted, #tangent_param, dq: &[f64; N], dqd: &[f64; N], dqdd: &[f64; N], dp: &[f64; NP], out: &mut [f64; NC] },
            quote! { #arg, q, qd, qdd, p, h, #tangent_arg, dq, dqd, dqdd, dp, out },
            &eq.tangents.channels,
            &store("out"),
        );
        let root_tangent = emitter.block(&eq.tangents.roots, 0, &store("out"));
        let sample = emitter.sample(&mass_force_outputs, &channel_outputs);
        let sample_lanes = emitter.sample_lanes(&mass_force_outputs, &channel_outputs);

        // What each function computes per call: the parts of a split function recompute some
        // shared subexpressions, so their counts add up to more than the unsplit graph's.
        let counted = |name: &str, outputs: &[Id]| -> (String, OpCount) {
            emitter
                .split_counts
                .iter()
                .find(|(n, _)| n == name)
                .cloned()
                .unwrap_or_else(|| (name.to_string(), eq.graph.count_ops(outputs)))
        };
        let op_counts = vec![
            counted("mass_and_force", &mass_force_outputs),
            counted("jacobian", &jac_outputs),
            counted("channels", &channel_outputs),
            ("roots".to_string(), eq.graph.count_ops(&root_outputs)),
            ("energy".to_string(), eq.graph.count_ops(&[eq.energy])),
            counted("force_tangent", &eq.tangents.residual),
            counted("channel_tangent", &eq.tangents.channels),
            (
                "root_tangent".to_string(),
                eq.graph.count_ops(&eq.tangents.roots),
            ),
            (
                "sample (M, f and the channels; the Cholesky solve besides)".to_string(),
                eq.graph.count_ops(
                    &mass_force_outputs
                        .iter()
                        .chain(&channel_outputs)
                        .copied()
                        .collect::<Vec<_>>(),
                ),
            ),
        ];
        Bodies {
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
            parts: emitter.parts,
            op_counts,
        }
    }
}

/// The constants of the module: sizes and names.
fn constants(eq: &Equations) -> TokenStream {
    let name = &eq.name;
    let n = eq.n;
    let np = eq.params.len();
    let nc = eq.channels.len();
    let nr = eq.roots.len();
    let links = &eq.links;
    let pivots = &eq.pivots;
    let paths: Vec<&str> = eq.params.iter().map(|p| p.path.as_str()).collect();
    let channel_names: Vec<&str> = eq.channels.iter().map(|c| c.name.as_str()).collect();
    let channel_units: Vec<&str> = eq.channels.iter().map(|c| c.unit).collect();
    let channel_aux: Vec<bool> = eq.channels.iter().map(|c| c.auxiliary).collect();
    let channel_kinds: Vec<TokenStream> = eq
        .channels
        .iter()
        .map(|c| {
            let variant = ident(c.kind.variant());
            quote! { crate::equations::dynamics::ChannelKind::#variant }
        })
        .collect();
    let root_names: Vec<&str> = eq.roots.iter().map(|r| r.0.as_str()).collect();
    quote! {
        /// Model name: the YAML file's stem.
        pub const NAME: &str = #name;
        /// Number of coordinates (link angles).
        pub const N: usize = #n;
        /// Number of run-time parameters.
        pub const NP: usize = #np;
        /// Number of output channels.
        pub const NC: usize = #nc;
        /// Number of root functions.
        pub const NR: usize = #nr;
        /// Link names, from the seat up.
        pub const LINKS: [&str; N] = [#(#links),*];
        /// Pivot names, from the seat up.
        pub const PIVOTS: [&str; N] = [#(#pivots),*];
        /// Parameter paths, in the order of [`Params::to_array`].
        pub const PARAMETER_PATHS: [&str; NP] = [#(#paths),*];
        /// Channel names.
        pub const CHANNEL_NAMES: [&str; NC] = [#(#channel_names),*];
        /// Channel units.
        pub const CHANNEL_UNITS: [&str; NC] = [#(#channel_units),*];
        /// Whether each channel is auxiliary (for the criteria, not published).
        pub const CHANNEL_AUXILIARY: [bool; NC] = [#(#channel_aux),*];
        /// What each channel measures.
        pub const CHANNEL_KINDS: [crate::equations::dynamics::ChannelKind; NC] = [#(#channel_kinds),*];
        /// Names of the root functions (kinks of the right-hand side).
        pub const ROOT_NAMES: [&str; NR] = [#(#root_names),*];
    }
}

/// The `Params` struct: one field per parameter, the YAML's values its `Default`.
fn params_struct(model: &Model, eq: &Equations) -> TokenStream {
    let fields: Vec<Ident> = eq.params.iter().map(|p| ident(&p.field)).collect();
    let field_docs: Vec<String> = eq
        .params
        .iter()
        .map(|p| {
            let unit = model
                .parameter_dimension(&p.path)
                .map(|d| d.si_unit())
                .unwrap_or_else(|| "1".to_string());
            format!("`{}` ({unit}).", p.path)
        })
        .collect();
    let defaults: Vec<TokenStream> = eq.params.iter().map(|p| f64_literal(p.value)).collect();
    let indices: Vec<usize> = (0..eq.params.len()).collect();
    quote! {
        /// Every numeric value of the model, SI; `Default` is the YAML's values.
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct Params {
            #(#[doc = #field_docs] pub #fields: f64,)*
        }

        impl Default for Params {
            fn default() -> Self {
                Params { #(#fields: #defaults,)* }
            }
        }

        impl Params {
            /// The values in the order of [`PARAMETER_PATHS`].
            pub fn to_array(&self) -> [f64; NP] {
                [#(self.#fields),*]
            }
            /// Parameters from values in the order of [`PARAMETER_PATHS`].
            pub fn from_array(values: &[f64; NP]) -> Self {
                Params { #(#fields: values[#indices],)* }
            }
        }
    }
}

/// The `Hoisted` struct: the parameter-only values of the functions, computed once from the
/// parameters.
fn hoisted_struct(eq: &Equations, hoisting: &Hoisting) -> TokenStream {
    let fields: Vec<Ident> = (0..hoisting.exprs.len())
        .map(|k| ident(&format!("h{k}")))
        .collect();
    let (lets, exprs) = emit_block(&eq.graph, &hoisting.exprs, &|id, _name| {
        variable(eq, &Hoisting::default(), id)
    });
    let count = hoisting.exprs.len();
    // each field says what it is, shortened when long
    let docs: Vec<String> = hoisting
        .exprs
        .iter()
        .map(|&e| {
            let text = eq.graph.display(e);
            match text.char_indices().nth(96) {
                Some((cut, _)) => format!("`{} …`", &text[..cut]),
                None => format!("`{text}`"),
            }
        })
        .collect();
    let doc = format!(
        "The {count} values of the parameters alone that the functions use, computed once by [`Hoisted::new`]."
    );
    quote! {
        #[doc = #doc]
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct Hoisted {
            #(#[doc = #docs] pub #fields: f64,)*
        }

        impl Hoisted {
            /// The values at the parameters `p`.
            pub fn new(p: &Params) -> Self {
                #lets
                Hoisted { #(#fields: #exprs,)* }
            }
        }
    }
}

/// The Rust expression of a variable of the equations.
fn variable(eq: &Equations, hoisting: &Hoisting, id: Id) -> TokenStream {
    let tangents = &eq.tangents;
    if let Some(k) = hoisting.field(id) {
        let field = ident(&format!("h{k}"));
        return quote! { h.#field };
    }
    if let Some(d) = &eq.driven {
        for (input, field) in [
            (d.a_x, "a_x"),
            (d.a_y, "a_y"),
            (d.rot, "rot"),
            (d.omega, "omega"),
            (d.alpha, "alpha"),
        ] {
            if id == input {
                let field = ident(field);
                return quote! { b.#field };
            }
        }
    }
    if id == eq.pulse {
        return quote! { a_v };
    }
    if id == tangents.pulse {
        return quote! { da_v };
    }
    if let Some(d) = &tangents.driven {
        for (input, field) in [
            (d.a_x, "a_x"),
            (d.a_y, "a_y"),
            (d.rot, "rot"),
            (d.omega, "omega"),
            (d.alpha, "alpha"),
        ] {
            if id == input {
                let field = ident(field);
                return quote! { db.#field };
            }
        }
    }
    for (name, vars) in [
        ("q", &eq.q),
        ("qd", &eq.qd),
        ("qdd", &eq.qdd),
        ("dq", &tangents.q),
        ("dqd", &tangents.qd),
        ("dqdd", &tangents.qdd),
        ("dp", &tangents.params),
    ] {
        if let Some(i) = vars.iter().position(|&v| v == id) {
            let name = ident(name);
            return quote! { #name[#i] };
        }
    }
    let param = eq
        .params
        .iter()
        .find(|p| p.id == id)
        .expect("every variable of the equations is a state, an input or a parameter");
    let field = ident(&param.field);
    quote! { p.#field }
}
