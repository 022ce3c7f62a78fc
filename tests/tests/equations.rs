//! The generated equations checked by physics and by an independent evaluation.

use nalgebra::{DMatrix, DVector};
use whiplash::equations::dynamics::{BaseInput, Dynamics};
use whiplash::equations::interpreted::Interpreted;
use whiplash::equations::registry::{self, MODELS};
use whiplash_spec::Model;

/// A small deterministic generator, so failures reproduce.
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

fn load(name: &str) -> Model {
    let compiled = registry::find(name).unwrap();
    whiplash_spec::parse(compiled.yaml, &format!("{name}.yaml")).unwrap()
}

/// The compiled equations of `model`, seat-driven or driven at T1.
fn compiled_as(model: &Model, driven: bool) -> Box<dyn Dynamics> {
    let compiled = registry::find(&model.name).unwrap();
    let build = match driven {
        true => compiled.driven.expect("the model has a lower-neck pivot"),
        false => compiled.build,
    };
    let values: Vec<f64> = compiled
        .parameters
        .iter()
        .map(|path| {
            model
                .parameters()
                .into_iter()
                .find(|p| p.path == *path)
                .unwrap()
                .value
        })
        .collect();
    build(&values)
}

/// One set of equations of a model to check: seat-driven, or driven at T1; compiled, or for
/// the joint laws' model (not compiled in) the interpreter's.
struct Case {
    model: Model,
    driven: bool,
    /// The equations at parameter values in the order of their layout's.
    build: fn(&[f64]) -> Box<dyn Dynamics>,
    /// The first link integrated (past the prescribed ones when driven).
    first: usize,
}

impl Case {
    fn interpreted(&self) -> Interpreted {
        match self.driven {
            true => Interpreted::driven(&self.model).unwrap().unwrap(),
            false => Interpreted::new(&self.model).unwrap(),
        }
    }
    /// The equations at the model's values: compiled, when the model is.
    fn compiled(&self) -> Box<dyn Dynamics> {
        match registry::find(&self.model.name) {
            Some(_) => compiled_as(&self.model, self.driven),
            None => (self.build)(&self.interpreted().parameters()),
        }
    }
    /// The number of coordinates.
    fn n(&self) -> usize {
        self.model.links.len() - self.first
    }
}

/// Every compiled model's equations, seat-driven and, when it has a lower-neck pivot, driven
/// at T1.
fn cases() -> Vec<Case> {
    let mut cases = Vec::new();
    for compiled_model in MODELS {
        let model = load(compiled_model.name);
        cases.push(Case {
            model: model.clone(),
            driven: false,
            build: compiled_model.build,
            first: 0,
        });
        if let Some(build) = compiled_model.driven {
            let first = model.anatomy().unwrap().lower_neck_pivot.unwrap();
            cases.push(Case {
                model,
                driven: true,
                build,
                first,
            });
        }
    }
    assert!(
        cases.iter().filter(|c| c.driven).count() >= 2,
        "the paper's models drive at T1"
    );
    cases
}

/// `tests/models/joint-laws.yaml`: one pivot of each joint law (a smooth table with a damping
/// factor, a range of motion), not compiled in.
fn joint_laws() -> Model {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/models/joint-laws.yaml");
    whiplash_spec::load(std::path::Path::new(path)).unwrap()
}

/// The joint laws' model interpreted at `values`, in the order of its layout's parameters.
fn joint_laws_at(values: &[f64], driven: bool) -> Box<dyn Dynamics> {
    let mut model = joint_laws();
    let paths = match driven {
        false => Interpreted::new(&model)
            .unwrap()
            .layout()
            .parameters
            .clone(),
        true => Interpreted::driven(&model)
            .unwrap()
            .unwrap()
            .layout()
            .parameters
            .clone(),
    };
    for (path, &value) in paths.iter().zip(values) {
        model.set_parameter(path, value).unwrap();
    }
    match driven {
        false => Box::new(Interpreted::new(&model).unwrap()),
        true => Box::new(Interpreted::driven(&model).unwrap().unwrap()),
    }
}

/// Every compiled model's cases and the joint laws' model's, seat-driven and driven at T1.
fn cases_and_joint_laws() -> Vec<Case> {
    let model = joint_laws();
    let first = model.anatomy().unwrap().lower_neck_pivot.unwrap();
    let seat: fn(&[f64]) -> Box<dyn Dynamics> = |values| joint_laws_at(values, false);
    let t1: fn(&[f64]) -> Box<dyn Dynamics> = |values| joint_laws_at(values, true);
    let mut all = cases();
    all.push(Case {
        model: model.clone(),
        driven: false,
        build: seat,
        first: 0,
    });
    all.push(Case {
        model,
        driven: true,
        build: t1,
        first,
    });
    all
}

/// The seat-driven base input of the pulse `a_v` (m/s²).
fn pulse(a_v: f64) -> BaseInput {
    BaseInput {
        a_x: a_v,
        ..BaseInput::default()
    }
}

/// A random state of the links `case` integrates near the posture, with contact and both
/// spring sides reachable, and a random base input (the pulse, or T1's motion).
fn random_case_state(rng: &mut Lcg, case: &Case) -> (BaseInput, Vec<f64>, Vec<f64>) {
    let links = &case.model.links[case.first..];
    let q = links
        .iter()
        .map(|l| l.angle + rng.range(-0.6, 0.6))
        .collect();
    let qd = links.iter().map(|_| rng.range(-20.0, 20.0)).collect();
    let base = match case.driven {
        false => pulse(rng.range(-100.0, 100.0)),
        true => BaseInput {
            a_x: rng.range(-100.0, 100.0),
            a_y: rng.range(-100.0, 100.0),
            rot: rng.range(-0.5, 0.5),
            omega: rng.range(-20.0, 20.0),
            alpha: rng.range(-500.0, 500.0),
            t: 0.0,
        },
    };
    (base, q, qd)
}

/// q̈ = M⁻¹ f.
fn accelerations(d: &dyn Dynamics, a_v: &BaseInput, q: &[f64], qd: &[f64]) -> Vec<f64> {
    let n = q.len();
    let (mut m, mut f) = (vec![0.0; n * n], vec![0.0; n]);
    d.mass_and_force(a_v, q, qd, &[], &mut m, &mut f);
    let m = DMatrix::from_row_slice(n, n, &m);
    let qdd = m
        .cholesky()
        .expect("M is positive definite")
        .solve(&DVector::from_vec(f));
    qdd.iter().copied().collect()
}

#[test]
fn compiled_matches_interpreter() {
    let mut rng = Lcg(1);
    for case in cases() {
        let model = &case.model;
        let generated = case.compiled();
        let tape = case.interpreted();
        assert_eq!(generated.layout(), tape.layout());
        assert_eq!(generated.parameters(), tape.parameters());
        assert_eq!(generated.driven(), case.driven);
        assert_eq!(tape.driven(), case.driven);
        let n = case.n();
        let nc = generated.layout().channels.len();
        let nr = generated.layout().roots.len();
        for _ in 0..50 {
            let (a_v, q, qd) = random_case_state(&mut rng, &case);
            let a_v = &a_v;
            let qdd: Vec<f64> = (0..n).map(|_| rng.range(-500.0, 500.0)).collect();
            let mut outs = Vec::new();
            for d in [&*generated, &tape as &dyn Dynamics] {
                let mut m = vec![0.0; n * n];
                let mut f = vec![0.0; n];
                let mut jq = vec![0.0; n * n];
                let mut jqd = vec![0.0; n * n];
                let mut ch = vec![0.0; nc];
                let mut r = vec![0.0; nr];
                d.mass_and_force(a_v, &q, &qd, &[], &mut m, &mut f);
                d.jacobian(a_v, &q, &qd, &[], &qdd, &mut jq, &mut jqd);
                d.channels(a_v, &q, &qd, &[], &qdd, &mut ch);
                d.roots(a_v, &q, &qd, &[], &mut r);
                let e = d.energy(a_v, &q, &qd, &[]);
                outs.push([m, f, jq, jqd, ch, r, vec![e]].concat());
            }
            for (i, (a, b)) in outs[0].iter().zip(&outs[1]).enumerate() {
                let scale = a.abs().max(b.abs()).max(1.0);
                assert!(
                    (a - b).abs() <= 1e-12 * scale,
                    "{}: output {i}: {a} vs {b}",
                    model.name
                );
            }
        }
    }
}

#[test]
fn mass_matrix_is_symmetric_positive_definite() {
    let mut rng = Lcg(2);
    for case in cases_and_joint_laws() {
        let model = &case.model;
        let d = case.compiled();
        let n = case.n();
        for _ in 0..100 {
            let (a_v, q, qd) = random_case_state(&mut rng, &case);
            let (mut m, mut f) = (vec![0.0; n * n], vec![0.0; n]);
            d.mass_and_force(&a_v, &q, &qd, &[], &mut m, &mut f);
            for r in 0..n {
                for c in 0..n {
                    assert_eq!(m[r * n + c], m[c * n + r]);
                }
            }
            let eigen = DMatrix::from_row_slice(n, n, &m).symmetric_eigenvalues();
            assert!(eigen.min() > 0.0, "{}: eigenvalues {eigen}", model.name);
        }
    }
}

#[test]
fn jacobian_matches_finite_differences() {
    let mut rng = Lcg(3);
    for case in cases_and_joint_laws() {
        let model = &case.model;
        let d = case.compiled();
        let n = case.n();
        let mut checked = 0;
        while checked < 30 {
            let (a_v, q, qd) = random_case_state(&mut rng, &case);
            let a_v = &a_v;
            let qdd = accelerations(&*d, a_v, &q, &qd);
            let (mut jq, mut jqd) = (vec![0.0; n * n], vec![0.0; n * n]);
            d.jacobian(a_v, &q, &qd, &[], &qdd, &mut jq, &mut jqd);
            // ∂q̈/∂q = M⁻¹·jac_q and ∂q̈/∂q̇ = M⁻¹·jac_qd.
            let (mut m, mut f) = (vec![0.0; n * n], vec![0.0; n]);
            d.mass_and_force(a_v, &q, &qd, &[], &mut m, &mut f);
            let chol = DMatrix::from_row_slice(n, n, &m).cholesky().unwrap();
            let analytic_q = chol.solve(&DMatrix::from_row_slice(n, n, &jq));
            let analytic_qd = chol.solve(&DMatrix::from_row_slice(n, n, &jqd));
            // Skip states within a step of a kink, where a difference quotient is meaningless.
            let h = 1e-6;
            let mut roots = vec![0.0; d.layout().roots.len()];
            d.roots(a_v, &q, &qd, &[], &mut roots);
            if roots.iter().any(|r| r.abs() < 1e-3) {
                continue;
            }
            checked += 1;
            for k in 0..n {
                for (which, analytic) in [(0, &analytic_q), (1, &analytic_qd)] {
                    let (mut qp, mut qm, mut qdp, mut qdm) =
                        (q.clone(), q.clone(), qd.clone(), qd.clone());
                    let step = if which == 0 { h } else { h * 100.0 };
                    if which == 0 {
                        qp[k] += step;
                        qm[k] -= step;
                    } else {
                        qdp[k] += step;
                        qdm[k] -= step;
                    }
                    let plus = accelerations(&*d, a_v, &qp, &qdp);
                    let minus = accelerations(&*d, a_v, &qm, &qdm);
                    for r in 0..n {
                        let fd = (plus[r] - minus[r]) / (2.0 * step);
                        let exact = analytic[(r, k)];
                        let tol = 1e-5 * exact.abs().max(1.0);
                        assert!(
                            (fd - exact).abs() < tol,
                            "{}: d qdd[{r}]/d {}[{k}]: fd {fd} vs {exact}",
                            model.name,
                            ["q", "qd"][which]
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn preloaded_posture_is_at_rest() {
    // driven at T1, T1 at rest and the links below it unturned hold the posture too
    for case in cases_and_joint_laws() {
        let model = &case.model;
        let d = case.compiled();
        let q: Vec<f64> = model.links[case.first..].iter().map(|l| l.angle).collect();
        let qd = vec![0.0; q.len()];
        let qdd = accelerations(&*d, &BaseInput::default(), &q, &qd);
        for (i, a) in qdd.iter().enumerate() {
            assert!(
                a.abs() < 1e-10,
                "{}: link {i} accelerates at {a} rad/s^2",
                model.name
            );
        }
    }
}

/// A hanging double pendulum of point masses on massless rods against its textbook equations.
#[test]
fn double_pendulum_matches_textbook() {
    // Gravity reversed makes the links hang: the textbook's θ from the downward vertical.
    let text = r#"
gravity: -9.81
links:
  - { name: upper, mass: 0, length: 0.7, inertia: 0, angle: 0.3 }
  - { name: lower, mass: 0, length: 0.4, inertia: 0, angle: -0.5 }
pivots:
  - { name: hinge, below: seat, above: upper, spring: { flexion: 0, extension: 0 } }
  - { name: elbow, below: upper, above: lower, spring: { flexion: 0, extension: 0 } }
bodies:
  - { name: bob1, link: upper, mass: 1.3, inertia: 0 }
  - { name: bob2, link: lower, mass: 0.8, inertia: 0 }
pulse: { half_sine: { delta_v: 0, duration: 0.1 } }
posture: none
"#;
    let model = whiplash_spec::parse(text, "double-pendulum.yaml").unwrap();
    let d = Interpreted::new(&model).unwrap();
    let (m1, m2, l1, l2, g) = (1.3, 0.8, 0.7, 0.4, 9.81);
    let mut rng = Lcg(4);
    for _ in 0..20 {
        let (t1, t2) = (rng.range(-3.0, 3.0), rng.range(-3.0, 3.0));
        let (w1, w2) = (rng.range(-5.0, 5.0), rng.range(-5.0, 5.0));
        let qdd = accelerations(&d, &BaseInput::default(), &[t1, t2], &[w1, w2]);
        // (m1+m2)·l1·θ1'' + m2·l2·θ2''·cos(θ1−θ2) = −m2·l2·θ2'²·sin(θ1−θ2) − (m1+m2)·g·sin θ1
        // m2·l1·θ1''·cos(θ1−θ2) + m2·l2·θ2''    =  m2·l1·θ1'²·sin(θ1−θ2) − m2·g·sin θ2
        let c = (t1 - t2).cos();
        let s = (t1 - t2).sin();
        let a = DMatrix::from_row_slice(2, 2, &[(m1 + m2) * l1, m2 * l2 * c, m2 * l1 * c, m2 * l2]);
        let b = DVector::from_vec(vec![
            -m2 * l2 * w2 * w2 * s - (m1 + m2) * g * t1.sin(),
            m2 * l1 * w1 * w1 * s - m2 * g * t2.sin(),
        ]);
        let textbook = a.lu().solve(&b).unwrap();
        for i in 0..2 {
            assert!(
                (qdd[i] - textbook[i]).abs() < 1e-10 * textbook[i].abs().max(1.0),
                "{qdd:?} vs {textbook}"
            );
        }
    }
}

/// The interpreter has no size limit: a chain longer than any fixed buffer is at rest in its
/// preloaded posture.
#[test]
fn long_interpreted_chain_is_at_rest() {
    let yaml = whiplash_spec::examples::chain_yaml(34);
    let model = whiplash_spec::parse(&yaml, "chain-34.yaml").unwrap();
    let d = Interpreted::new(&model).unwrap();
    let q: Vec<f64> = model.links.iter().map(|l| l.angle).collect();
    let qdd = accelerations(&d, &BaseInput::default(), &q, &vec![0.0; q.len()]);
    assert!(qdd.iter().all(|a| a.abs() < 1e-8), "{qdd:?}");
}

/// `f − M·q̈` at fixed accelerations.
fn residual(d: &dyn Dynamics, a_v: &BaseInput, q: &[f64], qd: &[f64], qdd: &[f64]) -> Vec<f64> {
    let n = q.len();
    let (mut m, mut f) = (vec![0.0; n * n], vec![0.0; n]);
    d.mass_and_force(a_v, q, qd, &[], &mut m, &mut f);
    (0..n)
        .map(|r| f[r] - (0..n).map(|c| m[r * n + c] * qdd[c]).sum::<f64>())
        .collect()
}

/// The generated tangents (the forcing of the sensitivity equations and the channels'
/// derivatives) against central differences of the generated functions along random
/// directions in the state, the accelerations, the pulse and every parameter, and the
/// interpreter's tangents against the compiled ones.
#[test]
fn tangents_match_finite_differences() {
    let mut rng = Lcg(11);
    for case in cases_and_joint_laws() {
        let model = &case.model;
        let d = case.compiled();
        let interpreted = case.interpreted();
        let (n, nc) = (case.n(), d.layout().channels.len());
        let p0 = d.parameters();
        let flags: Vec<String> = model
            .parameters()
            .into_iter()
            .filter(|p| p.flag)
            .map(|p| p.path)
            .collect();
        let mut checked = 0;
        while checked < 20 {
            let (a_v, q, qd) = random_case_state(&mut rng, &case);
            let a_v = &a_v;
            let qdd = accelerations(&*d, a_v, &q, &qd);
            let mut roots = vec![0.0; d.layout().roots.len()];
            d.roots(a_v, &q, &qd, &[], &mut roots);
            if roots.iter().any(|r| r.abs() < 1e-3) {
                continue;
            }
            checked += 1;
            let dq: Vec<f64> = (0..n).map(|_| rng.range(-1.0, 1.0)).collect();
            let dqd: Vec<f64> = (0..n).map(|_| rng.range(-10.0, 10.0)).collect();
            let dqdd: Vec<f64> = (0..n).map(|_| rng.range(-100.0, 100.0)).collect();
            let da_v = rng.range(-50.0, 50.0);
            // the base input's tangent, which the equations driven at T1 read instead of δa_v
            let db = match case.driven {
                false => BaseInput::default(),
                true => BaseInput {
                    a_x: rng.range(-50.0, 50.0),
                    a_y: rng.range(-50.0, 50.0),
                    rot: rng.range(-1.0, 1.0),
                    omega: rng.range(-10.0, 10.0),
                    alpha: rng.range(-100.0, 100.0),
                    t: 0.0,
                },
            };
            // the base input moved along the direction by `step`
            let moved = |step: f64| match case.driven {
                false => pulse(a_v.a_x + step * da_v),
                true => BaseInput {
                    a_x: a_v.a_x + step * db.a_x,
                    a_y: a_v.a_y + step * db.a_y,
                    rot: a_v.rot + step * db.rot,
                    omega: a_v.omega + step * db.omega,
                    alpha: a_v.alpha + step * db.alpha,
                    t: 0.0,
                },
            };
            // each parameter moved in proportion to its size (flags stay)
            let dp: Vec<f64> = d
                .layout()
                .parameters
                .iter()
                .zip(&p0)
                .map(|(path, &v)| {
                    let scale = if flags.contains(path) {
                        0.0
                    } else {
                        v.abs().max(1e-3)
                    };
                    scale * rng.range(-1.0, 1.0)
                })
                .collect();
            let direction = whiplash::equations::dynamics::Direction {
                a_v: da_v,
                base: db,
                q: &dq,
                qd: &dqd,
                z: &[],
                qdd: &dqdd,
                params: &dp,
            };
            let (mut tangent, mut channel_tangent) = (vec![0.0; n], vec![0.0; nc]);
            d.force_tangent(a_v, &q, &qd, &[], &qdd, &direction, &mut tangent);
            d.channel_tangent(a_v, &q, &qd, &[], &qdd, &direction, &mut channel_tangent);
            let (mut tangent_i, mut channel_tangent_i) = (vec![0.0; n], vec![0.0; nc]);
            interpreted.force_tangent(a_v, &q, &qd, &[], &qdd, &direction, &mut tangent_i);
            interpreted.channel_tangent(
                a_v,
                &q,
                &qd,
                &[],
                &qdd,
                &direction,
                &mut channel_tangent_i,
            );
            for (c, i) in tangent
                .iter()
                .zip(&tangent_i)
                .chain(channel_tangent.iter().zip(&channel_tangent_i))
            {
                assert!((c - i).abs() <= 1e-9 * c.abs().max(1.0), "{c} vs {i}");
            }
            let h = 1e-6;
            let fd_of = |sign: f64| {
                let at = |x: &[f64], dx: &[f64]| -> Vec<f64> {
                    x.iter().zip(dx).map(|(x, dx)| x + sign * h * dx).collect()
                };
                let dyn_p = (case.build)(&at(&p0, &dp));
                let (qm, qdm) = (at(&q, &dq), at(&qd, &dqd));
                let a = moved(sign * h);
                let r = residual(&*dyn_p, &a, &qm, &qdm, &qdd);
                let mut channels = vec![0.0; nc];
                dyn_p.channels(&a, &qm, &qdm, &[], &at(&qdd, &dqdd), &mut channels);
                (r, channels)
            };
            let ((r_plus, c_plus), (r_minus, c_minus)) = (fd_of(1.0), fd_of(-1.0));
            // the roots' tangents: along the same direction in (q, q̇, p)
            let nr = d.layout().roots.len();
            let (mut root_tangent, mut root_tangent_i) = (vec![0.0; nr], vec![0.0; nr]);
            d.root_tangent(a_v, &q, &qd, &[], &direction, &mut root_tangent);
            interpreted.root_tangent(a_v, &q, &qd, &[], &direction, &mut root_tangent_i);
            let roots_at = |sign: f64| {
                let at = |x: &[f64], dx: &[f64]| -> Vec<f64> {
                    x.iter().zip(dx).map(|(x, dx)| x + sign * h * dx).collect()
                };
                let dyn_p = (case.build)(&at(&p0, &dp));
                let mut roots = vec![0.0; nr];
                dyn_p.roots(
                    &moved(sign * h),
                    &at(&q, &dq),
                    &at(&qd, &dqd),
                    &[],
                    &mut roots,
                );
                roots
            };
            let (g_plus, g_minus) = (roots_at(1.0), roots_at(-1.0));
            for r in 0..nr {
                let fd = (g_plus[r] - g_minus[r]) / (2.0 * h);
                let size = root_tangent[r].abs().max(1.0);
                assert!(
                    (fd - root_tangent[r]).abs() <= 1e-6 * size,
                    "{}: tangent of root {}: fd {fd} vs {}",
                    model.name,
                    d.layout().roots[r],
                    root_tangent[r]
                );
                assert!((root_tangent[r] - root_tangent_i[r]).abs() <= 1e-12 * size);
            }
            let names = &d.layout().channels;
            let rows = (0..n)
                .map(|r| (format!("residual[{r}]"), tangent[r], r_plus[r], r_minus[r]))
                .chain((0..nc).map(|c| {
                    (
                        names[c].name.clone(),
                        channel_tangent[c],
                        c_plus[c],
                        c_minus[c],
                    )
                }));
            for (what, exact, plus, minus) in rows {
                let fd = (plus - minus) / (2.0 * h);
                let size = exact.abs().max(plus.abs()).max(1.0);
                assert!(
                    (fd - exact).abs() <= 1e-5 * size,
                    "{}: tangent of {what}: fd {fd} vs {exact}",
                    model.name
                );
            }
        }
    }
}

/// The per-sample function gives what M and f, a Cholesky solve and the channels give
/// separately: bit for bit interpreted, and compiled within what its sines and cosines (the
/// polynomial's, where the solver's functions take libm's, an ulp apart) change once the
/// solve for q̈ has amplified them by M's condition number (up to about 10⁴ at these states).
#[test]
fn sample_is_accelerations_then_channels() {
    let mut rng = Lcg(17);
    for case in cases() {
        let model = &case.model;
        let interpreted = case.interpreted();
        let d = case.compiled();
        for (dynamics, exact) in [(&*d as &dyn Dynamics, false), (&interpreted, true)] {
            let (n, nc) = (case.n(), dynamics.layout().channels.len());
            let mut work = whiplash::solve::Workspace::new(n);
            for _ in 0..20 {
                let (a_v, q, qd) = random_case_state(&mut rng, &case);
                let a_v = &a_v;
                let mut qdd = vec![0.0; n];
                whiplash::solve::accelerations(
                    dynamics,
                    0.0,
                    a_v,
                    &q,
                    &qd,
                    &[],
                    &mut qdd,
                    &mut work,
                )
                .unwrap();
                let mut channels = vec![0.0; nc];
                dynamics.channels(a_v, &q, &qd, &[], &qdd, &mut channels);
                let (mut sampled_qdd, mut sampled) = (vec![0.0; n], vec![0.0; nc]);
                dynamics
                    .sample(a_v, &q, &qd, &[], &mut sampled_qdd, &mut sampled)
                    .unwrap();
                if exact {
                    assert_eq!(sampled_qdd, qdd, "{}", model.name);
                    assert_eq!(sampled, channels, "{}", model.name);
                }
                let values = sampled_qdd.iter().zip(&qdd);
                for (i, (a, b)) in values.chain(sampled.iter().zip(&channels)).enumerate() {
                    let scale = a.abs().max(b.abs()).max(1.0);
                    assert!(
                        (a - b).abs() <= 1e-10 * scale,
                        "{}: value {i}: {a} vs {b}",
                        model.name
                    );
                }
            }
        }
    }
}

/// Four samples through `sample_lanes` are, lane by lane and bit for bit, what `sample` gives
/// each of them, for every compiled model seat-driven and driven at T1 (so that a run alone
/// and the same run in a sweep, whose samples fall into lanes alike, agree to the last bit).
#[test]
fn sample_lanes_is_sample_in_every_lane() {
    use whiplash::equations::lanes::{BaseLanes, F64x4, LANES};
    let mut rng = Lcg(23);
    for case in cases() {
        let d = case.compiled();
        let (n, nc) = (case.n(), d.layout().channels.len());
        for _ in 0..250 {
            let samples: Vec<_> = (0..LANES)
                .map(|_| random_case_state(&mut rng, &case))
                .collect();
            // the angles or the rates of the four samples as lanes
            let lanes = |rates: bool| -> Vec<F64x4> {
                let of = |l: usize| if rates { &samples[l].2 } else { &samples[l].1 };
                (0..n)
                    .map(|i| F64x4(std::array::from_fn(|l| of(l)[i])))
                    .collect()
            };
            let (q, qd) = (lanes(false), lanes(true));
            let base = BaseLanes::new(std::array::from_fn(|l| samples[l].0));
            let (mut qdd, mut rows) = (vec![F64x4::default(); n], vec![0.0; LANES * nc]);
            d.sample_lanes(&base, &q, &qd, &[], &mut qdd, &mut rows)
                .unwrap();
            for (l, (b, q, qd)) in samples.iter().enumerate() {
                let (mut qdd1, mut out1) = (vec![0.0; n], vec![0.0; nc]);
                d.sample(b, q, qd, &[], &mut qdd1, &mut out1).unwrap();
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                let lane = |v: &[F64x4]| v.iter().map(|x| x.0[l].to_bits()).collect::<Vec<_>>();
                assert_eq!(lane(&qdd), bits(&qdd1), "{}", case.model.name);
                assert_eq!(
                    bits(&rows[l * nc..(l + 1) * nc]),
                    bits(&out1),
                    "{}",
                    case.model.name
                );
            }
        }
    }
}

/// The rows of a block of samples, four at a time and the rest one by one, are bit for bit
/// those `solve::sample` gives sample by sample.
#[test]
fn sample_rows_are_the_samples_rows() {
    let mut rng = Lcg(29);
    for case in cases() {
        let d = case.compiled();
        let (n, nc) = (case.n(), d.layout().channels.len());
        // 4·4 + 3 samples: whole groups of lanes and a remainder
        let samples: Vec<_> = (0..19)
            .map(|_| random_case_state(&mut rng, &case))
            .collect();
        let times: Vec<f64> = (0..samples.len()).map(|k| k as f64 * 1e-3).collect();
        let states: Vec<f64> = samples
            .iter()
            .flat_map(|(_, q, qd)| q.iter().chain(qd).copied())
            .collect();
        let base = |t: f64| samples[(t * 1e3).round() as usize].0;
        let mut rows = vec![f64::NAN; (samples.len() + 5) * nc];
        whiplash::solve::sample_rows(&*d, &times, &base, &states, &mut rows).unwrap();
        for (k, (b, q, qd)) in samples.iter().enumerate() {
            let (mut qdd, mut row) = (vec![0.0; n], vec![0.0; nc]);
            whiplash::solve::sample(&*d, times[k], b, q, qd, &[], &mut qdd, &mut row).unwrap();
            let got = &rows[k * nc..(k + 1) * nc];
            assert!(
                got.iter()
                    .zip(&row)
                    .all(|(a, b)| a.to_bits() == b.to_bits()),
                "{}: sample {k}",
                case.model.name
            );
        }
        // past the block's samples, nothing written
        assert!(rows[samples.len() * nc..].iter().all(|v| v.is_nan()));
    }
}
