//! Grid maps for the planner (ARCHITECTURE.md §7): open space of a given size, or a MovingAI `.map`
//! file; and MovingAI `.scen` scenario files.

use std::path::Path;

use crate::error::{ConfigError, ErrorKind, error_at};

/// A 4- or 8-connected occupancy grid; cell (x, y) is column x, row y, origin top left.
/// A map may have several layers in depth (issue 49: planning in (x, y, depth)), each a copy
/// of the plane: cell (x, y) of layer j is `j · width · height + y · width + x`.
#[derive(Debug, Clone, PartialEq)]
pub struct GridMap {
    pub width: usize,
    pub height: usize,
    /// Side of a cell in metres (1 for MovingAI maps).
    pub cell_m: f64,
    free: Vec<bool>,
    /// Each layer's depth in cells (one layer, at 0, on a planar map).
    layer_z: Vec<f64>,
    /// Whether an agent may move between layers (a step up or down at the same (x, y)); if
    /// not, each agent keeps the layer it starts in (vehicles at fixed depths).
    pub climb: bool,
}

pub type Cell = usize;

/// The largest grid the planner takes (cells): scenarios' planning grids and MovingAI maps.
pub const MAX_CELLS: usize = 1 << 24;

/// MovingAI terrain: `.` and `G` free, the others blocked.
const TERRAIN: [&str; 7] = [". (free)", "G (free)", "@", "O", "T", "S", "W (blocked)"];

/// A line that is not the format's `expected`.
fn syntax(expected: &str, found: &str) -> ErrorKind {
    ErrorKind::Syntax {
        expected: expected.into(),
        found: format!("`{found}`"),
    }
}

impl GridMap {
    /// Free space with no obstacles.
    pub fn open(width: usize, height: usize, cell_m: f64) -> GridMap {
        GridMap {
            width,
            height,
            cell_m,
            free: vec![true; width * height],
            layer_z: vec![0.0],
            climb: false,
        }
    }

    /// This map's plane repeated at each of `depths_m` (increasing), its obstacles in every
    /// layer; `climb`: whether agents may move between them.
    pub fn with_layers(mut self, depths_m: &[f64], climb: bool) -> GridMap {
        let plane = self.plane();
        self.free = self.free[..plane].repeat(depths_m.len());
        self.layer_z = depths_m.iter().map(|d| d / self.cell_m).collect();
        self.climb = climb;
        self
    }

    pub fn cells(&self) -> usize {
        self.free.len()
    }

    /// Cells in one layer.
    pub fn plane(&self) -> usize {
        self.width * self.height
    }

    pub fn layers(&self) -> usize {
        self.layer_z.len()
    }

    /// Cell (x, y) of the first layer.
    pub fn cell(&self, x: usize, y: usize) -> Cell {
        y * self.width + x
    }

    /// Cell (x, y) of layer `layer`.
    pub fn cell_in(&self, x: usize, y: usize, layer: usize) -> Cell {
        layer * self.plane() + y * self.width + x
    }

    /// The layer a cell is in.
    #[inline]
    pub fn layer(&self, c: Cell) -> usize {
        if self.layer_z.len() == 1 {
            0
        } else {
            c / self.plane()
        }
    }

    /// A cell's depth in cells (0 on a planar map).
    #[inline]
    pub fn z(&self, c: Cell) -> f64 {
        self.layer_z[self.layer(c)]
    }

    /// The layer whose depth is nearest `depth_m` (ties to the shallower).
    pub fn nearest_layer(&self, depth_m: f64) -> usize {
        let z = depth_m / self.cell_m;
        (0..self.layers())
            .min_by(|&a, &b| {
                (self.layer_z[a] - z)
                    .abs()
                    .total_cmp(&(self.layer_z[b] - z).abs())
            })
            .unwrap_or(0)
    }

    /// The squared horizontal distance between two cells' centres, in cells² (a whole
    /// number).
    pub fn planar_d2(&self, a: Cell, b: Cell) -> usize {
        let ((ax, ay), (bx, by)) = (self.xy(a), self.xy(b));
        ax.abs_diff(bx).pow(2) + ay.abs_diff(by).pow(2)
    }

    /// The cell whose centre is nearest to `p`, for a map whose cell (0, 0) is centred on
    /// `origin` (clamped to the map).
    pub fn nearest_cell(&self, origin: [f64; 2], p: [f64; 2]) -> Cell {
        let ix = ((p[0] - origin[0]) / self.cell_m)
            .round()
            .clamp(0.0, (self.width - 1) as f64) as usize;
        let iy = ((p[1] - origin[1]) / self.cell_m)
            .round()
            .clamp(0.0, (self.height - 1) as f64) as usize;
        self.cell(ix, iy)
    }

    /// A cell's column and row (in whichever layer it is).
    #[inline]
    pub fn xy(&self, c: Cell) -> (usize, usize) {
        let c = if self.layer_z.len() == 1 {
            c
        } else {
            c % self.plane()
        };
        (c % self.width, c / self.width)
    }

    /// The free cell nearest to `c` (by distance between centres, ties to the lower index):
    /// `c` itself if free, `None` on a map with no free cell.
    pub fn nearest_free(&self, c: Cell) -> Option<Cell> {
        if self.free[c] {
            return Some(c);
        }
        (0..self.cells())
            .filter(|&f| self.free[f])
            .min_by(|&a, &b| self.dist(c, a).total_cmp(&self.dist(c, b)).then(a.cmp(&b)))
    }

    /// Marks cell `c` as an obstacle.
    pub fn block(&mut self, c: Cell) {
        self.free[c] = false;
    }

    pub fn is_free(&self, c: Cell) -> bool {
        self.free[c]
    }

    pub fn in_bounds(&self, x: i64, y: i64) -> bool {
        x >= 0 && y >= 0 && (x as usize) < self.width && (y as usize) < self.height
    }

    /// Euclidean distance between cell centres, in cells (through depth too, between layers).
    #[inline]
    pub fn dist(&self, a: Cell, b: Cell) -> f64 {
        if self.layer_z.len() != 1 {
            return self.dist_layered(a, b);
        }
        self.planar_dist(a, b)
    }

    /// [`GridMap::dist`] on a planar map.
    #[inline]
    pub fn planar_dist(&self, a: Cell, b: Cell) -> f64 {
        let w = self.width;
        let (dx, dy) = ((a % w) as f64 - (b % w) as f64, (a / w) as f64 - (b / w) as f64);
        // dx² + dy² is an exact integer, so its root is correctly rounded (and `hypot`,
        // which guards against overflow no grid needs, is several times slower).
        (dx * dx + dy * dy).sqrt()
    }

    /// A cell's centre (column, row, depth), in cells: for [`GridMap::dist_to`], which
    /// measures from one cell to many without working out its coordinates each time.
    #[inline]
    pub fn centre(&self, c: Cell) -> [f64; 3] {
        let (x, y) = self.xy(c);
        [x as f64, y as f64, self.z(c)]
    }

    /// [`GridMap::dist`] from a cell's centre `p` to cell `c` (the same value, bit for bit).
    #[inline]
    pub fn dist_to(&self, p: [f64; 3], c: Cell) -> f64 {
        let (x, y) = self.xy(c);
        let (dx, dy) = (p[0] - x as f64, p[1] - y as f64);
        if self.layer_z.len() == 1 {
            return (dx * dx + dy * dy).sqrt();
        }
        let dz = p[2] - self.z(c);
        (dx * dx + dy * dy + dz * dz).sqrt()
    }

    /// [`GridMap::dist`] on a map with layers (out of line: the plane's is the hot one).
    #[inline(never)]
    fn dist_layered(&self, a: Cell, b: Cell) -> f64 {
        let ((ax, ay), (bx, by)) = (self.xy(a), self.xy(b));
        let (dx, dy) = (ax as f64 - bx as f64, ay as f64 - by as f64);
        let dz = self.z(a) - self.z(b);
        (dx * dx + dy * dy + dz * dz).sqrt()
    }

    /// Parses a MovingAI map: `type`, `height H`, `width W`, `map`, then H rows of W
    /// characters where `.` and `G` are free and `@`, `O`, `T`, `S`, `W` are blocked, as the
    /// MAPF benchmarks take them (Sturtevant 2012, "Benchmarks for grid-based pathfinding");
    /// any other character is refused at its line and column.
    pub fn parse_map(path: &Path, text: &str) -> Result<GridMap, ConfigError> {
        let mut lines = text.split_inclusive('\n');
        let mut offset = 0;
        let mut next = |what: &str| -> Result<(usize, String), ConfigError> {
            let line = lines.next().ok_or_else(|| {
                error_at(
                    path,
                    text,
                    text.len(),
                    ErrorKind::Truncated {
                        expected: what.into(),
                    },
                )
            })?;
            let at = offset;
            offset += line.len();
            Ok((at, line.trim_end_matches(['\n', '\r']).to_string()))
        };
        let (at, t) = next("`type ...`")?;
        if !t.starts_with("type ") {
            return Err(error_at(path, text, at, syntax("`type octile`", &t)));
        }
        let (mut dims, mut dims_at) = ([0usize; 2], 0);
        for (i, key) in ["height", "width"].iter().enumerate() {
            let (at, l) = next(&format!("`{key} N`"))?;
            dims_at = at;
            dims[i] = l
                .strip_prefix(key)
                .and_then(|v| v.trim().parse().ok())
                .filter(|v| (1..=100_000).contains(v))
                .ok_or_else(|| {
                    error_at(
                        path,
                        text,
                        at,
                        syntax(&format!("`{key} N` with 1 ≤ N ≤ 100000"), &l),
                    )
                })?;
        }
        let (height, width) = (dims[0], dims[1]);
        if width * height > MAX_CELLS {
            let value = format!("{width} × {height}");
            let allowed = format!("at most {MAX_CELLS} cells, the most the planner takes");
            return Err(error_at(
                path,
                text,
                dims_at,
                ErrorKind::out_of_range("the map's size", value, allowed),
            ));
        }
        let (at, m) = next("`map`")?;
        if m.trim() != "map" {
            return Err(error_at(path, text, at, syntax("`map`", &m)));
        }
        let mut free = Vec::with_capacity((width * height).min(text.len()));
        for row in 0..height {
            let (at, l) = next(&format!("map row {} of {height}", row + 1))?;
            if l.chars().count() != width {
                let expected = format!("map row {} of width {width}", row + 1);
                let found = format!("{} cells", l.chars().count());
                return Err(error_at(path, text, at, ErrorKind::Syntax { expected, found }));
            }
            for (i, c) in l.char_indices() {
                match c {
                    '.' | 'G' => free.push(true),
                    '@' | 'O' | 'T' | 'S' | 'W' => free.push(false),
                    _ => {
                        let kind = ErrorKind::NotAllowed {
                            key: "terrain".into(),
                            value: c.escape_default().to_string(),
                            allowed: TERRAIN.iter().map(|t| t.to_string()).collect(),
                        };
                        return Err(error_at(path, text, at + i, kind));
                    }
                }
            }
        }
        Ok(GridMap {
            width,
            height,
            cell_m: 1.0,
            free,
            layer_z: vec![0.0],
            climb: false,
        })
    }
}

/// One agent of a MovingAI `.scen` file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Task {
    pub start: Cell,
    pub goal: Cell,
}

/// Reads the first `k` agents of a MovingAI scenario file (`version 1`, then rows of
/// bucket, map, width, height, start x, start y, goal x, goal y, optimal length; x is the
/// column, y the row).
pub fn parse_scen(path: &Path, text: &str, k: usize, map: &GridMap) -> Result<Vec<Task>, ConfigError> {
    let mut tasks: Vec<Task> = Vec::with_capacity(k.min(4096));
    // The line each start and goal cell was first taken on: two agents on one cell collide.
    let mut taken: rustc_hash::FxHashMap<(bool, Cell), usize> = Default::default();
    let mut offset = 0;
    for (n, line) in text.split_inclusive('\n').enumerate() {
        let at = offset;
        offset += line.len();
        let line = line.trim_end_matches(['\n', '\r']);
        if n == 0 && line.starts_with("version") || line.trim().is_empty() {
            continue;
        }
        if tasks.len() == k {
            break;
        }
        let f: Vec<&str> = line.split('\t').collect();
        let bad = |kind: ErrorKind| error_at(path, text, at, kind);
        if f.len() < 9 {
            return Err(bad(syntax("9 tab-separated fields", &format!("{}", f.len()))));
        }
        let num = |i: usize, what: &str, max: usize| -> Result<usize, ConfigError> {
            f[i].trim()
                .parse::<usize>()
                .ok()
                .filter(|v| *v < max)
                .ok_or_else(|| {
                    bad(ErrorKind::out_of_range(
                        what,
                        f[i],
                        format!("a whole number below {max}"),
                    ))
                })
        };
        let (sx, sy) = (num(4, "start x", map.width)?, num(5, "start y", map.height)?);
        let (gx, gy) = (num(6, "goal x", map.width)?, num(7, "goal y", map.height)?);
        let (start, goal) = (map.cell(sx, sy), map.cell(gx, gy));
        if !map.is_free(start) || !map.is_free(goal) {
            let reason = "start or goal is on a blocked cell";
            return Err(bad(ErrorKind::conflict("start and goal", "the map", reason)));
        }
        for (i, what, want) in [(2, "width", map.width), (3, "height", map.height)] {
            if f[i].trim().parse::<usize>().ok() != Some(want) {
                let reason = format!("map {what} `{}` does not match the map's {want}", f[i]);
                return Err(bad(ErrorKind::conflict(what, "the map", reason)));
            }
        }
        if !f[8]
            .trim()
            .parse::<f64>()
            .is_ok_and(|v| v.is_finite() && v >= 0.0)
        {
            return Err(bad(ErrorKind::out_of_range(
                "optimal length",
                f[8],
                "a finite number ≥ 0",
            )));
        }
        for (is_goal, c, what) in [(false, start, "start"), (true, goal, "goal")] {
            if let Some(first) = taken.insert((is_goal, c), n + 1) {
                let what = format!(
                    "this agent's {what} cell is also the {what} of the agent on line {first}: two agents cannot share it"
                );
                return Err(bad(ErrorKind::Duplicate {
                    key: "cell".into(),
                    what,
                }));
            }
        }
        tasks.push(Task { start, goal });
    }
    if tasks.len() < k {
        let kind = ErrorKind::TooFew {
            key: "agents".into(),
            items: "agents",
            min: k,
            found: tasks.len(),
        };
        return Err(ConfigError::file(path.display().to_string(), kind));
    }
    Ok(tasks)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_nearest_free_cell_of_a_blocked_one() {
        let mut m = GridMap::open(5, 5, 1.0);
        for c in [m.cell(2, 2), m.cell(2, 1), m.cell(3, 2), m.cell(2, 3)] {
            m.block(c);
        }
        assert_eq!(m.nearest_free(m.cell(0, 0)), Some(m.cell(0, 0)));
        // (1, 2) is the one free cell one step from (2, 2); the others are blocked.
        assert_eq!(m.nearest_free(m.cell(2, 2)), Some(m.cell(1, 2)));
    }

    #[test]
    fn parses_a_small_map_and_scenario() {
        let map = GridMap::parse_map(
            Path::new("m.map"),
            "type octile\nheight 2\nwidth 3\nmap\n.@.\nG..\n",
        )
        .unwrap();
        assert_eq!((map.width, map.height), (3, 2));
        assert!(map.is_free(map.cell(0, 0)) && !map.is_free(map.cell(1, 0)) && map.is_free(map.cell(0, 1)));
        let scen = "version 1\n0\tm.map\t3\t2\t0\t0\t2\t1\t2.4\n";
        let t = parse_scen(Path::new("s.scen"), scen, 1, &map).unwrap();
        assert_eq!(
            t,
            vec![Task {
                start: 0,
                goal: map.cell(2, 1)
            }]
        );
    }

    #[test]
    fn malformed_files_name_the_line() {
        let line_of = |e: &ConfigError| match *e.location() {
            crate::error::Location::At { line, column, .. } => (line, column),
            _ => panic!("no position: {e}"),
        };
        let e = GridMap::parse_map(
            Path::new("m.map"),
            "type octile\nheight 2\nwidth 3\nmap\n.@.\n..\n",
        )
        .unwrap_err();
        assert_eq!(line_of(&e), (6, 1));
        assert!(
            matches!(e.kind(), ErrorKind::Syntax { expected, found } if expected == "map row 2 of width 3" && found == "2 cells"),
            "{e}"
        );
        let e = GridMap::parse_map(
            Path::new("m.map"),
            "type octile\nheight 2\nwidth 3\nmap\n...\n.x.\n",
        )
        .unwrap_err();
        assert_eq!(line_of(&e), (6, 2));
        assert!(
            matches!(e.kind(), ErrorKind::NotAllowed { key, value, .. } if key == "terrain" && value == "x"),
            "{e}"
        );
        let map = GridMap::open(3, 3, 1.0);
        let e = parse_scen(
            Path::new("s.scen"),
            "version 1\n0\tm\t3\t3\t0\t9\t1\t1\t1\n",
            1,
            &map,
        )
        .unwrap_err();
        assert_eq!(line_of(&e), (2, 1));
        assert!(
            matches!(e.kind(), ErrorKind::OutOfRange { key, value, allowed } if key == "start y" && value == "9" && allowed == "a whole number below 3"),
            "{e}"
        );
    }

    #[test]
    fn bundled_benchmark_map_loads() {
        let p = crate::repo().join("mapf/random-32-32-10.map");
        if let Ok(text) = std::fs::read_to_string(&p) {
            let m = GridMap::parse_map(&p, &text).unwrap();
            assert_eq!((m.width, m.height), (32, 32));
            let blocked = (0..m.cells()).filter(|&c| !m.is_free(c)).count();
            assert!((90..=120).contains(&blocked), "about 10 % obstacles: {blocked}");
        }
    }
}
