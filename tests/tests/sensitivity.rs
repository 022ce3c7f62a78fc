//! The exact local sensitivities against central finite differences through the whole
//! runtime: the same simulation and criteria run with each parameter moved up and down.

use whiplash::criteria::summarize;
use whiplash::equations::Prepared;
use whiplash::equations::registry::{self, DEFAULT_MODEL};
use whiplash::scenario::{Change, Quantity, apply};
use whiplash::sensitivity::local::{self, Local};
use whiplash::simulate::{ChannelFilter, simulate_filtered};
use whiplash::solve::SolverOptions;
use whiplash_spec::Model;

fn default_model() -> Model {
    whiplash::equations::compiled_model(registry::find(DEFAULT_MODEL).unwrap()).unwrap()
}

/// Tight tolerances, so that both the sensitivities and the differences are accurate well
/// beyond the comparison's tolerance.
fn tight() -> SolverOptions {
    SolverOptions {
        rtol: 1e-10,
        atol: 1e-12,
        ..SolverOptions::default()
    }
}

/// The summary of a run, as `summary.json` holds it.
fn summary(model: &Model, filters: &[ChannelFilter], options: &SolverOptions) -> serde_json::Value {
    let prepared = Prepared::new(model.clone(), true).unwrap();
    let simulation = simulate_filtered(&prepared, options, filters).unwrap();
    serde_json::to_value(summarize(model, &simulation).unwrap()).unwrap()
}

/// An output's value in a summary: a criterion or a channel's peak.
fn output_value(summary: &serde_json::Value, name: &str) -> f64 {
    let pointer = match name.rsplit_once('.') {
        Some((channel, extremum)) if summary["channels"].get(channel).is_some() => {
            format!("/channels/{channel}/{extremum}")
        }
        _ => format!("/criteria/{}", name.replace('.', "/")),
    };
    summary
        .pointer(&pointer)
        .and_then(|v| v.as_f64())
        .unwrap_or_else(|| panic!("no {pointer} in the summary"))
}

/// `model` with parameter `path` scaled by `factor`.
fn moved(model: &Model, path: &str, value: f64, factor: f64) -> Model {
    let mut model = model.clone();
    apply(
        &mut model,
        &[Change::new(
            Quantity::Parameter(path.to_string()),
            value * factor,
        )],
    )
    .unwrap();
    model
}

/// The parameters checked: springs, a damper, masses, lengths, an initial angle (a
/// sensitivity that starts non-zero), the head restraint, awareness, gravity and the pulse
/// (whose derivative enters through the pulse, not the equations).
const PARAMETERS: [&str; 10] = [
    "pivots.oc.spring.extension",
    "pivots.c7_t1.damping",
    "bodies.head.mass",
    "links.upper_cervical.length",
    "links.oc_head.angle",
    "head_restraint.backset",
    "scenario.awareness",
    "gravity",
    "pulse.half_sine.delta_v",
    "pulse.half_sine.duration",
];

fn check_against_differences(model: &Model, filters: &[ChannelFilter]) -> Local {
    let options = tight();
    let prepared = Prepared::new(model.clone(), true).unwrap();
    let requested: Vec<String> = PARAMETERS.iter().map(|p| p.to_string()).collect();
    let parameters = local::parameters(model, &requested).unwrap();
    let result = local::local(&prepared, &options, filters, parameters).unwrap();
    let outputs: Vec<String> = local::headline(model)
        .into_iter()
        .chain(["rebound_velocity", "t1_acc_max_g", "theta_oc_head.max"].map(String::from))
        .collect();
    let (mut checked, mut skipped, mut worst) = (0, 0, 0.0f64);
    for (j, parameter) in result.parameters.iter().enumerate() {
        let h = 1e-5;
        let at = |factor: f64| {
            summary(
                &moved(model, &parameter.path, parameter.value, factor),
                filters,
                &options,
            )
        };
        let (plus, minus) = (at(1.0 + h), at(1.0 - h));
        for name in &outputs {
            let output = result.output(name).unwrap();
            let d = &output.derivatives[j];
            if d.not_differentiable.is_some() {
                skipped += 1;
                continue;
            }
            let fd = (output_value(&plus, name) - output_value(&minus, name))
                / (2.0 * h * parameter.value);
            // relative to the output's own scale of change, (y/p), as the normalised value
            let scale = (output.value / parameter.value).abs();
            let error = (d.derivative - fd).abs() / (d.derivative.abs() + 0.05 * scale);
            worst = worst.max(error);
            assert!(
                error <= 1e-3,
                "d {name} / d {}: exact {} vs central difference {fd}",
                parameter.path,
                d.derivative
            );
            checked += 1;
        }
    }
    println!(
        "{checked} derivatives checked, {skipped} not differentiable, worst relative error {worst:e}"
    );
    assert!(
        skipped * 5 < checked,
        "{skipped} not differentiable, {checked} checked"
    );
    result
}

#[test]
fn sensitivities_match_central_differences() {
    let model = default_model();
    let result = check_against_differences(&model, &[]);
    // the values are those of summary.json
    let options = tight();
    for name in [
        "nic_max",
        "nkm.max",
        "moment_oc.min",
        "head_to_t1_rotation_min_deg",
    ] {
        let value = result.output(name).unwrap().value;
        assert_eq!(
            value,
            output_value(&summary(&model, &[], &options), name),
            "{name}"
        );
    }
}

#[test]
fn filtered_sensitivities_match_central_differences() {
    // the filter is linear: the derivative of the filtered channel is the filtered derivative
    let model = default_model();
    let filters: Vec<ChannelFilter> = vec!["all=180".parse().unwrap()];
    check_against_differences(&model, &filters);
}

#[test]
fn a_peak_at_a_root_is_reported_not_differentiable() {
    // the default run's most negative head angular acceleration is where the head reaches
    // the head restraint: the contact's start is a kink there
    let model = default_model();
    let prepared = Prepared::new(model.clone(), true).unwrap();
    let parameters = local::parameters(&model, &["bodies.head.mass".to_string()]).unwrap();
    let result = local::local(&prepared, &SolverOptions::default(), &[], parameters).unwrap();
    let output = result.output("head_ang_acc.min").unwrap();
    let reason = output.derivatives[0].not_differentiable.as_deref().unwrap();
    assert!(reason.contains("`head_restraint` switches"), "{reason}");
    let csv = String::from_utf8(local::sensitivity_csv(&result)).unwrap();
    let row = csv
        .lines()
        .find(|l| l.starts_with("head_ang_acc.min,"))
        .unwrap();
    assert!(row.contains(",false,rad/s^2,kg,"), "{row}");
    assert!(csv.starts_with("output,parameter,value,parameter_value,derivative,normalised,differentiable,unit,parameter_unit,reason\n"));
}

#[test]
fn parameters_that_cannot_be_differentiated_are_refused() {
    let model = default_model();
    let all = local::parameters(&model, &[]).unwrap();
    let paths: Vec<&str> = all.iter().map(|p| p.path.as_str()).collect();
    assert!(paths.contains(&"pulse.half_sine.delta_v"));
    for excluded in [
        "head_restraint.enabled",
        "scenario.duration",
        "scenario.sample_rate",
    ] {
        assert!(!paths.contains(&excluded), "{excluded}");
    }
    let error = local::parameters(&model, &["head_restraint.enabled".to_string()]).unwrap_err();
    assert_eq!(
        error.to_string(),
        "--param head_restraint.enabled: not differentiable: it is a flag (0 or 1)"
    );
    let error = local::parameters(&model, &["links.neck.mass".to_string()]).unwrap_err();
    assert_eq!(
        error.to_string(),
        "--param links.neck.mass: model `four-segment` has no such parameter (see `whiplash params four-segment`)"
    );
}
