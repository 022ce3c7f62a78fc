//! Merging the shards of one sweep into one table, in run order.

use super::{CSV_FILE, Format, JSON_FILE, Shard, SweepError, SweepFile, io_error, sweep_json};
use crate::base::Staged;
use std::path::{Path, PathBuf};

/// What a merge wrote.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MergeReport {
    /// Runs in the merged table (the whole grid).
    pub runs: usize,
    /// Runs that succeeded.
    pub ok: usize,
    /// Runs that failed.
    pub errors: usize,
    /// The merged table.
    pub table: PathBuf,
    /// The merged grid definition.
    pub json: PathBuf,
}

/// `dir/sweep.json`, read and parsed.
pub fn read_sweep_file(dir: &Path) -> Result<SweepFile, SweepError> {
    let path = dir.join(JSON_FILE);
    let text = std::fs::read_to_string(&path).map_err(|source| {
        if source.kind() == std::io::ErrorKind::NotFound {
            SweepError::Merge(format!(
                "{} has no {JSON_FILE}: is it a sweep directory?",
                dir.display()
            ))
        } else {
            SweepError::Io {
                path: path.clone(),
                source,
            }
        }
    })?;
    serde_json::from_str(&text)
        .map_err(|e| SweepError::Merge(format!("{}: not a sweep definition: {e}", path.display())))
}

/// Index ranges, shortened for a message: `0-3, 7, 9-12` and a count of the rest.
fn ranges(indices: &[usize]) -> String {
    let mut parts: Vec<String> = Vec::new();
    let mut i = 0;
    while i < indices.len() {
        let mut j = i;
        while j + 1 < indices.len() && indices[j + 1] == indices[j] + 1 {
            j += 1;
        }
        parts.push(if i == j {
            indices[i].to_string()
        } else {
            format!("{}-{}", indices[i], indices[j])
        });
        i = j + 1;
    }
    const SHOWN: usize = 10;
    if parts.len() > SHOWN {
        let more = parts.len() - SHOWN;
        parts.truncate(SHOWN);
        parts.push(format!("and {more} more ranges"));
    }
    parts.join(", ")
}

/// One shard's table, read a row at a time.
struct ShardRows {
    path: PathBuf,
    records: csv::StringRecordsIntoIter<std::fs::File>,
    /// The next row not yet merged, with its run index.
    head: Option<(usize, csv::StringRecord)>,
    last: Option<usize>,
}

impl ShardRows {
    /// Open `dir`'s table and check that its header is `header`.
    fn open(dir: &Path, header: &[String], runs: usize) -> Result<ShardRows, SweepError> {
        let path = dir.join(CSV_FILE);
        let file = std::fs::File::open(&path).map_err(io_error(&path))?;
        let mut reader = csv::Reader::from_reader(file);
        let found = reader.headers().map_err(|e| csv_error(&path, e))?;
        if !found.iter().eq(header.iter().map(String::as_str)) {
            return Err(SweepError::Merge(format!(
                "{}: the header does not match {JSON_FILE}",
                path.display()
            )));
        }
        let mut rows = ShardRows {
            path,
            records: reader.into_records(),
            head: None,
            last: None,
        };
        rows.advance(runs)?;
        Ok(rows)
    }

    fn advance(&mut self, runs: usize) -> Result<(), SweepError> {
        let Some(record) = self.records.next() else {
            self.head = None;
            return Ok(());
        };
        let record = record.map_err(|e| csv_error(&self.path, e))?;
        let line = record.position().map_or(0, |p| p.line());
        let index = record
            .get(0)
            .and_then(|f| f.parse::<usize>().ok())
            .filter(|&i| i < runs)
            .ok_or_else(|| {
                SweepError::Merge(format!(
                    "{}:{line}: not a run of this grid (0 to {})",
                    self.path.display(),
                    runs.saturating_sub(1)
                ))
            })?;
        if self.last.is_some_and(|last| index <= last) {
            return Err(SweepError::Merge(format!(
                "{}:{line}: run {index} is out of order (the rows of a shard ascend)",
                self.path.display()
            )));
        }
        self.last = Some(index);
        self.head = Some((index, record));
        Ok(())
    }
}

fn csv_error(path: &Path, error: csv::Error) -> SweepError {
    SweepError::Merge(format!("{}: {error}", path.display()))
}

/// Merge the shard directories `shards` into `out`: check that they share one grid
/// definition and hold every run exactly once, and write `out/sweep.csv` in run order and
/// `out/sweep.json`. Nothing is written under those names when a check fails.
pub fn merge(shards: &[PathBuf], out: &Path) -> Result<MergeReport, SweepError> {
    let Some(first_dir) = shards.first() else {
        return Err(SweepError::Merge("no shard directories to merge".into()));
    };
    let files = shards
        .iter()
        .map(|d| read_sweep_file(d))
        .collect::<Result<Vec<_>, _>>()?;
    let first = &files[0];
    for (dir, file) in shards.iter().zip(&files) {
        check_same_sweep(first_dir, first, dir, file)?;
    }
    let runs = first.definition.runs;
    check_shards_cover(shards, &files, runs)?;
    let header = &first.definition.columns;
    let mut readers = shards
        .iter()
        .map(|dir| ShardRows::open(dir, header, runs))
        .collect::<Result<Vec<_>, _>>()?;
    std::fs::create_dir_all(out).map_err(io_error(out))?;
    let table = out.join(CSV_FILE);
    let json = out.join(JSON_FILE);
    let mut staged = Staged::new();
    let file = staged.create(&table).map_err(io_error(&table))?;
    let mut writer = csv::Writer::from_writer(file);
    writer
        .write_record(header)
        .map_err(|e| csv_error(&table, e))?;
    let status_column = first.definition.vary.len() + 1;
    let (ok, errors) = merge_rows(&mut readers, runs, status_column, &mut writer, &table)?;
    writer.flush().map_err(io_error(&table))?;
    drop(writer);
    let merged = SweepFile {
        definition: first.definition.clone(),
        model_source: first.model_source.clone(),
        format: Format::Csv,
        shard: None,
        table_runs: runs,
        ok,
        errors,
    };
    staged
        .write(&json, &sweep_json(&merged))
        .map_err(io_error(&json))?;
    staged.commit().map_err(io_error(out))?;
    Ok(MergeReport {
        runs,
        ok,
        errors,
        table,
        json,
    })
}

/// Shard `dir` (`file`) must come from the same sweep as `first_dir` (`first`).
fn check_same_sweep(
    first_dir: &Path,
    first: &SweepFile,
    dir: &Path,
    file: &SweepFile,
) -> Result<(), SweepError> {
    if file.format != Format::Csv {
        return Err(SweepError::Merge(format!(
            "{} holds a parquet table: merge reads csv shards only (run the shards with {} csv)",
            dir.display(),
            crate::error::Key("format")
        )));
    }
    let (a, b) = (&first.definition, &file.definition);
    let differs = [
        ("whiplash version", a.whiplash != b.whiplash),
        ("model", a.model != b.model),
        ("solver settings", a.solver != b.solver),
        ("varied axes", a.vary != b.vary),
        ("number of runs", a.runs != b.runs),
        ("columns", a.columns != b.columns),
        ("CFC filters", a.cfc != b.cfc),
        ("designs", a.design != b.design),
    ];
    match differs.iter().find(|(_, d)| *d) {
        Some((what, _)) => Err(SweepError::Merge(format!(
            "{} is not a shard of the same sweep as {}: the {what} differ",
            dir.display(),
            first_dir.display()
        ))),
        None => Ok(()),
    }
}

/// With one N throughout, name the missing or repeated shards themselves (the row-level
/// check in [`merge_rows`] catches every other gap or repeat).
fn check_shards_cover(
    shards: &[PathBuf],
    files: &[SweepFile],
    runs: usize,
) -> Result<(), SweepError> {
    let ns: Vec<Option<usize>> = files.iter().map(|f| f.shard.map(|s| s.n)).collect();
    let Some(Some(n)) = ns
        .first()
        .copied()
        .filter(|_| ns.windows(2).all(|w| w[0] == w[1]))
    else {
        return Ok(());
    };
    let mut seen: Vec<Vec<&Path>> = vec![Vec::new(); n];
    for (dir, file) in shards.iter().zip(files) {
        if let Some(shard) = file.shard {
            seen[shard.k - 1].push(dir);
        }
    }
    let mut problems = Vec::new();
    let missing: Vec<String> = (0..n)
        .filter(|&k| seen[k].is_empty())
        .map(|k| format!("{}/{n}", k + 1))
        .collect();
    if !missing.is_empty() {
        let lost: usize = (0..n)
            .filter(|&k| seen[k].is_empty())
            .map(|k| Shard { k: k + 1, n }.count(runs))
            .sum();
        problems.push(format!(
            "missing shard{} {} ({lost} of {runs} runs)",
            if missing.len() == 1 { "" } else { "s" },
            missing.join(", ")
        ));
    }
    for (k, dirs) in seen.iter().enumerate() {
        if dirs.len() > 1 {
            let dirs: Vec<String> = dirs.iter().map(|d| d.display().to_string()).collect();
            problems.push(format!(
                "shard {}/{n} given {} times ({})",
                k + 1,
                dirs.len(),
                dirs.join(", ")
            ));
        }
    }
    if problems.is_empty() {
        Ok(())
    } else {
        Err(SweepError::Merge(format!(
            "the shards do not cover the grid once: {}",
            problems.join("; ")
        )))
    }
}

/// Write the shards' rows to `writer` in run order, checking that every run of `0..runs`
/// comes exactly once; returns (ok, errors) counted from the status column.
fn merge_rows<W: std::io::Write>(
    readers: &mut [ShardRows],
    runs: usize,
    status_column: usize,
    writer: &mut csv::Writer<W>,
    table: &Path,
) -> Result<(usize, usize), SweepError> {
    // Each shard's rows are in ascending run order: a k-way merge streams them.
    let (mut missing, mut repeated) = (Vec::new(), Vec::new());
    let (mut ok, mut errors) = (0, 0);
    let mut expected = 0;
    loop {
        let smallest = readers
            .iter()
            .enumerate()
            .filter_map(|(r, rows)| rows.head.as_ref().map(|(i, _)| (*i, r)))
            .min();
        let Some((index, r)) = smallest else { break };
        let Some((_, record)) = readers[r].head.take() else {
            break;
        };
        readers[r].advance(runs)?;
        if index < expected {
            if repeated.last() != Some(&index) {
                repeated.push(index);
            }
            continue;
        }
        missing.extend(expected..index);
        expected = index + 1;
        match record.get(status_column) {
            Some("ok") => ok += 1,
            Some("error") => errors += 1,
            _ => {
                return Err(SweepError::Merge(format!(
                    "{}: run {index} has no status",
                    readers[r].path.display()
                )));
            }
        }
        writer
            .write_record(&record)
            .map_err(|e| csv_error(table, e))?;
    }
    missing.extend(expected..runs);
    let mut problems = Vec::new();
    if !missing.is_empty() {
        problems.push(format!(
            "{} of {runs} runs missing: {}",
            missing.len(),
            ranges(&missing)
        ));
    }
    if !repeated.is_empty() {
        problems.push(format!(
            "{} run{} given more than once: {}",
            repeated.len(),
            if repeated.len() == 1 { "" } else { "s" },
            ranges(&repeated)
        ));
    }
    if problems.is_empty() {
        Ok((ok, errors))
    } else {
        Err(SweepError::Merge(format!(
            "the shards do not cover the grid once: {}",
            problems.join("; ")
        )))
    }
}
