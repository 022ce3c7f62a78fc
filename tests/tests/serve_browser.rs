//! `whiplash serve`'s page in headless Chromium: it loads the run from the server, and when
//! its Δv slider is moved (ten positions at once, through the real input events) a plot, the
//! posture and a criterion beside its threshold change to the numbers of the last position,
//! the requests coalesced (one in flight, the latest position sent next); a pinned run is
//! drawn under the next, a parameter added from the list is run and named in the command
//! line, the tornado charts come on demand; its screenshot is drawn. Without Chromium the test fails when `CI` is set and
//! otherwise passes with a `SKIPPED` line in the test run's output.
//!
//! With `WHIPLASH_SERVE_SCREENSHOT=FILE` a screenshot of the page after its own test (a run
//! pinned under the current one, a parameter set, the sensitivities drawn) is written to FILE
//! (how `docs/figures/serve.png` is made).

mod browser;

use browser::{between, chromium_for, headless, screenshot, unescape};
use serde_json::Value as Json;
use whiplash::command::simulate::{SimulateRequest, simulate};
use whiplash::command::{self, CommandError};
use whiplash::serve::{Server, ServerConfig};

fn run(body: &str) -> Result<whiplash::command::simulate::SimulateOutcome, CommandError> {
    simulate(&command::from_json::<SimulateRequest>(body)?)
}

#[test]
fn the_explorer_follows_its_slider_in_chromium() {
    let Some(chromium) = chromium_for("the_explorer_follows_its_slider_in_chromium") else {
        return;
    };
    let server = Server::bind("127.0.0.1", 0, None, ServerConfig::default()).unwrap();
    let url = server.url();
    let _running = server.start();
    let dir = std::env::temp_dir().join(format!("whiplash-serve-browser-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();

    let (dom, console) = headless(
        &chromium,
        &dir.join("profile-dom"),
        &["--dump-dom".to_string()],
        &format!("{url}#test"),
    );
    let result = between(&dom, "<pre id=\"test-result\">", "</pre>").unwrap_or_else(|| {
        panic!("the page wrote no test result; console {console:#?}; DOM:\n{dom}")
    });
    assert!(
        !console
            .iter()
            .any(|l| l.contains("Uncaught") || l.contains("Error")),
        "console: {console:#?}"
    );
    let result: Json =
        serde_json::from_str(&unescape(result)).unwrap_or_else(|e| panic!("{e}: {result}"));
    assert_eq!(result["errors"], serde_json::json!([]), "script errors");
    assert_eq!(result["error"], "", "the page showed an error");
    let (before, after) = (&result["before"], &result["after"]);

    // before: the model's own run, every threshold in a coloured row, the report's seven plots
    let default = run("{}").unwrap();
    let nic = |summary: &whiplash::criteria::Summary| {
        serde_json::to_value(summary).unwrap()["criteria"]["nic_max"].as_f64()
    };
    assert!(nic(&default.summary).is_some());
    assert_eq!(before["nic_max"].as_f64(), nic(&default.summary));
    assert_eq!(before["threshold_rows"], default.summary.thresholds.len());
    assert_eq!(before["plots"], 7);
    assert_eq!(before["command"], "whiplash simulate --model four-segment");

    // after: the last position's run (the numbers the API and the command give it)
    let last = result["last"].as_str().unwrap();
    assert_eq!(last, "30 km/h");
    assert_eq!(result["shown_request"]["delta_v"], last);
    let moved = run(&format!(r#"{{"delta_v": "{last}"}}"#)).unwrap();
    assert_eq!(after["nic_max"].as_f64(), nic(&moved.summary));
    assert_eq!(
        after["delta_v"].as_f64().map(f64::to_bits),
        moved.summary.scenario.pulse.delta_v.map(f64::to_bits)
    );
    assert_ne!(before["nic_max"], after["nic_max"]);
    // a criterion beside its threshold, a plot's curve and the posture changed on the page
    let nic_threshold = default
        .summary
        .thresholds
        .iter()
        .position(|t| t.name == "NIC")
        .unwrap();
    assert_eq!(nic_threshold, 0, "the first row is NIC's");
    assert_eq!(
        after["threshold_cell"],
        format!("{:.3}", moved.summary.thresholds[0].measured)
    );
    assert_ne!(before["threshold_cell"], after["threshold_cell"]);
    let curve = |v: &Json| v["first_plot"].as_str().unwrap().split(' ').count();
    assert!(
        curve(before) > 500 && curve(after) > 500,
        "the curve is the plot's data"
    );
    assert_ne!(
        before["first_plot"], after["first_plot"],
        "the plot did not change"
    );
    assert_ne!(
        before["spine"], after["spine"],
        "the posture did not change"
    );
    assert_eq!(
        after["command"],
        format!("whiplash simulate --model four-segment --delta-v '{last}'")
    );

    // coalesced: ten positions, one request in flight and the latest sent after it
    let positions = result["positions"].as_u64().unwrap();
    let sent = result["sent_after"].as_u64().unwrap() - result["sent_before"].as_u64().unwrap();
    assert_eq!(positions, 10);
    assert!(
        (1..=2).contains(&sent),
        "{sent} requests for {positions} positions"
    );
    assert_eq!(result["answered"], result["sent_after"]);

    // pinned: the run at 30 km/h under the one with the backset moved, both labelled
    let pinned = &result["pinned"];
    assert_eq!(pinned["pinned"]["delta_v"], last);
    assert_eq!(pinned["request"]["backset"], "4 cm");
    assert_eq!(pinned["request"]["delta_v"], last);
    assert_eq!(
        pinned["labelled"], true,
        "the plots do not show the pinned run"
    );
    let shown = |request: &Json| nic(&run(&request.to_string()).unwrap().summary);
    assert_eq!(pinned["nic_max"].as_f64(), shown(&pinned["request"]));
    assert_ne!(pinned["nic_max"], after["nic_max"]);
    // a parameter from the list, set in SI, and the command line of it
    let parameter = &result["parameter"];
    assert_eq!(
        parameter["request"]["set"],
        serde_json::json!({"bodies.head.mass": 4.5})
    );
    assert_eq!(parameter["nic_max"].as_f64(), shown(&parameter["request"]));
    assert_ne!(parameter["nic_max"], pinned["nic_max"]);
    assert!(
        parameter["command"]
            .as_str()
            .unwrap()
            .ends_with("--backset '4 cm' --set bodies.head.mass=4.5kg"),
        "{}",
        parameter["command"]
    );
    // the tornado charts of NICmax and the head pivot's moment
    assert_eq!(result["tornado"], 3);

    // a screenshot: the page drawn, with the spine in its colour
    let shot = dir.join("serve.png");
    let pixels = screenshot(
        &chromium,
        &dir.join("profile-shot"),
        &shot,
        &url,
        (1600, 1000),
    );
    let (mut spine, mut exceeded) = (0usize, 0usize);
    for (r, g, b) in pixels {
        // the animation's spine stroke, #d62728
        if r.abs_diff(214) < 12 && g.abs_diff(39) < 12 && b.abs_diff(40) < 12 {
            spine += 1;
        }
        // an exceeded threshold's verdict, #c62828
        if r.abs_diff(198) < 8 && g.abs_diff(40) < 8 && b.abs_diff(40) < 8 {
            exceeded += 1;
        }
    }
    assert!(spine > 100, "the spine is not drawn ({spine} pixels)");
    assert!(
        exceeded > 100,
        "no exceeded verdict is drawn ({exceeded} pixels)"
    );
    if let Some(copy) = std::env::var_os("WHIPLASH_SERVE_SCREENSHOT") {
        // README's picture: the page after its own test, a run pinned under the current one
        // and the sensitivities drawn (the test's result below the fold)
        let figure = dir.join("serve-test.png");
        headless(
            &chromium,
            &dir.join("profile-figure"),
            &[
                format!("--screenshot={}", figure.display()),
                "--window-size=1600,2000".to_string(),
                "--virtual-time-budget=15000".to_string(),
            ],
            &format!("{url}#test"),
        );
        std::fs::copy(&figure, copy).unwrap();
    }
    let _ = std::fs::remove_dir_all(&dir);
}
