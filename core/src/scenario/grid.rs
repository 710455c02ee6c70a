//! `[ocean] bathymetry = "FILE.csv"` (issue 48): the sea floor under a swarm as a CSV with
//! the columns `x_m`, `y_m` and `depth_m` (in any order, others ignored, rows in any order),
//! one row per node of a regular grid. Refused with the file, line and column where a value
//! is not a finite number, a depth is outside 0 < d ≤ `depth_m`, a coordinate is off the
//! grid's spacing, a node comes twice, or one is missing.

use std::path::Path;

use super::source::{ConfigError, ErrorKind, csv_columns, csv_rows, error_at, field_at, read_text};
use crate::acoustic::ocean::Grid;

/// A grid larger than this many nodes is refused (8 MB of depths; 2,000 × 2,000 at 2.5 m
/// covers a 5 km box finer than any survey's multibeam product a swarm would carry).
const MAX_NODES: usize = 4_000_000;

/// Reads the grid at `path` (named `file` in the channel file), its depths inside
/// 0 < d ≤ `depth_m`.
pub(super) fn read(path: &Path, file: &str, depth_m: f64) -> Result<Grid, ConfigError> {
    let text = read_text(path)?;
    let at = |offset: usize, kind: ErrorKind| error_at(path, &text, offset, kind);
    let expected = "a header with the columns x_m, y_m and depth_m";
    let columns = csv_columns(path, &text, ["x_m", "y_m", "depth_m"], expected)?;
    // Each row's values and the byte offsets of their fields.
    let mut rows: Vec<([f64; 3], [usize; 3])> = Vec::new();
    for (start, fields) in csv_rows(&text) {
        let field_at = |i: usize| field_at(start, &fields, i);
        let mut values = [0.0; 3];
        let mut offsets = [0; 3];
        for (k, (&c, name)) in columns.iter().zip(["x_m", "y_m", "depth_m"]).enumerate() {
            let Some(field) = fields.get(c) else {
                let expected = format!("column {} of the row", c + 1);
                return Err(at(
                    field_at(c),
                    ErrorKind::Missing {
                        key: name.into(),
                        expected,
                    },
                ));
            };
            let allowed = if k == 2 {
                format!("a depth 0 < d ≤ `depth_m` = {depth_m} (the deepest point; land is not modelled)")
            } else {
                "a finite number, m".to_string()
            };
            let v = field
                .trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite() && (k < 2 || (*v > 0.0 && *v <= depth_m)))
                .ok_or_else(|| at(field_at(c), ErrorKind::out_of_range(name, field.trim(), allowed)))?;
            values[k] = v;
            offsets[k] = field_at(c);
        }
        rows.push((values, offsets));
        if rows.len() > MAX_NODES {
            let allowed = format!("at most {MAX_NODES} nodes");
            return Err(at(
                start,
                ErrorKind::out_of_range("rows", rows.len().to_string(), allowed),
            ));
        }
    }
    if rows.is_empty() {
        let expected = "a row after the header (the grid has none)".into();
        return Err(at(text.len(), ErrorKind::Truncated { expected }));
    }
    let axis = |k: usize| -> Result<(f64, f64, usize), ConfigError> {
        let mut v: Vec<f64> = rows.iter().map(|r| r.0[k]).collect();
        v.sort_by(f64::total_cmp);
        v.dedup();
        let step = if v.len() > 1 { v[1] - v[0] } else { 1.0 };
        if let Some(i) =
            (0..v.len()).find(|&i| (v[i] - (v[0] + i as f64 * step)).abs() > 1e-6 * step.max(1.0))
        {
            let row = rows
                .iter()
                .find(|r| r.0[k] == v[i])
                .expect("a value comes from a row");
            let name = ["x_m", "y_m"][k];
            let allowed = format!(
                "a regular grid: {} + i × {step} (the spacing of its two smallest values)",
                v[0]
            );
            return Err(at(
                row.1[k],
                ErrorKind::out_of_range(name, v[i].to_string(), allowed),
            ));
        }
        Ok((v[0], step, v.len()))
    };
    let ((x0, dx, nx), (y0, dy, ny)) = (axis(0)?, axis(1)?);
    let mut depth = vec![f64::NAN; nx * ny];
    for (values, offsets) in &rows {
        let i = ((values[0] - x0) / dx).round() as usize;
        let j = ((values[1] - y0) / dy).round() as usize;
        let node = &mut depth[j * nx + i];
        if !node.is_nan() {
            let what = format!("the node ({}, {}) comes twice", values[0], values[1]);
            return Err(at(
                offsets[0],
                ErrorKind::Duplicate {
                    key: "x_m".into(),
                    what,
                },
            ));
        }
        *node = values[2];
    }
    if let Some(missing) = depth.iter().position(|d| d.is_nan()) {
        let (i, j) = (missing % nx, missing / nx);
        let expected = format!(
            "a row for every node of the {nx} × {ny} grid; the node ({}, {}) has none",
            x0 + i as f64 * dx,
            y0 + j as f64 * dy
        );
        return Err(at(text.len(), ErrorKind::Truncated { expected }));
    }
    Ok(Grid {
        file: file.to_string(),
        x0,
        y0,
        dx,
        dy,
        nx,
        ny,
        depth,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(text: &str) -> Result<Grid, ConfigError> {
        let file = tempfile::NamedTempFile::new().unwrap();
        std::fs::write(file.path(), text).unwrap();
        read(file.path(), "g.csv", 200.0)
    }

    #[test]
    fn a_grid_is_read_in_any_row_order() {
        let g = grid("depth_m,x_m,y_m\n100,0,0\n120,50,10\n110,0,10\n105,50,0\n").unwrap();
        assert_eq!((g.x0, g.dx, g.nx, g.y0, g.dy, g.ny), (0.0, 50.0, 2, 0.0, 10.0, 2));
        assert_eq!(g.depth, vec![100.0, 105.0, 110.0, 120.0]);
    }

    #[test]
    fn bad_grids_are_refused_at_their_line_and_column() {
        let refused = |text: &str, line: usize, column: usize, words: &str| {
            let e = grid(text).unwrap_err().to_string();
            assert!(e.contains(&format!(":{line}:{column}")), "{e}");
            assert!(e.contains(words), "{e}");
        };
        refused("x_m,y_m,depth_m\n0,0,100\n0,1,nan\n", 3, 5, "depth_m");
        refused(
            "x_m,y_m,depth_m\n0,0,100\n0,1,250\n",
            3,
            5,
            "0 < d ≤ `depth_m` = 200",
        );
        refused(
            "x_m,y_m,depth_m\n0,0,100\n10,0,100\n25,0,100\n",
            4,
            1,
            "a regular grid: 0 + i × 10",
        );
        refused(
            "x_m,y_m,depth_m\n0,0,100\n10,0,100\n0,0,90\n",
            4,
            1,
            "(0, 0) comes twice",
        );
        refused(
            "x_m,y_m,depth_m\n0,0,100\n10,0,100\n0,5,90\n",
            5,
            1,
            "the node (10, 5) has none",
        );
        refused("x,y,depth\n0,0,100\n", 1, 1, "x_m, y_m and depth_m");
        refused("x_m,y_m,depth_m\n", 2, 1, "has none");
    }
}
