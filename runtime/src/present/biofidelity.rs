//! A model rated against a dataset as `whiplash biofidelity --out` writes it:
//! `biofidelity.json` and one overlay per response channel, `biofidelity_<channel>.svg`
//! (every volunteer thin, the average and its corridor, the model's curve of every test thin,
//! the model's average bold), all or none through `base::Staged`.

use super::corridor::{Drawn, overlay_svg};
use super::figures::FigureError;
use crate::base::Staged;
use crate::biofidelity::{Biofidelity, ChannelRating};
use std::path::{Path, PathBuf};

/// The overlay of one channel (SVG).
pub fn channel_svg(dataset: &str, rated: &ChannelRating) -> Result<String, FigureError> {
    let volunteers: Vec<Drawn<'_>> = rated
        .references
        .iter()
        .map(|c| ("", &c.t[..], &c.values[..]))
        .collect();
    let label = format!("model, each of {} tests", rated.model_curves.len());
    let models: Vec<Drawn<'_>> = rated
        .model_curves
        .iter()
        .map(|c| (label.as_str(), &c.t[..], &c.values[..]))
        .collect();
    let title = format!(
        "{}: {dataset}, rating {:.2} ± {:.2} ({})",
        rated.channel, rated.rating_mean, rated.rating_sd, rated.grade
    );
    let (t, v) = &rated.model_average;
    overlay_svg(
        &title,
        &rated.channel,
        &rated.unit,
        &volunteers,
        &rated.corridor,
        &models,
        Some(("model, average", &t[..], &v[..])),
    )
}

/// Every channel's overlay: its file name (`biofidelity_<channel>.svg`) and its SVG.
pub fn overlays(rated: &Biofidelity) -> Result<Vec<(String, String)>, FigureError> {
    rated
        .channels
        .iter()
        .map(|c| {
            Ok((
                format!("biofidelity_{}.svg", c.channel),
                channel_svg(&rated.dataset, c)?,
            ))
        })
        .collect()
}

/// `biofidelity.json` of `rated`: pretty JSON with a final newline.
pub fn biofidelity_json(rated: &Biofidelity) -> String {
    // plain numbers, strings and options: nothing can fail to serialize
    serde_json::to_string_pretty(rated).unwrap_or_default() + "\n"
}

/// Write `DIR/biofidelity.json` and the overlays, all or none; returns the files written.
pub fn write_biofidelity(dir: &Path, rated: &Biofidelity) -> std::io::Result<Vec<PathBuf>> {
    let drawn = overlays(rated).map_err(std::io::Error::other)?;
    crate::base::create_folder(dir)?;
    let mut staged = Staged::new();
    staged.write(
        &dir.join("biofidelity.json"),
        biofidelity_json(rated).as_bytes(),
    )?;
    for (name, svg) in &drawn {
        staged.write(&dir.join(name), svg.as_bytes())?;
    }
    staged.commit()
}

/// The table the command line prints: per channel of a curve dataset the mean rating over
/// the tests, its SD, the grade, the mean rating against the average, the mean fraction
/// inside the corridor and the peaks; per group and output of a peak dataset the model's
/// value, the mean and SD, and the z-score or the ratio; then the sources and the licence.
pub fn table(rated: &Biofidelity) -> String {
    use crate::criteria::catalogue::significant;
    let mut text = format!("model `{}` against {}", rated.model, rated.dataset);
    if let Some(method) = &rated.corridor_method {
        text.push_str(&format!(" ({method} corridors, ±1 SD)"));
    }
    text.push('\n');
    if !rated.channels.is_empty() {
        let tests = rated.channels[0].tests.len();
        text.push_str(&format!(
            "{:<20} {:>7} {:>6} {:<9} {:>8} {:>7}  {:>10}  {:<22} {}\n",
            "channel",
            "rating",
            "sd",
            "grade",
            "vs avg",
            "inside",
            "model peak",
            format!("volunteers ({tests})"),
            "unit"
        ));
        for c in &rated.channels {
            text.push_str(&format!(
                "{:<20} {:>7.3} {:>6.3} {:<9} {:>8.3} {:>7.3}  {:>10}  {:<22} {}\n",
                c.channel,
                c.rating_mean,
                c.rating_sd,
                c.grade,
                c.average_rating_mean,
                c.inside_mean,
                significant(c.model_peak_mean),
                format!(
                    "{} ± {}",
                    significant(c.volunteer_peak_mean),
                    significant(c.volunteer_peak_sd)
                ),
                c.unit
            ));
        }
    }
    if !rated.groups.is_empty() {
        text.push_str(&format!(
            "{:<10} {:>3}  {:<10} {:>10} {:>10} {:>8}  {:<14} {}\n",
            "group", "n", "output", "model", "mean", "sd", "score", "unit"
        ));
        for g in &rated.groups {
            let score = match g.measure.as_str() {
                "z" => format!("z = {:.2}", g.score),
                _ => format!("ratio = {:.2}", g.score),
            };
            text.push_str(&format!(
                "{:<10} {:>3}  {:<10} {:>10} {:>10} {:>8}  {:<14} {}\n",
                g.group,
                g.n,
                g.output,
                significant(g.model),
                significant(g.mean),
                g.sd.map_or("-".to_string(), significant),
                score,
                g.unit
            ));
        }
        if rated.groups.iter().any(|g| g.sd.is_none()) {
            text.push_str(
                "ratio: the model's value over the group's mean, where the source states no sd\n",
            );
        }
    }
    text.push_str("sources (cite when the data are used):\n");
    for source in &rated.sources {
        text.push_str(&format!("  - {source}\n"));
    }
    text.push_str(&format!("licence: {}\n", rated.licence));
    text
}
