//! Merging the shards of one sweep into one table, in run order.

use super::{
    CSV_FILE, FINGERPRINT_POINTS, Fnv1a64, Format, Grid, JSON_FILE, MAX_RUNS, MergeError, Shard,
    SweepError, SweepFile, io_error, sweep_json,
};
use crate::base::Staged;
use crate::base::format::number;
use std::collections::BTreeMap;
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

/// `dir/sweep.json`, read, parsed and checked: its fields must agree with each other
/// (`check_sweep_file`).
pub fn read_sweep_file(dir: &Path) -> Result<SweepFile, SweepError> {
    let path = dir.join(JSON_FILE);
    let text = std::fs::read_to_string(&path).map_err(|source| {
        if source.kind() == std::io::ErrorKind::NotFound {
            MergeError::NotASweep {
                dir: dir.to_path_buf(),
            }
            .into()
        } else {
            SweepError::Io {
                path: path.clone(),
                source,
            }
        }
    })?;
    let mut deserializer = serde_json::Deserializer::from_str(&text);
    let file: SweepFile = serde_path_to_error::deserialize(&mut deserializer).map_err(|error| {
        let field = error.path().to_string();
        MergeError::SweepFile {
            path: path.clone(),
            field: if field == "." { String::new() } else { field },
            source: error.into_inner(),
        }
    })?;
    check_sweep_file(&path, &file)?;
    Ok(file)
}

/// The fields of `file` (read from `path`) that must agree with each other: the runs with
/// the axes, the shard's K and N, and the counts of its table. A hand-edited file is refused
/// here, naming the field, rather than merged wrong.
fn check_sweep_file(path: &Path, file: &SweepFile) -> Result<(), MergeError> {
    let wrong = |field: &'static str, reason: String| MergeError::ShardFile {
        path: path.to_path_buf(),
        field,
        reason,
    };
    let runs = file.definition.runs;
    if runs == 0 || runs > MAX_RUNS {
        return Err(wrong(
            "runs",
            format!("{runs}: a grid has 1 to {MAX_RUNS} runs"),
        ));
    }
    if file.definition.design.is_none() {
        let grid = Grid::new(file.definition.vary.clone())
            .map_err(|error| wrong("vary", error.to_string()))?;
        if grid.len() != runs {
            return Err(wrong(
                "runs",
                format!("{runs}, where the axes of `vary` make {} runs", grid.len()),
            ));
        }
    }
    let expected = match file.shard {
        Some(Shard { n, .. }) if n == 0 || n > MAX_RUNS => {
            return Err(wrong(
                "shard.n",
                format!("{n}: a sweep has 1 to {MAX_RUNS} shards"),
            ));
        }
        Some(Shard { k, n }) if k == 0 || k > n => {
            return Err(wrong(
                "shard.k",
                format!("{k}: it must be between 1 and shard.n ({n})"),
            ));
        }
        Some(shard) => shard.count(runs),
        None => runs,
    };
    if file.table_runs != expected {
        let of = match file.shard {
            Some(shard) => format!("shard {shard} of a grid of {runs} runs holds {expected}"),
            None => format!("the whole grid holds {runs}"),
        };
        return Err(wrong(
            "table_runs",
            format!("{}, but {of}", file.table_runs),
        ));
    }
    if file.ok.checked_add(file.errors) != Some(file.table_runs) {
        return Err(wrong(
            "ok",
            format!(
                "{} runs ok and {} failed do not add up to table_runs ({})",
                file.ok, file.errors, file.table_runs
            ),
        ));
    }
    Ok(())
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

/// One shard's table, read a row at a time, each row checked against the shard's
/// `sweep.json`: its run of this shard, its axis values the grid's.
struct ShardRows<'a> {
    path: PathBuf,
    records: csv::StringRecordsIntoIter<std::fs::File>,
    /// The next row not yet merged, with its run index.
    head: Option<(usize, csv::StringRecord)>,
    last: Option<usize>,
    /// The shard its `sweep.json` says the table holds.
    shard: Shard,
    /// The rows its `sweep.json` says the table holds.
    table_runs: usize,
    /// The rows read so far.
    rows: usize,
    /// The Cartesian grid whose points the axis columns must hold; `None` for a design.
    grid: Option<&'a Grid>,
}

impl<'a> ShardRows<'a> {
    /// Open `dir`'s table and check that its header is `header`.
    fn open(
        dir: &Path,
        sweep: &SweepFile,
        header: &[String],
        grid: Option<&'a Grid>,
    ) -> Result<ShardRows<'a>, SweepError> {
        let runs = sweep.definition.runs;
        let path = dir.join(CSV_FILE);
        let file = std::fs::File::open(&path).map_err(io_error(&path))?;
        let mut reader = csv::Reader::from_reader(file);
        let found = reader.headers().map_err(|e| csv_error(&path, e))?;
        if !found.iter().eq(header.iter().map(String::as_str)) {
            return Err(MergeError::Header { path }.into());
        }
        let mut rows = ShardRows {
            path,
            records: reader.into_records(),
            head: None,
            last: None,
            shard: sweep.shard.unwrap_or(Shard::ALL),
            table_runs: sweep.table_runs,
            rows: 0,
            grid,
        };
        rows.advance(runs)?;
        Ok(rows)
    }

    fn advance(&mut self, runs: usize) -> Result<(), SweepError> {
        let Some(record) = self.records.next() else {
            self.head = None;
            if self.rows != self.table_runs {
                return Err(MergeError::RowCount {
                    path: self.path.clone(),
                    rows: self.rows,
                    table_runs: self.table_runs,
                }
                .into());
            }
            return Ok(());
        };
        self.rows += 1;
        let record = record.map_err(|e| csv_error(&self.path, e))?;
        let line = record.position().map_or(0, |p| p.line());
        let index = record
            .get(0)
            .and_then(|f| f.parse::<usize>().ok())
            .filter(|&i| i < runs)
            .ok_or_else(|| MergeError::NotARun {
                path: self.path.clone(),
                line,
                runs,
            })?;
        if self.last.is_some_and(|last| index <= last) {
            return Err(MergeError::OutOfOrder {
                path: self.path.clone(),
                line,
                run: index,
            }
            .into());
        }
        if !self.shard.contains(index) {
            return Err(MergeError::ForeignRun {
                path: self.path.clone(),
                line,
                run: index,
                shard: self.shard.to_string(),
            }
            .into());
        }
        if let Some(grid) = self.grid {
            let point = grid.point(index);
            for (a, (axis, value)) in grid.axes.iter().zip(point).enumerate() {
                let expected = number(value);
                let found = record.get(a + 1).unwrap_or_default();
                if found != expected {
                    return Err(MergeError::AxisValue {
                        path: self.path.clone(),
                        line,
                        run: index,
                        axis: axis.name.clone(),
                        found: found.to_string(),
                        expected,
                    }
                    .into());
                }
            }
        }
        self.last = Some(index);
        self.head = Some((index, record));
        Ok(())
    }
}

fn csv_error(path: &Path, source: csv::Error) -> SweepError {
    MergeError::Csv {
        path: path.to_path_buf(),
        source,
    }
    .into()
}

/// Merge the shard directories `shards` into `out`: check that they share one grid
/// definition and hold every run exactly once, and write `out/sweep.csv` in run order and
/// `out/sweep.json`. Nothing is written under those names when a check fails.
pub fn merge(shards: &[PathBuf], out: &Path) -> Result<MergeReport, SweepError> {
    let Some(first_dir) = shards.first() else {
        return Err(MergeError::NoShards.into());
    };
    refuse_out_among(shards, out)?;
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
    // checked by `check_sweep_file`: the axes make a grid of `runs`
    let grid = match first.definition.design {
        None => Some(Grid::new(first.definition.vary.clone())?),
        Some(_) => None,
    };
    let mut readers = shards
        .iter()
        .zip(&files)
        .map(|(dir, file)| ShardRows::open(dir, file, header, grid.as_ref()))
        .collect::<Result<Vec<_>, _>>()?;
    crate::base::create_folder(out).map_err(io_error(out))?;
    let table = out.join(CSV_FILE);
    let json = out.join(JSON_FILE);
    let mut staged = Staged::new();
    let file = staged.create(&table).map_err(io_error(&table))?;
    let mut writer = csv::Writer::from_writer(file);
    writer
        .write_record(header)
        .map_err(|e| csv_error(&table, e))?;
    let axes = first.definition.vary.len();
    let mut design = first
        .definition
        .design
        .as_ref()
        .map(|d| DesignCheck::new(&d.fingerprint, runs));
    let (ok, errors) = merge_rows(&mut readers, runs, axes, &mut design, &mut writer, &table)?;
    if let Some(design) = design {
        design.finish()?;
    }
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

/// `out` must not be one of the `shards` (compared as canonical paths, so a symlink or
/// `s1/.` is caught too): its table would be replaced while it is read.
fn refuse_out_among(shards: &[PathBuf], out: &Path) -> Result<(), SweepError> {
    // an `out` that does not exist yet is none of the shards, which must exist
    let Ok(out_canonical) = std::fs::canonicalize(out) else {
        return Ok(());
    };
    for shard in shards {
        if std::fs::canonicalize(shard).is_ok_and(|s| s == out_canonical) {
            return Err(MergeError::OutIsShard {
                out: out.to_path_buf(),
                shard: shard.clone(),
            }
            .into());
        }
    }
    Ok(())
}

/// The check of a design's points: the axis values of its first [`FINGERPRINT_POINTS`] runs,
/// read from the tables in run order, hashed as [`Grid::from_source`] hashed them.
struct DesignCheck<'a> {
    fingerprint: &'a str,
    /// The runs hashed.
    points: usize,
    hash: Fnv1a64,
    /// A value that does not read as a number was met.
    unreadable: bool,
}

impl<'a> DesignCheck<'a> {
    fn new(fingerprint: &'a str, runs: usize) -> DesignCheck<'a> {
        DesignCheck {
            fingerprint,
            points: runs.min(FINGERPRINT_POINTS),
            hash: Fnv1a64::default(),
            unreadable: false,
        }
    }

    /// Hash the axis values of run `index`'s `record`, if it is among those hashed.
    fn row(&mut self, index: usize, record: &csv::StringRecord, axes: usize) {
        if index >= self.points {
            return;
        }
        for a in 1..=axes {
            match record.get(a).and_then(|f| f.parse::<f64>().ok()) {
                Some(value) => self.hash.update(value.to_bits().to_le_bytes()),
                None => self.unreadable = true,
            }
        }
    }

    fn finish(self) -> Result<(), MergeError> {
        if !self.unreadable && self.hash.text() == self.fingerprint {
            Ok(())
        } else {
            Err(MergeError::DesignValues {
                points: self.points,
                fingerprint: self.fingerprint.to_string(),
            })
        }
    }
}

/// Shard `dir` (`file`) must come from the same sweep as `first_dir` (`first`).
fn check_same_sweep(
    first_dir: &Path,
    first: &SweepFile,
    dir: &Path,
    file: &SweepFile,
) -> Result<(), SweepError> {
    if file.format != Format::Csv {
        return Err(MergeError::Parquet {
            dir: dir.to_path_buf(),
        }
        .into());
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
        Some((what, _)) => Err(MergeError::NotSameSweep {
            dir: dir.to_path_buf(),
            first: first_dir.to_path_buf(),
            what,
        }
        .into()),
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
    // by K, as N may be far more than the shards given (up to MAX_RUNS)
    let mut seen: BTreeMap<usize, Vec<&Path>> = BTreeMap::new();
    for (dir, file) in shards.iter().zip(files) {
        if let Some(shard) = file.shard {
            seen.entry(shard.k).or_default().push(dir);
        }
    }
    let mut problems = Vec::new();
    let absent = n - seen.len();
    if absent > 0 {
        const SHOWN: usize = 10;
        let mut missing: Vec<String> = (1..=n)
            .filter(|k| !seen.contains_key(k))
            .take(SHOWN)
            .map(|k| format!("{k}/{n}"))
            .collect();
        if absent > SHOWN {
            missing.push(format!("and {} more", absent - SHOWN));
        }
        let held: usize = seen.keys().map(|&k| Shard { k, n }.count(runs)).sum();
        problems.push(format!(
            "missing shard{} {} ({} of {runs} runs)",
            if absent == 1 { "" } else { "s" },
            missing.join(", "),
            runs - held
        ));
    }
    for (k, dirs) in &seen {
        if dirs.len() > 1 {
            let dirs: Vec<String> = dirs.iter().map(|d| d.display().to_string()).collect();
            problems.push(format!(
                "shard {k}/{n} given {} times ({})",
                dirs.len(),
                dirs.join(", ")
            ));
        }
    }
    if problems.is_empty() {
        Ok(())
    } else {
        Err(MergeError::Cover { problems }.into())
    }
}

/// Write the shards' rows to `writer` in run order, checking that every run of `0..runs`
/// comes exactly once; returns (ok, errors) counted from the status column.
fn merge_rows<W: std::io::Write>(
    readers: &mut [ShardRows<'_>],
    runs: usize,
    axes: usize,
    design: &mut Option<DesignCheck<'_>>,
    writer: &mut csv::Writer<W>,
    table: &Path,
) -> Result<(usize, usize), SweepError> {
    let status_column = axes + 1;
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
        if let Some(design) = design {
            design.row(index, &record, axes);
        }
        match record.get(status_column) {
            Some("ok") => ok += 1,
            Some("error") => errors += 1,
            _ => {
                return Err(MergeError::NoStatus {
                    path: readers[r].path.clone(),
                    run: index,
                }
                .into());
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
        Err(MergeError::Cover { problems }.into())
    }
}
