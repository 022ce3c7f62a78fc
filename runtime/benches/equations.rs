//! The equations per call: the generated Rust against the tape interpreter on the same
//! model and state, for the compiled models (four and five links) and for serial chains of
//! 4, 8, 12 and 16 links (interpreter only: they are not compiled in).
//!
//! `cargo bench -p whiplash --bench equations`. The generator's operation counts of every
//! model are printed before the timings, so time per call can be read against work.

use divan::{Bencher, black_box};
use whiplash::equations::Prepared;
use whiplash::equations::dynamics::Dynamics;
use whiplash::equations::interpreted::Interpreted;
use whiplash::equations::registry;
use whiplash::simulate;
use whiplash::solve::{self, SolverOptions, Workspace};
use whiplash_spec::Model;

fn main() {
    report();
    divan::main();
}

/// The compiled models.
const COMPILED: [&str; 2] = ["four-segment", "five-segment"];

/// Chain lengths of the growth benchmarks.
const LINKS: [usize; 4] = [4, 8, 12, 16];

fn compiled_model(name: &str) -> Model {
    whiplash::equations::compiled_model(registry::find(name).expect("compiled in"))
        .expect("valid model")
}

/// The chain of `n` links of `whiplash_spec::examples::chain_yaml` (the same family as the
/// codegen growth test).
fn chain(n: usize) -> Model {
    let yaml = whiplash_spec::examples::chain_yaml(n);
    whiplash_spec::parse(&yaml, &format!("chain-{n}.yaml")).expect("valid chain")
}

/// A state in the middle of a crash: angles off the posture both ways, rates of a few rad/s,
/// the pulse near its peak, and the accelerations that go with them.
struct State {
    a_v: whiplash::equations::BaseInput,
    q: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
}

impl State {
    fn of(model: &Model, dynamics: &dyn Dynamics) -> State {
        let n = model.links.len();
        let q: Vec<f64> = model
            .links
            .iter()
            .enumerate()
            .map(|(i, l)| l.angle + if i % 2 == 0 { -0.3 } else { 0.2 })
            .collect();
        let qd: Vec<f64> = (0..n).map(|i| -4.0 + i as f64).collect();
        let a_v = whiplash::equations::BaseInput {
            a_x: 80.0,
            ..Default::default()
        };
        let mut qdd = vec![0.0; n];
        solve::accelerations(
            dynamics,
            0.05,
            &a_v,
            &q,
            &qd,
            &[],
            &mut qdd,
            &mut Workspace::new(n),
        )
        .expect("positive definite mass matrix");
        State { a_v, q, qd, qdd }
    }
}

/// The equations of a model, compiled or interpreted.
fn equations(model: &Model, compiled: bool) -> Box<dyn Dynamics> {
    if compiled {
        let prepared = Prepared::new(model.clone(), true).expect("prepared");
        assert!(!prepared.interpreted, "`{}` is compiled in", model.name);
        prepared.dynamics
    } else {
        Box::new(Interpreted::new(model).expect("interpretable"))
    }
}

fn report() {
    eprintln!("operation counts of the generated functions (each shared node once):");
    let models = COMPILED
        .iter()
        .map(|name| (name.to_string(), compiled_model(name)))
        .chain(LINKS.iter().map(|&n| (format!("chain-{n}"), chain(n))));
    for (name, model) in models {
        let generated = whiplash_codegen::generate(&model, &name).expect("generated");
        for (function, count) in &generated.op_counts {
            if matches!(
                function.as_str(),
                "mass_and_force" | "jacobian" | "channels"
            ) {
                eprintln!(
                    "  {name:<13} {function:<15} {:>6} ops  ({count})",
                    count.total()
                );
            }
        }
    }
}

/// Which implementation of the equations.
#[derive(Clone, Copy, Debug)]
enum Kind {
    Compiled,
    Interpreted,
}

impl std::fmt::Display for Kind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.pad(match self {
            Kind::Compiled => "compiled",
            Kind::Interpreted => "interpreted",
        })
    }
}

const KINDS: [Kind; 2] = [Kind::Compiled, Kind::Interpreted];

/// The four-segment model's equations, compiled and interpreted.
mod four_segment {
    use super::*;

    fn setup(kind: Kind) -> (Box<dyn Dynamics>, State) {
        let model = compiled_model("four-segment");
        let dynamics = equations(&model, matches!(kind, Kind::Compiled));
        let state = State::of(&model, &*dynamics);
        (dynamics, state)
    }

    #[divan::bench(args = KINDS)]
    fn mass_and_force(bencher: Bencher, kind: Kind) {
        let (d, s) = setup(kind);
        let n = s.q.len();
        let (mut mass, mut force) = (vec![0.0; n * n], vec![0.0; n]);
        bencher.bench_local(|| {
            d.mass_and_force(
                black_box(&s.a_v),
                black_box(&s.q),
                &s.qd,
                &[],
                &mut mass,
                &mut force,
            );
            black_box(&mass);
        });
    }

    #[divan::bench(args = KINDS)]
    fn jacobian(bencher: Bencher, kind: Kind) {
        let (d, s) = setup(kind);
        let n = s.q.len();
        let (mut jq, mut jqd) = (vec![0.0; n * n], vec![0.0; n * n]);
        bencher.bench_local(|| {
            d.jacobian(
                black_box(&s.a_v),
                black_box(&s.q),
                &s.qd,
                &[],
                &s.qdd,
                &mut jq,
                &mut jqd,
            );
            black_box(&jq);
        });
    }

    #[divan::bench(args = KINDS)]
    fn channels(bencher: Bencher, kind: Kind) {
        let (d, s) = setup(kind);
        let mut out = vec![0.0; d.layout().channels.len()];
        bencher.bench_local(|| {
            d.channels(
                black_box(&s.a_v),
                black_box(&s.q),
                &s.qd,
                &[],
                &s.qdd,
                &mut out,
            );
            black_box(&out);
        });
    }

    /// One right-hand side as the solver sees it: M and f, Cholesky, q̈ = M⁻¹f.
    #[divan::bench(args = KINDS)]
    fn accelerations(bencher: Bencher, kind: Kind) {
        let (d, s) = setup(kind);
        let n = s.q.len();
        let mut work = Workspace::new(n);
        let mut qdd = vec![0.0; n];
        bencher.bench_local(|| {
            solve::accelerations(
                &*d,
                0.05,
                black_box(&s.a_v),
                black_box(&s.q),
                &s.qd,
                &[],
                &mut qdd,
                &mut work,
            )
            .unwrap();
            black_box(&qdd);
        });
    }
}

/// The five-segment model (five links), compiled and interpreted.
mod five_segment {
    use super::*;

    #[divan::bench(args = KINDS)]
    fn mass_force_jacobian(bencher: Bencher, kind: Kind) {
        let model = compiled_model("five-segment");
        let d = equations(&model, matches!(kind, Kind::Compiled));
        let s = State::of(&model, &*d);
        let n = s.q.len();
        let (mut mass, mut force) = (vec![0.0; n * n], vec![0.0; n]);
        let (mut jq, mut jqd) = (vec![0.0; n * n], vec![0.0; n * n]);
        bencher.bench_local(|| {
            d.mass_and_force(
                black_box(&s.a_v),
                black_box(&s.q),
                &s.qd,
                &[],
                &mut mass,
                &mut force,
            );
            d.jacobian(&s.a_v, &s.q, &s.qd, &[], &s.qdd, &mut jq, &mut jqd);
            black_box((&mass, &jq));
        });
    }
}

/// Interpreted chains: how the cost of the equations grows with the number of links.
mod chain {
    use super::*;

    fn setup(n: usize) -> (Box<dyn Dynamics>, State) {
        let model = chain(n);
        let d = equations(&model, false);
        let s = State::of(&model, &*d);
        (d, s)
    }

    #[divan::bench(args = LINKS)]
    fn mass_and_force(bencher: Bencher, links: usize) {
        let (d, s) = setup(links);
        let n = links;
        let (mut mass, mut force) = (vec![0.0; n * n], vec![0.0; n]);
        bencher.bench_local(|| {
            d.mass_and_force(
                black_box(&s.a_v),
                black_box(&s.q),
                &s.qd,
                &[],
                &mut mass,
                &mut force,
            );
            black_box(&mass);
        });
    }

    #[divan::bench(args = LINKS)]
    fn jacobian(bencher: Bencher, links: usize) {
        let (d, s) = setup(links);
        let n = links;
        let (mut jq, mut jqd) = (vec![0.0; n * n], vec![0.0; n * n]);
        bencher.bench_local(|| {
            d.jacobian(
                black_box(&s.a_v),
                black_box(&s.q),
                &s.qd,
                &[],
                &s.qdd,
                &mut jq,
                &mut jqd,
            );
            black_box(&jq);
        });
    }

    #[divan::bench(args = LINKS)]
    fn channels(bencher: Bencher, links: usize) {
        let (d, s) = setup(links);
        let mut out = vec![0.0; d.layout().channels.len()];
        bencher.bench_local(|| {
            d.channels(
                black_box(&s.a_v),
                black_box(&s.q),
                &s.qd,
                &[],
                &s.qdd,
                &mut out,
            );
            black_box(&out);
        });
    }

    /// A whole default-scenario simulation of the chain through the interpreter.
    #[divan::bench(args = LINKS, sample_count = 5, sample_size = 1)]
    fn simulate(bencher: Bencher, links: usize) {
        // as a test (`cargo test --benches`, unoptimised) the short chain is enough
        if links > LINKS[0] && !std::env::args().any(|a| a == "--bench") {
            return;
        }
        let prepared = Prepared::new(chain(links), false).expect("prepared");
        let options = SolverOptions::default();
        bencher.bench_local(|| simulate::simulate(black_box(&prepared), &options).unwrap());
    }

    /// The same whole simulation (prepare, solve, channels, criteria) with the chain's
    /// equations compiled in: `cargo bench -p whiplash --features bench-chains --bench
    /// equations -- simulate_compiled`.
    #[cfg(feature = "bench-chains")]
    #[divan::bench(args = LINKS, sample_count = 20, sample_size = 1)]
    fn simulate_compiled(bencher: Bencher, links: usize) {
        let model = chain(links);
        let options = SolverOptions::default();
        bencher
            .with_inputs(|| model.clone())
            .bench_local_values(|model| {
                let prepared = Prepared::new(model, true).expect("prepared");
                assert!(!prepared.interpreted, "chain-{links} is compiled in");
                let sim = simulate::simulate(&prepared, &options).unwrap();
                whiplash::criteria::summarize(&prepared.model, &sim).unwrap()
            });
    }
}
