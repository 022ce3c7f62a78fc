//! The explorer page (`GET /`): one self-contained document, the report's style and posture
//! script included with the explorer's own, the model's parameters embedded; nothing is
//! fetched but the server's own API.

use super::api::DOWNLOADS;
use crate::present::report;
use serde::Serialize;
use whiplash_spec::Model;

/// The explorer's layout, after the report's style.
const STYLE: &str = include_str!("explorer.css");

/// The explorer's controls: the request built from them, sent to `/api/view` at most one at a
/// time (the latest position waits while one is answered), the answer put into the page.
/// Its controls are the scenario's keys the page embeds ([`controls`]).
/// With `#test` in the URL it moves the Δv slider through the real input events and writes
/// what it saw into `<pre id="test-result">`.
const SCRIPT: &str = include_str!("explorer.js");

/// A parameter of `whiplash params` as the page lists it.
#[derive(Serialize)]
struct Listed {
    path: String,
    value: f64,
    unit: String,
    flag: bool,
}

/// A scenario key as the page offers it: the library's list (`Scenario::KEYS`), so a key
/// added there is a control here; its kind says which (`quantity`: a slider, `choice`: a
/// menu of its names, `switch`: a check box).
#[derive(Serialize)]
struct Control {
    key: &'static str,
    kind: &'static str,
    /// The SI unit of a quantity.
    #[serde(skip_serializing_if = "Option::is_none")]
    unit: Option<String>,
    /// The names of a choice.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    choices: Vec<&'static str>,
}

/// The scenario's keys the page offers controls for (its quantities, choices and
/// switches; the model, its files and `set` are the page's own).
fn controls() -> Vec<Control> {
    use crate::command::scenario::{Kind, Scenario};
    Scenario::KEYS
        .iter()
        .filter_map(|key| {
            let (kind, unit, choices) = match key.kind {
                Kind::Quantity(dimension) => ("quantity", Some(dimension.si_unit()), Vec::new()),
                Kind::Choice(names) => ("choice", None, names().into_iter().map(|n| n.0).collect()),
                Kind::Switch => ("switch", None, Vec::new()),
                Kind::Text(_) | Kind::Assignments => return None,
            };
            Some(Control {
                key: key.name,
                kind,
                unit,
                choices,
            })
        })
        .collect()
}

/// What the page's script starts from.
#[derive(Serialize)]
struct Start<'a> {
    model: &'a str,
    parameters: Vec<Listed>,
    scenario: Vec<Control>,
}

/// The page for `model`, named `source` (its compiled name or file).
pub fn page(model: &Model, source: &str) -> String {
    let parameters = model
        .parameters()
        .into_iter()
        .map(|p| Listed {
            unit: p.dimension.to_string(),
            path: p.path,
            value: p.value,
            flag: p.flag,
        })
        .collect();
    let start = Start {
        model: source,
        parameters,
        scenario: controls(),
    };
    // JSON inside <script>: a "</" would end the element
    let data = serde_json::to_string(&start)
        .unwrap_or_else(|_| "{}".into())
        .replace("</", "<\\/");
    let title = format!("whiplash explorer: {}", model.name);
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
<title>{title}</title>\n<script>\n{capture}</script>\n<style>\n{report_style}{STYLE}</style>\n</head>\n<body>\n\
<h1>{title}</h1>\n\
<div class=\"explorer\">\n<section class=\"panel\">\n<h2>Scenario</h2>\n\
<div id=\"sliders\"></div>\n\
<label class=\"check\"><input type=\"checkbox\" id=\"head-restraint\" checked> head restraint</label>\n\
<h2>Parameters</h2>\n\
<div class=\"add\"><input id=\"param-search\" list=\"param-list\" placeholder=\"search whiplash params…\" autocomplete=\"off\">\
<button id=\"param-add\" type=\"button\">add</button></div>\n\
<datalist id=\"param-list\"></datalist>\n<div id=\"params\"></div>\n\
<h2>Run</h2>\n<div class=\"buttons\">\n\
<button id=\"pin\" type=\"button\">pin</button>\n\
<button id=\"copy\" type=\"button\">copy command</button>\n\
<button id=\"sensitivity\" type=\"button\">sensitivities</button>\n</div>\n\
<div class=\"buttons\">download {downloads}</div>\n\
<pre id=\"command\"></pre>\n<p id=\"status\" class=\"note\"></p>\n<p id=\"error\" class=\"error\"></p>\n\
</section>\n<section class=\"animation\">\n<h2>Spine and head</h2>\n\
<svg id=\"posture\" viewBox=\"0 0 480 480\" role=\"img\" aria-label=\"spine and head posture\"></svg>\n\
<div class=\"controls\">\n<button id=\"play\" type=\"button\">Play</button>\n\
<input id=\"time-slider\" type=\"range\" min=\"0\" max=\"0\" step=\"1\" value=\"0\" aria-label=\"time\">\n\
<span>t = <output id=\"current-time\">0.0</output> ms</span>\n\
<label>speed <select id=\"speed\"><option value=\"0.02\">1/50</option>\
<option value=\"0.1\" selected>1/10</option><option value=\"0.25\">1/4</option>\
<option value=\"1\">real time</option></select></label>\n</div>\n\
</section>\n<section class=\"criteria\">\n<h2>Criteria against thresholds</h2>\n<div id=\"thresholds\"></div>\n\
</section>\n</div>\n\
<h2>Channels</h2>\n<div class=\"plots\" id=\"plots\"></div>\n<p id=\"missing\" class=\"note\"></p>\n\
<div id=\"tornado-section\" hidden>\n<h2>Sensitivity</h2>\n<p class=\"note\">Normalised sensitivities (p/y)·dy/dp \
of the largest parameters at the current point, exact (forward sensitivities of the equations); \
grey where the peak is not differentiable.</p>\n<div class=\"plots\" id=\"tornado\"></div>\n</div>\n\
<details>\n<summary>Criteria and kinematics</summary>\n<div id=\"criteria\"></div>\n</details>\n\
<details>\n<summary>Scenario as run</summary>\n<div id=\"scenario\"></div>\n</details>\n\
<script type=\"application/json\" id=\"explorer-data\">{data}</script>\n\
<script>\n{posture}</script>\n<script>\n{SCRIPT}</script>\n</body>\n</html>\n",
        downloads = download_buttons(),
        capture = report::ERROR_CAPTURE,
        report_style = report::STYLE,
        posture = report::SCRIPT,
    )
}

/// A button for each file the API downloads ([`DOWNLOADS`]), named by the file.
fn download_buttons() -> String {
    DOWNLOADS
        .iter()
        .map(|name| {
            format!(
                "<button class=\"download\" data-file=\"{name}\" type=\"button\">{name}</button>"
            )
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The page offers every download the API makes, each once, and no other.
    #[test]
    fn the_page_offers_each_download() {
        let compiled = crate::equations::registry::find("four-segment").unwrap();
        let model = crate::equations::compiled_model(compiled).unwrap();
        let page = page(&model, "four-segment");
        let offered: Vec<&str> = page
            .split("class=\"download\" data-file=\"")
            .skip(1)
            .map(|rest| &rest[..rest.find('"').unwrap()])
            .collect();
        assert_eq!(offered, DOWNLOADS);
    }

    #[test]
    fn every_scenario_quantity_has_its_slider_and_every_choice_its_menu() {
        let controls = controls();
        let kinds: Vec<(&str, &str)> = controls.iter().map(|c| (c.key, c.kind)).collect();
        assert!(kinds.contains(&("muscles", "choice")), "{kinds:?}");
        assert!(kinds.contains(&("head_restraint", "switch")), "{kinds:?}");
        // the script's presentation of each quantity (its range and unit shown)
        for control in controls.iter().filter(|c| c.kind == "quantity") {
            assert!(
                SCRIPT.contains(&format!("{}: {{", control.key)),
                "explorer.js shows no slider for `{}`",
                control.key
            );
        }
        let model = crate::equations::compiled_model(
            crate::equations::registry::find("four-segment").unwrap(),
        )
        .unwrap();
        let html = page(&model, "four-segment");
        assert!(html.contains(r#""key":"muscles","kind":"choice","choices":["active","passive"]"#));
    }
}
