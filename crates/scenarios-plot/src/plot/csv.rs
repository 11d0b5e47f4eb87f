//! Minimal CSV writer for the numeric data behind each figure.

use std::io::Write;
use std::path::Path;

use super::PlotError;

/// Write a CSV file with one `header` line and one line per row of `rows`
/// (creating the parent directory if needed); returns the number of data
/// rows written.
///
/// Numbers use Rust's shortest round-trip formatting (`0.1`, `1e-7`);
/// non-finite values are written as `NaN`, `inf`, `-inf` (which pandas and
/// numpy read back). Header fields containing a comma, quote or newline are
/// quoted (RFC 4180).
///
/// # Errors
/// [`PlotError::Empty`] for an empty header, [`PlotError::InvalidData`] if a
/// row's length differs from the header's (the file is then incomplete), and
/// [`PlotError::Io`] if writing fails.
pub fn write_csv<I>(path: &Path, header: &[&str], rows: I) -> Result<usize, PlotError>
where
    I: IntoIterator<Item = Vec<f64>>,
{
    if header.is_empty() {
        return Err(PlotError::Empty(format!(
            "CSV header for {}",
            path.display()
        )));
    }
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent)?;
    }
    let mut out = std::io::BufWriter::new(std::fs::File::create(path)?);
    let fields: Vec<String> = header.iter().map(|h| quote(h)).collect();
    writeln!(out, "{}", fields.join(","))?;
    let mut n = 0;
    for (i, row) in rows.into_iter().enumerate() {
        if row.len() != header.len() {
            out.flush()?;
            return Err(PlotError::InvalidData(format!(
                "{}: row {i} has {} values, header has {}",
                path.display(),
                row.len(),
                header.len()
            )));
        }
        let mut line = String::with_capacity(row.len() * 12);
        for (j, v) in row.iter().enumerate() {
            if j > 0 {
                line.push(',');
            }
            line.push_str(&v.to_string());
        }
        writeln!(out, "{line}")?;
        n += 1;
    }
    out.flush()?;
    Ok(n)
}

fn quote(field: &str) -> String {
    if field.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", field.replace('"', "\"\""))
    } else {
        field.to_owned()
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_util::temp_dir;
    use super::*;

    #[test]
    fn writes_rows() {
        let dir = temp_dir("csv");
        let path = dir.join("sub/data.csv");
        let rows = (0..3).map(|k| vec![f64::from(k) * 0.5, 0.1 * f64::from(k), f64::NAN]);
        let n = write_csv(&path, &["time [s]", "area, CCG [m²]", "x"], rows).expect("write csv");
        assert_eq!(n, 3);
        let text = std::fs::read_to_string(&path).expect("read");
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], "time [s],\"area, CCG [m²]\",x");
        assert_eq!(lines[1], "0,0,NaN");
        assert_eq!(lines[2], "0.5,0.1,NaN");
        assert_eq!(lines.len(), 4);

        let bad = write_csv(&path, &["a", "b"], [vec![1.0]]);
        assert!(matches!(bad, Err(PlotError::InvalidData(_))));
        assert!(matches!(
            write_csv(&path, &[], [vec![1.0]]),
            Err(PlotError::Empty(_))
        ));
        std::fs::remove_dir_all(&dir).ok();
    }
}
