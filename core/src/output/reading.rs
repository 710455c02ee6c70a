//! Reading a run's or a sweep's CSV files back: records as the `csv` crate reads them, and
//! whole tables of text cells (`shoal plot`, `shoal view`, `shoal table`).

use std::io;
use std::path::Path;

use super::read_output;

/// One record of a CSV text as the `csv` crate reads it (RFC 4180: quoted fields, doubled
/// quotes, newlines inside quotes): its fields, its raw text with its line end (none on a
/// last line cut short), and the line it starts on (1-based).
#[derive(Debug, Clone, PartialEq)]
pub struct CsvRecord<'t> {
    pub fields: Vec<String>,
    pub raw: &'t str,
    pub line: u64,
}

/// A CSV file of a run or sweep folder as columns of text: its complete rows, each with the
/// line it starts on, and the rows cut short (a last line without its newline) or of another
/// width than the header, left out, as (line, fields, whether the line ended).
pub struct CsvTable {
    pub header: Vec<String>,
    pub rows: Vec<Vec<String>>,
    pub lines: Vec<u64>,
    pub torn: Vec<(u64, usize, bool)>,
}

impl CsvTable {
    pub fn read(path: &Path) -> io::Result<CsvTable> {
        let text = read_output(path)?;
        let mut records = csv_records(&text).into_iter();
        let header = records.next().map(|r| r.fields).unwrap_or_default();
        let mut t = CsvTable {
            header,
            rows: Vec::new(),
            lines: Vec::new(),
            torn: Vec::new(),
        };
        for r in records {
            let ended = r.raw.ends_with('\n');
            if r.fields.len() != t.header.len() || !ended {
                t.torn.push((r.line, r.fields.len(), ended));
                continue;
            }
            t.rows.push(r.fields);
            t.lines.push(r.line);
        }
        Ok(t)
    }
}

/// Every record of `text`, header included, rows of any width.
pub fn csv_records(text: &str) -> Vec<CsvRecord<'_>> {
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .from_reader(text.as_bytes());
    let mut starts = Vec::new();
    let mut fields = Vec::new();
    for record in reader.records() {
        // Only invalid UTF-8 is an error here, and `text` is a `str`.
        let Ok(r) = record else { break };
        let pos = r.position().map_or((0, 1), |p| (p.byte() as usize, p.line()));
        starts.push(pos);
        fields.push(r.iter().map(str::to_string).collect());
    }
    let ends = starts.iter().skip(1).map(|s| s.0).chain([text.len()]);
    starts
        .iter()
        .zip(ends)
        .zip(fields)
        .map(|((&(start, line), end), fields)| CsvRecord {
            fields,
            raw: &text[start..end],
            line,
        })
        .collect()
}
