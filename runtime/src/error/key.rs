//! A request's key as a message names it: the errors below the command layer carry the key
//! (`vary`, `params`, `delta_v`) and never a front end's spelling of it; the front end that
//! shows the message chooses how keys read, as flags (`--vary`, `--param`) on the command
//! line or as keywords (`vary`, `params`) in Python and the server's JSON.
//!
//! A message is text made when it is shown, so the choice is made then: [`naming`] runs the
//! showing with a namer, which every [`Key`] written meanwhile on this thread consults.
//! Outside it a key reads as itself, the keyword.

use std::cell::Cell;
use std::fmt;

/// How a front end names a key (`delta_v` → `--delta-v`).
pub type Namer = fn(&str) -> String;

thread_local! {
    static NAMER: Cell<Option<Namer>> = const { Cell::new(None) };
}

/// A request's key in a message, written as the front end showing it names keys.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Key<'a>(pub &'a str);

impl fmt::Display for Key<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match NAMER.with(Cell::get) {
            Some(name) => f.write_str(&name(self.0)),
            None => f.write_str(self.0),
        }
    }
}

/// `keys` as a list, each named as [`Key`] names it (`--delta-v, --cfc`).
pub fn list(keys: &[String]) -> String {
    keys.iter()
        .map(|k| Key(k).to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

/// `show()`, with every [`Key`] it writes on this thread named by `name`.
pub fn naming<T>(name: Namer, show: impl FnOnce() -> T) -> T {
    struct Restore(Option<Namer>);
    impl Drop for Restore {
        fn drop(&mut self) {
            NAMER.with(|n| n.set(self.0));
        }
    }
    let _restore = Restore(NAMER.with(|n| n.replace(Some(name))));
    show()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_key_reads_as_the_front_end_names_it_while_it_shows() {
        let flag = |key: &str| format!("<{}>", key.replace('_', "-"));
        assert_eq!(Key("delta_v").to_string(), "delta_v");
        assert_eq!(naming(flag, || Key("delta_v").to_string()), "<delta-v>");
        assert_eq!(
            naming(flag, || list(&["set".into(), "t1_motion".into()])),
            "<set>, <t1-motion>"
        );
        // and back to the keyword after, even past a panic
        let _ = std::panic::catch_unwind(|| naming(flag, || panic!("shown")));
        assert_eq!(Key("delta_v").to_string(), "delta_v");
    }
}
