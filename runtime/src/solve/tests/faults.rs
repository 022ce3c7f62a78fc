//! Broken equations and failing samples give errors, not panics.

use super::*;

/// A model whose force turns NaN once q exceeds 0.05, or whose mass is negative.
struct Broken {
    layout: Layout,
    negative_mass: bool,
}

impl Dynamics for Broken {
    fn layout(&self) -> &Layout {
        &self.layout
    }
    fn mass_and_force(
        &self,
        _a: &BaseInput,
        q: &[f64],
        _qd: &[f64],
        _z: &[f64],
        mass: &mut [f64],
        force: &mut [f64],
    ) {
        mass[0] = if self.negative_mass { -1.0 } else { 1.0 };
        force[0] = if q[0] > 0.05 { f64::NAN } else { 1.0 };
    }
    fn jacobian(
        &self,
        _a: &BaseInput,
        _q: &[f64],
        _qd: &[f64],
        _z: &[f64],
        _qdd: &[f64],
        jq: &mut [f64],
        jqd: &mut [f64],
    ) {
        jq[0] = 0.0;
        jqd[0] = 0.0;
    }
    fn channels(
        &self,
        _a: &BaseInput,
        _q: &[f64],
        _qd: &[f64],
        _z: &[f64],
        _qdd: &[f64],
        _out: &mut [f64],
    ) {
    }
    no_samples!();
    fn roots(&self, _base: &BaseInput, _q: &[f64], _qd: &[f64], _z: &[f64], _out: &mut [f64]) {}
    fn energy(&self, _base: &BaseInput, _q: &[f64], _qd: &[f64], _z: &[f64]) -> f64 {
        0.0
    }
    fn parameters(&self) -> Vec<f64> {
        Vec::new()
    }
    no_tangents!();
}

/// (4) NaN and an indefinite mass matrix give errors, not panics.
#[test]
fn broken_dynamics_return_errors() {
    let t_eval = grid(1.0, 11);
    for method in Method::ALL {
        let model = Broken {
            layout: layout("nan", 1, &[]),
            negative_mass: false,
        };
        let err = integrate(
            &model,
            &no_pulse,
            &[],
            &[0.0, 0.0],
            &t_eval,
            &options(method, 1e-6, 1e-8),
        )
        .unwrap_err();
        assert!(
            matches!(err, SolveError::NonFinite { .. }),
            "{method}: {err}"
        );
        let model = Broken {
            layout: layout("indefinite", 1, &[]),
            negative_mass: true,
        };
        let err = integrate(
            &model,
            &no_pulse,
            &[],
            &[0.0, 0.0],
            &t_eval,
            &options(method, 1e-6, 1e-8),
        )
        .unwrap_err();
        assert!(
            matches!(err, SolveError::MassNotPositiveDefinite { pivot: 0, .. }),
            "{method}: {err}"
        );
    }
    let model = Linear::new();
    let err = integrate(
        &model,
        &no_pulse,
        &[],
        &[0.1],
        &t_eval,
        &SolverOptions::default(),
    )
    .unwrap_err();
    assert!(matches!(err, SolveError::InvalidInput(_)), "{err}");
    let opts = SolverOptions {
        max_step: Some(0.0),
        ..Default::default()
    };
    let err = integrate(&model, &no_pulse, &[], &[0.1, 0.0], &t_eval, &opts).unwrap_err();
    assert!(matches!(err, SolveError::InvalidInput(_)), "{err}");
    let opts = SolverOptions {
        max_steps: 10,
        ..Default::default()
    };
    let err = integrate(&model, &no_pulse, &[], &[0.1, 0.0], &t_eval, &opts).unwrap_err();
    assert!(
        matches!(err, SolveError::TooManySteps { steps: 10, .. }),
        "{err}"
    );
    assert!(
        err.to_string().starts_with("too many steps (10) at t = "),
        "{err}"
    );
}

/// A one-link model for the samples alone: M = 1 − q, so not positive definite from q = 1,
/// and f = 1/(q + 2), not finite at q = −2; its channel is q̈.
struct Sampled {
    layout: Layout,
}

impl Dynamics for Sampled {
    fn layout(&self) -> &Layout {
        &self.layout
    }
    fn mass_and_force(
        &self,
        _: &BaseInput,
        q: &[f64],
        _: &[f64],
        _: &[f64],
        m: &mut [f64],
        f: &mut [f64],
    ) {
        m[0] = 1.0 - q[0];
        f[0] = 1.0 / (q[0] + 2.0);
    }
    fn jacobian(
        &self,
        _: &BaseInput,
        _: &[f64],
        _: &[f64],
        _: &[f64],
        _: &[f64],
        _: &mut [f64],
        _: &mut [f64],
    ) {
        unreachable!("nothing is integrated")
    }
    fn channels(
        &self,
        _: &BaseInput,
        _: &[f64],
        _: &[f64],
        _: &[f64],
        qdd: &[f64],
        out: &mut [f64],
    ) {
        out[0] = qdd[0];
    }
    fn sample(
        &self,
        base: &BaseInput,
        q: &[f64],
        qd: &[f64],
        _z: &[f64],
        qdd: &mut [f64],
        out: &mut [f64],
    ) -> Result<(), usize> {
        let (mut m, mut f) = ([0.0], [0.0]);
        self.mass_and_force(base, q, qd, &[], &mut m, &mut f);
        crate::equations::cholesky::factor_and_solve(&mut m, &mut f)?;
        qdd.copy_from_slice(&f);
        self.channels(base, q, qd, &[], qdd, out);
        Ok(())
    }
    fn roots(&self, _: &BaseInput, _: &[f64], _: &[f64], _: &[f64], _: &mut [f64]) {}
    fn energy(&self, _: &BaseInput, _: &[f64], _: &[f64], _: &[f64]) -> f64 {
        0.0
    }
    fn parameters(&self) -> Vec<f64> {
        Vec::new()
    }
    no_tangents!();
}

#[test]
fn sample_rows_report_the_first_failing_sample() {
    let d = Sampled {
        layout: Layout {
            channels: vec![crate::equations::dynamics::ChannelInfo {
                name: "qdd".into(),
                unit: "rad/s^2".into(),
                kind: crate::equations::dynamics::ChannelKind::AngularAcceleration,
                auxiliary: false,
            }],
            ..layout("sampled", 1, &[])
        },
    };
    let rows_of = |q: &[f64]| {
        let times: Vec<f64> = (0..q.len()).map(|k| k as f64 * 0.25).collect();
        let states: Vec<f64> = q.iter().flat_map(|&q| [q, 0.0]).collect();
        let mut rows = vec![0.0; q.len()];
        sample_rows(&d, &times, &|_| BaseInput::default(), &states, &mut rows).map(|()| rows)
    };
    // every sample fine: q̈ = 1/((q + 2)(1 − q)), in groups of four and the remainder
    let q = [0.0, 0.5, -1.0, 0.25, 0.75, -0.5];
    let rows = rows_of(&q).unwrap();
    for (row, q) in rows.iter().zip(q) {
        let exact = 1.0 / (q + 2.0) / (1.0 - q);
        assert!(
            (row - exact).abs() <= 1e-15 * exact.abs(),
            "{row} vs {exact}"
        );
    }
    // in one group of lanes, sample 2 fails before sample 3 (as the time says), pivot 0
    let err = rows_of(&[0.0, 0.5, 1.5, 3.0, 0.0]).unwrap_err();
    assert!(
        matches!(err, SolveError::MassNotPositiveDefinite { t, pivot: 0 } if t == 0.5),
        "{err:?}"
    );
    // a q̈ not finite, in the second group
    let err = rows_of(&[0.0, 0.0, 0.0, 0.0, 0.0, 0.5, -2.0, 1.5]).unwrap_err();
    assert!(
        matches!(err, SolveError::NonFinite { t, what: "acceleration" } if t == 1.5),
        "{err:?}"
    );
    // in the remainder
    let err = rows_of(&[0.0, 0.0, 0.0, 0.0, 1.0]).unwrap_err();
    assert!(
        matches!(err, SolveError::MassNotPositiveDefinite { t, pivot: 0 } if t == 1.0),
        "{err:?}"
    );
}
