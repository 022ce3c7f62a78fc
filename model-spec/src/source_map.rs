//! Line and column of every node of a YAML document, by field path (`links[2].mass`).
//!
//! serde reports positions only for the errors it finds itself; the semantic checks run on
//! the deserialized values, so this second, event-level pass keeps where each value was.

use std::collections::BTreeMap;
use std::collections::btree_map::Entry;

use crate::limits::MAX_NESTING;
use yaml_rust2::parser::{Event, MarkedEventReceiver, Parser};
use yaml_rust2::scanner::Marker;

/// A position in the source, 1-based.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct Location {
    /// Line, from 1.
    pub line: usize,
    /// Column, from 1.
    pub column: usize,
}

/// Field path → position of the value at that path.
#[derive(Clone, Debug, Default)]
pub struct SourceMap {
    positions: BTreeMap<String, Location>,
    keys: BTreeMap<String, Location>,
    duplicates: BTreeMap<String, Location>,
    too_deep: Option<(String, Location)>,
}

impl SourceMap {
    /// Index a YAML text's first document; a text that does not parse gives an empty map
    /// (serde reports why). The events are read one by one, and no further than a collection
    /// nested deeper than [`MAX_NESTING`]: its field and place are then [`SourceMap::too_deep`].
    pub fn new(text: &str) -> SourceMap {
        let mut builder = Builder::default();
        let mut parser = Parser::new_from_str(text);
        loop {
            match parser.next_token() {
                Ok((Event::DocumentEnd | Event::StreamEnd, _)) => break,
                Ok((event, mark)) => builder.on_event(event, mark),
                // The scanner reads a line ahead (up to 1024 characters) to tell a flow
                // collection used as a key: `[[[[…` on one line fails there, at its own limit
                // of 255 flow levels, before the events show the depth.
                Err(error) if error.info() == "recursion limit exceeded" => {
                    builder.too_deep = Some((builder.top_field(), location(error.marker())));
                }
                Err(_) => return SourceMap::default(),
            }
            if let Some(too_deep) = builder.too_deep.take() {
                return SourceMap {
                    too_deep: Some(too_deep),
                    ..SourceMap::default()
                };
            }
        }
        SourceMap {
            positions: builder.positions,
            keys: builder.keys,
            duplicates: builder.duplicates,
            too_deep: None,
        }
    }

    /// The top-level field and the place of the first collection nested deeper than
    /// [`MAX_NESTING`], when the text has one (the rest of the text is then not indexed).
    pub fn too_deep(&self) -> Option<(&str, Location)> {
        self.too_deep
            .as_ref()
            .map(|(path, location)| (path.as_str(), *location))
    }

    /// Position of the key of the second entry at `path`, when a mapping gives it twice.
    pub fn duplicate(&self, path: &str) -> Option<Location> {
        self.duplicates.get(path).copied()
    }

    /// Position of the key (not the value) at `path`, its first occurrence.
    pub fn key(&self, path: &str) -> Option<Location> {
        self.keys.get(path).copied()
    }

    /// The keys of the mapping at `path` with their own positions, in source order.
    pub fn keys(&self, path: &str) -> Vec<(String, Location)> {
        let prefix = if path.is_empty() {
            String::new()
        } else {
            format!("{path}.")
        };
        let mut keys: Vec<(String, Location)> = self
            .keys
            .range(prefix.clone()..)
            .take_while(|(p, _)| p.starts_with(&prefix))
            .map(|(p, l)| (&p[prefix.len()..], *l))
            .filter(|(rest, _)| !rest.is_empty() && !rest.contains(['.', '[']))
            .map(|(rest, l)| (rest.to_string(), l))
            .collect();
        keys.sort_by_key(|(_, l)| *l);
        keys
    }

    /// Position of the value at `path`, or of its nearest ancestor that exists.
    pub fn locate(&self, path: &str) -> Location {
        let mut path = path;
        loop {
            if let Some(location) = self.positions.get(path) {
                return *location;
            }
            match path.rfind(['.', '[']) {
                Some(at) => path = &path[..at],
                None => {
                    return self
                        .positions
                        .get("")
                        .copied()
                        .unwrap_or(Location { line: 1, column: 1 });
                }
            }
        }
    }
}

enum Frame {
    Mapping { key: Option<String> },
    Sequence { index: usize },
}

#[derive(Default)]
struct Builder {
    stack: Vec<(Frame, String)>,
    positions: BTreeMap<String, Location>,
    keys: BTreeMap<String, Location>,
    duplicates: BTreeMap<String, Location>,
    /// The top-level field and place of a collection nested deeper than [`MAX_NESTING`].
    too_deep: Option<(String, Location)>,
}

impl Builder {
    /// The path of the node that starts now, advancing the parent's key or index.
    fn next_path(&mut self) -> Option<String> {
        let Some((frame, path)) = self.stack.last_mut() else {
            return Some(String::new());
        };
        match frame {
            Frame::Mapping { key } => key.take().map(|key| join(path, &key)),
            Frame::Sequence { index } => {
                *index += 1;
                Some(format!("{path}[{}]", *index - 1))
            }
        }
    }

    /// The top-level field the node that starts now is in (`description`), or `""`.
    fn top_field(&self) -> String {
        match self.stack.as_slice() {
            [_, (_, path), ..] => path.clone(),
            [(Frame::Mapping { key: Some(key) }, _)] => key.clone(),
            _ => String::new(),
        }
    }

    /// True when the scalar that starts now is a mapping key rather than a value.
    fn expecting_key(&self) -> bool {
        matches!(self.stack.last(), Some((Frame::Mapping { key: None }, _)))
    }
}

fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

/// The place of a marker, 1-based.
fn location(mark: &Marker) -> Location {
    Location {
        line: mark.line(),
        column: mark.col() + 1,
    }
}

impl MarkedEventReceiver for Builder {
    fn on_event(&mut self, event: Event, mark: Marker) {
        let location = location(&mark);
        match event {
            Event::Scalar(value, ..) => {
                if self.expecting_key() {
                    if let Some((Frame::Mapping { key }, path)) = self.stack.last_mut() {
                        // A block mapping's own mark sits on its first `:`; its first key
                        // is where a reader sees it start.
                        self.positions.entry(path.clone()).or_insert(location);
                        let full = join(path, &value);
                        match self.keys.entry(full) {
                            Entry::Occupied(first) => {
                                self.duplicates
                                    .entry(first.key().clone())
                                    .or_insert(location);
                            }
                            Entry::Vacant(entry) => {
                                entry.insert(location);
                            }
                        }
                        *key = Some(value);
                    }
                } else if let Some(path) = self.next_path() {
                    self.positions.entry(path).or_insert(location);
                }
            }
            Event::Alias(_) => {
                if self.expecting_key() {
                    if let Some((Frame::Mapping { key }, _)) = self.stack.last_mut() {
                        *key = Some(String::from("*alias"));
                    }
                } else if let Some(path) = self.next_path() {
                    self.positions.entry(path).or_insert(location);
                }
            }
            Event::MappingStart(..) | Event::SequenceStart(..) => {
                // A collection used as a mapping key has no path of its own.
                let path = if self.expecting_key() {
                    String::from("?")
                } else {
                    self.next_path().unwrap_or_default()
                };
                if matches!(event, Event::SequenceStart(..)) {
                    self.positions.entry(path.clone()).or_insert(location);
                }
                let frame = if matches!(event, Event::MappingStart(..)) {
                    Frame::Mapping { key: None }
                } else {
                    Frame::Sequence { index: 0 }
                };
                self.stack.push((frame, path));
                if self.stack.len() > MAX_NESTING {
                    // Named by the top-level field it is in: the full path is as deep as it.
                    self.too_deep = Some((self.top_field(), location));
                }
            }
            Event::MappingEnd | Event::SequenceEnd => {
                self.stack.pop();
            }
            _ => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_point_at_values() {
        let text = "a: 1\nlinks:\n  - name: x\n    mass: 2 kg\n  - {name: y, mass: 3}\n";
        let map = SourceMap::new(text);
        let at = |path| {
            let l = map.locate(path);
            (l.line, l.column)
        };
        assert_eq!(at("a"), (1, 4));
        assert_eq!(at("links[0].mass"), (4, 11));
        assert_eq!(at("links[1].mass"), (5, 21));
        assert_eq!(at("links[1]"), (5, 6));
        // A missing field points at its parent.
        assert_eq!(at("links[0].length"), (3, 5));
    }

    #[test]
    fn duplicates_and_keys() {
        let text = "b: 1\na: {x: 1, y: 2}\nb: 3\n";
        let map = SourceMap::new(text);
        let dup = map.duplicate("b").unwrap();
        assert_eq!((dup.line, dup.column), (3, 1));
        assert!(map.duplicate("a").is_none());
        let keys: Vec<String> = map.keys("").into_iter().map(|(k, _)| k).collect();
        assert_eq!(keys, ["b", "a"]);
        let keys: Vec<String> = map.keys("a").into_iter().map(|(k, _)| k).collect();
        assert_eq!(keys, ["x", "y"]);
    }
}
