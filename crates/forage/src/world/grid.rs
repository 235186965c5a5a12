//! A uniform spatial grid over the arena's bounding square, built by counting sort and, when
//! only a few items changed, brought up to date in two linear passes over its arrays, so that
//! "which items are near this point" costs the same per query whatever the swarm's size.
//!
//! A grid stores one entry per included item, cell by cell: the item's index alone (`u32`, the
//! robots', whose positions move every step and are read from the caller's array), or the
//! index with the position (`Located`, the pucks', which move only when gripped, so that a query
//! reads the positions it filters in the order it visits them). Callers filter candidates by
//! exact distance, which lets a grid built at the start of a step answer queries about
//! positions that have since moved a bounded distance (the caller widens the radius by that
//! bound).

use crate::world::geometry::Vec2;

/// What a grid stores of an item.
pub trait Item: Copy + Default + PartialEq + std::fmt::Debug {
    /// The entry of item `idx` at `position`.
    fn new(idx: u32, position: Vec2) -> Self;
    /// The item's index.
    fn idx(self) -> u32;
}

/// An index alone.
impl Item for u32 {
    #[inline]
    fn new(idx: u32, _position: Vec2) -> u32 {
        idx
    }

    #[inline]
    fn idx(self) -> u32 {
        self
    }
}

/// An item's index and its position, as of the grid's last update.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Located {
    pub position: Vec2,
    pub idx: u32,
}

impl Item for Located {
    #[inline]
    fn new(idx: u32, position: Vec2) -> Located {
        Located { position, idx }
    }

    #[inline]
    fn idx(self) -> u32 {
        self.idx
    }
}

#[derive(Clone, Debug)]
pub struct Grid<T: Item = u32> {
    origin_m: f64,
    /// 1 / `cell_m`: a multiplication in the hot loop instead of a division.
    inv_cell_m: f64,
    /// cols − 1, as a float, for the clamp in `coord`.
    last_coord: f64,
    cols: usize,
    /// Cells of a layer: cols².
    n_cells: usize,
    /// `cell_start[k]..cell_start[k + 1]` is the range in `entries` of key k, the cell of a
    /// layer (`layer · n_cells + cell`): a grid of several layers is one grid per layer, laid
    /// end to end (the pucks of each task, so that a robot's query reads only its own task's).
    cell_start: Vec<u32>,
    entries: Vec<T>,
    /// Each item's key (its layer's cell), `u32::MAX` for an item left out: written by a build,
    /// kept up to date by `update`.
    item_cell: Vec<u32>,
    /// Scratch for `update`: the slots of the items leaving, and the (cell, index) of the
    /// items arriving.
    leaving: Vec<u32>,
    arriving: Vec<(u32, T)>,
}

impl<T: Item> Grid<T> {
    /// A grid covering the square [−half_width, half_width]² with cells of at least `cell_m`,
    /// and no more than about four cells per item, so that a sparse swarm in a huge arena does
    /// not cost memory for empty cells. Invariant: half_width_m > 0 and cell_m > 0.
    pub fn new(half_width_m: f64, cell_m: f64, n_items: usize) -> Grid<T> {
        Grid::layered(half_width_m, cell_m, n_items, 1)
    }

    /// A grid of `layers` layers over the same cells (see `new`); an item lies in one layer.
    /// Invariant: layers ≥ 1.
    pub fn layered(half_width_m: f64, cell_m: f64, n_items: usize, layers: usize) -> Grid<T> {
        assert!(half_width_m > 0.0 && cell_m > 0.0 && layers >= 1, "grid needs positive sizes");
        let max_cols = 2.0 * (n_items.max(1) as f64).sqrt() + 1.0;
        let cols = (2.0 * half_width_m / cell_m).ceil().clamp(1.0, max_cols) as usize;
        let cell_m = 2.0 * half_width_m / cols as f64;
        Grid {
            origin_m: -half_width_m,
            inv_cell_m: 1.0 / cell_m,
            last_coord: (cols - 1) as f64,
            cols,
            n_cells: cols * cols,
            cell_start: vec![0; layers * cols * cols + 1],
            entries: Vec::new(),
            item_cell: Vec::new(),
            leaving: Vec::new(),
            arriving: Vec::new(),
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
        let c = (value_m - self.origin_m) * self.inv_cell_m;
        // Comparisons rather than `f64::max`/`min`, whose NaN rules cost instructions here: a NaN
        // fails `c > 0.0` and becomes 0, as `max(0.0)` would make it.
        let c = if c > 0.0 { c } else { 0.0 };
        let c = if c < self.last_coord { c } else { self.last_coord };
        // SAFETY: the clamp leaves c in [0, cols − 1], which i32 holds (cols is at most
        // 2·√n + 1 for n items and 2·√(2³²) + 1 fits).
        (unsafe { c.to_int_unchecked::<i32>() }) as usize
    }

    /// The included items' entries, cell by cell (row-major), ascending within a cell after a
    /// build (an `update` puts arriving items at their cells' ends): a permutation of the
    /// included items that puts neighbours near each other.
    pub fn entries(&self) -> &[T] {
        &self.entries
    }

    /// Bytes of heap the grid's buffers hold.
    pub fn heap_bytes(&self) -> usize {
        (self.cell_start.capacity() + self.entries.capacity() + self.item_cell.capacity() + self.leaving.capacity())
            * std::mem::size_of::<u32>()
            + self.entries.capacity() * (std::mem::size_of::<T>() - std::mem::size_of::<u32>())
            + self.arriving.capacity() * std::mem::size_of::<(u32, T)>()
    }

    #[inline]
    fn cell_of(&self, position: Vec2) -> usize {
        self.coord(position.y) * self.cols + self.coord(position.x)
    }

    /// The key of a position in a layer.
    #[inline]
    fn key_of(&self, (layer, position): (usize, Vec2)) -> usize {
        layer * self.n_cells + self.cell_of(position)
    }

    /// Rebuilds the grid from the positions of the items `include` accepts.
    pub fn rebuild(&mut self, positions: &[Vec2], include: impl Fn(usize) -> bool) {
        self.rebuild_with(positions.len(), |idx| include(idx).then(|| positions[idx]));
    }

    /// Rebuilds the grid over items `0..n_items`; `position(idx)` is the item's position, or
    /// `None` to leave it out. This lets callers index items stored in their own records
    /// without copying the positions out first.
    pub fn rebuild_with(&mut self, n_items: usize, position: impl Fn(usize) -> Option<Vec2>) {
        self.rebuild_placed(n_items, |idx| position(idx).map(|p| (0, p)));
    }

    /// Rebuilds the grid over items `0..n_items`; `place(idx)` is the item's layer and position,
    /// or `None` to leave it out.
    pub fn rebuild_placed(&mut self, n_items: usize, place: impl Fn(usize) -> Option<(usize, Vec2)>) {
        let n_keys = self.cell_start.len() - 1;
        self.cell_start.fill(0);
        self.item_cell.clear();
        let mut n_included = 0;
        // Count each cell's items in its own slot, ...
        for idx in 0..n_items {
            let cell = if let Some(placed) = place(idx) {
                n_included += 1;
                let cell = self.key_of(placed);
                self.cell_start[cell] += 1;
                cell as u32
            } else {
                u32::MAX
            };
            self.item_cell.push(cell);
        }
        // ... sum them into each cell's end, ...
        for c in 1..n_keys {
            self.cell_start[c] += self.cell_start[c - 1];
        }
        self.cell_start[n_keys] = n_included;
        self.entries.clear();
        self.entries.resize(n_included as usize, T::default());
        // ... and fill each cell from its end down, last item first, which leaves the slot at
        // each cell's start and the cell listing its items ascending (no cursor array needed).
        for (idx, &cell) in self.item_cell.iter().enumerate().rev() {
            if cell != u32::MAX {
                let slot = &mut self.cell_start[cell as usize];
                *slot -= 1;
                // Invariant: an item with a cell has a position (it was given one above).
                let (_, position) = place(idx).expect("an included item has a position");
                self.entries[*slot as usize] = T::new(idx as u32, position);
            }
        }
        // Invariant: every cell's range starts where the previous one ends.
        debug_assert!(self.cell_start[0] == 0 && self.cell_start.windows(2).all(|w| w[0] <= w[1]));
    }

    /// Whether item `idx` of a built grid of one layer, now at `position`, lies in another cell
    /// than the grid has it in.
    #[inline]
    pub fn cell_changes(&self, idx: usize, position: Vec2) -> bool {
        self.cell_of(position) as u32 != self.item_cell[idx]
    }

    /// Brings a built grid of one layer, every item included, up to date after the items in
    /// `moved` changed cell (those `cell_changes` named): moving them, or building afresh when
    /// they are most of the items (past about half, an update moves more than a build
    /// scatters). `position` is as in `rebuild_with`.
    pub fn moved(&mut self, moved: &mut Vec<u32>, position: impl Fn(usize) -> Option<Vec2>) {
        if moved.len() * 2 > self.item_cell.len() {
            let n_items = self.item_cell.len();
            self.rebuild_with(n_items, position);
            moved.clear();
        } else if !moved.is_empty() {
            self.update(moved, position);
        }
    }

    /// Brings a built grid up to date after the items in `changed` (indices, in any order,
    /// repeats allowed) changed: left, arrived or moved. `position` is as in `rebuild_with`,
    /// over the same items. The other items keep their order and the arriving ones go at the
    /// end of their cells, so a cell may no longer list its items ascending; no query's result
    /// depends on the order (the callers take minima, or sort).
    ///
    /// Two passes over the arrays instead of a counting sort's scatter: the leaving slots are
    /// closed up from left to right, then the arriving items opened up from right to left, so
    /// that every entry moves once, to a place no later entry still has to be read from.
    pub fn update(&mut self, changed: &mut Vec<u32>, position: impl Fn(usize) -> Option<Vec2>) {
        self.update_placed(changed, |idx| position(idx).map(|p| (0, p)));
    }

    /// `update` for a grid of layers: `place` is as in `rebuild_placed`. An item may change
    /// layer.
    pub fn update_placed(&mut self, changed: &mut Vec<u32>, place: impl Fn(usize) -> Option<(usize, Vec2)>) {
        changed.sort_unstable();
        changed.dedup();
        // Taken out for the update (and put back at its end) so that the loops can read `self`.
        let (mut leaving, mut arriving) = (std::mem::take(&mut self.leaving), std::mem::take(&mut self.arriving));
        leaving.clear();
        arriving.clear();
        for &idx in changed.iter() {
            let old_cell = self.item_cell[idx as usize];
            if old_cell != u32::MAX {
                let range =
                    self.cell_start[old_cell as usize] as usize..self.cell_start[old_cell as usize + 1] as usize;
                // Invariant: an item's recorded cell lists it.
                let offset = self.entries[range.clone()]
                    .iter()
                    .position(|e| e.idx() == idx)
                    .expect("an item missing from its cell");
                leaving.push((range.start + offset) as u32);
            }
            let new_place = place(idx as usize);
            let new_cell = new_place.map_or(u32::MAX, |p| self.key_of(p) as u32);
            self.item_cell[idx as usize] = new_cell;
            if let Some((_, p)) = new_place {
                arriving.push((new_cell, T::new(idx, p)));
            }
        }
        // Close up the leaving slots, left to right: each run between two of them moves left by
        // the number of slots closed before it.
        leaving.sort_unstable();
        let n_before = self.entries.len();
        for (closed, &slot) in leaving.iter().enumerate() {
            let run_end = leaving.get(closed + 1).map_or(n_before, |&next| next as usize);
            let run = slot as usize + 1..run_end;
            self.entries.copy_within(run, slot as usize - closed);
        }
        // A cell's start drops by the number of closed slots before it. Starts are ascending, so
        // the cells that start after closed slot `j` but not after slot `j + 1` (which drop by
        // `j + 1`) are a run, found by binary search from the right (the part searched is not
        // yet changed); each run is then one tight loop.
        let mut run_end = self.cell_start.len();
        for j in (0..leaving.len()).rev() {
            let run_start = self.cell_start[..run_end].partition_point(|&start| start <= leaving[j]);
            for start in &mut self.cell_start[run_start..run_end] {
                *start -= j as u32 + 1;
            }
            run_end = run_start;
        }
        let n_kept = n_before - leaving.len();
        self.entries.truncate(n_kept);
        // Open up the arriving items, right to left: arrival `i` (by cell) goes to the end of
        // its cell plus the `i` arrivals before it, and everything from there to the next
        // arrival's place moves right by `i + 1`.
        arriving.sort_unstable_by_key(|&(cell, item)| (cell, item.idx()));
        let n_after = n_kept + arriving.len();
        self.entries.resize(n_after, T::default());
        let mut run_end = n_kept;
        for (i, &(cell, idx)) in arriving.iter().enumerate().rev() {
            let place = self.cell_start[cell as usize + 1] as usize;
            self.entries.copy_within(place..run_end, place + i + 1);
            self.entries[place + i] = idx;
            run_end = place;
        }
        // A cell's start rises by the number of arrivals in the cells before it: the cells after
        // arrival `i`'s, up to and including the next arrival's, rise by `i + 1`.
        for (i, &(cell, _)) in arriving.iter().enumerate() {
            let next = arriving.get(i + 1).map_or(self.cell_start.len() - 1, |&(next, _)| next as usize);
            for start in &mut self.cell_start[cell as usize + 1..=next] {
                *start += i as u32 + 1;
            }
        }
        changed.clear();
        (self.leaving, self.arriving) = (leaving, arriving);
        // Invariant: the update leaves the grid a full build would (up to the order in a cell).
        debug_assert!(self.matches_build(&place), "an updated grid differs from a fresh build");
    }

    /// Whether the grid holds, cell by cell, the items a fresh build over the same items
    /// would (the check behind `update`, for debug builds): every item's recorded cell is
    /// where its position puts it, and every cell lists exactly the items recorded in it.
    fn matches_build(&self, place: &impl Fn(usize) -> Option<(usize, Vec2)>) -> bool {
        let n_cells = self.cell_start.len() - 1;
        let cells_right = self
            .item_cell
            .iter()
            .enumerate()
            .all(|(idx, &cell)| cell == place(idx).map_or(u32::MAX, |p| self.key_of(p) as u32));
        let n_included = self.item_cell.iter().filter(|&&cell| cell != u32::MAX).count();
        let ranges_right = self.cell_start[0] == 0
            && self.cell_start.windows(2).all(|w| w[0] <= w[1])
            && self.cell_start[n_cells] as usize == self.entries.len()
            && self.entries.len() == n_included;
        let mut listed = vec![false; self.item_cell.len()];
        ranges_right
            && cells_right
            && (0..n_cells).all(|cell| {
                self.entries[self.cell_start[cell] as usize..self.cell_start[cell + 1] as usize].iter().all(|e| {
                    let idx = e.idx() as usize;
                    let first_time = !std::mem::replace(&mut listed[idx], true);
                    // A located entry holds its item's position as of the update.
                    let placed = place(idx).is_some_and(|(_, p)| T::new(e.idx(), p) == *e);
                    first_time && placed && self.item_cell[idx] == cell as u32
                })
            })
    }

    /// Calls `visit` with every item whose cell overlaps the square of half-width `radius_m`
    /// around `centre`: a superset of the items within `radius_m`, in a fixed order.
    #[inline]
    pub fn for_each_near(&self, centre: Vec2, radius_m: f64, visit: impl FnMut(T)) {
        let min = Vec2::new(centre.x - radius_m, centre.y - radius_m);
        let max = Vec2::new(centre.x + radius_m, centre.y + radius_m);
        self.for_each_in_box(min, max, visit);
    }

    /// Calls `visit` with every item whose cell overlaps the box from `min` to `max`: a
    /// superset of the items inside the box, in a fixed order. Invariant: min ≤ max.
    #[inline]
    pub fn for_each_in_box(&self, min: Vec2, max: Vec2, visit: impl FnMut(T)) {
        self.for_each_in_layer_box(0, min, max, visit);
    }

    /// `for_each_in_box` over the items of layer `layer` alone.
    #[inline]
    pub fn for_each_in_layer_box(&self, layer: usize, min: Vec2, max: Vec2, mut visit: impl FnMut(T)) {
        debug_assert!(min.x <= max.x && min.y <= max.y, "an empty box: {min:?} to {max:?}");
        let (x0, x1) = (self.coord(min.x), self.coord(max.x));
        let (y0, y1) = (self.coord(min.y), self.coord(max.y));
        // Invariant: the coordinates are clamped to the grid, so every row's keys exist.
        let (first, rows) = (layer * self.n_cells + y0 * self.cols + x0, y1 + 1 - y0);
        let starts = &self.cell_start[first..first + (rows - 1) * self.cols + (x1 - x0) + 2];
        // A half-open range: `y0..=y1` costs a check more per row.
        for row in 0..rows {
            let at = row * self.cols;
            let span = starts[at] as usize..starts[at + x1 - x0 + 1] as usize;
            for &entry in &self.entries[span] {
                visit(entry);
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
            let mut grid: Grid = Grid::new(10.0, cell, positions.len());
            grid.rebuild(&positions, |idx| idx % 7 != 3);
            let mut found = Vec::new();
            grid.for_each_near(centre, radius, |idx: u32| {
                let idx = idx as usize;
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

        /// A grid brought up to date by `update` after rounds of random changes (items
        /// leaving, arriving and moving, listed in any order with repeats) answers every query
        /// as a fresh build does, and holds what a fresh build holds.
        #[test]
        fn updated_grid_matches_a_fresh_build(
            points in prop::collection::vec((-10.0f64..10.0, -10.0f64..10.0, any::<bool>()), 1..120),
            rounds in prop::collection::vec(
                prop::collection::vec((any::<prop::sample::Index>(), -10.0f64..10.0, -10.0f64..10.0, any::<bool>()), 0..12),
                1..6,
            ),
            centre in (-12.0f64..12.0, -12.0f64..12.0),
            radius in 0.0f64..6.0,
            cell in 0.2f64..5.0,
        ) {
            let mut items: Vec<(Vec2, bool)> = points.iter().map(|&(x, y, inc)| (Vec2::new(x, y), inc)).collect();
            let position = |items: &[(Vec2, bool)], idx: usize| items[idx].1.then_some(items[idx].0);
            let mut grid: Grid = Grid::new(10.0, cell, items.len());
            grid.rebuild_with(items.len(), |idx| position(&items, idx));
            let centre = Vec2::new(centre.0, centre.1);
            for changes in rounds {
                let mut changed = Vec::new();
                for (which, x, y, included) in changes {
                    let idx = which.index(items.len());
                    items[idx] = (Vec2::new(x, y), included);
                    changed.push(idx as u32);
                    changed.push(idx as u32); // a repeat
                }
                changed.reverse();
                grid.update(&mut changed, |idx| position(&items, idx));
                prop_assert!(changed.is_empty());
                prop_assert!(grid.matches_build(&|idx| position(&items, idx).map(|p| (0, p))));
                let mut found = Vec::new();
                grid.for_each_near(centre, radius, |idx: u32| {
                let idx = idx as usize;
                    if items[idx].0.distance_squared(centre) <= radius * radius {
                        found.push(idx);
                    }
                });
                found.sort_unstable();
                let brute: Vec<usize> = (0..items.len())
                    .filter(|&idx| items[idx].1 && items[idx].0.distance_squared(centre) <= radius * radius)
                    .collect();
                prop_assert_eq!(found, brute);
            }
        }

        /// A grid of three layers whose entries carry their positions, updated through rounds
        /// of random changes (items leaving, arriving, moving and changing layer), answers every
        /// layer's box query as a brute-force scan of that layer does, with each entry's
        /// position its item's, and holds what a fresh build holds.
        #[test]
        fn a_layered_located_grid_matches_a_fresh_build(
            points in prop::collection::vec((-10.0f64..10.0, -10.0f64..10.0, 0usize..4), 1..120),
            rounds in prop::collection::vec(
                prop::collection::vec((any::<prop::sample::Index>(), -10.0f64..10.0, -10.0f64..10.0, 0usize..4), 0..12),
                1..6,
            ),
            corner in (-12.0f64..12.0, -12.0f64..12.0),
            size in (0.0f64..8.0, 0.0f64..8.0),
            cell in 0.2f64..5.0,
        ) {
            // Layer 3 stands for "left out".
            let mut items: Vec<(Vec2, usize)> = points.iter().map(|&(x, y, layer)| (Vec2::new(x, y), layer)).collect();
            let place = |items: &[(Vec2, usize)], idx: usize| (items[idx].1 < 3).then_some((items[idx].1, items[idx].0));
            let mut grid: Grid<Located> = Grid::layered(10.0, cell, items.len(), 3);
            grid.rebuild_placed(items.len(), |idx| place(&items, idx));
            let (min, max) = (Vec2::new(corner.0, corner.1), Vec2::new(corner.0 + size.0, corner.1 + size.1));
            let inside = |p: Vec2| p.x >= min.x && p.x <= max.x && p.y >= min.y && p.y <= max.y;
            for changes in rounds {
                let mut changed = Vec::new();
                for (which, x, y, layer) in changes {
                    let idx = which.index(items.len());
                    items[idx] = (Vec2::new(x, y), layer);
                    changed.push(idx as u32);
                }
                grid.update_placed(&mut changed, |idx| place(&items, idx));
                prop_assert!(grid.matches_build(&|idx| place(&items, idx)));
                for layer in 0..3 {
                    let mut found = Vec::new();
                    grid.for_each_in_layer_box(layer, min, max, |e| {
                        // A panic fails the case as a failed assertion would.
                        assert_eq!(e.position, items[e.idx as usize].0);
                        if inside(e.position) {
                            found.push(e.idx as usize);
                        }
                    });
                    found.sort_unstable();
                    let brute: Vec<usize> =
                        (0..items.len()).filter(|&idx| items[idx].1 == layer && inside(items[idx].0)).collect();
                    prop_assert_eq!(found, brute);
                }
            }
        }

        /// A grid told of the items whose cell a move changed (`cell_changes`, then `moved`)
        /// through rounds of moves, small (within or across a cell) and large, holds what a
        /// fresh build over their positions holds.
        #[test]
        fn a_grid_told_of_moved_items_matches_a_fresh_build(
            points in prop::collection::vec((-10.0f64..10.0, -10.0f64..10.0), 1..150),
            rounds in prop::collection::vec((-0.5f64..0.5, -0.5f64..0.5, 0usize..4), 1..8),
            cell in 0.2f64..5.0,
        ) {
            let mut positions: Vec<Vec2> = points.iter().map(|&(x, y)| Vec2::new(x, y)).collect();
            let mut grid: Grid = Grid::new(10.0, cell, positions.len());
            grid.rebuild(&positions, |_| true);
            for (dx, dy, every) in rounds {
                // Every `every + 1`-th item moves; with `every` 0 all of them, past the update's limit.
                let mut moved = Vec::new();
                for (idx, position) in positions.iter_mut().enumerate().step_by(every + 1) {
                    *position = Vec2::new((position.x + dx * cell * 3.0).clamp(-10.0, 10.0), (position.y + dy).clamp(-10.0, 10.0));
                    if grid.cell_changes(idx, *position) {
                        moved.push(idx as u32);
                    }
                }
                grid.moved(&mut moved, |idx| Some(positions[idx]));
                prop_assert!(grid.matches_build(&|idx| Some((0, positions[idx]))));
            }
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
            let mut grid: Grid = Grid::new(10.0, cell, positions.len());
            grid.rebuild(&positions, |idx| idx % 5 != 1);
            let mut found = Vec::new();
            grid.for_each_in_box(min, max, |idx: u32| {
                let idx = idx as usize;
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
