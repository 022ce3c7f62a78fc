//! Generate the equations of every model in `model-spec/models/` into `OUT_DIR`; with the
//! `bench-chains` feature, also of the generated chains of 4, 8, 12 and 16 links, for the
//! benchmarks of how a compiled simulation grows with the chain. The chains are compiled
//! models like the others, so the default BDF gets their sizes at compile time too (codegen's
//! `sizes.rs`): the benchmarks measure what a compiled model of that length runs, at the
//! cost of six more instantiations of the BDF in a build that is slow already.

use anyhow::{Context, Result};
use std::path::PathBuf;

/// The chain lengths compiled with `bench-chains`.
const CHAIN_LINKS: [usize; 4] = [4, 8, 12, 16];

fn main() -> Result<()> {
    let manifest =
        PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").context("CARGO_MANIFEST_DIR")?);
    let models = manifest.join("../model-spec/models");
    let out = PathBuf::from(std::env::var("OUT_DIR").context("OUT_DIR")?);
    println!("cargo:rerun-if-changed={}", models.display());
    let mut chains = Vec::new();
    if std::env::var_os("CARGO_FEATURE_BENCH_CHAINS").is_some() {
        let dir = out.join("chains");
        std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
        for n in CHAIN_LINKS {
            let file = dir.join(format!("chain-{n}.yaml"));
            let yaml = whiplash_spec::examples::chain_yaml(n);
            if std::fs::read_to_string(&file).ok().as_deref() != Some(yaml.as_str()) {
                std::fs::write(&file, yaml)
                    .with_context(|| format!("writing {}", file.display()))?;
            }
            chains.push(file);
        }
    }
    let files = whiplash_codegen::compile_with(&models, &chains, &out)
        .with_context(|| format!("generating the models of {}", models.display()))?;
    lagged(&models.join("four-segment.yaml"), &out)?;
    for file in files {
        println!("cargo:rerun-if-changed={}", file.display());
    }
    Ok(())
}

/// The default model with a synthetic first-order state
/// (`whiplash_codegen::derive::testing::lag_feedback`), generated into `lagged.rs` for the
/// library's tests alone (`equations/compiled.rs`): the generated functions of first-order
/// states compiled and checked against the interpreter before any model has such states.
/// Nothing else includes it.
fn lagged(file: &std::path::Path, out: &std::path::Path) -> Result<()> {
    let model = whiplash_spec::load(file).with_context(|| format!("reading {}", file.display()))?;
    let generated = whiplash_codegen::generate_with(
        &model,
        "four-segment.yaml with whiplash_codegen::derive::testing::lag_feedback",
        &mut whiplash_codegen::derive::testing::lag_feedback,
    )
    .context("generating the lagged four-segment model")?;
    let path = out.join("lagged.rs");
    if std::fs::read_to_string(&path).ok().as_deref() != Some(generated.source.as_str()) {
        std::fs::write(&path, &generated.source)
            .with_context(|| format!("writing {}", path.display()))?;
    }
    Ok(())
}
