//! Generated model files, for scaling studies of the generator and the solver.

/// YAML of a serial chain of `n` equal links (1 kg and 20 cm in all, uniform rods, initial
/// angles 10°, 11°, …) with cervical springs (20/50 N·m/rad, 0.8 N·m·s/rad) at every pivot,
/// the 5.5 kg head on the top link, the default head restraint and a 20 km/h half-sine.
///
/// # Panics
///
/// If `n` is 0: a chain needs a link.
pub fn chain_yaml(n: usize) -> String {
    assert!(n > 0, "a chain needs at least one link");
    let mut yaml = String::from("links:\n");
    for i in 0..n {
        yaml.push_str(&format!(
            "  - {{ name: l{i}, mass: {m} kg, length: {l} cm, inertia: uniform rod, angle: {a} deg }}\n",
            m = 1.0 / n as f64,
            l = 20.0 / n as f64,
            a = 10 + i
        ));
    }
    yaml.push_str("pivots:\n");
    for i in 0..n {
        let below = if i == 0 {
            "seat".to_string()
        } else {
            format!("l{}", i - 1)
        };
        yaml.push_str(&format!(
            "  - {{ name: p{i}, below: {below}, above: l{i}, spring: {{ flexion: 20, extension: 50 }}, damping: 0.8 }}\n"
        ));
    }
    let top = n - 1;
    yaml.push_str(&format!(
        "bodies:\n  - {{ name: head, link: l{top}, mass: 5.5 kg, inertia: 0.035 kg*m^2 }}\n\
         head_restraint: {{ body: head, head_radius: 10 cm, backset: 8 cm, stiffness: 20000 N/m, damping: 5000 N*s/m^2 }}\n\
         pulse: {{ half_sine: {{ delta_v: 20 km/h, duration: 100 ms }} }}\n"
    ));
    yaml
}

#[cfg(test)]
mod tests {
    #[test]
    fn chains_are_valid_models() {
        for n in [1, 2, 7] {
            let model = crate::parse(&super::chain_yaml(n), "chain.yaml").unwrap();
            assert_eq!(model.links.len(), n);
            assert_eq!(model.bodies[0].link, n - 1);
        }
    }
}
