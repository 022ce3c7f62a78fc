//! The keys of a request, each both a Python keyword (and JSON key) and a command-line flag,
//! named in messages one way or the other from this one table: the layers below write a key
//! as `error::Key`, and [`Names::show`] says how the front end showing the message names it.

/// The keys whose flag is not `--` and the key with `-` for `_`.
const FLAGS: [(&str, &str); 5] = [
    ("params", "--param"),
    ("channels", "--channel"),
    ("from_dir", "--from"),
    ("method", "--global"),
    ("head_restraint", "--no-head-restraint"),
];

/// The command-line flag of the request key `key`: `--delta-v` of `delta_v`, `--param` of
/// `params`; `--global` of `method`, the one method a flag chooses.
pub fn flag(key: &str) -> String {
    FLAGS.iter().find(|(k, _)| *k == key).map_or_else(
        || format!("--{}", key.replace('_', "-")),
        |(_, f)| f.to_string(),
    )
}

/// How a message names the keys of a request: as the command line's flags or as the
/// Python package's keywords (the keys of the request's JSON).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Names {
    /// `--delta-v`, `--global`.
    Flags,
    /// `delta_v`, `method="global"`.
    Keywords,
}

impl Names {
    /// `key` as these names write it.
    pub fn of(self, key: &str) -> String {
        match (self, key) {
            (Names::Flags, key) => flag(key),
            (Names::Keywords, "method") => "method=\"global\"".to_string(),
            (Names::Keywords, key) => key.to_string(),
        }
    }

    /// `show()`, every key it writes in a message (an `error::Key`) named as these names
    /// write it: the command line runs its commands and prints their messages so.
    pub fn show<T>(self, show: impl FnOnce() -> T) -> T {
        fn flags(key: &str) -> String {
            Names::Flags.of(key)
        }
        fn keywords(key: &str) -> String {
            Names::Keywords.of(key)
        }
        let name = match self {
            Names::Flags => flags,
            Names::Keywords => keywords,
        };
        crate::error::key::naming(name, show)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_key_is_its_flag_or_its_keyword() {
        assert_eq!(flag("delta_v"), "--delta-v");
        assert_eq!(flag("t1_motion"), "--t1-motion");
        assert_eq!(flag("max_iterations"), "--max-iterations");
        assert_eq!(flag("params"), "--param");
        assert_eq!(flag("from_dir"), "--from");
        assert_eq!(Names::Flags.of("method"), "--global");
        assert_eq!(Names::Keywords.of("method"), "method=\"global\"");
        assert_eq!(Names::Keywords.of("from_dir"), "from_dir");
        let key = crate::error::Key("params");
        assert_eq!(Names::Flags.show(|| key.to_string()), "--param");
        assert_eq!(Names::Keywords.show(|| key.to_string()), "params");
    }

    /// The string literals of Rust source (`"…"`, raw `r#"…"#`), outside its comments and
    /// character literals.
    fn literals(source: &str) -> Vec<String> {
        let chars: Vec<char> = source.chars().collect();
        let mut found = Vec::new();
        let mut i = 0;
        while i < chars.len() {
            let rest = &chars[i..];
            match rest {
                ['/', '/', ..] => {
                    while i < chars.len() && chars[i] != '\n' {
                        i += 1;
                    }
                }
                ['/', '*', ..] => {
                    while i + 1 < chars.len() && !(chars[i] == '*' && chars[i + 1] == '/') {
                        i += 1;
                    }
                    i += 2;
                }
                // a character literal ('"', '\'', b'"'), not a lifetime
                ['\'', '\\', _, ..] => {
                    i += 2;
                    while i < chars.len() && chars[i] != '\'' {
                        i += 1;
                    }
                    i += 1;
                }
                ['\'', _, '\'', ..] => i += 3,
                ['r', '#' | '"', ..] if i == 0 || !chars[i - 1].is_alphanumeric() => {
                    let hashes = rest[1..].iter().take_while(|&&c| c == '#').count();
                    if rest.get(1 + hashes) != Some(&'"') {
                        i += 1;
                        continue;
                    }
                    let start = i + 2 + hashes;
                    let mut end = start;
                    while end < chars.len()
                        && !(chars[end] == '"'
                            && chars[end + 1..]
                                .iter()
                                .take(hashes)
                                .filter(|&&c| c == '#')
                                .count()
                                == hashes)
                    {
                        end += 1;
                    }
                    found.push(chars[start..end.min(chars.len())].iter().collect());
                    i = end + 1 + hashes;
                }
                ['"', ..] => {
                    let mut literal = String::new();
                    i += 1;
                    while i < chars.len() && chars[i] != '"' {
                        if chars[i] == '\\' {
                            i += 1;
                        }
                        if let Some(&c) = chars.get(i) {
                            literal.push(c);
                        }
                        i += 1;
                    }
                    found.push(literal);
                    i += 1;
                }
                _ => i += 1,
            }
        }
        found
    }

    #[test]
    fn no_layer_below_the_commands_spells_a_flag() {
        // a lower layer names a key (`error::Key`); only the front ends spell flags
        let src = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
        let above = ["main.rs", "cli", "command", "serve"];
        let mut files = vec![src.clone()];
        let mut spelled = Vec::new();
        let mut read = 0;
        while let Some(path) = files.pop() {
            if path.is_dir() {
                for entry in std::fs::read_dir(&path).unwrap() {
                    let entry = entry.unwrap().path();
                    let top = entry.strip_prefix(&src).unwrap().components().next();
                    let top = top.unwrap().as_os_str().to_str().unwrap();
                    if !above.contains(&top) {
                        files.push(entry);
                    }
                }
                continue;
            }
            if path.extension().is_none_or(|e| e != "rs") {
                continue;
            }
            let text = std::fs::read_to_string(&path).unwrap();
            read += 1;
            for literal in literals(&text) {
                let bytes = literal.as_bytes();
                let flag = bytes
                    .windows(3)
                    .any(|w| w[0] == b'-' && w[1] == b'-' && w[2].is_ascii_lowercase());
                // a command line to type (`whiplash sensitivity --out DIR`) names a command,
                // not a request's key
                if flag && !literal.contains("whiplash ") {
                    spelled.push(format!("{}: \"{literal}\"", path.display()));
                }
            }
        }
        assert!(read > 50, "read {read} files");
        assert!(
            spelled.is_empty(),
            "flags below the commands:\n{}",
            spelled.join("\n")
        );
        // and the search finds one where there is one
        let sample =
            "let x = \"a --vary b\"; // \"--no\"\nlet q = '\"'; /* \"--no\" */ r#\"--c \"d\"#;";
        assert_eq!(literals(sample), ["a --vary b", "--c \"d"]);
    }
}
