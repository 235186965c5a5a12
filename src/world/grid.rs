//! A uniform spatial grid over the arena's bounding square, rebuilt by counting sort, so that
//! "which items are near this point" costs the same per query whatever the swarm's size.
//!
//! The grid stores indices only; callers keep the positions and filter candidates by exact
//! distance, which lets a grid built at the start of a step answer queries about positions
//! that have since moved a bounded distance (the caller widens the radius by that bound).

use crate::world::geometry::Vec2;

#[derive(Clone, Debug)]
pub struct Grid {
    origin_m: f64,
    /// 1 / `cell_m`: a multiplication in the hot loop instead of a division.
    inv_cell_m: f64,
    /// cols − 1, as a float, for the clamp in `coord`.
    last_coord: f64,
    cols: usize,
    /// `cell_start[c]..cell_start[c + 1]` is cell `c`'s range in `entries`.
    cell_start: Vec<u32>,
    entries: Vec<u32>,
    /// Scratch for the build: each item's cell.
    item_cell: Vec<u32>,
}

impl Grid {
    /// A grid covering the square [−half_width, half_width]² with cells of at least `cell_m`,
    /// and no more than about four cells per item, so that a sparse swarm in a huge arena does
    /// not cost memory for empty cells. Invariant: half_width_m > 0 and cell_m > 0.
    pub fn new(half_width_m: f64, cell_m: f64, n_items: usize) -> Grid {
        assert!(half_width_m > 0.0 && cell_m > 0.0, "grid needs positive sizes");
        let max_cols = 2.0 * (n_items.max(1) as f64).sqrt() + 1.0;
        let cols = (2.0 * half_width_m / cell_m).ceil().clamp(1.0, max_cols) as usize;
        let cell_m = 2.0 * half_width_m / cols as f64;
        Grid {
            origin_m: -half_width_m,
            inv_cell_m: 1.0 / cell_m,
            last_coord: (cols - 1) as f64,
            cols,
            cell_start: vec![0; cols * cols + 1],
            entries: Vec::new(),
            item_cell: Vec::new(),
        }
    }

    /// The column (or row) of a coordinate. Any map that is monotone in `value_m` keeps the
    /// queries exact, because a query visits every cell between the coordinates of its
    /// bounds. This one clamps in floating point and then truncates, which is `floor` on the
    /// clamped range: `f64::floor` without SSE4.1 is a library call, and a saturating
    /// `as usize` a dozen instructions; together they were a sixth of a step. Positions a hair
    /// outside the square (rounding) fall into the border cells.
    #[inline]
    fn coord(&self, value_m: f64) -> usize {
        let c = ((value_m - self.origin_m) * self.inv_cell_m).max(0.0).min(self.last_coord);
        // SAFETY: `max` maps NaN to 0 and the clamp leaves c in [0, cols − 1], which i32 holds
        // (cols is at most 2·√n + 1 for n items and 2·√(2³²) + 1 fits).
        (unsafe { c.to_int_unchecked::<i32>() }) as usize
    }

    /// The included items' indices, cell by cell (row-major), ascending within a cell: a
    /// permutation of the included items that puts neighbours near each other.
    pub fn entries(&self) -> &[u32] {
        &self.entries
    }

    /// Bytes of heap the grid's buffers hold.
    pub fn heap_bytes(&self) -> usize {
        (self.cell_start.capacity() + self.entries.capacity() + self.item_cell.capacity()) * std::mem::size_of::<u32>()
    }

    #[inline]
    fn cell_of(&self, position: Vec2) -> usize {
        self.coord(position.y) * self.cols + self.coord(position.x)
    }

    /// Rebuilds the grid from the positions of the items `include` accepts.
    pub fn rebuild(&mut self, positions: &[Vec2], include: impl Fn(usize) -> bool) {
        self.rebuild_with(positions.len(), |idx| include(idx).then(|| positions[idx]));
    }

    /// Rebuilds the grid over items `0..n_items`; `position(idx)` is the item's position, or
    /// `None` to leave it out. This lets callers index items stored in their own records
    /// without copying the positions out first.
    pub fn rebuild_with(&mut self, n_items: usize, position: impl Fn(usize) -> Option<Vec2>) {
        let n_cells = self.cols * self.cols;
        self.cell_start.fill(0);
        self.item_cell.clear();
        let mut n_included = 0;
        // Count each cell's items in its own slot, ...
        for idx in 0..n_items {
            let cell = if let Some(position) = position(idx) {
                n_included += 1;
                let cell = self.cell_of(position);
                self.cell_start[cell] += 1;
                cell as u32
            } else {
                u32::MAX
            };
            self.item_cell.push(cell);
        }
        // ... sum them into each cell's end, ...
        for c in 1..n_cells {
            self.cell_start[c] += self.cell_start[c - 1];
        }
        self.cell_start[n_cells] = n_included;
        self.entries.clear();
        self.entries.resize(n_included as usize, 0);
        // ... and fill each cell from its end down, last item first, which leaves the slot at
        // each cell's start and the cell listing its items ascending (no cursor array needed).
        for (idx, &cell) in self.item_cell.iter().enumerate().rev() {
            if cell != u32::MAX {
                let slot = &mut self.cell_start[cell as usize];
                *slot -= 1;
                self.entries[*slot as usize] = idx as u32;
            }
        }
        // Invariant: every cell's range starts where the previous one ends.
        debug_assert!(self.cell_start[0] == 0 && self.cell_start.windows(2).all(|w| w[0] <= w[1]));
    }

    /// Calls `visit` with every item whose cell overlaps the square of half-width `radius_m`
    /// around `centre`: a superset of the items within `radius_m`, in a fixed order.
    #[inline]
    pub fn for_each_near(&self, centre: Vec2, radius_m: f64, visit: impl FnMut(usize)) {
        let min = Vec2::new(centre.x - radius_m, centre.y - radius_m);
        let max = Vec2::new(centre.x + radius_m, centre.y + radius_m);
        self.for_each_in_box(min, max, visit);
    }

    /// Calls `visit` with every item whose cell overlaps the box from `min` to `max`: a
    /// superset of the items inside the box, in a fixed order. Invariant: min ≤ max.
    #[inline]
    pub fn for_each_in_box(&self, min: Vec2, max: Vec2, mut visit: impl FnMut(usize)) {
        debug_assert!(min.x <= max.x && min.y <= max.y, "an empty box: {min:?} to {max:?}");
        let (x0, x1) = (self.coord(min.x), self.coord(max.x));
        let (y0, y1) = (self.coord(min.y), self.coord(max.y));
        for row in y0..=y1 {
            let first = row * self.cols + x0;
            let last = row * self.cols + x1;
            let span = self.cell_start[first] as usize..self.cell_start[last + 1] as usize;
            for &idx in &self.entries[span] {
                visit(idx as usize);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// The grid's candidates, filtered by distance, are exactly what a brute-force scan finds.
        #[test]
        fn grid_query_matches_brute_force(
            points in prop::collection::vec((-10.0f64..10.0, -10.0f64..10.0), 0..200),
            centre in (-12.0f64..12.0, -12.0f64..12.0),
            radius in 0.0f64..6.0,
            cell in 0.2f64..5.0,
        ) {
            let positions: Vec<Vec2> = points.iter().map(|&(x, y)| Vec2::new(x, y)).collect();
            let centre = Vec2::new(centre.0, centre.1);
            let mut grid = Grid::new(10.0, cell, positions.len());
            grid.rebuild(&positions, |idx| idx % 7 != 3);
            let mut found = Vec::new();
            grid.for_each_near(centre, radius, |idx| {
                if positions[idx].distance_squared(centre) <= radius * radius {
                    found.push(idx);
                }
            });
            found.sort_unstable();
            let brute: Vec<usize> = (0..positions.len())
                .filter(|&idx| idx % 7 != 3 && positions[idx].distance_squared(centre) <= radius * radius)
                .collect();
            prop_assert_eq!(found, brute);
        }

        /// A box query's candidates, filtered to the box, are exactly the included items in it.
        #[test]
        fn box_query_matches_brute_force(
            points in prop::collection::vec((-10.0f64..10.0, -10.0f64..10.0), 0..200),
            corner in (-12.0f64..12.0, -12.0f64..12.0),
            size in (0.0f64..8.0, 0.0f64..8.0),
            cell in 0.2f64..5.0,
        ) {
            let positions: Vec<Vec2> = points.iter().map(|&(x, y)| Vec2::new(x, y)).collect();
            let min = Vec2::new(corner.0, corner.1);
            let max = Vec2::new(corner.0 + size.0, corner.1 + size.1);
            let inside = |p: Vec2| p.x >= min.x && p.x <= max.x && p.y >= min.y && p.y <= max.y;
            let mut grid = Grid::new(10.0, cell, positions.len());
            grid.rebuild(&positions, |idx| idx % 5 != 1);
            let mut found = Vec::new();
            grid.for_each_in_box(min, max, |idx| {
                if inside(positions[idx]) {
                    found.push(idx);
                }
            });
            found.sort_unstable();
            let brute: Vec<usize> = (0..positions.len()).filter(|&idx| idx % 5 != 1 && inside(positions[idx])).collect();
            prop_assert_eq!(found, brute);
        }
    }
}
