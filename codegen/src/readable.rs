//! The equations in readable mathematical form, as `whiplash eom` prints them.

use crate::derive::Equations;
use crate::expr::{Graph, Id};

/// The equations in readable form: M, f, the channels and the roots, with every large
/// subexpression that is used more than once written out once as `s<k> = ...`.
pub fn equations_text(eq: &Equations) -> String {
    let n = eq.n;
    let mut outputs: Vec<(String, Id)> = Vec::new();
    for r in 0..n {
        for c in r..n {
            outputs.push((format!("M[{r}][{c}]"), eq.mass[r * n + c]));
        }
    }
    for (r, &f) in eq.force.iter().enumerate() {
        outputs.push((format!("f[{r}]"), f));
    }
    for state in &eq.states {
        outputs.push((format!("d/dt {}", state.name), state.rate));
        outputs.push((format!("{}(0)", state.name), state.initial));
    }
    for channel in &eq.channels {
        let aux = if channel.auxiliary { ", auxiliary" } else { "" };
        outputs.push((
            format!("{} [{}{aux}]", channel.name, channel.unit),
            channel.expr,
        ));
    }
    for (name, root) in &eq.roots {
        outputs.push((format!("root {name}"), *root));
    }
    let (shared, lines) = readable(&eq.graph, &outputs);

    let mut out = String::new();
    out.push_str(&format!(
        "model {}: {n} coordinates, the absolute link angles from the vertical, positive forward\n",
        eq.name
    ));
    for link in &eq.links {
        out.push_str(&format!(
            "  theta_{link} (rad), omega_{link} = d/dt theta_{link}, alpha_{link} = d/dt omega_{link}\n"
        ));
    }
    if !eq.states.is_empty() {
        let names: Vec<&str> = eq.states.iter().map(|s| s.name.as_str()).collect();
        out.push_str(&format!(
            "and {} first-order states: {}{}\n",
            names.len(),
            names.join(", "),
            if eq.time.is_some() {
                "; t: the time (s)"
            } else {
                ""
            }
        ));
    }
    if eq.driven.is_some() {
        out.push_str("a_x, a_y: T1's acceleration relative to the ground, forward and up (m/s^2); rot, omega, alpha: the rotation of the links below T1 from their initial angles, its rate and acceleration (rad, rad/s, rad/s^2); every other name is a parameter (see `whiplash params`)\n");
    } else {
        out.push_str("a_v: the vehicle acceleration (m/s^2); every other name is a parameter (see `whiplash params`)\n");
    }
    out.push_str("\nequations of motion: sum_c M[r][c]*alpha_c = f[r]\n");
    out.push_str("\nshared subexpressions:\n");
    for line in &shared {
        out.push_str(&format!("  {line}\n"));
    }
    let mut sections = lines.iter();
    out.push_str("\nmass matrix (symmetric, upper triangle):\n");
    for line in sections.by_ref().take(n * (n + 1) / 2) {
        out.push_str(&format!("  {line}\n"));
    }
    out.push_str("\ngeneralised forces:\n");
    for line in sections.by_ref().take(n) {
        out.push_str(&format!("  {line}\n"));
    }
    if !eq.states.is_empty() {
        out.push_str(
            "\nfirst-order states (muscle activations, reflex lags), their rates and initial values:\n",
        );
        for line in sections.by_ref().take(2 * eq.states.len()) {
            out.push_str(&format!("  {line}\n"));
        }
    }
    out.push_str("\noutput channels:\n");
    for line in sections.by_ref().take(eq.channels.len()) {
        out.push_str(&format!("  {line}\n"));
    }
    out.push_str("\nroot functions (their sign changes are kinks of the right-hand side):\n");
    for line in sections {
        out.push_str(&format!("  {line}\n"));
    }
    out
}

/// Print `outputs` over a shared DAG: nodes used more than once and not tiny get a name
/// `s<k>` and one definition line; returns the definitions and one line per output.
fn readable(graph: &Graph, outputs: &[(String, Id)]) -> (Vec<String>, Vec<String>) {
    let roots: Vec<Id> = outputs.iter().map(|o| o.1).collect();
    let live = graph.reachable(&roots);
    let slot = |id: Id| live.binary_search(&id).ok();
    let mut uses = vec![0usize; live.len()];
    for &id in &live {
        for child in graph.node(id).children() {
            if let Some(k) = slot(child) {
                uses[k] += 1;
            }
        }
    }
    for &root in &roots {
        if let Some(k) = slot(root) {
            uses[k] += 1;
        }
    }
    // Size of each node as printed, counting named children as one symbol.
    let mut size = vec![1usize; live.len()];
    let mut named = vec![false; live.len()];
    for (k, &id) in live.iter().enumerate() {
        let node = graph.node(id);
        let children: usize = node
            .children()
            .filter_map(slot)
            .map(|c| if named[c] { 1 } else { size[c] })
            .sum();
        size[k] = 1 + children;
        named[k] = children > 0 && uses[k] >= 2 && size[k] >= 6;
    }
    let mut g = graph.clone();
    let mut map: Vec<(Id, Id)> = Vec::new();
    let mut definitions = Vec::new();
    for (k, &id) in live.iter().enumerate() {
        if !named[k] {
            continue;
        }
        let children: Vec<Id> = graph.node(id).children().collect();
        let replaced: Vec<Id> = children.iter().map(|&c| g.substitute(c, &map)).collect();
        let mut replaced_iter = replaced.into_iter();
        let rebuilt = g.build(
            graph
                .node(id)
                .map_children(|_| replaced_iter.next().expect("one per child")),
        );
        let name = format!("s{}", definitions.len() + 1);
        definitions.push(format!("{name} = {}", g.display(rebuilt)));
        let var = g.var(&name);
        map.push((id, var));
    }
    let lines = outputs
        .iter()
        .map(|(label, id)| {
            let e = g.substitute(*id, &map);
            format!("{label} = {}", g.display(e))
        })
        .collect();
    (definitions, lines)
}
