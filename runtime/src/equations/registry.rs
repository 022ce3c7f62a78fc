//! The models compiled in at build time, by name.

use crate::equations::dynamics::{ChannelInfo, Dynamics};

/// Equations at parameter values in the order of [`CompiledModel::parameters`].
pub type Build = fn(&[f64]) -> Box<dyn Dynamics>;

/// A model whose equations were generated at build time.
pub struct CompiledModel {
    /// Name: the YAML file's stem (`four-segment`).
    pub name: &'static str,
    /// The YAML it was generated from, embedded so no file is read at run time.
    pub yaml: &'static str,
    /// The generated Rust source.
    pub source: &'static str,
    /// The equations in readable form.
    pub equations: &'static str,
    /// The structural fingerprint of the model (`whiplash_codegen::fingerprint`): a model with
    /// its name runs these equations when it has the same.
    pub fingerprint: u64,
    /// Parameter paths of the generated parameter vector.
    pub parameters: &'static [&'static str],
    /// Its channels, in column order (as its `Dynamics::layout` has them).
    pub channels: fn() -> Vec<ChannelInfo>,
    /// The model at parameter values in the order of `parameters`.
    pub build: Build,
    /// The model's equations driven at T1 (its module `t1`) at parameter values in the order
    /// of `parameters`, when its anatomy has the lower-neck pivot.
    pub driven: Option<Build>,
}

impl std::fmt::Debug for CompiledModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CompiledModel")
            .field("name", &self.name)
            .finish_non_exhaustive()
    }
}

mod generated {
    include!(concat!(env!("OUT_DIR"), "/models.rs"));
}

pub use generated::*;

/// The compiled model named `name`.
pub fn find(name: &str) -> Option<&'static CompiledModel> {
    MODELS.iter().find(|m| m.name == name)
}

/// The default model.
pub const DEFAULT_MODEL: &str = "four-segment";

/// The channel called `name` in the first compiled model that has one, for a file that names a
/// product channel without its unit.
pub fn channel(name: &str) -> Option<ChannelInfo> {
    MODELS
        .iter()
        .find_map(|m| (m.channels)().into_iter().find(|c| c.name == name))
}
