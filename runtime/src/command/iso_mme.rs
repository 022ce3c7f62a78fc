//! The ISO-MME export of a run (`simulate --iso-mme`, `whiplash.simulate(iso_mme=True)`).

use super::error::{CommandError, Within};
use crate::measured;
use crate::simulate::Simulation;
use std::path::{Path, PathBuf};
use whiplash_spec::Model;

/// The test name of an exported run: `WHIPLASH.mme` and `Channel/WHIPLASH.chn`.
pub const TEST_NAME: &str = "WHIPLASH";

/// An ISO-MME test written.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct IsoMmeOutcome {
    /// The `.mme` test file.
    pub path: PathBuf,
    /// The channels written.
    pub channels: usize,
}

/// The curves of the run `simulation` of `model` as the ISO-MME test writes them, and its
/// title: ISO codes and units, J211 signs, each code carrying the CFC class its product
/// channel was filtered with.
fn curves(
    model: &Model,
    simulation: &Simulation,
) -> Result<(Vec<(measured::IsoChannel, measured::Curve)>, String), CommandError> {
    let channels: Vec<_> = measured::iso_channels(model)
        .into_iter()
        .map(|c| {
            let cfc = simulation
                .filters
                .get(&c.product)
                .map(|class| class.number());
            c.with_cfc(cfc)
        })
        .collect();
    let curves = measured::simulation_curves(simulation, &channels)?;
    Ok((curves, format!("whiplash {} model", model.name)))
}

/// Write the run `simulation` of `model` as the ISO-MME test [`TEST_NAME`] into `dir`: ISO
/// codes and units, J211 signs, each code carrying the CFC class its product channel was
/// filtered with.
pub fn export(
    dir: &Path,
    model: &Model,
    simulation: &Simulation,
) -> Result<IsoMmeOutcome, CommandError> {
    let (curves, title) = curves(model, simulation)?;
    let path = measured::write_iso_mme(dir, TEST_NAME, &curves, &title)
        .within(|| format!("writing the ISO-MME test to {}", dir.display()))?;
    Ok(IsoMmeOutcome {
        path,
        channels: curves.len(),
    })
}

/// The files [`export`] writes, each with its path inside `dir` and its text, made in
/// memory (`whiplash serve`'s download).
pub fn files(
    model: &Model,
    simulation: &Simulation,
) -> Result<Vec<(String, String)>, CommandError> {
    let (curves, title) = curves(model, simulation)?;
    Ok(measured::iso_mme_files(TEST_NAME, &curves, &title)?)
}
