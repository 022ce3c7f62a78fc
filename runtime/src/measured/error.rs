//! The errors of measured data: reading curves and ISO-MME tests, and datasets' manifests.

/// Why a measured curve cannot be read, or an ISO-MME test written: each message names the
/// file and the column or channel.
#[derive(Debug, thiserror::Error)]
pub enum MeasuredError {
    /// A file cannot be read.
    #[error("cannot read {file}: {error}")]
    Read {
        /// The file.
        file: String,
        /// Why.
        error: std::io::Error,
    },
    /// A file holds more than a measured-data file may; it was read no further.
    #[error(
        "{file}: the file holds more than {}, the most a measured-data file may hold",
        whiplash_spec::limits::byte_size(*limit)
    )]
    TooLarge {
        /// The file.
        file: String,
        /// The limit (bytes).
        limit: u64,
    },
    /// A file cannot be written.
    #[error("cannot write {file}: {error}")]
    Write {
        /// The file.
        file: String,
        /// Why.
        error: std::io::Error,
    },
    /// The CSV text is malformed on a line.
    #[error("{file}:{line}: {reason}")]
    Csv {
        /// The file.
        file: String,
        /// The line (from 1).
        line: u64,
        /// What is wrong.
        reason: String,
    },
    /// The file holds nothing, not even a header.
    #[error("{file}: the file is empty")]
    Empty {
        /// The file.
        file: String,
    },
    /// The CSV file has a header but no data row.
    #[error("{file}: no data rows below the header")]
    NoRows {
        /// The file.
        file: String,
    },
    /// The CSV file has a time column and nothing else.
    #[error("{file}: no value column besides the time column")]
    NoValueColumn {
        /// The file.
        file: String,
    },
    /// A CSV header cell is empty.
    #[error("{file}: column {index} has no name")]
    UnnamedColumn {
        /// The file.
        file: String,
        /// The column's position (from 1).
        index: usize,
    },
    /// Two CSV columns have the same name.
    #[error("{file}: column `{column}` appears twice")]
    DuplicateColumn {
        /// The file.
        file: String,
        /// The name.
        column: String,
    },
    /// No CSV column is named `t` or `time`.
    #[error(
        "{file}: no time column `t` or `time` (as in `t [s]`, `time [ms]`); the columns are {columns}"
    )]
    NoTimeColumn {
        /// The file.
        file: String,
        /// The columns there are, listed.
        columns: String,
    },
    /// The CSV header is one column holding another separator than `,`.
    #[error(
        "{file}: the header `{header}` is one column: columns are separated by `,`, and this file separates them by `{separator}`"
    )]
    Separator {
        /// The file.
        file: String,
        /// The header line as read.
        header: String,
        /// The separator it seems to use (`;`, a tab shown as `\t`).
        separator: String,
    },
    /// A sample time is not after the one before it.
    #[error(
        "{file}:{line}: {column}: `{text}` does not come after `{previous}`: the time must increase from row to row"
    )]
    TimeNotIncreasing {
        /// The file.
        file: String,
        /// The line (from 1).
        line: u64,
        /// The time column, as the message names it (column `t`).
        column: String,
        /// The time as written.
        text: String,
        /// The time before it, as written.
        previous: String,
    },
    /// A cell or a sample is not a finite number.
    #[error("{file}:{line}: {column}: `{text}` is not a number")]
    NotANumber {
        /// The file.
        file: String,
        /// The line (from 1).
        line: u64,
        /// The column or channel, as the message names it (column `force`, channel
        /// `S1NECKUP00VHMOY0`).
        column: String,
        /// The text.
        text: String,
    },
    /// A unit is unknown, malformed or not of the dimension expected.
    #[error("{file}: {column}: {reason}")]
    Unit {
        /// The file.
        file: String,
        /// The column or channel, as the message names it.
        column: String,
        /// Why, naming the unit.
        reason: String,
    },
    /// A CSV column has no unit, and neither the caller nor a product channel gives one.
    #[error(
        "{file}: column `{column}` has no unit: write it in brackets (`{column} [N]`) or read the column with an expected dimension"
    )]
    NoUnit {
        /// The file.
        file: String,
        /// The column.
        column: String,
    },
    /// The column asked for does not exist.
    #[error("{file}: no column `{column}`; the columns are {columns}")]
    NoColumn {
        /// The file.
        file: String,
        /// The column asked for.
        column: String,
        /// The value columns there are, listed.
        columns: String,
    },
    /// No column or channel was named and the file has several.
    #[error("{file}: name one of {choices}")]
    Choose {
        /// The file.
        file: String,
        /// The columns or channel codes there are, listed.
        choices: String,
    },
    /// The path is not an ISO-MME test.
    #[error("{path}: not an ISO-MME test: {reason}")]
    NotIsoMme {
        /// The folder or `.mme` file.
        path: String,
        /// What is missing.
        reason: String,
    },
    /// An ISO-MME channel list names fewer or more channels than its `Number of channels`.
    #[error("{file}: `Number of channels` {reason}")]
    ChannelCount {
        /// The test's channel file (`.chn`).
        file: String,
        /// What is wrong: the count and the channels listed, or a count that is no number.
        reason: String,
    },
    /// No channel of the ISO-MME test has the code asked for.
    #[error("{file}: no channel `{code}`; the channels are {codes}")]
    NoChannel {
        /// The test's channel file (`.chn`).
        file: String,
        /// The code asked for (`?` matches any character).
        code: String,
        /// The codes there are, listed.
        codes: String,
    },
    /// Several channels match the code asked for.
    #[error("{file}: `{code}` matches several channels: {codes}")]
    AmbiguousChannel {
        /// The test's channel file (`.chn`).
        file: String,
        /// The code asked for (`?` matches any character).
        code: String,
        /// The codes it matches, listed.
        codes: String,
    },
    /// A channel's data file is missing.
    #[error("{file}: {column}: no data file {data_file}")]
    NoDataFile {
        /// The test's channel file (`.chn`).
        file: String,
        /// The channel, as the message names it.
        column: String,
        /// The data file looked for.
        data_file: String,
    },
    /// A header field of an ISO-MME channel is missing or wrong.
    #[error("{file}: {column}: `{field}` {reason}")]
    IsoHeader {
        /// The channel's data file.
        file: String,
        /// The channel, as the message names it.
        column: String,
        /// The header field (`Sampling interval`).
        field: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A curve cannot be written as an ISO-MME channel.
    #[error("{curve}: channel {code}: {reason}")]
    Export {
        /// Where the curve came from (its file and column).
        curve: String,
        /// The ISO code it was to be written as.
        code: String,
        /// Why it cannot.
        reason: String,
    },
    /// The test name cannot name ISO-MME files.
    #[error("test name `{name}`: use letters, digits, `-` and `_`")]
    TestName {
        /// The name.
        name: String,
    },
    /// A simulation lacks a channel an ISO channel is made of.
    #[error("the simulation has no channel `{channel}`")]
    MissingChannel {
        /// The product channel.
        channel: String,
    },
}

/// Why a dataset's manifest (`data/<name>/manifest.yaml`) cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum DatasetError {
    /// The manifest cannot be read.
    #[error("cannot read {file}: {error}")]
    Read {
        /// The manifest.
        file: String,
        /// Why.
        error: std::io::Error,
    },
    /// The manifest is larger than a model file may be.
    #[error(
        "{file}: the file holds more than {}, the most a manifest may hold",
        whiplash_spec::limits::byte_size(whiplash_spec::limits::MAX_MODEL_BYTES)
    )]
    TooLarge {
        /// The manifest.
        file: String,
    },
    /// The manifest is not UTF-8 text.
    #[error("{file}: not UTF-8 text")]
    NotUtf8 {
        /// The manifest.
        file: String,
    },
    /// The YAML does not read as a manifest: a syntax error, an unknown or missing field, a
    /// value of the wrong type.
    #[error("{file}:{line}:{column}: {}{reason}", field_prefix(field))]
    Yaml {
        /// The manifest.
        file: String,
        /// The line (from 1).
        line: usize,
        /// The column (from 1).
        column: usize,
        /// The field's path (`responses[2].sign`); empty for the whole document.
        field: String,
        /// What is wrong.
        reason: String,
    },
    /// A field reads but its value is wrong.
    #[error("{file}:{line}:{column}: {field}: {reason}")]
    Invalid {
        /// The manifest.
        file: String,
        /// The line (from 1).
        line: usize,
        /// The column (from 1).
        column: usize,
        /// The field's path.
        field: String,
        /// What is wrong.
        reason: String,
    },
    /// A file or column the manifest names is missing or does not fit.
    #[error("{file}:{line}:{column}: {field}: {error}")]
    Data {
        /// The manifest.
        file: String,
        /// The line (from 1).
        line: usize,
        /// The column (from 1).
        column: usize,
        /// The field that names it.
        field: String,
        /// The data file's error, which names the file and the column.
        error: Box<MeasuredError>,
    },
    /// A test's curve cannot be read.
    #[error(transparent)]
    Measured(#[from] MeasuredError),
}

/// `field: `, or nothing for the whole document.
fn field_prefix(field: &str) -> String {
    if field.is_empty() {
        String::new()
    } else {
        format!("{field}: ")
    }
}
