//! Enums a user names by text (`--solver bdf`, `"solver": "bdf"`), each with one table of its
//! names: the library parses and prints them from it, and the command line offers them (with
//! their help) from the same table, so no list of names is kept twice.

use std::fmt;

/// One variant of a [`Choice`]: its name as a user writes it, and what it means.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Named<T: 'static> {
    /// The name (`bdf`, `arc-length`).
    pub name: &'static str,
    /// The variant.
    pub value: T,
    /// What it means, one sentence for the command line's help.
    pub help: &'static str,
}

/// An enum named by text: every variant in [`Choice::CHOICES`], once.
pub trait Choice: Copy + PartialEq + Sized + 'static {
    /// What a value is, for messages (`solver method`).
    const WHAT: &'static str;
    /// Every variant, in order, with its name.
    const CHOICES: &'static [Named<Self>];

    /// The variant called `name`, or the error listing every name.
    fn parse(name: &str) -> Result<Self, Unknown> {
        Self::CHOICES
            .iter()
            .find(|c| c.name == name)
            .map(|c| c.value)
            .ok_or_else(|| Unknown {
                what: Self::WHAT,
                name: name.to_string(),
                expected: names::<Self>(),
            })
    }

    /// The name of this variant.
    fn name(self) -> &'static str {
        Self::CHOICES
            .iter()
            .find(|c| c.value == self)
            .map_or("?", |c| c.name)
    }
}

/// Every name of `T`, as a message lists them (`bdf, diffsol-bdf or tr-bdf2`).
fn names<T: Choice>() -> String {
    let names: Vec<&str> = T::CHOICES.iter().map(|c| c.name).collect();
    match names.split_last() {
        Some((last, [])) => last.to_string(),
        Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
        None => String::new(),
    }
}

/// Every name of `T` with its help, as a front end offers them.
pub fn offered<T: Choice>() -> Vec<(&'static str, &'static str)> {
    T::CHOICES.iter().map(|c| (c.name, c.help)).collect()
}

/// A name that is none of a [`Choice`]'s.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown {what} `{name}` (expected {expected})")]
pub struct Unknown {
    /// What was named (`solver method`).
    pub what: &'static str,
    /// The name given.
    pub name: String,
    /// Every name it could have been.
    pub expected: String,
}

/// Writes a [`Choice`]'s name, padded as `{:<10}` asks.
pub struct Shown<T>(pub T);

impl<T: Choice> fmt::Display for Shown<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.pad(self.0.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Clone, Copy, Debug, PartialEq)]
    enum Fruit {
        Apple,
        Pear,
        Plum,
    }

    impl Choice for Fruit {
        const WHAT: &'static str = "fruit";
        const CHOICES: &'static [Named<Fruit>] = &[
            Named {
                name: "apple",
                value: Fruit::Apple,
                help: "red",
            },
            Named {
                name: "pear",
                value: Fruit::Pear,
                help: "green",
            },
            Named {
                name: "plum",
                value: Fruit::Plum,
                help: "blue",
            },
        ];
    }

    #[test]
    fn a_name_parses_and_prints_from_the_one_table() {
        assert_eq!(Fruit::parse("pear"), Ok(Fruit::Pear));
        assert_eq!(Fruit::Plum.name(), "plum");
        assert_eq!(format!("[{:<6}]", Shown(Fruit::Apple)), "[apple ]");
        assert_eq!(
            Fruit::parse("fig").unwrap_err().to_string(),
            "unknown fruit `fig` (expected apple, pear or plum)"
        );
        assert_eq!(offered::<Fruit>()[1], ("pear", "green"));
    }
}
