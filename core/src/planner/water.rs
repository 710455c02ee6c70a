//! Open water: the planning grid a run's agents make around their starts and goals, with
//! box obstacles blocked, and each agent's task on it.

use super::{GridMap, Task};

/// The open grid around `points` with `margin_m` of water on every side: the world
/// coordinates of cell (0, 0) (whole metres) and the width and height in cells of `cell_m`,
/// as floats, so that a caller can refuse an absurd size before anything is allocated.
pub fn grid_around(points: &[[f64; 2]], margin_m: f64, cell_m: f64) -> ([f64; 2], [f64; 2]) {
    let min = |i: usize| points.iter().map(|p| p[i]).fold(f64::INFINITY, f64::min) - margin_m;
    let max = |i: usize| points.iter().map(|p| p[i]).fold(f64::NEG_INFINITY, f64::max) + margin_m;
    let origin = [min(0).floor(), min(1).floor()];
    let size = |i: usize| ((max(i) - origin[i]) / cell_m).ceil() + 1.0;
    (origin, [size(0), size(1)])
}

/// Open water around `starts` and `goals` ([`grid_around`] them with `margin_m`), in cells
/// of `cell_m`, each cell whose centre lies in one of `obstacles` ([x0, y0, x1, y1], edges
/// included) blocked; agent k's task runs from the cell nearest `starts[k]` to the one
/// nearest `goals[k]`. Returns the map, the world coordinates of cell (0, 0), and the tasks.
/// The caller has checked the grid's size.
pub fn open_water(
    starts: &[[f64; 2]],
    goals: &[[f64; 2]],
    margin_m: f64,
    cell_m: f64,
    obstacles: &[[f64; 4]],
) -> (GridMap, [f64; 2], Vec<Task>) {
    let pts: Vec<[f64; 2]> = starts.iter().chain(goals).copied().collect();
    let (origin, size) = grid_around(&pts, margin_m, cell_m);
    let mut map = GridMap::open(size[0] as usize, size[1] as usize, cell_m);
    for c in 0..map.cells() {
        let (x, y) = map.xy(c);
        let centre = [origin[0] + x as f64 * cell_m, origin[1] + y as f64 * cell_m];
        if obstacles.iter().any(|b| inside(b, centre)) {
            map.block(c);
        }
    }
    let tasks = starts
        .iter()
        .zip(goals)
        .map(|(s, g)| Task {
            start: map.nearest_cell(origin, *s),
            goal: map.nearest_cell(origin, *g),
        })
        .collect();
    (map, origin, tasks)
}

/// Whether `p` lies in the box [x0, y0, x1, y1] (edges included).
fn inside(b: &[f64; 4], p: [f64; 2]) -> bool {
    (b[0]..=b[2]).contains(&p[0]) && (b[1]..=b[3]).contains(&p[1])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_in_a_box_are_blocked_and_tasks_start_at_the_nearest_cells() {
        // Points (0, 0) and (4, 0), margin 1: origin (−1, −1), 7 × 3 cells of 1 m.
        let (map, origin, tasks) =
            open_water(&[[0.0, 0.0]], &[[4.0, 0.0]], 1.0, 1.0, &[[1.5, -0.5, 2.5, 0.5]]);
        assert_eq!(origin, [-1.0, -1.0]);
        assert_eq!((map.width, map.height), (7, 3));
        assert_eq!(
            tasks,
            vec![Task {
                start: map.cell(1, 1),
                goal: map.cell(5, 1)
            }]
        );
        // The box holds the centre (2, 0) of cell (3, 1) only.
        let blocked: Vec<usize> = (0..map.cells()).filter(|&c| !map.is_free(c)).collect();
        assert_eq!(blocked, vec![map.cell(3, 1)]);
    }
}
