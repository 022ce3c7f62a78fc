//! Generate the equations of every model in `model-spec/models/` into `OUT_DIR`.

use anyhow::{Context, Result};
use std::path::PathBuf;

fn main() -> Result<()> {
    let manifest =
        PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").context("CARGO_MANIFEST_DIR")?);
    let models = manifest.join("../model-spec/models");
    let out = PathBuf::from(std::env::var("OUT_DIR").context("OUT_DIR")?);
    println!("cargo:rerun-if-changed={}", models.display());
    let files = whiplash_codegen::compile(&models, &out)
        .with_context(|| format!("generating the models of {}", models.display()))?;
    for file in files {
        println!("cargo:rerun-if-changed={}", file.display());
    }
    Ok(())
}
