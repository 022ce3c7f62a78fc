//! The solver's tests: every method against closed forms (`closed_forms.rs`), against broken
//! equations and failing samples (`faults.rs`), and here the linear algebra, the Jacobian
//! against finite differences, stop times and the first step.

use super::linalg::{Workspace, lu_in_place, lu_solve};
use super::system::System;
use super::*;
use crate::equations::cholesky::{cholesky_in_place, cholesky_solve};
use crate::equations::dynamics::Layout;
use crate::equations::dynamics::{BaseInput, Direction, Dynamics};

/// The `Dynamics` methods a solver test double never has called: the per-sample function.
macro_rules! no_samples {
    () => {
        fn sample(
            &self,
            _a: &BaseInput,
            _q: &[f64],
            _qd: &[f64],
            _z: &[f64],
            _qdd: &mut [f64],
            _out: &mut [f64],
        ) -> Result<(), usize> {
            unreachable!("the solver tests sample no channels")
        }
    };
}

/// The `Dynamics` tangents of a test double that integrates no sensitivities: the force
/// tangent along a direction in the state and the pulse only (what a restart of the default
/// BDF asks for, its q⃛), from the double's own `jacobian` and its forces at a_v ± 1 (exact,
/// the forces being linear in a_v); the others are never called.
macro_rules! no_tangents {
    () => {
        fn force_tangent(
            &self,
            a: &BaseInput,
            q: &[f64],
            qd: &[f64],
            _z: &[f64],
            qdd: &[f64],
            d: &Direction<'_>,
            out: &mut [f64],
        ) {
            let n = q.len();
            let (mut jq, mut jqd) = (vec![0.0; n * n], vec![0.0; n * n]);
            self.jacobian(a, q, qd, &[], qdd, &mut jq, &mut jqd);
            let (mut mass, mut up, mut down) = (vec![0.0; n * n], vec![0.0; n], vec![0.0; n]);
            self.mass_and_force(
                &BaseInput {
                    a_x: a.a_x + 1.0,
                    ..*a
                },
                q,
                qd,
                &[],
                &mut mass,
                &mut up,
            );
            self.mass_and_force(
                &BaseInput {
                    a_x: a.a_x - 1.0,
                    ..*a
                },
                q,
                qd,
                &[],
                &mut mass,
                &mut down,
            );
            for i in 0..n {
                out[i] = 0.5 * (up[i] - down[i]) * d.a_v;
                for j in 0..n {
                    out[i] += jq[i * n + j] * d.q[j] + jqd[i * n + j] * d.qd[j];
                }
            }
        }
        fn channel_tangent(
            &self,
            _a: &BaseInput,
            _q: &[f64],
            _qd: &[f64],
            _z: &[f64],
            _qdd: &[f64],
            _d: &Direction<'_>,
            _out: &mut [f64],
        ) {
            unreachable!("the solver tests integrate no sensitivities of this model")
        }
        fn root_tangent(
            &self,
            _base: &BaseInput,
            _q: &[f64],
            _qd: &[f64],
            _z: &[f64],
            _d: &Direction<'_>,
            _out: &mut [f64],
        ) {
            unreachable!("the solver tests integrate no sensitivities of this model")
        }
    };
}

fn layout(name: &str, n: usize, roots: &[&str]) -> Layout {
    Layout {
        name: name.to_string(),
        links: (0..n).map(|i| format!("link{i}")).collect(),
        pivots: (0..n).map(|i| format!("pivot{i}")).collect(),
        channels: Vec::new(),
        roots: roots.iter().map(|r| r.to_string()).collect(),
        parameters: Vec::new(),
        states: Vec::new(),
    }
}

fn grid(t_end: f64, samples: usize) -> Vec<f64> {
    (0..samples)
        .map(|k| t_end * k as f64 / (samples - 1) as f64)
        .collect()
}

fn no_pulse(_t: f64) -> BaseInput {
    BaseInput::default()
}

/// The seat-driven base input of the pulse `a_v` (m/s²).
fn pulse_of(a_v: f64) -> BaseInput {
    BaseInput {
        a_x: a_v,
        ..BaseInput::default()
    }
}

mod closed_forms;
mod faults;
mod states;

use closed_forms::{DoublePendulum, Linear};

fn options(method: Method, rtol: f64, atol: f64) -> SolverOptions {
    SolverOptions {
        method,
        rtol,
        atol,
        ..Default::default()
    }
}

#[test]
fn method_names_round_trip() {
    for method in Method::ALL {
        assert_eq!(method.to_string().parse::<Method>(), Ok(method));
    }
    let err = "rk4".parse::<Method>().unwrap_err();
    assert_eq!(
        err.to_string(),
        "unknown solver method `rk4` (expected bdf, diffsol-bdf, esdirk34 or tr-bdf2)"
    );
}

#[test]
fn cholesky_solves_spd_system() {
    let n = 3;
    let a = [4.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.5, 0.2, 2.0];
    let b = [1.0, -2.0, 0.5];
    let mut l = a;
    cholesky_in_place(&mut l, n).unwrap();
    let mut x = b;
    cholesky_solve(&l, n, &mut x);
    for i in 0..n {
        let ax: f64 = (0..n).map(|j| a[i * n + j] * x[j]).sum();
        assert!((ax - b[i]).abs() < 1e-14, "row {i}: {ax} != {}", b[i]);
    }
    let mut indefinite = [1.0, 2.0, 2.0, 1.0];
    assert_eq!(cholesky_in_place(&mut indefinite, 2), Err(1));
}

#[test]
fn lu_solves_a_system_that_needs_pivoting() {
    let a = [0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 3.0, 0.5, 4.0];
    let x = [1.5, -2.0, 0.25];
    let mut b: Vec<f64> = (0..3)
        .map(|i| (0..3).map(|j| a[i * 3 + j] * x[j]).sum())
        .collect();
    let (mut lu, mut pivots) = (a, [0; 3]);
    assert!(lu_in_place(&mut lu, 3, &mut pivots));
    lu_solve(&lu, 3, &pivots, &mut b);
    for i in 0..3 {
        assert!((b[i] - x[i]).abs() < 1e-14, "{b:?}");
    }
    let mut singular = [1.0, 2.0, 2.0, 4.0];
    assert!(!lu_in_place(&mut singular, 2, &mut [0; 2]));
}

/// (5) the assembled Jacobian equals central differences of the right-hand side.
#[test]
fn jacobian_matches_finite_differences() {
    let dynamics = DoublePendulum::new(0.3);
    let pulse = |t: f64| pulse_of(80.0 * (std::f64::consts::PI * t / 0.1).sin());
    let y0 = [0.3, -0.4, 1.5, -2.0];
    let model = System::new(&dynamics, &pulse, &[], false, &y0);
    let (m, t) = (4, 0.03);
    let mut jac = vec![f64::NAN; m * m];
    model.jacobian(&y0, t, &mut jac);
    let (mut plus, mut minus) = (vec![0.0; m], vec![0.0; m]);
    for j in 0..m {
        let h = 1e-6 * (1.0 + y0[j].abs());
        let mut y = y0;
        y[j] = y0[j] + h;
        model.rhs(&y, t, &mut plus);
        y[j] = y0[j] - h;
        model.rhs(&y, t, &mut minus);
        for i in 0..m {
            let fd = (plus[i] - minus[i]) / (2.0 * h);
            let an = jac[j * m + i];
            assert!(
                (fd - an).abs() < 1e-6 * (1.0 + an.abs()),
                "d f{i} / d y{j}: analytic {an}, fd {fd}"
            );
        }
    }
    let v = [0.7, -0.2, 0.4, 1.1];
    let mut jv = vec![0.0; m];
    model.jac_mul(&y0, t, &v, &mut jv);
    for i in 0..m {
        let dense: f64 = (0..m).map(|j| jac[j * m + i] * v[j]).sum();
        assert!((dense - jv[i]).abs() < 1e-12 * (1.0 + dense.abs()));
    }
    // accelerations() agrees with the right-hand side
    let mut work = Workspace::new(2);
    let mut qdd = [0.0; 2];
    accelerations(
        &dynamics,
        t,
        &pulse(t),
        &y0[..2],
        &y0[2..],
        &[],
        &mut qdd,
        &mut work,
    )
    .unwrap();
    model.rhs(&y0, t, &mut plus);
    assert_eq!(&plus[2..], &qdd);
}

/// Stop times at the pulse breakpoints are hit exactly and do not disturb the solution.
#[test]
fn breakpoints_and_degenerate_grids() {
    let model = Linear {
        b: 1.0,
        ..Linear::new()
    };
    let pulse = |t: f64| {
        pulse_of(if t < 0.02 {
            50.0 * (std::f64::consts::PI * t / 0.02).sin()
        } else {
            0.0
        })
    };
    let t_eval = grid(0.05, 101);
    let base = options(Method::Bdf, 1e-10, 1e-12);
    let reference = integrate(&model, &pulse, &[0.02], &[0.0, 0.0], &t_eval, &base).unwrap();
    for restart_at_breakpoints in [false, true] {
        for method in Method::ALL {
            let opts = SolverOptions {
                method,
                restart_at_breakpoints,
                rtol: 1e-8,
                ..base.clone()
            };
            let traj = integrate(
                &model,
                &pulse,
                &[0.02, -1.0, 0.02, 7.0],
                &[0.0, 0.0],
                &t_eval,
                &opts,
            )
            .unwrap();
            let err = traj
                .y
                .iter()
                .zip(&reference.y)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(
                err < 5e-5,
                "{method}, restart {restart_at_breakpoints}: {err:e}"
            );
        }
    }
    let single = integrate(&model, &pulse, &[], &[0.1, 0.0], &[0.0], &base).unwrap();
    assert_eq!(single.y, vec![0.1, 0.0]);
}

/// A solve that starts at rest, away from the origin and with a roundoff imbalance, must
/// still see the pulse: diffsol's first-step heuristic alone proposes a step across all of
/// it, and the implicit step samples the forcing only at its end, where the pulse is over.
#[test]
fn first_step_does_not_skip_the_pulse() {
    // undamped and soft, so that the heuristic's second evaluation, far past the pulse,
    // sees no change
    let model = Linear {
        q_eq: 0.35,
        k: 1.0,
        c: 0.0,
        b: 1.0,
        ..Linear::new()
    };
    let pulse = |t: f64| {
        pulse_of(if t < 0.02 {
            50.0 * (std::f64::consts::PI * t / 0.02).sin()
        } else {
            0.0
        })
    };
    let t_eval = grid(0.05, 101);
    let y0 = [0.35 + 1e-13, 0.0];
    let peak = |opts: &SolverOptions| {
        let traj = integrate(&model, &pulse, &[0.02], &y0, &t_eval, opts).unwrap();
        (0..t_eval.len())
            .map(|k| (traj.sample(k)[0] - 0.35).abs())
            .fold(0.0, f64::max)
    };
    let reference = peak(&SolverOptions {
        max_step: Some(1e-5),
        ..options(Method::Bdf, 1e-10, 1e-12)
    });
    assert!(reference > 1e-3, "reference peak {reference}");
    for method in Method::ALL {
        let got = peak(&options(method, 1e-6, 1e-8));
        assert!(
            (got - reference).abs() < 1e-3 * reference,
            "{method}: peak {got}, reference {reference}"
        );
    }
}
